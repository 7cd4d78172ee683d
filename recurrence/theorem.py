"""Theorem 1 of Chau, Xu and Liu: the average speed ``⟨V⟩(ρ)`` as an exact piecewise formula.

With ``L = 1/d_booth``, ``C = ⌈L/V_max⌉`` and ``t = t_wait`` (docs/model.md, "Theorem 1, as evaluated"):

- case (a), ``t = 0``;
- case (b), ``t > 0`` and ``L ≡ 1 (mod V_max)``;
- case (c), ``t > 0`` otherwise.

:func:`mean_speed` evaluates the formula exactly as a ``Fraction``;
:func:`regime` says which piece a density falls in; :func:`symbolic_mean_speed`
gives the same formula as a sympy ``Piecewise`` in general parameters, and
:func:`check_continuity` verifies the paper's remark that ``⟨V⟩`` is continuous
at every transition except ``ρ = 1``.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from fractions import Fraction
from functools import cache
from typing import TYPE_CHECKING, Any, Literal

from recurrence.errors import ModelError
from recurrence.model import Ring, check_ring
from recurrence.validate import check_fraction, check_int

if TYPE_CHECKING:
    import sympy

__all__ = [
    "ContinuityCheck",
    "Regime",
    "check_continuity",
    "critical_densities",
    "mean_speed",
    "regime",
    "regimes",
    "ring_theorem_speed",
    "symbolic_mean_speed",
    "theorem_case",
    "transition_limits",
]

Case = Literal["a", "b", "c"]


@dataclass(frozen=True)
class Regime:
    """One piece of Theorem 1: ``lower < ρ <= upper`` (or ``ρ = 1`` for the jam).

    Attributes
    ----------
    name : str
        ``case`` followed by the piece's index, e.g. ``"c2"``.
    lower, upper : Fraction
        The piece's bounds; ``lower`` is excluded, ``upper`` included unless
        ``upper_open`` (the piece just below ``ρ = 1``).
    formula : str
        The piece's expression, as in the paper.
    """

    case: Case
    index: int
    lower: Fraction
    upper: Fraction
    upper_open: bool
    formula: str

    @property
    def name(self) -> str:
        return f"{self.case}{self.index}"

    def contains(self, density: Fraction) -> bool:
        """Whether ``density`` lies in this piece."""
        if self.lower == self.upper == 1:
            return density == 1
        above = density > self.lower
        return above and (density < self.upper if self.upper_open else density <= self.upper)


def _parameters(vmax: int, t_wait: int, booth_density: Fraction) -> tuple[int, int, Fraction, int]:
    if isinstance(vmax, bool) or not isinstance(vmax, int) or vmax < 1:
        raise ModelError(f"vmax must be an integer of at least 1, got {vmax!r}")
    if isinstance(t_wait, bool) or not isinstance(t_wait, int) or t_wait < 0:
        raise ModelError(f"t_wait must be a non-negative integer, got {t_wait!r}")
    d = check_fraction("booth density", booth_density)
    if not 0 < d <= 1:
        raise ModelError(f"booth density must be in (0, 1], got {d}")
    if d.numerator != 1:
        raise ModelError(f"booth density must be 1/L for an integer spacing L, got {d}")
    spacing = d.denominator
    return vmax, t_wait, d, -(-spacing // vmax)


def theorem_case(vmax: int, t_wait: int, booth_density: Fraction) -> Case:
    """Which case of Theorem 1 the parameters fall in.

    Examples
    --------
    >>> from fractions import Fraction as F
    >>> [theorem_case(v, t, F(1, 10)) for v, t in [(3, 0), (3, 2), (4, 2)]]
    ['a', 'b', 'c']
    """
    _parameters(vmax, t_wait, booth_density)
    if t_wait == 0:
        return "a"
    spacing = Fraction(booth_density).denominator
    return "b" if spacing % vmax == 1 % vmax else "c"


def critical_densities(vmax: int, t_wait: int, booth_density: Fraction) -> dict[str, Fraction]:
    """The paper's named critical densities of the case the parameters fall in.

    Returns ``{"rho_a": …}`` in case (a), ``{"rho_b": …}`` in case (b) and
    ``{"rho_c1": …, "rho_c2": …, "rho_c3": …}`` in case (c).

    Examples
    --------
    >>> from fractions import Fraction as F
    >>> critical_densities(4, 2, F(1, 10))
    {'rho_c1': Fraction(1, 8), 'rho_c2': Fraction(3, 20), 'rho_c3': Fraction(1, 5)}
    """
    _, t, d, c = _parameters(vmax, t_wait, booth_density)
    case = theorem_case(vmax, t_wait, booth_density)
    if case == "a":
        return {"rho_a": d * c / 2}
    if case == "b":
        return {"rho_b": d * (t + c) / (t + 1)}
    return {
        "rho_c1": d * (t + c) / (t + 2),
        "rho_c2": d * (t + 1 + c) / (t + 2),
        "rho_c3": d * (t + 1 + c) / (t + 1),
    }


def regimes(vmax: int, t_wait: int, booth_density: Fraction) -> tuple[Regime, ...]:
    """The pieces of the formula, in order of density, the jam ``ρ = 1`` last.

    Examples
    --------
    >>> from fractions import Fraction as F
    >>> [(r.name, str(r.upper)) for r in regimes(3, 0, F(1, 10))]
    [('a1', '1/5'), ('a2', '1/2'), ('a3', '1'), ('a4', '1')]
    """
    crit = list(critical_densities(vmax, t_wait, booth_density).values())
    case = theorem_case(vmax, t_wait, booth_density)
    formulas = {
        "a": ["1/(d C)", "1/(2 ρ)", "1"],
        "b": ["1/(d (t + C))", "1/(ρ (t + 1))"],
        "c": ["1/(d (t + C))", "1/(ρ (t + 2))", "1/(d (t + 1 + C))", "1/(ρ (t + 1))"],
    }[case]
    bounds = [Fraction(0), *crit, *([Fraction(1, 2)] if case == "a" else []), Fraction(1)]
    pieces = [
        Regime(case, i + 1, bounds[i], bounds[i + 1], i == len(formulas) - 1, f)
        for i, f in enumerate(formulas)
    ]
    return (*pieces, Regime(case, len(formulas) + 1, Fraction(1), Fraction(1), False, "0"))


def regime(density: Fraction, vmax: int, t_wait: int, booth_density: Fraction) -> Regime:
    """The piece of Theorem 1 that ``density`` falls in.

    Raises
    ------
    ModelError
        If ``density`` is not in ``(0, 1]``.

    Examples
    --------
    >>> from fractions import Fraction as F
    >>> regime(F(3, 10), 3, 2, F(1, 10)).name
    'b2'
    """
    rho = _density(density)
    pieces = regimes(vmax, t_wait, booth_density)
    if rho == 1:  # "0 at ρ = 1" in every case, even where a critical density is 1 (L = 1)
        return pieces[-1]
    for r in pieces:
        if r.contains(rho):
            return r
    raise AssertionError(f"no regime contains {rho}")  # pragma: no cover - pieces cover (0, 1]


def _density(density: Fraction) -> Fraction:
    rho = check_fraction("density", density)
    if not 0 < rho <= 1:
        raise ModelError(f"density must be in (0, 1], got {rho}")
    return rho


def mean_speed(density: Fraction, vmax: int, t_wait: int, booth_density: Fraction) -> Fraction:
    """Theorem 1's ``⟨V⟩`` at density ``ρ``, exactly (Eqs. (2a)–(2c) of the paper).

    Examples
    --------
    >>> from fractions import Fraction as F
    >>> mean_speed(F(1, 2), 2, 0, F(1, 10))
    Fraction(1, 1)
    >>> mean_speed(F(1, 2), 3, 2, F(1, 6))
    Fraction(2, 3)
    >>> mean_speed(F(1, 8), 4, 2, F(1, 10)), mean_speed(F(1, 6), 4, 2, F(1, 10))
    (Fraction(2, 1), Fraction(5, 3))
    """
    rho = _density(density)
    _, t, d, c = _parameters(vmax, t_wait, booth_density)
    piece = regime(rho, vmax, t_wait, booth_density)
    values = {
        "a": [1 / (d * c), 1 / (2 * rho), Fraction(1), Fraction(0)],
        "b": [1 / (d * (t + c)), 1 / (rho * (t + 1)), Fraction(0)],
        "c": [1 / (d * (t + c)), 1 / (rho * (t + 2)), 1 / (d * (t + 1 + c)),
              1 / (rho * (t + 1)), Fraction(0)],
    }[piece.case]
    return values[piece.index - 1]


def ring_theorem_speed(ring: Ring, cars: int) -> Fraction | None:
    """Theorem 1 for a uniform ring with ``cars`` cars; ``None`` if it does not apply.

    The formula applies to the paper's rule on uniform booth placements with at
    least one booth, one wait for every booth and at least one car
    (:func:`recurrence.predictions.predict` says which known result applies to any ring).

    >>> ring_theorem_speed(Ring.uniform(12, 2, vmax=3, t_wait=2), 6)
    Fraction(2, 3)
    >>> ring_theorem_speed(Ring(12, (0, 5), vmax=3, t_wait=2), 4) is None
    True
    """
    check_int("cars", cars, minimum=0, maximum=check_ring(ring).sites)
    if not ring.is_uniform or cars == 0 or ring.rule != "tollbooth" or not ring.equal_waits:
        return None
    return mean_speed(Fraction(cars, ring.sites), ring.vmax, ring.t_wait, ring.booth_density)


# --- the symbolic formula --------------------------------------------------------------------

_SYMBOLS = ("RHO", "D", "C", "T")
"""Symbols of :func:`symbolic_mean_speed` (module attributes, made on first use so that importing this
module does not load sympy): density, booth density, ``⌈1/(d V_max)⌉``, ``t_wait``."""


@cache
def _symbols() -> tuple[Any, Any, Any, Any]:
    import sympy

    rho, d, c, t = sympy.symbols("rho d C t", positive=True)
    return rho, d, c, t


def __getattr__(name: str) -> Any:
    if name in _SYMBOLS:
        return _symbols()[_SYMBOLS.index(name)]
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


_TRANSITIONS: dict[str, tuple[str, ...]] = {
    "a": ("rho_a", "1/2", "1"), "b": ("rho_b", "1"), "c": ("rho_c1", "rho_c2", "rho_c3", "1"),
}
"""The name of each piece's upper end, in order; the last piece below the jam ends at ``1``."""


