"""Text from outside the package made safe to print: control characters escaped.

A witness note, a claim's sentences and an error's message come from a results
store or a claims file, that is from anyone: printed raw, a terminal escape
(``ESC[2J``, a window title), a carriage return or a right-to-left override
would rewrite what the reader sees.  :func:`printable` escapes every character of
Unicode category C (control, format, surrogate, private use, unassigned), the
line feed excepted where a line break is meant, as a Python string literal
spells a code point (``\\x1b``, ``\\x0d``, ``\\u202e``).
"""

from __future__ import annotations

import unicodedata

__all__ = ["printable"]


def _escape(c: str) -> str:
    code = ord(c)
    return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}" if code < 0x10000 else f"\\U{code:08x}"


def printable(text: str, *, newlines: bool = True) -> str:
    r"""``text`` with every character of Unicode category C escaped; line feeds kept when ``newlines``.

    >>> print(printable("ok\x1b[2J\rfine\ttoo\nnext line"))
    ok\x1b[2J\x0dfine\x09too
    next line
    >>> print(printable("a\nb", newlines=False), printable("\u202eevil"), printable("ρ ≤ 1/2"))
    a\x0ab \u202eevil ρ ≤ 1/2
    """
    if text.isprintable():  # no character of category C (nor a space other than " ")
        return text
    return "".join(_escape(c) if unicodedata.category(c)[0] == "C" and not (newlines and c == "\n") else c
                   for c in text)
