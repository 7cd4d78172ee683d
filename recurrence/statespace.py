"""The exhaustive state-space engine: ``T`` on all of ``S(N, n)`` and its attractors and basins.

:func:`explore` enumerates ``S(N, n)`` through :class:`~recurrence.indexing.StateIndex`,
applies the batched step chunk by chunk to build the successor table, and
analyses it as a functional graph (:mod:`recurrence.graph`).
:func:`analyze_state_space` returns the summary a user reads (image cascade,
Garden-of-Eden and recurrent counts, the attractor table, the exact ensemble
``⟨V⟩``); :func:`state_graph` exports the graph to networkx.
"""

from __future__ import annotations

import multiprocessing as mp
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import TYPE_CHECKING, Any

import networkx as nx
import numpy as np
import numpy.typing as npt

from recurrence._progress import Progress, sector_note
from recurrence._resources import available_memory, check_jobs, memory_limit
from recurrence._workers import chunk_pool
from recurrence.batch import batch_step
from recurrence.errors import MemoryLimitError, ModelError
from recurrence.graph import RECURRENT, GraphAnalysis, analyze_functional_graph
from recurrence.indexing import (
    SIZE_BITS_LIMIT,
    StateIndex,
    format_bytes,
    format_count,
    format_log2,
    state_space_exceeds,
    state_space_log2,
    state_space_size,
    table_entries,
)
from recurrence.model import Ring, State, format_state
from recurrence.records import record_dict
from recurrence.symmetry import Rotations, class_count, cycle_classes
from recurrence.validate import check_bool, check_int

if TYPE_CHECKING:
    from recurrence.quotient import QuotientExploration

__all__ = [
    "Attractor",
    "Exploration",
    "MemoryLimitError",
    "StateSpace",
    "analyze_state_space",
    "available_memory",
    "check_sectors",
    "estimate_memory",
    "explore",
    "format_bytes",
    "largest_sector",
    "state_graph",
    "state_space_size",
    "successor_table",
]

CHUNK = 1 << 17
"""States per batched-step chunk."""

GRAPH_LIMIT = 2_000_000
"""Largest state space :func:`state_graph` builds (networkx needs about 500 bytes per edge)."""


@dataclass(frozen=True)
class Attractor:
    """One cycle of ``T`` on ``S(N, n)``.

    Attributes
    ----------
    period : int
        ``λ``.
    mean_speed, flux : Fraction
        ``⟨V⟩`` and ``J = ρ⟨V⟩`` on the cycle (docs/model.md, "Orbits, averages").
    basin_size : int
        The number of states of ``S(N, n)`` whose orbit ends on this cycle.
    state : State
        A representative: the cycle's state of smallest index.
    """

    period: int
    mean_speed: Fraction | None
    flux: Fraction
    basin_size: int
    state: State


@dataclass(frozen=True)
class StateSpace:
    """The summary of ``T`` on ``S(N, n)``, in the spirit of DDLab's basin-field table."""

    ring: Ring
    cars: int
    size: int
    image_sizes: tuple[int, ...]
    garden_of_eden: int
    recurrent: int
    attractors: tuple[Attractor, ...]
    max_transient: int
    transient_histogram: dict[int, int]
    in_degree_histogram: dict[int, int]
    ensemble_mean_speed: Fraction | None
    rotation_of: tuple[int, ...] = ()

    @property
    def density(self) -> Fraction:
        return Fraction(self.cars, self.ring.sites)

    def to_dict(self, *, exact: bool = False) -> dict[str, Any]:
        """Every attribute and ``density``, exact values as ``Fraction`` (:func:`recurrence.records.record_dict`).

        ``exact=True`` gives the JSON-ready form, :meth:`to_json`.
        """
        return record_dict(self, "density", exact=exact)

    def to_json(self) -> dict[str, Any]:
        """:meth:`to_dict` ready for JSON: ``"p/q"`` strings, states in text notation, string keys.

        >>> space = analyze_state_space(Ring.uniform(6, 1, vmax=2, t_wait=1), 2)
        >>> d = space.to_json()
        >>> d["ring"], d["size"], d["density"], d["attractors"][0]["state"]
        ({'sites': 6, 'booth_sites': [0], 'vmax': 2, 't_wait': 1, 'rule': 'tollbooth'}, 20, '1/3', '[0]01001')
        """
        return self.to_dict(exact=True)

    def attractor_classes(self) -> tuple[tuple[Attractor, int], ...]:
        """The attractors up to the ring's rotations: each class's first attractor and how many
        attractors are its rotations (``rotation_of[i]`` is the first attractor of attractor ``i``'s class;
        see :func:`recurrence.symmetry.cycle_classes`).

        >>> ss = analyze_state_space(Ring.uniform(6, 2, vmax=2, t_wait=1), 4)
        >>> len(ss.attractors), [(a.period, a.basin_size, k) for a, k in ss.attractor_classes()]
        (3, [(2, 13, 2), (2, 15, 1)])
        """
        of = self.rotation_of or tuple(range(len(self.attractors)))
        counts: dict[int, int] = {}
        for first in of:
            counts[first] = counts.get(first, 0) + 1
        return tuple((self.attractors[i], k) for i, k in counts.items())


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
        """The :class:`StateSpace` table."""
        g = self.graph
        return state_space_summary(self.ring, self.cars, g, self.attractors(),
                                   cycle_classes(self.ring, self.index, g.cycle_states, g.cycle_starts))


