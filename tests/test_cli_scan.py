"""Tests of recurrence.cli.scan: the tidy table as text, CSV and JSON."""

from __future__ import annotations

import pytest

from recurrence.cli import main


def test_scan_compares_rules_side_by_side(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["scan", "--sites", "4", "--booths", "1", "--vmax", "2", "--t-wait", "0", "--rule", "tollbooth,fi",
            "--compare", "--quiet"]
    assert main(argv) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "N = 4, booths at [0], V_max = 2, t_wait = 0"
    assert lines[1].split() == ["n", "rho", "tollbooth", "<V>", "(ensemble)", "fi", "<V>", "(ensemble)"]
    # one car: 0 -> 2 -> 0 (b = 4, then 2), <V> = 2 under both rules; two cars: every state reaches a cycle of
    # period 2 on which each car moves one site a step (<V> = 1 under both rules); three cars: fi moves only
    # the car with the empty site ahead (1/3), the green wave moves the whole cluster one site (1); a full
    # ring stays
    assert [line.split() for line in lines[2:]] == [
        ["1", "1/4", "2", "2", "2", "2"], ["2", "1/2", "1", "1", "1", "1"], ["3", "3/4", "1", "1", "1/3", "1/3"],
        ["4", "1", "0", "0", "0", "0"]]
