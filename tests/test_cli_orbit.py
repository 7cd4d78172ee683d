"""Tests of recurrence.cli.orbit: one orbit, its text report and its JSON."""

from __future__ import annotations

import pytest

from recurrence.cli import main
from recurrence.model import Ring, parse_state
from recurrence.orbits import analyze_orbit
from tests.cli_runs import EXAMPLE, run_json


def test_orbit_json_contract(capsys: pytest.CaptureFixture[str]) -> None:
    data = run_json(capsys, ["orbit", *EXAMPLE, "--state", "[0]01110[1:1]00101", "--json"])
    assert {k: data[k] for k in ("transient", "period", "cars")} == \
        {"transient": 2, "period": 3, "cars": 6}
    assert (data["density"], data["mean_speed"], data["flux"], data["theorem"]) == \
        ("1/2", "2/3", "1/3", "2/3")
    assert data["booth_throughput"] == {"0": "1/3", "6": "1/3"}


def test_orbit_paper_example_text(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["orbit", "--sites", "10", "--booth-sites", "7", "--vmax", "2", "--t-wait", "0",
            "--state", "1100101[1]00", "--diagram"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "<V> = 1, flux J = 1/2" in out
    assert "cycle: 0101010[1]01 -> 1010101[0]10" in out
    assert " 6  0101010[1]01      5 <- cycle" in out


def test_orbit_floyd_equals_brent(capsys: pytest.CaptureFixture[str]) -> None:
    base = ["orbit", *EXAMPLE, "--state", "[0]01110[1:1]00101", "--json"]
    assert run_json(capsys, base) == run_json(capsys, [*base, "--method", "floyd"])


def test_orbit_theorem_null_for_irregular_booths(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["orbit", "--sites", "6", "--booth-sites", "0,1", "--vmax", "2", "--t-wait", "1",
            "--state", "[1][0]1000", "--json"]
    assert run_json(capsys, argv)["theorem"] is None


def test_per_booth_waits_on_the_command_line(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["orbit", "--sites", "6", "--booth-sites", "3,0", "--vmax", "2", "--t-wait", "2,0",
            "--state", "[0]01[0]01", "--json"]
    data = run_json(capsys, argv)
    assert data["ring"]["t_wait"] == [0, 2] and data["theorem"] is None  # waits in the order of the booths
    assert data["prediction"]["none"] == "Theorem 1 needs one t_wait for every booth"
    one = run_json(capsys, ["orbit", *EXAMPLE[:-1], "2,2", "--state", "[0]01110[1:1]00101", "--json"])
    assert one == run_json(capsys, ["orbit", *EXAMPLE, "--state", "[0]01110[1:1]00101", "--json"])


def test_a_ring_with_booths_needs_a_t_wait(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["orbit", "--sites", "8", "--booths", "2", "--vmax", "2", "--state", "11001000"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.endswith("required for a ring with booths: --t-wait")


def test_orbit_reads_a_wait_of_the_largest_t_wait(capsys: pytest.CaptureFixture[str]) -> None:
    big = str(2**62)
    argv = ["orbit", "--sites", "2", "--booths", "1", "--vmax", "1", "--t-wait", big, "--state", f"[1:{big}]1",
            "--max-steps", "3"]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "larger than t_wait" not in err and "no cycle found within the step limit of 3 steps" in err


def test_orbit_json_is_the_orbit_record_with_the_commands_extras(capsys: pytest.CaptureFixture[str]) -> None:
    data = run_json(capsys, ["orbit", *EXAMPLE, "--state", "[0]01110[1:1]00101", "--json", "--diagram"])
    ring = Ring.uniform(12, 2, vmax=3, t_wait=2)
    record = analyze_orbit(ring, parse_state(ring, "[0]01110[1:1]00101")).to_dict(exact=True)
    assert {k: data[k] for k in record} == record
    assert set(data) - set(record) == {"theorem", "prediction", "diagram"}
