"""Tests of recurrence.verify.report: witness files written safely and named by what they hold, text escaped."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from recurrence.cli import main
from recurrence.model import Ring, parse_state
from recurrence.records import Witness
from recurrence.verify.witness_files import witness_file

ALWAYS = """
from recurrence import Claim

def _check(sector):
    return sector.witness(0, "the first state of the sector")

always = Claim("always", "q", "p", applies=lambda ring, cars: cars == 1, check=_check, rules=("tollbooth", "fi"))
"""

BIG = ["--sampled", "--sites", "120", "--spacing", "10", "--vmax", "2", "--t-wait", "1", "--samples", "2",
       "--density", "1/120"]
"""A sampled run whose witness state (120 sites) is written to a file."""


def _always(capsys: pytest.CaptureFixture[str], tmp_path: Path, *extra: str) -> tuple[int, str, str]:
    claims = tmp_path / "always.py"
    claims.write_text(ALWAYS)
    code = main(["verify", "--quiet", "--jobs", "1", *BIG, "--claims-from", str(claims),
                 "--store", str(tmp_path / "s.sqlite"), *extra])
    out, err = capsys.readouterr()
    return code, out, err


def _written(out: str) -> Path:
    return Path(next(line.split("written to ")[1] for line in out.splitlines() if "written to" in line))


def _state(path: Path) -> str:
    return "".join(line for line in path.read_text().splitlines() if not line.startswith("#"))


def test_a_witness_file_replaces_a_link_of_its_name_and_leaves_its_target(capsys: pytest.CaptureFixture[str],
                                                                          tmp_path: Path) -> None:
    code, out, _ = _always(capsys, tmp_path)
    path = _written(out)
    assert code == 1 and path.parent == tmp_path / "witnesses"
    victim = tmp_path / "victim.txt"
    victim.write_text("precious\n")
    path.unlink()
    path.symlink_to(victim)  # the predictable name now points at another file
    code, out, _ = _always(capsys, tmp_path)
    assert code == 1 and _written(out) == path
    assert victim.read_text() == "precious\n" and not path.is_symlink() and _state(path)


def test_a_witness_folder_that_is_a_link_is_refused(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (tmp_path / "witnesses").symlink_to(elsewhere)
    code, out, err = _always(capsys, tmp_path)
    assert code == 2 and out == "" and "not a directory" in err and len(err.strip().splitlines()) == 1
    assert list(elsewhere.iterdir()) == []


def test_a_plain_file_named_witnesses_is_one_line(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    (tmp_path / "witnesses").write_text("mine\n")
    code, out, err = _always(capsys, tmp_path)
    assert code == 2 and out == "" and "witnesses: it is not a directory" in err
    assert len(err.strip().splitlines()) == 1 and (tmp_path / "witnesses").read_text() == "mine\n"
    assert not (tmp_path / "s.sqlite").exists()  # refused before computing


@pytest.mark.parametrize("other", [["--rule", "fi"], ["--seed", "1"]])
def test_witness_files_of_other_runs_have_other_names(capsys: pytest.CaptureFixture[str], tmp_path: Path,
                                                      other: list[str]) -> None:
    code, out, _ = _always(capsys, tmp_path, "--json")
    first = json.loads(out)["claims"]["always"]["witness"]["state"]
    code, out, _ = _always(capsys, tmp_path)
    path = _written(out)
    assert code == 1 and _state(path) == first
    code, out, _ = _always(capsys, tmp_path, *other)
    assert code == 1 and _written(out) != path
    assert _state(path) == first  # the first run's printed replay command still points at its own state


def test_a_witness_note_cannot_add_a_line_to_its_file(tmp_path: Path) -> None:
    ring = Ring.uniform(5, 1, vmax=2, t_wait=1)
    w = Witness(ring, 3, parse_state(ring, "[1]0101"), "blocked\n[1]1100\x1b[2J")
    path = witness_file(w, "lemma2", tmp_path)
    lines = path.read_text().splitlines()
    assert len(lines) == 3 and lines[-1] == "[1]0101" and "\x1b" not in path.read_text()
    assert os.listdir(tmp_path) == [path.name]  # no temporary file left


HOSTILE = "\x1b[2J\x1b]0;title\x07\rback\u202e\x9b"
"""A screen clear, a window title, a carriage return, a right-to-left override and a C1 control."""

NOISY = f"""
from recurrence import Claim

