"""The results store: one SQLite row per (claim, fingerprint, ring, sector limit), so a sweep resumes.

A row holds a :class:`~recurrence.records.RingResult`: one claim on every car
count of one ring (filed under :func:`ring_key`, which names its rule and waits),
under the fingerprint of the code that computed it (:mod:`recurrence.verify.fingerprint`).
A result of other code is never read back, and adding or changing one claim
leaves the others' rows in use.  The database
runs in WAL mode with one commit per ring, so a sweep killed at any moment
loses at most the rings in flight.

A file is recognised *read-only* before anything is written to it: only a new
file, an empty database or a results store of this package is ever opened for
writing; any other file, and a damaged store, is refused with one line and left
as it was.  A new store's file (and its folder) is made when the first result
is stored, so a run refused up front or stopped before its first result leaves
no file behind.  Reading (``readonly=True``) works in a read-only directory.
"""

from __future__ import annotations

import json
import os
import sqlite3
from collections.abc import Collection, Iterable, Mapping
from pathlib import Path
from types import TracebackType
from typing import Any

from recurrence._paths import check_name
from recurrence.consistency import record_limit, result_problem
from recurrence.errors import ModelError, ModelTypeError, RecordError, StoreError
from recurrence.model import Ring
from recurrence.records import RingResult
from recurrence.validate import check_bool, show

__all__ = ["ResultStore", "StoreError", "default_store_path", "ring_key", "store_files"]

SCHEMA = "2"
APPLICATION = "recurrence results"
_TABLE = """CREATE TABLE IF NOT EXISTS claim_results (
    claim TEXT NOT NULL, fingerprint TEXT NOT NULL, sites INTEGER NOT NULL, booths TEXT NOT NULL,
    vmax INTEGER NOT NULL, t_wait INTEGER NOT NULL, max_states INTEGER NOT NULL, record TEXT NOT NULL,
    PRIMARY KEY (claim, fingerprint, sites, booths, vmax, t_wait, max_states))"""
_OURS = {"claim_results", "meta"}
_EARLIER = {"results", "meta"}  # the first release's layout, keyed by a hand-set engine version
_EARLIER_COLUMNS = ("engine", "sites", "booths", "vmax", "t_wait", "max_states", "record")


def ring_key(ring: Ring) -> tuple[int, str, int, int]:
    """The columns ``(sites, booths, vmax, t_wait)`` a ring is filed under.

    A ring of the paper's rule with one wait for every booth has the key it had
    before rules and per-booth waits existed, so an earlier store keeps serving
    its results; any other ring adds what differs to the ``booths`` text, and
    ``t_wait`` holds its largest wait.

    >>> ring_key(Ring(12, (0, 6), 3, 2))
    (12, '0,6', 3, 2)
    >>> ring_key(Ring(12, (0, 6), 3, (1, 2), rule="fi"))
    (12, '0,6;waits=1,2;rule=fi', 3, 2)
    """
    booths = ",".join(map(str, ring.booths))
    if not ring.equal_waits:
        booths += ";waits=" + ",".join(map(str, ring.waits))
    if ring.rule != "tollbooth":
        booths += f";rule={ring.rule}"
    return ring.sites, booths, ring.vmax, ring.t_wait


def _meta(db: sqlite3.Connection) -> dict[str, str]:
    """The key-value pairs of a ``meta`` table; empty when it is not of that shape (someone else's)."""
    try:
        return {str(k): str(v) for k, v in db.execute("SELECT key, value FROM meta").fetchall()}
    except sqlite3.OperationalError:
        return {"foreign": "yes"}


def _create(db: sqlite3.Connection) -> sqlite3.Connection:
    db.execute(_TABLE)
    db.execute("CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT)")
    db.executemany("INSERT OR REPLACE INTO meta VALUES (?, ?)", [("application", APPLICATION), ("schema", SCHEMA)])
    db.commit()
    return db


