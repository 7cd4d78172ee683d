"""The measured values of the command line's options: densities, memory sizes, durations.

Each is an argparse type that checks its bounds, so that a bad value gets the same words in every command.
"""

from __future__ import annotations

import argparse
import re
from collections.abc import Callable
from fractions import Fraction

from recurrence._exact import parse_fraction
from recurrence.costs import MAX_TIME
from recurrence.errors import ModelError, RecurrenceError

__all__ = ["MAX_MEMORY", "densities", "density", "duration", "memory", "read_density"]

MAX_MEMORY = 2**50
"""The largest ``--max-memory``: 1 PiB."""


def read_density(text: str, what: str) -> Fraction:
    """An exact density in ``(0, 1]`` (:func:`~recurrence._exact.parse_fraction`), else a
    :class:`~recurrence.errors.ModelError` naming ``what``.

    >>> read_density("0.25", "density")
    Fraction(1, 4)
    """
    value = parse_fraction(text, what)
    if not 0 < value <= 1:
        raise ModelError(f"{what} must be in (0, 1], got {value}")
    return value


def density(what: str) -> Callable[[str], Fraction]:
    """An argparse type: :func:`read_density`.

    >>> density("booth density")("1/10")
    Fraction(1, 10)
    >>> density("booth density")("0.0")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: booth density must be in (0, 1], got 0
    """
    def parse(text: str) -> Fraction:
        try:
            return read_density(text, what)
        except RecurrenceError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    parse.__name__ = what
    return parse


def densities(text: str) -> tuple[Fraction, ...]:
    """An argparse type: comma-separated densities, each as :func:`density` reads it.

    >>> densities("1/4, 1/2")
    (Fraction(1, 4), Fraction(1, 2))
    """
    read = density("density")
    return tuple(read(d.strip()) for d in text.split(",") if d.strip())


_SIZE = re.compile(r"\s*([0-9]{1,15}(?:\.[0-9]{0,15})?|\.[0-9]{1,15})\s*([KMGT]?)(?:I?B)?\s*", re.ASCII | re.IGNORECASE)


def memory(text: str) -> int:
    """``"3G"``, ``"500M"``, ``"64K"``, ``"1.5GiB"`` or a byte count: above 0, at most 1 PiB.

    >>> memory("1.5G") == 3 * 2**29, memory("4096")
    (True, 4096)
    >>> memory("infG")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: expected a size like 3G or 500M, got 'infG'
    """
    m = _SIZE.fullmatch(text)
    if m is None:
        raise argparse.ArgumentTypeError(f"expected a size like 3G or 500M, got {text!r}")
    unit = {"": 1, "K": 2**10, "M": 2**20, "G": 2**30, "T": 2**40}[m.group(2).upper()]
    size = int(Fraction(m.group(1)) * unit)
    if not 0 < size <= MAX_MEMORY:
        raise argparse.ArgumentTypeError(f"the size must be above 0 and at most 1024T (1 PiB), got {text!r}")
    return size


_DURATION = re.compile(r"\s*([0-9]{1,12})\s*(s|m|min|h|d)?\s*", re.ASCII | re.IGNORECASE)


def duration(text: str) -> int:
    """``"90"``, ``"90s"``, ``"10m"``, ``"2h"`` or ``"1d"``: seconds, at least 1, at most
    :data:`recurrence.costs.MAX_TIME`.

    >>> duration("10m"), duration("2h"), duration("45")
    (600, 7200, 45)
    >>> duration("soon")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: expected a duration like 90s, 10m or 2h, got 'soon'
    """
    m = _DURATION.fullmatch(text)
    if m is None:
        raise argparse.ArgumentTypeError(f"expected a duration like 90s, 10m or 2h, got {text!r}")
    unit = {"": 1, "s": 1, "m": 60, "min": 60, "h": 3600, "d": 86400}[(m.group(2) or "").lower()]
    seconds = int(m.group(1)) * unit
    if not 0 < seconds <= MAX_TIME:
        raise argparse.ArgumentTypeError(f"the duration must be above 0 and at most {MAX_TIME:,} s, got {text!r}")
    return seconds
