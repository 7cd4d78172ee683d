"""``recurrence states``: the whole state space ``S(N, n)`` of one ring: cascade, attractors, basins."""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from fractions import Fraction
from typing import Any

from recurrence import costs, predictions
from recurrence._exact import exact
from recurrence._resources import usable_cpus
from recurrence.cli.options import (
    CARS,
    add_jobs,
    add_json,
    add_resources,
    add_ring,
    add_symmetry,
    progress,
    ring_from_args,
)
from recurrence.cli.output import print_json, ring_words
from recurrence.exploration import StateSpace, analyze_state_space
from recurrence.model import Ring, format_state
from recurrence.theorem import ring_theorem_speed

__all__ = ["add", "check_explore_time", "run", "states_json"]

_SHOWN = 40
"""The most attractor classes the text report lists (``--json`` lists every one)."""


def add(sub: Any) -> None:
    """Add ``states`` to the subcommands ``sub``."""
    p = sub.add_parser("states", help="the whole state space S(N, n): cascade, attractors, basins",
                       description="Enumerate S(N, n), apply T to all of it and analyse the state graph.")
    add_ring(p)
    p.add_argument("--cars", type=CARS, required=True, metavar="n", help="the number of cars n")
    add_resources(p)
    add_jobs(p, "processes building the successor table, at most the processors this process may use "
                "(default: all of them)", default=usable_cpus())
    add_symmetry(p)
    add_json(p)
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """Handle ``recurrence states``."""
    space = _compute(args)
    return _emit(args, space)


def _compute(args: argparse.Namespace) -> StateSpace:
    ring = ring_from_args(args)
    check_explore_time(args, [(ring, args.cars)], not args.no_symmetry)
    return analyze_state_space(ring, args.cars, max_memory=args.max_memory, progress=progress(args),
                               jobs=args.jobs, symmetry=not args.no_symmetry)


def check_explore_time(args: argparse.Namespace, cases: Sequence[tuple[Ring, int]], symmetry: bool) -> None:
    """Refuse the exploration of ``cases`` above ``--max-time``; print its estimate when it is long."""
    if cases:
        estimate = costs.check_time(costs.explore_estimate(list(cases), symmetry), args.max_time)
        costs.announce(estimate, progress(args))


def states_json(space: StateSpace) -> dict[str, Any]:
    """The state space's own record (:meth:`~recurrence.exploration.StateSpace.to_json`) with what the
    command adds: ``attractor_classes`` (the attractors up to rotation, each with its ``rotations``),
    ``theorem`` and ``prediction``.

    >>> d = states_json(analyze_state_space(Ring.uniform(6, 2, vmax=2, t_wait=1), 4))
    >>> d["size"], len(d["attractors"]), [a["rotations"] for a in d["attractor_classes"]]
    (41, 3, [2, 1])
    """
    data = space.to_dict(exact=True)
    index = {id(a): i for i, a in enumerate(space.attractors)}
    classes = [{**data["attractors"][index[id(a)]], "rotations": k} for a, k in space.attractor_classes()]
    return {**data, "attractor_classes": classes, "theorem": exact(ring_theorem_speed(space.ring, space.cars)),
            "prediction": predictions.prediction_dict(space.ring, space.cars)}


def _emit(args: argparse.Namespace, space: StateSpace) -> int:
    if args.json:
        print_json(states_json(space))
        return 0
    ring = space.ring
    print(f"ring: {ring_words(ring)}; n = {space.cars} cars, rho = {space.density}")
    print(f"|S| = {space.size:,}")
    print("image cascade |T^k(S)|: " + ", ".join(f"{x:,}" for x in space.image_sizes))
    print(f"Garden-of-Eden states: {space.garden_of_eden:,}; recurrent states: {space.recurrent:,}; "
          f"max transient: {space.max_transient}")
    classes = space.attractor_classes()
    print(f"attractors: {len(space.attractors)}, {len(classes)} up to rotation "
          "(x k: k attractors, rotations of each other, each with this period, <V> and basin)")
    print(f"  {'#':>4}  {'period':>6}  {'<V>':>8}  {'basin':>12}  {'share':>8}  {'x':>4}  state")
    for i, (a, k) in enumerate(classes[:_SHOWN]):
        share = Fraction(a.basin_size, space.size)
        print(f"  {i:>4}  {a.period:>6}  {exact(a.mean_speed) or '-':>8}  {a.basin_size:>12,}  "
              f"{float(share):>8.2%}  {k:>4}  {format_state(ring, a.state)}")
    if len(classes) > _SHOWN:
        print(f"  ... {len(classes) - _SHOWN} more (use --json for all)")
    print("in-degree histogram: " + ", ".join(f"{k}: {v:,}" for k, v in space.in_degree_histogram.items()))
    print(f"ensemble <V> = {exact(space.ensemble_mean_speed) or '-'}; {predictions.describe(ring, space.cars)}")
    return 0
