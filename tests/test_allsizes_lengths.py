"""Lengths of closed walks: the component path against the naive reachable sets, and both against
closed walks counted by matrix powers."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from recurrence.allsizes.graph import de_bruijn
from recurrence.allsizes.lengths import components, naive_walk_lengths, period, shortest_walk, walk_lengths
from recurrence.allsizes.lifted import Family
from recurrence.model import EMPTY


@st.composite
def graphs(draw: st.DrawFn) -> tuple[list[list[int]], set[int], set[int] | None]:
    n = draw(st.integers(1, 9))
    succ = [sorted(set(draw(st.lists(st.integers(0, n - 1), max_size=3)))) for _ in range(n)]
    marked = set(draw(st.lists(st.integers(0, n - 1), min_size=1, max_size=3)))
    required = draw(st.none() | st.sets(st.integers(0, n - 1), min_size=1, max_size=3))
    return succ, marked, required


def by_matrix_powers(succ: list[list[int]], marked: set[int], required: set[int] | None, most: int) -> list[int]:
    """Lengths n <= most with a closed walk through both, from powers of the flagged adjacency."""
    n = len(succ)
    a = np.zeros((2 * n, 2 * n), dtype=np.int64)
    for u, vs in enumerate(succ):
        for v in vs:
            for f in (0, 1):
                a[2 * u + f, 2 * v + (1 if required is None or v in required else f)] = 1
    out, p = [], np.eye(2 * n, dtype=np.int64)
    for m in range(1, most + 1):
        p = np.minimum(p @ a, 1)
        if any(p[2 * u + (1 if required is None or u in required else 0), 2 * u + 1] for u in marked):
            out.append(m)
    return out


Graph = tuple[list[list[int]], set[int], set[int] | None]


@given(graphs())
def test_component_path_equals_naive_twin_and_matrix_powers(g: Graph) -> None:
    succ, marked, required = g
    clever, naive = walk_lengths(succ, marked, required), naive_walk_lengths(succ, marked, required)
    assert clever.lengths == naive.lengths
    one_by_one = walk_lengths(succ, marked, required, chunk=1)  # further starts only while some length is unshown
    assert one_by_one.lengths == naive.lengths
    assert list(clever.lengths.up_to(60)) == by_matrix_powers(succ, marked, required, 60)
    least = clever.lengths.smallest()
    if least is not None:
        walk = shortest_walk(succ, clever.start, least, required)  # type: ignore[arg-type]
        assert len(walk) == least and walk[0] in marked
        assert all(walk[(i + 1) % least] in succ[walk[i]] for i in range(least))
        assert required is None or set(walk) & required


@given(graphs())
def test_components_and_periods_match_networkx(g: Graph) -> None:
    succ = g[0]
    graph = nx.DiGraph()
    graph.add_nodes_from(range(len(succ)))
    graph.add_edges_from((u, v) for u, vs in enumerate(succ) for v in vs)
    assert sorted(map(sorted, components(succ))) == sorted(map(sorted, nx.strongly_connected_components(graph)))
    for comp in components(succ):
        sub = graph.subgraph(comp)
        if sub.number_of_edges():
            cycles = [len(c) for c in nx.simple_cycles(sub)]
            assert period(succ, comp) == np.gcd.reduce(cycles)
        else:
            assert period(succ, comp) == 0


@pytest.mark.parametrize("family", [Family(None, 1, 0), Family(2, 2, 1), Family(3, 2, 0, "fi"), Family(1, 1, 1)],
                         ids=str)
def test_real_graphs_both_ways(family: Family) -> None:
    """On lifted de Bruijn graphs: lengths of closed walks through a car of d = 0 and an empty site."""
    g = de_bruijn(family)
    marked = {i for i in range(len(g.nodes)) if g.first(i)[0] != EMPTY and g.first(i)[1] == 0}
    required = {i for i in range(len(g.nodes)) if g.first(i)[0] == EMPTY}
    naive = naive_walk_lengths(g.succ, marked, required).lengths
    assert walk_lengths(g.succ, marked, required).lengths == naive
    assert walk_lengths(g.succ, marked, required, chunk=3).lengths == naive
    graph = g.to_networkx()
    for u in sorted(marked)[::max(1, len(marked) // 12)]:  # a closed walk through u and a required node
        both_ways = any(nx.has_path(graph, u, r) and nx.has_path(graph, r, u) for r in required)
        assert (not walk_lengths(g.succ, {u}, required).lengths.is_empty()) == both_ways
