"""The de Bruijn graph of lifted windows: closed walks counted against the state count of every small ring."""

from __future__ import annotations

import itertools
import math

import networkx as nx
import numpy as np
import pytest

from recurrence.allsizes.graph import build_graph, completable, de_bruijn
from recurrence.allsizes.lifted import CHECK_WIDTH, Family, consistent, symbols
from recurrence.errors import ResourceError
from recurrence.model import EMPTY

FAMILIES = [Family(s, v, t, rule) for s in (1, 2, 3, 4, None) for v in (1, 2, 3) for t in (0, 1, 2)
            for rule in ("tollbooth", "fi") if not (s is None and t > 0)]


def state_count(family: Family, blocks: int) -> int:
    """|S_N| over every car count: each site empty or a car with each wait its phase allows."""
    return math.prod(1 + len(family.cells(x % family.period)) for x in range(blocks * family.period))


def phase0_closed_walks(a: np.ndarray, phase0: np.ndarray, n: int) -> int:
    p = np.linalg.matrix_power(a.astype(object), n)
    return int(sum(p[i, i] for i in np.flatnonzero(phase0)))


@pytest.mark.parametrize("family", FAMILIES, ids=lambda f: f"L{f.spacing}-V{f.vmax}-t{f.t_wait}-{f.rule}")
def test_true_closed_walks_count_the_states(family: Family) -> None:
    """Closed walks of length K·L from phase-0 nodes, less the spurious all-moving full rings, number
    exactly the states of the ring of K blocks."""
    g = de_bruijn(family)
    a = g.adjacency().toarray()
    phase0 = np.array([g.phase(i) == 0 for i in range(len(g.nodes))])
    spurious = [i for i, (_, (w,)) in enumerate(g.nodes) if all(c != EMPTY and d >= 1 for c, d in w)]
    a_s = g.adjacency(spurious).toarray()
    phase0_s = phase0[spurious]
    most = 12 if g.size.nodes <= 60 else 8
    for blocks in range(1, most // family.period + 1):
        n = blocks * family.period
        true = phase0_closed_walks(a, phase0, n) - (phase0_closed_walks(a_s, phase0_s, n) if spurious else 0)
        assert true == state_count(family, blocks), blocks


@pytest.mark.parametrize("family", FAMILIES[::7], ids=str)
def test_strongly_connected_components_match_networkx(family: Family) -> None:
    from recurrence.allsizes.lengths import components

    g = de_bruijn(family)
    mine = sorted(sorted(c) for c in components(g.succ))
    theirs = sorted(sorted(c) for c in nx.strongly_connected_components(g.to_networkx()))
    assert mine == theirs


def test_edges_are_the_consistent_longer_windows() -> None:
    """Every edge is a window of V_max + 1 sites consistent at its first site, and every such window
    whose two halves are nodes is an edge."""
    family = Family(2, 2, 1)
    g = de_bruijn(family)
    edges = {(g.nodes[u][0], g.nodes[u][1][0] + g.nodes[v][1][0][-1:]) for u, vs in enumerate(g.succ) for v in vs}
    width = CHECK_WIDTH(family)
    expected = set()
    for r in range(family.period):
        for w in itertools.product(*(symbols(family, (r + j) % family.period) for j in range(width))):
            if consistent(family, r, w) and ((r, (w[:-1],)) in g.index) and (((r + 1) % 2, (w[1:],)) in g.index):
                expected.add((r, tuple(w)))
    assert edges == expected


def test_completable_is_exactly_some_completion_consistent() -> None:
    family = Family(3, 3, 1)
    for r in range(3):
        for length in range(1, CHECK_WIDTH(family)):
            for w in itertools.product(*(symbols(family, (r + j) % 3) for j in range(length))):
                rest = itertools.product(*(symbols(family, (r + j) % 3) for j in range(length, CHECK_WIDTH(family))))
                assert completable(family, r, w) == any(consistent(family, r, w + c) for c in rest)


def test_a_graph_too_large_is_refused_with_its_estimate() -> None:
    with pytest.raises(ResourceError, match="needs more than"):
        build_graph(Family(1, 3, 2), 3, max_nodes=1000)
