"""The state-space engine on rotation classes: ``T`` on the quotient of ``S(N, n)`` by the ring's rotations.

On a ring mapped to itself by the rotation by ``r`` sites (:mod:`recurrence.symmetry`),
``T`` commutes with the ``m = N / r`` rotations by multiples of ``r``, so it maps
rotation classes to rotation classes.  :func:`explore_quotient` steps only the
representative of each class (its smallest state), canonicalizes the successor
and records the rotation ``o(c)`` with ``T(rep c) = rot^o(c)(rep T(c))``; the
functional graph of the classes is analysed with each class weighted by its
size ``|c|`` (:func:`~recurrence.graph.analyze_functional_graph`).  Every
answer is that of the whole space:

- heights, transient lengths and attractors are constant on a class; counts of
  states are weighted sums over classes, and a state of class ``c`` has
  ``sum |c'| / |c|`` preimages over the classes ``c'`` with ``T(c') = c``
  (``|c|`` divides ``|c'|``: what fixes ``x`` fixes ``T(x)``);
- the recurrent states are few: each recurrent class is expanded into its
  rotations, their successors follow from the recorded rotations without
  stepping (``T(rot^i x) = rot^i T(x)``), and the cycles are labelled exactly as
  the full engine labels them.  A quotient cycle of ``p`` classes of size ``q``
  with ``T^p(rep) = rot^j(rep)`` carries ``gcd(j, q)`` cycles of period
  ``p q / gcd(j, q)``, rotations of each other, each with the same ``⟨V⟩`` and
  a ``1/gcd(j, q)`` share of the classes' basin.

Examples
--------
>>> from recurrence.model import Ring
>>> from recurrence.statespace import explore
>>> q = explore_quotient(Ring.uniform(12, 2, vmax=3, t_wait=2), 6)
>>> q.classes, q.summary() == explore(Ring.uniform(12, 2, vmax=3, t_wait=2), 6, symmetry=False).summary()
(1826, True)
"""

from __future__ import annotations

import multiprocessing as mp
from collections.abc import Iterator
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
import numpy.typing as npt

from recurrence._progress import Progress, sector_note
from recurrence._resources import check_jobs
from recurrence._workers import chunk_pool
from recurrence.batch import batch_step
from recurrence.errors import ModelError
from recurrence.graph import RECURRENT, GraphAnalysis, analyze_functional_graph, label_permutation
from recurrence.indexing import StateIndex
from recurrence.model import Ring, State
from recurrence.statespace import (
    CHUNK,
    Attractor,
    StateSpace,
    attractor_table,
    moves_dtype,
    state_space_summary,
)
from recurrence.symmetry import Rotations, class_count

__all__ = ["QuotientExploration", "Recurrent", "class_dtype", "explore_quotient"]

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


