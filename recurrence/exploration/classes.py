"""The rotation classes of a sector and their step: representatives, the class successor table, and the
recurrent states of the whole space expanded from the recurrent classes.

On a ring mapped to itself by the rotation by ``r`` sites (:mod:`recurrence.symmetry`),
``T`` commutes with the ``m = N / r`` rotations by multiples of ``r``, so it maps
rotation classes to rotation classes.  :func:`class_successors` steps only the
representative of each class (its smallest state, :func:`representatives`),
canonicalizes the successor and records the rotation ``o(c)`` with
``T(rep c) = rot^o(c)(rep T(c))``.  :func:`expand_recurrent` expands each
recurrent class into its rotations; their successors follow from the recorded
rotations without stepping (``T(rot^i x) = rot^i T(x)``), and the cycles are
labelled exactly as the whole-space engine labels them.  A quotient cycle of
``p`` classes of size ``q`` with ``T^p(rep) = rot^j(rep)`` carries ``gcd(j, q)``
cycles of period ``p q / gcd(j, q)``, rotations of each other, each with the same
``⟨V⟩`` and a ``1/gcd(j, q)`` share of the classes' basin.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from recurrence._progress import Progress, sector_note
from recurrence.batch import batch_step
from recurrence.exploration.steps import CHUNK, map_chunks, moves_dtype
from recurrence.graph import GraphAnalysis, label_permutation
from recurrence.indexing import StateIndex
from recurrence.symmetry import Rotations, class_count

__all__ = ["Recurrent", "class_dtype", "class_successors", "expand_recurrent", "representatives", "rotated"]

U64 = npt.NDArray[np.uint64]
IntArray = npt.NDArray[np.integer[Any]]


def class_dtype(blocks: int) -> type[np.unsignedinteger[Any]]:
    """The integer type of class sizes and rotations for a group of ``blocks`` rotations.

    >>> class_dtype(12), class_dtype(300)
    (<class 'numpy.uint8'>, <class 'numpy.uint16'>)
    """
    return next(t for t in (np.uint8, np.uint16, np.uint32, np.uint64) if blocks <= np.iinfo(t).max)


@dataclass(frozen=True, eq=False)
class Recurrent:
    """The recurrent states of the whole space, expanded from the recurrent classes.

    ``cycle_states`` are full ranks cycle after cycle in orbit order, numbered and
    started exactly as :class:`~recurrence.graph.GraphAnalysis` numbers them;
    ``basin_sizes`` per cycle; ``group`` per cycle: the quotient cycle it lies over.
    """

    cycle_states: npt.NDArray[np.int64]
    cycle_starts: npt.NDArray[np.int64]
    basin_sizes: tuple[int, ...]
    group: npt.NDArray[np.int64]
    moves: IntArray

    @property
    def periods(self) -> tuple[int, ...]:
        ends = [*self.cycle_starts[1:].tolist(), int(self.cycle_states.size)]
        return tuple(e - s for s, e in zip(self.cycle_starts.tolist(), ends, strict=True))


def representatives(group: Rotations, cars: int) -> tuple[U64, IntArray]:
    """Every representative (increasing) and class size, filled into arrays of the exact class count.

    >>> from recurrence.model import Ring
    >>> words, sizes = representatives(Rotations.of(Ring.uniform(4, 2, vmax=1, t_wait=0)), 1)
    >>> words.size, sizes.tolist()
    (2, [2, 2])
    """
    total = class_count(group.ring, cars)
    words = np.empty(total, dtype=np.uint64)
    sizes = np.empty(total, dtype=class_dtype(group.blocks))
    filled = 0
    for w, q in group.representatives(cars, CHUNK):
        words[filled:filled + w.size] = w
        sizes[filled:filled + w.size] = q
        filled += w.size
    assert filled == total, "the representatives are the classes Burnside's lemma counts"
    return words, sizes


_WORKER: tuple[Rotations, U64, IntArray] | None = None


def _chunk(start: int) -> tuple[int, npt.NDArray[np.int64], npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    assert _WORKER is not None
    group, words, sizes = _WORKER
    chunk = words[start:start + CHUNK]
    occ, wait = group.arrays(chunk)
    new_occ, new_wait, mv = batch_step(group.ring, occ, wait)
    canon, offset = group.canonical(group.words(new_occ, new_wait))
    c = _locate(words, canon)
    m = group.blocks
    return start, c, (m - offset) % m % sizes[c].astype(np.int64), mv


def _locate(words: U64, canon: U64) -> npt.NDArray[np.int64]:
    """The position of each representative among ``words`` (sorted): searched in increasing order, so that
    consecutive searches walk nearby entries (three times faster than in random order on 10^7 words)."""
    order = np.argsort(canon)
    out = np.empty(canon.size, dtype=np.int64)
    out[order] = np.searchsorted(words, canon[order])
    return out


def class_successors(
    group: Rotations, words: U64, sizes: IntArray, cars: int, progress: bool | None, jobs: int
) -> tuple[IntArray, IntArray, IntArray]:
    """``T`` on the classes: the class of the successor of each, the rotation ``o``, and the total moves.

    >>> from recurrence.model import Ring
    >>> group = Rotations.of(Ring.uniform(4, 2, vmax=1, t_wait=0))
    >>> [a.tolist() for a in class_successors(group, *representatives(group, 1), 1, False, 1)]
    [[1, 0], [1, 0], [1, 1]]
    """
    ring, size = group.ring, int(words.size)
    succ = np.empty(size, dtype=np.int32 if size < 2**31 else np.int64)
    rotation = np.empty(size, dtype=sizes.dtype)
    moves = np.empty(size, dtype=moves_dtype(ring, cars))
    with Progress(size, f"T on the classes of S({ring.sites},{cars})", progress) as bar:
        bar.note(f"{sector_note(ring, cars, int(sizes.sum()))} in {size:,} classes")
        for start, c, o, mv in _chunks(group, words, sizes, range(0, size, CHUNK), jobs):
            succ[start:start + c.size] = c
            rotation[start:start + c.size] = o
            moves[start:start + c.size] = mv
            bar.advance(c.size)
    return succ, rotation, moves  # type: ignore[return-value]


def _chunks(
    group: Rotations, words: U64, sizes: IntArray, starts: range, jobs: int
) -> Iterator[tuple[int, npt.NDArray[np.int64], npt.NDArray[np.int64], npt.NDArray[np.int64]]]:
    global _WORKER
    _WORKER = (group, words, sizes)  # inherited by forked workers
    try:
        yield from map_chunks(_chunk, starts, jobs)
    finally:
        _WORKER = None


def rotated(group: Rotations, words: U64, turns: npt.NDArray[np.int64]) -> U64:
    """Each word rotated by its own number of blocks.

    >>> from recurrence.model import Ring
    >>> group = Rotations.of(Ring.uniform(4, 2, vmax=1, t_wait=0))
    >>> w = group.rotate(np.array([5], dtype=np.uint64), 0)
    >>> rotated(group, np.repeat(w, 2), np.array([0, 2])).tolist() == [int(w[0])] * 2
    True
    """
    out = np.empty(words.size, dtype=np.uint64)
    for i in np.unique(turns).tolist():
        at = turns == i
        out[at] = group.rotate(words[at], i)
    return out


def expand_recurrent(
    group: Rotations, index: StateIndex, words: U64, sizes: IntArray, succ: IntArray, rotation: IntArray,
    moves: IntArray, graph: GraphAnalysis,
) -> Recurrent:
    """Every recurrent state of the whole space, its successor and cycle, from the recurrent classes.

    >>> from recurrence.model import Ring
    >>> from recurrence.exploration import explore_quotient
    >>> explore_quotient(Ring.uniform(6, 2, vmax=2, t_wait=1), 4).recurrent.periods
    (2, 2, 2)
    """
    classes = np.sort(graph.cycle_states)
    q = sizes[classes].astype(np.int64)
    base = np.concatenate(([0], np.cumsum(q)[:-1])).astype(np.int64)
    owner = np.repeat(np.arange(classes.size), q)
    turn = np.arange(owner.size) - base[owner]
    ranks = index.rank_batch(*group.arrays(rotated(group, words[classes[owner]], turn)))
    # T(rot^i rep c) = rot^(i + o(c)) rep T(c): position of the successor among the expanded states
    nxt = np.searchsorted(classes, succ[classes[owner]])
    to = base[nxt] + (turn + rotation[classes[owner]].astype(np.int64)) % q[nxt]
    by_rank = np.argsort(ranks)
    where = np.empty_like(by_rank)
    where[by_rank] = np.arange(by_rank.size)
    ordered, starts, cycle_of = label_permutation(where[to[by_rank]])
    position = by_rank[ordered]  # expanded position of each recurrent state, cycle by cycle
    over = graph.attractor[classes[owner[position[starts]]]].astype(np.int64)
    lying = np.bincount(over, minlength=graph.cycle_count)
    basins = tuple(graph.basin_sizes[g] // int(lying[g]) for g in over.tolist())
    del cycle_of
    return Recurrent(ranks[position].astype(np.int64), starts, basins, over,
                     moves[classes[owner[position]]])
