"""Tests of recurrence.verify.prune and ``recurrence verify --prune``: a store of earlier code keeps working (its
rows are recomputed once), and pruning removes exactly the rows no current fingerprint reads."""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path

import pytest

from recurrence.cli import main
from recurrence.verify import Grid, SampledGrid, verify, verify_sampled

GRID = Grid(max_sites=4, vmax=(1, 2), t_wait=(0, 1))
SAMPLED = SampledGrid(sites=(20,), spacing=(5,), vmax=(2,), t_wait=(1,), samples=2)
CLAIMS = ["theorem1", "lemma2"]


OLDER = "CASE substr(fingerprint, 1, 1) WHEN '0' THEN '1' ELSE '0' END || substr(fingerprint, 2)"
"""Another fingerprint for every row: its first digit changed (to 1 where it was 0, else to 0)."""


def _age(path: Path, where: str = "1=1", fingerprint: str = OLDER) -> int:
    """Make rows look computed by earlier code: their fingerprint (column and record) changed."""
    with sqlite3.connect(path) as db:
        rows = db.execute(f"SELECT rowid, record, {fingerprint} FROM claim_results WHERE {where}").fetchall()
        for rowid, record, new in rows:
            data = json.loads(record)
            data["fingerprint"] = new
            db.execute("UPDATE claim_results SET fingerprint = ?, record = ? WHERE rowid = ?",
                       (new, json.dumps(data), rowid))
    return len(rows)


def _count(path: Path) -> int:
    with sqlite3.connect(path) as db:
        return int(db.execute("SELECT COUNT(*) FROM claim_results").fetchone()[0])


def _prune(capsys: pytest.CaptureFixture[str], path: Path, *extra: str) -> dict[str, int]:
    assert main(["verify", "--prune", "--store", str(path), "--json", *extra]) == 0
    return json.loads(capsys.readouterr().out)  # type: ignore[no-any-return]


def test_a_store_of_earlier_code_is_recomputed_once_then_pruned(tmp_path: Path,
                                                                 capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "s.sqlite"
    fresh = verify(GRID, CLAIMS).to_dict()
    verify(GRID, CLAIMS, store=path)
    old = _age(path)
    assert verify(GRID, CLAIMS, store=path, from_store=True)["theorem1"].status == "unchecked"  # never read
    assert verify(GRID, CLAIMS, store=path).to_dict() == fresh  # recomputed
    assert _count(path) == 2 * old
    assert _prune(capsys, path) == {"removed": old, "kept": old, "unknown_claims": 0}
    assert _count(path) == old and verify(GRID, CLAIMS, store=path, from_store=True).to_dict() == fresh
    assert _prune(capsys, path) == {"removed": 0, "kept": old, "unknown_claims": 0}


def test_pruning_sampled_rows_keeps_every_parameter_set_of_the_current_code(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "s.sqlite"
    verify_sampled(SAMPLED, CLAIMS, store=path)
    other = SampledGrid(sites=(20,), spacing=(5,), vmax=(2,), t_wait=(1,), samples=2, seed=7)
    verify_sampled(other, CLAIMS, store=path)
    rows = _count(path)
    key = other.key()
    old = _age(path, f"fingerprint LIKE '%{key}'", "substr(fingerprint, 1, length(fingerprint) - 1) || 'x'")
    assert 0 < old < rows
    assert _prune(capsys, path) == {"removed": old, "kept": rows - old, "unknown_claims": 0}
    assert verify_sampled(SAMPLED, CLAIMS, store=path, from_store=True)["theorem1"].status == "no counterexample"


def test_rows_of_claims_not_in_the_run_are_kept_and_counted(tmp_path: Path,
                                                            capsys: pytest.CaptureFixture[str]) -> None:
    mine = tmp_path / "mine.py"
    mine.write_text("from recurrence import Claim\nc = Claim('mine', 'q', 'p', lambda ring, cars: True, "
                    "lambda sector: None)\n")
    path = tmp_path / "s.sqlite"
    assert main(["verify", "--quiet", "--jobs", "1", "--max-sites", "3", "--claims-from", str(mine),
                 "--store", str(path)]) == 0
    capsys.readouterr()
    rows = _count(path)
    assert _prune(capsys, path) == {"removed": 0, "kept": 0, "unknown_claims": rows}
    _age(path)
    assert _prune(capsys, path, "--claims-from", str(mine)) == {"removed": rows, "kept": 0, "unknown_claims": 0}
    assert main(["verify", "--prune", "--store", str(path)]) == 0
    assert capsys.readouterr().out.startswith("removed 0 rows that no current fingerprint reads")


@pytest.mark.parametrize(("extra", "message"), [
    (["--from-store"], "--from-store does not apply to --prune"),
    (["--store", "{missing}"], "there is no results store at"),
])
def test_prune_refusals(tmp_path: Path, capsys: pytest.CaptureFixture[str], extra: list[str], message: str) -> None:
    argv = ["verify", "--prune", "--store", str(tmp_path / "s.sqlite"),
            *[a.replace("{missing}", str(tmp_path / "missing.sqlite")) for a in extra]]
    (tmp_path / "s.sqlite").touch()
    assert main(argv) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "missing.sqlite").exists()
