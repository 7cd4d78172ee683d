"""The lengths of closed walks through marked nodes of a graph, exactly, as a set of integers.

The question of :mod:`recurrence.allsizes.image` is: for which ``n`` does a closed walk of length ``n`` pass
through a node of ``marked`` and a node of ``required``?  The answer is a finite set plus finitely many
arithmetic progressions (:class:`~recurrence.allsizes.proof.BlockSet`).

:func:`walk_lengths` answers it from the strongly connected components.  A closed walk stays in one
component ``C``; its length is a multiple of ``C``'s period ``p`` (the gcd of its cycle lengths).  For a
start ``u`` of ``C`` the lengths ``L_u`` of closed walks at ``u`` through ``required`` are closed under
addition (two such walks in a row are one), so ``L_u`` is known exactly once, with ``ℓ`` its least
element, the least element of every residue class of multiples of ``p`` modulo ``ℓ`` is known: ``L_u`` is
those plus multiples of ``ℓ``, and holds every multiple of ``p`` above ``F_u = max − ℓ``.  The union over
the starts therefore holds every multiple of ``p`` above the explicit threshold ``T = min_u F_u``, and below
``T`` it is read off the walks of length at most ``T``.  The walks of each length are followed for many
starts at once, as the columns of one boolean matrix; further starts are followed only while some
multiple of ``p`` up to ``T`` has not been shown, and only up to the largest such.

:func:`naive_walk_lengths` is the plain twin: the sets of nodes reachable from each start in exactly
``n`` steps, followed until the whole tuple of sets repeats.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Sequence
from dataclasses import dataclass
from typing import Any

from recurrence.allsizes.proof import BlockSet, Progression
from recurrence.errors import ResourceError

__all__ = ["MAX_CELLS", "Lengths", "components", "naive_walk_lengths", "period", "shortest_walk", "walk_lengths"]

MAX_CELLS = 50_000_000
"""The most boolean cells (nodes of a component, twice, times the starts followed at once)."""

Succ = Sequence[Sequence[int]]


def components(succ: Succ) -> list[list[int]]:
    """The strongly connected components (Tarjan's algorithm, without recursion).

    >>> sorted(map(sorted, components([[1], [0, 2], [], [3]])))
    [[0, 1], [2], [3]]
    """
    n = len(succ)
    index, low, on_stack = [-1] * n, [0] * n, [False] * n
    stack: list[int] = []
    out: list[list[int]] = []
    counter = 0
    for root in range(n):
        if index[root] >= 0:
            continue
        work = [(root, 0)]
        while work:
            v, i = work.pop()
            if i == 0:
                index[v] = low[v] = counter
                counter += 1
                stack.append(v)
                on_stack[v] = True
            if i < len(succ[v]):
                work.append((v, i + 1))
                w = succ[v][i]
                if index[w] < 0:
                    work.append((w, 0))
                elif on_stack[w]:
                    low[v] = min(low[v], index[w])
                continue
            if low[v] == index[v]:
                comp = []
                while True:
                    w = stack.pop()
                    on_stack[w] = False
                    comp.append(w)
                    if w == v:
                        break
                out.append(comp)
            if work:
                parent = work[-1][0]
                low[parent] = min(low[parent], low[v])
    return out


def period(succ: Succ, comp: Collection[int]) -> int:
    """The gcd of the cycle lengths of a strongly connected component (0 when it has no edge).

    Levels from any node by breadth-first search; every edge ``u -> v`` of the component gives
    ``level(u) + 1 - level(v)``, and their gcd is the period.

    >>> period([[1], [2], [0, 3], [0]], {0, 1, 2, 3}), period([[1], [2], [0, 3], [1]], {0, 1, 2, 3})
    (1, 3)
    >>> period([[1], [0]], {0, 1}), period([[]], {0})
    (2, 0)
    """
    inside = set(comp)
    root = min(inside)
    level = {root: 0}
    frontier = [root]
    while frontier:
        nxt = []
        for u in frontier:
            for v in succ[u]:
                if v in inside and v not in level:
                    level[v] = level[u] + 1
                    nxt.append(v)
        frontier = nxt
    g = 0
    for u in inside:
        for v in succ[u]:
            if v in inside:
                g = math.gcd(g, level[u] + 1 - level[v])
    return g


@dataclass(frozen=True)
class Lengths:
    """The lengths ``n`` of closed walks through a marked and a required node, with the least one's start.

    Attributes
    ----------
    lengths : BlockSet
        In steps of the graph.
    start : int or None
        A marked node on a closed walk of the least length (``None`` when there is none).
    threshold : int or None
        Every multiple of the period above it is a length (:func:`walk_lengths` only).
    """

    lengths: BlockSet
    start: int | None
    threshold: int | None = None


def _flagged(succ: Succ, comp: list[int], required: Collection[int] | None) -> tuple[Any, dict[int, int]]:
    """The component's adjacency, transposed, on (node, seen a required node) pairs: ``2i + flag``."""
    import numpy as np
    from scipy import sparse  # type: ignore[import-untyped]

    where = {u: i for i, u in enumerate(comp)}
    rows, cols = [], []
    for u in comp:
        for v in succ[u]:
            j = where.get(v)
            if j is None:
                continue
            hit = required is None or v in required
            for flag in (0, 1):
                rows.append(2 * j + (1 if hit else flag))
                cols.append(2 * where[u] + flag)
    data = np.ones(len(rows), dtype=np.int8)
    size = 2 * len(comp)
    return sparse.csr_matrix((data, (rows, cols)), shape=(size, size)), where


def walk_lengths(succ: Succ, marked: Collection[int], required: Collection[int] | None = None, *,
                 chunk: int = 256) -> Lengths:
    """The lengths of closed walks through a node of ``marked`` and one of ``required`` (any: ``None``).

    Examples
    --------
    A 2-cycle and a 3-cycle through node 0: every length 2a + 3b; through node 3 as well, 3a + 2b with a >= 1.

    >>> walk_lengths([[1, 2], [0], [3], [0]], {0}).lengths.describe()
    'K ∈ {K ≥ 2}'
    >>> walk_lengths([[1, 2], [0], [3], [0]], {0}, {3}).lengths.describe()
    'K ∈ {3} ∪ {K ≥ 5}'
    """
    marked_set, req = set(marked), None if required is None else set(required)
    finite: set[int] = set()
    progs: list[Progression] = []
    best: tuple[int, int] | None = None
    thresholds = []
    for comp in components(succ):
        starts = sorted(marked_set.intersection(comp))
        p = period(succ, comp)
        if not starts or p == 0 or (req is not None and not req.intersection(comp)):
            continue
        t, found, u_star = _component_lengths(succ, comp, starts, req, p, chunk)
        thresholds.append(t)
        finite |= set(found)
        progs.append(Progression(t + 1, p, 0))
        least, u = min(found.items()) if found else (t + 1 + (-(t + 1)) % p, u_star)
        if best is None or least < best[0]:
            best = (least, u)
    return Lengths(BlockSet.of(finite, progs), None if best is None else best[1],
                   max(thresholds) if thresholds else None)


def _component_lengths(succ: Succ, comp: list[int], starts: list[int], req: set[int] | None, p: int,
                       chunk: int) -> tuple[int, dict[int, int], int]:
    """``(T, {n: a start with a closed walk of length n} for every length n <= T, a start holding every
    multiple of p above T)``."""
    import numpy as np

    adj_t, where = _flagged(succ, comp, req)
    size = 2 * len(comp)
    if size > MAX_CELLS:
        raise ResourceError(f"a component of {len(comp):,} nodes is above the {MAX_CELLS // 2:,} followed at once")
    width = max(1, min(chunk, MAX_CELLS // size))
    threshold: tuple[int, int] | None = None  # (T, its start)
    hits: dict[int, int] = {}

    def missing() -> list[int]:
        """The multiples of p up to T that no start has shown yet (only they need more starts)."""
        assert threshold is not None
        return [m for m in range(p, threshold[0] + 1, p) if m not in hits]

    for lo in range(0, len(starts), width):
        if threshold is not None and not missing():
            break
        block = starts[lo:lo + width]
        cols = np.arange(len(block))
        init = np.array([2 * where[u] + (1 if req is None or u in req else 0) for u in block])
        target = np.array([2 * where[u] + 1 for u in block])
        x = np.zeros((size, len(block)), dtype=np.int8)
        x[init, cols] = 1
        least: list[int | None] = [None] * len(block)
        classes: list[dict[int, int]] = [{} for _ in block]
        done = np.zeros(len(block), dtype=bool)
        n = 0
        while not done.all() and (threshold is None or n < max(missing(), default=0)):
            n += 1
            x = (adj_t @ x > 0).astype(np.int8)
            for c in np.flatnonzero((x[target, cols] > 0) & ~done):
                hits.setdefault(n, block[c])
                first = least[c] = least[c] or n
                classes[c].setdefault(n % first, n)
                if len(classes[c]) == first // p:  # every class of multiples of p modulo the least length
                    done[c] = True
                    f_u = max(classes[c].values()) - first
                    for low in classes[c].values():  # its lengths up to F_u; above, every multiple of p
                        for m in range(low, f_u + 1, first):
                            hits.setdefault(m, block[c])
                    if threshold is None or f_u < threshold[0]:
                        threshold = (f_u, block[c])
    assert threshold is not None  # every start of a component with a required node has closed walks
    t = threshold[0]
    return t, {m: u for m, u in sorted(hits.items()) if m <= t}, threshold[1]


def naive_walk_lengths(succ: Succ, marked: Collection[int], required: Collection[int] | None = None) -> Lengths:
    """The twin of :func:`walk_lengths`: reachable sets from every start, until the tuple of them repeats.

    >>> naive_walk_lengths([[1, 2], [0], [3], [0]], {0}, {3}).lengths.describe()
    'K ∈ {3} ∪ {K ≥ 5}'
    """
    req = None if required is None else set(required)
    starts = sorted(set(marked))

    def flag(v: int, f: bool) -> bool:
        return f or req is None or v in req

    current = tuple(frozenset({(u, flag(u, False))}) for u in starts)
    seen = {current: 0}
    members: list[int] = []
    first: dict[int, int] = {}
    n = 0
    while True:
        n += 1
        current = tuple(frozenset((w, flag(w, f)) for v, f in reach for w in succ[v]) for reach in current)
        for u, reach in zip(starts, current, strict=True):
            if (u, True) in reach:
                members.append(n)
                first.setdefault(n, u)
                break
        if current in seen:
            break
        seen[current] = n
    n0, cycle = seen[current], n - seen[current]
    tail = [Progression(n, cycle, m % cycle) for m in members if n0 <= m < n or (m == n and n0 == 0)]
    least = min(members) if members else None
    return Lengths(BlockSet.of([m for m in members if m < n], tail), None if least is None else first[least])


def shortest_walk(succ: Succ, start: int, length: int, required: Collection[int] | None = None) -> list[int]:
    """A closed walk of exactly ``length`` steps from ``start`` through ``required`` (its nodes, the start
    first, without repeating it at the end).

    Raises
    ------
    ValueError
        If there is none.

    >>> shortest_walk([[1, 2], [0], [3], [0]], 0, 5, {3})
    [0, 2, 3, 0, 1]
    """
    req = None if required is None else set(required)

    def flag(v: int, f: bool) -> bool:
        return f or req is None or v in req

    levels = [{(start, flag(start, False))}]
    for _ in range(length):
        levels.append({(w, flag(w, f)) for v, f in levels[-1] for w in succ[v]})
    if (start, True) not in levels[-1]:
        raise ValueError(f"no closed walk of length {length} from node {start}")
    walk, here = [], (start, True)
    for t in range(length, 0, -1):
        prev = min(q for q in levels[t - 1] if here[0] in succ[q[0]] and flag(here[0], q[1]) == here[1])
        walk.append(prev[0])
        here = prev
    return walk[::-1]
