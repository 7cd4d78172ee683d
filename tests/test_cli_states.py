"""Tests of recurrence.cli.states: the whole state space of one ring, as text and JSON."""

from __future__ import annotations

import json

import pytest

from recurrence.cli import main
from recurrence.exploration import analyze_state_space
from recurrence.model import Ring
from tests.cli_runs import EXAMPLE, run_json


def test_states_lists_rotations_of_an_attractor_once(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["states", "--sites", "6", "--booths", "2", "--vmax", "2", "--t-wait", "1", "--cars", "4", "--quiet"]
    assert main([*argv, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    classes = data["attractor_classes"]
    assert [(a["period"], a["basin_size"], a["rotations"]) for a in classes] == [(2, 13, 2), (2, 15, 1)]
    assert len(data["attractors"]) == 3 and data["size"] == 2 * 13 + 15
    assert main(argv) == 0
    assert "attractors: 3, 2 up to rotation" in capsys.readouterr().out


def test_states_without_cars_prints_no_python_none(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["states", "--sites", "6", "--booths", "2", "--vmax", "2", "--t-wait", "1", "--cars", "0",
                 "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "None" not in out and "ensemble <V> = -;" in out


@pytest.mark.parametrize("booths", [["--booths", "0"], ["--booth-sites", ""]])
def test_a_ring_without_booths_needs_no_t_wait(capsys: pytest.CaptureFixture[str], booths: list[str]) -> None:
    argv = ["states", "--sites", "8", *booths, "--vmax", "2", "--cars", "3", "--rule", "fi", "--json", "--quiet"]
    assert run_json(capsys, argv)["ring"] == {"sites": 8, "booth_sites": [], "vmax": 2, "t_wait": 0, "rule": "fi"}


def test_states_json_is_the_state_space_record_with_the_commands_extras(capsys: pytest.CaptureFixture[str]) -> None:
    data = run_json(capsys, ["states", *EXAMPLE, "--cars", "6", "--json", "--quiet"])
    space = analyze_state_space(Ring.uniform(12, 2, vmax=3, t_wait=2), 6)
    assert {k: data[k] for k in space.to_dict(exact=True)} == space.to_dict(exact=True)
    assert set(data) - set(space.to_dict(exact=True)) == {"attractor_classes", "theorem", "prediction"}
    assert data["size"] == 3612 and data["image_sizes"][0] == 3612
    classes = data["attractor_classes"]
    assert data["recurrent"] == data["image_sizes"][-1] == sum(a["period"] * a["rotations"] for a in classes)
    assert data["ensemble_mean_speed"] == data["theorem"] == "2/3"
    assert sum(a["basin_size"] * a["rotations"] for a in classes) == 3612
    assert len(data["attractors"]) == sum(a["rotations"] for a in classes) == 9
