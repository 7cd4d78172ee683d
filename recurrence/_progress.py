"""Progress bars for long runs (tqdm): honest counts of weighted work, on standard error only.

A :class:`Progress` counts units of work (states of the sectors a run explores, rows of an ensemble),
each item weighted by its size, so that the rate and the time left converge as the run goes on.  Work
already done before the run (results read from a store) is counted at the start and left out of the
rate.  Counts are integers; the item in progress is named after the count; the clock is redrawn every
:data:`TICK` seconds even while one long item runs.  A bar is drawn only when enabled: ``None`` means
only when standard error is a terminal (``--quiet`` passes ``False``).  Nothing is ever written to
standard output.
"""

from __future__ import annotations

import sys
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from types import TracebackType
from typing import Any, Protocol, TextIO

from tqdm import tqdm

from recurrence.validate import check_int

__all__ = ["NAMED_BOOTHS", "TICK", "Progress", "RingLike", "sector_note", "shown"]

TICK = 1.0
"""Seconds between two redraws of a bar whose count has not moved (its clock and time left)."""

NAMED_BOOTHS = 4
"""A ring with more booths than this is noted by their count, not their sites."""

_COUNTED = "{desc}: {whole:3d}%|{bar}| {n:,}/{total:,} [{elapsed}<{remaining}{postfix}]"
_OPEN = "{desc}: {n:,} [{elapsed}{postfix}]"


def shown(enabled: bool | None, stream: TextIO | None = None) -> bool:
    """Whether a bar is drawn: ``enabled`` if it is a bool, else whether ``stream`` (default standard
    error) is a terminal.

    >>> import io
    >>> shown(True), shown(False), shown(None, io.StringIO())
    (True, False, False)
    """
    if enabled is not None:
        return enabled
    stream = sys.stderr if stream is None else stream
    return stream is not None and stream.isatty()


class RingLike(Protocol):
    """What :func:`sector_note` reads of a ring (:class:`recurrence.model.Ring` has it)."""

    @property
    def sites(self) -> int: ...
    @property
    def booths(self) -> tuple[int, ...]: ...
    @property
    def vmax(self) -> int: ...
    @property
    def waits(self) -> tuple[int, ...]: ...
    @property
    def rule(self) -> str: ...


def sector_note(ring: RingLike, cars: int | None = None, states: int | None = None) -> str:
    """The ring (and car count) in progress, for a bar's note: sites, booths, ``V_max``, ``t_wait``,
    ``n`` and the states it holds.

    >>> from recurrence.model import Ring
    >>> sector_note(Ring(12, (0, 6), 3, 2), 5, 123456)
    'N = 12, booths [0, 6], V_max = 3, t_wait = 2, n = 5: 123,456 states'
    >>> sector_note(Ring.uniform(3000, 1000, 3, (2,) * 1000, rule="fi"))
    'N = 3000, 1000 booths, V_max = 3, t_wait = 2, rule fi'
    """
    booths = f"booths {list(ring.booths)}" if len(ring.booths) <= NAMED_BOOTHS else f"{len(ring.booths)} booths"
    waits = sorted(set(ring.waits))
    text = f"N = {ring.sites}, {booths}, V_max = {ring.vmax}"
    if waits:
        shown_waits = list(ring.waits) if len(ring.waits) <= NAMED_BOOTHS else f"{waits[0]}–{waits[-1]}"
        text += f", t_wait = {waits[0] if len(waits) == 1 else shown_waits}"
    text += "" if ring.rule == "tollbooth" else f", rule {ring.rule}"
    text += "" if cars is None else f", n = {cars}"
    return text + ("" if states is None else f": {states:,} states")


class _Bar(tqdm):  # type: ignore[misc]  # tqdm is untyped
    """A tqdm bar that reads time from ``clock`` (for a fake clock in tests)."""

    def __init__(self, clock: Callable[[], float] | None, **options: Any) -> None:
        super().__init__(**options)
        if clock is not None:
            self._time = clock
            self.start_t = self.last_print_t = clock()
        shape: Any = vars(self).get("dynamic_ncols")
        if shape:  # a terminal of no size (a new pseudo-terminal) has no width, not a negative one
            self.dynamic_ncols = lambda fp: _sized(*shape(fp))
            self.ncols, self.nrows = _sized(*shape(self.fp))
            self.refresh()

    @property
    def format_dict(self) -> dict[str, Any]:
        """tqdm's fields, and ``whole``: the percentage done rounded down (never 100 before the end)."""
        fields: dict[str, Any] = super().format_dict
        total = fields["total"]
        fields["whole"] = 100 * fields["n"] // total if total else 0
        return fields


