"""The options shared by the subcommands, each declared here once with its bounds in its argparse type.

A subcommand adds the options it takes with the ``add_*`` builders; the values are those of
:mod:`recurrence.cli.values`, so a bad value gets the same words in every command.  A refusal that
argparse cannot make (an option that does not apply to a mode, two outputs on one standard output)
is a :class:`UsageError`: one line, exit code 2.
"""

from __future__ import annotations

import argparse
from collections.abc import Mapping, Sequence
from fractions import Fraction
from typing import Any, Literal, NoReturn

from recurrence import costs
from recurrence.cli.measures import duration, memory
from recurrence.cli.values import SEED, STEPS, T_WAIT, VMAX, integer, integers, jobs, rule
from recurrence.errors import RecurrenceError
from recurrence.model import MAX_SITES, MAX_T_WAIT, MAX_VMAX, Ring

__all__ = [
    "BOOTHS",
    "CARS",
    "SITES",
    "Parser",
    "UsageError",
    "add_jobs",
    "add_json",
    "add_max_memory",
    "add_max_steps",
    "add_quiet",
    "add_resources",
    "add_ring",
    "add_rule",
    "add_seed",
    "add_symmetry",
    "add_t_wait",
    "progress",
    "refuse_outside",
    "ring_from_args",
]

SITES = integer("sites", 1, MAX_SITES)
"""The argparse type of one ring size ``--sites``."""

BOOTHS = integer("booth count", 0, MAX_SITES)
"""The argparse type of ``--booths``."""

CARS = integer("cars", 0, MAX_SITES)
"""The argparse type of one car count ``--cars``."""


class UsageError(RecurrenceError):
    """Bad input found after parsing (options that do not go together); one line, exit code 2."""


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line, exit code 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message}\n")


class _OneWait(argparse.Action):
    """``--t-wait`` where one wait is meant: every booth waits the same."""

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace, values: Any,
                 option_string: str | None = None) -> None:
        if len(values) != 1:
            raise argparse.ArgumentError(self, f"expected one t_wait (every booth waits the same), got {len(values)}")
        setattr(namespace, self.dest, values[0])


class _Axis(argparse.Action):
    """``--t-wait`` as the axis of a grid: sorted, each value once."""

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace, values: Any,
                 option_string: str | None = None) -> None:
        setattr(namespace, self.dest, tuple(sorted(set(values))))


_WAIT_HELP = {
    "one": "t_wait, at least 0 (one wait for every booth)",
    "per booth": f"0 <= t_wait <= {MAX_T_WAIT}: one for every booth, or one per booth in the order of "
                 "--booth-sites (of k*N/K for --booths); needed when the ring has booths",
    "axis": "values of t_wait, e.g. 0-2 or 0,3: one ring each, one wait for every booth",
}


def add_t_wait(
    parser: Any, kind: Literal["one", "per booth", "axis"], *, required: bool = False, default: Any = None,
    help: str | None = None,
) -> None:
    """Add ``--t-wait``: always the type :data:`~recurrence.cli.values.T_WAIT`; ``kind`` says how many
    waits the command takes: ``"one"`` (an int), ``"per booth"`` (a tuple in the order given) or
    ``"axis"`` (a tuple, sorted, each once).

    >>> p = argparse.ArgumentParser()
    >>> add_t_wait(p, "one")
    >>> p.parse_args(["--t-wait", "2"]).t_wait
    2
    """
    action = {"one": _OneWait, "per booth": "store", "axis": _Axis}[kind]
    parser.add_argument("--t-wait", type=T_WAIT, action=action, required=required, default=default,
                        metavar={"one": "W", "per booth": "W[,W2,...]", "axis": "LIST"}[kind],
                        help=help or _WAIT_HELP[kind])


def add_rule(parser: Any, *, default: str | None = "tollbooth", help: str | None = None) -> None:
    """Add ``--rule NAME``."""
    parser.add_argument("--rule", type=rule, default=default, metavar="NAME",
                        help=help or "the rule T: tollbooth (the paper's, default) or fi (no green wave)")


def add_ring(parser: argparse.ArgumentParser) -> None:
    """Add ``--sites``, ``--booths | --booth-sites``, ``--vmax``, ``--t-wait``, ``--rule``: one ring."""
    g = parser.add_argument_group("ring")
    g.add_argument("--sites", type=SITES, required=True, metavar="N", help="number of sites N")
    booths = g.add_mutually_exclusive_group(required=True)
    booths.add_argument("--booths", type=BOOTHS, metavar="K", help="K uniform booths at k*N/K (0: no booths)")
    booths.add_argument("--booth-sites", type=integers("booth site", 0, MAX_SITES - 1, empty=True, most=MAX_SITES),
                        metavar="i,j,...", help="explicit booth sites (empty: no booths)")
    g.add_argument("--vmax", type=VMAX, required=True, metavar="V", help=f"1 <= V_max <= {MAX_VMAX}")
    add_t_wait(g, "per booth")
    add_rule(g)


