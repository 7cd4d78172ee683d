"""The whole-space engine: ``T`` on every state of ``S(N, n)``, its functional graph, and its networkx export.

:func:`explore_whole` enumerates ``S(N, n)`` through :class:`~recurrence.indexing.StateIndex`,
applies the batched step chunk by chunk to build the successor table
(:func:`successor_table`), and analyses it as a functional graph
(:mod:`recurrence.graph`); the :class:`Exploration` it returns answers the
:class:`~recurrence.exploration.explored.Explored` protocol.  :func:`state_graph`
exports the graph to networkx.  The door to the engines, which checks memory
and picks the engine, is :func:`recurrence.exploration.explore`.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import networkx as nx
import numpy as np
import numpy.typing as npt

from recurrence._progress import Progress, sector_note
from recurrence._resources import check_jobs
from recurrence.batch import batch_step
from recurrence.errors import MemoryLimitError, ModelError
from recurrence.exploration.budget import check_sectors
from recurrence.exploration.explored import Representatives
from recurrence.exploration.steps import CHUNK, map_chunks, moves_dtype
from recurrence.exploration.summary import Attractor, StateSpace, attractor_table, state_space_summary
from recurrence.graph import RECURRENT, GraphAnalysis, analyze_functional_graph
from recurrence.indexing import StateIndex, format_log2, state_space_exceeds, state_space_log2
from recurrence.model import Ring, State, format_state
from recurrence.symmetry import cycle_classes

__all__ = ["GRAPH_LIMIT", "Exploration", "explore_whole", "state_graph", "successor_table"]

GRAPH_LIMIT = 2_000_000
"""Largest state space :func:`state_graph` builds (networkx needs about 500 bytes per edge)."""


def _frozen(a: npt.NDArray[Any]) -> None:
    a.flags.writeable = False


@dataclass(frozen=True, eq=False)
class Exploration:
    """``T`` on all of ``S(N, n)``: the index, the successor table, each state's moves, the graph."""

    ring: Ring
    cars: int
    index: StateIndex
    successor: npt.NDArray[np.integer[Any]]
    moves: npt.NDArray[np.integer[Any]]
    graph: GraphAnalysis

    def state(self, i: int) -> State:
        """The state with index ``i``."""
        return self.index.unrank(int(i))

    def recurrent_indices(self) -> npt.NDArray[np.int64]:
        """Indices of the recurrent states, cycle by cycle."""
        return self.graph.cycle_states

    def heights(self, indices: npt.NDArray[np.int64]) -> npt.NDArray[np.uint32]:
        """The height of each state given by index (:data:`~recurrence.graph.RECURRENT` on cycles)."""
        return self.graph.height[indices]

    def attractor_of(self, indices: npt.NDArray[np.int64]) -> npt.NDArray[np.int64]:
        """The number of the attractor each state given by index ends on (see :meth:`attractors`)."""
        return self.graph.attractor[indices].astype(np.int64)

    def transients(self, indices: npt.NDArray[np.int64]) -> npt.NDArray[np.int64]:
        """The number of steps from each state given by index to its cycle (by walking the table)."""
        x = np.asarray(indices, dtype=np.int64)
        out = np.zeros(x.size, dtype=np.int64)
        for _ in range(max(self.graph.transient_histogram)):
            moving = self.graph.height[x] != RECURRENT
            out += moving
            x = np.where(moving, self.successor[x], x)
        return out

    @property
    def cycle_states(self) -> npt.NDArray[np.int64]:
        return self.graph.cycle_states

    @property
    def cycle_starts(self) -> npt.NDArray[np.int64]:
        return self.graph.cycle_starts

    @property
    def periods(self) -> tuple[int, ...]:
        return self.graph.periods

    def in_image(self, k: int) -> npt.NDArray[np.bool_]:
        """Mask of ``T^k(S)``: the states with a chain of ``k`` preimages."""
        return self.graph.height >= min(k, RECURRENT)

    def attractors(self) -> tuple[Attractor, ...]:
        """The attractor table, cycles numbered by their smallest state."""
        g = self.graph
        return attractor_table(self.ring, self.cars, self.index, g.cycle_states, g.cycle_starts, g.periods,
                               g.basin_sizes, self.moves[g.cycle_states])

    def summary(self) -> StateSpace:
        """The :class:`~recurrence.exploration.summary.StateSpace` table."""
        g = self.graph
        return state_space_summary(self.ring, self.cars, g, self.attractors(),
                                   cycle_classes(self.ring, self.index, g.cycle_states, g.cycle_starts))

    def representatives(self) -> Iterator[Representatives]:
        """Every state, in chunks of increasing index, each standing for itself."""
        for start in range(0, self.graph.size, CHUNK):
            ids = np.arange(start, min(self.graph.size, start + CHUNK), dtype=np.int64)
            occ, wait = self.index.unrank_batch(ids)
            yield Representatives(ids, occ, wait, np.ones(ids.size, dtype=np.int64), self.graph.height[ids])

    def representative(self, key: int) -> State:
        """The state with index ``key``."""
        return self.state(key)

    def preimage_start(self, key: int, h: int) -> State:
        """A state ``h`` steps before state ``key`` (of height ``h``), by walking down the heights.

        Every state of height ``k ≥ 1`` has a preimage of height ``k − 1``; one
        vectorized pass picks the smallest such preimage of every state, so the
        walk costs ``O(|S| + h)`` however long it is.
        """
        if h == 0:
            return self.state(key)
        succ: Any = self.successor
        height = self.graph.height.astype(np.int64)
        size = succ.shape[0]
        below = np.flatnonzero((height < RECURRENT) & (height[succ] == height + 1))
        down = np.full(size, size, dtype=np.int64)
        np.minimum.at(down, succ[below], below)
        x = key
        for _ in range(h):
            x = int(down[x])
        return self.state(x)

    def freeze(self) -> None:
        """Make the table, the moves, the index's and the graph's arrays read-only."""
        for part in (self, self.index, self.graph):
            for value in vars(part).values():
                if isinstance(value, np.ndarray):
                    _frozen(value)


