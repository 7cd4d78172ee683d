"""Tests of recurrence.verify and ``recurrence verify``: verdicts, fingerprints, resumption, user claims."""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from recurrence.claims import CLAIMS, Claim, claim
from recurrence.cli import main
from recurrence.exploration import Sector
from recurrence.model import Ring
from recurrence.records import Witness
from recurrence.verify import Grid, check_ring, verify

SMALL = Grid(max_sites=6, vmax=(1, 2, 3), t_wait=(0, 1, 2), max_states=5000)


def _rows(path: Path) -> dict[tuple[Any, ...], str]:
    """(claim, fingerprint, ring...) -> the run that computed it."""
    with sqlite3.connect(path) as db:
        rows = db.execute("SELECT claim, fingerprint, sites, booths, vmax, t_wait, record FROM claim_results")
        return {r[:6]: json.loads(r[6])["run"] for r in rows.fetchall()}


def _rows_if_any(path: Path) -> dict[tuple[Any, ...], str]:
    try:
        return _rows(path)
    except sqlite3.Error:
        return {}


# --- the sweep -----------------------------------------------------------------------------------


def test_jobs_one_two_and_dask_agree(tmp_path: Path) -> None:
    one = verify(SMALL, jobs=1).to_dict()
    two = verify(SMALL, jobs=2, store=tmp_path / "2.sqlite").to_dict()
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        dask = verify(SMALL, scheduler=cluster.scheduler_address).to_dict()
    assert one == two == dask
    assert one["claims"]["lemma2"]["status"] == "failed" and one["claims"]["theorem1"]["status"] == "held"


def test_rerun_recomputes_nothing(tmp_path: Path) -> None:
    path = tmp_path / "s.sqlite"
    first = verify(SMALL, store=path).to_dict()
    rows = _rows(path)
    assert len(rows) > 0 and verify(SMALL, store=path).to_dict() == first and _rows(path) == rows


def test_only_the_named_claims_are_computed(tmp_path: Path) -> None:
    path = tmp_path / "c.sqlite"
    verify(SMALL, ["prop1", "lemma3"], store=path)
    assert {key[0] for key in _rows(path)} == {"prop1", "lemma3"}