@dataclass(frozen=True, eq=False)
class QuotientExploration:
    """``T`` on the rotation classes of ``S(N, n)``, answering as :class:`~recurrence.statespace.Exploration`
    does for the whole space (``state``, ``recurrent_indices``, ``in_image``, ``attractors``, ``summary``,
    ``cycle_states``, ``cycle_starts``, ``periods``).

    Attributes
    ----------
    group : Rotations
    words : ndarray of uint64
        The representative of each class, increasing (so class order is rank order).
    sizes, rotation : ndarray
        Each class's size, and the rotation ``o`` with ``T(rep c) = rot^o(rep T(c))``.
    class_successor : ndarray of int
        The class of ``T`` of each class.
    class_moves : ndarray
        The total moves of one step from each class (the same for all its states).
    class_graph : GraphAnalysis
        The weighted analysis of the classes: counts of states, heights and cycles of classes.

    These three are indexed by class, not by state; they are named apart from
    :class:`~recurrence.statespace.Exploration`'s ``successor``, ``moves`` and
    ``graph`` (indexed by state) so that code written for the whole space fails
    loudly here instead of reading a class where it expects a state.  Per-state
    answers: ``state``, ``heights``, ``attractor_of``, ``transients``, ``in_image``.
    recurrent : Recurrent
        The cycles of the whole space.
    """

    ring: Ring
    cars: int
    index: StateIndex
    group: Rotations
    words: U64
    sizes: IntArray
    rotation: IntArray
    class_successor: IntArray
    class_moves: IntArray
    class_graph: GraphAnalysis
    recurrent: Recurrent

    @property
    def classes(self) -> int:
        """The number of rotation classes."""
        return int(self.words.size)

    @property
    def cycle_states(self) -> npt.NDArray[np.int64]:
        return self.recurrent.cycle_states

    @property
    def cycle_starts(self) -> npt.NDArray[np.int64]:
        return self.recurrent.cycle_starts

    @property
    def periods(self) -> tuple[int, ...]:
        return self.recurrent.periods

    def state(self, i: int) -> State:
        """The state with (full) index ``i``."""
        return self.index.unrank(int(i))

    def class_state(self, c: int, rotation: int = 0) -> State:
        """The representative of class ``c`` moved by ``rotation`` blocks."""
        word = self.group.rotate(self.words[c:c + 1], rotation)
        return self.group.state(int(word[0]))

    def recurrent_indices(self) -> npt.NDArray[np.int64]:
        """Full indices of the recurrent states, cycle by cycle."""
        return self.recurrent.cycle_states

    def class_of(self, ranks: npt.NDArray[np.int64]) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
        """The class of each full index, and the rotation ``a`` with ``state = rot^a(rep)``.

        >>> q = explore_quotient(Ring.uniform(4, 2, vmax=1, t_wait=0), 1)
        >>> [a.tolist() for a in q.class_of(np.arange(4))], q.class_state(0, 1) == q.state(2)
        ([[0, 1, 0, 1], [0, 0, 1, 1]], True)
        """
        words = self.group.words(*self.index.unrank_batch(ranks))
        canon, offset = self.group.canonical(words)
        c = np.searchsorted(self.words, canon).astype(np.int64)
        return c, (self.group.blocks - offset) % self.group.blocks % self.sizes[c].astype(np.int64)

    def heights(self, indices: npt.NDArray[np.int64]) -> npt.NDArray[np.uint32]:
        """The height of each state given by (full) index: its class's height."""
        return self.class_graph.height[self.class_of(np.asarray(indices, dtype=np.int64))[0]]

    def _settle(self, indices: npt.NDArray[np.int64]) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
        """Walk each state to its cycle on the classes: ``T(rot^a rep c) = rot^(a + o(c)) rep T(c)``.
        Returns the full index of the recurrent state reached and the steps taken."""
        c, a = self.class_of(np.asarray(indices, dtype=np.int64))
        steps = np.zeros(c.size, dtype=np.int64)
        height, succ = self.class_graph.height, self.class_successor.astype(np.int64)
        while True:
            moving = height[c] != RECURRENT
            if not moving.any():
                break
            nxt = succ[c]
            a = np.where(moving, (a + self.rotation[c].astype(np.int64)) % self.sizes[nxt].astype(np.int64), a)
            c, steps = np.where(moving, nxt, c), steps + moving
        return self.index.rank_batch(*self.group.arrays(_rotated(self.group, self.words[c], a))), steps

    def attractor_of(self, indices: npt.NDArray[np.int64]) -> npt.NDArray[np.int64]:
        """The number of the attractor of the whole space each state given by (full) index ends on."""
        rec = self.recurrent
        order = np.argsort(rec.cycle_states)
        cycle_of = np.repeat(np.arange(rec.cycle_starts.size), rec.periods)
        reached, _ = self._settle(indices)
        return cycle_of[order[np.searchsorted(rec.cycle_states[order], reached)]].astype(np.int64)

    def transients(self, indices: npt.NDArray[np.int64]) -> npt.NDArray[np.int64]:
        """The number of steps from each state given by (full) index to its cycle."""
        return self._settle(indices)[1]

    def in_image(self, k: int) -> npt.NDArray[np.bool_]:
        """Mask over the whole space of ``T^k(S)`` (one pass over every state)."""
        out = np.empty(self.index.size, dtype=np.bool_)
        height = self.class_graph.height
        for start in range(0, self.index.size, CHUNK):
            ids = np.arange(start, min(self.index.size, start + CHUNK), dtype=np.int64)
            out[ids] = height[self.class_of(ids)[0]] >= min(k, RECURRENT)
        return out

    def attractors(self) -> tuple[Attractor, ...]:
        """The attractor table of the whole space, cycles numbered by their smallest state."""
        rec = self.recurrent
        return attractor_table(self.ring, self.cars, self.index, rec.cycle_states, rec.cycle_starts,
                               rec.periods, rec.basin_sizes, rec.moves)

    def summary(self) -> StateSpace:
        """The :class:`~recurrence.statespace.StateSpace` table of the whole space."""
        first: dict[int, int] = {}  # the cycles over one quotient cycle are the rotations of each other
        rotation_of = tuple(first.setdefault(g, i) for i, g in enumerate(self.recurrent.group.tolist()))
        return state_space_summary(self.ring, self.cars, self.class_graph, self.attractors(), rotation_of)

    @cached_property
    def _down(self) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
        """Per class, its preimage classes one height below, as (sorted classes, start offsets)."""
        succ = self.class_successor.astype(np.int64)
        height = self.class_graph.height.astype(np.int64)
        below = np.flatnonzero((height < RECURRENT) & (height[succ] == height + 1))
        order = below[np.argsort(succ[below], kind="stable")]
        starts = np.searchsorted(succ[order], np.arange(self.classes + 1))
        return order, starts

    def preimage_chain(self, c: int, h: int) -> State:
        """The state ``h`` steps before the representative of class ``c`` (of height ``h``) that the whole
        space's walk picks: at each step the smallest preimage one height below."""
        order, starts = self._down
        group, a = self.group, 0
        for _ in range(h):
            best: tuple[int, int, int] | None = None
            for p in order[starts[c]:starts[c + 1]].tolist():
                q_c, q_p = int(self.sizes[c]), int(self.sizes[p])
                first = (a - int(self.rotation[p])) % q_c
                for i in range(first, q_p, q_c):
                    word = int(group.rotate(self.words[p:p + 1], i)[0])
                    if best is None or word < best[0]:
                        best = (word, p, i)
            assert best is not None, "a state of height h >= 1 has a preimage of height h - 1"
            _, c, a = best
        return self.class_state(c, a)


