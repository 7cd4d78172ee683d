"""The exact piecewise fit: the fewest pieces ``(a + bρ)/(c + dρ)`` through exact points, no least squares.

Given exact points ``(ρ, v)`` (``Fraction`` pairs), :func:`fit_pieces` finds a
piecewise function of fractional-linear (Möbius) pieces ``(a + bρ)/(c + dρ)``
with rational coefficients such that every point of a piece lies on its
function **exactly**; points lying on no piece are *exceptions*, listed, never
hidden.  Nothing here knows the traffic model: the points could come from
anywhere.

The problem solved, precisely:

- the points are sorted by ``ρ`` and grouped by equal ``ρ`` (several rings may
  share a density); a piece covers a run of consecutive groups and has one
  function; the run's points not on the function are exceptions, and so is
  every point outside all pieces;
- a piece is *supported* by at least ``min_support`` distinct densities on its
  function (default 4: three fix a Möbius function, the fourth is a test of it),
  its first and last group hold a point on it, and the exceptions inside its
  run are no more than its points beyond the three that fix the function (so
  that a chance coincidence of four points among many does not make a piece);
- its function is one through three points of the data whose densities lie
  within ``window`` consecutive groups (a piece of four or more points is
  therefore found as long as some three of them are that close);
- among all such choices, the one with the fewest ``pieces + exceptions`` is
  returned, ties broken by the fewest pieces (dynamic programming over the
  groups; :func:`fit_pieces` is tested equal to a brute force over every
  partition on small point sets).

Breakpoints between adjacent pieces are solved exactly where the two functions
meet at one rational density between the last point of the one and the first
of the other (the function is then continuous there); otherwise the
breakpoint is stated as that open interval.

Examples
--------
>>> from fractions import Fraction as F
>>> pts = [(F(k, 12), min(F(2), (1 - F(k, 12)) / F(k, 12))) for k in range(1, 12)]
>>> result = fit_pieces(pts)
>>> [p.function.text() for p in result.pieces], [str(b) for b in result.breakpoints]
(['2', '(1 - ρ)/ρ'], ['1/3'])
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from itertools import combinations, pairwise

__all__ = ["Breakpoint", "Fit", "FitPiece", "Mobius", "fit_pieces", "meeting_point", "null_space"]

Point = tuple[Fraction, Fraction]


def null_space(rows: Sequence[Sequence[Fraction]], width: int) -> list[list[Fraction]]:
    """A basis of the rational null space of a matrix, by exact Gaussian elimination.

    >>> from fractions import Fraction as F
    >>> null_space([[F(1), F(1)]], 2)
    [[Fraction(-1, 1), Fraction(1, 1)]]
    """
    m = [list(map(Fraction, r)) for r in rows]
    pivots: list[int] = []
    r = 0
    for col in range(width):
        pivot = next((i for i in range(r, len(m)) if m[i][col] != 0), None)
        if pivot is None:
            continue
        m[r], m[pivot] = m[pivot], m[r]
        lead = m[r][col]
        m[r] = [x / lead for x in m[r]]
        for i in range(len(m)):
            if i != r and m[i][col] != 0:
                f = m[i][col]
                m[i] = [x - f * y for x, y in zip(m[i], m[r], strict=True)]
        pivots.append(col)
        r += 1
    basis = []
    for free in (c for c in range(width) if c not in pivots):
        v = [Fraction(0)] * width
        v[free] = Fraction(1)
        for i, col in enumerate(pivots):
            v[col] = -m[i][free]
        basis.append(v)
    return basis


@dataclass(frozen=True, order=True)
class Mobius:
    """The function ``(a + bρ)/(c + dρ)`` in its normal form.

    A constant ``k`` is ``(k, 0, 1, 0)``; otherwise the first non-zero of ``c, d``
    is 1 (``ad ≠ bc``, so numerator and denominator share no factor).

    >>> from fractions import Fraction as F
    >>> f = Mobius.of(F(2), F(-2), F(0), F(2))
    >>> f, f(F(1, 3)), f.text()
    (Mobius(a=Fraction(1, 1), b=Fraction(-1, 1), c=Fraction(0, 1), d=Fraction(1, 1)), Fraction(2, 1), '(1 - ρ)/ρ')
    """

    a: Fraction
    b: Fraction
    c: Fraction
    d: Fraction

    @classmethod
    def of(cls, a: Fraction, b: Fraction, c: Fraction, d: Fraction) -> Mobius:
        """The normal form of ``(a + bρ)/(c + dρ)`` (``c``, ``d`` not both 0)."""
        a, b, c, d = map(Fraction, (a, b, c, d))
        if c == 0 and d == 0:
            raise ValueError("a Möbius function needs a non-zero denominator")
        if a * d == b * c:  # a constant: a/c or b/d
            return cls(a / c if c != 0 else b / d, Fraction(0), Fraction(1), Fraction(0))
        lead = c if c != 0 else d
        return cls(a / lead, b / lead, c / lead, d / lead)

    @classmethod
    def constant(cls, k: Fraction) -> Mobius:
        """The constant function ``k``."""
        return cls(Fraction(k), Fraction(0), Fraction(1), Fraction(0))

    @classmethod
    def through(cls, points: Sequence[Point]) -> Mobius | None:
        """The one function through three points of distinct densities, ``None`` if there is none.

        >>> from fractions import Fraction as F
        >>> Mobius.through([(F(1, 2), F(1)), (F(2, 3), F(3, 4)), (F(3, 4), F(2, 3))]).text()
        '1/(2ρ)'
        >>> Mobius.through([(F(1), F(1)), (F(2), F(1)), (F(3), F(2))]) is None
        True
        """
        if len({x for x, _ in points}) != len(points):
            raise ValueError("the points need distinct densities")
        if len({y for _, y in points}) == 1:
            return cls.constant(points[0][1])
        basis = null_space([[Fraction(1), x, -y, -x * y] for x, y in points], 4)
        if len(basis) != 1:  # two values equal and one not: only a degenerate 0/0 vector fits
            return None
        a, b, c, d = basis[0]
        if any(c + d * x == 0 for x, _ in points) or (c == 0 and d == 0):
            return None
        f = cls.of(a, b, c, d)
        return f if all(f.passes(x, y) for x, y in points) else None

    def __call__(self, rho: Fraction) -> Fraction | None:
        """The value at ``ρ``; ``None`` at a pole."""
        den = self.c + self.d * rho
        return None if den == 0 else (self.a + self.b * rho) / den

    def passes(self, rho: Fraction, value: Fraction) -> bool:
        """Whether ``(ρ, value)`` lies exactly on the function (not at a pole)."""
        den = self.c + self.d * rho
        return den != 0 and self.a + self.b * rho == value * den

    @property
    def is_constant(self) -> bool:
        return self.b == 0 and self.d == 0

    def integer_coefficients(self) -> tuple[int, int, int, int]:
        """``(a, b, c, d)`` scaled to coprime integers with the denominator's leading coefficient positive.

        >>> from fractions import Fraction as F
        >>> Mobius.of(F(1, 2), F(0), F(0), F(1)).integer_coefficients()
        (1, 0, 0, 2)
        """
        coeffs = (self.a, self.b, self.c, self.d)
        scale = math.lcm(*(x.denominator for x in coeffs))
        ints = [int(x * scale) for x in coeffs]
        g = math.gcd(*ints) or 1
        sign = -1 if (ints[2] or ints[3]) < 0 else 1
        a, b, c, d = (sign * x // g for x in ints)
        return a, b, c, d

    def text(self, var: str = "ρ") -> str:
        """The function in plain text with integer coefficients, e.g. ``'1/(2ρ)'``, ``'(1 - ρ)/ρ'``."""
        a, b, c, d = self.integer_coefficients()
        num, den = _linear(a, b, var), _linear(c, d, var)
        if den == "1":
            return num
        wrap_num = f"({num})" if a != 0 and b != 0 else num
        wrap_den = den if den == var or (d == 0 and c > 0) else f"({den})"
        return f"{wrap_num}/{wrap_den}"

    def to_dict(self) -> dict[str, str]:
        """``{"a", "b", "c", "d"}`` as ``"p/q"`` strings."""
        return {k: str(getattr(self, k)) for k in "abcd"}


def _linear(p: int, q: int, var: str) -> str:
    """``p + q·var`` in text."""
    if q == 0:
        return str(p)
    term = var if q == 1 else f"-{var}" if q == -1 else f"{q}{var}"
    if p == 0:
        return term
    return f"{p} {'-' if q < 0 else '+'} {term.lstrip('-')}"


@dataclass(frozen=True)
class FitPiece:
    """One piece: its function, the indices of the points on it and of the exceptions inside its run.

    ``lower``/``upper`` are the densities of its first and last point; the
    interval it claims is settled with its neighbours (:class:`Fit`).
    """

    function: Mobius
    points: tuple[int, ...]
    inside_exceptions: tuple[int, ...]
    lower: Fraction
    upper: Fraction


@dataclass(frozen=True)
class Breakpoint:
    """Where piece ``k`` ends and piece ``k + 1`` begins.

    ``at`` is the exact density where the two functions meet (continuous), else
    ``None`` and the breakpoint lies in the open interval ``(lower, upper)``
    between the last point of the one and the first of the other.
    """

    lower: Fraction
    upper: Fraction
    at: Fraction | None

    def __str__(self) -> str:
        return str(self.at) if self.at is not None else f"({self.lower}, {self.upper})"


@dataclass(frozen=True)
class Fit:
    """The pieces in order of density, the breakpoints between them and the exceptions (point indices)."""

    pieces: tuple[FitPiece, ...]
    breakpoints: tuple[Breakpoint, ...]
    exceptions: tuple[int, ...]
    points: tuple[Point, ...]

    @property
    def cost(self) -> tuple[int, int]:
        """``(pieces + exceptions, pieces)``: what :func:`fit_pieces` minimizes."""
        return len(self.pieces) + len(self.exceptions), len(self.pieces)

    def intervals(self) -> tuple[tuple[Fraction, Fraction, bool, bool], ...]:
        """Each piece's ``(lower, upper, lower closed, upper closed)``: from its first point to its last, and
        at an exact breakpoint up to it (closed on the lower piece's side, as Theorem 1 writes its pieces)."""
        out = []
        for k, p in enumerate(self.pieces):
            lo, lo_closed, hi = p.lower, True, p.upper
            before = self.breakpoints[k - 1].at if k > 0 else None
            after = self.breakpoints[k].at if k < len(self.breakpoints) else None
            if before is not None:
                lo, lo_closed = before, False
            if after is not None:
                hi = after
            out.append((lo, hi, lo_closed, True))
        return tuple(out)


def meeting_point(f: Mobius, g: Mobius, lower: Fraction, upper: Fraction) -> Fraction | None:
    """The one rational ``ρ`` in ``[lower, upper]`` where ``f(ρ) = g(ρ)``, else ``None`` (none, two, an
    irrational one, or the same function).

    >>> from fractions import Fraction as F
    >>> meeting_point(Mobius.constant(F(2)), Mobius.of(F(1), F(-1), F(0), F(1)), F(1, 4), F(1, 2))
    Fraction(1, 3)
    """
    # (a1 + b1 x)(c2 + d2 x) - (a2 + b2 x)(c1 + d1 x) = A x^2 + B x + C
    big_a = f.b * g.d - g.b * f.d
    big_b = f.a * g.d + f.b * g.c - g.a * f.d - g.b * f.c
    big_c = f.a * g.c - g.a * f.c
    if big_a == 0:
        if big_b == 0:
            return None
        roots = [-big_c / big_b]
    else:
        disc = big_b * big_b - 4 * big_a * big_c
        if disc < 0:
            return None
        root = _rational_sqrt(disc)
        if root is None:
            return None
        roots = sorted({(-big_b - root) / (2 * big_a), (-big_b + root) / (2 * big_a)})
    inside = [r for r in roots if lower <= r <= upper and f(r) is not None and g(r) is not None]
    return inside[0] if len(inside) == 1 else None


def _rational_sqrt(x: Fraction) -> Fraction | None:
    n, d = math.isqrt(x.numerator), math.isqrt(x.denominator)
    return Fraction(n, d) if n * n == x.numerator and d * d == x.denominator else None


def _groups(points: Sequence[Point]) -> tuple[list[int], list[list[int]]]:
    """Point indices sorted by ``(ρ, v)``, grouped by equal ``ρ``."""
    order = sorted(range(len(points)), key=lambda i: points[i])
    groups: list[list[int]] = []
    for i in order:
        if groups and points[groups[-1][0]][0] == points[i][0]:
            groups[-1].append(i)
        else:
            groups.append([i])
    return order, groups


def candidates(points: Sequence[Point], groups: list[list[int]], window: int) -> list[Mobius]:
    """Every function through three points of distinct groups spanning fewer than ``window`` groups."""
    found: dict[Mobius, None] = {}
    for start in range(len(groups)):
        span = range(start + 1, min(len(groups), start + window))
        for j, k in combinations(span, 2):
            for p in groups[start]:
                for q in groups[j]:
                    for r in groups[k]:
                        f = Mobius.through([points[p], points[q], points[r]])
                        if f is not None:
                            found.setdefault(f)
    return list(found)


def fit_pieces(points: Sequence[Point], *, min_support: int = 4, window: int = 6) -> Fit:
    """The exact piecewise fit of the module docstring.

    Parameters
    ----------
    points : sequence of (Fraction, Fraction)
        ``(ρ, v)`` pairs; their order does not matter, densities may repeat.
    min_support : int
        Distinct densities on a piece's function, at least 3.
    window : int
        How many consecutive groups the three points fixing a function may span, at least 3.

    Examples
    --------
    >>> from fractions import Fraction as F
    >>> pts = [(F(k, 10), F(1)) for k in range(1, 6)] + [(F(k, 10), F(1, 2) / F(k, 10)) for k in range(6, 10)]
    >>> pts[2] = (F(3, 10), F(1) + F(1, 10**9))  # off by 1/10^9: an exception, not a reason to bend
    >>> r = fit_pieces(pts)
    >>> [p.function.text() for p in r.pieces], r.exceptions, [str(b) for b in r.breakpoints]
    (['1', '1/(2ρ)'], (2,), ['1/2'])
    """
    if min_support < 3 or window < 3:
        raise ValueError("min_support and window must be at least 3")
    pts = [(Fraction(x), Fraction(y)) for x, y in points]
    _, groups = _groups(pts)
    sizes = [len(g) for g in groups]
    best: list[tuple[int, int]] = [(0, 0)] + [(10**9, 0)] * len(groups)
    back: list[tuple[int, Mobius | None]] = [(0, None)] * (len(groups) + 1)
    ending: list[list[tuple[int, Mobius, int]]] = [[] for _ in groups]  # per last group: (first group, f, off)
    for f in candidates(pts, groups, window):
        on = [sum(f.passes(*pts[i]) for i in g) for g in groups]
        hits = [k for k, c in enumerate(on) if c]
        prefix_on, prefix_all = [0], [0]
        for c, s in zip(on, sizes, strict=True):
            prefix_on.append(prefix_on[-1] + c)
            prefix_all.append(prefix_all[-1] + s)
        for u, i in enumerate(hits):
            for v in range(u + min_support - 1, len(hits)):
                j = hits[v]
                inside = prefix_on[j + 1] - prefix_on[i]
                off = (prefix_all[j + 1] - prefix_all[i]) - inside
                if off <= inside - 3:
                    ending[j].append((i, f, off))
    for j in range(len(groups)):
        total, pieces = best[j]
        choice: tuple[tuple[int, int], tuple[int, Mobius | None]] = ((total + sizes[j], pieces), (j, None))
        for i, f, off in ending[j]:
            t, p = best[i]
            cost = (t + 1 + off, p + 1)
            if cost < choice[0]:
                choice = (cost, (i, f))
        best[j + 1], back[j + 1] = choice
    return _assemble(pts, groups, back)


def _assemble(pts: list[Point], groups: list[list[int]], back: list[tuple[int, Mobius | None]]) -> Fit:
    """Walk the choices back and build the pieces, exceptions and breakpoints."""
    runs: list[tuple[int, int, Mobius]] = []
    exceptions: list[int] = []
    j = len(groups)
    while j > 0:
        i, f = back[j]
        if f is None:
            exceptions.extend(groups[j - 1])
        else:
            runs.append((i, j, f))
        j = i if f is not None else j - 1
    pieces = []
    for i, j, f in reversed(runs):
        members = [p for g in groups[i:j] for p in g]
        on = tuple(sorted((p for p in members if f.passes(*pts[p])), key=lambda p: pts[p]))
        off = tuple(p for p in members if p not in on)
        exceptions.extend(off)
        pieces.append(FitPiece(f, on, off, pts[on[0]][0], pts[on[-1]][0]))
    breaks = tuple(Breakpoint(a.upper, b.lower, meeting_point(a.function, b.function, a.upper, b.lower))
                   for a, b in pairwise(pieces))
    return Fit(tuple(pieces), breaks, tuple(sorted(exceptions, key=lambda p: (pts[p], p))), tuple(pts))