def store_files(path: str | os.PathLike[str]) -> tuple[Path, ...]:
    """A store's database file and the files SQLite keeps beside it, symbolic links resolved.

    >>> [p.name for p in store_files("/tmp/r.sqlite")]
    ['r.sqlite', 'r.sqlite-wal', 'r.sqlite-shm', 'r.sqlite-journal']
    """
    real = Path(path).resolve()
    return tuple(Path(f"{real}{suffix}") for suffix in ("", "-wal", "-shm", "-journal"))


def _remove_lock_files(files: Iterable[Path]) -> None:
    """Remove the shared-memory files and the empty journals among ``files`` that exist (a reader's leftovers)."""
    for f in files:
        if f.exists() and (f.name.endswith("-shm") or f.stat().st_size == 0):
            f.unlink()


def default_store_path() -> Path:
    """``results.sqlite`` in the user cache directory of ``recurrence`` (platformdirs): on Linux
    ``$XDG_CACHE_HOME/recurrence`` (``~/.cache/recurrence`` when unset), on macOS
    ``~/Library/Caches/recurrence``, on Windows ``%LOCALAPPDATA%\\recurrence\\Cache``."""
    from platformdirs import user_cache_path

    return user_cache_path("recurrence", appauthor=False) / "results.sqlite"


