"""``recurrence conjecture`` on the command line: the table, sympy and LaTeX, ``--json``, ``--plot``."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from recurrence.cli import main
from recurrence.conjecture import data

SMALL = ["conjecture", "--spacing", "3", "--vmax", "2", "--t-wait", "1", "--max-sites", "9", "--quiet"]


def test_table_with_sympy_and_latex(capsys: pytest.CaptureFixture[str]) -> None:
    assert main([*SMALL, "--no-held-out"]) == 0
    out = capsys.readouterr().out
    assert "conjecture for booths every 3 sites, V_max = 2, t_wait = 1" in out
    assert "(0, 1/2]  1 " in out and "(1/2, 1)  1/(2ρ)" in out
    assert "Theorem 1: recovered exactly" in out
    assert "sympy: Piecewise((1, rho <= 1/2), (1/(2*rho), rho < 1), (0, Eq(rho, 1)))" in out
    assert "LaTeX: \\begin{cases}" in out


def test_json_with_held_out_checks(capsys: pytest.CaptureFixture[str]) -> None:
    assert main([*SMALL, "--json", "--large-sites", "30", "--samples", "2"]) == 0
    d = json.loads(capsys.readouterr().out)
    (b,) = d["branches"]
    assert d["held_out_rings"] == {"exhaustive": [12], "exhaustive_skipped": [], "sampled": 30, "samples": 2}
    assert [p["held_out"] for p in b["pieces"]] == ["confirmed on 2 rings", "confirmed on 2 rings",
                                                  "confirmed on 1 ring"]
    assert {c["verdict"] for c in b["held_out"]} == {"agrees"}
    assert b["known"]["verdict"] == "recovered exactly"


def test_rule_without_known_formula_says_so(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["conjecture", "--spacing", "2", "--vmax", "2", "--t-wait", "1", "--rule", "fi", "--max-sites", "8",
                 "--no-held-out", "--quiet"]) == 0
    assert "known formula: none (no known result for rule 'fi' with booths)" in capsys.readouterr().out


def test_plot_is_written(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "c.png"
    assert main([*SMALL, "--no-held-out", "--plot", str(out)]) == 0
    assert out.stat().st_size > 1000
    assert capsys.readouterr().err == f"wrote {out}\n"  # a message, not a result: on standard error


def test_a_run_beyond_the_time_cap_is_refused(monkeypatch: pytest.MonkeyPatch,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setattr(data, "CLASSES_PER_SECOND", 1)
    assert main([*SMALL, "--max-sites", "12"]) == 2
    err = capsys.readouterr().err
    assert "classes to explore, about" in err and "lower --max-sites" in err