def explore_quotient(
    ring: Ring, cars: int, *, progress: bool | None = False, jobs: int = 1
) -> QuotientExploration:
    """Explore ``S(N, n)`` on its rotation classes (see the module docstring); the caller checks memory.

    Raises
    ------
    ModelError
        If the ring has no rotation symmetry the engine can use (:meth:`Rotations.of` is ``None``).

    Examples
    --------
    >>> q = explore_quotient(Ring.uniform(6, 2, vmax=2, t_wait=1), 4)
    >>> q.classes, q.class_graph.size, q.sizes.tolist()[:4], [a.period for a in q.attractors()]
    (23, 41, [2, 2, 2, 2], [2, 2, 2])
    """
    check_jobs(jobs)
    group = Rotations.of(ring)
    if group is None:
        raise ModelError(f"the ring of {ring.sites} sites with booths {list(ring.booths)} has no rotation "
                         "symmetry the quotient engine can use")
    index = StateIndex(ring, cars)
    words, sizes = _representatives(group, cars)
    succ, rotation, moves = _successors(group, words, sizes, ring, cars, progress, jobs)
    del words
    with Progress(succ.size, "basins", progress) as bar:
        bar.note(f"{sector_note(ring, cars, index.size)} in {succ.size:,} classes")
        graph = analyze_functional_graph(succ, bar, weights=sizes)
        bar.advance(succ.size - bar.done)  # the recurrent classes, which the peeling does not count
    words, _ = _representatives(group, cars)
    recurrent = _expand(group, index, words, sizes, succ, rotation, moves, graph)
    return QuotientExploration(ring, cars, index, group, words, sizes, rotation, succ, moves, graph, recurrent)


def _representatives(group: Rotations, cars: int) -> tuple[U64, IntArray]:
    """Every representative and class size, filled into arrays of the exact class count."""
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


def _successors(
    group: Rotations, words: U64, sizes: IntArray, ring: Ring, cars: int, progress: bool | None, jobs: int
) -> tuple[IntArray, IntArray, IntArray]:
    size = int(words.size)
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
        if jobs <= 1 or len(starts) < 4 or "fork" not in mp.get_all_start_methods():
            yield from map(_chunk, starts)
            return
        with chunk_pool(jobs) as pool:
            yield from pool.imap_unordered(_chunk, starts)
    finally:
        _WORKER = None


def _rotated(group: Rotations, words: U64, turns: npt.NDArray[np.int64]) -> U64:
    """Each word rotated by its own number of blocks."""
    out = np.empty(words.size, dtype=np.uint64)
    for i in np.unique(turns).tolist():
        at = turns == i
        out[at] = group.rotate(words[at], i)
    return out


def _expand(
    group: Rotations, index: StateIndex, words: U64, sizes: IntArray, succ: IntArray, rotation: IntArray,
    moves: IntArray, graph: GraphAnalysis,
) -> Recurrent:
    """Every recurrent state of the whole space, its successor and cycle, from the recurrent classes."""
    classes = np.sort(graph.cycle_states)
    q = sizes[classes].astype(np.int64)
    base = np.concatenate(([0], np.cumsum(q)[:-1])).astype(np.int64)
    owner = np.repeat(np.arange(classes.size), q)
    turn = np.arange(owner.size) - base[owner]
    ranks = index.rank_batch(*group.arrays(_rotated(group, words[classes[owner]], turn)))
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
