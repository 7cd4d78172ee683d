"""Tests of recurrence.verify, recurrence.store and ``recurrence verify``: verdicts, resumption, errors."""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

from recurrence.cli import main
from recurrence.store import ResultStore, StoreError
from recurrence.verify import ENGINE_VERSION, Grid, run_sweep, verdicts

SMALL = Grid(max_sites=6, vmax=(1, 2, 3), t_wait=(0, 1, 2), max_states=5000)


def _verdict_json(records: list[dict[str, Any]]) -> dict[str, Any]:
    return {k: v.as_json() for k, v in verdicts(records).items()}


def _sweep(path: Path, **kw: Any) -> dict[str, Any]:
    with ResultStore(path, ENGINE_VERSION) as store:
        return _verdict_json(run_sweep(SMALL, store, **kw))


def test_jobs_one_two_and_dask_agree(tmp_path: Path) -> None:
    one = _sweep(tmp_path / "1.sqlite", jobs=1)
    two = _sweep(tmp_path / "2.sqlite", jobs=2)
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        dask = _sweep(tmp_path / "d.sqlite", scheduler=cluster.scheduler_address)
    assert one == two == dask
    assert one["lemma2"]["failed"] > 0 and one["theorem1"]["failed"] == 0


def test_rerun_recomputes_nothing(tmp_path: Path) -> None:
    path = tmp_path / "s.sqlite"
    first = _sweep(path)
    runs = _runs(path)
    assert _sweep(path) == first and _runs(path) == runs


def _runs(path: Path) -> dict[tuple[Any, ...], str]:
    with sqlite3.connect(path) as db:
        rows = db.execute("SELECT sites, booths, vmax, t_wait, record FROM results").fetchall()
    return {r[:4]: json.loads(r[4])["run"] for r in rows}


def test_killed_sweep_resumes(tmp_path: Path) -> None:
    store = tmp_path / "k.sqlite"
    argv = ["verify", "--max-sites", "10", "--max-states", "20000", "--jobs", "1", "--quiet",
            "--store", str(store)]
    proc = subprocess.Popen([sys.executable, "-m", "recurrence", *argv],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while time.time() < deadline and len(_runs_if_any(store)) < 40:
        time.sleep(0.2)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    before = _runs_if_any(store)
    total = len(Grid(max_sites=10).rings())
    assert 40 <= len(before) < total, "the sweep should have been killed part-way"
    assert main([*argv, "--json"]) == 1  # resumes, finishes; some claims fail
    after = _runs(store)
    assert len(after) == total
    assert all(after[k] == run for k, run in before.items())  # finished rings not recomputed
    with ResultStore(tmp_path / "fresh.sqlite", ENGINE_VERSION) as fresh:
        clean = _verdict_json(run_sweep(Grid(max_sites=10, max_states=20000), fresh))
    with ResultStore(store, ENGINE_VERSION) as resumed:
        again = _verdict_json(run_sweep(Grid(max_sites=10, max_states=20000), resumed))
    assert again == clean


def _runs_if_any(path: Path) -> dict[tuple[Any, ...], str]:
    try:
        return _runs(path)
    except sqlite3.Error:
        return {}


def _verify(capsys: pytest.CaptureFixture[str], tmp_path: Path, *extra: str) -> tuple[int, str, str]:
    code = main(["verify", "--quick", "--max-sites", "5", "--quiet", "--jobs", "1",
                 "--store", str(tmp_path / "v.sqlite"), *extra])
    out, err = capsys.readouterr()
    return code, out, err


def test_verify_json_contract(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code, out, _ = _verify(capsys, tmp_path, "--json")
    data = json.loads(out)
    assert code == 1  # lemma2_key_step fails on tiny rings
    assert set(data) == {"claims", "grid"}
    assert list(data["claims"]) == ["theorem1", "theorem1_ensemble", "continuity", "arrangement", "prop1",
                                    "lemma2", "lemma2_key_step", "lemma3", "prop2", "prop3", "prop4_queue",
                                    "prop4_flux"]
    for entry in data["claims"].values():
        assert {"checked", "failed", "witness", "groups"} <= set(entry)
        assert set(entry["groups"]) == {"L=1", "L<=Vmax", "L>Vmax"}
    w = data["claims"]["lemma2_key_step"]["witness"]
    assert {"sites", "booth_sites", "vmax", "t_wait", "cars", "state"} <= set(w)
    assert w["diagram"] and w["state"] in "".join(w["diagram"]).replace(" ", "")


def test_verify_exit_zero_when_all_hold(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code, out, _ = _verify(capsys, tmp_path, "--claims", "theorem1,prop1", "--report", str(tmp_path / "r.md"))
    assert code == 0 and "theorem1" in out and "held" in out
    assert (tmp_path / "r.md").read_text().startswith("# recurrence verify")


def test_from_store_computes_nothing(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code, out, _ = _verify(capsys, tmp_path, "--json")
    code2, out2, _ = _verify(capsys, tmp_path, "--json", "--from-store")
    assert (code, json.loads(out)) == (code2, json.loads(out2))
    _, _, err = _verify(capsys, tmp_path, "--from-store", "--max-sites", "6")
    assert "rings of the grid are not in the store" in err


@pytest.mark.parametrize(("extra", "message"), [
    (["--claims", "lemma9"], "unknown claim 'lemma9'"),
    (["--max-sites", "0"], "1 <= min sites <= max sites"),
    (["--min-sites", "4", "--max-sites", "3"], "1 <= min sites <= max sites"),
    (["--vmax", "0-2"], "every V_max of the grid must be at least 1"),
    (["--t-wait", "x"], "expected integers like 1-4"),
    (["--max-states", "0"], "max states must be at least 1"),
    (["--jobs", "0"], "--jobs must be at least 1"),
    (["--max-memory", "1K"], "of memory; the limit is 0.00 GiB"),
])
def test_bad_input(capsys: pytest.CaptureFixture[str], tmp_path: Path, extra: list[str], message: str) -> None:
    code, out, err = _verify(capsys, tmp_path, *extra)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1 and out == ""


def test_unwritable_store(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    assert main(["verify", "--quick", "--store", str(blocker / "s.sqlite"), "--quiet"]) == 2
    assert "cannot open the results store" in capsys.readouterr().err


@pytest.mark.parametrize("content", [b"this is not a database\n" * 50, b"SQLite format 3\x00" + b"\x07" * 400])
def test_corrupt_store_is_refused_and_untouched(capsys: pytest.CaptureFixture[str], tmp_path: Path,
                                               content: bytes) -> None:
    path = tmp_path / "bad.sqlite"
    path.write_bytes(content)
    assert main(["verify", "--quick", "--store", str(path), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "not a usable results store" in err and len(err.strip().splitlines()) == 1
    assert path.read_bytes() == content
    assert not (tmp_path / "bad.sqlite-wal").exists()


def test_foreign_database_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "other.sqlite"
    with sqlite3.connect(path) as db:
        db.execute("CREATE TABLE customers (name TEXT)")
    with pytest.raises(StoreError, match="database of something else"):
        ResultStore(path, ENGINE_VERSION)


def test_engine_version_keys_results(tmp_path: Path) -> None:
    path = tmp_path / "e.sqlite"
    _sweep(path)
    with ResultStore(path, "another-engine") as store:
        assert store.count() == 0