def _symbolic_pieces(case: Case) -> list[tuple[sympy.Expr, sympy.Expr]]:
    """``(expression, upper bound)`` of each piece below ``ρ = 1``, in order."""
    import sympy

    RHO, D, C, T = _symbols()
    if case == "a":
        return [(1 / (D * C), D * C / 2), (1 / (2 * RHO), sympy.Rational(1, 2)),
                (sympy.Integer(1), sympy.Integer(1))]
    if case == "b":
        return [(1 / (D * (T + C)), D * (T + C) / (T + 1)),
                (1 / (RHO * (T + 1)), sympy.Integer(1))]
    return [
        (1 / (D * (T + C)), D * (T + C) / (T + 2)),
        (1 / (RHO * (T + 2)), D * (T + 1 + C) / (T + 2)),
        (1 / (D * (T + 1 + C)), D * (T + 1 + C) / (T + 1)),
        (1 / (RHO * (T + 1)), sympy.Integer(1)),
    ]


def symbolic_mean_speed(case: Case) -> sympy.Piecewise:
    """Theorem 1 in one case as a sympy ``Piecewise`` in ``rho, d, C, t``.

    Examples
    --------
    >>> symbolic_mean_speed("b")
    Piecewise((1/(d*(C + t)), rho <= d*(C + t)/(t + 1)), (1/(rho*(t + 1)), rho < 1), (0, True))
    """
    import sympy

    RHO = _symbols()[0]
    if case not in ("a", "b", "c"):
        raise ModelError(f"unknown case {case!r} (use a, b or c)")
    pieces = _symbolic_pieces(case)
    args = [(e, RHO <= b) for e, b in pieces[:-1]]  # noqa: SIM300 - ρ first, as the paper writes
    return sympy.Piecewise(*args, (pieces[-1][0], RHO < 1), (0, True))


