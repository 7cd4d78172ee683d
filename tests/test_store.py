"""Tests of recurrence.store: recognition before writing, damaged and foreign files, read-only use."""

from __future__ import annotations

import json
import os
import sqlite3
import stat
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from recurrence.cli import main
from recurrence.errors import StoreError
from recurrence.model import Ring
from recurrence.records import Outcome, RingResult
from recurrence.store import ResultStore
from recurrence.verify import Grid, verify

RING = Ring.uniform(4, 1, vmax=2, t_wait=0)
TINY = Grid(max_sites=4, vmax=(2,), t_wait=(0, 1))


def _verify(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(["verify", "--quiet", "--jobs", "1", "--max-sites", "4", "--vmax", "2", "--t-wait", "0,1", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def _files(directory: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in directory.iterdir() if p.is_file()}


def _one_line_refusal(capsys: pytest.CaptureFixture[str], store: Path, message: str, *argv: str) -> None:
    before = _files(store.parent)
    code, out, err = _verify(capsys, "--store", str(store), *argv)
    assert code == 2 and out == "" and message in err and len(err.strip().splitlines()) == 1
    assert _files(store.parent) == before  # nothing created or changed


def test_round_trip(tmp_path: Path) -> None:
    result = RingResult("prop1", "f", RING, 10, (Outcome(1, "ok"), Outcome(2, "skipped")), "r")
    with ResultStore(tmp_path / "s.sqlite") as store:
        store.put_many([result])
    with ResultStore(tmp_path / "s.sqlite", readonly=True) as store:
        assert store.load({"prop1": "f"}, [RING], 10) == {("prop1", RING): result}
        assert store.load({"prop1": "f"}, [RING], 11) == {} and store.count() == 1
        with pytest.raises(StoreError, match="read-only"):
            store.put_many([result])


@pytest.mark.parametrize("output", ["--report", "--report-wal"])
def test_a_report_never_overwrites_the_store(capsys: pytest.CaptureFixture[str], tmp_path: Path,
                                             output: str) -> None:
    store = tmp_path / "r.sqlite"
    verify(TINY, store=store)
    target = str(store) + ("-wal" if output.endswith("wal") else "")
    _one_line_refusal(capsys, store, "would overwrite the results store", "--report", target)


def test_a_report_never_overwrites_the_store_behind_a_link(capsys: pytest.CaptureFixture[str],
                                                           tmp_path: Path) -> None:
    store = tmp_path / "s.sqlite"
    verify(TINY, store=store)
    (tmp_path / "link.sqlite").symlink_to(store)
    before = _files(tmp_path)
    code, _, err = _verify(capsys, "--store", str(tmp_path / "link.sqlite"), "--report", f"{store}-wal")
    assert code == 2 and "would overwrite the results store" in err and _files(tmp_path) == before


def test_a_report_never_overwrites_a_claims_file(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    claims = tmp_path / "mine.py"
    claims.write_text("from recurrence import Claim\nc = Claim('c', '', '', lambda r, n: True, lambda s: None)\n")
    code, _, err = _verify(capsys, "--store", str(tmp_path / "s.sqlite"), "--claims-from", str(claims),
                           "--report", str(claims))
    assert code == 2 and "would overwrite the claims file" in err and "Claim" in claims.read_text()


def test_a_report_into_a_missing_directory_is_refused_before_computing(capsys: pytest.CaptureFixture[str],
                                                                       tmp_path: Path) -> None:
    code, _, err = _verify(capsys, "--store", str(tmp_path / "s.sqlite"), "--report", str(tmp_path / "no" / "r.md"))
    assert code == 2 and "directory does not exist" in err and not (tmp_path / "s.sqlite").exists()


@pytest.mark.parametrize("table", ["results", "meta", "customers"])
def test_a_foreign_database_is_refused_untouched(capsys: pytest.CaptureFixture[str], tmp_path: Path,
                                                 table: str) -> None:
    path = tmp_path / "other.sqlite"
    with sqlite3.connect(path) as db:
        db.execute(f"CREATE TABLE {table} (name TEXT)")
        db.execute(f"INSERT INTO {table} VALUES ('x')")
    db.close()
    _one_line_refusal(capsys, path, "database of something else")
    with sqlite3.connect(path) as db:
        assert db.execute("PRAGMA journal_mode").fetchone()[0] == "delete"  # not switched to WAL
    db.close()


@pytest.mark.parametrize("schema", [
    ["CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT)", "INSERT INTO meta VALUES ('schema', '1')"],
    ["CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT)", "INSERT INTO meta VALUES ('schema', '1')",
     "CREATE TABLE results (name TEXT)"],
    ["CREATE VIEW v AS SELECT 1"],
])
def test_a_look_alike_database_is_refused_untouched(capsys: pytest.CaptureFixture[str], tmp_path: Path,
                                                     schema: list[str]) -> None:
    path = tmp_path / "lookalike.sqlite"
    with sqlite3.connect(path) as db:
        for statement in schema:
            db.execute(statement)
    db.close()
    _one_line_refusal(capsys, path, "database of something else")


@pytest.mark.parametrize("content", [b"this is not a database\n" * 50, b"SQLite format 3\x00" + b"\x07" * 400])
def test_a_file_that_is_not_a_store_is_refused_untouched(capsys: pytest.CaptureFixture[str], tmp_path: Path,
                                                         content: bytes) -> None:
    path = tmp_path / "bad.sqlite"
    path.write_bytes(content)
    _one_line_refusal(capsys, path, "not a usable results store")


@pytest.fixture
def real_store(tmp_path: Path) -> Iterator[Path]:
    path = tmp_path / "real.sqlite"
    verify(TINY, store=path)
    yield path


def test_a_truncated_store_is_refused_untouched(capsys: pytest.CaptureFixture[str], real_store: Path) -> None:
    data = real_store.read_bytes()
    real_store.write_bytes(data[: len(data) - 1500])
    _one_line_refusal(capsys, real_store, "results store")


@pytest.mark.parametrize("record", ["{not json", json.dumps({"claim": "theorem1"}), json.dumps([1, 2]),
                                    json.dumps({"claim": "theorem1", "fingerprint": "x", "run": "",
                                                "max_states": 250000, "ring": {"sites": 1}, "outcomes": []})])
def test_a_damaged_record_is_refused_untouched(capsys: pytest.CaptureFixture[str], real_store: Path,
                                               record: str) -> None:
    with sqlite3.connect(real_store) as db:
        db.execute("UPDATE claim_results SET record = ? WHERE claim = 'theorem1'", (record,))
    db.close()
    _one_line_refusal(capsys, real_store, "is damaged", "--claims", "theorem1")


def test_from_store_works_in_a_read_only_directory(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    folder = tmp_path / "ro"
    folder.mkdir()
    store = folder / "s.sqlite"
    code, out, _ = _verify(capsys, "--store", str(store), "--json")
    os.chmod(folder, stat.S_IRUSR | stat.S_IXUSR)
    try:
        if os.access(folder, os.W_OK):  # running as a user whom permissions do not stop
            pytest.skip("the directory stays writable for this user")
        code2, out2, err = _verify(capsys, "--store", str(store), "--json", "--from-store")
        assert (code2, json.loads(out2)) == (code, json.loads(out)), err
    finally:
        os.chmod(folder, stat.S_IRWXU)


def test_from_store_falls_back_to_immutable_reads(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Where SQLite cannot create its lock files (a read-only directory), the store is read as immutable."""
    store = tmp_path / "s.sqlite"
    want = verify(TINY, ["prop1"], store=store).to_dict()
    real, uris = sqlite3.connect, []

    def connect(database: str, *args: object, **kwargs: object) -> sqlite3.Connection:
        uris.append(str(database))
        if "mode=ro" in str(database) and "immutable=1" not in str(database):
            raise sqlite3.OperationalError("unable to open database file")
        return real(database, *args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr("recurrence.store.sqlite3.connect", connect)
    assert verify(TINY, ["prop1"], store=store, from_store=True).to_dict() == want
    assert any("mode=ro&immutable=1" in u for u in uris[1:])  # the first is the recognition


def test_an_earlier_store_is_upgraded_and_its_rows_ignored(tmp_path: Path) -> None:
    path = tmp_path / "old.sqlite"
    with sqlite3.connect(path) as db:
        db.execute("CREATE TABLE results (engine TEXT, sites INTEGER, booths TEXT, vmax INTEGER, t_wait INTEGER, "
                   "max_states INTEGER, record TEXT)")
        db.execute("CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT)")
        db.execute("INSERT INTO meta VALUES ('schema', '1')")
        db.execute("INSERT INTO results VALUES ('1', 4, '0', 2, 0, 250000, '{}')")
    db.close()
    v = verify(TINY, ["theorem1"], store=path, from_store=True)
    assert v["theorem1"].status == "unchecked"
    assert verify(TINY, ["theorem1"], store=path)["theorem1"].status == "held"


def test_an_unwritable_store_path(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    code, _, err = _verify(capsys, "--store", str(blocker / "s.sqlite"))
    assert code == 2 and "cannot open the results store" in err


def test_a_missing_store_with_from_store(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    _one_line_refusal(capsys, tmp_path / "none.sqlite", "there is no results store", "--from-store")


def test_an_empty_store_name_is_refused() -> None:
    with pytest.raises(StoreError, match="empty"):
        ResultStore("")


def test_reading_leaves_no_lock_files(real_store: Path) -> None:
    before = sorted(p.name for p in real_store.parent.iterdir())
    verify(TINY, store=real_store, from_store=True)
    assert sorted(p.name for p in real_store.parent.iterdir()) == before


def test_rule_and_per_booth_waits_enter_the_key(tmp_path: Path) -> None:
    from recurrence.store import ring_key

    rings = [Ring(6, (0, 3), 2, 1), Ring(6, (0, 3), 2, 1, rule="fi"), Ring(6, (0, 3), 2, (1, 0))]
    assert len({ring_key(r) for r in rings}) == 3
    assert ring_key(rings[0]) == (6, "0,3", 2, 1)  # the key a store written before rules holds
    results = [RingResult("prop1", "f", r, 100, (Outcome(1, "ok"),)) for r in rings]
    with ResultStore(tmp_path / "r.sqlite") as store:
        store.put_many(results)
        found = store.load({"prop1": "f"}, rings, 100)
    assert found == {("prop1", r): res for r, res in zip(rings, results, strict=True)}


def test_a_record_written_before_rules_is_read_as_the_paper_rule(tmp_path: Path) -> None:
    ring = Ring(6, (0, 3), 2, 1)
    result = RingResult("prop1", "f", ring, 100, (Outcome(1, "ok"),))
    with ResultStore(tmp_path / "r.sqlite") as store:
        store.put_many([result])
    old = result.to_dict()
    del old["ring"]["rule"]
    with sqlite3.connect(tmp_path / "r.sqlite") as db:
        db.execute("UPDATE claim_results SET record = ?", (json.dumps(old),))
    with ResultStore(tmp_path / "r.sqlite", readonly=True) as store:
        assert store.load({"prop1": "f"}, [ring], 100) == {("prop1", ring): result}


@pytest.mark.parametrize(("xdg", "expected"), [("/tmp/xdg-cache", "/tmp/xdg-cache/recurrence/results.sqlite"),
                                               ("", "~/.cache/recurrence/results.sqlite"),
                                               (None, "~/.cache/recurrence/results.sqlite")])
def test_the_default_store_is_in_the_user_cache(xdg: str | None, expected: str,
                                                monkeypatch: pytest.MonkeyPatch) -> None:
    import sys

    from recurrence.store import default_store_path

    if not sys.platform.startswith("linux"):
        pytest.skip("the XDG layout is Linux's")
    if xdg is None:
        monkeypatch.delenv("XDG_CACHE_HOME", raising=False)
    else:
        monkeypatch.setenv("XDG_CACHE_HOME", xdg)
    assert default_store_path() == Path(os.path.expanduser(expected))


@pytest.mark.parametrize(("path", "kwargs", "kind", "message"), [
    (5, {}, TypeError, "path must be a file name (a str or a path) or ':memory:', got 5"),
    (None, {}, TypeError, "path must be a file name (a str or a path) or ':memory:', got None"),
    (":memory:", {"readonly": "no"}, TypeError, "readonly must be True or False"),
    ("s" * 300, {}, ValueError, "cannot open the results store 'ssssssssssssssssssss'... (300 characters)"),
    ("s" * 300, {"readonly": True}, ValueError, "a part of a file name has at most"),
])
def test_result_store_refuses_bad_arguments_naming_them(
    path: object, kwargs: dict[str, object], kind: type[Exception], message: str, tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from recurrence.errors import RecurrenceError

    monkeypatch.chdir(tmp_path)
    with pytest.raises(kind) as info:
        ResultStore(path, **kwargs)  # type: ignore[arg-type]
    assert isinstance(info.value, RecurrenceError) and message in str(info.value)
    assert not any(tmp_path.iterdir())


RAISES = "from recurrence import Claim\nbad = Claim('bad', '', '', lambda r, n: True, lambda s: 1 / 0)\n"


@pytest.mark.parametrize("argv", [
    ["--sampled", "--sites", "100000", "--spacing", "10", "--vmax", "2", "--t-wait", "1", "--samples", "100000"],
    ["--max-sites", "4", "--max-memory", "1K"],
    ["--max-sites", "4", "--jobs", "1", "--claims-from", "{raises}"],
])
def test_a_refused_run_writes_no_store(capsys: pytest.CaptureFixture[str], tmp_path: Path, argv: list[str]) -> None:
    (tmp_path / "raises.py").write_text(RAISES)
    store = tmp_path / "new" / "s.sqlite"
    argv = [a.replace("{raises}", str(tmp_path / "raises.py")) for a in argv]
    code = main(["verify", "--quiet", "--store", str(store), *argv])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["raises.py"]  # neither the store nor its folder


def test_a_new_store_in_an_unwritable_folder_is_refused_before_computing(tmp_path: Path) -> None:
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(stat.S_IRUSR | stat.S_IXUSR)
    try:
        if os.access(folder, os.W_OK):
            pytest.skip("this user may write anywhere")
        with pytest.raises(StoreError, match="not writable"):
            ResultStore(folder / "sub" / "s.sqlite")
    finally:
        folder.chmod(stat.S_IRWXU)


HELPED = {  # how a claims file imports its helper: at the top, from a package beside it, or inside its check
    "top": ("import {m}\n", "", "{m}.py"),
    "package": ("import {m}_pkg.limits\n", "", "{m}_pkg/limits.py"),
    "in the check": ("", "    import {m}\n", "{m}.py"),
}


@pytest.mark.parametrize("how", sorted(HELPED))
@pytest.mark.parametrize("jobs", ["1", "2"])
def test_a_report_never_overwrites_a_module_the_claims_file_loads(capsys: pytest.CaptureFixture[str],
                                                                   tmp_path: Path, how: str, jobs: str) -> None:
    module = f"helper_{how.replace(' ', '_')}_{jobs}"  # a name of its own: modules stay loaded between tests
    top, inside, helper = (part.format(m=module) for part in HELPED[how])
    (tmp_path / f"{module}_pkg").mkdir()
    (tmp_path / f"{module}_pkg" / "__init__.py").write_text("")
    (tmp_path / helper).write_text("LIMIT = 3\n")
    claims = tmp_path / f"uses_{module}.py"
    claims.write_text(f"from recurrence import Claim\n{top}def _check(sector):\n{inside}    return None\n"
                      f"c_{module} = Claim('c_{module}', '', '', lambda r, n: True, _check)\n")
    code, out, err = _verify(capsys, "--store", str(tmp_path / "s.sqlite"), "--claims-from", str(claims),
                             "--jobs", jobs, "--report", str(tmp_path / helper))
    assert code == 2 and out == "" and "would overwrite" in err and len(err.strip().splitlines()) == 1
    assert (tmp_path / helper).read_text() == "LIMIT = 3\n" and not (tmp_path / "s.sqlite").exists()


@pytest.mark.parametrize("target", ["helper.py", "pkg/__init__.py", "uses_helper.py"])
def test_a_store_never_overwrites_python_code_the_claims_file_loads(capsys: pytest.CaptureFixture[str],
                                                                     tmp_path: Path, target: str) -> None:
    (tmp_path / "pkg").mkdir()
    (tmp_path / "pkg" / "__init__.py").write_text("")  # an empty file: sqlite would open it as an empty store
    (tmp_path / "helper.py").write_text("")
    claims = tmp_path / "uses_helper.py"
    claims.write_text("from recurrence import Claim\nimport helper\nimport pkg\n"
                      "c_store = Claim('c_store', '', '', lambda r, n: True, lambda s: None)\n")
    before = {p: p.read_bytes() for p in tmp_path.rglob("*.py")}
    code, out, err = _verify(capsys, "--store", str(tmp_path / target), "--claims-from", str(claims))
    assert code == 2 and out == "" and "would overwrite" in err and len(err.strip().splitlines()) == 1
    assert {p: p.read_bytes() for p in tmp_path.rglob("*.py")} == before


CRAFTED_RING = Ring.uniform(4, 1, vmax=2, t_wait=1)


def _transient_state(cars: int) -> str:
    """A state of S(4, cars) of the crafted ring that is not recurrent, found by the state-space engine."""
    from recurrence.exploration import explore
    from recurrence.model import format_state

    e = explore(CRAFTED_RING, cars, symmetry=False)
    heights = e.heights(np.arange(e.index.size))
    return format_state(CRAFTED_RING, e.state(int(np.flatnonzero(heights == 0)[0])))


def _far_witness(cars: int) -> dict[str, object]:
    ring = {"sites": 100000, "booth_sites": [0], "vmax": 2, "t_wait": 1}
    return {"ring": ring, "cars": cars, "state": None, "start": None, "note": "far away"}


def _own_witness(cars: int, state: str, start: str | None = None, witness_cars: int | None = None) -> object:
    return {"ring": {"sites": 4, "booth_sites": [0], "vmax": 2, "t_wait": 1}, "cars": witness_cars or cars,
            "state": state, "start": start or state, "note": "crafted"}


CRAFTS = {  # what a hostile store holds in place of theorem1's outcomes on N = 4, K = 1, V_max = 2, t_wait = 1
    "duplicate car counts": lambda outs: [*outs, outs[0]],
    "more cars than sites": lambda outs: [{**outs[0], "cars": 99}, *outs[1:]],
    "negative cars": lambda outs: [{**outs[0], "cars": -5}, *outs[1:]],
    "negative states": lambda outs: [{**outs[0], "states": -1}, *outs[1:]],
    "a witness of another ring": lambda outs: [{"cars": 1, "status": "failed", "witness": _far_witness(1)},
                                               *outs[1:]],
    "a witness of another car count": lambda outs: [
        {"cars": 1, "status": "failed", "witness": _own_witness(1, "[0]011", witness_cars=2)}, *outs[1:]],
    "a non-recurrent witness": lambda outs: [
        *outs[:1], {"cars": 2, "status": "failed", "witness": _own_witness(2, _transient_state(2))}, *outs[2:]],
    "a witness its start does not reach": lambda outs: [
        *outs[:1], {"cars": 2, "status": "failed", "witness": _own_witness(2, _transient_state(2), "[0]011")},
        *outs[2:]],
    "two million outcomes (the first 20,000)": lambda outs: [{"cars": 1, "status": "ok"}] * 20_000,
    "a case taken out": lambda outs: outs[1:],
    "a failure the claim's check does not find again": lambda outs: [  # a recurrent state where theorem1 holds
        {"cars": 1, "status": "failed", "witness": _own_witness(1, "[1]000")}, *outs[1:]],
}


@pytest.mark.parametrize("craft", sorted(CRAFTS))
@pytest.mark.parametrize("from_store", [False, True])
def test_a_crafted_record_is_refused_not_shown(capsys: pytest.CaptureFixture[str], real_store: Path, craft: str,
                                               from_store: bool) -> None:
    with sqlite3.connect(real_store) as db:
        where = "claim = 'theorem1' AND sites = 4 AND booths = '0' AND vmax = 2 AND t_wait = 1"
        (record,) = db.execute(f"SELECT record FROM claim_results WHERE {where}").fetchone()
        data = json.loads(record)
        data["outcomes"] = CRAFTS[craft](data["outcomes"])
        db.execute(f"UPDATE claim_results SET record = ? WHERE {where}", (json.dumps(data),))
    db.close()
    before = _files(real_store.parent)
    code, out, err = _verify(capsys, "--store", str(real_store), "--claims", "theorem1",
                             *(["--from-store"] if from_store else []))
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1
    assert "is damaged: the record of claim theorem1 on N = 4, booths [0], V_max = 2, t_wait = 1" in err
    assert _files(real_store.parent) == before


def test_a_failure_shown_with_a_witness_that_is_no_counterexample_is_refused(
    capsys: pytest.CaptureFixture[str], real_store: Path,
) -> None:
    """prop4_queue fails on S(4, 3) of the crafted ring at [1:1]101; [1]011, the sector's other recurrent
    state, has its three cars queued onto the booth: a forged witness the sector's failure does not excuse."""
    where = "claim = 'prop4_queue' AND sites = 4 AND booths = '0' AND vmax = 2 AND t_wait = 1"
    with sqlite3.connect(real_store) as db:
        (record,) = db.execute(f"SELECT record FROM claim_results WHERE {where}").fetchone()
        data = json.loads(record)
        (failed,) = [o for o in data["outcomes"] if o["status"] == "failed"]
        assert failed["cars"] == 3 and failed["witness"]["state"] == "[1:1]101"
        failed["witness"]["state"] = failed["witness"]["start"] = "[1]011"
        db.execute(f"UPDATE claim_results SET record = ? WHERE {where}", (json.dumps(data),))
    db.close()
    code, out, err = _verify(capsys, "--store", str(real_store), "--claims", "prop4_queue", "--from-store")
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1
    assert "with a witness the claim's check does not find there" in err
