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
from pathlib import Path
from typing import Any, NoReturn

from recurrence import __version__
from recurrence._exact import exact, parse_fraction
from recurrence.claims import CLAIM_NAMES, Claim, load_claims, resolve_claims
from recurrence.model import ModelError, Ring, format_state, parse_state
from recurrence.orbits import analyze_orbit, spacetime_diagram
from recurrence.patterns import PatternResult, check_pattern, parse_pattern
from recurrence.statespace import StateSpace, analyze_state_space, explore
from recurrence.store import ResultStore, default_store_path
from recurrence.sweep import Grid, Verdicts, verify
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
    state = p.add_mutually_exclusive_group(required=True)
    state.add_argument("--state", help="the state in text notation, e.g. 1100101[1]00")
    state.add_argument("--state-file", metavar="FILE",
                       help="read the state from a file (lines starting with # are skipped, the rest joined)")
    p.add_argument("--method", choices=("brent", "floyd"), default="brent")
    p.add_argument("--diagram", action="store_true", help="print the space-time diagram")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(handler=_run_orbit)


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
    ring = ring_from_args(args)
    orbit = analyze_orbit(ring, parse_state(ring, _state_text(args)), args.method)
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
    q = add("spacetime", "space-time diagram of the orbit of one state")
    add_ring_arguments(q)
    q.add_argument("--state", required=True, help="the initial state in text notation")
    q.add_argument("--periods", type=int, default=2, help="periods of the cycle shown (default 2)")
    q = add("cascade", "the image cascade |T^k(S)| against k, one line per car count")
    add_ring_arguments(q)
    q.add_argument("--cars", type=_int_list, metavar="n,...", help="car counts (default 1..N-1)")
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
        points: list[plots.RingPoint] = []
        for n_sites in args.sites if args.sites is not None else (d.denominator, 2 * d.denominator):
            points += plots.ring_points(plots.uniform_ring(n_sites, d, args.vmax, args.t_wait),
                                        samples=args.samples, seed=args.seed)
        for n_sites in args.sample_sites:
            ring = plots.uniform_ring(n_sites, d, args.vmax, args.t_wait)
            points += plots.sampled_points(ring, range(1, n_sites + 1), args.samples, args.seed)
        fig = plots.fundamental_diagram(args.vmax, args.t_wait, d, points, quantity=args.quantity)
    elif args.figure == "spacetime":
        ring = ring_from_args(args)
        fig = plots.spacetime(analyze_orbit(ring, parse_state(ring, args.state)),
                              periods=args.periods)
    elif args.figure == "cascade":
        ring = ring_from_args(args)
        cars = args.cars if args.cars is not None else range(1, ring.sites)
        fig = plots.image_cascade([analyze_state_space(ring, n) for n in cars])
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
    p.add_argument("--max-steps", type=int, default=10**6, metavar="M",
                   help="rows not closed within M steps are reported open (default 10^6)")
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
    if args.samples < 1 or args.witnesses < 0 or args.max_steps < 1:
        raise UsageError("--samples and --max-steps must be at least 1, --witnesses at least 0")
    opts: dict[str, Any] = {"max_steps": args.max_steps, "max_memory": args.max_memory,
                            "progress": progress}
    if args.scan is not None:
        if not ring.is_uniform or args.states_file is not None:
            raise UsageError("--scan needs uniform booths (--booths) and --cars or --density")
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
        res = ens.states_ensemble(ring, states, **opts)
    else:
        cars = _ensemble_density(args) * ring.sites
        res = ens.random_ensemble(ring, int(cars), args.samples, seed=args.seed,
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
                       description="Check Theorem 1 and every lemma and proposition of the paper (or claims "
                                   "of your own, --claims-from) on every ring of a grid. Exit 0 when every "
                                   "claim was checked and held, 1 when any failed or could not be checked "
                                   "(unchecked), 2 on bad input.")
    p.add_argument("--max-sites", type=int, default=None, metavar="N", help="largest ring (default 12)")
    p.add_argument("--min-sites", type=int, default=1, metavar="N")
    p.add_argument("--vmax", type=_range_list, default=(1, 2, 3, 4), metavar="LIST", help="default 1-4")
    p.add_argument("--t-wait", type=_range_list, default=(0, 1, 2, 3), metavar="LIST", help="default 0-3")
    p.add_argument("--max-states", type=int, default=None, metavar="M",
                   help="skip sectors S(N, n) larger than this (default 250000)")
    p.add_argument("--quick", action="store_true", help="a grid of seconds: N <= 7, sectors <= 20000 states")
    p.add_argument("--claims", metavar="NAMES",
                   help="comma-separated claims to compute, 'all' for every built-in one (default: every "
                        "built-in claim, or every claim of --claims-from); built-in: " + ", ".join(CLAIM_NAMES))
    p.add_argument("--claims-from", action="append", default=[], metavar="FILE.py",
                   help="load every Claim defined at module level in this Python file (repeatable)")
    p.add_argument("--list-claims", action="store_true",
                   help="print every claim's name, the sentence it checks and its precise form, then exit")
    p.add_argument("--jobs", type=int, default=os.cpu_count() or 1, metavar="J", help="worker processes")
    p.add_argument("--scheduler", metavar="ADDRESS", help="run the rings on this Dask scheduler")
    p.add_argument("--store", metavar="FILE", help=f"results database (default {default_store_path()})")
    p.add_argument("--from-store", action="store_true", help="report stored results, compute nothing")
    p.add_argument("--report", metavar="FILE", help="also write the verdicts as Markdown")
    p.add_argument("--json", action="store_true")
    add_resource_arguments(p)
    _add_sampled_arguments(p)
    p.set_defaults(handler=_run_verify)