@dataclass(frozen=True)
class ContinuityCheck:
    """The formula at one transition ``ρ*``: value and slope on either side.

    ``jump`` is ``right - left`` of the value and ``kink`` of the derivative,
    both simplified symbolically.  The paper calls a transition second order when
    ``jump == 0`` and first order otherwise.
    """

    case: Case
    point: str
    at: sympy.Expr
    jump: sympy.Expr
    kink: sympy.Expr

    @property
    def continuous(self) -> bool:
        return bool(self.jump == 0)


def check_continuity() -> tuple[ContinuityCheck, ...]:
    """Check every transition of every case symbolically, in general parameters.

    Examples
    --------
    >>> [(c.case, c.point, c.continuous) for c in check_continuity() if c.point == "1"]
    [('a', '1', False), ('b', '1', False), ('c', '1', False)]
    >>> all(c.continuous for c in check_continuity() if c.point != "1")
    True
    """
    import sympy

    RHO = _symbols()[0]
    out: list[ContinuityCheck] = []
    for case in ("a", "b", "c"):
        pieces = [*_symbolic_pieces(case), (sympy.Integer(0), sympy.Integer(1))]
        for (left, at), (right, _), name in zip(pieces[:-1], pieces[1:], _TRANSITIONS[case], strict=True):
            jump = sympy.simplify(right.subs(RHO, at) - left.subs(RHO, at))
            kink = sympy.simplify((sympy.diff(right, RHO) - sympy.diff(left, RHO)).subs(RHO, at))
            out.append(ContinuityCheck(case, name, at, jump, kink))
    return tuple(out)