def attractor_table(
    ring: Ring, cars: int, index: StateIndex, cycle_states: npt.NDArray[np.int64],
    cycle_starts: npt.NDArray[np.int64], periods: Sequence[int], basins: Sequence[int],
    cycle_moves: npt.NDArray[np.integer[Any]],
) -> tuple[Attractor, ...]:
    """The :class:`Attractor` of each cycle, from the recurrent states cycle by cycle and their moves."""
    sums = _cycle_sums(cycle_moves, cycle_starts, _most_moves(ring, cars))
    out = []
    for i, (period, basin) in enumerate(zip(periods, basins, strict=True)):
        total = sums[i]
        speed = Fraction(total, cars * period) if cars else None
        rep = index.unrank(int(cycle_states[cycle_starts[i]]))
        out.append(Attractor(period, speed, Fraction(total, ring.sites * period), basin, rep))
    return tuple(out)


def state_space_summary(
    ring: Ring, cars: int, g: GraphAnalysis, attractors: tuple[Attractor, ...], rotation_of: tuple[int, ...],
) -> StateSpace:
    """The :class:`StateSpace` from the counts of ``g``, the attractor table and, per attractor, the first
    attractor that is a rotation of it."""
    ensemble: Fraction | None = None
    if cars:
        total = Fraction(0)
        for a in attractors:
            total += a.basin_size * (a.mean_speed or Fraction(0))
        ensemble = total / g.size
    return StateSpace(ring, cars, g.size, g.image_sizes, g.garden_of_eden, g.recurrent,
                      attractors, g.max_transient, g.transient_histogram, g.in_degree_histogram,
                      ensemble, rotation_of)


