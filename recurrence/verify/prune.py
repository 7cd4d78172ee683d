"""Pruning a results store: removing the rows that no current fingerprint can read.

Every result is stored under the fingerprint of the code that computed it
(:mod:`recurrence.verify.fingerprint`).  After the package or a claim changes, the
earlier rows are never read again (their cases are recomputed once, under the new
fingerprints) but stay in the file.  :func:`prune` removes them: a row of a claim
of the run is kept only when its fingerprint is the claim's current one
(exhaustive rows) or joins the claim's current fingerprint to the current
sampling code (sampled rows, whatever their sampling parameters).  Rows of claims
the run does not know (a claims file not given) are kept and counted: their
current fingerprints cannot be computed without their code.

Examples
--------
>>> from dataclasses import replace
>>> from recurrence.claims import claim
>>> from recurrence.verify import Grid, verify
>>> grid = Grid(max_sites=3, vmax=(1,), t_wait=(0,))
>>> with ResultStore(":memory:") as store:
...     _ = verify(grid, ["prop1"], store=store)
...     rows = store.load({"prop1": claim_fingerprint(claim("prop1"))}, grid.rings(), grid.max_states)
...     store.put_many([replace(r, fingerprint="earlier code") for r in rows.values()])
...     prune(store, [claim("prop1")]).to_dict()
{'removed': 5, 'kept': 5, 'unknown_claims': 0}
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

from recurrence.claims import Claim
from recurrence.store import ResultStore
from recurrence.verify.fingerprint import claim_fingerprint, readable_sampled

__all__ = ["Pruned", "prune"]


@dataclass(frozen=True)
class Pruned:
    """What :func:`prune` did: rows removed, rows kept (readable by the current code), and rows kept because
    their claim is not one of the run's."""

    removed: int
    kept: int
    unknown_claims: int

    def to_dict(self) -> dict[str, Any]:
        """The counts, by name."""
        return {"removed": self.removed, "kept": self.kept, "unknown_claims": self.unknown_claims}

    def to_json(self) -> str:
        """:meth:`to_dict` as JSON text."""
        return json.dumps(self.to_dict())

    def line(self) -> str:
        """The one line ``verify --prune`` prints."""
        other = (f"; {self.unknown_claims:,} rows of claims not in this run kept (name their claims file with "
                 "--claims-from to prune them too)" if self.unknown_claims else "")
        return f"removed {self.removed:,} rows that no current fingerprint reads; {self.kept:,} rows kept{other}"


def prune(store: ResultStore, claims: Iterable[Claim]) -> Pruned:
    """Remove from ``store`` every row of these claims that the current code cannot read (see the module
    docstring); rows of other claims are kept."""
    current = {c.name: (c, claim_fingerprint(c)) for c in claims}
    stale, removed, kept, unknown = [], 0, 0, 0
    for name, fingerprint, max_states, rows in store.stored_keys():
        if name not in current:
            unknown += rows
            continue
        c, now = current[name]
        readable = readable_sampled(fingerprint, c) if max_states == 0 else fingerprint == now
        if readable:
            kept += rows
        else:
            stale.append((name, fingerprint, max_states))
            removed += rows
    if stale:
        store.remove(stale)
    return Pruned(removed, kept, unknown)
