"""The window graph against the reference step: around the lift of every state of every small ring, the
edge weights add up to ``ΔΦ + (pattern count) − μ · slack`` computed state by state with ``step``."""

from __future__ import annotations

import itertools
import random
from collections.abc import Iterator
from fractions import Fraction

import pytest

from recurrence.allsizes.certificate import Certificate, Count, Density, potential
from recurrence.allsizes.lifted import Family, lift
from recurrence.allsizes.windows import MAX_EDGES, all_keys, build_window_graph, edge_estimate, edge_weights
from recurrence.errors import ResourceError
from recurrence.model import EMPTY, Ring, State
from recurrence.patterns import parse_pattern
from recurrence.rules import step

FAMILIES = [Family(None, 1, 0, "fi"), Family(None, 2, 0), Family(1, 2, 0), Family(2, 2, 1), Family(3, 2, 0, "fi"),
            Family(2, 3, 0), Family(3, 1, 2)]
PATTERNS = [("11",), ("1100",), ("00", "[1]0"), ("[1:*]1",), ("~01",)]


def _states(family: Family, ring: Ring) -> Iterator[State]:
    per_site = [(EMPTY, *family.cells(x % family.period)) for x in range(ring.sites)]
    for cells in itertools.product(*per_site):
        yield State(tuple(cells))


def _count(ring: Ring, state: State, patterns: tuple[str, ...], count: Count) -> int:
    total = 0
    for text in patterns:
        p = parse_pattern(text)
        at = [p.matches(ring, state, i) for i in range(ring.sites)]
        total += sum(a and (count == "all" or not at[i - 1]) for i, a in enumerate(at))
    return total


def _usable(family: Family, patterns: tuple[str, ...]) -> bool:
    return family.t_wait > 0 or not any(":" in p for p in patterns)


@pytest.mark.parametrize("family", FAMILIES, ids=Family.describe)
@pytest.mark.parametrize("patterns", PATTERNS, ids="|".join)
@pytest.mark.parametrize("count", ["all", "runs"])
def test_walk_weights_are_the_brute_force_sums(family: Family, patterns: tuple[str, ...], count: Count) -> None:
    if not _usable(family, patterns):
        pytest.skip("a waiting-car token needs t_wait > 0")
    rng = random.Random(f"{family}{patterns}{count}")
    m = rng.choice([1, 2, 3])
    graph = build_window_graph(family, m, patterns)
    keys = list(all_keys(family, m))
    phi = tuple((k, Fraction(rng.randint(-6, 6), rng.randint(1, 4))) for k in rng.sample(keys, min(8, len(keys))))
    density = Density(rng.choice(["<=", ">="]), Fraction(rng.randint(1, 4), 4))
    cert = Certificate(family.spacing, family.vmax, family.t_wait, family.rule, patterns, density, m,
                       Fraction(rng.randint(0, 5), 3), tuple((k, v) for k, v in phi if v), count=count)
    weights = edge_weights(graph, cert)
    edge_of = {(int(r), run): e for e, (r, run) in enumerate(zip(graph.phases, graph.runs, strict=True))}
    checked = 0
    for blocks in range(1, 8 // family.period + 1):
        ring = family.ring(blocks)
        for x in _states(family, ring):
            walk = lift(ring, x)
            n = ring.sites
            edges = [edge_of[i % family.period, tuple(walk[(i + j) % n] for j in range(graph.width))]
                     for i in range(n)]
            assert all(graph.heads[a] == graph.tails[b] for a, b in zip(edges, edges[1:] + edges[:1], strict=True))
            want = (potential(cert, ring, step(ring, x).state) - potential(cert, ring, x)
                    + _count(ring, x, patterns, count) - cert.mu * density.slack(x.n_cars, n))
            assert sum(weights[e] for e in edges) == want
            checked += 1
    assert checked > 0


def test_refused_up_front() -> None:
    family = Family(2, 3, 2)
    assert edge_estimate(family, 30) > MAX_EDGES
    with pytest.raises(ResourceError, match=r"needs up to [\d,]+ edges"):
        build_window_graph(family, 27, ["11"])