def estimate_memory(ring: Ring, cars: int, *, symmetry: bool = True) -> int:
    """Peak bytes :func:`explore` needs for ``S(N, n)`` (an upper estimate, an exact int).

    Per state: the successor, in-degree, peeling order and attractor (4 bytes
    each, 8 from ``2^31`` states on), the moves (1–8), a temporary count 8, the
    height and the transient length (4 each).  Plus the chunk buffers of the
    batched step (about 24 bytes per site of each state of a chunk) and the
    index's table of ``(N + 1)(n + 1)`` exact ints.  With ``symmetry`` on a ring
    mapped to itself by a rotation, per rotation class instead (their exact number,
    :func:`~recurrence.symmetry.class_count`), at the peak of the graph analysis: the
    successor, in-degree, peeling order (4 or 8 each), a temporary count 8 and two
    masks, each class's size, rotation and moves; the word of each class (8) is
    dropped during the analysis and rebuilt after it.

    Raises
    ------
    ModelError
        If ``|S|`` is too large to count (:func:`~recurrence.indexing.state_space_size`).

    >>> ring = Ring.uniform(28, 2, vmax=3, t_wait=1)
    >>> estimate_memory(ring, 14, symmetry=False) // 2**20, estimate_memory(ring, 14) // 2**20
    (2976, 1391)
    """
    size = state_space_size(ring, cars)
    table = table_entries(ring, cars) * (8 + 8 + 32 + 4 * (size.bit_length() // 30))
    group = Rotations.of(ring) if symmetry else None
    if group is not None:
        classes = class_count(ring, cars)
        index_bytes = 4 if classes < 2**31 else 8
        small = 1 if group.blocks < 2**8 else 4
        per_class = 4 * index_bytes + 8 + 2 + 2 * small + moves_dtype(ring, cars)().itemsize
        chunk = min(classes, CHUNK) * ring.sites * 24
        return classes * per_class + chunk + table + 64 * 2**20
    index_bytes = 4 if size < 2**31 else 8
    per_state = 4 * index_bytes + moves_dtype(ring, cars)().itemsize + 8 + 4 + 4
    chunk = min(size, CHUNK) * ring.sites * 24
    return size * per_state + chunk + table + 64 * 2**20


def check_sectors(
    ring: Ring, cars_list: Iterable[int], max_memory: int | None = None, *, symmetry: bool = True
) -> None:
    """Refuse, before anything is built, a run over the sectors ``S(N, n)``, ``n`` in ``cars_list``,
    whose largest sector would not fit in memory.

    Sectors run one after the other, so the run's peak is its largest sector's
    :func:`estimate_memory`.  Sectors too large to index (``2^62`` states or
    more) are refused whatever the limit, from a logarithmic estimate when they
    are too large to count.

    Parameters
    ----------
    ring : Ring
    cars_list : iterable of int
        The car counts of the run.
    max_memory : int, optional
        The limit in bytes; default 80% of the memory available now.
    symmetry : bool
        Estimate the run on rotation classes where the ring allows it (as :func:`explore` does).

    Raises
    ------
    MemoryLimitError
        Naming the largest sector, its size and its estimate, and the limit.

    Examples
    --------
    >>> ring = Ring.uniform(24, 2, vmax=3, t_wait=1)
    >>> check_sectors(ring, [1, 2, 3], max_memory=2**30)
    >>> check_sectors(ring, range(1, 25), max_memory=300 * 2**20, symmetry=False)
    Traceback (most recent call last):
    ...
    recurrence.errors.MemoryLimitError: the largest sector S(24, 12) has 6,054,958 states and needs
    about 0.32 GiB of memory; the limit is 0.29 GiB (raise it with --max-memory)
    >>> check_sectors(ring, range(1, 25), max_memory=300 * 2**20)  # the quotient fits, the whole space not
    """
    cases = [(ring, cars) for cars in cars_list]
    worst = largest_sector(cases, symmetry=symmetry)
    if worst is None:  # nothing to run, nothing to refuse
        return
    limit = memory_limit(max_memory)
    if worst[0] > limit:
        need, _, cars = worst
        raise MemoryLimitError(
            f"{_sector_name(ring, cars, cases)} has {format_count(state_space_size(ring, cars))} states "
            f"and needs about {format_bytes(need)} of memory; the limit is {format_bytes(limit)} "
            f"(raise it with --max-memory)")


def largest_sector(
    cases: Sequence[tuple[Ring, int]], *, symmetry: bool = True
) -> tuple[int, Ring, int] | None:
    """``(bytes, ring, cars)`` of the sector with the largest :func:`estimate_memory` among ``cases``
    (``None`` for no case), after refusing any sector too large to index (``2^62`` states or more).

    >>> need, ring, cars = largest_sector([(Ring.uniform(12, 2, 3, 2), n) for n in (2, 6, 10)])
    >>> cars, need == estimate_memory(ring, 6)
    (6, True)
    """
    worst: tuple[int, Ring, int] | None = None
    for ring, cars in cases:
        bits = state_space_log2(ring, cars)
        if bits > SIZE_BITS_LIMIT:
            raise MemoryLimitError(f"{_sector_name(ring, cars, cases)} has {format_log2(bits)} states, more "
                                   f"than the 2^62 the state-space engine can index")
        size = state_space_size(ring, cars)
        if size >= 2**62:
            raise MemoryLimitError(f"{_sector_name(ring, cars, cases)} has {format_count(size)} states, more "
                                   f"than the 2^62 the state-space engine can index")
        need = estimate_memory(ring, cars, symmetry=symmetry)
        if worst is None or need > worst[0]:
            worst = (need, ring, cars)
    return worst


def _sector_name(ring: Ring, cars: int, cases: Sequence[tuple[Ring, int]]) -> str:
    name = f"S({ring.sites}, {cars})"
    return name if len(cases) == 1 else f"the largest sector {name}"


def _check_memory(ring: Ring, cars: int, max_memory: int | None, symmetry: bool = True) -> None:
    if max_memory is not None:
        check_int("max_memory", max_memory, 1)
    check_sectors(ring, [cars], max_memory, symmetry=symmetry)


def _most_moves(ring: Ring, cars: int) -> int:
    """The largest total movement of one step: every car at its fastest."""
    return cars * min(ring.vmax, max(ring.sites - 1, 0))


def moves_dtype(ring: Ring, cars: int) -> type[np.unsignedinteger[Any]]:
    """The unsigned type holding the total moves of one step of ``S(N, n)``.

    >>> moves_dtype(Ring.uniform(12, 2, 3, 2), 6)
    <class 'numpy.uint8'>
    """
    most = _most_moves(ring, cars)
    return next(t for t in (np.uint8, np.uint16, np.uint32, np.uint64) if most <= np.iinfo(t).max)


def _cycle_sums(cycle_moves: npt.NDArray[np.integer[Any]], starts: npt.NDArray[np.int64], most: int) -> list[int]:
    """Exact total moves of each cycle: in int64 when no sum can reach ``2^63``, else in Python ints."""
    if cycle_moves.size == 0:
        return []
    if most * int(cycle_moves.size) < 2**63:
        return [int(x) for x in np.add.reduceat(cycle_moves.astype(np.int64), starts)]
    per = [int(x) for x in cycle_moves.tolist()]
    ends = [*starts[1:].tolist(), len(per)]
    return [sum(per[a:b]) for a, b in zip(starts.tolist(), ends, strict=True)]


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
    starts = range(0, size, CHUNK)
    with Progress(size, f"T on S({ring.sites},{cars})", progress) as bar:
        bar.note(sector_note(ring, cars, size))
        for start, s_chunk, m_chunk in _chunks(index, starts, jobs):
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
        if jobs <= 1 or len(starts) < 4 or "fork" not in mp.get_all_start_methods():
            yield from map(_chunk, starts)
            return
        with chunk_pool(jobs) as pool:
            yield from pool.imap_unordered(_chunk, starts)
    finally:
        _WORKER_INDEX = None


def explore(
    ring: Ring, cars: int, *, max_memory: int | None = None, progress: bool | None = False, jobs: int = 1,
    symmetry: bool = True,
) -> Exploration | QuotientExploration:
    """Enumerate ``S(N, n)``, apply ``T`` to all of it and analyse the functional graph.

    On a ring mapped to itself by a rotation the work is done on the rotation
    classes (:mod:`recurrence.quotient`), with the same answers; ``symmetry=False``
    forces the whole space.

    Parameters
    ----------
    max_memory : int, optional
        Refuse (before allocating) when the estimate exceeds this many bytes;
        default 80% of the memory available now.
    progress : bool or None
        Draw progress bars; ``None`` draws them only on a terminal.
    jobs : int
        Processes that build the successor table (see :func:`successor_table`).
    symmetry : bool
        Work on the rotation classes when the ring has a rotation symmetry (default).

    Raises
    ------
    MemoryLimitError
        If the run would not fit.

    Examples
    --------
    >>> e = explore(Ring.uniform(12, 2, vmax=3, t_wait=2), 6)
    >>> e.summary().size, e.summary().recurrent, type(e).__name__
    (3612, 27, 'QuotientExploration')
    >>> explore(Ring.uniform(12, 2, vmax=3, t_wait=2), 6, symmetry=False).attractors() == e.attractors()
    True
    """
    check_jobs(jobs)
    check_bool("symmetry", symmetry)
    _check_memory(ring, cars, max_memory, symmetry)
    if symmetry and Rotations.of(ring) is not None:
        from recurrence.quotient import explore_quotient

        return explore_quotient(ring, cars, progress=progress, jobs=jobs)
    return _explore_whole(ring, cars, progress, jobs)


def _explore_whole(ring: Ring, cars: int, progress: bool | None, jobs: int) -> Exploration:
    """Every state of ``S(N, n)``: the successor table and its functional graph."""
    index = StateIndex(ring, cars)
    succ, moves = _successor_table(index, progress, jobs)
    with Progress(succ.size, "basins", progress) as bar:
        bar.note(sector_note(ring, cars, succ.size))
        graph = analyze_functional_graph(succ, bar)
        bar.advance(succ.size - bar.done)  # the recurrent states, which the peeling does not count
    return Exploration(ring, cars, index, succ, moves, graph)


def analyze_state_space(
    ring: Ring, cars: int, *, max_memory: int | None = None, progress: bool | None = False, jobs: int = 1,
    symmetry: bool = True,
) -> StateSpace:
    """The basin-field summary of ``T`` on ``S(N, n)``.

    Examples
    --------
    The second worked example's ring with its six cars:

    >>> ss = analyze_state_space(Ring.uniform(12, 2, vmax=3, t_wait=2), 6)
    >>> ss.size, ss.recurrent, len(ss.attractors), ss.ensemble_mean_speed
    (3612, 27, 9, Fraction(2, 3))
    """
    return explore(ring, cars, max_memory=max_memory, progress=progress, jobs=jobs, symmetry=symmetry).summary()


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
    _check_memory(ring, cars, None, symmetry=False)
    e = _explore_whole(ring, cars, False, 1)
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