def _sized(cols: int | None, rows: int | None) -> tuple[int | None, int | None]:
    return (cols if cols and cols > 0 else None), (rows if rows and rows > 0 else None)


class Progress:
    """A counter of weighted work that draws a tqdm bar on standard error when enabled, and does
    nothing else otherwise.

    Parameters
    ----------
    total : int or None
        The work of the whole run (``None``: not known; then no time left is shown).
    what : str
        What is counted, the bar's label (``"states"``).
    enabled : bool or None
        Draw the bar; ``None``: only when ``stream`` is a terminal.
    done : int
        Work already done when the run starts (read from a store): counted, not timed.
    stream : file, optional
        Where the bar is drawn (default standard error).
    clock : callable, optional
        Seconds now (default :func:`time.time`); with one, the bar is redrawn only on a change.
    tick : float or None
        Redraw the bar every ``tick`` seconds even when nothing moved (default :data:`TICK`;
        ``None``: never).

    Examples
    --------
    >>> with Progress(10, "states", enabled=False, done=4) as p:
    ...     p.note("N = 12")
    ...     p.advance(6)
    >>> p.done, p.total
    (10, 10)
    """

    def __init__(self, total: int | None, what: str, enabled: bool | None = None, *, done: int = 0,
                 stream: TextIO | None = None, clock: Callable[[], float] | None = None,
                 tick: float | None = TICK) -> None:
        self.total, self.what, self.done = total, what, check_int("done", done, 0)
        if total is not None:
            check_int("total", total, 0)
        self._stop = threading.Event()
        self._ticker: threading.Thread | None = None
        self._bar: _Bar | None = None
        if shown(enabled, stream):
            self._bar = _Bar(clock, total=total, initial=done, desc=what, unit="", file=stream or sys.stderr,
                             leave=None, dynamic_ncols=True, smoothing=0, mininterval=0.5,
                             bar_format=_OPEN if total is None else _COUNTED)
            if tick is not None and clock is None:
                self._ticker = threading.Thread(target=self._redraw, args=(tick,), daemon=True,
                                                name=f"progress of {what}")
                self._ticker.start()

    def advance(self, count: int) -> None:
        """Count ``count`` more units of work as done."""
        self.done += check_int("count", count, 0)
        if self._bar is not None:
            self._bar.update(count)

    def note(self, text: str) -> None:
        """Name what is being worked on now (``text`` is shown after the count, with the next redraw)."""
        if self._bar is not None:
            self._bar.set_postfix_str(text, refresh=False)

    @contextmanager
    def aside(self) -> Iterator[None]:
        """Take the bar off the terminal while something else is written there (a row of a report on
        standard output), then draw it again below.

        >>> with Progress(2, "states", enabled=False) as p, p.aside():
        ...     print("n = 1: held")
        n = 1: held
        """
        bar = self._bar
        if bar is None:
            yield
            return
        with bar.get_lock():
            bar.clear(nolock=True)
            try:
                yield
            finally:
                sys.stdout.flush()
                bar.refresh(nolock=True)

    @property
    def line(self) -> str:
        """The bar as it is drawn now (``""`` when it is not drawn)."""
        return "" if self._bar is None else str(self._bar)

    def close(self, stopped: bool = False) -> None:
        """Stop redrawing; leave the bar's last line if the work is all done, or ``stopped`` (an error or
        an interrupt: it shows how far the run came); clear it otherwise (a run that needed less than its
        bound, an orbit that closed early) and always for a bar inside another."""
        self._stop.set()
        if self._ticker is not None:
            self._ticker.join()
            self._ticker = None
        if self._bar is not None:
            finished = self.total is None or self.done >= self.total
            self._bar.leave = None if finished or stopped else False
            self._bar.close()

    def _redraw(self, tick: float) -> None:
        while not self._stop.wait(tick):
            bar = self._bar
            if bar is not None:
                bar.refresh()

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close(stopped=kind is not None)

