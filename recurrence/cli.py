"""The ``recurrence`` command line: ``orbit``, ``theorem`` and the other subcommands.

Every subcommand exits ``0`` on success and ``2`` with a one-line message on bad
input (never a traceback).  With ``--json`` every exact number is a string
``"p/q"`` (``"p"`` for an integer), never a float.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from fractions import Fraction
from typing import Any, NoReturn

from recurrence import __version__
from recurrence._exact import exact, parse_fraction
from recurrence.model import ModelError, Ring, format_state, parse_state
from recurrence.orbits import analyze_orbit, spacetime_diagram
from recurrence.statespace import StateSpace, analyze_state_space
from recurrence.theorem import (
    critical_densities,
    mean_speed,
    regime,
    regimes,
    ring_theorem_speed,
    theorem_case,
)

__all__ = [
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
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse already printed its one-line message
        return int(exc.code or 0)
    handler: Handler = args.handler
    try:
        return handler(args)
    except (ModelError, UsageError) as exc:
        print(f"recurrence {args.command}: error: {exc}", file=sys.stderr)
        return 2


# --- shared options ----------------------------------------------------------------------------


def _int_list(text: str) -> tuple[int, ...]:
    try:
        return tuple(int(x) for x in text.split(",") if x.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated integers, got {text!r}") from None


def add_ring_arguments(parser: argparse.ArgumentParser, *, required: bool = True) -> None:
    """Add ``--sites``, ``--booths | --booth-sites``, ``--vmax``, ``--t-wait`` to ``parser``."""
    g = parser.add_argument_group("ring")
    g.add_argument("--sites", type=int, required=required, metavar="N", help="number of sites N")
    booths = g.add_mutually_exclusive_group(required=required)
    booths.add_argument("--booths", type=int, metavar="K", help="K uniform booths at k*N/K")
    booths.add_argument("--booth-sites", type=_int_list, metavar="i,j,...",
                        help="explicit booth sites")
    g.add_argument("--vmax", type=int, required=required, metavar="V", help="V_max >= 1")
    g.add_argument("--t-wait", type=int, required=required, metavar="W", help="t_wait >= 0")


def ring_from_args(args: argparse.Namespace) -> Ring:
    """The :class:`Ring` described by :func:`add_ring_arguments` options."""
    if args.booths is not None:
        return Ring.uniform(args.sites, args.booths, args.vmax, args.t_wait)
    return Ring(args.sites, args.booth_sites, args.vmax, args.t_wait)


def print_json(data: Any) -> None:
    """Print ``data`` as indented JSON."""
    print(json.dumps(data, indent=2))


# --- orbit -------------------------------------------------------------------------------------


def _add_orbit(sub: Any) -> None:
    p = sub.add_parser("orbit", help="evolve one state until its orbit closes; exact <V> on the cycle",
                       description="Evolve one state until its orbit closes and report the cycle exactly.")
    add_ring_arguments(p)
    p.add_argument("--state", required=True, help="the state in text notation, e.g. 1100101[1]00")
    p.add_argument("--method", choices=("brent", "floyd"), default="brent")
    p.add_argument("--diagram", action="store_true", help="print the space-time diagram")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(handler=_run_orbit)


def _run_orbit(args: argparse.Namespace) -> int:
    ring = ring_from_args(args)
    orbit = analyze_orbit(ring, parse_state(ring, args.state), args.method)
    theorem = ring_theorem_speed(ring, orbit.cars)
    throughput = {str(b): exact(v) for b, v in orbit.booth_throughput.items()}
    if args.json:
        data = {
            "transient": orbit.transient, "period": orbit.period, "cars": orbit.cars,
            "density": exact(orbit.density), "mean_speed": exact(orbit.mean_speed),
            "flux": exact(orbit.flux), "theorem": exact(theorem), "booth_throughput": throughput,
            "cycle": [format_state(ring, s) for s in orbit.cycle],
        }
        if args.diagram:
            data["diagram"] = spacetime_diagram(orbit).splitlines()
        print_json(data)
        return 0
    print(f"ring: N = {ring.sites}, booths at {list(ring.booths)}, "
          f"V_max = {ring.vmax}, t_wait = {ring.t_wait}")
    print(f"cars n = {orbit.cars}, density rho = {orbit.density}")
    print(f"transient mu = {orbit.transient}, period lambda = {orbit.period}")
    print(f"<V> = {exact(orbit.mean_speed)}, flux J = {exact(orbit.flux)}")
    print(f"Theorem 1: {exact(theorem) if theorem is not None else 'n/a (booths not uniform)'}")
    print("booth throughput (cars per timestep): "
          + ", ".join(f"{b}: {v}" for b, v in throughput.items()))
    print("cycle: " + " -> ".join(format_state(ring, s) for s in orbit.cycle))
    if args.diagram:
        print(spacetime_diagram(orbit))
    return 0


# --- theorem -----------------------------------------------------------------------------------


def _add_theorem(sub: Any) -> None:
    p = sub.add_parser("theorem", help="Theorem 1: case, critical densities, exact <V>",
                       description="Evaluate Theorem 1 of the paper exactly.")
    p.add_argument("--vmax", type=int, required=True, metavar="V")
    p.add_argument("--t-wait", type=int, required=True, metavar="W")
    p.add_argument("--booth-density", metavar="P/Q", help="d_booth = 1/L")
    p.add_argument("--sites", type=int, metavar="N", help="with --booths: d_booth = K/N")
    p.add_argument("--booths", type=int, metavar="K")
    p.add_argument("--density", metavar="P/Q", help="evaluate <V> at this density")
    p.add_argument("--json", action="store_true")
    p.set_defaults(handler=_run_theorem)


def _booth_density(args: argparse.Namespace) -> Fraction:
    if args.booth_density is not None:
        if args.sites is not None or args.booths is not None:
            raise UsageError("give either --booth-density or --sites with --booths, not both")
        return parse_fraction(args.booth_density, "booth density")
    if args.sites is None or args.booths is None:
        raise UsageError("give --booth-density P/Q, or --sites N with --booths K")
    return Ring.uniform(args.sites, args.booths, args.vmax, args.t_wait).booth_density


def _run_theorem(args: argparse.Namespace) -> int:
    d = _booth_density(args)
    case = theorem_case(args.vmax, args.t_wait, d)
    crit = critical_densities(args.vmax, args.t_wait, d)
    rho = parse_fraction(args.density, "density") if args.density is not None else None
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


def _memory(text: str) -> int:
    """``"3G"``, ``"500M"``, ``"64K"`` or a byte count."""
    units = {"K": 2**10, "M": 2**20, "G": 2**30, "T": 2**40}
    t = text.strip().upper().removesuffix("IB").removesuffix("B")
    try:
        return int(float(t[:-1]) * units[t[-1]]) if t and t[-1] in units else int(t)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a size like 3G or 500M, got {text!r}") from None


def add_resource_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--max-memory`` and ``--quiet``."""
    parser.add_argument("--max-memory", type=_memory, metavar="SIZE",
                        help="refuse runs estimated above this (default: 80%% of available memory)")
    parser.add_argument("--quiet", action="store_true", help="no progress bars")