def ring_from_args(args: argparse.Namespace) -> Ring:
    """The :class:`Ring` described by :func:`add_ring` options.

    >>> p = argparse.ArgumentParser()
    >>> add_ring(p)
    >>> ring = ring_from_args(p.parse_args(["--sites", "6", "--booths", "2", "--vmax", "2", "--t-wait", "1,2"]))
    >>> ring.booths, ring.waits
    ((0, 3), (1, 2))
    """
    if args.t_wait is None and (args.booths or args.booth_sites):
        raise UsageError("the following arguments are required for a ring with booths: --t-wait")
    t_wait = args.t_wait or (0,)  # no booth, nothing to wait for
    waits = t_wait[0] if len(t_wait) == 1 else t_wait
    if args.booths is not None:
        return Ring.uniform(args.sites, args.booths, args.vmax, waits, args.rule)
    return Ring(args.sites, args.booth_sites, args.vmax, waits, args.rule)


def add_max_memory(parser: Any) -> None:
    """Add ``--max-memory SIZE``."""
    parser.add_argument("--max-memory", type=memory, metavar="SIZE",
                        help="refuse runs estimated above this (default: 80%% of available memory)")


def add_quiet(parser: Any) -> None:
    """Add ``--quiet``."""
    parser.add_argument("--quiet", action="store_true", help="no progress bars")


def add_resources(parser: Any) -> None:
    """Add ``--max-memory``, ``--max-time`` and ``--quiet``."""
    add_max_memory(parser)
    parser.add_argument("--max-time", type=duration, metavar="TIME",
                        help=f"refuse runs estimated above this, e.g. 90s, 20m, 3h (default: "
                             f"{costs.format_seconds(Fraction(costs.DEFAULT_MAX_TIME))}; the estimate is printed "
                             "before a long run starts)")
    add_quiet(parser)


def add_symmetry(parser: Any) -> None:
    """Add ``--no-symmetry``: explore every state instead of the rotation classes."""
    parser.add_argument("--no-symmetry", action="store_true",
                        help="explore every state, not the rotation classes of a ring its rotations map to "
                             "itself (same results, more time and memory)")


def add_jobs(parser: Any, help: str, *, default: int | None = None) -> None:
    """Add ``--jobs J``: worker processes, at most the processors this process may use (default ``None``:
    the command uses all of them)."""
    parser.add_argument("--jobs", type=jobs, default=default, metavar="J", help=help)


def add_seed(parser: Any, *, default: int | None = 0, help: str = "random seed (default 0)") -> None:
    """Add ``--seed S``."""
    parser.add_argument("--seed", type=SEED, default=default, metavar="S", help=help)


def add_max_steps(parser: Any, help: str) -> None:
    """Add ``--max-steps M``: at least 1, at most :data:`~recurrence.cli.values.MAX_STEPS`."""
    parser.add_argument("--max-steps", type=STEPS, default=None, metavar="M", help=help)


def add_json(parser: Any, help: str = "print JSON") -> None:
    """Add ``--json``."""
    parser.add_argument("--json", action="store_true", help=help)


def progress(args: argparse.Namespace) -> bool | None:
    """The ``progress`` argument of the engines: none with ``--quiet``, else their own choice.

    >>> progress(argparse.Namespace(quiet=True)), progress(argparse.Namespace(quiet=False))
    (False, None)
    """
    return False if args.quiet else None


def refuse_outside(args: argparse.Namespace, mode: str, modes_of: Mapping[str, Sequence[str]]) -> None:
    """Refuse every option of ``modes_of`` (its ``dest`` → the modes it is for) given in a ``mode`` it is
    not for: ``--X does not apply to <mode>; it is for <modes>``.

    >>> where = {"seed": ("--sampled",)}
    >>> refuse_outside(argparse.Namespace(seed=None), "the exhaustive sweep", where)
    >>> refuse_outside(argparse.Namespace(seed=3), "the exhaustive sweep", where)
    Traceback (most recent call last):
    ...
    recurrence.cli.options.UsageError: --seed does not apply to the exhaustive sweep; it is for --sampled
    """
    for dest, modes in modes_of.items():
        if mode not in modes and getattr(args, dest) not in (None, False, []):
            where = modes[0] if len(modes) == 1 else f"{', '.join(modes[:-1])} and {modes[-1]}"
            raise UsageError(f"--{dest.replace('_', '-')} does not apply to {mode}; it is for {where}")