def successor_table(
    ring: Ring, cars: int, *, progress: bool | None = False, jobs: int = 1
) -> tuple[npt.NDArray[np.integer[Any]], npt.NDArray[np.integer[Any]]]:
    """``T`` on every state of ``S(N, n)``: successor indices and each state's total moves.

    Parameters
    ----------
    jobs : int
        Worker processes for the chunks (forked, so only where ``fork`` exists; a space of a
        few chunks runs in this process).

    Examples
    --------
    >>> succ, moves = successor_table(Ring.uniform(4, 1, vmax=2, t_wait=0), 1)
    >>> succ.tolist(), moves.tolist()  # index 3 is [1]000, index 0 is [0]001
    ([3, 3, 0, 1], [1, 2, 2, 2])
    """
    check_jobs(jobs)
    return _successor_table(StateIndex(ring, cars), progress, jobs)


def _successor_table(
    index: StateIndex, progress: bool | None, jobs: int
) -> tuple[npt.NDArray[np.integer[Any]], npt.NDArray[np.integer[Any]]]:
    ring, cars, size = index.ring, index.cars, index.size
    succ = np.empty(size, dtype=np.int32 if size < 2**31 else np.int64)
    moves = np.empty(size, dtype=moves_dtype(ring, cars))
    with Progress(size, f"T on S({ring.sites},{cars})", progress) as bar:
        bar.note(sector_note(ring, cars, size))
        for start, s_chunk, m_chunk in _chunks(index, range(0, size, CHUNK), jobs):
            succ[start:start + s_chunk.size] = s_chunk
            moves[start:start + s_chunk.size] = m_chunk
            bar.advance(s_chunk.size)
    return succ, moves  # type: ignore[return-value]


_WORKER_INDEX: StateIndex | None = None


