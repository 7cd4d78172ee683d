"""Running the command line in the tests: its JSON, its one-line refusals."""

from __future__ import annotations

import json
from typing import Any

import pytest

from recurrence.cli import main

EXAMPLE = ["--sites", "12", "--booths", "2", "--vmax", "3", "--t-wait", "2"]
"""The ring of the README's example: 12 sites, booths at 0 and 6, V_max 3, t_wait 2."""


def run_json(capsys: pytest.CaptureFixture[str], argv: list[str], code: int = 0) -> Any:
    """The JSON that ``recurrence argv`` prints, after checking its exit code."""
    assert main(argv) == code
    return json.loads(capsys.readouterr().out)


def refusal(capsys: pytest.CaptureFixture[str], argv: list[str]) -> str:
    """The one line on stderr of ``recurrence argv``, refused with exit code 2 and nothing on stdout."""
    assert main(argv) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1 and "Traceback" not in err, err
    return err.strip()