def _check(sector):
    return sector.witness(0, {HOSTILE!r})

noisy = Claim("noisy", {HOSTILE!r}, {HOSTILE!r}, applies=lambda ring, cars: cars == 1, check=_check,
              hypothesis={HOSTILE!r})
quiet = Claim("quiet", "q", "p", applies=lambda ring, cars: False, check=lambda sector: None,
              hypothesis={HOSTILE!r})
"""


def _controls(text: str) -> list[str]:
    import unicodedata

    return [c for c in text if unicodedata.category(c).startswith("C") and c != "\n"]


@pytest.mark.parametrize("how", [[], ["--from-store"], ["--list-claims"], ["--sampled"]])
def test_control_characters_from_a_claims_file_or_a_store_are_escaped(capsys: pytest.CaptureFixture[str],
                                                                      tmp_path: Path, how: list[str]) -> None:
    claims, store, report = tmp_path / "noisy.py", tmp_path / "s.sqlite", tmp_path / "r.md"
    claims.write_text(NOISY)
    grid = (["--sites", "10", "--spacing", "5", "--samples", "2", "--vmax", "2", "--t-wait", "1"]
            if "--sampled" in how else ["--max-sites", "3", "--vmax", "2", "--t-wait", "1"])
    argv = ["verify", "--quiet", "--jobs", "1", *grid, "--claims-from", str(claims), "--store", str(store)]
    if "--from-store" in how:
        assert main(argv) == 1
        capsys.readouterr()
    code = main([*argv, *how] + ([] if "--list-claims" in how else ["--report", str(report)]))
    out, err = capsys.readouterr()
    assert code == (0 if "--list-claims" in how else 1) and err == "" and "x1b[2J" in out
    assert _controls(out) == []
    if "--list-claims" not in how:
        assert _controls(report.read_text()) == [] and "x1b[2J" in report.read_text()


def test_a_note_written_into_a_store_is_escaped(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    import sqlite3

    store = tmp_path / "s.sqlite"
    argv = ["verify", "--quiet", "--jobs", "1", "--max-sites", "5", "--vmax", "2", "--t-wait", "1", "--claims",
            "lemma2", "--store", str(store)]
    assert main(argv) == 1
    capsys.readouterr()
    with sqlite3.connect(store) as db:
        for claim, fingerprint, record in db.execute("SELECT claim, fingerprint, record FROM claim_results").fetchall():
            data = json.loads(record)
            for o in data["outcomes"]:
                if o["witness"] is not None:
                    o["witness"]["note"] = HOSTILE
            db.execute("UPDATE claim_results SET record = ? WHERE claim = ? AND fingerprint = ? AND record = ?",
                       (json.dumps(data), claim, fingerprint, record))
    db.close()
    assert main([*argv, "--from-store"]) == 1
    out, err = capsys.readouterr()
    assert "x1b[2J" in out and _controls(out) == [] and err == ""


def test_an_error_line_escapes_what_a_claim_raised(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    claims = tmp_path / "raises.py"
    claims.write_text("from recurrence import Claim\n"
                      f"def _check(sector):\n    raise ValueError({HOSTILE + chr(10) + 'second line'!r})\n"
                      "bad = Claim('bad', 'q', 'p', applies=lambda ring, cars: True, check=_check)\n")
    code = main(["verify", "--quiet", "--jobs", "1", "--max-sites", "2", "--claims-from", str(claims),
                 "--store", str(tmp_path / "s.sqlite")])
    err = capsys.readouterr().err
    assert code == 2 and len(err.splitlines()) == 1 and _controls(err) == [] and "x1b[2J" in err
