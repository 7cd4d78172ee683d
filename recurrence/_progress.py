"""Progress bars for long runs (tqdm), shown only on a terminal and never with ``--quiet``."""

from __future__ import annotations

import sys
from types import TracebackType

from tqdm import tqdm

__all__ = ["Progress"]


class Progress:
    """A counter that draws a tqdm bar on stderr when enabled, and does nothing otherwise.

    ``enabled=None`` means: draw only when stderr is a terminal.

    >>> with Progress(10, "steps", enabled=False) as p:
    ...     p.advance(10)
    >>> p.done
    10
    """

    def __init__(self, total: int | None, what: str, enabled: bool | None = None) -> None:
        show = sys.stderr.isatty() if enabled is None else enabled
        self.done = 0
        self._bar = tqdm(total=total, desc=what, unit="", unit_scale=True, file=sys.stderr,
                         leave=False, dynamic_ncols=True) if show else None

    def advance(self, count: int) -> None:
        """Record ``count`` more units of work."""
        self.done += count
        if self._bar is not None:
            self._bar.update(count)

    def note(self, text: str) -> None:
        """Show ``text`` after the count (what the work is doing now); drawn with the next update."""
        if self._bar is not None:
            self._bar.set_postfix_str(text, refresh=False)

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None,
                 tb: TracebackType | None) -> None:
        if self._bar is not None:
            self._bar.close()