class ResultStore:
    """Claim results in SQLite, keyed by fingerprint.

    Parameters
    ----------
    path : str or path
        The database file (``":memory:"`` for one that lives as long as the object).
    readonly : bool
        Open for reading only: nothing is created or changed, and a missing
        file is an error.

    Examples
    --------
    >>> import tempfile, os
    >>> from recurrence.records import Outcome
    >>> path = os.path.join(tempfile.mkdtemp(), "r.sqlite")
    >>> ring = Ring.uniform(4, 1, vmax=1, t_wait=0)
    >>> result = RingResult("prop1", "f1", ring, 100, (Outcome(1, "ok"),))
    >>> with ResultStore(path) as store:
    ...     store.put_many([result])
    ...     found = store.load({"prop1": "f1"}, [ring], 100)
    ...     found == {("prop1", ring): result}, store.load({"prop1": "f2"}, [ring], 100)
    (True, {})
    """

    def __init__(self, path: str | os.PathLike[str], *, readonly: bool = False) -> None:
        if not isinstance(path, str | os.PathLike):
            raise ModelTypeError(f"path must be a file name (a str or a path) or ':memory:', got {show(path)}")
        check_bool("readonly", readonly)
        if str(path) == "":
            raise StoreError("the results store needs a file name, got an empty one")
        if str(path) != ":memory:":
            try:
                check_name(path, "the results store", "open")  # its directory is made when missing
            except ModelError as exc:
                raise StoreError(str(exc)) from None
        self.memory = str(path) == ":memory:"
        self._db: sqlite3.Connection | None = None  # None: a new store not yet made, which holds nothing
        self.path, self.readonly = Path(path), readonly
        if self.memory:
            self._db = _create(sqlite3.connect(":memory:"))
            return
        if readonly and not self.path.exists():
            raise StoreError(f"there is no results store at {self.path}")
        if self.path.is_dir():
            raise StoreError(f"the results store {self.path} is a directory")
        kind = self._recognise()
        self._created = [f for f in self.files()[1:] if not f.exists()]  # lock files a reader must not leave
        if readonly:
            self._db = self._open_readonly()
        elif kind == "new":  # made at the first result: a refused or failed run leaves no file
            self._check_creatable()
        else:
            self._db = self._open_writable(kind)

    def files(self) -> tuple[Path, ...]:
        """The database and the files SQLite keeps beside it (journal, WAL, shared memory)."""
        return () if self.memory else store_files(self.path)

    def _check_creatable(self) -> None:
        """Refuse up front a new store whose file could not be made: the first existing folder on its
        path must be a writable directory."""
        folder = self.path.absolute().parent
        while not folder.exists() and not folder.is_symlink() and folder != folder.parent:
            folder = folder.parent
        if not folder.is_dir():
            raise StoreError(f"cannot open the results store {self.path}: {folder} is not a directory")
        if not os.access(folder, os.W_OK | os.X_OK):
            raise StoreError(f"cannot open the results store {self.path}: {folder} is not writable")

    def _made(self) -> sqlite3.Connection:
        """The database, made now if it is new (recognised again: another sweep may have made it meanwhile)."""
        if self._db is None:
            self._db = self._open_writable(self._recognise())
        return self._db

    # --- opening -------------------------------------------------------------------------------

    def _recognise(self) -> str:
        """``"new"``, ``"ours"`` or ``"earlier"``, read without writing; refuse anything else."""
        if not self.path.exists() or self.path.stat().st_size == 0:
            return "new"
        try:
            header = self._read_header(immutable=True)
        except StoreError:
            # the main file alone may be mid-checkpoint by a concurrent sweep: ask again through SQLite's locks
            header = self._read_header(immutable=False)
        entries, meta, columns = header
        tables = {name for kind, name in entries if kind == "table"}
        if not entries:
            return "new"
        if meta.get("application") == APPLICATION and entries == {("table", t) for t in tables} \
                and tables <= _OURS | _EARLIER:
            if meta.get("schema") != SCHEMA:
                raise StoreError(f"the results store {self.path} has schema {meta.get('schema')}, "
                                 f"this version reads {SCHEMA}")
            return "ours"
        if entries == {("table", "results"), ("table", "meta")} and meta == {"schema": "1"} \
                and columns == _EARLIER_COLUMNS:
            return "earlier"
        raise StoreError(f"{self.path} is an SQLite database of something else ("
                         f"{', '.join(f'{k} {n}' for k, n in sorted(entries))}); choose another --store")

    def _read_header(self, *, immutable: bool) -> tuple[set[tuple[str, str]], dict[str, str], tuple[str, ...]]:
        """Every schema entry, the ``meta`` pairs and the columns of ``results``, after an integrity check;
        lock files that SQLite leaves behind are removed."""
        extra = [f for f in self.files()[1:] if not f.exists()]
        try:
            db = self._connect_readonly(immutable=immutable)
            try:
                entries = {(str(k), str(n)) for k, n in db.execute("SELECT type, name FROM sqlite_master")
                           if not str(n).startswith("sqlite_autoindex_")}
                meta = _meta(db) if ("table", "meta") in entries else {}
                columns = tuple(str(r[1]) for r in db.execute("PRAGMA table_info(results)"))
                if entries and db.execute("PRAGMA quick_check").fetchone()[0] != "ok":
                    raise StoreError(f"the results store {self.path} is damaged (integrity check failed)")
            finally:
                db.close()
        except sqlite3.Error as exc:
            raise StoreError(f"{self.path} is not a usable results store: {exc}") from None
        finally:
            _remove_lock_files(extra)  # created by this read only: no other connection was open before it
        return entries, meta, columns

    def _connect_readonly(self, *, immutable: bool = False) -> sqlite3.Connection:
        """A read-only connection; ``immutable`` (no lock files, the main file only) when asked, or where
        SQLite cannot create its lock files (a read-only directory)."""
        if immutable:
            return self._connect_immutable()
        try:
            db = sqlite3.connect(f"{self.path.resolve().as_uri()}?mode=ro", uri=True, timeout=30)
            db.execute("SELECT name FROM sqlite_master LIMIT 1").fetchall()
            return db
        except sqlite3.OperationalError as exc:
            if "unable to open" not in str(exc) and "readonly" not in str(exc):
                raise StoreError(f"{self.path} is not a usable results store: {exc}") from None
        except sqlite3.DatabaseError as exc:
            raise StoreError(f"{self.path} is not a usable results store: {exc}") from None
        return self._connect_immutable()

    def _connect_immutable(self) -> sqlite3.Connection:
        try:
            return sqlite3.connect(f"{self.path.resolve().as_uri()}?mode=ro&immutable=1", uri=True)
        except sqlite3.Error as exc:
            raise StoreError(f"cannot open the results store {self.path}: {exc}") from None

    def _open_readonly(self) -> sqlite3.Connection:
        if self.path.stat().st_size == 0:
            return sqlite3.connect(":memory:")  # an empty file: an empty store
        return self._connect_readonly()

    def _open_writable(self, kind: str) -> sqlite3.Connection:
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            db = sqlite3.connect(self.path, timeout=30)
        except (OSError, sqlite3.Error) as exc:
            raise StoreError(f"cannot open the results store {self.path}: "
                             f"{getattr(exc, 'strerror', None) or exc}") from None
        try:
            db.execute("PRAGMA journal_mode=WAL")
            if kind != "ours":  # a recognised store is not written until there is a result to store
                _create(db)
        except sqlite3.Error as exc:
            db.close()
            raise StoreError(f"cannot write to the results store {self.path}: {exc}") from None
        return db

    # --- reading and writing -------------------------------------------------------------------

    def load(self, fingerprints: Mapping[str, str], rings: Iterable[Ring], max_states: int, *,
             recurrent: Collection[str] = ()) -> dict[tuple[str, Ring], RingResult]:
        """The stored results of these claims (name -> fingerprint) on these rings; the witnesses of the
        claims named in ``recurrent`` that start at their own state must be recurrent.

        Raises
        ------
        StoreError
            If a stored record is not valid JSON of a ring result, is longer than a result on its ring
            can be, or is not consistent with its ring (:mod:`recurrence.consistency`): such a store
            is refused, never shown.
        """
        wanted = {ring_key(r): r for r in rings}
        longest = max((record_limit(r) for r in wanted.values()), default=0)
        out: dict[tuple[str, Ring], RingResult] = {}
        for name, fingerprint in fingerprints.items():
            for key, size, record in self._rows(name, fingerprint, max_states, longest):
                if key in wanted:
                    ring = wanted[key]
                    if record is None or size > record_limit(ring):
                        raise self.damaged(name, ring, f"{size:,} characters, more than the "
                                            f"{record_limit(ring):,} a result on this ring can take")
                    out[(name, ring)] = self._decode(record, name, ring, fingerprint, max_states,
                                                     name in recurrent)
        return out

    def _rows(self, name: str, fingerprint: str, max_states: int,
              longest: int) -> list[tuple[tuple[Any, ...], int, Any]]:
        """``(key, size, record)`` of every row of a claim under a fingerprint; a record longer than
        ``longest`` characters is not read (``None``)."""
        db = self._db
        if db is None:
            return []
        try:
            rows = db.execute(
                "SELECT sites, booths, vmax, t_wait, length(record), "
                "CASE WHEN length(record) <= ? THEN record END FROM claim_results "
                "WHERE claim=? AND fingerprint=? AND max_states=?",
                (longest, name, fingerprint, max_states)).fetchall()
        except sqlite3.OperationalError as exc:
            if "no such table" in str(exc):
                return []
            raise StoreError(f"cannot read the results store {self.path}: {exc}") from None
        except sqlite3.DatabaseError as exc:
            raise StoreError(f"the results store {self.path} is damaged: {exc}") from None
        return [(tuple(r[:4]), int(r[4] or 0), r[5]) for r in rows]

    def damaged(self, name: str, ring: Ring, what: str) -> StoreError:
        """The error for a record of claim ``name`` on ``ring`` that is not to be believed, saying ``what``."""
        waits = ring.t_wait if ring.equal_waits else list(ring.waits)
        rule = "" if ring.rule == "tollbooth" else f", rule {ring.rule}"
        return StoreError(f"the results store {self.path} is damaged: the record of claim {name} on N = "
                          f"{ring.sites}, booths {list(ring.booths)}, V_max = {ring.vmax}, t_wait = {waits}{rule}: "
                          f"{what}; remove the store or choose another --store")

    def _decode(self, record: Any, name: str, ring: Ring, fingerprint: str, max_states: int,
                recurrent: bool) -> RingResult:
        try:
            result = RingResult.from_dict(json.loads(record))
        except (ValueError, TypeError, RecordError) as exc:
            raise self.damaged(name, ring, str(exc)) from None
        except RecursionError:  # JSON nested deeper than Python's stack
            raise self.damaged(name, ring, "its JSON is nested too deep") from None
        if (result.claim, result.ring, result.fingerprint, result.max_states) != (name, ring, fingerprint,
                                                                                   max_states):
            raise self.damaged(name, ring, "it holds another key")
        problem = result_problem(result, ring, recurrent=recurrent)
        if problem is not None:
            raise self.damaged(name, ring, problem)
        return result

    def put_many(self, results: Iterable[RingResult]) -> None:
        """Store results (replacing any under the same key) in one transaction."""
        if self.readonly:
            raise StoreError(f"the results store {self.path} is open read-only")
        rows = [(r.claim, r.fingerprint, *ring_key(r.ring), r.max_states, json.dumps(r.to_dict())) for r in results]
        if not rows:
            return
        db = self._made()
        try:
            with db:
                db.executemany("INSERT OR REPLACE INTO claim_results VALUES (?, ?, ?, ?, ?, ?, ?, ?)", rows)
        except sqlite3.Error as exc:
            raise StoreError(f"cannot write to the results store {self.path}: {exc}") from None

    def discard(self, claim: str, fingerprint: str) -> None:
        """Remove every result of one claim under one fingerprint (a claim found broken)."""
        db = self._db
        if db is None:
            return
        try:
            with db:
                db.execute("DELETE FROM claim_results WHERE claim=? AND fingerprint=?", (claim, fingerprint))
        except sqlite3.Error as exc:
            raise StoreError(f"cannot write to the results store {self.path}: {exc}") from None

    def stored_keys(self) -> list[tuple[str, str, int, int]]:
        """Every ``(claim, fingerprint, max_states)`` the store holds results under, with its number of rows."""
        if self._db is None:
            return []
        try:
            rows = self._db.execute("SELECT claim, fingerprint, max_states, COUNT(*) FROM claim_results "
                                    "GROUP BY claim, fingerprint, max_states ORDER BY claim, fingerprint").fetchall()
        except sqlite3.OperationalError as exc:
            if "no such table" in str(exc):
                return []
            raise StoreError(f"cannot read the results store {self.path}: {exc}") from None
        return [(str(c), str(f), int(m), int(n)) for c, f, m, n in rows]

    def remove(self, keys: Iterable[tuple[str, str, int]]) -> None:
        """Remove every result stored under these ``(claim, fingerprint, max_states)`` in one transaction."""
        if self.readonly:
            raise StoreError(f"the results store {self.path} is open read-only")
        if self._db is None:
            return
        try:
            with self._db:
                self._db.executemany("DELETE FROM claim_results WHERE claim=? AND fingerprint=? AND max_states=?",
                                     list(keys))
        except sqlite3.Error as exc:
            raise StoreError(f"cannot write to the results store {self.path}: {exc}") from None

    def count(self) -> int:
        """Rows stored, over every claim and fingerprint."""
        db = self._db
        if db is None:
            return 0
        try:
            return int(db.execute("SELECT COUNT(*) FROM claim_results").fetchone()[0])
        except sqlite3.OperationalError:
            return 0

    def close(self) -> None:
        if self._db is not None:
            self._db.close()
        if self.readonly and not self.memory:
            _remove_lock_files(self._created)  # made by this reader's connection, which was the only one

    def __enter__(self) -> ResultStore:
        return self

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()
