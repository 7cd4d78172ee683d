"""The exact positive-cycle check against networkx on random small graphs, and its edge cases."""

from __future__ import annotations

from fractions import Fraction

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from recurrence.allsizes.cycles import find_positive_cycle, positive_cycle_networkx


@st.composite
def graphs(draw: st.DrawFn) -> tuple[int, list[int], list[int], list[Fraction]]:
    nodes = draw(st.integers(1, 7))
    edges = draw(st.lists(st.tuples(st.integers(0, nodes - 1), st.integers(0, nodes - 1),
                                    st.fractions(min_value=-3, max_value=2, max_denominator=6)), max_size=20))
    return nodes, [u for u, _, _ in edges], [v for _, v, _ in edges], [w for _, _, w in edges]


def _is_cycle(tails: list[int], heads: list[int], cycle: tuple[int, ...]) -> bool:
    return all(heads[a] == tails[b] for a, b in zip(cycle, cycle[1:] + cycle[:1], strict=True))


@settings(max_examples=300, deadline=None)
@given(graphs())
def test_agrees_with_networkx(g: tuple[int, list[int], list[int], list[Fraction]]) -> None:
    nodes, tails, heads, weights = g
    ours, twin = find_positive_cycle(nodes, tails, heads, weights), positive_cycle_networkx(*g)
    assert ours.positive == (twin is not None)
    for cycle in (ours.cycle, twin):
        if cycle is not None:
            assert _is_cycle(tails, heads, cycle)
            assert sum(weights[e] for e in cycle) > 0
    if ours.cycle is not None:
        assert ours.weight == sum(weights[e] for e in ours.cycle)
    else:
        h = ours.potentials
        assert h is not None
        assert all(w + h[u] - h[v] <= 0 for u, v, w in zip(tails, heads, weights, strict=True))


@settings(max_examples=100, deadline=None)
@given(graphs(), st.integers(40, 80))
def test_huge_weights_take_the_python_path(g: tuple[int, list[int], list[int], list[Fraction]], bits: int) -> None:
    """Weights too large for int64 give the same answer as the same graph scaled down."""
    nodes, tails, heads, weights = g
    big = find_positive_cycle(nodes, tails, heads, [w * 2**bits for w in weights])
    assert big.positive == find_positive_cycle(*g).positive


def test_zero_weight_cycle_is_not_positive() -> None:
    assert not find_positive_cycle(2, [0, 1], [1, 0], [Fraction(1, 3), Fraction(-1, 3)]).positive


def test_positive_self_loop() -> None:
    r = find_positive_cycle(2, [0, 1], [1, 1], [0, Fraction(1, 10**30)])
    assert r.cycle == (1,) and r.weight == Fraction(1, 10**30)


@pytest.mark.parametrize(("tails", "heads"), [([0], [2]), ([-1], [0]), ([0, 1], [1])])
def test_bad_edges(tails: list[int], heads: list[int]) -> None:
    with pytest.raises(ValueError, match="edge"):
        find_positive_cycle(2, tails, heads, [0] * len(tails))


@pytest.mark.parametrize("length", [1, 2, 50, 301])
def test_long_cycles(length: int) -> None:
    """A ring of ``length`` nodes, weight ``+1/length`` in all, with zero-weight chords: found exactly."""
    tails = list(range(length)) + [0] * (length - 1)
    heads = [(u + 1) % length for u in range(length)] + list(range(1, length))
    weights = [Fraction(1, length) - (1 if u == 0 else 0) + (1 if u == length - 1 else 0) for u in range(length)]
    weights += [Fraction(-2)] * (length - 1)
    r = find_positive_cycle(length, tails, heads, weights)
    assert r.weight == Fraction(1) and sorted(r.cycle or ()) == list(range(length))
    weights[0] -= Fraction(1)
    assert not find_positive_cycle(length, tails, heads, weights).positive
