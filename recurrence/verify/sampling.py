"""The sampling engine: seeded random states of a sector evolved to their exact cycles, as sectors of attractors.

The exhaustive sweep enumerates ``S(N, n)`` and stops near ``N = 12``.  The
sampled sweep asks the same claims of uniform rings of hundreds or thousands of
sites: seeded random states uniform over ``S(N, n)`` (as
:func:`recurrence.ensemble.ensemble_states` draws them) are evolved to their exact
cycles by the batched engine, distinct attractors are told apart exactly, and
the attractors reached are handed to the claims as
:class:`~recurrence.exploration.Sector` chunks of whole cycles
(:func:`sampled_sectors`).  The key step of Lemma 2, a claim about ``T²(S)``,
is also evaluated on the second images ``T²(x0)`` of the sampled states, which
the first chunk carries.  How the claims are run on those chunks and what a
sampled verdict says is :mod:`recurrence.verify.sampled`.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from recurrence import _ensemble_engine as engine
from recurrence._resources import memory_limit
from recurrence.ensemble import ensemble_memory, ensemble_states
from recurrence.errors import MemoryLimitError
from recurrence.exploration import SecondImages, Sector
from recurrence.model import Ring

__all__ = ["BYTES_PER_CELL", "CHUNK_BYTES", "Unclosed", "case_sectors", "chunk_budget", "estimate_case_memory",
           "sampled_sectors"]

BYTES_PER_CELL = 96
"""Bytes per site and state the claims' site-major arrays take at most (the state, speeds, blockers,
clusters and their temporaries, int64 where the :class:`~recurrence.exploration.Sector` makes them so)."""

CHUNK_BYTES = 256 * 2**20
"""The memory one chunk of cycle states may take for its claims' arrays (at least one whole cycle)."""



# --- one case: sampled states to chunks of whole cycles ------------------------------------------

IntArray = npt.NDArray[np.int64]


def sampled_sectors(
    ring: Ring, cars: int, samples: int, *, seed: int = 0, max_steps: int | None = 10**6,
    max_memory: int | None = None, chunk_bytes: int | None = None,
) -> Iterator[Sector]:
    """The distinct attractors reached from ``samples`` random states of ``S(N, n)``, as sectors of whole cycles.

    The states are :func:`recurrence.ensemble.ensemble_states` (weighting
    ``"state"``) of ``seed``; their orbits are found by the batched engine,
    each row is stepped to its cycle, and two rows are the same attractor
    when one's cycle passes through the other's first cycle state (states
    compared exactly).  Each yielded :class:`~recurrence.exploration.Sector` holds
    whole cycles, at most ``chunk_bytes // (N * BYTES_PER_CELL)`` states unless
    one cycle alone is longer (``chunk_bytes`` defaults to :func:`chunk_budget`);
    the first also carries the second images ``T²(x0)`` of the sampled states (``second_images``), the others none.
    Orbits not closed within ``max_steps`` are left out (:func:`check_ring_sampled` counts them).

    Raises
    ------
    MemoryLimitError
        If one cycle's arrays would exceed ``max_memory`` (default 80% of the
        memory available), before they are made.

    Examples
    --------
    >>> ring = Ring.uniform(5, 1, vmax=2, t_wait=1)
    >>> sectors = list(sampled_sectors(ring, 3, 16, seed=0))
    >>> [s.periods.tolist() for s in sectors], sectors[0].second_images.size
    ([[2, 2]], 16)
    >>> from recurrence.model import format_state
    >>> [format_state(ring, s) for s in sectors[0].states()]
    ['[1:1]0101', '[1]0011', '[1]0101', '[1:1]1010']
    """
    yield from case_sectors(ring, cars, samples, seed, max_steps, max_memory, chunk_bytes, Unclosed())


@dataclass
class Unclosed:
    """How many sampled orbits of a case did not close within the step budget (known before the first chunk)."""

    rows: int = 0


