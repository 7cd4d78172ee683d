"""Tests of recurrence.cli.theorem: Theorem 1 evaluated, as text and JSON."""

from __future__ import annotations

import pytest

from tests.cli_runs import run_json


def test_theorem_json(capsys: pytest.CaptureFixture[str]) -> None:
    data = run_json(capsys, ["theorem", "--vmax", "4", "--t-wait", "2", "--booth-density", "1/10",
                          "--density", "1/6", "--json"])
    assert data == {"case": "c", "critical_densities": {"rho_c1": "1/8", "rho_c2": "3/20",
                                                         "rho_c3": "1/5"},
                    "density": "1/6", "regime": "c3", "mean_speed": "5/3"}
    same = run_json(capsys, ["theorem", "--vmax", "4", "--t-wait", "2", "--sites", "20",
                          "--booths", "2", "--json"])
    assert same["critical_densities"] == data["critical_densities"] and "mean_speed" not in same
