"""Functional-graph analysis of a successor table, in numpy, without per-state Python loops.

A map ``T`` on ``0 … S-1`` given as ``successor[s] = T(s)`` is a functional
graph: every state has one out-edge, every weakly connected component (a
*basin*) holds exactly one cycle (an *attractor*) with trees hanging off it.

The analysis peels the graph from its Garden-of-Eden states inwards (Kahn's
algorithm on in-degrees, one vectorized round per layer).  The round in which a
state is peeled is its *height* ``h(s)``: the length of the longest chain of
preimages ending in it.  Hence ``s ∈ T^k(S)`` iff ``h(s) >= k``, which gives the
image cascade; states never peeled are the recurrent ones.  Processing the
rounds backwards gives every state's attractor and its transient length
(distance to the cycle), since a state's successor is peeled later than it.
Cycles are labelled by pointer doubling on the recurrent states.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from recurrence._progress import Progress
from recurrence.errors import ModelError

__all__ = ["RECURRENT", "GraphAnalysis", "analyze_functional_graph", "label_permutation"]

RECURRENT = int(np.iinfo(np.uint32).max)
"""Height given to recurrent states (they have preimage chains of every length).

Heights and transient lengths are ``uint32``: a transient of ``2^32 − 2`` steps
needs a state space of more states than any table here holds, and a longer
one is refused (``uint16`` would not do: a long ``t_wait`` gives transients of
more than 65 534 steps on rings of a few thousand states)."""

IntArray = npt.NDArray[np.integer[Any]]


@dataclass(frozen=True, eq=False)
class GraphAnalysis:
    """The functional graph of a successor table, analysed.

    Attributes
    ----------
    image_sizes : tuple of int
        ``|S|, |T(S)|, |T²(S)|, …`` until it stops shrinking (the last is the
        number of recurrent states).
    cycle_states, cycle_starts : ndarray of int64
        The recurrent states, cycle after cycle, each cycle in orbit order from
        its smallest state; ``cycle_starts[i]`` is where cycle ``i`` begins
        (cycles are numbered by their smallest state).  See :meth:`cycle`.
    basin_sizes : tuple of int
        The number of states whose orbit ends on each cycle.
    in_degree_histogram, transient_histogram : dict of int to int
        How many states have each in-degree, and each transient length.
    height : ndarray of uint32
        ``h(s)`` per state, :data:`RECURRENT` on cycles.
    attractor : ndarray of int32 or int64
        Per state, the index into ``cycles`` of the cycle its orbit enters.
    """

    image_sizes: tuple[int, ...]
    cycle_states: npt.NDArray[np.int64]
    cycle_starts: npt.NDArray[np.int64]
    basin_sizes: tuple[int, ...]
    in_degree_histogram: dict[int, int]
    transient_histogram: dict[int, int]
    height: npt.NDArray[np.uint32]
    attractor: npt.NDArray[np.signedinteger[Any]]

    @property
    def cycle_count(self) -> int:
        return int(self.cycle_starts.size)

    def cycle(self, i: int) -> npt.NDArray[np.int64]:
        """The states of cycle ``i`` in orbit order, from its smallest state."""
        end = self.cycle_starts[i + 1] if i + 1 < self.cycle_count else self.cycle_states.size
        return self.cycle_states[self.cycle_starts[i]:end]

    @property
    def periods(self) -> tuple[int, ...]:
        ends = [*self.cycle_starts[1:].tolist(), int(self.cycle_states.size)]
        return tuple(e - s for s, e in zip(self.cycle_starts.tolist(), ends, strict=True))

    @property
    def size(self) -> int:
        return self.image_sizes[0]

    @property
    def garden_of_eden(self) -> int:
        """``|S \\ T(S)|``."""
        return self.image_sizes[0] - (self.image_sizes[1] if len(self.image_sizes) > 1 else self.size)

    @property
    def recurrent(self) -> int:
        return self.image_sizes[-1]

    @property
    def max_transient(self) -> int:
        return max(self.transient_histogram)


def analyze_functional_graph(
    successor: IntArray, progress: Progress | None = None, weights: IntArray | None = None
) -> GraphAnalysis:
    """Analyse the functional graph ``s -> successor[s]``.

    With ``weights``, node ``s`` stands for ``weights[s]`` states of a larger map that
    commutes with a group of symmetries (the rotation classes of
    :mod:`recurrence.exploration.quotient`): the image cascade, the basins and the transient
    histogram then count states, and a state of node ``s`` has in-degree
    ``sum(weights[p] for p with successor[p] == s) / weights[s]``.
    Heights, cycles and attractors stay per node.

    Examples
    --------
    ``0 -> 1 -> 2 -> 3 -> 2`` and ``4 -> 5 -> 4``, ``6 -> 4``:

    >>> g = analyze_functional_graph(np.array([1, 2, 3, 2, 5, 4, 4]))
    >>> g.image_sizes, [g.cycle(i).tolist() for i in range(g.cycle_count)], g.basin_sizes
    ((7, 5, 4), [[2, 3], [4, 5]], (4, 3))
    >>> g.transient_histogram, g.in_degree_histogram
    ({0: 4, 1: 2, 2: 1}, {0: 2, 1: 3, 2: 2})

    Two nodes standing for two states each (``0 -> 1 -> 1``): the states of node 1
    have two preimages each.

    >>> w = analyze_functional_graph(np.array([1, 1]), weights=np.array([2, 2]))
    >>> w.image_sizes, w.basin_sizes, w.in_degree_histogram
    ((4, 2), (4,), {0: 2, 2: 2})
    """
    size = int(successor.shape[0])
    if size == 0:
        raise ValueError("an empty successor table has no functional graph")
    if int(successor.min()) < 0 or int(successor.max()) >= size:
        raise ValueError("successor indices must lie in 0 … size-1")
    index = _index_dtype(size)
    succ = successor.astype(index, copy=False)
    in_hist = None if weights is None else _in_degrees(succ, weights)
    degree = np.bincount(succ, minlength=size).astype(index)
    in_hist = _histogram(degree) if in_hist is None else in_hist
    order, bounds = _peel(succ, degree, progress)
    recurrent = np.flatnonzero(degree > 0)  # degree now counts only preimages on cycles
    del degree
    height = np.full(size, RECURRENT, dtype=np.uint32)
    for r, (a, b) in enumerate(_rounds(bounds)):
        height[order[a:b]] = r
    images = _images(size, order, bounds, weights)
    cycle_states, cycle_starts, cycle_of = _label_cycles(succ, recurrent)
    attractor = np.empty(size, dtype=index)
    attractor[recurrent] = cycle_of
    depth = _settle_backwards(succ, order, bounds, attractor)
    del order
    if weights is None:
        basin, transient = np.bincount(attractor, minlength=cycle_starts.size), _histogram(depth)
    else:
        basin, transient = _weighted_counts(attractor, weights, cycle_starts.size), _weighted_histogram(depth, weights)
    return GraphAnalysis(
        image_sizes=images,
        cycle_states=cycle_states,
        cycle_starts=cycle_starts,
        basin_sizes=tuple(int(x) for x in basin),
        in_degree_histogram=in_hist,
        transient_histogram=transient,
        height=height,
        attractor=attractor,
    )


def _images(size: int, order: IntArray, bounds: list[int], weights: IntArray | None) -> tuple[int, ...]:
    """The image cascade: what is left after each peeling round (states, or their weights)."""
    if weights is None:
        return (size, *(size - b for b in bounds))
    left = _total(weights)
    out = [left]
    for a, b in _rounds(bounds):
        left -= _total(weights[order[a:b]])
        out.append(left)
    return tuple(out)


def _index_dtype(size: int) -> type[np.integer[Any]]:
    return np.int32 if size < 2**31 else np.int64


def _histogram(values: IntArray) -> dict[int, int]:
    counts = np.bincount(values)
    return {int(v): int(c) for v, c in enumerate(counts) if c}


def _total(weights: IntArray) -> int:
    """The exact sum of non-negative integer weights (in int64 while it cannot overflow)."""
    if weights.size and int(weights.max()) * weights.size < 2**63:
        return int(weights.sum(dtype=np.int64))
    return sum(int(x) for x in weights.tolist())


def _weighted_counts(values: IntArray, weights: IntArray, length: int) -> npt.NDArray[np.int64]:
    """``out[v] = sum(weights[values == v])``, exactly: float sums of a piece of ``2^20`` weights below
    ``2^53`` are exact, and the pieces add up in int64 (``np.add.at`` when a piece could reach ``2^53``)."""
    out = np.zeros(max(length, int(values.max()) + 1 if values.size else 0), dtype=np.int64)
    piece = 1 << 20
    for a in range(0, values.size, piece):
        v, w = values[a:a + piece], weights[a:a + piece]
        if w.size and int(w.max()) * w.size < 2**53:
            out += np.rint(np.bincount(v, weights=w, minlength=out.size)).astype(np.int64)
        else:
            np.add.at(out, v, w.astype(np.int64))
    return out


def _weighted_histogram(values: IntArray, weights: IntArray) -> dict[int, int]:
    counts = _weighted_counts(values, weights, 0)
    return {int(v): int(c) for v, c in enumerate(counts) if c}


def _in_degrees(succ: IntArray, weights: IntArray) -> dict[int, int]:
    """The in-degree histogram of the states a weighted graph stands for (see :func:`analyze_functional_graph`)."""
    into = _weighted_counts(succ, weights, succ.shape[0]) // weights
    return _weighted_histogram(into, weights)


def _peel(
    succ: IntArray, degree: IntArray, progress: Progress | None
) -> tuple[IntArray, list[int]]:
    """Kahn's algorithm by rounds; returns the peeling order and the end offset of each round."""
    size = succ.shape[0]
    order = np.empty(size, dtype=succ.dtype)
    frontier = np.flatnonzero(degree == 0).astype(succ.dtype)
    bounds: list[int] = []
    filled = 0
    while frontier.size:
        if len(bounds) >= RECURRENT:
            raise ModelError(f"more than {RECURRENT:,} peeling rounds: transients too long to store")
        order[filled:filled + frontier.size] = frontier
        filled += frontier.size
        bounds.append(filled)
        if progress is not None:
            progress.advance(frontier.size)
        targets = succ[frontier]
        del frontier  # kept in order
        if targets.size > size // 16:
            frontier = _drop_by_counts(degree, targets)
        else:
            uniq, counts = np.unique(targets, return_counts=True)
            degree[uniq] -= counts.astype(degree.dtype)
            frontier = uniq[degree[uniq] == 0]
    return order[:filled], bounds