def transition_limits(
    vmax: int, t_wait: int, booth_density: Fraction
) -> list[tuple[str, Fraction, Fraction, Fraction]]:
    """Each transition ``(name, ρ*, left, right)``: the pieces on either side evaluated at ``ρ*``.

    The values come from the symbolic pieces with the parameters substituted,
    independently of :func:`mean_speed`; empty pieces (``ρ*`` equal to the next
    transition) are skipped.

    >>> from fractions import Fraction as F
    >>> [(name, str(at), str(left), str(right)) for name, at, left, right in transition_limits(3, 0, F(1, 10))]
    [('rho_a', '1/5', '5/2', '5/2'), ('1/2', '1/2', '1', '1'), ('1', '1', '1', '0')]
    """
    import sympy

    RHO, D, C, T = _symbols()
    _, t, d, c = _parameters(vmax, t_wait, booth_density)
    case = theorem_case(vmax, t_wait, booth_density)
    subs = {D: _rational(d), C: c, T: t}
    kept: list[tuple[str, Fraction, sympy.Expr]] = []  # (name of its upper end, upper end, expression)
    for (expr, upper), name in zip(_symbolic_pieces(case), _TRANSITIONS[case], strict=True):
        end = min(_fraction(sympy.sympify(upper).subs(subs)), Fraction(1))
        if not kept or end > kept[-1][1]:
            kept.append((name if end < 1 else "1", end, expr.subs(subs)))
    kept.append(("", Fraction(1), sympy.Integer(0)))  # the jam
    return [
        (name, end, _fraction(left.subs(RHO, _rational(end))), _fraction(right.subs(RHO, _rational(end))))
        for (name, end, left), (_, _, right) in itertools.pairwise(kept)
    ]


def _rational(x: Fraction) -> sympy.Rational:
    import sympy

    return sympy.Rational(x.numerator, x.denominator)


def _fraction(x: sympy.Expr) -> Fraction:
    import sympy

    r = sympy.Rational(x)
    return Fraction(int(r.p), int(r.q))
