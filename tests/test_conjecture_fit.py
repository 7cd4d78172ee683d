"""The exact piecewise fit on synthetic exact data: pieces, breakpoints and exceptions recovered; a brute force
over every partition as its twin."""

from __future__ import annotations

from collections.abc import Callable
from fractions import Fraction as F
from itertools import combinations, pairwise, product

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from recurrence.conjecture.fit import Mobius, fit_pieces, meeting_point, null_space

Point = tuple[F, F]


def sample(f: Callable[[F], F], densities: list[F]) -> list[Point]:
    return [(x, f(x)) for x in densities]


GRID = [F(k, 60) for k in range(1, 60)]


def theorem_c(x: F) -> F:
    """Theorem 1 case (c) written out by hand for L = 4, V_max = 2, t_wait = 1 (C = 2): breakpoints 1/4, 1/3,
    1/2."""
    if x <= F(1, 4):
        return F(4, 3)
    if x <= F(1, 3):
        return 1 / (3 * x)
    if x <= F(1, 2):
        return F(1)
    return 1 / (2 * x)


def test_mobius_normal_form_and_text() -> None:
    assert Mobius.of(F(3), F(0), F(3), F(0)) == Mobius.constant(F(1))
    assert Mobius.of(F(2), F(2), F(1), F(1)) == Mobius.constant(F(2))  # (2 + 2ρ)/(1 + ρ) = 2
    f = Mobius.of(F(1), F(0), F(0), F(3))
    assert (f.a, f.b, f.c, f.d) == (F(1, 3), 0, 0, 1) and f.text() == "1/(3ρ)"
    assert Mobius.of(F(1), F(-1), F(0), F(1)).text() == "(1 - ρ)/ρ"
    assert Mobius.of(F(1), F(2), F(3), F(4)).text() == "(1 + 2ρ)/(3 + 4ρ)"
    assert Mobius.of(F(-1), F(0), F(0), F(1)).text() == "-1/ρ"
    with pytest.raises(ValueError):
        Mobius.of(F(1), F(1), F(0), F(0))


@pytest.mark.parametrize("f", [Mobius.of(F(1), F(2), F(3), F(4)), Mobius.of(F(-5), F(7), F(0), F(2)),
                               Mobius.constant(F(3, 7)), Mobius.of(F(2), F(-1), F(1), F(0))])
def test_three_points_fix_the_function(f: Mobius) -> None:
    xs = [F(1, 5), F(1, 3), F(5, 7)]
    pts = [(x, f(x)) for x in xs]
    assert all(y is not None for _, y in pts)
    assert Mobius.through(pts) == f  # type: ignore[arg-type]


def test_no_function_through_two_equal_values_and_a_third() -> None:
    assert Mobius.through([(F(1), F(2)), (F(2), F(2)), (F(3), F(5))]) is None


def test_null_space_is_exact() -> None:
    basis = null_space([[F(1), F(2), F(3)], [F(2), F(4), F(6)]], 3)
    assert len(basis) == 2
    for v in basis:
        assert F(1) * v[0] + 2 * v[1] + 3 * v[2] == 0


def test_theorem_like_function_is_recovered_with_its_breakpoints() -> None:
    r = fit_pieces(sample(theorem_c, GRID))
    assert [p.function.text() for p in r.pieces] == ["4/3", "1/(3ρ)", "1", "1/(2ρ)"]
    assert [b.at for b in r.breakpoints] == [F(1, 4), F(1, 3), F(1, 2)]
    assert r.exceptions == ()
    lo, hi, lo_closed, hi_closed = r.intervals()[1]
    assert (lo, hi, lo_closed, hi_closed) == (F(1, 4), F(1, 3), False, True)


def test_a_point_off_by_one_billionth_is_an_exception() -> None:
    pts = sample(theorem_c, GRID)
    i = GRID.index(F(2, 5))
    pts[i] = (pts[i][0], pts[i][1] + F(1, 10**9))
    r = fit_pieces(pts)
    assert r.exceptions == (i,)
    assert [p.function.text() for p in r.pieces] == ["4/3", "1/(3ρ)", "1", "1/(2ρ)"]
    assert i in r.pieces[2].inside_exceptions


def test_a_discontinuity_is_stated_as_an_interval() -> None:
    def jump(x: F) -> F:
        return F(1) if x <= F(1, 2) else F(1, 3) / x

    r = fit_pieces(sample(jump, GRID))
    (b,) = r.breakpoints
    assert b.at is None and (b.lower, b.upper) == (F(30, 60), F(31, 60))
    assert str(b) == "(1/2, 31/60)"


def test_irrational_meeting_point_is_not_claimed() -> None:
    f, g = Mobius.constant(F(2)), Mobius.of(F(1), F(0), F(0), F(1))  # 2 and 1/ρ meet at 1/2
    assert meeting_point(f, g, F(0), F(1)) == F(1, 2)
    h = Mobius.of(F(0), F(1), F(1), F(0))  # ρ meets 1/ρ at ρ = 1 only (and -1)
    assert meeting_point(h, g, F(0), F(2)) == F(1)
    sq = Mobius.of(F(2), F(0), F(0), F(1))  # 2/ρ = ρ at √2: no rational point
    assert meeting_point(sq, h, F(1), F(2)) is None


