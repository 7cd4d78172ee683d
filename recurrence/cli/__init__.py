"""The ``recurrence`` command line: one module per subcommand, each with ``add(subparsers)`` and ``run(args)``.

:func:`build_parser` gathers the subcommands; :func:`main` runs one and returns its exit code.  The
options the subcommands share are declared once in :mod:`recurrence.cli.options`, their values (with
their bounds) in :mod:`recurrence.cli.values`.  The command line is the top layer of the package:
nothing else imports it.
"""

from __future__ import annotations

import argparse
import signal
import sys
from collections.abc import Sequence

from recurrence import __version__
from recurrence.cli import conjecture, ensemble, orbit, pattern, plot, prove, scan, states, theorem, verify
from recurrence.cli.options import Parser
from recurrence.cli.terminal import (
    GuardedOutput,
    OutputError,
    Terminated,
    discard,
    error_line,
    interrupt_notes,
    interrupts_here_only,
)
from recurrence.errors import RecurrenceError

__all__ = ["DESCRIPTION", "EPILOG", "SUBCOMMANDS", "build_parser", "main"]

DESCRIPTION = ("Check claimed exact results about the Chau-Xu-Liu tollbooth traffic model exactly: "
               "orbits, whole state spaces, Theorem 1, and every claim of the paper over grids of rings.")
"""The first paragraph of ``recurrence --help``."""

EPILOG = ('Every subcommand exits 0 on success and 2 with a one-line message on bad input. With --json '
          'every exact number is a string "p/q" ("p" for an integer), never a float.')
"""The last paragraph of ``recurrence --help``."""

SUBCOMMANDS = (verify, pattern, orbit, theorem, states, ensemble, scan, plot, conjecture, prove)
"""The subcommands' modules, in the order ``recurrence --help`` lists them."""


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``recurrence`` command.

    >>> build_parser().parse_args(["theorem", "--vmax", "3", "--t-wait", "2",
    ...                            "--booth-density", "1/10"]).command
    'theorem'
    """
    parser = Parser(prog="recurrence", description=DESCRIPTION, epilog=EPILOG)
    parser.add_argument("--version", action="version", version=f"recurrence {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    for command in SUBCOMMANDS:
        command.add(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code.

    Bad input (any :class:`~recurrence.errors.RecurrenceError`), an unwritable standard output (a full
    disk), Ctrl-C and ``SIGTERM`` each end in one line on stderr: exit code 2, 2, 130 and 143; worker
    processes end with the command.

    >>> main(["theorem", "--vmax", "2", "--t-wait", "0", "--booth-density", "1/10",
    ...       "--density", "1/2"])
    case (a): t_wait = 0
      rho_a = 1/4
    regimes:
      a1  0 < rho <= 1/4       <V> = 1/(d C)
      a2  1/4 < rho <= 1/2     <V> = 1/(2 ρ)
      a3  1/2 < rho < 1        <V> = 1
      a4  rho = 1              <V> = 0
    at rho = 1/2: regime a2, <V> = 1
    0
    """
    stdout, command = sys.stdout, "recurrence"
    if stdout is not None:  # None when the command runs with its standard output closed
        sys.stdout = GuardedOutput(stdout)
    try:
        try:
            args = build_parser().parse_args(argv)
        except SystemExit as exc:  # argparse already printed its one-line message
            return int(exc.code or 0)
        command = f"recurrence {args.command}"
        with interrupts_here_only(final=argv is None):
            code: int = args.handler(args)
        if sys.stdout is not None:
            sys.stdout.flush()  # here, not at exit, so that a full disk is reported like any error
        return code
    except RecurrenceError as exc:
        error_line(f"{command}: error: {exc}")
        return 2
    except BrokenPipeError:  # a write that bypassed the guarded output: stop quietly, no verdict to keep
        discard(stdout)
        return 0
    except OutputError as exc:
        discard(stdout)
        error_line(f"{command}: error: cannot write the output: {exc.strerror or exc}")
        return 2
    except KeyboardInterrupt as exc:
        error_line(f"{command}: interrupted{interrupt_notes(exc)}")
        return 130
    except Terminated as exc:
        error_line(f"{command}: terminated{interrupt_notes(exc)}")
        return 128 + signal.SIGTERM
    finally:
        sys.stdout = stdout
