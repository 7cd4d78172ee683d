"""Tests of recurrence.graph: the numpy analysis, a naive one and networkx must agree."""

from __future__ import annotations

import itertools

import networkx as nx
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from recurrence.exploration import successor_table
from recurrence.graph import RECURRENT, GraphAnalysis, analyze_functional_graph, label_permutation
from recurrence.model import Ring
from tests.naive_space import naive_graph
from tests.small_rings import ring_id, small_rings


def _hist(values: list[int]) -> dict[int, int]:
    out: dict[int, int] = {}
    for v in values:
        out[v] = out.get(v, 0) + 1
    return dict(sorted(out.items()))


def _check_against_naive(succ: list[int], g: GraphAnalysis) -> None:
    n = naive_graph(succ)
    assert g.image_sizes == n["images"]
    assert [g.cycle(i).tolist() for i in range(g.cycle_count)] == n["cycles"]
    assert g.attractor.tolist() == n["attractor"]
    assert g.transient_histogram == _hist(n["depth"])  # type: ignore[arg-type]
    assert g.in_degree_histogram == _hist(n["indeg"])  # type: ignore[arg-type]
    assert set(np.flatnonzero(g.height == RECURRENT).tolist()) == n["recurrent"]
    # h(s) >= k iff s in T^k(S): check the height against iterated images
    current = set(range(len(succ)))
    for k in range(len(n["images"]) + 1):  # type: ignore[arg-type]
        assert set(np.flatnonzero(g.height >= k).tolist()) == current
        current = {succ[s] for s in current}


def _check_against_networkx(succ: list[int], g: GraphAnalysis) -> None:
    dg = nx.DiGraph()
    dg.add_nodes_from(range(len(succ)))
    dg.add_edges_from(enumerate(succ))
    cycles = {frozenset(c) for c in nx.attracting_components(dg)}
    assert cycles == {frozenset(g.cycle(i).tolist()) for i in range(g.cycle_count)}
    basins = sorted(len(c) for c in nx.weakly_connected_components(dg))
    assert basins == sorted(g.basin_sizes)
    for comp in nx.weakly_connected_components(dg):
        assert len({int(g.attractor[s]) for s in comp}) == 1  # one attractor per basin
    assert _hist([d for _, d in dg.in_degree()]) == g.in_degree_histogram


@given(st.lists(st.integers(0, 10**6), min_size=1, max_size=80))
def test_random_functional_graphs(raw: list[int]) -> None:
    succ = [x % len(raw) for x in raw]
    g = analyze_functional_graph(np.array(succ))
    _check_against_naive(succ, g)
    _check_against_networkx(succ, g)


@pytest.mark.parametrize("ring", list(small_rings(6))[::3], ids=ring_id)
def test_state_graphs_of_small_rings(ring: Ring) -> None:
    for cars in range(ring.sites + 1):
        succ, _ = successor_table(ring, cars)
        g = analyze_functional_graph(succ)
        _check_against_naive(succ.tolist(), g)
        _check_against_networkx(succ.tolist(), g)


def test_large_first_round_uses_the_same_peeling() -> None:
    """A graph whose Garden-of-Eden layer is most of the states (the bincount branch)."""
    rng = np.random.default_rng(3)
    succ = rng.integers(0, 50, size=2000)
    g = analyze_functional_graph(succ)
    _check_against_naive(succ.tolist(), g)


@pytest.mark.parametrize("bad", [[], [0, 2], [-1]])
def test_bad_tables(bad: list[int]) -> None:
    with pytest.raises(ValueError, match="successor"):
        analyze_functional_graph(np.array(bad, dtype=np.int64))


@given(st.lists(st.integers(0, 10**6), min_size=1, max_size=60))
def test_unit_weights_change_nothing(raw: list[int]) -> None:
    succ = np.array([x % len(raw) for x in raw])
    ones = np.ones(len(raw), dtype=np.int64)
    plain, weighted = analyze_functional_graph(succ), analyze_functional_graph(succ, weights=ones)
    for name in ("image_sizes", "basin_sizes", "in_degree_histogram", "transient_histogram"):
        assert getattr(plain, name) == getattr(weighted, name), name
    assert np.array_equal(plain.height, weighted.height) and np.array_equal(plain.attractor, weighted.attractor)


@given(st.lists(st.integers(0, 10**6), min_size=1, max_size=40), st.integers(2, 4))
def test_weighted_graph_counts_the_graph_it_stands_for(raw: list[int], copies: int) -> None:
    """A graph made of ``copies`` disjoint copies of ``succ`` analysed directly, and as ``succ`` with every
    node weighted ``copies``: the same counts (a naive twin of the weighted analysis)."""
    size = len(raw)
    succ = np.array([x % size for x in raw])
    many = np.concatenate([succ + k * size for k in range(copies)])
    direct, weighted = analyze_functional_graph(many), analyze_functional_graph(succ, weights=np.full(size, copies))
    assert direct.image_sizes == weighted.image_sizes
    assert direct.in_degree_histogram == weighted.in_degree_histogram
    assert direct.transient_histogram == weighted.transient_histogram
    assert sorted(direct.basin_sizes) == sorted(b // copies for b in weighted.basin_sizes for _ in range(copies))
    assert np.array_equal(direct.height[:size], weighted.height)


def test_weighted_in_degrees_divide_by_the_class_size() -> None:
    """Two classes of size 2 map onto a class of size 1 that maps to itself: its state has 5 preimages."""
    g = analyze_functional_graph(np.array([2, 2, 2]), weights=np.array([2, 2, 1]))
    assert g.in_degree_histogram == {0: 4, 5: 1} and g.image_sizes == (5, 1)


def _naive_permutation_cycles(local: list[int]) -> list[list[int]]:
    """The cycles of a permutation, each from its smallest position, by smallest position (a walk)."""
    seen: set[int] = set()
    out = []
    for p in range(len(local)):
        if p not in seen:
            cycle = [p]
            while local[cycle[-1]] != p:
                cycle.append(local[cycle[-1]])
            seen.update(cycle)
            out.append(cycle)
    return out


@pytest.mark.parametrize("size", range(1, 7))
def test_label_permutation_equals_a_walk_on_every_small_permutation(size: int) -> None:
    for perm in itertools.permutations(range(size)):
        ordered, starts, cycle_of = label_permutation(np.array(perm))
        cycles = _naive_permutation_cycles(list(perm))
        ends = [*starts[1:].tolist(), size]
        assert [ordered[a:b].tolist() for a, b in zip(starts.tolist(), ends, strict=True)] == cycles
        assert [next(i for i, c in enumerate(cycles) if p in c) for p in range(size)] == cycle_of.tolist()


@given(st.integers(0, 2**32 - 1), st.integers(1, 3000))
def test_label_permutation_equals_a_walk_on_random_permutations(seed: int, size: int) -> None:
    perm = np.random.default_rng(seed).permutation(size)
    ordered, starts, _ = label_permutation(perm)
    ends = [*starts[1:].tolist(), size]
    cycles = [ordered[a:b].tolist() for a, b in zip(starts.tolist(), ends, strict=True)]
    assert cycles == _naive_permutation_cycles(perm.tolist())
