"""What the subcommands print and the files they read and write: JSON, text files, a ring in words.

Results go to standard output; messages about files written (:func:`note`) go to standard error, so that
standard output holds only the result (a table, a CSV, a JSON document).
"""

from __future__ import annotations

import json
import sys
from typing import Any

from recurrence.cli.options import UsageError
from recurrence.model import Ring

__all__ = ["MAX_INPUT", "note", "print_json", "read_text", "ring_words", "write_text"]

MAX_INPUT = 256 * 2**20
"""The most characters of an input file (``--states-file``, ``--state-file``) read."""


def print_json(data: Any) -> None:
    """Print ``data`` as indented JSON.

    >>> print_json({"case": "a"})
    {
      "case": "a"
    }
    """
    print(json.dumps(data, indent=2))


def note(line: str) -> None:
    """Print a message about the run (``wrote t.csv``) on standard error, not among the results."""
    print(line, file=sys.stderr)


def ring_words(ring: Ring) -> str:
    """The ring in words for a report's first line: the paper's parameters, then what differs from them.

    >>> ring_words(Ring(12, (0, 6), 3, 2))
    'N = 12, booths at [0, 6], V_max = 3, t_wait = 2'
    >>> ring_words(Ring(12, (0, 6), 3, (1, 2), rule="fi"))
    'N = 12, booths at [0, 6], V_max = 3, t_wait = [1, 2], rule fi'
    """
    waits = ring.t_wait if ring.equal_waits else list(ring.waits)
    rule = "" if ring.rule == "tollbooth" else f", rule {ring.rule}"
    return f"N = {ring.sites}, booths at {list(ring.booths)}, V_max = {ring.vmax}, t_wait = {waits}{rule}"


def read_text(path: str) -> str:
    """The UTF-8 text of ``path``, at most :data:`MAX_INPUT` characters; else a :class:`UsageError`."""
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read(MAX_INPUT + 1)
    except OSError as exc:
        raise UsageError(f"cannot read {path}: {exc.strerror or exc}") from None
    except UnicodeDecodeError as exc:
        raise UsageError(f"cannot read {path}: not UTF-8 text (byte 0x{exc.object[exc.start]:02x} "
                         f"at offset {exc.start} of a block)") from None
    if len(text) > MAX_INPUT:
        raise UsageError(f"cannot read {path}: longer than {MAX_INPUT // 2**20} MiB")
    return text


def write_text(path: str, text: str) -> None:
    """Write ``text`` to ``path`` in UTF-8; a failure is a :class:`UsageError` naming the file."""
    try:
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)
    except OSError as exc:
        raise UsageError(f"cannot write {path}: {exc.strerror or exc}") from None
