"""The ``prove`` subcommand: --recurrent with a certificate written, --check-certificate valid and invalid."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from recurrence.allsizes.certificate import read_certificate
from recurrence.cli import main

RULE184 = ["prove", "--recurrent", "--booths", "0", "--vmax", "1", "--rule", "fi", "--pattern", "1100"]


def test_recurrent_proof_writes_a_certificate_that_checks(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "c.json"
    assert main([*RULE184, "--certificate", str(path)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[1] == "proved for every K ≥ 1" and out[-1] == f"  certificate written to {path}"
    assert read_certificate(path).window == 4
    assert main(["prove", "--check-certificate", str(path)]) == 0
    assert capsys.readouterr().out.startswith("valid: no closed walk of positive weight (24 nodes, 48 edges)")
    assert [p.name for p in tmp_path.iterdir()] == ["c.json"]


def test_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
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
    assert "unknown: nothing found up to window 2: no potential exists with window 1-2" in out
    assert "no certificate: nothing written" in out and not path.exists()


def test_verify_all_sizes(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["verify", "--all-sizes", "--claims", "lemma3", "--spacing", "1", "--vmax", "2", "--t-wait", "0",
            "--max-sites", "4"]
    assert main(argv) == 1
    out = capsys.readouterr().out.splitlines()
    assert out[1].split() == ["lemma3", "1", "2", "0", "fails:", "N", "=", "4,", "n", "=", "2,", "[0][0][1][1]",
                              "(rho", "<=", "1/2", "but", "sites", "2", "and", "3", "form", "a", "cluster)"]
