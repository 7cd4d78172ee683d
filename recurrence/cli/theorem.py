"""``recurrence theorem``: Theorem 1 of the paper evaluated exactly (case, critical densities, regimes)."""

from __future__ import annotations

import argparse
from fractions import Fraction
from typing import Any

from recurrence._exact import exact
from recurrence.cli.measures import density
from recurrence.cli.options import SITES, UsageError, add_json, add_t_wait
from recurrence.cli.output import print_json
from recurrence.cli.values import VMAX, integer
from recurrence.model import MAX_SITES, Ring
from recurrence.theorem import critical_densities, mean_speed, regime, regimes, theorem_case

__all__ = ["add", "run", "theorem_json"]

_CASES = {"a": "t_wait = 0", "b": "t_wait > 0 and 1/d = 1 mod V_max", "c": "t_wait > 0 and 1/d != 1 mod V_max"}


def add(sub: Any) -> None:
    """Add ``theorem`` to the subcommands ``sub``."""
    p = sub.add_parser("theorem", help="Theorem 1: case, critical densities, exact <V>",
                       description="Evaluate Theorem 1 of the paper exactly.")
    p.add_argument("--vmax", type=VMAX, required=True, metavar="V", help="V_max, at least 1")
    add_t_wait(p, "one", required=True)
    p.add_argument("--booth-density", type=density("booth density"), metavar="P/Q", help="d_booth = 1/L")
    p.add_argument("--sites", type=SITES, metavar="N", help="with --booths: d_booth = K/N")
    p.add_argument("--booths", type=integer("booth count", 1, MAX_SITES), metavar="K",
                   help="the number K of booths, with --sites N (d_booth = K/N)")
    p.add_argument("--density", type=density("density"), metavar="P/Q", help="evaluate <V> at this density")
    add_json(p)
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """Handle ``recurrence theorem``."""
    data = theorem_json(args.vmax, args.t_wait, _booth_density(args), args.density)
    return _emit(args, data)


def theorem_json(vmax: int, t_wait: int, d: Fraction, rho: Fraction | None) -> dict[str, Any]:
    """What ``theorem --json`` prints: the case, the critical densities and, at ``rho``, the regime and ``<V>``.

    >>> theorem_json(2, 0, Fraction(1, 10), Fraction(1, 2))
    {'case': 'a', 'critical_densities': {'rho_a': '1/4'}, 'density': '1/2', 'regime': 'a2', 'mean_speed': '1'}
    """
    data: dict[str, Any] = {"case": theorem_case(vmax, t_wait, d),
                            "critical_densities": {k: exact(v) for k, v in critical_densities(vmax, t_wait, d).items()}}
    if rho is not None:
        data["density"] = exact(rho)
        data["regime"] = regime(rho, vmax, t_wait, d).name
        data["mean_speed"] = exact(mean_speed(rho, vmax, t_wait, d))
    return data


def _booth_density(args: argparse.Namespace) -> Fraction:
    if args.booth_density is not None:
        if args.sites is not None or args.booths is not None:
            raise UsageError("give either --booth-density or --sites with --booths, not both")
        return Fraction(args.booth_density)
    if args.sites is None or args.booths is None:
        raise UsageError("give --booth-density P/Q, or --sites N with --booths K")
    return Ring.uniform(args.sites, args.booths, args.vmax, args.t_wait).booth_density


def _emit(args: argparse.Namespace, data: dict[str, Any]) -> int:
    if args.json:
        print_json(data)
        return 0
    d = _booth_density(args)
    print(f"case ({data['case']}): {_CASES[data['case']]}")
    for name, value in data["critical_densities"].items():
        print(f"  {name} = {value}")
    print("regimes:")
    for r in regimes(args.vmax, args.t_wait, d):
        interval = "rho = 1" if r.lower == r.upper else (
            f"{r.lower} < rho {'<' if r.upper_open else '<='} {r.upper}")
        print(f"  {r.name}  {interval:<19}  <V> = {r.formula}")
    if args.density is not None:
        print(f"at rho = {args.density}: regime {data['regime']}, <V> = {data['mean_speed']}")
    return 0
