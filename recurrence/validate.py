"""Validators of plain values: one place for the checks every public function makes on its arguments.

Each returns the value it checked (so that ``x = check_int("x", x, minimum=0)`` reads as a declaration)
or raises a :class:`~recurrence.errors.ModelError` whose message names the argument and shows the value.
The validators of the model's own types (:func:`recurrence.model.check_ring`,
:func:`recurrence.model.check_state`, :func:`recurrence.model.check_rule`) live beside those types.
"""

from __future__ import annotations

from fractions import Fraction

from recurrence.errors import ModelError, ModelTypeError

__all__ = ["check_bool", "check_fraction", "check_int", "check_text", "show"]


def show(value: object) -> str:
    """``repr(value)``, short for an integer too long to print whole."""
    if isinstance(value, int) and value.bit_length() > 128:
        return f"{'-' if value < 0 else ''}an integer of about {int(value.bit_length() * 0.30103)} digits"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."

def check_int(name: str, value: object, minimum: int | None, maximum: int | None = None) -> int:
    """``value`` if it is an ``int`` (not a bool) within ``minimum … maximum`` (``None``: no bound).

    >>> check_int("sites", 4, minimum=1)
    4
    >>> check_int("sites", 4.0, minimum=1)
    Traceback (most recent call last):
    ...
    recurrence.errors.ModelTypeError: sites must be an integer, got 4.0
    """
    if isinstance(value, bool) or not isinstance(value, int):
        raise ModelTypeError(f"{name} must be an integer, got {show(value)}")
    if minimum is not None and value < minimum:
        raise ModelError(f"{name} must be at least {minimum}, got {show(value)}")
    if maximum is not None and value > maximum:
        raise ModelError(f"{name} must be at most {maximum}, got {show(value)}")
    return value

def check_fraction(name: str, value: object) -> Fraction:
    """``value`` as a ``Fraction`` if it is an ``int`` or a ``Fraction``; a float or a str is refused.

    >>> check_fraction("density", 1), check_fraction("density", Fraction(1, 2))
    (Fraction(1, 1), Fraction(1, 2))
    >>> check_fraction("density", 0.5)
    Traceback (most recent call last):
    ...
    recurrence.errors.ModelTypeError: density must be a Fraction or an int (exact), got 0.5
    """
    if isinstance(value, bool) or not isinstance(value, int | Fraction):
        raise ModelTypeError(f"{name} must be a Fraction or an int (exact), got {show(value)}")
    return Fraction(value)

def check_bool(name: str, value: object) -> bool:
    """``value`` if it is ``True`` or ``False`` (a truthy ``"no"`` or ``1`` is refused, not obeyed).

    >>> check_bool("symmetry", False)
    False
    >>> check_bool("symmetry", "no")
    Traceback (most recent call last):
    ...
    recurrence.errors.ModelTypeError: symmetry must be True or False, got 'no'
    """
    if not isinstance(value, bool):
        raise ModelTypeError(f"{name} must be True or False, got {show(value)}")
    return value

def check_text(name: str, text: object) -> str:
    """``text`` if it is a ``str``.

    >>> check_text("pattern", b"[1]01")
    Traceback (most recent call last):
    ...
    recurrence.errors.ModelTypeError: pattern must be a str, got b'[1]01'
    """
    if not isinstance(text, str):
        raise ModelTypeError(f"{name} must be a str, got {show(text)}")
    return text
