"""Tests of recurrence.cli: the JSON contract, exit codes and one-line errors."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from recurrence.cli import main

EXAMPLE = ["--sites", "12", "--booths", "2", "--vmax", "3", "--t-wait", "2"]


def _json(capsys: pytest.CaptureFixture[str], argv: list[str]) -> dict[str, object]:
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)  # type: ignore[no-any-return]


def test_orbit_json_contract(capsys: pytest.CaptureFixture[str]) -> None:
    data = _json(capsys, ["orbit", *EXAMPLE, "--state", "[0]01110[1:1]00101", "--json"])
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
    assert _json(capsys, base) == _json(capsys, [*base, "--method", "floyd"])


def test_orbit_theorem_null_for_irregular_booths(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["orbit", "--sites", "6", "--booth-sites", "0,1", "--vmax", "2", "--t-wait", "1",
            "--state", "[1][0]1000", "--json"]
    assert _json(capsys, argv)["theorem"] is None


def test_theorem_json(capsys: pytest.CaptureFixture[str]) -> None:
    data = _json(capsys, ["theorem", "--vmax", "4", "--t-wait", "2", "--booth-density", "1/10",
                          "--density", "1/6", "--json"])
    assert data == {"case": "c", "critical_densities": {"rho_c1": "1/8", "rho_c2": "3/20",
                                                         "rho_c3": "1/5"},
                    "density": "1/6", "regime": "c3", "mean_speed": "5/3"}
    same = _json(capsys, ["theorem", "--vmax", "4", "--t-wait", "2", "--sites", "20",
                          "--booths", "2", "--json"])
    assert same["critical_densities"] == data["critical_densities"] and "mean_speed" not in same


ORBIT = ["orbit", "--vmax", "3", "--t-wait", "2"]


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        ([*ORBIT, "--sites", "12", "--booths", "5", "--state", "0"], "booth count 5 does not divide"),
        ([*ORBIT, "--sites", "4", "--booth-sites", "1,4", "--state", "0"],
         "booth site 4 is out of range 0..3"),
        ([*ORBIT, "--sites", "4", "--booth-sites", "1,1", "--state", "0"],
         "booth site 1 is given more than once"),
        (["orbit", "--vmax", "0", "--t-wait", "2", "--sites", "4", "--booths", "1", "--state", "0"],
         "vmax must be at least 1"),
        (["orbit", "--vmax", "1", "--t-wait", "-1", "--sites", "4", "--booths", "1", "--state", "0"],
         "t_wait must be at least 0"),
        ([*ORBIT, "--sites", "4", "--booths", "1", "--state", "[1]00"],
         "the state has 3 sites but the ring has 4"),
        ([*ORBIT, "--sites", "4", "--booths", "1", "--state", "1[1]00"],
         "site 0 is a booth and must be written in brackets"),
        ([*ORBIT, "--sites", "4", "--booths", "1", "--state", "[1:3]000"],
         "wait 3 is larger than t_wait = 2"),
        ([*ORBIT, "--sites", "4", "--booths", "1", "--state", "[0:1]000"],
         "site 0 is empty but carries a wait"),
        ([*ORBIT, "--sites", "4", "--state", "[1]000"], "one of the arguments --booths --booth-sites"),
        ([*ORBIT, "--sites", "4", "--booth-sites", "x", "--state", "0"], "comma-separated integers"),
        (["theorem", "--vmax", "3", "--t-wait", "1"], "give --booth-density P/Q"),
        (["theorem", "--vmax", "3", "--t-wait", "1", "--booth-density", "3/10"],
         "booth density must be 1/L"),
        (["theorem", "--vmax", "3", "--t-wait", "1", "--booth-density", "1/10", "--density", "2"],
         "density must be in (0, 1]"),
        (["theorem", "--vmax", "3", "--t-wait", "1", "--booth-density", "a/b"],
         "booth density must be a fraction"),
        (["nonsense"], "invalid choice"),
    ],
)
def test_bad_input_one_line_exit_2(
    capsys: pytest.CaptureFixture[str], argv: list[str], message: str
) -> None:
    assert main(argv) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert message in captured.err
    assert len(captured.err.strip().splitlines()) == 1
    assert "Traceback" not in captured.err


def test_python_dash_m() -> None:
    run = subprocess.run([sys.executable, "-m", "recurrence", "theorem", "--vmax", "2", "--t-wait",
                          "0", "--booth-density", "1/2", "--json"], capture_output=True, text=True)
    assert run.returncode == 0 and json.loads(run.stdout)["case"] == "a"


@pytest.mark.parametrize("argv", [
    ["orbit", *EXAMPLE, "--state", "[0]01110[1:1]00101", "--json"],
    ["states", *EXAMPLE, "--cars", "3", "--json", "--quiet", "--jobs", "1"],
    ["pattern", *EXAMPLE, "--pattern", "[1]01", "--cars", "3", "--json", "--quiet"],
    ["ensemble", *EXAMPLE, "--cars", "6", "--samples", "2", "--json", "--quiet"],
])
def test_every_json_spells_the_ring_one_way(capsys: pytest.CaptureFixture[str], argv: list[str]) -> None:
    data = _json(capsys, argv)
    assert data["ring"] == {"sites": 12, "booth_sites": [0, 6], "vmax": 3, "t_wait": 2, "rule": "tollbooth"}


# --- rules, rings without booths, per-booth waits --------------------------------------------------


@pytest.mark.parametrize("argv", [
    ["orbit", "--sites", "8", "--booths", "0", "--vmax", "2", "--t-wait", "0", "--state", "11001000", "--json"],
    ["states", "--sites", "8", "--booths", "0", "--vmax", "2", "--t-wait", "0", "--cars", "3", "--json", "--quiet"],
    ["ensemble", "--sites", "8", "--booths", "0", "--vmax", "2", "--t-wait", "0", "--cars", "3", "--samples", "2",
     "--json", "--quiet"],
    ["pattern", "--sites", "8", "--booth-sites", "", "--vmax", "2", "--t-wait", "0", "--pattern", "11",
     "--cars", "3", "--json", "--quiet"],
])
@pytest.mark.parametrize("rule", ["tollbooth", "fi"])
def test_rings_without_booths_on_every_rule(capsys: pytest.CaptureFixture[str], argv: list[str], rule: str) -> None:
    data = _json(capsys, [*argv, "--rule", rule])
    assert data["ring"] == {"sites": 8, "booth_sites": [], "vmax": 2, "t_wait": 0, "rule": rule}
    if "prediction" in data:
        # fi: Fukui–Ishibashi min(2, (1 - 3/8)/(3/8)) = 5/3; the paper's rule has no prediction without booths
        want = {"source": "Fukui–Ishibashi", "mean_speed": "5/3", "piece": None} if rule == "fi" else \
            {"source": None, "mean_speed": None, "piece": None, "none": "Theorem 1 needs booths"}
        assert data["prediction"] == want


def test_per_booth_waits_on_the_command_line(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["orbit", "--sites", "6", "--booth-sites", "3,0", "--vmax", "2", "--t-wait", "2,0",
            "--state", "[0]01[0]01", "--json"]
    data = _json(capsys, argv)
    assert data["ring"]["t_wait"] == [0, 2] and data["theorem"] is None  # waits in the order of the booths
    assert data["prediction"]["none"] == "Theorem 1 needs one t_wait for every booth"
    one = _json(capsys, ["orbit", *EXAMPLE[:-1], "2,2", "--state", "[0]01110[1:1]00101", "--json"])
    assert one == _json(capsys, ["orbit", *EXAMPLE, "--state", "[0]01110[1:1]00101", "--json"])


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




@pytest.mark.parametrize("argv", [
    ["states", "--sites", "12", "--booth-sites", "0,1,6,7", "--vmax", "3", "--t-wait", "1", "--cars", "6"],
    ["states", "--sites", "8", "--booths", "8", "--vmax", "2", "--t-wait", "2", "--cars", "5", "--jobs", "2"],
    ["pattern", "--sites", "9", "--booths", "3", "--vmax", "2", "--t-wait", "1", "--pattern", "[1]01"],
    ["verify", "--quick", "--store", "{store}", "--jobs", "1"],
], ids=["states-non-uniform", "states-every-site-a-booth", "pattern", "verify"])
def test_no_symmetry_prints_the_same_json(argv: list[str], capsys: pytest.CaptureFixture[str],
                                           tmp_path: pytest.TempPathFactory) -> None:
    outs = []
    for i, extra in enumerate([[], ["--no-symmetry"]]):
        args = [a.replace("{store}", str(tmp_path / f"s{i}.db")) for a in argv]  # type: ignore[operator]
        code = main([*args, *extra, "--json", "--quiet"])
        outs.append((code, json.loads(capsys.readouterr().out)))
    assert outs[0] == outs[1]


def test_states_lists_rotations_of_an_attractor_once(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["states", "--sites", "6", "--booths", "2", "--vmax", "2", "--t-wait", "1", "--cars", "4", "--quiet"]
    assert main([*argv, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert [(a["period"], a["basin_size"], a["rotations"]) for a in data["attractors"]] == [(2, 13, 2), (2, 15, 1)]
    assert data["attractor_count"] == 3 and data["states"] == 2 * 13 + 15
    assert main(argv) == 0
    assert "attractors: 3, 2 up to rotation" in capsys.readouterr().out


IRREGULAR = ["--sites", "12", "--booth-sites", "6,0", "--vmax", "2", "--t-wait", "1,2", "--rule", "fi"]


@pytest.mark.parametrize("argv", [
    ["orbit", *IRREGULAR, "--state", "[1:2]00000[1:1]00000"],
    ["states", *IRREGULAR, "--cars", "3", "--quiet", "--jobs", "1"],
    ["pattern", *IRREGULAR, "--pattern", "[1]01", "--cars", "3", "--quiet"],
    ["ensemble", *IRREGULAR, "--cars", "3", "--samples", "2", "--weighting", "placement", "--quiet"],
])
def test_every_text_report_names_the_waits_and_the_rule(capsys: pytest.CaptureFixture[str], argv: list[str]) -> None:
    assert main(argv) == 0
    head = capsys.readouterr().out.splitlines()[0]
    # booth 0 waits 2 and booth 6 waits 1, listed in the order of the sorted booth sites
    assert "t_wait = [2, 1]" in head and "rule fi" in head


def test_states_without_cars_prints_no_python_none(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["states", "--sites", "6", "--booths", "2", "--vmax", "2", "--t-wait", "1", "--cars", "0",
                 "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "None" not in out and "ensemble <V> = -;" in out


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


def test_every_option_has_help_text() -> None:
    import argparse

    from recurrence.cli import build_parser

    missing: list[str] = []

    def walk(parser: argparse.ArgumentParser, path: str) -> None:
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for name, sub in action.choices.items():
                    walk(sub, f"{path} {name}")
            elif action.option_strings and not action.help:
                missing.append(f"{path} {action.option_strings[-1]}")

    walk(build_parser(), "recurrence")
    assert missing == []


@pytest.mark.parametrize("booths", [["--booths", "0"], ["--booth-sites", ""]])
def test_a_ring_without_booths_needs_no_t_wait(capsys: pytest.CaptureFixture[str], booths: list[str]) -> None:
    argv = ["states", "--sites", "8", *booths, "--vmax", "2", "--cars", "3", "--rule", "fi", "--json", "--quiet"]
    assert _json(capsys, argv)["ring"] == {"sites": 8, "booth_sites": [], "vmax": 2, "t_wait": 0, "rule": "fi"}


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


class _ClosedPipe:
    """A standard output whose reader went away."""

    def write(self, text: str) -> int:
        raise BrokenPipeError(32, "Broken pipe")

    def flush(self) -> None:
        raise BrokenPipeError(32, "Broken pipe")


FAILING = ["verify", "--max-sites", "5", "--vmax", "2", "--t-wait", "1", "--claims", "lemma2", "--jobs", "1"]


def test_a_closed_pipe_keeps_a_failing_verdicts_exit_code(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                          capsys: pytest.CaptureFixture[str]) -> None:
    store = str(tmp_path / "r.sqlite")
    assert main([*FAILING, "--store", store]) == 1
    capsys.readouterr()
    monkeypatch.setattr("sys.stdout", _ClosedPipe())
    assert main([*FAILING, "--store", store, "--from-store"]) == 1
    assert main([*FAILING, "--store", store, "--from-store", "--json"]) == 1
    assert capsys.readouterr().err == ""


def test_a_closed_pipe_in_a_real_process(tmp_path: Path) -> None:
    store = str(tmp_path / "r.sqlite")
    assert main([*FAILING, "--store", store, "--json"]) == 1
    read, write = os.pipe()
    os.close(read)  # `| true`: the reader is gone before anything is written
    try:
        done = subprocess.run([sys.executable, "-m", "recurrence", *FAILING, "--store", store, "--from-store"],
                              stdout=write, stderr=subprocess.PIPE, text=True, timeout=120,
                              env={**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])})
    finally:
        os.close(write)
    assert (done.returncode, done.stderr) == (1, "")
