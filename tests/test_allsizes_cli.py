"""``recurrence prove``: the one-line answer, the witness's replay command, the JSON."""

from __future__ import annotations

import json
import shlex

import pytest

from recurrence.allsizes.cli import MAX_STEPS_OPTION
from recurrence.allsizes.image import MAX_STEPS
from recurrence.cli import main

PROVE = ["prove", "--pattern", "[1]01", "--steps", "2", "--spacing", "2", "--vmax", "2", "--t-wait", "1"]


def test_occurs_with_a_replayable_witness(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(PROVE) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[2] == "answer: occurs for every K ≥ 1"
    assert out[3].startswith("smallest witness: K = 1 (N = 2, 1 car), x = [0]1: T^2(x) = [1]0 shows [1]01")
    replay = shlex.split(out[4].split("replay: ")[1])
    assert main(replay[1:]) == 0
    diagram = capsys.readouterr().out.splitlines()
    row = next(line for line in diagram if line.split()[:1] == ["2"])
    assert row.split()[1:3] == ["[1]", "0"]  # T^2(x) in the diagram's row 2
    assert out[5].startswith("graph: ")


def test_proved(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["prove", "--pattern", "1100", "--steps", "1", "--booths", "0", "--vmax", "1", "--rule", "fi"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[2] == "answer: proved for every K ≥ 1" and len(out) == 4


def test_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert main([*PROVE, "--pattern", "0[0]", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["status"] == "occurs" and d["patterns"] == ["[1]01", "0[0]"]
    assert d["occurs_for"] == {"finite": [], "progressions": [{"from": 1, "mod": 1, "residue": 0}]}
    assert d["witness"]["steps"] == 2 and d["witness"]["state"] == "[0]1"
    assert set(d["graph"]) == {"nodes", "edges"} and d["certificate"] is None
    assert d["replay"].startswith("recurrence orbit --sites 2 --booths 1")


def test_the_option_allows_the_steps_the_engine_does() -> None:
    assert MAX_STEPS_OPTION == MAX_STEPS