def _add_states(sub: Any) -> None:
    p = sub.add_parser("states", help="the whole state space S(N, n): cascade, attractors, basins",
                       description="Enumerate S(N, n), apply T to all of it and analyse the state graph.")
    add_ring_arguments(p)
    p.add_argument("--cars", type=int, required=True, metavar="n")
    add_resource_arguments(p)
    p.add_argument("--json", action="store_true")
    p.set_defaults(handler=_run_states)


def _run_states(args: argparse.Namespace) -> int:
    ring = ring_from_args(args)
    ss = analyze_state_space(ring, args.cars, max_memory=args.max_memory,
                             progress=False if args.quiet else None)
    if args.json:
        print_json(_states_json(ss))
        return 0
    print(f"ring: N = {ring.sites}, booths at {list(ring.booths)}, V_max = {ring.vmax}, "
          f"t_wait = {ring.t_wait}; n = {ss.cars} cars, rho = {ss.density}")
    print(f"|S| = {ss.size:,}")
    print("image cascade |T^k(S)|: " + ", ".join(f"{x:,}" for x in ss.image_sizes))
    print(f"Garden-of-Eden states: {ss.garden_of_eden:,}; recurrent states: {ss.recurrent:,}; "
          f"max transient: {ss.max_transient}")
    print(f"attractors: {len(ss.attractors)}")
    print(f"  {'#':>4}  {'period':>6}  {'<V>':>8}  {'basin':>12}  {'share':>8}  state")
    for i, a in enumerate(ss.attractors[:40]):
        share = Fraction(a.basin_size, ss.size)
        print(f"  {i:>4}  {a.period:>6}  {exact(a.mean_speed) or '-':>8}  {a.basin_size:>12,}  "
              f"{float(share):>8.2%}  {format_state(ring, a.state)}")
    if len(ss.attractors) > 40:
        print(f"  ... {len(ss.attractors) - 40} more (use --json for all)")
    print("in-degree histogram: " + ", ".join(f"{k}: {v:,}" for k, v in ss.in_degree_histogram.items()))
    print(f"ensemble <V> = {exact(ss.ensemble_mean_speed)}; "
          f"Theorem 1: {exact(ss.theorem) if ss.theorem is not None else 'n/a'}")
    return 0


def _states_json(ss: StateSpace) -> dict[str, Any]:
    return {
        "states": ss.size,
        "image_sizes": list(ss.image_sizes),
        "garden_of_eden": ss.garden_of_eden,
        "recurrent": ss.recurrent,
        "attractors": [
            {"period": a.period, "mean_speed": exact(a.mean_speed), "basin_size": a.basin_size,
             "state": format_state(ss.ring, a.state)}
            for a in ss.attractors
        ],
        "max_transient": ss.max_transient,
        "in_degree_histogram": {str(k): v for k, v in ss.in_degree_histogram.items()},
        "transient_histogram": {str(k): v for k, v in ss.transient_histogram.items()},
        "ensemble_mean_speed": exact(ss.ensemble_mean_speed),
        "theorem": exact(ss.theorem),
    }


_SUBCOMMANDS: list[Callable[[Any], None]] = [_add_orbit, _add_theorem, _add_states]
