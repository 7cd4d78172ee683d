"""Exact numbers in text and JSON: ``Fraction`` ↔ ``"p/q"`` strings (never floats)."""

from __future__ import annotations

from fractions import Fraction

from recurrence.model import ModelError

__all__ = ["exact", "parse_fraction"]


def exact(value: Fraction | int | None) -> str | None:
    """``"p/q"``, or ``"p"`` for an integer; ``None`` stays ``None``.

    >>> exact(Fraction(2, 3)), exact(Fraction(4, 2)), exact(None)
    ('2/3', '2', None)
    """
    if value is None:
        return None
    return str(Fraction(value))


def parse_fraction(text: str, what: str = "value") -> Fraction:
    """Parse ``"p/q"`` or ``"p"`` exactly; decimals like ``"0.3"`` are read exactly too.

    >>> parse_fraction("3/10"), parse_fraction("0.25")
    (Fraction(3, 10), Fraction(1, 4))
    >>> parse_fraction("x", "density")
    Traceback (most recent call last):
    ...
    recurrence.model.ModelError: density must be a fraction p/q, got 'x'
    """
    try:
        return Fraction(text.strip())
    except (ValueError, ZeroDivisionError):
        raise ModelError(f"{what} must be a fraction p/q, got {text!r}") from None