def _chunk(start: int) -> tuple[int, npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    index = _WORKER_INDEX
    assert index is not None
    ids = np.arange(start, min(index.size, start + CHUNK), dtype=np.int64)
    occ, wait = index.unrank_batch(ids)
    new_occ, new_wait, mv = batch_step(index.ring, occ, wait)
    return start, index.rank_batch(new_occ, new_wait), mv


def _chunks(
    index: StateIndex, starts: range, jobs: int
) -> Iterator[tuple[int, npt.NDArray[np.int64], npt.NDArray[np.int64]]]:
    global _WORKER_INDEX
    _WORKER_INDEX = index  # inherited by forked workers
    try:
        yield from map_chunks(_chunk, starts, jobs)
    finally:
        _WORKER_INDEX = None


def explore_whole(ring: Ring, cars: int, *, progress: bool | None = False, jobs: int = 1) -> Exploration:
    """Every state of ``S(N, n)``: the successor table and its functional graph; the caller checks memory
    (:func:`recurrence.exploration.explore` does).

    >>> e = explore_whole(Ring.uniform(12, 2, vmax=3, t_wait=2), 6)
    >>> e.graph.size, e.graph.recurrent
    (3612, 27)
    """
    check_jobs(jobs)
    index = StateIndex(ring, cars)
    succ, moves = _successor_table(index, progress, jobs)
    with Progress(succ.size, "basins", progress) as bar:
        bar.note(sector_note(ring, cars, succ.size))
        graph = analyze_functional_graph(succ, bar)
        bar.advance(succ.size - bar.done)  # the recurrent states, which the peeling does not count
    return Exploration(ring, cars, index, succ, moves, graph)


def state_graph(ring: Ring, cars: int, part: str | int = "all") -> Any:
    """The state graph ``s -> T(s)`` as a ``networkx.DiGraph`` with text-notation labels.

    Parameters
    ----------
    part : "all", "recurrent" or int
        Every state, only the recurrent states, or the basin of attractor ``part``.

    Node attributes: ``index``, ``recurrent``, ``garden_of_eden``, ``attractor``.

    Examples
    --------
    >>> g = state_graph(Ring(3, (0,), vmax=1, t_wait=0), 1)
    >>> sorted(g.edges)
    [('[0]01', '[1]00'), ('[0]10', '[0]01'), ('[1]00', '[0]10')]
    """
    if state_space_exceeds(ring, cars, GRAPH_LIMIT):
        raise MemoryLimitError(
            f"S({ring.sites}, {cars}) has {format_log2(state_space_log2(ring, cars))} states; networkx "
            f"needs about 500 bytes per edge, so state_graph stops at {GRAPH_LIMIT:,}"
        )
    check_sectors(ring, [cars], symmetry=False)
    e = explore_whole(ring, cars)
    keep = _part_mask(e, part)
    labels = [format_state(ring, e.state(i)) for i in range(e.graph.size)]
    g = nx.DiGraph()
    height, attractor = e.graph.height, e.graph.attractor
    for i in np.flatnonzero(keep).tolist():
        g.add_node(labels[i], index=i, recurrent=bool(height[i] == RECURRENT),
                   garden_of_eden=bool(height[i] == 0), attractor=int(attractor[i]))
    for i in np.flatnonzero(keep).tolist():
        j = int(e.successor[i])
        if keep[j]:
            g.add_edge(labels[i], labels[j])
    return g


def _part_mask(e: Exploration, part: str | int) -> npt.NDArray[np.bool_]:
    if part == "all":
        return np.ones(e.graph.size, dtype=np.bool_)
    if part == "recurrent":
        return np.asarray(e.graph.height == RECURRENT)
    if isinstance(part, int) and not isinstance(part, bool) and 0 <= part < e.graph.cycle_count:
        return np.asarray(e.graph.attractor == part)
    raise ModelError(f"part must be 'all', 'recurrent' or an attractor index 0..{e.graph.cycle_count - 1}")
