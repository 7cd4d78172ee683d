"""``recurrence orbit``: evolve one state until its orbit closes and report the cycle exactly."""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from typing import Any

from recurrence import costs, predictions
from recurrence._exact import exact
from recurrence.cli.options import (
    UsageError,
    add_json,
    add_max_steps,
    add_resources,
    add_ring,
    progress,
    ring_from_args,
)
from recurrence.cli.output import print_json, read_text, ring_words
from recurrence.model import Ring, State, format_state, parse_state
from recurrence.orbits import Orbit, analyze_orbit, default_orbit_steps, spacetime_diagram
from recurrence.theorem import ring_theorem_speed

__all__ = ["MAX_CYCLE_TEXT", "add", "cycle_line", "orbit_json", "run"]

MAX_CYCLE_TEXT = 10_000
"""The most characters of cycle states ``orbit`` prints (at least one state); ``--json`` prints all."""


def add(sub: Any) -> None:
    """Add ``orbit`` to the subcommands ``sub``."""
    p = sub.add_parser("orbit", help="evolve one state until its orbit closes; exact <V> on the cycle",
                       description="Evolve one state until its orbit closes and report the cycle exactly.")
    add_ring(p)
    state = p.add_mutually_exclusive_group(required=True)
    state.add_argument("--state", help="the state in text notation, e.g. 1100101[1]00")
    state.add_argument("--state-file", metavar="FILE",
                       help="read the state from a file (lines starting with # are skipped, the rest joined)")
    p.add_argument("--method", choices=("brent", "floyd"), default="brent",
                   help="cycle finding: Brent's or Floyd's algorithm (default brent), the same orbit")
    add_max_steps(p, "stop when no cycle is found within M steps of T (default: 10^8 / N, between 10^3 and "
                     "10^7: a few minutes)")
    add_resources(p)
    p.add_argument("--diagram", action="store_true", help="print the space-time diagram")
    add_json(p)
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """Handle ``recurrence orbit``."""
    orbit = _compute(args)
    return _emit(args, orbit)


def _compute(args: argparse.Namespace) -> Orbit:
    ring = ring_from_args(args)
    max_steps = default_orbit_steps(ring) if args.max_steps is None else args.max_steps
    costs.check_time(costs.orbit_estimate(ring, max_steps), args.max_time)
    return analyze_orbit(ring, parse_state(ring, _state_text(args)), args.method, max_steps=max_steps,
                         max_memory=args.max_memory, progress=progress(args))


def orbit_json(orbit: Orbit, diagram: bool = False) -> dict[str, Any]:
    """The orbit's own record (:meth:`~recurrence.orbits.Orbit.to_dict`) with what the command adds:
    ``theorem``, ``prediction`` and, with ``--diagram``, the diagram's lines.

    >>> ring = Ring(10, (7,), vmax=2, t_wait=0)
    >>> d = orbit_json(analyze_orbit(ring, parse_state(ring, "1100101[1]00")))
    >>> d["period"], d["theorem"], d["prediction"]["source"]
    (2, '1', 'Theorem 1')
    """
    data = {**orbit.to_dict(exact=True), "theorem": exact(ring_theorem_speed(orbit.ring, orbit.cars)),
            "prediction": predictions.prediction_dict(orbit.ring, orbit.cars)}
    if diagram:
        data["diagram"] = spacetime_diagram(orbit).splitlines()
    return data


def _emit(args: argparse.Namespace, orbit: Orbit) -> int:
    if args.json:
        print_json(orbit_json(orbit, args.diagram))
        return 0
    ring = orbit.ring
    print(f"ring: {ring_words(ring)}")
    print(f"cars n = {orbit.cars}, density rho = {orbit.density}")
    print(f"transient mu = {orbit.transient}, period lambda = {orbit.period}")
    print(f"<V> = {exact(orbit.mean_speed)}, flux J = {exact(orbit.flux)}")
    print(predictions.describe(ring, orbit.cars))
    print("booth throughput (cars per timestep): "
          + ", ".join(f"{b}: {exact(v)}" for b, v in orbit.booth_throughput.items()))
    print(cycle_line(ring, orbit.cycle))
    if args.diagram:
        print(spacetime_diagram(orbit))
    return 0


def cycle_line(ring: Ring, cycle: Sequence[State], most: int = MAX_CYCLE_TEXT) -> str:
    """``cycle: s0 -> s1 -> ...``, the states in text notation up to ``most`` characters (at least one
    state), then how many were left out and how to see them all.

    >>> ring = Ring(4, (), 1, 0)
    >>> cycle = [State.from_cars(4, [x]) for x in range(4)]
    >>> cycle_line(ring, cycle)
    'cycle: 1000 -> 0100 -> 0010 -> 0001'
    >>> cycle_line(ring, cycle, most=16)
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
    lines = [line.strip() for line in read_text(args.state_file).splitlines()]
    text = "".join(line for line in lines if line and not line.startswith("#"))
    if not text:
        raise UsageError(f"{args.state_file} holds no state")
    return text
