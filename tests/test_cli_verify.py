"""Tests of recurrence.cli.verify: the modes of verify and the options each takes."""

from __future__ import annotations

import json

import pytest

from recurrence.cli import main


def test_verify_on_another_rule_leaves_the_paper_claims_unchecked(
    capsys: pytest.CaptureFixture[str], tmp_path: object
) -> None:
    argv = ["verify", "--max-sites", "4", "--rule", "fi", "--claims", "theorem1,prop1", "--json", "--quiet",
            "--store", f"{tmp_path}/s.db", "--jobs", "1"]
    assert main(argv) == 1
    data = json.loads(capsys.readouterr().out)
    for name in ("theorem1", "prop1"):
        verdict = data["claims"][name]
        assert verdict["status"] == "unchecked"
        assert verdict["reason"] == "it speaks of rule tollbooth; the grid's rings run rule fi"
