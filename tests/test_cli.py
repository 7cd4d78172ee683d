"""Tests of recurrence.cli, the door of the command line: exit codes, one-line errors, the help, the ring
spelled one way in every command's JSON, and a closed standard output."""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from recurrence.cli import build_parser, main
from tests.cli_runs import EXAMPLE, run_json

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
    data = run_json(capsys, argv)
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
    data = run_json(capsys, [*argv, "--rule", rule])
    assert data["ring"] == {"sites": 8, "booth_sites": [], "vmax": 2, "t_wait": 0, "rule": rule}
    if "prediction" in data:
        # fi: Fukui–Ishibashi min(2, (1 - 3/8)/(3/8)) = 5/3; the paper's rule has no prediction without booths
        want = {"source": "Fukui–Ishibashi", "mean_speed": "5/3", "piece": None} if rule == "fi" else \
            {"source": None, "mean_speed": None, "piece": None, "none": "Theorem 1 needs booths"}
        assert data["prediction"] == want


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


def _parsers(parser: argparse.ArgumentParser) -> Iterator[argparse.ArgumentParser]:
    yield parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                yield from _parsers(sub)


def test_every_help_is_plain_text() -> None:
    helps = [p.format_help() for p in _parsers(build_parser())]
    assert len(helps) > 15
    assert [h.splitlines()[0] for h in helps if "``" in h or ":func:" in h or ":mod:" in h] == []


def test_python_dash_m_help_names_the_model_and_the_json_rule() -> None:
    run = subprocess.run([sys.executable, "-m", "recurrence", "--help"], capture_output=True, text=True,
                         env={**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])})
    assert run.returncode == 0 and "tollbooth" in run.stdout and '"p/q"' in run.stdout


def test_nothing_else_in_the_package_imports_the_command_line() -> None:
    grimp = pytest.importorskip("grimp")
    graph = grimp.build_graph("recurrence")
    outside = {m for m in graph.find_modules_that_directly_import("recurrence.cli")
               if not m.startswith("recurrence.cli")} | {
        m for c in graph.find_descendants("recurrence.cli")
        for m in graph.find_modules_that_directly_import(c) if not m.startswith("recurrence.cli")}
    assert outside == {"recurrence.__main__"}