def test_densities_shared_by_several_rings() -> None:
    pts = sample(theorem_c, GRID) + sample(theorem_c, [F(1, 2), F(1, 3), F(1, 6)])
    pts.append((F(1, 6), F(1)))  # a small ring off the formula at a density the others share
    r = fit_pieces(pts)
    assert [p.function.text() for p in r.pieces] == ["4/3", "1/(3ρ)", "1", "1/(2ρ)"]
    assert [pts[i] for i in r.exceptions] == [(F(1, 6), F(1))]


def test_data_fitting_no_small_set_of_pieces_gives_no_piece() -> None:
    # values 1/p for the primes: no four of them on one Möbius function of the densities
    primes = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37]
    pts = [(F(k, 13), F(1, p)) for k, p in enumerate(primes, 1)]
    r = fit_pieces(pts)
    assert r.pieces == () and len(r.exceptions) == len(pts)


def test_min_support_three_would_force_every_three_points() -> None:
    primes = [2, 3, 5, 7, 11, 13]
    pts = [(F(k, 7), F(1, p)) for k, p in enumerate(primes, 1)]
    assert len(fit_pieces(pts, min_support=3).pieces) == 2  # why the default asks for a fourth point
    assert fit_pieces(pts).pieces == ()


# --- the twin: every partition of the groups, every candidate function --------------------------------


def brute_force_cost(points: list[Point], min_support: int = 4, window: int = 6) -> tuple[int, int]:
    """Fewest (pieces + exceptions, pieces) over every partition of the densities into consecutive runs, each
    run all exceptions or one piece with any function through three points of distinct densities within
    ``window`` consecutive densities, at least ``min_support`` densities of the run on it and no more points
    of the run off it than on it beyond three."""
    xs = sorted({x for x, _ in points})
    funcs = set()
    for trio in combinations(range(len(xs)), 3):
        if trio[2] - trio[0] >= window:
            continue
        for choice in product(*[[p for p in points if p[0] == xs[k]] for k in trio]):
            f = Mobius.through(list(choice))
            if f is not None:
                funcs.add(f)
    best = (10**9, 0)
    for mask in range(2 ** max(len(xs) - 1, 0)):
        cuts = [0] + [k + 1 for k in range(len(xs) - 1) if mask >> k & 1] + [len(xs)]
        total, pieces = 0, 0
        for lo, hi in pairwise(cuts):
            run = [p for p in points if xs[lo] <= p[0] <= xs[hi - 1]]
            option = (len(run), 0)
            for f in funcs:
                on = [p for p in run if f.passes(*p)]
                if len({x for x, _ in on}) >= min_support and len(run) - len(on) <= len(on) - 3:
                    option = min(option, (1 + len(run) - len(on), 1))
            total, pieces = total + option[0], pieces + option[1]
        best = min(best, (total, pieces))
    return best


FUNCS = [Mobius.constant(F(1)), Mobius.of(F(1), F(0), F(0), F(2)), Mobius.of(F(1), F(-1), F(0), F(1)),
         Mobius.of(F(1), F(1), F(2), F(-1))]


@st.composite
def piecewise_data(draw: st.DrawFn, most: int = 7) -> list[Point]:
    """Up to ``most`` densities of k/12, each with a value from one of a few functions or an arbitrary one, a few
    densities repeated (other rings)."""
    ks = sorted(draw(st.sets(st.integers(1, 11), min_size=1, max_size=most)))
    out: list[Point] = []
    for k in ks:
        x = F(k, 12)
        for _ in range(draw(st.integers(1, 2))):
            kind = draw(st.integers(0, len(FUNCS)))
            y = FUNCS[kind](x) if kind < len(FUNCS) else None
            out.append((x, y if y is not None else F(draw(st.integers(-3, 9)), draw(st.integers(1, 4)))))
    return out


def check_against_brute_force(points: list[Point]) -> None:
    r = fit_pieces(points)
    assert r.cost == brute_force_cost(points)
    covered = sorted([*r.exceptions, *(i for p in r.pieces for i in p.points)])
    assert covered == list(range(len(points)))  # every point is on a piece or listed as an exception
    for piece in r.pieces:
        assert all(piece.function.passes(*points[i]) for i in piece.points)
        assert len({points[i][0] for i in piece.points}) >= 4


@given(piecewise_data())
@settings(max_examples=25, deadline=None)
def test_dynamic_programming_equals_brute_force(points: list[Point]) -> None:
    check_against_brute_force(points)


@pytest.mark.slow
@given(piecewise_data(most=9))
@settings(max_examples=100, deadline=None)
def test_dynamic_programming_equals_brute_force_on_more_points(points: list[Point]) -> None:
    check_against_brute_force(points)


@given(piecewise_data(), st.permutations(range(16)))
@settings(max_examples=20, deadline=None)
def test_the_order_of_the_points_does_not_matter(points: list[Point], perm: list[int]) -> None:
    order = [i for i in perm if i < len(points)]
    shuffled = [points[i] for i in order]
    a, b = fit_pieces(points), fit_pieces(shuffled)
    assert [p.function for p in a.pieces] == [p.function for p in b.pieces]
    assert sorted(points[i] for i in a.exceptions) == sorted(shuffled[i] for i in b.exceptions)
