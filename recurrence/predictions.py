"""What a known result predicts for a ring and a car count, apart from every engine.

The engines report what they measured; this module answers the separate
question "which exact ``⟨V⟩`` does a known result predict here?"
(docs/model.md, "Predictions"):

- **Theorem 1** of the paper, for the paper's rule (``"tollbooth"``) on a ring
  with uniform booths and one wait for every booth;
- the **Fukui–Ishibashi** result ``⟨V⟩ = min(V_max, (1 − ρ)/ρ)``, for the ``fi``
  rule on a ring without booths;
- nothing otherwise (:func:`predict` returns ``None`` and :func:`no_prediction`
  says why).

Examples
--------
>>> from recurrence.model import Ring
>>> predict(Ring.uniform(12, 2, vmax=3, t_wait=2), 6)
Prediction(source='Theorem 1', mean_speed=Fraction(2, 3), piece='c4')
>>> predict(Ring(10, (), vmax=2, t_wait=0, rule="fi"), 4)
Prediction(source='Fukui–Ishibashi', mean_speed=Fraction(3, 2), piece=None)
>>> predict(Ring.uniform(12, 2, vmax=3, t_wait=2, rule="fi"), 6) is None
True
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

from recurrence.model import Ring, check_ring
from recurrence.theorem import mean_speed, regime
from recurrence.validate import check_int

__all__ = ["Prediction", "describe", "fi_mean_speed", "formula_speed", "no_prediction", "predict", "predicted_speed",
           "prediction_dict"]

THEOREM = "Theorem 1"
FUKUI_ISHIBASHI = "Fukui–Ishibashi"


@dataclass(frozen=True)
class Prediction:
    """A known result's exact ``⟨V⟩`` for one ring and car count.

    Attributes
    ----------
    source : str
        ``"Theorem 1"`` or ``"Fukui–Ishibashi"``.
    mean_speed : Fraction
        The predicted ``⟨V⟩`` of every attractor.
    piece : str or None
        Theorem 1's piece (e.g. ``"c2"``); ``None`` for the Fukui–Ishibashi result.
    """

    source: str
    mean_speed: Fraction
    piece: str | None = None


def fi_mean_speed(density: Fraction, vmax: int) -> Fraction:
    """The Fukui–Ishibashi ``⟨V⟩ = min(V_max, (1 − ρ)/ρ)`` of a ring without booths, ``0 < ρ <= 1``.

    >>> fi_mean_speed(Fraction(1, 4), 2), fi_mean_speed(Fraction(2, 3), 4), fi_mean_speed(Fraction(1), 1)
    (Fraction(2, 1), Fraction(1, 2), Fraction(0, 1))
    """
    return min(Fraction(vmax), (1 - density) / density)


def _theorem_parameters(ring: Ring) -> bool:
    """Whether Theorem 1's parameters are those of ``ring``: the paper's rule, booths, equal waits."""
    return ring.rule == "tollbooth" and bool(ring.booths) and ring.equal_waits


def no_prediction(ring: Ring, cars: int) -> str | None:
    """Why no known result predicts ``⟨V⟩`` here, in words; ``None`` when one does.

    >>> no_prediction(Ring(12, (0, 5), 3, 2), 4)
    'Theorem 1 needs uniform booths'
    >>> no_prediction(Ring(12, (0, 6), 3, 2, rule="fi"), 4)
    "no known result for rule 'fi' with booths"
    """
    check_int("cars", cars, minimum=0, maximum=check_ring(ring).sites)
    if cars == 0:
        return "no car"
    if ring.rule == "fi":
        return None if not ring.booths else "no known result for rule 'fi' with booths"
    if ring.rule != "tollbooth":
        return f"no known result for rule {ring.rule!r}"
    if not ring.booths:
        return "Theorem 1 needs booths"
    if not ring.is_uniform:
        return "Theorem 1 needs uniform booths"
    if not ring.equal_waits:
        return "Theorem 1 needs one t_wait for every booth"
    return None


def predict(ring: Ring, cars: int) -> Prediction | None:
    """The known result's prediction for ``cars`` cars on ``ring``; ``None`` where none is known.

    >>> predict(Ring(12, (0, 6), 3, (1, 2)), 6) is None
    True
    """
    if no_prediction(ring, cars) is not None:
        return None
    rho = Fraction(cars, ring.sites)
    if ring.rule == "fi":
        return Prediction(FUKUI_ISHIBASHI, fi_mean_speed(rho, ring.vmax))

    d = ring.booth_density
    return Prediction(THEOREM, mean_speed(rho, ring.vmax, ring.t_wait, d), regime(rho, ring.vmax, ring.t_wait, d).name)


def predicted_speed(ring: Ring, cars: int) -> Fraction | None:
    """The predicted ``⟨V⟩`` alone (``None`` where none is known).

    >>> predicted_speed(Ring.uniform(10, 1, vmax=2, t_wait=0), 5)
    Fraction(1, 1)
    """
    p = predict(ring, cars)
    return None if p is None else p.mean_speed


def formula_speed(ring: Ring, cars: int) -> Fraction | None:
    """Theorem 1's formula at the ring's parameters, wherever its booths stand: the curve a diagram draws.

    For the paper's rule with one wait for every booth this is Theorem 1 at
    ``d_booth = K/N`` (when that is ``1/L``), also for booths that are not evenly
    spaced, which is what the paper's remark about booth arrangements compares
    against; ``None`` otherwise (another rule, per-booth waits, no booth).

    >>> formula_speed(Ring(20, (0, 3), 3, 0), 4)
    Fraction(5, 2)
    >>> formula_speed(Ring(15, (0, 4), 3, 0), 4) is None
    True
    """
    check_int("cars", cars, minimum=0, maximum=check_ring(ring).sites)
    if cars == 0:
        return None
    if not _theorem_parameters(ring) or ring.booth_density.numerator != 1:
        return None

    return mean_speed(Fraction(cars, ring.sites), ring.vmax, ring.t_wait, ring.booth_density)


def describe(ring: Ring, cars: int) -> str:
    """One line for a report: the prediction and its source, or why there is none.

    >>> describe(Ring.uniform(12, 2, vmax=3, t_wait=2), 6)
    'Theorem 1: 2/3 (piece c4)'
    >>> describe(Ring(10, (), vmax=2, t_wait=0, rule="fi"), 4)
    'Fukui–Ishibashi: 3/2'
    >>> describe(Ring(12, (0, 5), 3, 2), 4)
    'prediction: none (Theorem 1 needs uniform booths)'
    """
    p = predict(ring, cars)
    if p is None:
        return f"prediction: none ({no_prediction(ring, cars)})"
    return f"{p.source}: {p.mean_speed}" + (f" (piece {p.piece})" if p.piece else "")


def prediction_dict(ring: Ring, cars: int) -> dict[str, str | None]:
    """``{"source", "mean_speed", "piece"}`` of the prediction (``"p/q"`` strings), or with ``"none"`` why not.

    >>> prediction_dict(Ring(10, (), vmax=2, t_wait=0, rule="fi"), 4)
    {'source': 'Fukui–Ishibashi', 'mean_speed': '3/2', 'piece': None}
    >>> prediction_dict(Ring(10, (), vmax=2, t_wait=0), 4)
    {'source': None, 'mean_speed': None, 'piece': None, 'none': 'Theorem 1 needs booths'}
    """
    p = predict(ring, cars)
    if p is None:
        return {"source": None, "mean_speed": None, "piece": None, "none": no_prediction(ring, cars)}
    return {"source": p.source, "mean_speed": str(p.mean_speed), "piece": p.piece}
