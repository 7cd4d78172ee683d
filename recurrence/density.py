"""Density restrictions ``ρ ≤ ρ*`` and ``ρ ≥ ρ*``: the one reader of ``"<=p/q"`` and ``">=p/q"``.

A claim's pattern form (:class:`recurrence.claims.PatternForm`) and a certificate
(:mod:`recurrence.allsizes.certificate`) restrict the sectors they speak of to a
density range written this way; both read it here.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from fractions import Fraction
from typing import Literal

from recurrence.errors import ModelError
from recurrence.validate import show

__all__ = ["Density", "parse_density", "parse_ratio"]

_RATIO = re.compile(r"-?(0|[1-9][0-9]{0,17})(/[1-9][0-9]{0,17})?\Z")


@dataclass(frozen=True)
class Density:
    """A density restriction ``ρ ≤ ρ*`` (``op = "<="``) or ``ρ ≥ ρ*`` (``op = ">="``), ``0 < ρ* ≤ 1``.

    >>> d = parse_density("<=1/2")
    >>> d.op, d.rho, str(d), d.admits(2, 4), d.admits(3, 4)
    ('<=', Fraction(1, 2), '<=1/2', True, False)
    """

    op: Literal["<=", ">="]
    rho: Fraction

    def __str__(self) -> str:
        return f"{self.op}{self.rho}"

    def admits(self, cars: int, sites: int) -> bool:
        """Whether ``n`` cars on ``N`` sites meet the restriction."""
        rho = Fraction(cars, sites)
        return rho <= self.rho if self.op == "<=" else rho >= self.rho

    def slack(self, cars: int, sites: int) -> Fraction:
        """``n − ρ* N`` for ``<=``, ``ρ* N − n`` for ``>=``: never positive on an admitted sector.

        >>> parse_density(">=1/2").slack(3, 4)
        Fraction(-1, 1)
        """
        excess = cars - self.rho * sites
        return excess if self.op == "<=" else -excess


def parse_ratio(text: object) -> Fraction | None:
    """``"p/q"`` or ``"p"`` (at most 18 digits each, no sign but ``-``) as a ``Fraction``; ``None`` for
    anything else.

    >>> parse_ratio("3/4"), parse_ratio("-2"), parse_ratio("0.5"), parse_ratio(3)
    (Fraction(3, 4), Fraction(-2, 1), None, None)
    """
    if not isinstance(text, str) or _RATIO.match(text) is None:
        return None
    return Fraction(text)


def parse_density(text: str) -> Density:
    """Read ``"<=p/q"`` or ``">=p/q"`` with ``0 < p/q ≤ 1``.

    Raises
    ------
    ModelError
        For anything else, naming the text.

    Examples
    --------
    >>> parse_density(">= 1/2")
    Density(op='>=', rho=Fraction(1, 2))
    >>> parse_density("<=3/2")
    Traceback (most recent call last):
    ...
    recurrence.errors.ModelError: density '<=3/2' must be <=p/q or >=p/q with 0 < p/q <= 1
    """
    m = re.fullmatch(r"\s*(<=|>=)\s*(\S+)\s*", text) if isinstance(text, str) else None
    rho = parse_ratio(m.group(2)) if m is not None else None
    if m is None or rho is None or not 0 < rho <= 1:
        raise ModelError(f"density {show(text)} must be <=p/q or >=p/q with 0 < p/q <= 1")
    return Density(m.group(1), rho)  # type: ignore[arg-type]
