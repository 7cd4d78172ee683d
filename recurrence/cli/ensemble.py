"""``recurrence ensemble``: exact orbits of many states of one large ring, evolved together."""

from __future__ import annotations

import argparse
from fractions import Fraction
from typing import Any

from recurrence import costs
from recurrence import ensemble as ens
from recurrence.cli.measures import density
from recurrence.cli.options import (
    CARS,
    UsageError,
    add_json,
    add_max_steps,
    add_resources,
    add_ring,
    add_seed,
    progress,
    ring_from_args,
)
from recurrence.cli.output import print_json, read_text
from recurrence.cli.values import MAX_SAMPLES, integer, integers, path
from recurrence.model import MAX_SITES

__all__ = ["add", "run"]


def add(sub: Any) -> None:
    """Add ``ensemble`` to the subcommands ``sub``."""
    p = sub.add_parser("ensemble", help="exact orbits of many random states of a large ring",
                       description="Evolve many states of one ring together until every orbit closes; "
                                   "report the attractor speeds, mu and lambda beside Theorem 1.")
    add_ring(p)
    cars = p.add_mutually_exclusive_group(required=True)
    cars.add_argument("--cars", type=CARS, metavar="n", help="number of cars")
    cars.add_argument("--density", type=density("density"), metavar="P/Q",
                      help="density rho; rho*N must be an integer")
    cars.add_argument("--states-file", type=path, metavar="PATH", help="initial states, one per line")
    p.add_argument("--samples", type=integer("samples", 1, MAX_SAMPLES), default=16, metavar="K",
                   help="random states (default 16)")
    add_seed(p)
    p.add_argument("--weighting", choices=("state", "placement"), default="state",
                   help="uniform over S(N, n) (default) or uniform placements with uniform waits")
    add_max_steps(p, "rows not closed within M steps are reported open (default 10^6, or fewer on large "
                     "batches: about 4*10^9 car-steps in all, a few minutes)")
    p.add_argument("--scan", type=integers("ring size", 1, MAX_SITES), metavar="N1,N2,...",
                   help="finite-size scan: these ring sizes at the ring's d_booth and the density")
    p.add_argument("--witnesses", type=integer("witnesses", 0, 10**6), default=3, metavar="W",
                   help="show up to W open or disagreeing rows with their states (default 3)")
    add_resources(p)
    add_json(p)
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """Handle ``recurrence ensemble``."""
    if args.scan is not None:
        scan = _compute_scan(args)
        return _emit_scan(args, scan)
    result = _compute(args)
    return _emit(args, result)


def _compute(args: argparse.Namespace) -> ens.EnsembleResult:
    ring = ring_from_args(args)
    opts: dict[str, Any] = {"max_steps": args.max_steps, "max_memory": args.max_memory, "progress": progress(args)}
    if args.states_file is not None:
        states = ens.parse_states(ring, read_text(args.states_file), source=args.states_file)
        cars = max((s.n_cars for s in states), default=0)
        if args.max_steps is None:
            opts["max_steps"] = ens.default_ensemble_steps(cars, len(states))
        _check_time(args, len(states), cars, opts["max_steps"])
        return ens.states_ensemble(ring, states, **opts)
    cars = int(_density(args) * ring.sites)
    if args.max_steps is None:
        opts["max_steps"] = ens.default_ensemble_steps(cars, args.samples)
    _check_time(args, args.samples, cars, opts["max_steps"])
    return ens.random_ensemble(ring, cars, args.samples, seed=args.seed, weighting=args.weighting, **opts)


def _emit(args: argparse.Namespace, result: ens.EnsembleResult) -> int:
    if args.json:
        print_json(result.summary_dict(args.witnesses))
    else:
        print(ens.format_ensemble(result, witnesses=args.witnesses))
    return 0


def _compute_scan(args: argparse.Namespace) -> list[ens.EnsembleResult]:
    ring = ring_from_args(args)
    if not ring.booths:
        raise UsageError("--scan needs at least one booth: it grows N at a fixed booth spacing N/K")
    if not ring.is_uniform or not ring.equal_waits or args.states_file is not None:
        raise UsageError("--scan needs uniform booths (--booths), one t_wait and --cars or --density")
    rho = _density(args)
    steps = args.max_steps
    if steps is None:
        steps = ens.default_ensemble_steps(int(rho * max(args.scan, default=ring.sites)), args.samples)
    _check_time(args, args.samples, sum(int(rho * n) for n in set(args.scan)), steps)
    return list(ens.finite_size_scan(args.scan, spacing=ring.sites // len(ring.booths), vmax=ring.vmax,
                                     t_wait=ring.t_wait, density=rho, samples=args.samples, seed=args.seed,
                                     weighting=args.weighting, rule=ring.rule, max_steps=steps,
                                     max_memory=args.max_memory, progress=progress(args)))


def _emit_scan(args: argparse.Namespace, scan: list[ens.EnsembleResult]) -> int:
    if args.json:
        print_json({"scan": [r.summary_dict(args.witnesses) for r in scan]})
    else:
        print(ens.format_scan(scan))
    return 0


def _check_time(args: argparse.Namespace, rows: int, cars: int, steps: int) -> None:
    """Refuse ``rows`` orbits of ``cars`` cars for up to ``steps`` steps above ``--max-time``; print the
    estimate (an upper bound: rows that close stop early) when it is long."""
    estimate = costs.check_time(costs.ensemble_estimate(rows, cars, steps), args.max_time)
    costs.announce(estimate, progress(args))


def _density(args: argparse.Namespace) -> Fraction:
    if args.density is None:
        if not 0 <= args.cars <= args.sites:
            raise UsageError(f"--cars must be between 0 and the {args.sites} sites, got {args.cars}")
        return Fraction(args.cars, args.sites)
    rho = Fraction(args.density)
    if (rho * args.sites).denominator != 1:
        raise UsageError(f"density {rho} does not give a whole number of cars on {args.sites} sites")
    return rho
