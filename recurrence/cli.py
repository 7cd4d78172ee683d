"""The ``recurrence`` command line: ``orbit``, ``theorem`` and the other subcommands.

Every subcommand exits ``0`` on success and ``2`` with a one-line message on bad
input (never a traceback).  With ``--json`` every exact number is a string
``"p/q"`` (``"p"`` for an integer), never a float.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Callable, Sequence
from fractions import Fraction
from typing import Any, NoReturn

from recurrence import __version__
from recurrence._exact import exact, parse_fraction
from recurrence.claims import CLAIM_NAMES, claim
from recurrence.model import ModelError, Ring, format_state, parse_state
from recurrence.orbits import analyze_orbit, spacetime_diagram
from recurrence.patterns import PatternResult, check_pattern, parse_pattern
from recurrence.report import verdicts_json, verdicts_markdown, verdicts_table
from recurrence.statespace import StateSpace, analyze_state_space, explore
from recurrence.store import ResultStore, default_store_path
from recurrence.theorem import (
    critical_densities,
    mean_speed,
    regime,
    regimes,
    ring_theorem_speed,
    theorem_case,
)
from recurrence.verify import ENGINE_VERSION, Grid, run_sweep, verdicts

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
    except BrokenPipeError:  # output piped into `head` and the like: stop quietly
        sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - the interpreter closes it at exit
        return 0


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
    p.add_argument("--max-steps", type=int, default=None, metavar="M",
                   help="stop when no cycle is found within M steps of T (default: 10^8 / N, "
                        "between 10^3 and 10^7: a few minutes)")
    add_resource_arguments(p)
    p.add_argument("--diagram", action="store_true", help="print the space-time diagram")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(handler=_run_orbit)


def _run_orbit(args: argparse.Namespace) -> int:
    from recurrence.orbits import default_max_steps

    ring = ring_from_args(args)
    max_steps = default_max_steps(ring) if args.max_steps is None else args.max_steps
    if max_steps < 1:
        raise UsageError(f"--max-steps must be at least 1, got {max_steps}")
    orbit = analyze_orbit(ring, parse_state(ring, args.state), args.method, max_steps=max_steps,
                          max_memory=args.max_memory, progress=False if args.quiet else None)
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
    p.add_argument("--jobs", type=int, default=os.cpu_count() or 1, metavar="J",
                   help="processes building the successor table (default: the machine's cores)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(handler=_run_states)


def _run_states(args: argparse.Namespace) -> int:
    ring = ring_from_args(args)
    if args.jobs < 1:
        raise UsageError(f"--jobs must be at least 1, got {args.jobs}")
    ss = analyze_state_space(ring, args.cars, max_memory=args.max_memory,
                             progress=False if args.quiet else None, jobs=args.jobs)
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
        q.add_argument("--dpi", type=int, default=150, help="resolution of a PNG (default 150)")
        return q

    def add_points(q: argparse.ArgumentParser, sites: str, sample_sites: str) -> None:
        q.add_argument("--sites", type=_int_list, default=_int_list(sites) if sites else None,
                       metavar="N,...",
                       help=f"ring sizes analysed exhaustively: every attractor and the ensemble "
                            f"mean; car counts with more than 10^6 states are sampled instead "
                            f"(default {sites or 'L and 2L, L = 1/d_booth'})")
        q.add_argument("--sample-sites", type=_int_list, default=_int_list(sample_sites),
                       metavar="N,...", help=f"ring sizes sampled with random states "
                                             f"(default {sample_sites or 'none'})")
        q.add_argument("--samples", type=int, default=3, metavar="M",
                       help="random states per car count on sampled rings (default 3)")
        q.add_argument("--seed", type=int, default=0)

    q = add("fig1", "the paper's Fig. 1: <V> against rho in its three cases, with exact ring points "
                    "(about 15 s with the defaults; the README's docs/fig1.png)")
    add_points(q, "10,20", "50")
    q = add("diagram", "fundamental diagram <V>(rho) and J(rho) of Theorem 1 with exact ring points")
    q.add_argument("--vmax", type=int, required=True, metavar="V")
    q.add_argument("--t-wait", type=int, required=True, metavar="W")
    q.add_argument("--booth-density", required=True, metavar="P/Q", help="d_booth = 1/L")
    q.add_argument("--quantity", choices=("both", "speed", "flux"), default="both")
    add_points(q, "", "")
    q.add_argument("--max-memory", type=_memory, metavar="SIZE",
                   help="refuse runs estimated above this (default: 80%% of available memory)")
    q = add("spacetime", "space-time diagram of the orbit of one state")
    add_ring_arguments(q)
    q.add_argument("--state", required=True, help="the initial state in text notation")
    q.add_argument("--periods", type=int, default=2, help="periods of the cycle shown (default 2)")
    q = add("cascade", "the image cascade |T^k(S)| against k, one line per car count")
    add_ring_arguments(q)
    q.add_argument("--cars", type=_int_list, metavar="n,...", help="car counts (default 1..N-1)")
    q.add_argument("--max-memory", type=_memory, metavar="SIZE",
                   help="refuse runs estimated above this (default: 80%% of available memory)")
    q = add("basins", "the state graph of a tiny ring: attractor cycles, transient trees, "
                      "Garden-of-Eden leaves")
    add_ring_arguments(q)
    q.add_argument("--cars", type=int, required=True, metavar="n")
    q.add_argument("--part", default="all", help="all, recurrent, or an attractor index")
    q.add_argument("--labels", action=argparse.BooleanOptionalAction, default=None,
                   help="write state labels (default: for at most 30 states)")
    p.set_defaults(handler=_run_plot)


def _run_plot(args: argparse.Namespace) -> int:
    suffix = args.output.rsplit(".", 1)[-1].lower() if "." in args.output else ""
    if suffix not in _PLOT_FORMATS:
        raise UsageError(f"cannot tell the format of {args.output!r}: end it in .png, .svg or .pdf")
    if args.dpi < 1:
        raise UsageError(f"--dpi must be at least 1, got {args.dpi}")
    try:
        import matplotlib

        matplotlib.use("Agg")
        from recurrence import plots
    except ImportError:
        raise UsageError("plotting needs matplotlib: pip install recurrence[plot]") from None
    if getattr(args, "samples", 1) < 1:
        raise UsageError(f"--samples must be at least 1, got {args.samples}")
    if args.figure == "fig1":
        fig = plots.figure1(sites=args.sites, sample_sites=args.sample_sites,
                            samples=args.samples, seed=args.seed)
    elif args.figure == "diagram":
        d = parse_fraction(args.booth_density, "booth density")
        exhaustive = [plots.uniform_ring(n, d, args.vmax, args.t_wait)
                      for n in (args.sites if args.sites is not None else (d.denominator, 2 * d.denominator))]
        sampled = [plots.uniform_ring(n, d, args.vmax, args.t_wait) for n in args.sample_sites]
        for ring in exhaustive:  # the whole run is checked before any ring is computed
            plots.plan_ring_points(ring, samples=args.samples, max_memory=args.max_memory)
        steps = [plots.sampled_steps(ring, range(1, ring.sites + 1), args.samples, args.max_memory)
                 for ring in sampled]
        points: list[plots.RingPoint] = []
        for ring in exhaustive:
            points += plots.ring_points(ring, samples=args.samples, seed=args.seed, max_memory=args.max_memory)
        for ring, limit in zip(sampled, steps, strict=True):
            points += plots.sampled_points(ring, range(1, ring.sites + 1), args.samples, args.seed,
                                           max_steps=limit, max_memory=args.max_memory)
        fig = plots.fundamental_diagram(args.vmax, args.t_wait, d, points, quantity=args.quantity)
    elif args.figure == "spacetime":
        ring = ring_from_args(args)
        fig = plots.spacetime(analyze_orbit(ring, parse_state(ring, args.state)),
                              periods=args.periods)
    elif args.figure == "cascade":
        ring = ring_from_args(args)
        from recurrence.statespace import check_sectors

        cars = list(args.cars if args.cars is not None else range(1, ring.sites))
        check_sectors(ring, cars, args.max_memory)  # the whole run, before any sector is built
        fig = plots.image_cascade([analyze_state_space(ring, n, max_memory=args.max_memory) for n in cars])
    else:
        ring = ring_from_args(args)
        part: str | int = int(args.part) if args.part.isdigit() else args.part
        fig = plots.basins(ring, args.cars, part=part, labels=args.labels)
    try:
        fig.savefig(args.output, format=suffix, dpi=args.dpi)
    except OSError as exc:
        raise UsageError(f"cannot write {args.output}: {exc.strerror or exc}") from None
    print(f"wrote {args.output}")
    return 0


# --- ensemble ----------------------------------------------------------------------------------


def _add_ensemble(sub: Any) -> None:
    p = sub.add_parser("ensemble", help="exact orbits of many random states of a large ring",
                       description="Evolve many states of one ring together until every orbit closes; "
                                   "report the attractor speeds, mu and lambda beside Theorem 1.")
    add_ring_arguments(p)
    cars = p.add_mutually_exclusive_group(required=True)
    cars.add_argument("--cars", type=int, metavar="n", help="number of cars")
    cars.add_argument("--density", metavar="P/Q", help="density rho; rho*N must be an integer")
    cars.add_argument("--states-file", metavar="PATH", help="initial states, one per line")
    p.add_argument("--samples", type=int, default=16, metavar="K", help="random states (default 16)")
    p.add_argument("--seed", type=int, default=0, metavar="S", help="random seed (default 0)")
    p.add_argument("--weighting", choices=("state", "placement"), default="state",
                   help="uniform over S(N, n) (default) or uniform placements with uniform waits")
    p.add_argument("--max-steps", type=int, default=None, metavar="M",
                   help="rows not closed within M steps are reported open (default 10^6, or fewer on "
                        "large batches: about 4*10^9 car-steps in all, a few minutes)")
    p.add_argument("--scan", type=_int_list, metavar="N1,N2,...",
                   help="finite-size scan: these ring sizes at the ring's d_booth and the density")
    p.add_argument("--witnesses", type=int, default=3, metavar="W",
                   help="show up to W open or disagreeing rows with their states (default 3)")
    add_resource_arguments(p)
    p.add_argument("--json", action="store_true")
    p.set_defaults(handler=_run_ensemble)


def _run_ensemble(args: argparse.Namespace) -> int:
    from recurrence import ensemble as ens

    ring, progress = ring_from_args(args), False if args.quiet else None
    if args.samples < 1 or args.witnesses < 0 or (args.max_steps is not None and args.max_steps < 1):
        raise UsageError("--samples and --max-steps must be at least 1, --witnesses at least 0")
    opts: dict[str, Any] = {"max_steps": args.max_steps, "max_memory": args.max_memory,
                            "progress": progress}
    if args.scan is not None:
        if not ring.is_uniform or args.states_file is not None:
            raise UsageError("--scan needs uniform booths (--booths) and --cars or --density")
        if args.max_steps is None:
            largest = max(args.scan, default=ring.sites)
            opts["max_steps"] = ens.default_max_steps(int(_ensemble_density(args) * largest), args.samples)
        scan = ens.finite_size_scan(args.scan, spacing=ring.sites // len(ring.booths),
                                    vmax=ring.vmax, t_wait=ring.t_wait, density=_ensemble_density(args),
                                    samples=args.samples, seed=args.seed, weighting=args.weighting, **opts)
        if args.json:
            print_json({"scan": [r.to_json(args.witnesses) for r in scan]})
        else:
            print(ens.format_scan(scan))
        return 0
    if args.states_file is not None:
        states = ens.parse_states(ring, _read_text(args.states_file), source=args.states_file)
        if args.max_steps is None:
            opts["max_steps"] = ens.default_max_steps(max((s.n_cars for s in states), default=0),
                                                      len(states))
        res = ens.states_ensemble(ring, states, **opts)
    else:
        cars = int(_ensemble_density(args) * ring.sites)
        if args.max_steps is None:
            opts["max_steps"] = ens.default_max_steps(cars, args.samples)
        res = ens.random_ensemble(ring, cars, args.samples, seed=args.seed,
                                  weighting=args.weighting, **opts)
    print_json(res.to_json(args.witnesses)) if args.json else print(
        ens.format_ensemble(res, witnesses=args.witnesses))
    return 0


def _ensemble_density(args: argparse.Namespace) -> Fraction:
    if args.density is None:
        if not 0 <= args.cars <= args.sites:
            raise UsageError(f"--cars must be between 0 and the {args.sites} sites, got {args.cars}")
        return Fraction(args.cars, args.sites)
    rho = parse_fraction(args.density, "density")
    if not 0 <= rho <= 1 or (rho * args.sites).denominator != 1:
        raise UsageError(f"density {rho} does not give a whole number of cars on {args.sites} sites")
    return rho


def _read_text(path: str) -> str:
    try:
        with open(path, encoding="utf-8") as f:
            return f.read()
    except OSError as exc:
        raise UsageError(f"cannot read {path}: {exc.strerror or exc}") from None


# --- verify ------------------------------------------------------------------------------------


def _range_list(text: str) -> tuple[int, ...]:
    """``"1-4"``, ``"0,2,3"`` or a mix: the integers given."""
    out: list[int] = []
    try:
        for part in text.split(","):
            lo, _, hi = part.strip().partition("-")
            out.extend(range(int(lo), int(hi) + 1) if hi else [int(lo)])
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected integers like 1-4 or 0,2,3, got {text!r}") from None
    return tuple(sorted(set(out)))


def _add_verify(sub: Any) -> None:
    p = sub.add_parser("verify", help="check every claim of the paper over a grid of rings, with witnesses",
                       description="Check Theorem 1 and every lemma and proposition of the paper on every "
                                   "ring of a grid; exit 0 when all hold, 1 when any fails.")
    p.add_argument("--max-sites", type=int, default=None, metavar="N", help="largest ring (default 12)")
    p.add_argument("--min-sites", type=int, default=1, metavar="N")
    p.add_argument("--vmax", type=_range_list, default=(1, 2, 3, 4), metavar="LIST", help="default 1-4")
    p.add_argument("--t-wait", type=_range_list, default=(0, 1, 2, 3), metavar="LIST", help="default 0-3")
    p.add_argument("--max-states", type=int, default=None, metavar="M",
                   help="skip sectors S(N, n) larger than this (default 250000)")
    p.add_argument("--quick", action="store_true", help="a grid of seconds: N <= 7, sectors <= 20000 states")
    p.add_argument("--claims", metavar="NAMES", help="comma-separated claim names (default: all)")
    p.add_argument("--jobs", type=int, default=os.cpu_count() or 1, metavar="J", help="worker processes")
    p.add_argument("--scheduler", metavar="ADDRESS", help="run the rings on this Dask scheduler")
    p.add_argument("--store", metavar="FILE", help=f"results database (default {default_store_path()})")
    p.add_argument("--from-store", action="store_true", help="report stored results, compute nothing")
    p.add_argument("--report", metavar="FILE", help="also write the verdicts as Markdown")
    p.add_argument("--json", action="store_true")
    add_resource_arguments(p)
    p.set_defaults(handler=_run_verify)


def _grid(args: argparse.Namespace) -> Grid:
    max_sites = args.max_sites if args.max_sites is not None else (7 if args.quick else 12)
    max_states = args.max_states if args.max_states is not None else (20_000 if args.quick else 250_000)
    return Grid(max_sites, args.min_sites, args.vmax, args.t_wait, max_states)


def _run_verify(args: argparse.Namespace) -> int:
    grid = _grid(args)
    names = CLAIM_NAMES if args.claims is None else tuple(claim(n.strip()).name for n in args.claims.split(","))
    if args.jobs < 1:
        raise UsageError(f"--jobs must be at least 1, got {args.jobs}")
    path = args.store or default_store_path()
    with ResultStore(path, ENGINE_VERSION, readonly=args.from_store) as store:
        if args.from_store:
            records = [r for r in (store.get(ring, grid.max_states) for ring in grid.rings()) if r is not None]
            missing = len(grid.rings()) - len(records)
            if missing:
                print(f"recurrence verify: {missing} rings of the grid are not in the store", file=sys.stderr)
        else:
            records = run_sweep(grid, store, jobs=args.jobs, scheduler=args.scheduler,
                                progress=False if args.quiet else None, max_memory=args.max_memory)
    result = verdicts(records, names)
    if args.report:
        _write(args.report, verdicts_markdown(result, grid))
    if args.json:
        print_json(verdicts_json(result, grid))
    else:
        print(verdicts_table(result, grid))
    return 0 if all(v.held for v in result.values()) else 1


def _write(path: str, text: str) -> None:
    try:
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)
    except OSError as exc:
        raise UsageError(f"cannot write the report {path}: {exc.strerror}") from None


# --- pattern -----------------------------------------------------------------------------------


def _add_pattern(sub: Any) -> None:
    p = sub.add_parser("pattern", help="how long a local pattern survives: smallest k absent from T^k(S)",
                       description="For each car count, the smallest k with the pattern absent from "
                                   "T^k(S), or that it survives into the recurrent states, with a witness.")
    add_ring_arguments(p)
    p.add_argument("--pattern", required=True, help="e.g. '[1]01' (see recurrence.patterns)")
    p.add_argument("--cars", type=int, metavar="n", help="one car count (default: every 1..N)")
    add_resource_arguments(p)
    p.add_argument("--diagram", action="store_true", help="print each witness's orbit")
    p.add_argument("--json", action="store_true")
    p.set_defaults(handler=_run_pattern)


def _run_pattern(args: argparse.Namespace) -> int:
    from recurrence.statespace import check_sectors

    ring = ring_from_args(args)
    pattern = parse_pattern(args.pattern)
    counts = [args.cars] if args.cars is not None else list(range(1, ring.sites + 1))
    check_sectors(ring, counts, args.max_memory)  # the whole run, before any sector is built
    if not args.json:
        print(f"pattern {pattern.text} on N = {ring.sites}, booths at {list(ring.booths)}, "
              f"V_max = {ring.vmax}, t_wait = {ring.t_wait}")
    rows: list[tuple[int, PatternResult]] = []
    try:
        for n in counts:
            e = explore(ring, n, max_memory=args.max_memory, progress=False if args.quiet else None)
            rows.append((n, check_pattern(e, pattern)))
            if not args.json:
                _print_pattern_row(ring, args.diagram, *rows[-1])
    except ModelError as exc:  # show what was finished before stopping
        if args.json:
            print_json({"pattern": pattern.text, "results": [_pattern_json(ring, n, r) for n, r in rows],
                        "stopped": str(exc)})
        raise
    if args.json:
        print_json({"pattern": pattern.text, "results": [_pattern_json(ring, n, r) for n, r in rows]})
    return 0


def _print_pattern_row(ring: Ring, diagram: bool, n: int, r: PatternResult) -> None:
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


_SUBCOMMANDS: list[Callable[[Any], None]] = [
    _add_verify, _add_pattern, _add_orbit, _add_theorem, _add_states, _add_ensemble, _add_plot,
]
