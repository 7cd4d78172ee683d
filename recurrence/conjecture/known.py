"""The known formula of a family, piece by piece, and the comparison of a conjecture with it.

For the paper's rule on uniform booths with one wait the known formula is
Theorem 1 (:mod:`recurrence.theorem`); for rule ``fi`` without booths the
Fukui–Ishibashi result (:func:`recurrence.predictions.fi_mean_speed`); for
anything else there is none (:func:`recurrence.predictions.no_prediction` says
why).  Each known piece's function is read off the known formula at three
densities inside the piece, and checked at a fourth.

Examples
--------
>>> from recurrence.conjecture.data import Family
>>> source, pieces = known_pieces(Family(spacing=0, vmax=2, rule="fi"))
>>> source, [(str(lo), str(hi), f.text()) for lo, hi, f in pieces]
('Fukui–Ishibashi', [('0', '1/3', '2'), ('1/3', '1', '(1 - ρ)/ρ')])
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from fractions import Fraction

from recurrence import predictions
from recurrence.conjecture.data import Family
from recurrence.conjecture.fit import Mobius

__all__ = ["Comparison", "KnownPiece", "compare", "known_pieces", "no_known_formula"]

KnownPiece = tuple[Fraction, Fraction, Mobius]
"""``(lower, upper, function)``: the function on ``lower < ρ <= upper`` (the jam: ``lower = upper = 1``)."""


def no_known_formula(family: Family) -> str | None:
    """Why no known formula covers the family; ``None`` when one does.

    >>> no_known_formula(Family(spacing=3, vmax=2, waits=(1,), rule="fi"))
    "no known result for rule 'fi' with booths"
    """
    return predictions.no_prediction(family.ring(family.unit), 1)


def _read_off(formula: Callable[[Fraction], Fraction], lower: Fraction, upper: Fraction) -> Mobius:
    """The Möbius function through the formula at three densities inside ``(lower, upper)``, checked at a fourth."""
    xs = [lower + (upper - lower) * k / 5 for k in (1, 2, 3, 4)]
    f = Mobius.through([(x, formula(x)) for x in xs[:3]])
    assert f is not None and f.passes(xs[3], formula(xs[3])), "a known piece is fractional-linear"
    return f


def known_pieces(family: Family) -> tuple[str, tuple[KnownPiece, ...]] | None:
    """The known formula's source and pieces in order of density (``None`` where none is known)."""
    if no_known_formula(family) is not None:
        return None
    if family.rule == "fi":
        v = family.vmax
        knee = Fraction(1, v + 1)
        return predictions.FUKUI_ISHIBASHI, tuple(
            (lo, hi, _read_off(lambda x: predictions.fi_mean_speed(x, v), lo, hi))
            for lo, hi in ((Fraction(0), knee), (knee, Fraction(1))))
    from recurrence.theorem import mean_speed, regimes

    d, t = Fraction(1, family.spacing), family.waits[0]
    pieces = []
    for r in regimes(family.vmax, t, d):
        if r.formula == "0":  # the jam, a piece of its own
            pieces.append((r.lower, r.upper, Mobius.constant(mean_speed(Fraction(1), family.vmax, t, d))))
            continue
        if r.lower >= r.upper:  # a piece empty for these parameters
            continue
        pieces.append((r.lower, r.upper, _read_off(lambda x: mean_speed(x, family.vmax, t, d), r.lower, r.upper)))
    return predictions.THEOREM, tuple(pieces)


@dataclass(frozen=True)
class Comparison:
    """A conjecture against the known formula: ``verdict`` is ``"recovered exactly"``, ``"differs"`` or
    ``"no known formula"``; ``differences`` say where, ``reason`` why there is no known formula."""

    source: str | None
    verdict: str
    differences: tuple[str, ...] = ()
    reason: str | None = None

    def to_dict(self) -> dict[str, object]:
        return {"source": self.source, "verdict": self.verdict, "differences": list(self.differences),
                "reason": self.reason}


def compare(
    family: Family,
    pieces: Sequence[tuple[Fraction, Fraction, bool, bool, Mobius]],
    densities: Sequence[Fraction],
    exceptions: int,
) -> Comparison:
    """Compare claimed pieces ``(lower, upper, lower closed, upper closed, function)`` with the known formula.

    Known pieces holding none of the data's ``densities`` cannot be recovered and are left out (said so).

    >>> one, jam = Mobius.constant(Fraction(1)), Mobius.constant(Fraction(0))
    >>> c = compare(Family(spacing=3, vmax=2, waits=(1,)), [(Fraction(0), Fraction(1), False, False, one),
    ...             (Fraction(1), Fraction(1), True, True, jam)], [Fraction(k, 6) for k in range(1, 7)], 0)
    >>> c.verdict, c.differences
    ('differs', ('the known piece 1/(2ρ) on (1/2, 1] was not found',))
    """
    known = known_pieces(family)
    if known is None:
        return Comparison(None, "no known formula", reason=no_known_formula(family))
    source, all_pieces = known
    seen = [p for p in all_pieces if any(_inside(p, x) for x in densities)]
    diffs = [f"{_name(p)} holds no density of the data" for p in all_pieces if p not in seen]
    match = [next((j for j, q in enumerate(seen) if q[2] == mine[4] and _overlap(mine, q)), None)
             for mine in pieces]
    for k, (mine, j) in enumerate(zip(pieces, match, strict=True), 1):
        if j is None:
            diffs.append(f"piece {k}, {mine[4].text()}, is no known piece")
    for j, q in enumerate(seen):
        if j not in match:
            diffs.append(f"{_name(q)} was not found")
    for k in range(len(pieces) - 1):
        j, nxt = match[k], match[k + 1]
        if j is None or nxt != j + 1:
            continue
        mine, after, known_at = pieces[k], pieces[k + 1], seen[j][1]
        if mine[1] != known_at or after[0] != known_at:
            found = str(mine[1]) if mine[1] == after[0] else f"between {mine[1]} and {after[0]}"
            diffs.append(f"breakpoint {k + 1}: {found} found, {known_at} known")
    if exceptions:
        diffs.append(f"{exceptions} exception{'s' if exceptions > 1 else ''} to the pieces")
    real = [d for d in diffs if "holds no density" not in d]
    return Comparison(source, "differs" if real else "recovered exactly", tuple(diffs))


def _overlap(mine: tuple[Fraction, Fraction, bool, bool, Mobius], known: KnownPiece) -> bool:
    lo, hi = known[0], known[1]
    if lo == hi or mine[0] == mine[1]:
        return lo == hi == mine[0] == mine[1]
    return mine[0] < hi and lo < mine[1]


def _inside(piece: KnownPiece, x: Fraction) -> bool:
    lo, hi, _ = piece
    return x == 1 if lo == hi else lo < x <= hi and not (x == 1 and hi == 1 and lo < 1 and _jam_apart(piece))


def _jam_apart(piece: KnownPiece) -> bool:
    """Theorem 1 writes the jam as a piece of its own: its last regular piece is open at 1."""
    return piece[2](Fraction(1)) != 0


def _name(piece: KnownPiece) -> str:
    lo, hi, f = piece
    return f"the known piece {f.text()} on " + ("rho = 1" if lo == hi else f"({lo}, {hi}]")
