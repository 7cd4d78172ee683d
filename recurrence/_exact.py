"""Exact numbers in text and JSON: ``Fraction`` ↔ ``"p/q"`` strings (never floats)."""

from __future__ import annotations

import re
from fractions import Fraction

from recurrence.errors import ModelError
from recurrence.validate import check_text, show

__all__ = ["MAX_DIGITS", "exact", "parse_fraction"]

MAX_DIGITS = 18
"""The most digits :func:`parse_fraction` allows in the numerator and in the denominator."""

_FRACTION = re.compile(r"\s*([+-]?)([0-9]+)(?:/([0-9]+))?\s*", re.ASCII)
_DECIMAL = re.compile(r"\s*([+-]?)([0-9]*)(?:\.([0-9]*))?(?:[eE]([+-]?[0-9]+))?\s*", re.ASCII)
_LONG = 3 * MAX_DIGITS
"""Digits (exponent included) beyond which a number is refused before it is built."""


def exact(value: Fraction | int | None) -> str | None:
    """``"p/q"``, or ``"p"`` for an integer; ``None`` stays ``None``.

    >>> exact(Fraction(2, 3)), exact(Fraction(4, 2)), exact(None)
    ('2/3', '2', None)
    """
    if value is None:
        return None
    return str(Fraction(value))


def parse_fraction(text: str, what: str = "value") -> Fraction:
    """Parse ``"p/q"`` or ``"p"`` exactly; decimals like ``"0.3"`` or ``"25e-2"`` are read exactly too.

    Only ASCII digits are read; a value whose numerator or denominator has more
    than :data:`MAX_DIGITS` digits is refused (a very long one before it is built).

    >>> parse_fraction("3/10"), parse_fraction("0.25"), parse_fraction("25e-2")
    (Fraction(3, 10), Fraction(1, 4), Fraction(1, 4))
    >>> parse_fraction("x", "density")
    Traceback (most recent call last):
    ...
    recurrence.errors.ModelError: density must be a fraction p/q, got 'x'
    >>> parse_fraction("1e-5000", "density")
    Traceback (most recent call last):
    ...
    recurrence.errors.ModelError: density '1e-5000' has more than 18 digits in its numerator or denominator
    """
    check_text(what, text)
    value = _read(text, what)
    if max(abs(value.numerator), value.denominator) >= 10**MAX_DIGITS:
        raise _too_long(text, what)
    return value


def _read(text: str, what: str) -> Fraction:
    m = _FRACTION.fullmatch(text)
    if m is not None:
        sign, num, den = m.groups()
        if max(len(num), len(den or "")) > _LONG:
            raise _too_long(text, what)
        if den is not None and int(den) == 0:
            raise ModelError(f"{what} must be a fraction p/q, got {show(text.strip())} (denominator 0)")
        return Fraction(int(sign + num), int(den or "1"))
    m = _DECIMAL.fullmatch(text)
    if m is None or not (m.group(2) or m.group(3)):
        raise ModelError(f"{what} must be a fraction p/q, got {show(text.strip())}")
    sign, whole, frac, exp = m.group(1), m.group(2), m.group(3) or "", m.group(4) or "0"
    digits = (whole + frac).lstrip("0")
    if not digits:
        return Fraction(0)
    if len(exp.lstrip("+-").lstrip("0")) > 6:
        raise _too_long(text, what)
    shift = int(exp) - len(frac)
    if len(digits) + abs(shift) > _LONG:
        raise _too_long(text, what)
    return Fraction(int(sign + digits) * 10 ** max(shift, 0), 10 ** max(-shift, 0))


def _too_long(text: str, what: str) -> ModelError:
    return ModelError(f"{what} {show(text.strip())} has more than {MAX_DIGITS} digits "
                      f"in its numerator or denominator")
