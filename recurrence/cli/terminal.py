"""The terminal around a run: standard output whose failures are one line, Ctrl-C and ``SIGTERM``.

A closed pipe (output piped into ``head``) stops the output but keeps the exit code; a full disk is one
line and exit code 2; Ctrl-C is exit code 130 and ``SIGTERM`` 143, each with one line, and worker
processes end with the command.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
from collections.abc import Iterator
from typing import Any

from recurrence._text import printable

__all__ = [
    "GuardedOutput",
    "OutputError",
    "Terminated",
    "discard",
    "error_line",
    "interrupt_notes",
    "interrupts_here_only",
]


class OutputError(OSError):
    """Standard output could not be written (a full disk, a device error)."""


class Terminated(BaseException):
    """``SIGTERM``, raised where this process is, so that its workers are ended and its files closed."""


class GuardedOutput:
    """Standard output whose write errors become :class:`OutputError`, except a closed pipe (output piped
    into ``head`` or ``true``): from then on nothing more is written and the command ends as it would
    have, so that its exit code (a failing verdict's 1) is kept.

    >>> import io
    >>> GuardedOutput(io.StringIO()).write("held")
    4
    """

    def __init__(self, stream: Any) -> None:
        self._stream = stream
        self.closed_pipe = False

    def write(self, text: str) -> int:
        if self.closed_pipe:
            return len(text)
        try:
            return int(self._stream.write(text))
        except BrokenPipeError:
            self._close_pipe()
            return len(text)
        except OSError as exc:
            raise OutputError(exc.errno, exc.strerror) from None

    def flush(self) -> None:
        if self.closed_pipe:
            return
        try:
            self._stream.flush()
        except BrokenPipeError:
            self._close_pipe()
        except OSError as exc:
            raise OutputError(exc.errno, exc.strerror) from None

    def _close_pipe(self) -> None:
        self.closed_pipe = True
        discard(self._stream)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._stream, name)


def interrupt_notes(exc: BaseException) -> str:
    """What an interrupted command says it kept (the notes the sweep adds), after a semicolon.

    >>> exc = KeyboardInterrupt()
    >>> exc.add_note("3 of the grid's 10 rings are stored")
    >>> interrupt_notes(exc)
    "; 3 of the grid's 10 rings are stored"
    """
    return "".join(f"; {note}" for note in getattr(exc, "__notes__", ()))


@contextlib.contextmanager
def interrupts_here_only(*, final: bool = False) -> Iterator[None]:
    """Ctrl-C raises KeyboardInterrupt and ``SIGTERM`` raises :class:`Terminated` in this process only:
    worker processes forked meanwhile ignore Ctrl-C (they would each print a traceback), take ``SIGTERM``
    as usual, and are ended by this one.  When the command is the process (``final``), an interrupt that
    ends it is the last: the next are ignored until the process exits, so that a second Ctrl-C never
    prints a traceback (the sweep ignores them while it ends its workers).

    >>> with interrupts_here_only():
    ...     pass
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    pid = os.getpid()
    interrupted = False

    def interrupt(signum: int, frame: Any) -> None:
        nonlocal interrupted
        if os.getpid() == pid:
            interrupted = True
            raise KeyboardInterrupt if signum == signal.SIGINT else Terminated
        if signum == signal.SIGTERM:  # a forked process that kept this handler: the default action
            signal.signal(signum, signal.SIG_DFL)
            os.kill(os.getpid(), signum)

    caught = [s for s in (signal.SIGINT, signal.SIGTERM) if signal.getsignal(s) is not signal.SIG_IGN]
    previous = {s: signal.signal(s, interrupt) for s in caught}
    try:
        yield
    finally:
        for s, handler in previous.items():  # the command is the process and ends: no second interrupt
            signal.signal(s, signal.SIG_IGN if interrupted and final else handler)


def discard(stream: Any) -> None:
    """Point file descriptor 1 at the null device, so that output still buffered is dropped at exit."""
    try:
        fd = stream.fileno()
    except (AttributeError, OSError, ValueError):  # not a real file: nothing is flushed at exit
        return
    null = os.open(os.devnull, os.O_WRONLY)
    os.dup2(null, fd)
    os.close(null)


def error_line(line: str) -> None:
    """Print ``line`` on standard error, its control characters escaped (a claim's message may hold anything)."""
    with contextlib.suppress(OSError):  # stderr unwritable too: the exit code is all that is left
        print(printable(line, newlines=False), file=sys.stderr)
