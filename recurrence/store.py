"""The results store: one SQLite row per checked ring, so a sweep resumes where it stopped.

Rows are keyed by the engine version (:data:`recurrence.verify.ENGINE_VERSION`),
the ring's parameters and the sector-size limit of the sweep.  The database
runs in WAL mode with one commit per ring: a sweep killed at any moment loses
at most the rings in flight.  A file that is not a results database is refused
before anything is written to it.
"""

from __future__ import annotations

import json
import os
import sqlite3
from pathlib import Path
from types import TracebackType
from typing import Any

from recurrence.model import ModelError, Ring

__all__ = ["ResultStore", "StoreError", "default_store_path"]

SCHEMA = 1
_TABLE = """CREATE TABLE IF NOT EXISTS results (
    engine TEXT NOT NULL, sites INTEGER NOT NULL, booths TEXT NOT NULL, vmax INTEGER NOT NULL,
    t_wait INTEGER NOT NULL, max_states INTEGER NOT NULL, record TEXT NOT NULL,
    PRIMARY KEY (engine, sites, booths, vmax, t_wait, max_states))"""


class StoreError(ModelError):
    """A results store that cannot be opened, read or written; the message says which and why."""


def default_store_path() -> Path:
    """``$XDG_CACHE_HOME/recurrence/results.sqlite`` (``~/.cache`` when unset)."""
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "recurrence" / "results.sqlite"


class ResultStore:
    """Ring records in SQLite.

    Examples
    --------
    >>> import tempfile, os
    >>> path = os.path.join(tempfile.mkdtemp(), "r.sqlite")
    >>> ring = Ring.uniform(4, 1, vmax=1, t_wait=0)
    >>> with ResultStore(path, engine="test") as store:
    ...     store.put(ring, 100, {"results": []})
    ...     store.get(ring, 100), store.get(ring, 99)
    ({'results': []}, None)
    """

    def __init__(self, path: str | os.PathLike[str], engine: str, *, readonly: bool = False) -> None:
        self.path, self.engine = Path(path), engine
        if readonly and not self.path.exists():
            raise StoreError(f"there is no results store at {self.path}")
        try:
            if not readonly:
                self.path.parent.mkdir(parents=True, exist_ok=True)
            uri = f"file:{self.path}?mode={'ro' if readonly else 'rwc'}"
            self._db = sqlite3.connect(uri, uri=True, timeout=30)
        except (OSError, sqlite3.Error) as exc:
            raise StoreError(f"cannot open the results store {self.path}: {exc}") from None
        self._check(readonly)

    def _check(self, readonly: bool) -> None:
        try:
            tables = {r[0] for r in self._db.execute("SELECT name FROM sqlite_master WHERE type='table'")}
            if tables - {"results", "meta"}:
                raise StoreError(f"{self.path} is an SQLite database of something else (tables "
                                 f"{', '.join(sorted(tables))}); choose another --store")
            if "results" in tables and self._db.execute("PRAGMA quick_check").fetchone()[0] != "ok":
                raise StoreError(f"the results store {self.path} is damaged (integrity check failed)")
            if not readonly:
                self._db.execute("PRAGMA journal_mode=WAL")
                self._db.execute(_TABLE)
                self._db.execute("CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT)")
                self._db.execute("INSERT OR IGNORE INTO meta VALUES ('schema', ?)", (str(SCHEMA),))
                self._db.commit()
        except sqlite3.Error as exc:
            self._db.close()
            raise StoreError(f"{self.path} is not a usable results store: {exc}") from None

    def _key(self, ring: Ring, max_states: int) -> tuple[Any, ...]:
        return (self.engine, ring.sites, ",".join(map(str, ring.booths)), ring.vmax, ring.t_wait, max_states)

    def get(self, ring: Ring, max_states: int) -> dict[str, Any] | None:
        """The stored record of ``ring``, or ``None``."""
        try:
            row = self._db.execute(
                "SELECT record FROM results WHERE engine=? AND sites=? AND booths=? AND vmax=? "
                "AND t_wait=? AND max_states=?", self._key(ring, max_states)).fetchone()
        except sqlite3.OperationalError as exc:
            if "no such table" in str(exc):
                return None
            raise StoreError(f"cannot read the results store {self.path}: {exc}") from None
        return None if row is None else dict(json.loads(row[0]))

    def put(self, ring: Ring, max_states: int, record: dict[str, Any]) -> None:
        """Store ``record`` for ``ring`` and commit."""
        try:
            self._db.execute("INSERT OR REPLACE INTO results VALUES (?, ?, ?, ?, ?, ?, ?)",
                             (*self._key(ring, max_states), json.dumps(record)))
            self._db.commit()
        except sqlite3.Error as exc:
            raise StoreError(f"cannot write to the results store {self.path}: {exc}") from None

    def count(self) -> int:
        """Records stored for this engine version."""
        try:
            return int(self._db.execute("SELECT COUNT(*) FROM results WHERE engine=?",
                                        (self.engine,)).fetchone()[0])
        except sqlite3.OperationalError:
            return 0

    def close(self) -> None:
        self._db.close()

    def __enter__(self) -> ResultStore:
        return self

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()
