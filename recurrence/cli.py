"""The ``recurrence`` command line: ``orbit``, ``theorem`` and the other subcommands.

Every subcommand exits ``0`` on success and ``2`` with a one-line message on bad
input (never a traceback).  With ``--json`` every exact number is a string
``"p/q"`` (``"p"`` for an integer), never a float.
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import json
import os
import re
import signal
import sys
import threading
from collections.abc import Callable, Iterator, Sequence
from fractions import Fraction
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

from recurrence import __version__, costs, predictions
from recurrence._exact import exact, parse_fraction
from recurrence._paths import check_name, check_output
from recurrence._resources import check_jobs, usable_cpus
from recurrence.errors import ModelError, RecurrenceError
from recurrence.model import MAX_SITES, MAX_T_WAIT, MAX_VMAX, Ring, State, format_state, parse_state
from recurrence.records import ring_to_dict
from recurrence.store import ResultStore, default_store_path, store_files
from recurrence.theorem import (
    critical_densities,
    mean_speed,
    regime,
    regimes,
    ring_theorem_speed,
    theorem_case,
)
from recurrence.validate import check_int

if TYPE_CHECKING:  # the engines are imported by the commands that run them: --version and --help stay quick
    from recurrence.claims import Claim
    from recurrence.patterns import PatternResult
    from recurrence.statespace import StateSpace
    from recurrence.sweep import Grid, Verdicts

__all__ = [
    "MAX_CYCLE_TEXT",
    "MAX_INPUT",
    "MAX_LIST",
    "MAX_MEMORY",
    "MAX_PIXELS",
    "MAX_SAMPLES",
    "MAX_SEED",
    "MAX_STEPS",
    "UsageError",
    "add_resource_arguments",
    "add_ring_arguments",
    "build_parser",
    "main",
    "print_json",
    "ring_from_args",
]


class UsageError(Exception):
    """Bad input found after parsing; reported as one line with exit code 2."""


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line, exit code 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message}\n")


Handler = Callable[[argparse.Namespace], int]


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``recurrence`` command.

    >>> build_parser().parse_args(["theorem", "--vmax", "3", "--t-wait", "2",
    ...                            "--booth-density", "1/10"]).command
    'theorem'
    """
    parser = _Parser(prog="recurrence", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"recurrence {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for add in _SUBCOMMANDS:
        add(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code.

    Bad input, an unwritable standard output (a full disk), Ctrl-C and ``SIGTERM``
    each end in one line on stderr: exit code 2, 2, 130 and 143; worker processes
    end with the command.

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
        sys.stdout = _GuardedOutput(stdout)
    try:
        parser = build_parser()
        try:
            args = parser.parse_args(argv)
        except SystemExit as exc:  # argparse already printed its one-line message
            return int(exc.code or 0)
        command = f"recurrence {args.command}"
        handler: Handler = args.handler
        with _interrupts_here_only():
            code = handler(args)
        if sys.stdout is not None:
            sys.stdout.flush()  # here, not at exit, so that a full disk is reported like any error
        return code
    except (RecurrenceError, UsageError) as exc:
        _error(f"{command}: error: {exc}")
        return 2
    except BrokenPipeError:  # a write that bypassed the guarded output: stop quietly, no verdict to keep
        _discard(stdout)
        return 0
    except _OutputError as exc:
        _discard(stdout)
        _error(f"{command}: error: cannot write the output: {exc.strerror or exc}")
        return 2
    except KeyboardInterrupt:
        _error(f"{command}: interrupted")
        return 130
    except _Terminated:
        _error(f"{command}: terminated")
        return 128 + signal.SIGTERM
    finally:
        sys.stdout = stdout


class _OutputError(OSError):
    """Standard output could not be written (a full disk, a device error)."""


class _GuardedOutput:
    """Standard output whose write errors become :class:`_OutputError`, except a closed pipe (output piped
    into ``head`` or ``true``): from then on nothing more is written and the command ends as it would
    have, so that its exit code (a failing verdict's 1) is kept."""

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
            raise _OutputError(exc.errno, exc.strerror) from None

    def flush(self) -> None:
        if self.closed_pipe:
            return
        try:
            self._stream.flush()
        except BrokenPipeError:
            self._close_pipe()
        except OSError as exc:
            raise _OutputError(exc.errno, exc.strerror) from None

    def _close_pipe(self) -> None:
        self.closed_pipe = True
        _discard(self._stream)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._stream, name)


class _Terminated(BaseException):
    """``SIGTERM``, raised where this process is, so that its workers are ended and its files closed."""


@contextlib.contextmanager
def _interrupts_here_only() -> Iterator[None]:
    """Ctrl-C raises KeyboardInterrupt and ``SIGTERM`` raises :class:`_Terminated` in this process only:
    worker processes forked meanwhile ignore Ctrl-C (they would each print a traceback), take ``SIGTERM``
    as usual, and are ended by this one."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    pid = os.getpid()

    def interrupt(signum: int, frame: Any) -> None:
        if os.getpid() == pid:
            raise KeyboardInterrupt if signum == signal.SIGINT else _Terminated
        if signum == signal.SIGTERM:  # a forked process that kept this handler: the default action
            signal.signal(signum, signal.SIG_DFL)
            os.kill(os.getpid(), signum)

    caught = [s for s in (signal.SIGINT, signal.SIGTERM) if signal.getsignal(s) is not signal.SIG_IGN]
    previous = {s: signal.signal(s, interrupt) for s in caught}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)


def _discard(stream: Any) -> None:
    """Point file descriptor 1 at the null device, so that output still buffered is dropped at exit."""
    try:
        fd = stream.fileno()
    except (AttributeError, OSError, ValueError):  # not a real file: nothing is flushed at exit
        return
    null = os.open(os.devnull, os.O_WRONLY)
    os.dup2(null, fd)
    os.close(null)


def _error(line: str) -> None:
    from recurrence._text import printable
    with contextlib.suppress(OSError):  # stderr unwritable too: the exit code is all that is left
        print(printable(line, newlines=False), file=sys.stderr)  # a claim's message may hold anything


# --- shared options ----------------------------------------------------------------------------


_INTEGER = re.compile(r"\s*[+-]?[0-9]+\s*", re.ASCII)

MAX_SAMPLES = 10**9
"""The most random states an ensemble or a plot draws per car count."""

MAX_STEPS = 10**12
"""The largest ``--max-steps``."""

MAX_SEED = 2**64 - 1
"""The largest random seed."""

MAX_LIST = 1000
"""The most values a list option (``--scan``, ``--vmax 1-4``, ring sizes) takes."""

MAX_MEMORY = 2**50
"""The largest ``--max-memory``: 1 PiB."""

MAX_PIXELS = 10**8
"""The most pixels a figure is drawn with (``--dpi`` times the figure's size in inches, squared)."""

MAX_INPUT = 256 * 2**20
"""The largest ``--states-file`` read."""

MAX_CYCLE_TEXT = 10_000
"""The most characters of cycle states ``orbit`` prints (at least one state); ``--json`` prints all."""


def _read_int(text: str, name: str, minimum: int | None, maximum: int) -> int:
    """An integer in ASCII digits within ``minimum … maximum``, else an argparse error naming ``name``.

    ``minimum=None`` leaves small values to the command, which refuses them with its own message.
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
    except ModelError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _integer(name: str, minimum: int | None, maximum: int) -> Callable[[str], int]:
    """An argparse type: one integer within ``minimum … maximum`` (see :func:`_read_int`).

    >>> _integer("vmax", 1, 10)("3")
    3
    >>> _integer("vmax", 1, 10)("٣")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: expected an integer, got '٣'
    """
    def parse(text: str) -> int:
        return _read_int(text, name, minimum, maximum)

    parse.__name__ = name
    return parse


def _integers(
    name: str, minimum: int | None, maximum: int, *, empty: bool = False, most: int = MAX_LIST
) -> Callable[[str], tuple[int, ...]]:
    """An argparse type: comma-separated integers within ``minimum … maximum``, at most ``most`` of them.

    ``empty`` allows the empty text (no values); an empty item (``1,,3``) is always an error.

    >>> _integers("booth site", 0, 9)("1,3")
    (1, 3)
    >>> _integers("booth site", 0, 9)("1,,3")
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
        return tuple(_read_int(x, name, minimum, maximum) for x in items)

    parse.__name__ = name
    return parse


def _jobs(text: str) -> int:
    """Worker processes: :func:`~recurrence._resources.check_jobs`, the bound of the Python API too."""
    jobs = _read_int(text, "--jobs", None, 2**62)
    try:
        return check_jobs(jobs, "--jobs")
    except ModelError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _density(text: str, what: str) -> Fraction:
    """An exact density in ``(0, 1]`` (:func:`~recurrence._exact.parse_fraction`).

    >>> _density("1/10", "booth density")
    Fraction(1, 10)
    >>> _density("0.0", "booth density")
    Traceback (most recent call last):
    ...
    recurrence.errors.ModelError: booth density must be in (0, 1], got 0
    """
    value = parse_fraction(text, what)
    if not 0 < value <= 1:
        raise ModelError(f"{what} must be in (0, 1], got {value}")
    return value


def _fraction(what: str) -> Callable[[str], Fraction]:
    """An argparse type: :func:`_density`."""
    def parse(text: str) -> Fraction:
        try:
            return _density(text, what)
        except ModelError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    parse.__name__ = what
    return parse


def _path(text: str) -> str:
    """A file name: not empty."""
    if not text.strip() or "\0" in text:
        raise argparse.ArgumentTypeError(f"expected a file name, got {text!r}")
    return text


_SITES = _integer("sites", 1, MAX_SITES)
_CARS = _integer("cars", 0, MAX_SITES)
_VMAX = _integer("vmax", 1, MAX_VMAX)
_T_WAIT = _integer("t_wait", 0, MAX_T_WAIT)
_BOOTHS = _integer("booth count", 0, MAX_SITES)
_T_WAITS = _integers("t_wait", 0, MAX_T_WAIT, most=MAX_SITES)


def _rule(text: str) -> str:
    """An argparse type: the name of a rule of :data:`recurrence.rules.RULES`."""
    from recurrence.rules import RULES

    if text not in RULES:
        raise argparse.ArgumentTypeError(f"unknown rule {text!r} (known: {', '.join(sorted(RULES))})")
    return text


def _rules(text: str) -> tuple[str, ...]:
    """An argparse type: comma-separated rule names, each once."""
    names = tuple(_rule(x.strip()) for x in text.split(","))
    if len(set(names)) != len(names):
        raise argparse.ArgumentTypeError(f"a rule is given more than once in {text!r}")
    return names


def _waits_of(t_wait: tuple[int, ...]) -> int | tuple[int, ...]:
    """``--t-wait W`` as one integer, ``--t-wait W1,W2,...`` as one wait per booth."""
    return t_wait[0] if len(t_wait) == 1 else t_wait
_SEED = _integer("seed", 0, MAX_SEED)
_RING_SIZES = _integers("ring size", 1, MAX_SITES, empty=True)


def add_ring_arguments(parser: argparse.ArgumentParser, *, required: bool = True) -> None:
    """Add ``--sites``, ``--booths | --booth-sites``, ``--vmax``, ``--t-wait`` to ``parser``."""
    g = parser.add_argument_group("ring")
    g.add_argument("--sites", type=_SITES, required=required, metavar="N", help="number of sites N")
    booths = g.add_mutually_exclusive_group(required=required)
    booths.add_argument("--booths", type=_BOOTHS, metavar="K", help="K uniform booths at k*N/K (0: no booths)")
    booths.add_argument("--booth-sites", type=_integers("booth site", 0, MAX_SITES - 1, empty=True, most=MAX_SITES),
                        metavar="i,j,...", help="explicit booth sites (empty: no booths)")
    g.add_argument("--vmax", type=_VMAX, required=required, metavar="V", help=f"1 <= V_max <= {MAX_VMAX}")
    g.add_argument("--t-wait", type=_T_WAITS, metavar="W[,W2,...]",
                   help=f"0 <= t_wait <= {MAX_T_WAIT}: one for every booth, or one per booth in the order of "
                        "--booth-sites (of k*N/K for --booths); needed when the ring has booths")
    g.add_argument("--rule", type=_rule, default="tollbooth", metavar="NAME",
                   help="the rule T: tollbooth (the paper's, default) or fi (no green wave)")


def ring_from_args(args: argparse.Namespace) -> Ring:
    """The :class:`Ring` described by :func:`add_ring_arguments` options."""
    if args.t_wait is None and (args.booths or args.booth_sites):
        raise UsageError("the following arguments are required for a ring with booths: --t-wait")
    waits = 0 if args.t_wait is None else _waits_of(args.t_wait)  # no booth, nothing to wait for
    if args.booths is not None:
        return Ring.uniform(args.sites, args.booths, args.vmax, waits, args.rule)
    return Ring(args.sites, args.booth_sites, args.vmax, waits, args.rule)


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


def print_json(data: Any) -> None:
    """Print ``data`` as indented JSON."""
    print(json.dumps(data, indent=2))


# --- orbit -------------------------------------------------------------------------------------


def _add_orbit(sub: Any) -> None:
    p = sub.add_parser("orbit", help="evolve one state until its orbit closes; exact <V> on the cycle",
                       description="Evolve one state until its orbit closes and report the cycle exactly.")
    add_ring_arguments(p)
    state = p.add_mutually_exclusive_group(required=True)
    state.add_argument("--state", help="the state in text notation, e.g. 1100101[1]00")
    state.add_argument("--state-file", metavar="FILE",
                       help="read the state from a file (lines starting with # are skipped, the rest joined)")
    p.add_argument("--method", choices=("brent", "floyd"), default="brent",
                   help="cycle finding: Brent's or Floyd's algorithm (default brent), the same orbit")
    p.add_argument("--max-steps", type=_integer("max steps", None, MAX_STEPS), default=None, metavar="M",
                   help="stop when no cycle is found within M steps of T (default: 10^8 / N, "
                        "between 10^3 and 10^7: a few minutes)")
    add_resource_arguments(p)
    p.add_argument("--diagram", action="store_true", help="print the space-time diagram")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(handler=_run_orbit)


def _cycle_line(ring: Ring, cycle: Sequence[State], most: int = MAX_CYCLE_TEXT) -> str:
    """``cycle: s0 -> s1 -> ...``, the states in text notation up to ``most`` characters (at least one
    state), then how many were left out and how to see them all.

    >>> ring = Ring(4, (), 1, 0)
    >>> cycle = [State.from_cars(4, [x]) for x in range(4)]
    >>> _cycle_line(ring, cycle)
    'cycle: 1000 -> 0100 -> 0010 -> 0001'
    >>> _cycle_line(ring, cycle, most=16)
    'cycle: 1000 -> 0100 -> ... (2 of the 4 cycle states not shown; --json prints every one)'
    """
    shown: list[str] = []
    length = 0
    for s in cycle:
        text = format_state(ring, s)
        if shown and length + len(text) + 4 > most:
            break
        shown.append(text)
        length += len(text) + 4
    line = "cycle: " + " -> ".join(shown)
    left = len(cycle) - len(shown)
    if left:
        line += f" -> ... ({left:,} of the {len(cycle):,} cycle states not shown; --json prints every one)"
    return line


def _state_text(args: argparse.Namespace) -> str:
    """``--state``, or the state of ``--state-file`` (a witness file of ``verify --sampled``, or a folded state)."""
    if args.state_file is None:
        return str(args.state)
    lines = [line.strip() for line in _read_text(args.state_file).splitlines()]
    text = "".join(line for line in lines if line and not line.startswith("#"))
    if not text:
        raise UsageError(f"{args.state_file} holds no state")
    return text


def _run_orbit(args: argparse.Namespace) -> int:
    from recurrence.orbits import analyze_orbit, default_orbit_steps, spacetime_diagram

    ring = ring_from_args(args)
    max_steps = default_orbit_steps(ring) if args.max_steps is None else args.max_steps
    if max_steps < 1:
        raise UsageError(f"--max-steps must be at least 1, got {max_steps}")
    costs.check_time(costs.orbit_estimate(ring, max_steps), args.max_time)
    orbit = analyze_orbit(ring, parse_state(ring, _state_text(args)), args.method, max_steps=max_steps,
                          max_memory=args.max_memory, progress=False if args.quiet else None)
    theorem = ring_theorem_speed(ring, orbit.cars)
    prediction = predictions.describe(ring, orbit.cars)
    throughput = {str(b): exact(v) for b, v in orbit.booth_throughput.items()}
    if args.json:
        data = {
            "ring": ring_to_dict(ring),
            "transient": orbit.transient, "period": orbit.period, "cars": orbit.cars,
            "density": exact(orbit.density), "mean_speed": exact(orbit.mean_speed),
            "flux": exact(orbit.flux), "theorem": exact(theorem),
            "prediction": predictions.prediction_dict(ring, orbit.cars), "booth_throughput": throughput,
            "cycle": [format_state(ring, s) for s in orbit.cycle],
        }
        if args.diagram:
            data["diagram"] = spacetime_diagram(orbit).splitlines()
        print_json(data)
        return 0
    print(f"ring: {ring_words(ring)}")
    print(f"cars n = {orbit.cars}, density rho = {orbit.density}")
    print(f"transient mu = {orbit.transient}, period lambda = {orbit.period}")
    print(f"<V> = {exact(orbit.mean_speed)}, flux J = {exact(orbit.flux)}")
    print(prediction)
    print("booth throughput (cars per timestep): "
          + ", ".join(f"{b}: {v}" for b, v in throughput.items()))
    print(_cycle_line(ring, orbit.cycle))
    if args.diagram:
        print(spacetime_diagram(orbit))
    return 0


# --- theorem -----------------------------------------------------------------------------------


def _add_theorem(sub: Any) -> None:
    p = sub.add_parser("theorem", help="Theorem 1: case, critical densities, exact <V>",
                       description="Evaluate Theorem 1 of the paper exactly.")
    p.add_argument("--vmax", type=_VMAX, required=True, metavar="V", help="V_max, at least 1")
    p.add_argument("--t-wait", type=_T_WAIT, required=True, metavar="W",
                   help="t_wait, at least 0 (one wait for every booth)")
    p.add_argument("--booth-density", type=_fraction("booth density"), metavar="P/Q", help="d_booth = 1/L")
    p.add_argument("--sites", type=_SITES, metavar="N", help="with --booths: d_booth = K/N")
    p.add_argument("--booths", type=_integer("booth count", 1, MAX_SITES), metavar="K",
                   help="the number K of booths, with --sites N (d_booth = K/N)")
    p.add_argument("--density", type=_fraction("density"), metavar="P/Q", help="evaluate <V> at this density")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(handler=_run_theorem)


def _booth_density(args: argparse.Namespace) -> Fraction:
    if args.booth_density is not None:
        if args.sites is not None or args.booths is not None:
            raise UsageError("give either --booth-density or --sites with --booths, not both")
        return Fraction(args.booth_density)
    if args.sites is None or args.booths is None:
        raise UsageError("give --booth-density P/Q, or --sites N with --booths K")
    return Ring.uniform(args.sites, args.booths, args.vmax, args.t_wait).booth_density


def _run_theorem(args: argparse.Namespace) -> int:
    d = _booth_density(args)
    case = theorem_case(args.vmax, args.t_wait, d)
    crit = critical_densities(args.vmax, args.t_wait, d)
    rho: Fraction | None = args.density
    speed = mean_speed(rho, args.vmax, args.t_wait, d) if rho is not None else None
    if args.json:
        data: dict[str, Any] = {"case": case, "critical_densities": {k: exact(v) for k, v in crit.items()}}
        if rho is not None:
            data["density"] = exact(rho)
            data["regime"] = regime(rho, args.vmax, args.t_wait, d).name
            data["mean_speed"] = exact(speed)
        print_json(data)
        return 0
    print(f"case ({case}): {_case_text(case)}")
    for name, value in crit.items():
        print(f"  {name} = {value}")
    print("regimes:")
    for r in regimes(args.vmax, args.t_wait, d):
        interval = "rho = 1" if r.lower == r.upper else (
            f"{r.lower} < rho {'<' if r.upper_open else '<='} {r.upper}")
        print(f"  {r.name}  {interval:<19}  <V> = {r.formula}")
    if rho is not None:
        print(f"at rho = {rho}: regime {regime(rho, args.vmax, args.t_wait, d).name}, <V> = {speed}")
    return 0


def _case_text(case: str) -> str:
    return {"a": "t_wait = 0", "b": "t_wait > 0 and 1/d = 1 mod V_max",
            "c": "t_wait > 0 and 1/d != 1 mod V_max"}[case]


# --- states ------------------------------------------------------------------------------------


_SIZE = re.compile(r"\s*([0-9]{1,15}(?:\.[0-9]{0,15})?|\.[0-9]{1,15})\s*([KMGT]?)(?:I?B)?\s*", re.ASCII | re.IGNORECASE)


def _memory(text: str) -> int:
    """``"3G"``, ``"500M"``, ``"64K"``, ``"1.5GiB"`` or a byte count: above 0, at most 1 PiB.

    >>> _memory("1.5G") == 3 * 2**29, _memory("4096")
    (True, 4096)
    >>> _memory("infG")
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


def _duration(text: str) -> int:
    """``"90"``, ``"90s"``, ``"10m"``, ``"2h"`` or ``"1d"``: seconds, at least 1, at most
    :data:`recurrence.costs.MAX_TIME`.

    >>> _duration("10m"), _duration("2h"), _duration("45")
    (600, 7200, 45)
    >>> _duration("soon")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: expected a duration like 90s, 10m or 2h, got 'soon'
    """
    from recurrence.costs import MAX_TIME

    m = _DURATION.fullmatch(text)
    if m is None:
        raise argparse.ArgumentTypeError(f"expected a duration like 90s, 10m or 2h, got {text!r}")
    unit = {"": 1, "s": 1, "m": 60, "min": 60, "h": 3600, "d": 86400}[(m.group(2) or "").lower()]
    seconds = int(m.group(1)) * unit
    if not 0 < seconds <= MAX_TIME:
        raise argparse.ArgumentTypeError(f"the duration must be above 0 and at most {MAX_TIME:,} s, got {text!r}")
    return seconds


def add_resource_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--max-memory``, ``--max-time`` and ``--quiet``."""
    parser.add_argument("--max-memory", type=_memory, metavar="SIZE",
                        help="refuse runs estimated above this (default: 80%% of available memory)")
    parser.add_argument("--max-time", type=_duration, metavar="TIME",
                        help=f"refuse runs estimated above this, e.g. 90s, 20m, 3h (default: "
                             f"{costs.format_seconds(Fraction(costs.DEFAULT_MAX_TIME))}; the estimate is printed "
                             "before a long run starts)")
    parser.add_argument("--quiet", action="store_true", help="no progress bars")


def add_symmetry_argument(parser: argparse.ArgumentParser) -> None:
    """Add ``--no-symmetry``: explore every state instead of the rotation classes."""
    parser.add_argument("--no-symmetry", action="store_true",
                        help="explore every state, not the rotation classes of a ring its rotations map to "
                             "itself (same results, more time and memory)")


def _add_states(sub: Any) -> None:
    p = sub.add_parser("states", help="the whole state space S(N, n): cascade, attractors, basins",
                       description="Enumerate S(N, n), apply T to all of it and analyse the state graph.")
    add_ring_arguments(p)
    p.add_argument("--cars", type=_CARS, required=True, metavar="n", help="the number of cars n")
    add_resource_arguments(p)
    p.add_argument("--jobs", type=_jobs, default=usable_cpus(), metavar="J",
                   help="processes building the successor table, at most the processors this process "
                        "may use (default: all of them)")
    add_symmetry_argument(p)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(handler=_run_states)


def _run_states(args: argparse.Namespace) -> int:
    from recurrence.statespace import analyze_state_space
    ring = ring_from_args(args)
    _check_explore_time(args, [(ring, args.cars)], not args.no_symmetry)
    ss = analyze_state_space(ring, args.cars, max_memory=args.max_memory,
                             progress=False if args.quiet else None, jobs=args.jobs, symmetry=not args.no_symmetry)
    if args.json:
        print_json(_states_json(ss))
        return 0
    _print_states(ring, ss)
    return 0


def _check_explore_time(args: argparse.Namespace, cases: list[tuple[Ring, int]], symmetry: bool) -> None:
    """Refuse the exploration of ``cases`` above ``--max-time``; print its estimate when it is long."""
    if cases:
        estimate = costs.check_time(costs.explore_estimate(cases, symmetry), args.max_time)
        costs.announce(estimate, False if args.quiet else None)


def _print_states(ring: Ring, ss: StateSpace) -> None:
    print(f"ring: {ring_words(ring)}; n = {ss.cars} cars, rho = {ss.density}")
    print(f"|S| = {ss.size:,}")
    print("image cascade |T^k(S)|: " + ", ".join(f"{x:,}" for x in ss.image_sizes))
    print(f"Garden-of-Eden states: {ss.garden_of_eden:,}; recurrent states: {ss.recurrent:,}; "
          f"max transient: {ss.max_transient}")
    classes = ss.attractor_classes()
    print(f"attractors: {len(ss.attractors)}, {len(classes)} up to rotation "
          "(x k: k attractors, rotations of each other, each with this period, <V> and basin)")
    print(f"  {'#':>4}  {'period':>6}  {'<V>':>8}  {'basin':>12}  {'share':>8}  {'x':>4}  state")
    for i, (a, k) in enumerate(classes[:40]):
        share = Fraction(a.basin_size, ss.size)
        print(f"  {i:>4}  {a.period:>6}  {exact(a.mean_speed) or '-':>8}  {a.basin_size:>12,}  "
              f"{float(share):>8.2%}  {k:>4}  {format_state(ring, a.state)}")
    if len(classes) > 40:
        print(f"  ... {len(classes) - 40} more (use --json for all)")
    print("in-degree histogram: " + ", ".join(f"{k}: {v:,}" for k, v in ss.in_degree_histogram.items()))
    print(f"ensemble <V> = {exact(ss.ensemble_mean_speed) or '-'}; {predictions.describe(ring, ss.cars)}")


def _states_json(ss: StateSpace) -> dict[str, Any]:
    return {
        "ring": ring_to_dict(ss.ring),
        "cars": ss.cars,
        "states": ss.size,
        "image_sizes": list(ss.image_sizes),
        "garden_of_eden": ss.garden_of_eden,
        "recurrent": ss.recurrent,
        "attractor_count": len(ss.attractors),
        "attractors": [
            {"period": a.period, "mean_speed": exact(a.mean_speed), "basin_size": a.basin_size,
             "rotations": k, "state": format_state(ss.ring, a.state)}
            for a, k in ss.attractor_classes()
        ],
        "max_transient": ss.max_transient,
        "in_degree_histogram": {str(k): v for k, v in ss.in_degree_histogram.items()},
        "transient_histogram": {str(k): v for k, v in ss.transient_histogram.items()},
        "ensemble_mean_speed": exact(ss.ensemble_mean_speed),
        "theorem": exact(ring_theorem_speed(ss.ring, ss.cars)),
        "prediction": predictions.prediction_dict(ss.ring, ss.cars),
    }


# --- plot --------------------------------------------------------------------------------------

_PLOT_FORMATS = ("png", "svg", "pdf")


def _add_plot(sub: Any) -> None:
    p = sub.add_parser(
        "plot", help="draw a figure (fig1, diagram, spacetime, cascade, basins) to PNG, SVG or PDF",
        description="Draw a figure; the format follows the extension of -o FILE (.png, .svg, .pdf). "
                    "Needs matplotlib: pip install recurrence[plot].")
    figures = p.add_subparsers(dest="figure", required=True, parser_class=_Parser)

    def add(name: str, help_text: str) -> argparse.ArgumentParser:
        q: argparse.ArgumentParser = figures.add_parser(name, help=help_text, description=help_text)
        q.add_argument("-o", "--output", required=True, metavar="FILE",
                       help="output file: .png, .svg or .pdf")
        q.add_argument("--dpi", type=_integer("dpi", None, 10_000), default=150,
                       help=f"resolution of a PNG (default 150; at most {MAX_PIXELS:,} pixels in all)")
        size = q.add_mutually_exclusive_group()
        size.add_argument("--width", type=_figure_width, metavar="SIZE",
                          help="print width, e.g. 3.4in, 7in, 17.8cm, 85mm: the figure is drawn at that size "
                               "with fonts of at least 7 pt (default: an on-screen size)")
        size.add_argument("--preset", type=_figure_width, metavar="NAME", dest="width",
                          help="a journal column width: one-column (3.4 in) or two-column (7 in)")
        q.add_argument("--no-title", action="store_true",
                       help="leave out the figure's title (for a caption underneath instead)")
        return q

    def add_points(q: argparse.ArgumentParser, sites: str, sample_sites: str) -> None:
        q.add_argument("--sites", type=_RING_SIZES, default=_RING_SIZES(sites) if sites else None,
                       metavar="N,...",
                       help=f"ring sizes analysed exhaustively: every attractor and the ensemble "
                            f"mean; car counts with more than 10^6 states are sampled instead "
                            f"(default {sites or 'L and 2L, L = 1/d_booth'})")
        q.add_argument("--sample-sites", type=_RING_SIZES, default=_RING_SIZES(sample_sites),
                       metavar="N,...", help=f"ring sizes sampled with random states "
                                             f"(default {sample_sites or 'none'})")
        q.add_argument("--samples", type=_integer("samples", None, MAX_SAMPLES), default=3, metavar="M",
                       help="random states per car count on sampled rings (default 3)")
        q.add_argument("--seed", type=_SEED, default=0,
                       help="seed of the random states of sampled rings, as for recurrence ensemble (default 0)")
        q.add_argument("--quiet", action="store_true", help="no progress bar")

    q = add("fig1", "the paper's Fig. 1: <V> against rho in its three cases, with exact ring points "
                    "(about 15 s with the defaults; the README's docs/fig1.png)")
    add_points(q, "10,20", "50")
    q = add("diagram", "fundamental diagram <V>(rho) and J(rho) of Theorem 1 with exact ring points")
    q.add_argument("--vmax", type=_VMAX, required=True, metavar="V", help="V_max, at least 1")
    q.add_argument("--t-wait", type=_T_WAIT, required=True, metavar="W",
                   help="t_wait, at least 0 (one wait for every booth)")
    q.add_argument("--booth-density", required=True, metavar="P/Q", help="d_booth = 1/L")
    q.add_argument("--quantity", choices=("both", "speed", "flux"), default="both",
                   help="draw <V>(rho), J(rho) or both (default both)")
    add_points(q, "", "")
    q.add_argument("--max-memory", type=_memory, metavar="SIZE",
                   help="refuse runs estimated above this (default: 80%% of available memory)")
    q = add("spacetime", "space-time diagram of the orbit of one state")
    add_ring_arguments(q)
    q.add_argument("--state", required=True, help="the initial state in text notation")
    q.add_argument("--periods", type=_integer("periods", None, 10**6), default=2,
                   help="periods of the cycle shown (default 2)")
    q = add("cascade", "the image cascade |T^k(S)| against k, one line per car count")
    add_ring_arguments(q)
    q.add_argument("--cars", type=_integers("cars", 0, MAX_SITES), metavar="n,...",
                   help="car counts (default 1..N-1)")
    q.add_argument("--max-memory", type=_memory, metavar="SIZE",
                   help="refuse runs estimated above this (default: 80%% of available memory)")
    q = add("basins", "the state graph of a tiny ring: attractor cycles, transient trees, "
                      "Garden-of-Eden leaves")
    add_ring_arguments(q)
    q.add_argument("--cars", type=_CARS, required=True, metavar="n", help="the number of cars n")
    q.add_argument("--part", type=_part, default="all", help="all, recurrent, or an attractor index")
    q.add_argument("--labels", action=argparse.BooleanOptionalAction, default=None,
                   help="write state labels (default: for at most 30 states, when no two overlap)")
    p.set_defaults(handler=_run_plot)


def _run_plot(args: argparse.Namespace) -> int:
    fig = _plot_figure(args)
    return _save_figure(fig, args)


def _plot_figure(args: argparse.Namespace) -> Any:
    """The figure asked for, after checking the output format, the options and matplotlib."""
    suffix = args.output.rsplit(".", 1)[-1].lower() if "." in args.output else ""
    if suffix not in _PLOT_FORMATS:
        raise UsageError(f"cannot tell the format of {args.output!r}: end it in .png, .svg or .pdf")
    if args.dpi < 1:
        raise UsageError(f"--dpi must be at least 1, got {args.dpi}")
    check_output(args.output, "")
    try:
        import matplotlib

        matplotlib.use("Agg")
        from recurrence import plots
    except ImportError:
        raise UsageError("plotting needs matplotlib: pip install recurrence[plot]") from None
    if getattr(args, "samples", 1) < 1:
        raise UsageError(f"--samples must be at least 1, got {args.samples}")
    look: dict[str, Any] = {"width": args.width, **({"title": None} if args.no_title else {})}
    if args.figure == "fig1":
        return plots.figure1(sites=args.sites, sample_sites=args.sample_sites, samples=args.samples,
                             seed=args.seed, progress=False if args.quiet else None, **look)
    if args.figure == "diagram":
        d = _density(args.booth_density, "booth density")
        points = plots.diagram_points(args.vmax, args.t_wait, d, sites=args.sites, sample_sites=args.sample_sites,
                                      samples=args.samples, seed=args.seed, max_memory=args.max_memory,
                                      progress=False if args.quiet else None)
        return plots.fundamental_diagram(args.vmax, args.t_wait, d, points, quantity=args.quantity, **look)
    ring = ring_from_args(args)
    if args.figure == "spacetime":
        from recurrence.orbits import analyze_orbit

        return plots.spacetime(analyze_orbit(ring, parse_state(ring, args.state)), periods=args.periods, **look)
    if args.figure == "cascade":
        from recurrence.statespace import analyze_state_space, check_sectors

        cars = list(args.cars if args.cars is not None else range(1, ring.sites))
        check_sectors(ring, cars, args.max_memory)  # the whole run, before any sector is built
        return plots.image_cascade([analyze_state_space(ring, n, max_memory=args.max_memory) for n in cars],
                                   **look)
    part: str | int = args.part
    return plots.basins(ring, args.cars, part=part, labels=args.labels, **look)


def _save_figure(fig: Any, args: argparse.Namespace) -> int:
    _check_pixels(fig, args.dpi)
    suffix = args.output.rsplit(".", 1)[-1].lower()
    try:
        fig.savefig(args.output, format=suffix, dpi=args.dpi)
    except OSError as exc:
        raise UsageError(f"cannot write {args.output}: {exc.strerror or exc}") from None
    print(f"wrote {args.output}")
    return 0


def _figure_width(text: str) -> float:
    """A print width in inches (``7in``, ``17.8cm``, ``85mm``, ``504pt``) or a column preset.

    >>> _figure_width("one-column"), _figure_width("17.78cm")
    (3.4, 7.0)
    """
    from recurrence.plots.style import figure_width

    try:
        return figure_width(text)
    except ModelError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _part(text: str) -> str | int:
    """``all``, ``recurrent`` or an attractor index (ASCII digits)."""
    if text in ("all", "recurrent"):
        return text
    if _INTEGER.fullmatch(text) is None:
        raise argparse.ArgumentTypeError(f"expected all, recurrent or an attractor index, got {text!r}")
    return _read_int(text, "attractor index", 0, 10**9)


def _check_pixels(fig: Any, dpi: int) -> None:
    """Refuse to draw ``fig`` at ``dpi`` with more than :data:`MAX_PIXELS` pixels."""
    width, height = (round(float(x) * dpi) for x in fig.get_size_inches())
    if width * height > MAX_PIXELS:
        raise UsageError(f"--dpi {dpi} would draw {width:,} x {height:,} pixels, more than {MAX_PIXELS:,}; "
                         f"use a smaller --dpi")


# --- ensemble ----------------------------------------------------------------------------------


def _add_ensemble(sub: Any) -> None:
    p = sub.add_parser("ensemble", help="exact orbits of many random states of a large ring",
                       description="Evolve many states of one ring together until every orbit closes; "
                                   "report the attractor speeds, mu and lambda beside Theorem 1.")
    add_ring_arguments(p)
    cars = p.add_mutually_exclusive_group(required=True)
    cars.add_argument("--cars", type=_CARS, metavar="n", help="number of cars")
    cars.add_argument("--density", type=_fraction("density"), metavar="P/Q",
                      help="density rho; rho*N must be an integer")
    cars.add_argument("--states-file", type=_path, metavar="PATH", help="initial states, one per line")
    p.add_argument("--samples", type=_integer("samples", None, MAX_SAMPLES), default=16, metavar="K",
                   help="random states (default 16)")
    p.add_argument("--seed", type=_SEED, default=0, metavar="S", help="random seed (default 0)")
    p.add_argument("--weighting", choices=("state", "placement"), default="state",
                   help="uniform over S(N, n) (default) or uniform placements with uniform waits")
    p.add_argument("--max-steps", type=_integer("max steps", None, MAX_STEPS), default=None, metavar="M",
                   help="rows not closed within M steps are reported open (default 10^6, or fewer on "
                        "large batches: about 4*10^9 car-steps in all, a few minutes)")
    p.add_argument("--scan", type=_integers("ring size", 1, MAX_SITES), metavar="N1,N2,...",
                   help="finite-size scan: these ring sizes at the ring's d_booth and the density")
    p.add_argument("--witnesses", type=_integer("witnesses", None, 10**6), default=3, metavar="W",
                   help="show up to W open or disagreeing rows with their states (default 3)")
    add_resource_arguments(p)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(handler=_run_ensemble)


def _run_ensemble(args: argparse.Namespace) -> int:
    from recurrence import ensemble as ens

    ring, progress = ring_from_args(args), False if args.quiet else None
    if args.samples < 1 or args.witnesses < 0 or (args.max_steps is not None and args.max_steps < 1):
        raise UsageError("--samples and --max-steps must be at least 1, --witnesses at least 0")
    opts: dict[str, Any] = {"max_steps": args.max_steps, "max_memory": args.max_memory,
                            "progress": progress}
    if args.scan is not None:
        if not ring.booths:
            raise UsageError("--scan needs at least one booth: it grows N at a fixed booth spacing N/K")
        if not ring.is_uniform or not ring.equal_waits or args.states_file is not None:
            raise UsageError("--scan needs uniform booths (--booths), one t_wait and --cars or --density")
        if args.max_steps is None:
            largest = max(args.scan, default=ring.sites)
            opts["max_steps"] = ens.default_ensemble_steps(int(_ensemble_density(args) * largest), args.samples)
        rho = _ensemble_density(args)
        _check_ensemble_time(args, args.samples, sum(int(rho * n) for n in set(args.scan)), opts["max_steps"])
        scan = ens.finite_size_scan(args.scan, spacing=ring.sites // len(ring.booths),
                                    vmax=ring.vmax, t_wait=ring.t_wait, density=_ensemble_density(args),
                                    samples=args.samples, seed=args.seed, weighting=args.weighting,
                                    rule=ring.rule, **opts)
        if args.json:
            print_json({"scan": [r.summary_dict(args.witnesses) for r in scan]})
        else:
            print(ens.format_scan(scan))
        return 0
    if args.states_file is not None:
        states = ens.parse_states(ring, _read_text(args.states_file), source=args.states_file)
        if args.max_steps is None:
            opts["max_steps"] = ens.default_ensemble_steps(max((s.n_cars for s in states), default=0),
                                                      len(states))
        _check_ensemble_time(args, len(states), max((s.n_cars for s in states), default=0), opts["max_steps"])
        res = ens.states_ensemble(ring, states, **opts)
    else:
        cars = int(_ensemble_density(args) * ring.sites)
        if args.max_steps is None:
            opts["max_steps"] = ens.default_ensemble_steps(cars, args.samples)
        _check_ensemble_time(args, args.samples, cars, opts["max_steps"])
        res = ens.random_ensemble(ring, cars, args.samples, seed=args.seed,
                                  weighting=args.weighting, **opts)
    print_json(res.summary_dict(args.witnesses)) if args.json else print(
        ens.format_ensemble(res, witnesses=args.witnesses))
    return 0


def _check_ensemble_time(args: argparse.Namespace, rows: int, cars: int, steps: int) -> None:
    """Refuse ``rows`` orbits of ``cars`` cars for up to ``steps`` steps above ``--max-time``; print the
    estimate (an upper bound: rows that close stop early) when it is long."""
    estimate = costs.check_time(costs.ensemble_estimate(rows, cars, steps), args.max_time)
    costs.announce(estimate, False if args.quiet else None)


def _ensemble_density(args: argparse.Namespace) -> Fraction:
    if args.density is None:
        if not 0 <= args.cars <= args.sites:
            raise UsageError(f"--cars must be between 0 and the {args.sites} sites, got {args.cars}")
        return Fraction(args.cars, args.sites)
    rho = Fraction(args.density)
    if not 0 <= rho <= 1 or (rho * args.sites).denominator != 1:
        raise UsageError(f"density {rho} does not give a whole number of cars on {args.sites} sites")
    return rho


def _read_text(path: str) -> str:
    """The UTF-8 text of ``path``, at most :data:`MAX_INPUT` characters."""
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


# --- verify ------------------------------------------------------------------------------------


def _range_list(name: str, minimum: int | None, maximum: int) -> Callable[[str], tuple[int, ...]]:
    """An argparse type: ``"1-4"``, ``"0,2,3"`` or a mix, each within ``minimum … maximum``, at most
    :data:`MAX_LIST` values in all.

    >>> _range_list("vmax", 1, 10)("1-3,7")
    (1, 2, 3, 7)
    >>> _range_list("vmax", 1, 10**6)("1-1000000")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: expected at most 1000 values of vmax, got 1000000
    """
    def parse(text: str) -> tuple[int, ...]:
        spans = []
        for part in text.split(","):
            lo, dash, hi = part.strip().partition("-")
            if _INTEGER.fullmatch(lo) is None or (dash and _INTEGER.fullmatch(hi) is None):
                raise argparse.ArgumentTypeError(f"expected integers like 1-4 or 0,2,3, got {text!r}")
            first = _read_int(lo, name, minimum, maximum)
            last = _read_int(hi, name, minimum, maximum) if dash else first
            if last < first:
                raise argparse.ArgumentTypeError(f"expected integers like 1-4 or 0,2,3, got {text!r} "
                                                 f"(the range {part.strip()} is empty)")
            spans.append((first, last))
        count = sum(last - first + 1 for first, last in spans)
        if count > MAX_LIST:
            raise argparse.ArgumentTypeError(f"expected at most {MAX_LIST} values of {name}, got {count}")
        return tuple(sorted({x for first, last in spans for x in range(first, last + 1)}))

    parse.__name__ = name
    return parse


def _add_verify(sub: Any) -> None:
    p = sub.add_parser("verify", help="check every claim of the paper over a grid of rings, with witnesses",
                       description="Check Theorem 1 and every lemma and proposition of the paper (or claims "
                                   "of your own, --claims-from) on every ring of a grid. Exit codes: 0 every "
                                   "claim was checked on every case and held (--sampled: has no "
                                   "counterexample); 1 a claim failed (refuted) or could not be checked "
                                   "(unchecked); 2 bad input; 3 no claim failed but cases were left out "
                                   "(incomplete: sectors above --max-states skipped, sampled orbits not "
                                   "closed within --max-steps); 130 interrupted.")
    p.add_argument("--max-sites", type=_integer("max sites", None, MAX_SITES), default=None, metavar="N",
                   help="largest ring (default 12)")
    p.add_argument("--min-sites", type=_integer("min sites", None, MAX_SITES), default=1, metavar="N",
                   help="smallest ring (default 1)")
    p.add_argument("--vmax", type=_range_list("vmax", None, MAX_VMAX), default=(1, 2, 3, 4), metavar="LIST",
                   help="default 1-4")
    p.add_argument("--t-wait", type=_range_list("t_wait", None, MAX_T_WAIT), default=(0, 1, 2, 3), metavar="LIST",
                   help="default 0-3")
    p.add_argument("--max-states", type=_integer("max states", None, 2**62), default=None, metavar="M",
                   help="skip sectors S(N, n) larger than this (default 1000000000)")
    p.add_argument("--quick", action="store_true", help="a grid of seconds: N <= 7, every sector (<= 30000 states)")
    p.add_argument("--rule", type=_rule, default=None, metavar="NAME",
                   help="the rule of every ring of the grid (default tollbooth, the paper's; a claim speaks "
                        "of the rules it declares and is unchecked on the others)")
    p.add_argument("--claims", metavar="NAMES",
                   help="comma-separated claims to compute, 'all' for every built-in one (default: every "
                        "built-in claim, or every claim of --claims-from); --list-claims names the built-in ones")
    p.add_argument("--claims-from", action="append", default=[], metavar="FILE.py",
                   help="load every Claim defined at module level in this Python file (repeatable)")
    p.add_argument("--list-claims", action="store_true",
                   help="print every claim's name, the sentence it checks and its precise form, then exit")
    p.add_argument("--jobs", type=_jobs, default=usable_cpus(), metavar="J",
                   help="worker processes, at most the processors this process may use (default: all)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="run the rings on this Dask scheduler")
    p.add_argument("--store", type=_path, metavar="FILE", help=f"results database (default {default_store_path()})")
    p.add_argument("--from-store", action="store_true", help="report stored results, compute nothing")
    p.add_argument("--prune", action="store_true", help="remove the store's rows of the claims of the run that no "
                   "current fingerprint reads (results of earlier code), say how many, compute nothing")
    p.add_argument("--report", metavar="FILE", help="also write the verdicts as Markdown")
    p.add_argument("--all-sizes", action="store_true", help="decide the claims stated as patterns for every "
                   "ring size of each family (--spacing, --vmax, --t-wait): proved / fails / unknown")
    add_symmetry_argument(p)
    p.add_argument("--json", action="store_true", help="print JSON")
    add_resource_arguments(p)
    _add_sampled_arguments(p)
    p.set_defaults(handler=_run_verify)


_EXHAUSTIVE_ONLY = ("max_sites", "max_states")
_SAMPLED_ONLY = ("sites", "spacing", "samples", "seed", "density", "max_steps")


def _add_sampled_arguments(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("sampled", "large rings: random states evolved to their exact cycles (--sampled)")
    g.add_argument("--sampled", action="store_true",
                   help="check the claims on the attractors reached from random states of large uniform rings")
    g.add_argument("--sites", type=_range_list("sites", 1, MAX_SITES), metavar="LIST",
                   help="ring sizes N (default 100,1000)")
    g.add_argument("--spacing", type=_range_list("spacing", 1, MAX_SITES), metavar="LIST",
                   help="booth spacings L = N/K (default 3,5,10)")
    g.add_argument("--samples", type=_integer("samples", 1, 10**6), metavar="K",
                   help="random states per (ring, n) (default 32)")
    g.add_argument("--seed", type=_integer("seed", 0, 2**63 - 1), metavar="S",
                   help="seed; each case derives its own (default 0)")
    g.add_argument("--density", metavar="LIST",
                   help="densities P/Q,... (default: the lowest, middle and highest n of each piece of Theorem 1)")
    g.add_argument("--max-steps", type=_integer("max steps", 1, 10**12), metavar="M",
                   help="orbits not closed within M steps are not examined (default 10^6)")


def _sampled_grid(args: argparse.Namespace) -> Any:
    from recurrence.sampled import SampledGrid

    for name in _EXHAUSTIVE_ONLY:
        if getattr(args, name) is not None:
            raise UsageError(f"--{name.replace('_', '-')} is for the exhaustive sweep, not --sampled")
    if args.quick or args.min_sites != 1:
        raise UsageError("--quick and --min-sites are for the exhaustive sweep, not --sampled")
    densities = None if args.density is None else tuple(
        parse_fraction(d.strip(), "density") for d in args.density.split(",") if d.strip())
    return SampledGrid(args.sites or (100, 1000), args.spacing or (3, 5, 10), args.vmax, args.t_wait,
                       32 if args.samples is None else args.samples, 0 if args.seed is None else args.seed,
                       densities, 10**6 if args.max_steps is None else args.max_steps, args.rule or "tollbooth")


def _grid(args: argparse.Namespace) -> Grid:
    from recurrence.sweep import MAX_STATES, Grid
    max_sites = args.max_sites if args.max_sites is not None else (7 if args.quick else 12)
    max_states = args.max_states if args.max_states is not None else (30_000 if args.quick else MAX_STATES)
    return Grid(max_sites, args.min_sites, args.vmax, args.t_wait, max_states, args.rule or "tollbooth")


def _chosen_claims(args: argparse.Namespace) -> tuple[Claim, ...]:
    from recurrence.claims import load_claims, resolve_claims
    files = list({str(Path(p).resolve()): p for p in args.claims_from}.values())  # each file once
    extra = [c for path in files for c in load_claims(path)]
    names = None if args.claims is None else [n.strip() for n in args.claims.split(",")]
    if names is not None and not all(names):
        raise UsageError(f"--claims expects comma-separated claim names, got {args.claims!r} (an empty item)")
    return resolve_claims(names, extra)


def _run_verify(args: argparse.Namespace) -> int:
    if args.list_claims:
        return _list_claims(_chosen_claims(args))
    if args.prune:
        return _prune(args)
    if args.all_sizes:
        from recurrence.allsizes.cli import run_all_sizes

        return run_all_sizes(args, _chosen_claims(args))
    return _emit_verdicts(args, _compute_verdicts(args))


def _prune(args: argparse.Namespace) -> int:
    from recurrence.prune import prune

    if args.from_store or args.report:
        raise UsageError("--prune changes the store and reports nothing: not with --from-store or --report")
    from recurrence.claims import CLAIMS

    path = Path(args.store) if args.store is not None else default_store_path()
    if not path.exists():
        raise UsageError(f"there is no results store at {path}")
    claims = {**CLAIMS, **{c.name: c for c in _chosen_claims(args)}}  # every built-in claim, and those given
    with ResultStore(path) as store:
        done = prune(store, claims.values())
    print(done.to_json() if args.json else done.line())
    return 0


def _compute_verdicts(args: argparse.Namespace) -> Verdicts:
    from recurrence.sweep import verify
    if not args.sampled and any(getattr(args, name) is not None for name in _SAMPLED_ONLY):
        raise UsageError("--sites, --spacing, --samples, --seed, --density and --max-steps need --sampled")
    grid, claims = _sampled_grid(args) if args.sampled else _grid(args), _chosen_claims(args)
    path = Path(args.store) if args.store is not None else default_store_path()
    check_name(path, "--store", "open")  # its directory is made when missing
    if args.report is not None:
        check_name(args.report, "--report", "write")
    _check_outputs(path, args.report, args.claims_from)  # the store's and the claims' own words first
    if args.report is not None:
        check_output(args.report, "--report")
    if args.sampled and not args.from_store:
        from recurrence.report import check_witness_folder
        check_witness_folder(path.parent / "witnesses")
    run: Callable[..., Verdicts] = functools.partial(verify, symmetry=not args.no_symmetry, max_time=args.max_time)
    if args.sampled:
        if args.max_time is not None:
            raise UsageError("--max-time is for the exhaustive sweep: a --sampled run is bounded by --max-steps")
        from recurrence.sampled import verify_sampled as run
    with ResultStore(path, readonly=args.from_store) as store:
        return run(grid, claims, store=store, jobs=args.jobs, scheduler=args.scheduler,
                   max_memory=args.max_memory, progress=False if args.quiet else None,
                   from_store=args.from_store)


def _check_outputs(store: Path, report: str | None, inputs: Sequence[str]) -> None:
    """Refuse, before anything is computed or written, a report that would overwrite the store, a claims file
    or a module loaded (asked again before the report is written: a check may import a helper as it runs),
    and a store that is a claims file or a module loaded (an empty file would be taken for an empty store)."""
    from recurrence.claims import loaded_sources

    code = next((p for p in loaded_sources(inputs) if _same_file(store, p)), None)
    if code is not None:
        raise UsageError(f"--store {store} would overwrite {code}, Python code beside a claims file or "
                         "loaded by this run")
    if report is None:
        return
    target = Path(report)
    if report == "" or target.is_dir():
        raise UsageError(f"--report needs a file name, got {report!r}")
    if any(_same_file(target, g) for g in store_files(store)):
        raise UsageError(f"--report {report} would overwrite the results store {store}")
    if any(_same_file(target, Path(i)) for i in inputs):
        raise UsageError(f"--report {report} would overwrite the claims file it reads")
    code = next((p for p in loaded_sources(inputs) if _same_file(target, p)), None)
    if code is not None:  # a helper module of a claims file, or any other code this run has loaded
        raise UsageError(f"--report {report} would overwrite {code}, Python code beside a claims file or "
                         "loaded by this run")
    if not target.resolve().parent.is_dir():
        raise UsageError(f"cannot write the report {report}: its directory does not exist")


def _same_file(a: Path, b: Path) -> bool:
    if a.exists() and b.exists():
        return os.path.samefile(a, b)
    return a.resolve() == b.resolve()


def _emit_verdicts(args: argparse.Namespace, verdicts: Verdicts) -> int:
    if args.report:
        store = Path(args.store) if args.store is not None else default_store_path()
        _check_outputs(store, args.report, args.claims_from)
        _write(args.report, verdicts.to_markdown())
    if args.json:
        print(verdicts.to_json())
    elif verdicts.mode == "sampled":
        store = Path(args.store) if args.store is not None else default_store_path()
        print(verdicts.table(witness_dir=None if args.from_store else store.parent / "witnesses"))
    else:
        print(verdicts.table())
    return verdicts.exit_code


def _list_claims(claims: Sequence[Claim]) -> int:
    from recurrence._text import printable
    for c in claims:
        print(printable(f"{c.name}  ({c.source})", newlines=False))
        print(printable(f"  claim:   {c.quote}", newlines=False))
        print(printable(f"  checked: {c.precise}", newlines=False))
        if c.hypothesis:
            print(printable(f"  when:    {c.hypothesis}", newlines=False))
    return 0


def _write(path: str, text: str) -> None:
    try:
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)
    except OSError as exc:
        raise UsageError(f"cannot write {path}: {exc.strerror or exc}") from None


# --- scan ------------------------------------------------------------------------------------


def _add_scan(sub: Any) -> None:
    p = sub.add_parser("scan", help="a tidy table: one row per (ring, car count, attractor), CSV or JSON",
                       description="Explore S(N, n) for every ring and car count given and print one row per "
                                   "attractor: the ring, n, rho, the period, exact <V>, flux, basin size, the "
                                   "ensemble <V> and Theorem 1's prediction.")
    p.add_argument("--sites", type=_range_list("sites", 1, MAX_SITES), required=True, metavar="LIST",
                   help="ring sizes, e.g. 10,12 or 8-12")
    p.add_argument("--booths", type=_BOOTHS, required=True, metavar="K",
                   help="K uniform booths on each ring (0: no booths)")
    p.add_argument("--vmax", type=_range_list("vmax", 1, MAX_VMAX), required=True, metavar="LIST",
                   help="values of V_max, e.g. 1-3 or 2,4: one ring each")
    p.add_argument("--t-wait", type=_range_list("t_wait", 0, MAX_T_WAIT), required=True, metavar="LIST",
                   help="values of t_wait, e.g. 0-2: one ring each, one wait for every booth")
    p.add_argument("--rule", type=_rules, default=("tollbooth",), metavar="LIST",
                   help="rules, e.g. tollbooth,fi (default: tollbooth, the paper's)")
    p.add_argument("--cars", type=_range_list("cars", 0, MAX_SITES), metavar="LIST",
                   help="car counts (default 1..N of each ring)")
    p.add_argument("--compare", action="store_true",
                   help="print one line per car count with each rule's attractor <V> side by side")
    p.add_argument("--csv", type=_path, metavar="FILE", help="write the table as CSV to FILE ('-' for standard output)")
    p.add_argument("--json", action="store_true", help="print the table as JSON")
    add_resource_arguments(p)
    p.set_defaults(handler=_run_scan)


def _run_scan(args: argparse.Namespace) -> int:
    from recurrence.tables import scan

    if args.csv == "-" and args.json:
        raise UsageError("--csv - and --json both write to standard output: choose one")
    if args.csv not in (None, "-"):
        check_output(args.csv, "--csv")
    rings = [Ring.uniform(n, args.booths, v, t, rule) for n in args.sites for v in args.vmax for t in args.t_wait
             for rule in args.rule]
    return _emit_scan(args, scan(rings, args.cars, max_memory=args.max_memory,
                                 progress=False if args.quiet else None, max_time=args.max_time))


def _emit_scan(args: argparse.Namespace, table: Any) -> int:
    if getattr(args, "compare", False):
        print(table.compare(), end="")
        return 0
    if args.csv == "-":
        sys.stdout.write(table.to_csv())
    elif args.csv is not None:
        _write(args.csv, table.to_csv())
        print(f"wrote {len(table)} rows to {args.csv}")
    if args.json:
        print(table.to_json())
    elif args.csv is None:
        print(table.to_csv().replace(",", "\t"), end="")
    return 0


# --- pattern -----------------------------------------------------------------------------------


def _add_pattern(sub: Any) -> None:
    p = sub.add_parser("pattern", help="how long a local pattern survives: smallest k absent from T^k(S)",
                       description="For each car count, the smallest k with the pattern absent from "
                                   "T^k(S), or that it survives into the recurrent states, with a witness.")
    add_ring_arguments(p)
    p.add_argument("--pattern", required=True, help="e.g. '[1]01' (see recurrence.patterns)")
    p.add_argument("--cars", type=_CARS, metavar="n", help="one car count (default: every 1..N)")
    add_resource_arguments(p)
    add_symmetry_argument(p)
    p.add_argument("--diagram", action="store_true", help="print each witness's orbit")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(handler=_run_pattern)


def _run_pattern(args: argparse.Namespace) -> int:
    from recurrence.patterns import check_pattern, parse_pattern
    from recurrence.statespace import check_sectors, explore

    ring = ring_from_args(args)
    pattern = parse_pattern(args.pattern, ring)
    counts = [args.cars] if args.cars is not None else list(range(1, ring.sites + 1))
    check_sectors(ring, counts, args.max_memory, symmetry=not args.no_symmetry)  # the whole run, up front
    _check_explore_time(args, [(ring, n) for n in counts if n <= ring.sites], not args.no_symmetry)
    if not args.json:
        print(f"pattern {pattern.text} on {ring_words(ring)}")
    rows: list[tuple[int, PatternResult]] = []
    try:
        for n in counts:
            e = explore(ring, n, max_memory=args.max_memory, progress=False if args.quiet else None,
                        symmetry=not args.no_symmetry)
            rows.append((n, check_pattern(e, pattern)))
            if not args.json:
                _print_pattern_row(ring, args.diagram, *rows[-1])
    except RecurrenceError as exc:  # show what was finished before stopping
        if args.json:
            print_json({"ring": ring_to_dict(ring), "pattern": pattern.text,
                        "results": [_pattern_json(ring, n, r) for n, r in rows],
                        "stopped": str(exc)})
        raise
    if args.json:
        print_json({"ring": ring_to_dict(ring), "pattern": pattern.text,
                    "results": [_pattern_json(ring, n, r) for n, r in rows]})
    return 0


def _print_pattern_row(ring: Ring, diagram: bool, n: int, r: PatternResult) -> None:
    from recurrence.orbits import analyze_orbit, spacetime_diagram
    verdict = ("never occurs" if r.matching == 0 else
               "survives into the recurrent states" if r.absent_from is None else
               f"absent from T^{r.absent_from}(S)")
    witness = "" if r.witness is None else f"; witness {format_state(ring, r.witness)}"
    print(f"  n = {n:>3}: {r.matching:,} states match, {verdict}{witness}", flush=True)
    if diagram and r.start is not None:
        print(spacetime_diagram(analyze_orbit(ring, r.start)))


def _pattern_json(ring: Ring, n: int, r: PatternResult) -> dict[str, Any]:
    return {"cars": n, "matching": r.matching, "absent_from": r.absent_from,
            "survives": r.matching > 0 and r.absent_from is None, "height": r.height,
            "witness": None if r.witness is None else format_state(ring, r.witness),
            "start": None if r.start is None else format_state(ring, r.start)}


def _add_conjecture(sub: Any) -> None:
    from recurrence.conjecture.cli import add_subparser

    add_subparser(sub)


def _add_prove(sub: Any) -> None:
    from recurrence.allsizes.cli import add_subparser  # its handler and options live with the proofs

    add_subparser(sub)


_SUBCOMMANDS: list[Callable[[Any], None]] = [
    _add_verify, _add_pattern, _add_orbit, _add_theorem, _add_states, _add_ensemble, _add_scan, _add_plot,
    _add_conjecture,
    _add_prove,
]