def test_a_changed_claim_is_recomputed_and_the_others_are_not(tmp_path: Path,
                                                               monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "f.sqlite"
    before = verify(SMALL, ["theorem1", "lemma3"], store=path)
    rows = _rows(path)
    assert before["theorem1"].status == "held"
    monkeypatch.setattr("recurrence.claims.mean_speed", lambda *a: Fraction(7, 5))  # a helper of theorem1 only
    after = verify(SMALL, ["theorem1", "lemma3"], store=path)
    assert after["theorem1"].status == "failed" and "Theorem 1 gives 7/5" in after["theorem1"].witness.note
    new = {k: v for k, v in _rows(path).items() if k not in rows}
    assert new and {k[0] for k in new} == {"theorem1"}  # lemma3 was not recomputed
    assert after["lemma3"].to_dict() == before["lemma3"].to_dict()
    monkeypatch.undo()
    assert verify(SMALL, ["theorem1"], store=path)["theorem1"].status == "held"  # the old rows count again


def test_a_result_of_other_code_is_never_reported(tmp_path: Path) -> None:
    path = tmp_path / "o.sqlite"
    verify(SMALL, ["prop1"], store=path)
    with sqlite3.connect(path) as db:  # as if another version of prop1 had stored these
        db.execute("UPDATE claim_results SET fingerprint = 'other'")
    v = verify(SMALL, ["prop1"], store=path, from_store=True)
    assert v["prop1"].status == "unchecked" and v["prop1"].total.checked == 0 and v.exit_code == 1


def test_killed_sweep_resumes(tmp_path: Path) -> None:
    store = tmp_path / "k.sqlite"
    argv = ["verify", "--max-sites", "10", "--max-states", "20000", "--jobs", "1", "--quiet",
            "--store", str(store), "--claims", "theorem1,lemma2"]
    proc = subprocess.Popen([sys.executable, "-m", "recurrence", *argv],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while time.time() < deadline and len(_rows_if_any(store)) < 60:
        time.sleep(0.2)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    before = _rows_if_any(store)
    grid = Grid(max_sites=10, max_states=20000)
    total = 2 * len(grid.rings())
    assert 60 <= len(before) < total, "the sweep should have been killed part-way"
    assert main([*argv, "--json"]) == 1  # resumes and finishes; lemma2 fails
    after = _rows(store)
    assert len(after) == total
    assert all(after[k] == run for k, run in before.items())  # finished rings not recomputed
    fresh = verify(grid, ["theorem1", "lemma2"]).to_dict()
    assert verify(grid, ["theorem1", "lemma2"], store=store).to_dict() == fresh


def test_up_front_memory_refusal_computes_nothing(tmp_path: Path) -> None:
    from recurrence.errors import MemoryLimitError

    path = tmp_path / "m.sqlite"
    with pytest.raises(MemoryLimitError, match=r"largest sector S\(6, 5\)"):
        verify(SMALL, ["theorem1"], store=path, max_memory=1024)
    assert not path.exists()  # nothing written, the store's file included


# --- verdicts --------------------------------------------------------------------------------------


def test_unchecked_when_no_case_meets_the_hypothesis() -> None:
    v = verify(Grid(max_sites=3), ["arrangement"])
    assert v["arrangement"].status == "unchecked" and v.exit_code == 1
    assert "no case of the grid meets its hypothesis (the high-density piece" in (v["arrangement"].reason or "")


def test_unchecked_when_every_case_is_skipped() -> None:
    v = verify(Grid(min_sites=8, max_sites=8, vmax=(2,), t_wait=(1,), max_states=1), ["lemma2"])
    assert v["lemma2"].status == "unchecked" and v["lemma2"].total.skipped > 0
    assert "skipped" in (v["lemma2"].reason or "")


def test_held_needs_a_case_and_failed_needs_a_witness() -> None:
    v = verify(Grid(max_sites=5, vmax=(2,), t_wait=(1,)), ["theorem1", "lemma2"])
    assert v["theorem1"].status == "held" and v["theorem1"].total.checked > 0 and v["theorem1"].witness is None
    w = v["lemma2"].witness
    assert v["lemma2"].status == "failed" and w is not None and w.state is not None
    assert v.exit_code == 1 and verify(Grid(max_sites=5, vmax=(2,), t_wait=(1,)), ["theorem1"]).exit_code == 0


def test_verdict_json_round_trips_its_witness() -> None:
    data = verify(Grid(max_sites=5, vmax=(2,), t_wait=(1,)), ["lemma2"]).to_dict()["claims"]["lemma2"]
    assert data["status"] == "failed" and set(data["groups"]) == {"L=1", "L<=Vmax", "L>Vmax"}
    w = data["witness"]
    assert Witness.from_dict(w).to_dict() == {k: w[k] for k in ("ring", "cars", "state", "start", "note")}
    assert w["state"] in "".join(w["diagram"]).replace(" ", "")


@pytest.mark.parametrize(("name", "smallest"), [
    ("prop4_queue", 3),      # three consecutive cars need three cars
    ("lemma2_key_step", 4),  # the window x..x+2 and the site behind x are distinct
])
def test_headline_witnesses_are_not_degenerate(name: str, smallest: int) -> None:
    v = verify(Grid(max_sites=6, vmax=(1, 2, 3), t_wait=(1, 2)), [name])
    w = v[name].witness
    assert w is not None
    assert (w.cars if name == "prop4_queue" else w.ring.sites) >= smallest
    c = claim(name)
    ring = Ring.uniform(3, 1, vmax=2, t_wait=1)
    assert not c.applies(ring, 2) and not c.applies(Ring.uniform(2, 1, vmax=2, t_wait=1), 1)


# --- claims a script brings --------------------------------------------------------------------------


def _plain_lemma3(sector: Sector) -> Witness | None:
    """Lemma 3 written as a plain loop over the states, with the built-in check's words."""
    n = sector.ring.sites
    for want, word in ((sector.density <= Fraction(1, 2), "form a cluster"),
                       (sector.density >= Fraction(1, 2), "are both empty")):
        if not want:
            continue
        for s in sector.states():
            for x in range(n):
                if s.occupied(x) == s.occupied(x + 1) == (word == "form a cluster"):
                    side = "<=" if word == "form a cluster" else ">="
                    return sector.witness(s, f"rho {side} 1/2 but sites {x} and {(x + 1) % n} {word}")
    return None


def test_a_user_claim_equal_to_a_built_in_one_gives_the_same_verdict() -> None:
    built_in = claim("lemma3")
    mine = Claim("my_lemma3", built_in.quote, built_in.precise, built_in.applies, _plain_lemma3)
    v = verify(SMALL, [built_in, mine])
    a, b = v["lemma3"].to_dict(), v["my_lemma3"].to_dict()
    for key in ("status", "checked", "failed", "skipped", "witness", "groups"):
        assert a[key] == b[key], key
    assert a["failed"] > 0


def test_check_ring_reports_a_claim_that_raises() -> None:
    bad = Claim("bad", "", "", lambda ring, cars: True, lambda sector: 1 / 0)
    with pytest.raises(Exception, match=r"claim bad \(built-in\) on N = 1.*ZeroDivisionError"):
        check_ring(Ring.uniform(1, 1, 1, 0), [bad, claim("theorem1")])


CLAIM_FILE = '''
from fractions import Fraction
from recurrence import Claim

LIMIT = Fraction(1, 2)


def _applies(ring, cars):
    return ring.t_wait == 0 and Fraction(cars, ring.sites) <= LIMIT


def _check(sector):
    for s in sector.states():
        for x in range(sector.ring.sites):
            if s.occupied(x) and s.occupied(x + 1):
                return sector.witness(s, f"cars at {x} and {x + 1} are adjacent")
    return None


no_adjacent_cars = Claim("no_adjacent_cars", "at rho <= 1/2 and t_wait = 0 no recurrent state has two adjacent cars",
                         "no recurrent state has cars on two adjacent sites", _applies, _check)
'''


def _run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(["verify", "--quiet", "--jobs", "1", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_claims_from_a_file_edited_between_runs(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    path, store = tmp_path / "mine.py", str(tmp_path / "u.sqlite")
    path.write_text(CLAIM_FILE)
    argv = ["--claims-from", str(path), "--max-sites", "6", "--vmax", "1-3", "--store", store, "--json"]
    code, out, _ = _run(capsys, *argv)
    first = json.loads(out)["claims"]
    assert list(first) == ["no_adjacent_cars"] and code == 1
    assert first["no_adjacent_cars"]["status"] == "failed"  # V_max = 1: a cluster moves as a block
    assert first["no_adjacent_cars"]["source"] == str(path)
    path.write_text(CLAIM_FILE.replace("LIMIT = Fraction(1, 2)", "LIMIT = Fraction(0)"))
    code, out, _ = _run(capsys, *argv)
    second = json.loads(out)["claims"]["no_adjacent_cars"]
    assert (code, second["status"], second["checked"]) == (1, "unchecked", 0)
    assert second["fingerprint"] != first["no_adjacent_cars"]["fingerprint"]
    path.write_text(CLAIM_FILE.replace("ring.t_wait == 0", "ring.t_wait == 0 and ring.vmax > 1 "
                                       "and len(ring.booths) < ring.sites"))
    code, out, _ = _run(capsys, *argv)
    assert (code, json.loads(out)["claims"]["no_adjacent_cars"]["status"]) == (0, "held")


def test_claims_from_with_builtin_names(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    path = tmp_path / "mine.py"
    path.write_text(CLAIM_FILE)
    code, out, _ = _run(capsys, "--claims-from", str(path), "--claims", "prop1,no_adjacent_cars", "--max-sites", "4",
                        "--store", str(tmp_path / "s.sqlite"), "--json")
    assert list(json.loads(out)["claims"]) == ["prop1", "no_adjacent_cars"]
    code, out, _ = _run(capsys, "--claims-from", str(path), "--list-claims")
    assert code == 0 and "no_adjacent_cars  (" in out and "no recurrent state has cars on two" in out
    code, out, _ = _run(capsys, "--list-claims")
    assert code == 0 and all(f"{name}  (built-in)" in out for name in CLAIMS)


@pytest.mark.parametrize(("text", "message"), [
    ("from recurrence import Claim\nx = (", "line 2: syntax error"),
    ("x = 1\n", "defines no Claim at module level"),
    ("raise RuntimeError('boom')\n", "running it raised RuntimeError: boom"),
    (CLAIM_FILE.replace("return None", "return 1 / 0"), "claim no_adjacent_cars"),
    (CLAIM_FILE.replace("return None", "return 'ok'"), "check returned str, not a Witness or None"),
    (CLAIM_FILE.replace('"no_adjacent_cars", "at', '"lemma3", "at'), "has the name of a built-in claim"),
    ("import sys\nsys.exit(0)\n", "running it raised SystemExit"),
    (CLAIM_FILE.replace("    return ring.t_wait == 0", "    return 1 / 0"), "applies raised ZeroDivisionError"),
    (CLAIM_FILE.replace("    return None", "    raise SystemExit(0)"), "check raised SystemExit"),
])
def test_a_broken_claims_file_is_one_line(capsys: pytest.CaptureFixture[str], tmp_path: Path, text: str,
                                          message: str) -> None:
    path, store = tmp_path / "broken.py", tmp_path / "b.sqlite"
    path.write_text(text)
    code, out, err = _run(capsys, "--claims-from", str(path), "--max-sites", "4", "--store", str(store))
    assert code == 2 and out == "" and message in err and len(err.strip().splitlines()) == 1
    assert str(path) in err or "no_adjacent_cars" in err
    assert not any(key[0] == "no_adjacent_cars" for key in _rows_if_any(store))  # nothing stored for it


# --- the command line ----------------------------------------------------------------------------------


def _verify(capsys: pytest.CaptureFixture[str], tmp_path: Path, *extra: str) -> tuple[int, str, str]:
    return _run(capsys, "--quick", "--max-sites", "5", "--store", str(tmp_path / "v.sqlite"), *extra)


def test_verify_json_contract(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code, out, _ = _verify(capsys, tmp_path, "--json")
    data = json.loads(out)
    assert code == 1
    assert set(data) == {"claims", "grid"} and list(data["claims"]) == list(CLAIMS)
    for entry in data["claims"].values():
        assert {"status", "reason", "checked", "failed", "skipped", "witness", "groups", "fingerprint"} <= set(entry)
        assert entry["status"] in ("held", "failed", "unchecked")
    w = data["claims"]["lemma2_key_step"]["witness"]
    assert set(w["ring"]) == {"sites", "booth_sites", "vmax", "t_wait", "rule"} and w["ring"]["sites"] >= 4


def test_verify_exit_zero_only_when_all_hold(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code, out, _ = _verify(capsys, tmp_path, "--claims", "theorem1,prop1", "--report", str(tmp_path / "r.md"))
    assert code == 0 and "held" in out
    assert (tmp_path / "r.md").read_text().startswith("# recurrence verify")
    code, out, _ = _run(capsys, "--claims", "arrangement", "--max-sites", "3", "--store", str(tmp_path / "a.sqlite"))
    row = next(line for line in out.splitlines() if line.startswith("arrangement "))
    assert code == 1 and row.endswith(" unchecked") and "arrangement unchecked: no case" in out and " held" not in out


def test_from_store_computes_nothing(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code, out, _ = _verify(capsys, tmp_path, "--json")
    rows = _rows(tmp_path / "v.sqlite")
    code2, out2, _ = _verify(capsys, tmp_path, "--json", "--from-store")
    assert (code, json.loads(out)) == (code2, json.loads(out2)) and _rows(tmp_path / "v.sqlite") == rows
    code, out, _ = _verify(capsys, tmp_path, "--from-store", "--max-sites", "6", "--claims", "theorem1")
    assert code == 1 and "theorem1" in out and "rings are not in the store" in out


@pytest.mark.parametrize("content", ["empty file", "empty database", "other rings"])
def test_from_store_without_results_is_unchecked(capsys: pytest.CaptureFixture[str], tmp_path: Path,
                                                 content: str) -> None:
    path = tmp_path / "e.sqlite"
    if content == "empty file":
        path.write_bytes(b"")
    elif content == "empty database":
        sqlite3.connect(path).close()
        path.touch()
    else:
        verify(Grid(min_sites=9, max_sites=9, vmax=(1,), t_wait=(0,)), store=path)
    before = path.read_bytes()
    code, out, _ = _run(capsys, "--quick", "--max-sites", "4", "--from-store", "--store", str(path), "--json")
    data = json.loads(out)["claims"]
    assert code == 1 and {v["status"] for v in data.values()} == {"unchecked"}
    assert path.read_bytes() == before


@pytest.mark.parametrize(("extra", "message"), [
    (["--claims", "lemma9"], "unknown claim 'lemma9'"),
    (["--max-sites", "0"], "max sites must be at least 1, got 0"),
    (["--min-sites", "4", "--max-sites", "3"], "1 <= min sites <= max sites"),
    (["--vmax", "0-2"], "vmax must be at least 1, got 0"),
    (["--t-wait", "x"], "expected integers like 1-4"),
    (["--max-states", "0"], "max states must be at least 1"),
    (["--jobs", "0"], "--jobs must be at least 1"),
    (["--max-memory", "1K"], "of memory; the limit is 0.00 GiB"),
    (["--claims-from", "/nonexistent/claims.py"], "cannot read the claims file"),
])
def test_bad_input(capsys: pytest.CaptureFixture[str], tmp_path: Path, extra: list[str], message: str) -> None:
    code, out, err = _verify(capsys, tmp_path, *extra)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1 and out == ""


def test_user_claims_run_on_a_dask_cluster(tmp_path: Path) -> None:
    """Claims from a file travel to the workers by value: the workers need not have the file."""
    from recurrence.claims import load_claims

    distributed = pytest.importorskip("dask.distributed")
    path = tmp_path / "mine.py"
    path.write_text(CLAIM_FILE)
    claims = load_claims(path)
    grid = Grid(max_sites=5, vmax=(1, 2), t_wait=(0, 1))
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        remote = verify(grid, claims, scheduler=cluster.scheduler_address).to_dict()
    assert remote == verify(grid, claims, jobs=2).to_dict()
    assert remote["claims"]["no_adjacent_cars"]["status"] == "failed"


@pytest.mark.parametrize(("claims", "error", "message"), [
    ([], ValueError, "no claim to check"),
    ([3], TypeError, "claims must be Claim objects or claim names, got 3"),
    (["prop1", "prop9"], ValueError, "unknown claim 'prop9'"),
])
def test_bad_claims_arguments(claims: list[Any], error: type[Exception], message: str) -> None:
    with pytest.raises(error, match=message):
        verify(Grid(max_sites=2), claims)


def test_a_worker_that_dies_is_one_line_not_a_hang(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    path = tmp_path / "killer.py"
    path.write_text(CLAIM_FILE.replace("    return None", "    import os, signal\n    if sector.ring.sites == 4:\n"
                                       "        os.kill(os.getpid(), signal.SIGKILL)\n    return None"))
    code, out, err = _run(capsys, "--claims-from", str(path), "--max-sites", "5", "--jobs", "2",
                          "--store", str(tmp_path / "k.sqlite"))
    assert code == 2 and out == "" and "a worker process died while checking N = 4" in err
    assert len(err.strip().splitlines()) == 1


def test_a_ring_claim_is_asked_only_where_it_applies() -> None:
    big = Claim("big_vmax", "", "", lambda ring, cars: ring.vmax > 10, lambda ring: None, level="ring")
    v = verify(Grid(max_sites=4), [big])
    assert v["big_vmax"].status == "unchecked" and v["big_vmax"].total.checked == 0


def test_a_claims_file_may_import_a_helper_beside_it(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    (tmp_path / "my_helpers.py").write_text("def adjacent(s, x):\n    return s.occupied(x) and s.occupied(x + 1)\n")
    path = tmp_path / "uses.py"
    text = CLAIM_FILE.replace("from recurrence import Claim", "from recurrence import Claim\nimport my_helpers")
    path.write_text(text.replace("if s.occupied(x) and s.occupied(x + 1):", "if my_helpers.adjacent(s, x):"))
    code, out, err = _run(capsys, "--claims-from", str(path), "--max-sites", "5", "--store", str(tmp_path / "h.sqlite"),
                          "--json")
    assert code == 1 and json.loads(out)["claims"]["no_adjacent_cars"]["status"] == "failed", err


def test_a_grid_counts_each_case_once() -> None:
    assert Grid(max_sites=4, vmax=(2, 2, 1), t_wait=1).vmax == (1, 2)
    assert Grid(max_sites=4, vmax=2).case_count() == Grid(max_sites=4, vmax=(2, 2)).case_count()
    with pytest.raises(ValueError, match="more than 1,000,000"):
        Grid(max_sites=10**12)
    with pytest.raises(ValueError, match="must be an integer"):
        Grid(vmax=(1.5,))  # type: ignore[arg-type]


def _recurrent_car_on_site_one(sector: Sector) -> Witness | None:
    """Not rotation invariant: the first recurrent state with a car on site 1."""
    hit = np.flatnonzero(sector.occupied[1])
    return None if hit.size == 0 else sector.witness(int(hit[0]), "a car on site 1")


def _second_image_pattern_at_site_zero(sector: Sector) -> Witness | None:
    """Not rotation invariant, through the whole space: the smallest state of T^2(S) with site 0 empty and
    site 1 occupied, with the state two steps before it."""
    e = sector.explored
    ids = np.flatnonzero(e.in_image(2))
    occ, _ = e.index.unrank_batch(ids)
    bad = np.flatnonzero(~occ[0] & occ[1])
    if bad.size == 0:
        return None
    i = int(ids[bad[0]])
    return sector.witness(e.state(i), f"state {i}, height {int(e.heights(np.array([i]))[0])}, attractor "
                                      f"{int(e.attractor_of(np.array([i]))[0])}")


def test_verdicts_and_witnesses_are_the_same_with_and_without_symmetry() -> None:
    grid = Grid(max_sites=8, vmax=(1, 2, 3), t_wait=(0, 1, 2), max_states=20_000)
    mine = [Claim("site_one", "", "", applies=lambda ring, cars: ring.sites > 1, check=_recurrent_car_on_site_one),
            Claim("t2_site_zero", "", "", applies=lambda ring, cars: ring.sites > 1,
                  check=_second_image_pattern_at_site_zero)]
    claims = [*CLAIMS.values(), *mine]
    on, off = verify(grid, claims), verify(grid, claims, symmetry=False)
    assert on.to_dict() == off.to_dict()
    assert on["site_one"].status == "failed" and on["t2_site_zero"].status == "failed"
    failed = {k for k, v in on.items() if v.status == "failed"}
    assert {"lemma2", "lemma2_key_step", "lemma3", "prop4_queue"} <= failed  # their witnesses are compared too


# --- bad arguments: refused naming the argument, before any store is opened or process forked --------


def _no_workers(*args: object, **kwargs: object) -> None:
    raise AssertionError("a worker pool was started")


@pytest.mark.parametrize(("kwargs", "kind", "message"), [
    ({"grid": "grid"}, TypeError, "grid must be a Grid"),
    ({"jobs": "2"}, TypeError, "jobs must be an integer, got '2'"),
    ({"jobs": 0}, ValueError, "jobs must be at least 1, got 0"),
    ({"jobs": 10**6}, ValueError, "jobs must be at most"),
    ({"max_memory": "3G"}, TypeError, "max_memory must be an integer, got '3G'"),
    ({"max_memory": -1}, ValueError, "max_memory must be at least 1, got -1"),
    ({"store": 5}, TypeError, "store must be a ResultStore, a file name or None, got 5"),
    ({"symmetry": "no"}, TypeError, "symmetry must be True or False, got 'no'"),
    ({"from_store": 1}, TypeError, "from_store must be True or False, got 1"),
    ({"max_time": 0}, ValueError, "max_time must be at least 1"),
    ({"progress": "no"}, TypeError, "progress must be True or False, got 'no'"),
    ({"scheduler": 5}, TypeError, "scheduler must be the address of a Dask scheduler (a str), got 5"),
    ({"claims": 5}, TypeError, "claims must be Claim objects or claim names, got 5"),
    ({"claims": [None]}, TypeError, "claims must be Claim objects or claim names, got None"),
])
def test_verify_refuses_bad_arguments_naming_them(
    kwargs: dict[str, Any], kind: type[Exception], message: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    import recurrence.verify.executors as sweep
    from recurrence.errors import ModelError

    monkeypatch.setattr(sweep, "ring_pool", _no_workers)
    args = {"grid": Grid(max_sites=3), "claims": ["prop1"], "store": ":memory:", **kwargs}
    with pytest.raises(kind) as info:
        verify(args.pop("grid"), args.pop("claims"), **args)
    assert isinstance(info.value, ModelError) and message in str(info.value)


def test_verify_admits_every_usable_processor() -> None:
    from recurrence._resources import usable_cpus

    v = verify(Grid(max_sites=3), ["prop1"], store=":memory:", jobs=usable_cpus())
    assert v["prop1"].status == "held"


# --- cases left out ---------------------------------------------------------------------------------------


SKIPPING = Grid(max_sites=4, max_states=1)
"""Every sector above one state is skipped: only the one-state sectors (n = N) are checked."""


def test_skipped_cases_make_a_verdict_incomplete_never_held() -> None:
    v = verify(SKIPPING, ["theorem1", "continuity"])
    t = v["theorem1"]
    assert (t.status, t.total.checked, t.total.skipped) == ("incomplete", 32, 336)
    assert (t.reason or "").startswith("held on 32, 336 skipped (sectors above 1 states")
    assert v["continuity"].status == "held" and v.exit_code == 3
    assert verify(SKIPPING, ["continuity"]).exit_code == 0
    assert verify(SKIPPING, ["theorem1", "lemma2"]).exit_code == 1  # a failure outranks what was left out


def test_held_means_every_case_was_checked() -> None:
    v = verify(Grid(max_sites=6, vmax=(1, 2), t_wait=(0, 1), max_states=40), list(CLAIMS))
    for verdict in v.values():
        if verdict.status == "held":
            assert verdict.total.skipped == 0 and verdict.total.checked > 0
        if verdict.total.skipped and not verdict.total.failed:
            assert verdict.status in ("incomplete", "unchecked")


def test_incomplete_says_so_in_text_json_and_markdown(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    argv = ["--max-sites", "4", "--max-states", "1", "--claims", "theorem1,continuity",
            "--store", str(tmp_path / "i.sqlite")]
    code, out, _ = _run(capsys, *argv, "--report", str(tmp_path / "r.md"))
    assert code == 3
    row = next(line for line in out.splitlines() if line.startswith("theorem1 "))
    assert row.endswith(" incomplete") and " held" not in row
    assert "theorem1 incomplete: held on 32, 336 skipped" in out
    md = (tmp_path / "r.md").read_text()
    assert "**incomplete**" in md and "## `theorem1` is incomplete" in md
    code, out, _ = _run(capsys, *argv, "--json", "--from-store")
    data = json.loads(out)["claims"]
    assert code == 3 and data["theorem1"]["status"] == "incomplete" and data["continuity"]["status"] == "held"
    assert data["theorem1"]["reason"].startswith("held on 32, 336 skipped")


def test_the_exit_codes_are_documented() -> None:
    from recurrence.cli import build_parser
    from recurrence.verify import EXIT_CODES

    sub = next(a for a in build_parser()._actions if a.dest == "command")
    text = " ".join(sub.choices["verify"].format_help().split())  # type: ignore[attr-defined]
    readme = " ".join((Path(__file__).resolve().parents[1] / "README.md").read_text().split())
    for code in EXIT_CODES:
        assert f"{code} " in text
    assert "3 no claim failed but cases were left out" in text and "exit code 3" in readme.lower()


def _elsewhere(sector: Sector) -> Witness | None:
    far = Ring.uniform(100, 1, vmax=sector.ring.vmax, t_wait=sector.ring.t_wait)
    return Witness(far, sector.cars, None, "a witness of a ring of another size")


def _cars_elsewhere(sector: Sector) -> Witness | None:
    return Witness(sector.ring, sector.cars % sector.ring.sites + 1, None, "a witness of another car count")


@pytest.mark.parametrize(("check", "message"), [(_elsewhere, "a witness that is on N = 100"),
                                                (_cars_elsewhere, "a witness that is for n = ")])
def test_a_witness_off_its_case_is_a_broken_claim_not_a_result(tmp_path: Path, check: Any, message: str) -> None:
    from recurrence.errors import ClaimError

    c = Claim("off_case", "", "", applies=lambda ring, cars: ring.sites > 1, check=check)
    with pytest.raises(ClaimError, match=f"claim off_case .* check returned {message}"):
        verify(Grid(max_sites=3, vmax=(1,), t_wait=(0,)), [c], store=tmp_path / "s.sqlite")


@pytest.mark.parametrize(("what", "word"), [("vmax", "V_max"), ("t_wait", "t_wait")])
def test_a_grid_without_values_says_so(what: str, word: str) -> None:
    from recurrence.errors import ModelError

    with pytest.raises(ModelError, match=f"the grid needs at least one {word}, got none"):
        Grid(max_sites=3, **{what: ()})


def test_a_resumed_sweep_says_how_much_it_found_stored(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path, small, large = tmp_path / "s.sqlite", Grid(max_sites=3, vmax=(1,)), Grid(max_sites=4, vmax=(1,))
    verify(small, ["prop1"], store=path, progress=True)
    assert "resuming" not in capsys.readouterr().err  # nothing was stored before
    verify(large, ["prop1"], store=path, progress=True)
    stored, total = len(small.rings()), len(large.rings())
    assert (f"resuming: {stored} of the grid's {total} rings are stored in {path}; {total - stored} to compute"
            in capsys.readouterr().err)
    verify(large, ["prop1"], store=path, progress=True)
    assert "resuming" not in capsys.readouterr().err  # nothing left to compute
