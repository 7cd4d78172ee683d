"""``recurrence prove``: the one-line answer, the witness's replay command, the JSON; --recurrent with a
certificate written, --check-certificate valid and invalid."""

from __future__ import annotations

import json
import shlex
from pathlib import Path

import pytest

from recurrence.allsizes.certificate import read_certificate
from recurrence.allsizes.image import MAX_STEPS
from recurrence.cli import main
from recurrence.cli.prove import MAX_STEPS_OPTION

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


RULE184 = ["prove", "--recurrent", "--booths", "0", "--vmax", "1", "--rule", "fi", "--pattern", "1100"]


def test_recurrent_proof_writes_a_certificate_that_checks(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "c.json"
    assert main([*RULE184, "--certificate", str(path)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[:3] == ["family: no booths, V_max = 1, rule fi (the ring of K blocks has N = K sites)",
                       "question: 1100 never in a recurrent state", "answer: proved for every K ≥ 1"]
    assert out[-2] == f"  certificate written to {path}" and out[-1].startswith("graph: 24 nodes, 48 edges; ")
    assert read_certificate(path).window == 4
    assert main(["prove", "--check-certificate", str(path)]) == 0
    assert capsys.readouterr().out.startswith("valid: no closed walk of positive weight (24 nodes, 48 edges)")
    assert [p.name for p in tmp_path.iterdir()] == ["c.json"]


def test_recurrent_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "c.json"
    assert main([*RULE184, "--json", "--certificate", str(path)]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["status"] == "proved" and d["certificate"] == str(path) and d["window"] == 4
    assert d["occurs_for"] == {"finite": [], "progressions": []}
    assert d["certificate_record"]["phi"] == {"0|1100": "1"}


def test_an_invalid_certificate_shows_its_cycle(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "c.json"
    assert main([*RULE184, "--certificate", str(path)]) == 0
    path.write_text(path.read_text().replace('"0|1100": "1"', '"0|1100": "1/2"'))
    capsys.readouterr()
    assert main(["prove", "--check-certificate", str(path)]) == 1
    out = capsys.readouterr().out
    assert out.startswith("invalid: Delta Phi + pattern runs - mu * slack = 1/2 > 0 on a closed walk of 4 sites")
    assert main(["prove", "--check-certificate", str(path), "--json"]) == 1
    d = json.loads(capsys.readouterr().out)
    assert d["valid"] is False and d["weight"] == "1/2" and d["witness"]["ring"]["sites"] == 4


@pytest.mark.parametrize(("old", "new", "words"), [
    ('"window": 4', '"window": 4.0', "window must be an integer"),
    ('"mu": "0"', '"mu": "0.0"', "mu must be a fraction string"),
    ('"0|1100"', '"0|11000"', "exactly 4 site tokens"),
    ('"count": "runs"', '"count": "runs", "count": "all"', "names the key 'count' twice"),
    ("}\n}", "}", "not valid JSON"),
])
def test_tampered_certificate_is_one_line_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                 old: str, new: str, words: str) -> None:
    path = tmp_path / "c.json"
    assert main([*RULE184, "--certificate", str(path)]) == 0
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new))
    capsys.readouterr()
    assert main(["prove", "--check-certificate", str(path)]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1 and words in err


def test_unknown_writes_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "c.json"
    argv = ["prove", "--recurrent", "--booths", "0", "--vmax", "1", "--pattern", "11", "--max-window", "2",
            "--certificate", str(path)]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "answer: unknown: nothing found up to window 2: no potential exists with window 1-2" in out
    assert "no certificate: nothing written" in out and not path.exists()