_EXHAUSTIVE_ONLY = ("max_sites", "max_states")
_SAMPLED_ONLY = ("sites", "spacing", "samples", "seed", "density", "max_steps")


def _add_sampled_arguments(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("sampled", "large rings: random states evolved to their exact cycles (--sampled)")
    g.add_argument("--sampled", action="store_true",
                   help="check the claims on the attractors reached from random states of large uniform rings")
    g.add_argument("--sites", type=_range_list, metavar="LIST", help="ring sizes N (default 100,1000)")
    g.add_argument("--spacing", type=_range_list, metavar="LIST", help="booth spacings L = N/K (default 3,5,10)")
    g.add_argument("--samples", type=int, metavar="K", help="random states per (ring, n) (default 32)")
    g.add_argument("--seed", type=int, metavar="S", help="seed; each case derives its own (default 0)")
    g.add_argument("--density", metavar="LIST",
                   help="densities P/Q,... (default: the lowest, middle and highest n of each piece of Theorem 1)")
    g.add_argument("--max-steps", type=int, metavar="M",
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
                       densities, 10**6 if args.max_steps is None else args.max_steps)


def _grid(args: argparse.Namespace) -> Grid:
    max_sites = args.max_sites if args.max_sites is not None else (7 if args.quick else 12)
    max_states = args.max_states if args.max_states is not None else (20_000 if args.quick else 250_000)
    return Grid(max_sites, args.min_sites, args.vmax, args.t_wait, max_states)


def _chosen_claims(args: argparse.Namespace) -> tuple[Claim, ...]:
    extra = [c for path in args.claims_from for c in load_claims(path)]
    names = None if args.claims is None else [n for n in args.claims.split(",") if n.strip()]
    return resolve_claims(names, extra)


def _run_verify(args: argparse.Namespace) -> int:
    if args.list_claims:
        return _list_claims(_chosen_claims(args))
    return _emit_verdicts(args, _compute_verdicts(args))


def _compute_verdicts(args: argparse.Namespace) -> Verdicts:
    if not args.sampled and any(getattr(args, name) is not None for name in _SAMPLED_ONLY):
        raise UsageError("--sites, --spacing, --samples, --seed, --density and --max-steps need --sampled")
    grid, claims = _sampled_grid(args) if args.sampled else _grid(args), _chosen_claims(args)
    if args.jobs < 1:
        raise UsageError(f"--jobs must be at least 1, got {args.jobs}")
    path = Path(args.store) if args.store is not None else default_store_path()
    _check_outputs(path, args.report)
    run: Callable[..., Verdicts] = verify
    if args.sampled:
        from recurrence.sampled import verify_sampled as run
    with ResultStore(path, readonly=args.from_store) as store:
        return run(grid, claims, store=store, jobs=args.jobs, scheduler=args.scheduler,
                   max_memory=args.max_memory, progress=False if args.quiet else None,
                   from_store=args.from_store)


def _check_outputs(store: Path, report: str | None) -> None:
    """Refuse, before anything is computed or written, a report that would overwrite the store."""
    if report is None:
        return
    target = Path(report)
    if report == "" or target.is_dir():
        raise UsageError(f"--report needs a file name, got {report!r}")
    guarded = [Path(f"{store}{suffix}") for suffix in ("", "-wal", "-shm", "-journal")]
    if any(_same_file(target, g) for g in guarded):
        raise UsageError(f"--report {report} would overwrite the results store {store}")
    if not target.resolve().parent.is_dir():
        raise UsageError(f"cannot write the report {report}: its directory does not exist")


def _same_file(a: Path, b: Path) -> bool:
    if a.exists() and b.exists():
        return os.path.samefile(a, b)
    return a.resolve() == b.resolve()


def _emit_verdicts(args: argparse.Namespace, verdicts: Verdicts) -> int:
    if args.report:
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
    for c in claims:
        print(f"{c.name}  ({c.source})")
        print(f"  claim:   {c.quote}")
        print(f"  checked: {c.precise}")
        if c.hypothesis:
            print(f"  when:    {c.hypothesis}")
    return 0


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
    ring = ring_from_args(args)
    pattern = parse_pattern(args.pattern)
    counts = [args.cars] if args.cars is not None else list(range(1, ring.sites + 1))
    rows = []
    for n in counts:
        r = check_pattern(explore(ring, n, max_memory=args.max_memory, progress=False if args.quiet else None),
                          pattern)
        rows.append((n, r))
    if args.json:
        print_json({"pattern": pattern.text, "results": [_pattern_json(ring, n, r) for n, r in rows]})
        return 0
    print(f"pattern {pattern.text} on N = {ring.sites}, booths at {list(ring.booths)}, "
          f"V_max = {ring.vmax}, t_wait = {ring.t_wait}")
    for n, r in rows:
        verdict = ("never occurs" if r.matching == 0 else
                   "survives into the recurrent states" if r.absent_from is None else
                   f"absent from T^{r.absent_from}(S)")
        witness = "" if r.witness is None else f"; witness {format_state(ring, r.witness)}"
        print(f"  n = {n:>3}: {r.matching:,} states match, {verdict}{witness}")
        if args.diagram and r.start is not None:
            print(spacetime_diagram(analyze_orbit(ring, r.start)))
    return 0


def _pattern_json(ring: Ring, n: int, r: PatternResult) -> dict[str, Any]:
    return {"cars": n, "matching": r.matching, "absent_from": r.absent_from,
            "survives": r.matching > 0 and r.absent_from is None, "height": r.height,
            "witness": None if r.witness is None else format_state(ring, r.witness),
            "start": None if r.start is None else format_state(ring, r.start)}


_SUBCOMMANDS: list[Callable[[Any], None]] = [
    _add_verify, _add_pattern, _add_orbit, _add_theorem, _add_states, _add_ensemble, _add_plot,
]
