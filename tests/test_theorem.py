"""Tests of recurrence.theorem: Theorem 1 against exact orbits, and its continuity."""

from __future__ import annotations

import itertools
import random
from fractions import Fraction

import pytest
import sympy

from recurrence.errors import ModelError
from recurrence.model import Ring, State
from recurrence.orbits import analyze_orbit
from recurrence.theorem import (
    RHO,
    C,
    D,
    T,
    check_continuity,
    critical_densities,
    mean_speed,
    regime,
    regimes,
    ring_theorem_speed,
    symbolic_mean_speed,
    theorem_case,
)

F = Fraction


def _small_rings() -> dict[str, list[tuple[Ring, int]]]:
    """Uniform rings with N <= 12, grouped by the Theorem 1 regime of each car count."""
    groups: dict[str, list[tuple[Ring, int]]] = {}
    for sites in range(1, 13):
        for count in (k for k in range(1, sites + 1) if sites % k == 0):
            for vmax in range(1, 5):
                for t_wait in range(4):
                    ring = Ring.uniform(sites, count, vmax, t_wait)
                    for n in range(1, sites + 1):
                        name = regime(F(n, sites), vmax, t_wait, ring.booth_density).name
                        groups.setdefault(name, []).append((ring, n))
    return groups


GROUPS = _small_rings()


def test_every_regime_is_covered() -> None:
    assert sorted(GROUPS) == ["a1", "a2", "a3", "a4", "b1", "b2", "b3",
                              "c1", "c2", "c3", "c4", "c5"]


@pytest.mark.parametrize("name", sorted(GROUPS))
def test_formula_equals_orbit_speed(name: str) -> None:
    """Random rings of each regime, random states: the orbit's exact ⟨V⟩ is the formula's.

    Holds on every ring sampled here; the exhaustive check over whole state spaces
    is the ``theorem1`` claim of ``recurrence verify``.
    """
    rng = random.Random(name)
    for ring, n in rng.sample(GROUPS[name], min(25, len(GROUPS[name]))):
        for _ in range(4):
            cars = sorted(rng.sample(range(ring.sites), n))
            waits = {x: rng.randint(0, ring.t_wait) for x in cars if x in ring.booth_set}
            orbit = analyze_orbit(ring, State.from_cars(ring.sites, cars, waits))
            assert orbit.mean_speed == ring_theorem_speed(ring, n), (ring, cars, waits)


@pytest.mark.parametrize(
    ("vmax", "t_wait", "d", "case"),
    [(3, 0, F(1, 10), "a"), (3, 2, F(1, 10), "b"), (4, 2, F(1, 10), "c"),
     (1, 5, F(1, 7), "b"), (2, 1, F(1, 1), "b"), (2, 1, F(1, 2), "c")],
)
def test_case(vmax: int, t_wait: int, d: Fraction, case: str) -> None:
    assert theorem_case(vmax, t_wait, d) == case


def test_figure_one_parameters() -> None:
    """The paper's Fig. 1 parameters, evaluated by hand from Eqs. (2a)–(2c)."""
    d = F(1, 10)
    assert critical_densities(3, 0, d) == {"rho_a": F(1, 5)}  # C = 4
    assert critical_densities(3, 2, d) == {"rho_b": F(2, 10)}  # (2 + 4)/(10·3)
    assert critical_densities(4, 2, d) == {"rho_c1": F(1, 8), "rho_c2": F(3, 20), "rho_c3": F(1, 5)}
    assert [mean_speed(r, 3, 0, d) for r in (F(1, 10), F(3, 10), F(7, 10), F(1))] == \
        [F(5, 2), F(5, 3), F(1), F(0)]
    assert [mean_speed(r, 3, 2, d) for r in (F(1, 10), F(3, 10))] == [F(5, 3), F(10, 9)]
    assert [mean_speed(r, 4, 2, d) for r in (F(1, 10), F(7, 50), F(1, 6), F(1, 4))] == \
        [F(2), F(25, 14), F(5, 3), F(4, 3)]


def test_jam_is_zero_even_when_a_critical_density_is_one() -> None:
    assert critical_densities(2, 1, F(1)) == {"rho_b": F(1)}
    assert mean_speed(F(1), 2, 1, F(1)) == 0
    assert regime(F(1), 2, 1, F(1)).name == "b3"


def test_regimes_tile_the_unit_interval() -> None:
    for vmax, t_wait, d in [(3, 0, F(1, 10)), (3, 2, F(1, 10)), (4, 2, F(1, 10)), (2, 3, F(1, 5))]:
        pieces = regimes(vmax, t_wait, d)
        assert pieces[0].lower == 0 and pieces[-1].lower == pieces[-1].upper == 1
        for a, b in itertools.pairwise(pieces[:-1]):
            assert a.upper == b.lower


@pytest.mark.parametrize("case", ["a", "b", "c"])
def test_symbolic_agrees_with_exact(case: str) -> None:
    vmax, t_wait, d = {"a": (3, 0, F(1, 10)), "b": (3, 2, F(1, 10)), "c": (4, 2, F(1, 10))}[case]
    ceil = -(-d.denominator // vmax)
    expr = symbolic_mean_speed(case).subs({D: sympy.Rational(d.numerator, d.denominator),
                                           C: ceil, T: t_wait})
    for k in range(1, 101):
        rho = F(k, 100)
        value = expr.subs(RHO, sympy.Rational(k, 100))
        assert sympy.Rational(value) == sympy.Rational(*_pair(mean_speed(rho, vmax, t_wait, d)))


def _pair(x: Fraction) -> tuple[int, int]:
    return x.numerator, x.denominator


def test_continuity_second_order_except_at_one() -> None:
    checks = check_continuity()
    assert len(checks) == 3 + 2 + 4
    for c in checks:
        if c.point == "1":
            assert not c.continuous  # first order at the jam
        else:
            assert c.jump == 0 and c.kink != 0  # continuous with a kink: second order


@pytest.mark.parametrize(
    ("args", "message"),
    [((F(1, 2), 0, 1, F(1, 10)), "vmax must be an integer of at least 1"),
     ((F(1, 2), 2, -1, F(1, 10)), "t_wait must be a non-negative integer"),
     ((F(1, 2), 2, 1, F(3, 10)), "booth density must be 1/L"),
     ((F(1, 2), 2, 1, F(0)), "booth density must be in (0, 1]"),
     ((F(0), 2, 1, F(1, 10)), "density must be in (0, 1]"),
     ((F(3, 2), 2, 1, F(1, 10)), "density must be in (0, 1]")],
)
def test_bad_parameters(args: tuple[Fraction, int, int, Fraction], message: str) -> None:
    with pytest.raises(ModelError, match=message.replace("(", r"\(").replace("]", r"\]")):
        mean_speed(*args)
