"""The values of the command line's options: integers, lists, names; each an argparse type that checks its bounds.

A value out of bounds is refused by argparse with the same words whichever command reads it
(``vmax must be at least 1, got 0``), so that no handler checks it again.
"""

from __future__ import annotations

import argparse
import re
from collections.abc import Callable

from recurrence._resources import check_jobs
from recurrence.errors import RecurrenceError
from recurrence.model import MAX_SITES, MAX_T_WAIT, MAX_VMAX
from recurrence.rules import RULES
from recurrence.validate import check_int

__all__ = [
    "MAX_LIST",
    "MAX_SAMPLES",
    "MAX_SEED",
    "MAX_STEPS",
    "SEED",
    "STEPS",
    "T_WAIT",
    "VMAX",
    "integer",
    "integers",
    "jobs",
    "path",
    "ranges",
    "read_int",
    "rule",
    "rules",
]

MAX_SAMPLES = 10**9
"""The most random states an ensemble or a plot draws per car count."""

MAX_STEPS = 10**12
"""The largest ``--max-steps``."""

MAX_SEED = 2**64 - 1
"""The largest random seed."""

MAX_LIST = 1000
"""The most values a list option of a grid (``--vmax 1-4``, ``--scan``, ring sizes) takes."""

_INTEGER = re.compile(r"\s*[+-]?[0-9]+\s*", re.ASCII)
_SPAN = re.compile(r"\s*([0-9]+)\s*-\s*([0-9]+)\s*", re.ASCII)


def read_int(text: str, name: str, minimum: int | None, maximum: int) -> int:
    """An integer in ASCII digits within ``minimum … maximum``, else an argparse error naming ``name``.

    >>> read_int(" 7", "vmax", 1, 10)
    7
    >>> read_int("0", "vmax", 1, 10)
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: vmax must be at least 1, got 0
    """
    if _INTEGER.fullmatch(text) is None:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}")
    t = text.strip()
    if len(t.lstrip("+-").lstrip("0")) > 40:  # far out of range, and too long to convert cheaply
        if not t.startswith("-"):
            bound = f"at most {maximum}"
        else:
            bound = f"at least {minimum}" if minimum is not None else "an integer of at most 40 digits"
        raise argparse.ArgumentTypeError(f"{name} must be {bound}, got {t[:20]}... ({len(t)} characters)")
    try:
        return check_int(name, int(t), minimum, maximum)
    except RecurrenceError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def integer(name: str, minimum: int | None, maximum: int) -> Callable[[str], int]:
    """An argparse type: one integer within ``minimum … maximum`` (see :func:`read_int`).

    >>> integer("vmax", 1, 10)("3")
    3
    >>> integer("vmax", 1, 10)("٣")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: expected an integer, got '٣'
    """
    def parse(text: str) -> int:
        return read_int(text, name, minimum, maximum)

    parse.__name__ = name
    return parse


def integers(
    name: str, minimum: int | None, maximum: int, *, empty: bool = False, most: int = MAX_LIST
) -> Callable[[str], tuple[int, ...]]:
    """An argparse type: comma-separated integers within ``minimum … maximum``, at most ``most`` of them.

    ``empty`` allows the empty text (no values); an empty item (``1,,3``) is always an error.

    >>> integers("booth site", 0, 9)("1,3")
    (1, 3)
    >>> integers("booth site", 0, 9)("1,,3")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: expected comma-separated integers, got '1,,3' (an empty item)
    """
    def parse(text: str) -> tuple[int, ...]:
        if not text.strip():
            if empty:
                return ()
            raise argparse.ArgumentTypeError(f"expected comma-separated integers, got {text!r}")
        items = text.split(",")
        if len(items) > most:
            raise argparse.ArgumentTypeError(f"expected at most {most} values, got {len(items)}")
        if any(not x.strip() for x in items):
            raise argparse.ArgumentTypeError(f"expected comma-separated integers, got {text!r} (an empty item)")
        if any(_INTEGER.fullmatch(x) is None for x in items):
            raise argparse.ArgumentTypeError(f"expected comma-separated integers, got {text!r}")
        return tuple(read_int(x, name, minimum, maximum) for x in items)

    parse.__name__ = name
    return parse