def case_sectors(ring: Ring, cars: int, samples: int, seed: int, max_steps: int | None, max_memory: int | None,
                  chunk_bytes: int | None, unclosed: Unclosed) -> Iterator[Sector]:
    """:func:`sampled_sectors`, setting ``unclosed.rows`` before anything is yielded."""
    tab = engine.Tables.of(ring)
    x0 = engine.encode(ring, list(ensemble_states(ring, cars, samples, seed=seed, weighting="state",
                                               max_memory=max_memory)))
    out = engine.orbits(tab, x0, max_steps, None)
    images = _second_images(tab, ring, x0)
    closed = np.flatnonzero(out.period >= 0)
    unclosed.rows = samples - int(closed.size)
    if not closed.size:
        return
    entries = _advance(tab, x0.take(closed), out.transient[closed])
    periods = out.period[closed]
    reps = _distinct(tab, entries, periods, out.cycle_moves[closed])
    limit = memory_limit(max_memory)
    budget = chunk_budget(limit) if chunk_bytes is None else chunk_bytes
    per_chunk = max(1, budget // (ring.sites * BYTES_PER_CELL))
    none, zero = np.zeros((ring.sites, 0), dtype=np.bool_), np.zeros((ring.sites, 0), dtype=np.int16)
    empty = SecondImages(none, zero, none.copy(), zero.copy())
    for chunk in _chunks(reps, periods, per_chunk):
        _check_cycle_memory(ring, int(periods[chunk].sum()), limit)
        occ, wait, starts = _cycle_arrays(tab, ring, entries.take(chunk), periods[chunk])
        yield Sector(ring, cars, occ, wait, starts, periods[chunk].copy(), second_images=images)
        images = empty


def _site_major(ring: Ring, batch: engine.Batch) -> tuple[npt.NDArray[np.bool_], npt.NDArray[Any]]:
    rows = batch.rows
    occ = np.zeros((ring.sites, rows), dtype=np.bool_)
    wait = np.zeros((ring.sites, rows), dtype=batch.wait.dtype)
    cols = np.broadcast_to(np.arange(rows)[:, None], batch.pos.shape)
    occ[batch.pos, cols] = True
    wait[batch.pos, cols] = batch.wait
    return occ, wait


def _second_images(tab: engine.Tables, ring: Ring, x0: engine.Batch) -> SecondImages:
    twice = engine.step(tab, engine.step(tab, x0)[0])[0]
    return SecondImages(*_site_major(ring, twice), *_site_major(ring, x0))


def _advance(tab: engine.Tables, batch: engine.Batch, by: IntArray) -> engine.Batch:
    """Row ``i`` stepped ``by[i]`` times."""
    cur = batch.copy()
    for t in range(int(by.max(initial=0))):
        live = np.flatnonzero(by > t)
        nxt = engine.step(tab, cur.take(live))[0]
        cur.pos[live], cur.wait[live] = nxt.pos, nxt.wait
    return cur


def _row_key(batch: engine.Batch, r: int) -> bytes:
    return bytes(batch.pos[r].tobytes()) + bytes(batch.wait[r].tobytes())


def _distinct(tab: engine.Tables, entries: engine.Batch, periods: IntArray, moves: IntArray) -> list[int]:
    """One row per distinct attractor (the first to reach it).  Rows on one attractor have the same period
    and moves per period; among rows that share them, a row whose cycle passes through another row's entry
    state is merged with it (exact byte equality of canonical rows)."""
    parent = list(range(entries.rows))

    def root(r: int) -> int:
        while parent[r] != r:
            parent[r] = parent[parent[r]]
            r = parent[r]
        return r

    _, group, size = np.unique(np.stack([periods, moves], axis=1), axis=0, return_inverse=True,
                               return_counts=True)
    shared = np.flatnonzero(size[group.ravel()] > 1)  # rows that may be on another row's attractor
    first: dict[bytes, int] = {}
    for r in shared.tolist():
        first.setdefault(_row_key(entries, r), r)
    live, cur = shared, entries.take(shared)
    for t in range(int(periods[shared].max(initial=0))):
        for i, r in enumerate(live.tolist()):
            other = first.get(_row_key(cur, i))
            if other is not None and root(other) != root(r):
                a, b = sorted((root(other), root(r)))
                parent[b] = a
        keep = periods[live] > t + 1
        live, cur = live[keep], engine.step(tab, cur.take(keep))[0]
    return sorted({root(r) for r in range(entries.rows)})


def _chunks(reps: list[int], periods: IntArray, per_chunk: int) -> Iterator[IntArray]:
    chunk: list[int] = []
    size = 0
    for r in reps:
        if chunk and size + int(periods[r]) > per_chunk:
            yield np.array(chunk, dtype=np.int64)
            chunk, size = [], 0
        chunk.append(r)
        size += int(periods[r])
    if chunk:
        yield np.array(chunk, dtype=np.int64)


def _check_cycle_memory(ring: Ring, states: int, limit: int) -> None:
    need = ring.sites * states * BYTES_PER_CELL
    if need > limit:
        raise MemoryLimitError(
            f"an attractor of {states:,} states on N = {ring.sites} sites (booths {len(ring.booths)}, V_max = "
            f"{ring.vmax}, t_wait = {ring.t_wait}) needs about {need / 2**30:.2f} GiB for its claims' arrays; "
            f"the limit is {limit / 2**30:.2f} GiB (raise --max-memory)")


def _cycle_arrays(tab: engine.Tables, ring: Ring, entries: engine.Batch,
                  periods: IntArray) -> tuple[npt.NDArray[np.bool_], npt.NDArray[Any], IntArray]:
    """Every state of each row's cycle, site-major, cycle after cycle in orbit order from the entry state."""
    starts = np.concatenate(([0], np.cumsum(periods)[:-1])).astype(np.int64)
    total = int(periods.sum())
    occ = np.zeros((ring.sites, total), dtype=np.bool_)
    wait = np.zeros((ring.sites, total), dtype=entries.wait.dtype)
    live, cur = np.arange(entries.rows), entries
    for t in range(int(periods.max(initial=0))):
        cols = np.broadcast_to((starts[live] + t)[:, None], cur.pos.shape)
        occ[cur.pos, cols] = True
        wait[cur.pos, cols] = cur.wait
        keep = periods[live] > t + 1
        live, cur = live[keep], engine.step(tab, cur.take(keep))[0]
    return occ, wait, starts


def chunk_budget(limit: int) -> int:
    """The bytes a chunk of cycle states may take under a memory limit: :data:`CHUNK_BYTES`, or a quarter
    of the limit when that is less.

    >>> chunk_budget(2**40) == CHUNK_BYTES, chunk_budget(2**20)
    (True, 262144)
    """
    return min(CHUNK_BYTES, limit // 4)


def estimate_case_memory(ring: Ring, cars: int, samples: int, chunk_bytes: int = CHUNK_BYTES) -> int:
    """Bytes one case needs, roughly: the batched orbits of its samples and one chunk (of at least one
    state) of cycle states.

    >>> estimate_case_memory(Ring.uniform(1000, 100, 4, 2), 500, 32) // 2**20
    260
    """
    chunk = max(1, chunk_bytes // (ring.sites * BYTES_PER_CELL)) * ring.sites * BYTES_PER_CELL
    return ensemble_memory(cars * samples, ring.sites * samples) + chunk


