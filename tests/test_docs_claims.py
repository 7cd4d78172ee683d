"""The guide to writing claims (docs/claims.md): its Python blocks run, in order, as written."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def test_the_guides_python_runs(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(ROOT)  # the guide names examples/no_adjacent_cars.py from the repository's root
    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "docs" / "claims.md").read_text(encoding="utf-8"), re.S)
    assert len(blocks) >= 6
    namespace: dict[str, object] = {}
    for block in blocks:
        exec(compile(block, "docs/claims.md", "exec"), namespace)
    assert namespace["verdicts"]["lemma3"].status == "failed"  # type: ignore[index]
    assert "lemma3" in capsys.readouterr().out
    assert namespace["witness"] is not None
