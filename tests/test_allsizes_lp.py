"""The certificate LP and its rounding: only exactly checked roundings are proofs."""

from __future__ import annotations

from fractions import Fraction

import pytest

from recurrence.allsizes.certificate import parse_density
from recurrence.allsizes.lifted import Family
from recurrence.allsizes.lp import DENOMINATORS, LPResult, round_solution, solve_lp
from recurrence.allsizes.recurrent import _count, check_certificate
from recurrence.allsizes.windows import build_window_graph

RULE184 = Family(None, 1, 0, "fi")


def test_feasible_and_rounded_to_an_exact_certificate() -> None:
    graph = build_window_graph(RULE184, 4, ["1100"])
    lp = solve_lp(graph, None, "runs")
    assert lp.feasible and lp.variables == 2 * len(graph.keys) + graph.nodes + 1
    assert lp.constraints == graph.edges + 2 * len(graph.keys)
    valid = [c for c in round_solution(graph, None, lp, "runs") if check_certificate(c, graph).valid]
    assert valid and all(isinstance(v, Fraction) for _, v in valid[0].phi)


def test_infeasible() -> None:
    lp = solve_lp(build_window_graph(RULE184, 3, ["1100"]), None)
    assert not lp.feasible and "infeasible" in lp.message.lower()


def test_rounding_candidates_are_distinct_and_small() -> None:
    graph = build_window_graph(RULE184, 1, ["11"])
    lp = LPResult(True, "", tuple(0.3333333333 + k for k in range(len(graph.keys))), 0.5, 0, 0, 0.0)
    density = parse_density("<=1/2")
    cands = list(round_solution(graph, density, lp))
    assert len({(c.phi, c.mu) for c in cands}) == len(cands) > 1
    assert cands[0].mu in (0, 1) and all(v.denominator == 1 for _, v in cands[0].phi)
    assert any(dict(c.phi) == {k: Fraction(1, 3) + i for i, k in enumerate(graph.keys)} for c in cands)
    assert DENOMINATORS[0] == 1


@pytest.mark.parametrize(("family", "pattern", "density", "count"), [
    (RULE184, "11", None, "all"),        # the full ring has 11 at every site and no restriction excludes it
    (RULE184, "11", "<=1/2", "runs"),    # ... which rho <= 1/2 does
    (RULE184, "1100", None, "runs"),     # 1100 can occur at no two adjacent sites
    (RULE184, "0", ">=1/2", "runs"),
    (RULE184, "0", "<=1/2", "all"),      # the empty ring
])
def test_what_is_counted(family: Family, pattern: str, density: str | None, count: str) -> None:
    graph = build_window_graph(family, 1, [pattern])
    assert _count(graph, None if density is None else parse_density(density)) == count
