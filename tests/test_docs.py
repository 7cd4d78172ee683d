"""The documentation site builds with warnings as errors, notebooks executed, from a copy of docs/."""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def test_the_site_builds_without_warnings(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    build_main = pytest.importorskip("sphinx.cmd.build").build_main
    pytest.importorskip("numpydoc")
    pytest.importorskip("myst_nb")
    pytest.importorskip("sphinxarg")
    monkeypatch.setenv("MPLBACKEND", "module://matplotlib_inline.backend_inline")
    monkeypatch.setenv("PYDEVD_DISABLE_FILE_VALIDATION", "1")
    monkeypatch.setenv("PATH", os.path.dirname(sys.executable) + os.pathsep + os.environ.get("PATH", ""))
    source = tmp_path / "docs"
    shutil.copytree(ROOT / "docs", source, symlinks=False, ignore=shutil.ignore_patterns("_build", "api"))
    out = tmp_path / "html"
    assert build_main(["-E", "-W", "--keep-going", "-q", "-b", "html", str(source), str(out)]) == 0
    pages = {p.relative_to(out).as_posix() for p in out.rglob("*.html")}
    assert {"index.html", "model.html", "cli.html", "json.html", "claims.html", "api.html", "notebooks/theorem-1.html",
            "api/recurrence.verify.html", "api/recurrence.claims.html"} <= pages
    reference = (out / "cli.html").read_text(encoding="utf-8")
    assert "--max-steps" in reference and "<h3>verify" in reference  # the parser, rendered
    theorem = (out / "notebooks" / "theorem-1.html").read_text(encoding="utf-8")
    assert "<img" in theorem  # the notebook ran: its figures are on the page