def _drop_by_counts(degree: IntArray, targets: IntArray, pieces: int = 4) -> IntArray:
    """Subtract from ``degree`` how often each node occurs in ``targets``; return the nodes (increasing)
    whose degree dropped to zero.  Counted one range of nodes at a time, so that the count table is a
    quarter of the nodes."""
    size = degree.shape[0]
    step = -(-size // pieces)
    found = []
    for lo in range(0, size, step):
        hi = min(size, lo + step)
        part = targets[(targets >= lo) & (targets < hi)]
        hit = np.bincount(part - lo, minlength=hi - lo)
        seg = degree[lo:hi]
        np.subtract(seg, hit, out=seg, casting="unsafe")  # no converted copy of hit
        found.append(np.flatnonzero((seg == 0) & (hit > 0)) + lo)
    return np.concatenate(found).astype(targets.dtype)


def _rounds(bounds: list[int]) -> list[tuple[int, int]]:
    return list(zip([0, *bounds], bounds, strict=False))


def _label_cycles(
    succ: IntArray, recurrent: IntArray
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64], IntArray]:
    """Cycles of ``succ`` restricted to the recurrent states, where it is a permutation.

    Each cycle is labelled by its smallest state (pointer doubling of the minimum);
    a state's position on its cycle is the number of steps from that smallest state
    (list ranking by pointer jumping).  Returns the recurrent states sorted by
    (cycle, position), the start offset of each cycle in it, and every recurrent
    state's cycle number.
    """
    ordered, starts, cycle_of = label_permutation(np.searchsorted(recurrent, succ[recurrent]))
    return recurrent[ordered].astype(np.int64), starts, cycle_of.astype(succ.dtype)


