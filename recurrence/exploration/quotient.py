"""The rotation-quotient engine: ``T`` on the rotation classes of ``S(N, n)``, answering as the whole space.

On a ring mapped to itself by a rotation, :func:`explore_quotient` steps only the
representative of each rotation class (:mod:`recurrence.exploration.classes`)
and analyses the functional graph of the classes with each class weighted by
its size ``|c|`` (:func:`~recurrence.graph.analyze_functional_graph`).  Every
answer of the :class:`QuotientExploration` it returns is that of the whole space
(the :class:`~recurrence.exploration.explored.Explored` protocol):

- heights, transient lengths and attractors are constant on a class; counts of
  states are weighted sums over classes, and a state of class ``c`` has
  ``sum |c'| / |c|`` preimages over the classes ``c'`` with ``T(c') = c``
  (``|c|`` divides ``|c'|``: what fixes ``x`` fixes ``T(x)``);
- the recurrent states are few: each recurrent class is expanded into its
  rotations, and the cycles are labelled exactly as the whole-space engine
  labels them (:func:`~recurrence.exploration.classes.expand_recurrent`).

Examples
--------
>>> from recurrence.model import Ring
>>> from recurrence.exploration import explore
>>> q = explore_quotient(Ring.uniform(12, 2, vmax=3, t_wait=2), 6)
>>> q.classes, q.summary() == explore(Ring.uniform(12, 2, vmax=3, t_wait=2), 6, symmetry=False).summary()
(1826, True)
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
import numpy.typing as npt

from recurrence._progress import Progress, sector_note
from recurrence._resources import check_jobs
from recurrence.errors import ModelError
from recurrence.exploration.classes import (
    Recurrent,
    class_successors,
    expand_recurrent,
    representatives,
    rotated,
)
from recurrence.exploration.explored import Representatives
from recurrence.exploration.steps import CHUNK
from recurrence.exploration.summary import Attractor, StateSpace, attractor_table, state_space_summary
from recurrence.graph import RECURRENT, GraphAnalysis, analyze_functional_graph
from recurrence.indexing import StateIndex
from recurrence.model import Ring, State
from recurrence.symmetry import Rotations

__all__ = ["QuotientExploration", "explore_quotient"]

U64 = npt.NDArray[np.uint64]
IntArray = npt.NDArray[np.integer[Any]]


@dataclass(frozen=True, eq=False)
class QuotientExploration:
    """``T`` on the rotation classes of ``S(N, n)``, answering every question of the
    :class:`~recurrence.exploration.explored.Explored` protocol as the whole space does.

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
    :class:`~recurrence.exploration.whole.Exploration`'s ``successor``, ``moves`` and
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
        return self.index.rank_batch(*self.group.arrays(rotated(self.group, self.words[c], a))), steps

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
        """The :class:`~recurrence.exploration.summary.StateSpace` table of the whole space."""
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


    def representatives(self) -> Iterator[Representatives]:
        """The representative of each class, in chunks of increasing rank, each standing for its class."""
        height = self.class_graph.height
        for start in range(0, self.classes, CHUNK):
            keys = np.arange(start, min(self.classes, start + CHUNK), dtype=np.int64)
            occ, wait = self.group.arrays(self.words[start:start + CHUNK])
            yield Representatives(keys, occ, wait, self.sizes[keys].astype(np.int64), height[keys])

    def representative(self, key: int) -> State:
        """The representative of class ``key``."""
        return self.class_state(key)

    def preimage_start(self, key: int, h: int) -> State:
        """The state ``h`` steps before the representative of class ``key`` (:meth:`preimage_chain`)."""
        return self.preimage_chain(key, h)

    def freeze(self) -> None:
        """Make the class tables, the index's, the class graph's and the recurrent states' arrays read-only."""
        for part in (self, self.index, self.class_graph, self.recurrent):
            for value in vars(part).values():
                if isinstance(value, np.ndarray):
                    value.flags.writeable = False

def explore_quotient(
    ring: Ring, cars: int, *, progress: bool | None = False, jobs: int = 1
) -> QuotientExploration:
    """Explore ``S(N, n)`` on its rotation classes (see the module docstring); the caller checks memory
    (:func:`recurrence.exploration.explore` does).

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
    words, sizes = representatives(group, cars)
    succ, rotation, moves = class_successors(group, words, sizes, cars, progress, jobs)
    keep = words.size <= CHUNK  # a large table of words is dropped for the analysis and rebuilt after it
    if not keep:
        del words
    with Progress(succ.size, "basins", progress) as bar:
        bar.note(f"{sector_note(ring, cars, index.size)} in {succ.size:,} classes")
        graph = analyze_functional_graph(succ, bar, weights=sizes)
        bar.advance(succ.size - bar.done)  # the recurrent classes, which the peeling does not count
    if not keep:
        words, _ = representatives(group, cars)
    recurrent = expand_recurrent(group, index, words, sizes, succ, rotation, moves, graph)
    return QuotientExploration(ring, cars, index, group, words, sizes, rotation, succ, moves, graph, recurrent)
