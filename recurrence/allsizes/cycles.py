"""Exact decision of "no cycle of positive weight" on a weighted digraph.

A digraph whose edge weights ``w_e`` are ``Fraction``s has no cycle of positive total weight iff
there are node potentials ``h`` with ``w_e + h(u) − h(v) ≤ 0`` on every edge ``u → v``.
:func:`find_positive_cycle` decides it exactly: the weights are scaled to integers by their common
denominator and Bellman–Ford computes longest walks from a virtual source joined to every node
(``h`` = the longest walk weight into each node).  When a round changes nothing, ``h`` is checked
edge by edge and returned; a cycle of the predecessor edges is checked to have positive weight and
returned.  :func:`positive_cycle_networkx` is the naive twin the tests compare it with.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from itertools import pairwise
from math import lcm
from typing import Any

import numpy as np
import numpy.typing as npt

__all__ = ["CycleCheck", "find_positive_cycle", "positive_cycle_networkx"]

IntArray = npt.NDArray[np.int64]
_SAFE = 2**62


@dataclass(frozen=True)
class CycleCheck:
    """The answer of :func:`find_positive_cycle`.

    Attributes
    ----------
    nodes, edges : int
        The size of the graph.
    cycle : tuple of int or None
        Edge indices of a cycle of positive weight, in walk order; ``None`` when there is none.
    weight : Fraction or None
        The cycle's weight.
    potentials : tuple of Fraction or None
        ``h`` with ``w_e + h(u) − h(v) ≤ 0`` on every edge (checked), when there is no positive cycle.
    rounds : int
        Bellman–Ford rounds run.
    """

    nodes: int
    edges: int
    cycle: tuple[int, ...] | None
    weight: Fraction | None
    potentials: tuple[Fraction, ...] | None
    rounds: int

    @property
    def positive(self) -> bool:
        """Whether a cycle of positive weight was found."""
        return self.cycle is not None

    def to_dict(self) -> dict[str, Any]:
        """Sizes, rounds and the cycle (weights as ``"p/q"``); potentials are left out."""
        return {"nodes": self.nodes, "edges": self.edges, "rounds": self.rounds,
                "cycle": None if self.cycle is None else list(self.cycle),
                "weight": None if self.weight is None else str(self.weight)}

    def to_json(self) -> str:
        """:meth:`to_dict` as JSON text."""
        return json.dumps(self.to_dict())


def find_positive_cycle(nodes: int, tails: Sequence[int] | IntArray, heads: Sequence[int] | IntArray,
                        weights: Sequence[Fraction | int]) -> CycleCheck:
    """Decide exactly whether the digraph has a cycle of positive weight.

    Parameters
    ----------
    nodes : int
        Nodes are ``0 … nodes−1``.
    tails, heads, weights
        Edge ``e`` goes from ``tails[e]`` to ``heads[e]`` with weight ``weights[e]`` (exact).

    Examples
    --------
    >>> r = find_positive_cycle(3, [0, 1, 2], [1, 2, 0], [Fraction(1, 2), Fraction(-1, 3), Fraction(-1, 6)])
    >>> r.positive, r.potentials
    (False, (Fraction(0, 1), Fraction(1, 2), Fraction(1, 6)))
    >>> r = find_positive_cycle(3, [0, 1, 2, 1], [1, 2, 0, 0], [1, -1, 0, 0])
    >>> r.cycle, r.weight
    ((0, 3), Fraction(1, 1))
    """
    n_edges = len(tails)
    if not len(heads) == len(weights) == n_edges:
        raise ValueError("tails, heads and weights must have one entry per edge")
    w = [Fraction(x) for x in weights]
    scale = lcm(1, *(x.denominator for x in w))
    ints = [int(x * scale) for x in w]
    t, h = np.asarray(tails, dtype=np.int64), np.asarray(heads, dtype=np.int64)
    if n_edges and (t.min() < 0 or h.min() < 0 or max(t.max(), h.max()) >= nodes):
        raise ValueError("an edge names a node outside 0 .. nodes-1")
    top = max((abs(x) for x in ints), default=0) * (nodes + 1)
    if top < _SAFE:
        dist, cycle, rounds = _bellman_ford(nodes, t, h, np.asarray(ints, dtype=np.int64))
    else:
        dist, cycle, rounds = _bellman_ford_python(nodes, t.tolist(), h.tolist(), ints)
    if cycle is not None:
        return CycleCheck(nodes, n_edges, cycle, sum((w[e] for e in cycle), Fraction(0)), None, rounds)
    pot = tuple(Fraction(int(d), scale) for d in dist)
    for e in range(n_edges):  # the certificate itself: every edge closes no gap
        if w[e] + pot[tails[e]] - pot[heads[e]] > 0:
            raise AssertionError(f"Bellman-Ford converged but edge {e} violates its potentials")
    return CycleCheck(nodes, n_edges, None, None, pot, rounds)


def _bellman_ford(nodes: int, t: IntArray, h: IntArray,
                  w: IntArray) -> tuple[list[int], tuple[int, ...] | None, int]:
    """Longest walks by synchronous rounds in int64 (the caller checked that nothing can overflow)."""
    dist = np.zeros(nodes, dtype=np.int64)
    pred = np.full(nodes, -1, dtype=np.int64)
    for rounds in range(1, nodes + 2):
        cand = dist[t] + w
        best = dist.copy()
        np.maximum.at(best, h, cand)
        better = best > dist
        if not better.any():
            return dist.tolist(), None, rounds
        hit = np.flatnonzero(better[h] & (cand == best[h]))
        pred[h[hit]] = hit
        dist = best
        cycle = _pred_cycle(pred.tolist(), t.tolist(), [int(x) for x in np.flatnonzero(better)])
        if cycle is not None and int(w[list(cycle)].sum()) > 0:
            return dist.tolist(), cycle, rounds
    return _fallback(nodes, t.tolist(), h.tolist(), w.tolist(), nodes + 1)


def _bellman_ford_python(nodes: int, t: list[int], h: list[int],
                         w: list[int]) -> tuple[list[int], tuple[int, ...] | None, int]:
    """The same rounds over Python integers (weights too large for int64)."""
    dist, pred = [0] * nodes, [-1] * nodes
    for rounds in range(1, nodes + 2):
        best = dist[:]
        for e, (u, v) in enumerate(zip(t, h, strict=True)):
            if dist[u] + w[e] > best[v]:
                best[v], pred[v] = dist[u] + w[e], e
        changed = [v for v in range(nodes) if best[v] > dist[v]]
        dist = best
        if not changed:
            return dist, None, rounds
        cycle = _pred_cycle(pred, t, changed)
        if cycle is not None and sum(w[e] for e in cycle) > 0:
            return dist, cycle, rounds
    return _fallback(nodes, t, h, w, nodes + 1)


def _pred_cycle(pred: list[int], tails: list[int], starts: list[int]) -> tuple[int, ...] | None:
    """A cycle of the predecessor edges reached backwards from ``starts``, as edges in walk order."""
    state = [0] * len(pred)  # 0 unseen, 1 on the current path, 2 done
    for s in starts:
        path, v = [], s
        while v >= 0 and state[v] == 0 and pred[v] >= 0:
            state[v] = 1
            path.append(v)
            v = tails[pred[v]]
        if v >= 0 and state[v] == 1:
            loop = path[path.index(v):]
            return tuple(reversed([pred[u] for u in loop]))
        for u in path:
            state[u] = 2
    return None


def _fallback(nodes: int, t: list[int], h: list[int], w: list[int],
              rounds: int) -> tuple[list[int], tuple[int, ...] | None, int]:
    """After ``nodes + 1`` improving rounds a positive cycle exists; find one with the naive twin."""
    cycle = positive_cycle_networkx(nodes, t, h, w)
    assert cycle is not None, "Bellman-Ford kept improving, yet no positive cycle exists"
    return [0] * nodes, cycle, rounds


def positive_cycle_networkx(nodes: int, tails: Sequence[int], heads: Sequence[int],
                            weights: Sequence[Fraction | int]) -> tuple[int, ...] | None:
    """The naive twin: a positive cycle as a negative one of ``−w`` (networkx), or ``None``.

    Of parallel edges only the heaviest can lie on a positive cycle, so it alone is kept; the cycle is
    returned as edge indices in walk order.

    >>> positive_cycle_networkx(2, [0, 1, 1], [1, 0, 0], [2, -3, -1])
    (0, 2)
    >>> positive_cycle_networkx(2, [0, 1], [1, 0], [1, -1]) is None
    True
    """
    import networkx as nx

    g = nx.DiGraph()
    g.add_nodes_from(range(nodes))
    best: dict[tuple[int, int], int] = {}
    for e, (u, v) in enumerate(zip(tails, heads, strict=True)):
        if (u, v) not in best or weights[e] > weights[best[u, v]]:
            best[u, v] = e
    for (u, v), e in best.items():
        g.add_edge(u, v, weight=-Fraction(weights[e]))
    for u, v in list(best):
        if u == v and weights[best[u, v]] > 0:
            return (best[u, v],)
    g.remove_edges_from([(u, u) for u in range(nodes)])
    g.add_node("source")
    for u in range(nodes):
        g.add_edge("source", u, weight=Fraction(0))
    try:
        ring = nx.find_negative_cycle(g, "source")
    except nx.NetworkXError:
        return None
    return tuple(best[u, v] for u, v in pairwise(ring))