def _spans(text: str, name: str, minimum: int, maximum: int, most: int) -> tuple[int, ...]:
    """``"1-4"``, ``"0,2,3"`` or a mix, in the order given, each within ``minimum … maximum``."""
    spans = []
    for part in text.split(","):
        span = _SPAN.fullmatch(part)
        if span is None and _INTEGER.fullmatch(part) is None:
            raise argparse.ArgumentTypeError(f"expected integers like 1-4 or 0,2,3, got {text!r}")
        first = read_int(span.group(1) if span else part, name, minimum, maximum)
        last = read_int(span.group(2), name, minimum, maximum) if span else first
        if last < first:
            raise argparse.ArgumentTypeError(f"expected integers like 1-4 or 0,2,3, got {text!r} "
                                             f"(the range {part.strip()} is empty)")
        spans.append((first, last))
    count = sum(last - first + 1 for first, last in spans)
    if count > most:
        raise argparse.ArgumentTypeError(f"expected at most {most} values of {name}, got {count}")
    return tuple(x for first, last in spans for x in range(first, last + 1))


def ranges(name: str, minimum: int, maximum: int) -> Callable[[str], tuple[int, ...]]:
    """An argparse type: the axis of a grid, ``"1-4"``, ``"0,2,3"`` or a mix, each within
    ``minimum … maximum``, at most :data:`MAX_LIST` values in all, sorted, each once.

    >>> ranges("vmax", 1, 10)("7,1-3")
    (1, 2, 3, 7)
    >>> ranges("vmax", 1, 10**6)("1-1000000")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: expected at most 1000 values of vmax, got 1000000
    """
    def parse(text: str) -> tuple[int, ...]:
        return tuple(sorted(set(_spans(text, name, minimum, maximum, MAX_LIST))))

    parse.__name__ = name
    return parse


def _t_wait(text: str) -> tuple[int, ...]:
    """``--t-wait``: waits (integers or ranges) in the order given, each ``0 … MAX_T_WAIT``; how many a
    command takes is said where the option is declared (:func:`recurrence.cli.options.add_t_wait`).

    >>> _t_wait("2"), _t_wait("0-2,1")
    ((2,), (0, 1, 2, 1))
    """
    return _spans(text, "t_wait", 0, MAX_T_WAIT, MAX_SITES)


T_WAIT: Callable[[str], tuple[int, ...]] = _t_wait
"""The one argparse type of ``--t-wait`` in every command."""

VMAX = integer("vmax", 1, MAX_VMAX)
"""The argparse type of one ``--vmax``."""

SEED = integer("seed", 0, MAX_SEED)
"""The argparse type of ``--seed`` in every command."""

STEPS = integer("max steps", 1, MAX_STEPS)
"""The argparse type of ``--max-steps`` in every command."""


def jobs(text: str) -> int:
    """Worker processes: :func:`~recurrence._resources.check_jobs`, the bound of the Python API too.

    >>> jobs("1")
    1
    """
    count = read_int(text, "--jobs", None, 2**62)
    try:
        return check_jobs(count, "--jobs")
    except RecurrenceError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def path(text: str) -> str:
    """A file name: not empty.

    >>> path("out.csv")
    'out.csv'
    """
    if not text.strip() or "\0" in text:
        raise argparse.ArgumentTypeError(f"expected a file name, got {text!r}")
    return text


def rule(text: str) -> str:
    """An argparse type: the name of a rule of :data:`recurrence.rules.RULES`.

    >>> rule("fi")
    'fi'
    """
    if text not in RULES:
        raise argparse.ArgumentTypeError(f"unknown rule {text!r} (known: {', '.join(sorted(RULES))})")
    return text


def rules(text: str) -> tuple[str, ...]:
    """An argparse type: comma-separated rule names, each once.

    >>> rules("tollbooth,fi")
    ('tollbooth', 'fi')
    """
    names = tuple(rule(x.strip()) for x in text.split(","))
    if len(set(names)) != len(names):
        raise argparse.ArgumentTypeError(f"a rule is given more than once in {text!r}")
    return names