def label_permutation(
    local: IntArray,
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """The cycles of a permutation ``p -> local[p]`` of ``0 … R-1``: positions sorted by (cycle,
    position on it), where each cycle starts, and every position's cycle, cycles numbered by their
    smallest position and listed in orbit order from it.  The pointer doubling stops as soon as a
    round changes nothing (after about ``log2`` of the longest cycle, not of ``R``).

    >>> [a.tolist() for a in label_permutation(np.array([2, 0, 1, 3]))]
    [[0, 2, 1, 3], [0, 3], [0, 0, 0, 1]]
    """
    count = local.size
    label, jump = np.arange(count), local
    for _ in range(max(1, count.bit_length())):
        nxt = np.minimum(label, label[jump])
        if np.array_equal(nxt, label):  # label <= label[jump]: no later round changes it
            break
        label, jump = nxt, jump[jump]
    _, cycle_of = np.unique(label, return_inverse=True)
    is_leader = label == np.arange(count)
    to_leader = np.where(is_leader, 0, 1)  # steps forward to the cycle's smallest state
    jump = np.where(is_leader, np.arange(count), local)
    for _ in range(max(1, count.bit_length())):
        if is_leader[jump].all():  # every jump ends on its leader, which stays put: the counts are final
            break
        to_leader = to_leader + to_leader[jump]
        jump = jump[jump]
    period = np.bincount(cycle_of)
    position = np.where(is_leader, 0, period[cycle_of] - to_leader)
    ordered = np.lexsort((position, cycle_of)).astype(np.int64)
    starts = np.concatenate(([0], np.cumsum(period)[:-1])).astype(np.int64)
    return ordered, starts, cycle_of.astype(np.int64)


def _settle_backwards(
    succ: IntArray, order: IntArray, bounds: list[int], attractor: IntArray
) -> npt.NDArray[np.unsignedinteger[Any]]:
    """Attractor and transient length of the peeled states, last round first (a transient is at most the
    number of rounds, which sets the integer type of the lengths)."""
    kind = next(t for t in (np.uint8, np.uint16, np.uint32) if len(bounds) < np.iinfo(t).max)
    depth: npt.NDArray[np.unsignedinteger[Any]] = np.zeros(succ.shape[0], dtype=kind)
    for a, b in reversed(_rounds(bounds)):
        states = order[a:b]
        nxt = succ[states]
        attractor[states] = attractor[nxt]
        depth[states] = depth[nxt] + 1
    return depth
