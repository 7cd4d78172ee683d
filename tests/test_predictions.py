"""Tests of recurrence.predictions: which known result predicts <V>, apart from what the engines measure."""

from __future__ import annotations

from fractions import Fraction

import pytest

from recurrence.exploration import analyze_state_space
from recurrence.model import Ring
from recurrence.predictions import (
    Prediction,
    describe,
    fi_mean_speed,
    formula_speed,
    no_prediction,
    predict,
    prediction_dict,
)


def test_theorem_1_on_the_worked_example() -> None:
    """docs/model.md's second worked example: N = 12, booths 0 and 6, V_max = 3, t_wait = 2, six cars,
    a cycle of period 3 with <V> = (1 + 5 + 6)/(6 * 3) = 2/3."""
    assert predict(Ring.uniform(12, 2, 3, 2), 6) == Prediction("Theorem 1", Fraction(2, 3), "c4")


@pytest.mark.parametrize(("density", "vmax", "want"), [
    (Fraction(1, 10), 3, Fraction(3)),      # free flow: min(3, 9)
    (Fraction(1, 2), 3, Fraction(1)),       # (1 - 1/2)/(1/2)
    (Fraction(3, 4), 2, Fraction(1, 3)),    # jammed: (1/4)/(3/4)
    (Fraction(1), 4, Fraction(0)),
])
def test_fukui_ishibashi_formula(density: Fraction, vmax: int, want: Fraction) -> None:
    assert fi_mean_speed(density, vmax) == want


@pytest.mark.parametrize(("ring", "cars", "why"), [
    (Ring(12, (0, 5), 3, 2), 4, "Theorem 1 needs uniform booths"),
    (Ring(12, (), 3, 2), 4, "Theorem 1 needs booths"),
    (Ring(12, (0, 6), 3, (1, 2)), 4, "Theorem 1 needs one t_wait for every booth"),
    (Ring(12, (0, 6), 3, 2, rule="fi"), 4, "no known result for rule 'fi' with booths"),
    (Ring(12, (0, 6), 3, 2), 0, "no car"),
])
def test_no_prediction_says_why(ring: Ring, cars: int, why: str) -> None:
    assert predict(ring, cars) is None and no_prediction(ring, cars) == why
    assert describe(ring, cars) == f"prediction: none ({why})"
    assert prediction_dict(ring, cars)["none"] == why


def test_fi_prediction_is_what_the_state_space_measures() -> None:
    ring = Ring(9, (), 2, 0, rule="fi")
    for cars in range(1, 10):
        p = predict(ring, cars)
        assert p is not None and p.source == "Fukui–Ishibashi" and p.piece is None
        assert {a.mean_speed for a in analyze_state_space(ring, cars).attractors} == {p.mean_speed}


def test_formula_speed_is_theorem_1_at_the_booth_density_for_the_paper_rule_only() -> None:
    # d = 1/10, V_max = 3, t_wait = 0: C = 4, rho_a = 1/5, so rho = 1/5 is in a1 with <V> = 1/(dC) = 5/2
    assert formula_speed(Ring(20, (0, 3), 3, 0), 4) == Fraction(5, 2)
    assert formula_speed(Ring(20, (0, 3), 3, 0, rule="fi"), 4) is None
    assert formula_speed(Ring(20, (0, 3), 3, (0, 1)), 4) is None
    assert formula_speed(Ring(20, (), 3, 0), 4) is None
