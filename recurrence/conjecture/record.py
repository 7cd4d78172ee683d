"""The typed record of a conjecture: its branches, pieces, exceptions and held-out checks, as JSON and text.

A :class:`Conjecture` holds the family, the exact data it was fitted on and one
:class:`Branch` per branch (``"single"``, or ``"lowest"`` and ``"highest"`` for a
multistable family); each branch holds its :class:`Piece` list, its exceptions,
its held-out checks and its comparison with the known formula.
:meth:`Conjecture.to_dict` is the JSON form (exact values as ``"p/q"``
strings), :meth:`Conjecture.table` the text report; :func:`piecewise` and
:func:`latex` render a branch with sympy, imported only when asked.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from fractions import Fraction
from typing import TYPE_CHECKING, Any

from recurrence.conjecture.data import DataPoint, Family
from recurrence.conjecture.fit import Breakpoint, Mobius
from recurrence.conjecture.heldout import Check
from recurrence.conjecture.known import Comparison

if TYPE_CHECKING:
    import sympy

__all__ = ["Branch", "Conjecture", "Exception_", "Piece", "latex", "piecewise"]


@dataclass(frozen=True)
class Piece:
    """One piece: ``function`` on the interval from ``lower`` to ``upper`` (``closed`` at each end or not),
    the sectors ``(N, n)`` fitted on it and its held-out status."""

    lower: Fraction
    upper: Fraction
    closed: tuple[bool, bool]
    function: Mobius
    points: tuple[tuple[int, int], ...]
    held_out: str = "not checked"
    confirmed_rings: int = 0

    def contains(self, rho: Fraction) -> bool:
        """Whether the piece claims ``ρ``.

        >>> Piece(Fraction(0), Fraction(1, 2), (False, True), Mobius.constant(Fraction(1)), ()).contains(Fraction(1, 2))
        True
        """
        above = rho > self.lower or (self.closed[0] and rho == self.lower)
        below = rho < self.upper or (self.closed[1] and rho == self.upper)
        return above and below

    def interval_text(self) -> str:
        if self.lower == self.upper:
            return f"[{self.lower}]" if self.lower != 1 else "rho = 1"
        return f"{'[' if self.closed[0] else '('}{self.lower}, {self.upper}{']' if self.closed[1] else ')'}"

    def to_dict(self) -> dict[str, Any]:
        return {"interval": [str(self.lower), str(self.upper)], "closed": list(self.closed),
                **self.function.to_dict(), "formula": self.function.text(),
                "points": [{"sites": n, "cars": k} for n, k in self.points],
                "held_out": self.held_out}


@dataclass(frozen=True)
class Exception_:
    """A point on no piece: a ``"finite-size"`` effect when every larger ring seen at its density lies on the
    formula (at least one was seen), else an ``"exception"``."""

    sites: int
    cars: int
    value: Fraction
    kind: str
    formula: Fraction | None

    @property
    def density(self) -> Fraction:
        return Fraction(self.cars, self.sites)

    def to_dict(self) -> dict[str, Any]:
        return {"sites": self.sites, "cars": self.cars, "density": str(self.density), "value": str(self.value),
                "kind": self.kind, "formula": None if self.formula is None else str(self.formula)}


@dataclass(frozen=True)
class Branch:
    """One branch of the conjecture."""

    branch: str
    pieces: tuple[Piece, ...]
    breakpoints: tuple[Breakpoint, ...]
    exceptions: tuple[Exception_, ...]
    points: tuple[tuple[int, int, Fraction], ...]
    found: bool
    comparison: Comparison
    checks: tuple[Check, ...] = ()

    def locate(self, rho: Fraction) -> tuple[int, Fraction] | None:
        """The piece claiming ``ρ`` and its value there, ``None`` where no piece does."""
        for k, p in enumerate(self.pieces):
            if p.contains(rho):
                value = p.function(rho)
                return None if value is None else (k, value)
        return None

    def to_dict(self) -> dict[str, Any]:
        return {
            "branch": self.branch,
            "found": self.found,
            "pieces": [p.to_dict() for p in self.pieces],
            "breakpoints": [{"at": None if b.at is None else str(b.at), "between": [str(b.lower), str(b.upper)]}
                            for b in self.breakpoints],
            "points": [{"sites": n, "cars": k, "density": str(Fraction(k, n)), "value": str(v)}
                       for n, k, v in self.points],
            "exceptions": [e.to_dict() for e in self.exceptions],
            "held_out": [c.to_dict() for c in self.checks],
            "known": self.comparison.to_dict(),
        }


@dataclass(frozen=True)
class Conjecture:
    """The conjecture for one family: the data, one branch or two, the held-out rings used."""

    family: Family
    sizes: tuple[int, ...]
    default_size: bool
    data: tuple[DataPoint, ...]
    branches: tuple[Branch, ...]
    held_out_sizes: tuple[int, ...] = ()
    skipped: tuple[tuple[int, int], ...] = ()
    large_sites: int | None = None
    samples: int = 0

    @property
    def multistable(self) -> bool:
        return any(p.multistable for p in self.data)

    def to_dict(self) -> dict[str, Any]:
        """The JSON form: exact values as ``"p/q"`` strings."""
        return {
            "family": self.family.to_dict(),
            "sizes": list(self.sizes),
            "multistable": self.multistable,
            "multistable_sectors": [{"sites": p.sites, "cars": p.cars, "speeds": [str(v) for v in p.speeds]}
                                    for p in self.data if p.multistable],
            "branches": [b.to_dict() for b in self.branches],
            "data": [p.to_dict() for p in self.data],
            "held_out_rings": {"exhaustive": list(self.held_out_sizes),
                               "exhaustive_skipped": [{"sites": n, "cars": k} for n, k in self.skipped],
                               "sampled": self.large_sites, "samples": self.samples},
        }

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2)

    def table(self) -> str:
        """The text report: data, then per branch the pieces, breakpoints, exceptions and known formula."""
        sizes = ", ".join(map(str, self.sizes))
        how = " (the largest within the default work budget)" if self.default_size else ""
        lines = [f"conjecture for {self.family.describe()}",
                 f"data: every attractor of every S(N, n), N = {sizes}{how}: {len(self.data)} sectors"]
        multi = [p for p in self.data if p.multistable]
        if multi:
            first = multi[0]
            lines.append(f"multistable: {len(multi)} sectors have attractors of different <V> (e.g. N = "
                         f"{first.sites}, n = {first.cars}: {', '.join(map(str, first.speeds))}); the lowest and "
                         "the highest branch are fitted apart")
        else:
            lines.append("single-valued: in every sector every attractor has one <V>")
        lines.append(self._held_out_line())
        for b in self.branches:
            lines += ["", *_branch_lines(b)]
        return "\n".join(lines) + "\n"

    def _held_out_line(self) -> str:
        parts = []
        if self.held_out_sizes:
            skipped = f" ({len(self.skipped)} larger sectors skipped)" if self.skipped else ""
            parts.append(f"exhaustive N = {', '.join(map(str, self.held_out_sizes))}{skipped}")
        if self.large_sites:
            parts.append(f"{self.samples} sampled states per density on N = {self.large_sites}")
        return "held out: " + ("; ".join(parts) if parts else "none")


def _branch_lines(b: Branch) -> list[str]:
    title = {"single": "the formula", "lowest": "lowest branch", "highest": "highest branch"}[b.branch]
    lines = [f"{title}:" if b.found else f"{title}: no small set of pieces fits the data"]
    rows = [["piece", "interval", "<V>", "points", "held out"]]
    rows += [[str(k), p.interval_text(), p.function.text(), str(len(p.points)), p.held_out]
             for k, p in enumerate(b.pieces, 1)]
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines += ["  " + "  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip() for r in rows]
    if b.breakpoints:
        lines.append("  breakpoints: " + "; ".join(
            f"{b.at} (continuous)" if b.at is not None else f"in ({b.lower}, {b.upper})" for b in b.breakpoints))
    if b.exceptions:
        lines.append(f"  exceptions ({len(b.exceptions)}): " + "; ".join(
            f"N = {e.sites}, n = {e.cars}: {e.value}" + (f" ({e.kind}, the formula gives {e.formula})"
                                                        if e.formula is not None else f" ({e.kind})")
            for e in b.exceptions[:12]) + ("; ..." if len(b.exceptions) > 12 else ""))
    else:
        lines.append("  exceptions: none")
    c = b.comparison
    if c.verdict == "no known formula":
        lines.append(f"  known formula: none ({c.reason})")
    else:
        lines.append(f"  {c.source}: {c.verdict}" + ("" if not c.differences else " — " + "; ".join(c.differences)))
    return lines


def _rho() -> Any:
    import sympy

    return sympy.Symbol("rho", positive=True)


def _expr(f: Mobius) -> sympy.Expr:
    import sympy

    rho = _rho()
    a, b, c, d = (sympy.Rational(x.numerator, x.denominator) for x in (f.a, f.b, f.c, f.d))
    return sympy.simplify((a + b * rho) / (c + d * rho))


def piecewise(branch: Branch) -> sympy.Piecewise:
    """The branch as a sympy ``Piecewise`` in ``rho`` (sympy imported here, not before).

    >>> from recurrence.conjecture.known import Comparison
    >>> p = Piece(Fraction(0), Fraction(1, 2), (False, True), Mobius.constant(Fraction(1)), ())
    >>> q = Piece(Fraction(1, 2), Fraction(1), (False, False), Mobius.of(Fraction(1), 0, 0, 2), ())
    >>> piecewise(Branch("single", (p, q), (), (), (), True, Comparison(None, "no known formula")))
    Piecewise((1, rho <= 1/2), (1/(2*rho), rho < 1))
    """
    import sympy

    rho = _rho()
    args = []
    for p in branch.pieces:
        lo = sympy.Rational(p.lower.numerator, p.lower.denominator)
        hi = sympy.Rational(p.upper.numerator, p.upper.denominator)
        if p.lower == p.upper:
            cond = sympy.Eq(rho, lo)
        else:
            low = (rho >= lo if p.closed[0] else rho > lo) if p.lower > 0 else sympy.true
            high = rho <= hi if p.closed[1] else rho < hi
            cond = sympy.And(low, high)
        args.append((_expr(p.function), cond))
    return sympy.Piecewise(*args)


def latex(branch: Branch) -> str:
    r"""The branch's ``Piecewise`` in LaTeX.

    >>> from recurrence.conjecture.known import Comparison
    >>> p = Piece(Fraction(0), Fraction(1), (False, True), Mobius.of(Fraction(1), -1, 0, 1), ())
    >>> print(latex(Branch("single", (p,), (), (), (), True, Comparison(None, "no known formula"))))
    \begin{cases} \frac{1 - \rho}{\rho} & \text{for}\: \rho \leq 1 \end{cases}
    """
    import sympy

    return str(sympy.latex(piecewise(branch)))
