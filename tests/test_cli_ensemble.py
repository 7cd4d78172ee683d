"""Tests of recurrence.cli.ensemble: the ensemble of random states and its finite-size scan."""

from __future__ import annotations

import pytest

from recurrence.cli import main


def test_ensemble_scan_names_its_rule(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["ensemble", "--sites", "20", "--booths", "2", "--vmax", "2", "--t-wait", "1", "--scan", "20",
            "--density", "1/2", "--samples", "1", "--rule", "fi", "--quiet"]
    assert main(argv) == 0
    assert "rule fi" in capsys.readouterr().out.splitlines()[0]


def test_ensemble_scan_without_booths_says_why(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["ensemble", "--sites", "20", "--booths", "0", "--vmax", "2", "--t-wait", "1", "--scan", "20",
            "--density", "1/4", "--samples", "1", "--rule", "fi", "--quiet"]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "--scan needs at least one booth" in err and len(err.strip().splitlines()) == 1
