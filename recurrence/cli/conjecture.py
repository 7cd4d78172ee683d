"""The ``recurrence conjecture`` command: the piecewise formula of ``⟨V⟩(ρ)`` of a family, found blind.

Bad input (a family not well defined, a ``--max-sites`` beyond memory or time, an output file that cannot
be written) is one line and exit code 2, before anything is computed or written.
"""

from __future__ import annotations

import argparse
import os
from typing import Any

from recurrence._paths import check_output
from recurrence.cli.options import (
    UsageError,
    add_json,
    add_resources,
    add_rule,
    add_seed,
    add_t_wait,
    progress,
)
from recurrence.cli.output import note, print_json
from recurrence.cli.plot import FORMATS
from recurrence.cli.values import VMAX, integer, path
from recurrence.conjecture.core import conjecture
from recurrence.conjecture.record import Conjecture, latex, piecewise
from recurrence.model import MAX_SITES

__all__ = ["add", "run"]


def add(sub: Any) -> None:
    """Add ``conjecture`` to the subcommands ``sub`` of the ``recurrence`` parser.

    >>> from recurrence.cli import build_parser
    >>> build_parser().parse_args(["conjecture", "--spacing", "3", "--vmax", "2", "--t-wait", "1"]).spacing
    3
    """
    p = sub.add_parser("conjecture", help="the piecewise formula of <V>(rho) of a family of rings, found from "
                                          "exact data and checked on held-out rings",
                       description="Explore every sector of every ring of a family exhaustively, fit the fewest "
                                   "exact pieces (a + b rho)/(c + d rho) to the attractors' <V>, and test them on "
                                   "larger rings the fit never saw.")
    g = p.add_argument_group("family")
    shape = g.add_mutually_exclusive_group(required=True)
    shape.add_argument("--spacing", type=integer("spacing", 1, MAX_SITES), metavar="L",
                       help="uniform booths L sites apart: every ring of K booths with K*L <= --max-sites")
    shape.add_argument("--booths", type=integer("booth count", 0, 0), metavar="0",
                       help="0: rings without booths, every N <= --max-sites")
    g.add_argument("--vmax", type=VMAX, required=True, metavar="V", help="V_max")
    add_t_wait(g, "per booth", help="one t_wait for every booth, or the waits of consecutive booths, repeating "
                                   "along the ring (1,2: alternate booths); needed with --spacing")
    add_rule(g, help="the rule T: tollbooth (the paper's, default) or fi")
    g.add_argument("--max-sites", type=integer("max sites", 1, MAX_SITES), metavar="N",
                   help="the largest ring fitted on (default: the largest within a work budget of about 15 s)")
    h = p.add_argument_group("held-out checks")
    h.add_argument("--no-held-out", action="store_true", help="fit only, test on no other ring")
    h.add_argument("--held-out-rings", type=integer("held-out rings", 0, 10), default=1, metavar="M",
                   help="larger rings of the family explored exhaustively after the fit (default 1)")
    h.add_argument("--large-sites", type=integer("large sites", 1, 100_000), default=1000, metavar="N",
                   help="about how many sites the sampled held-out ring has (default 1000)")
    h.add_argument("--samples", type=integer("samples", 1, 10_000), default=4, metavar="S",
                   help="random states per density on the sampled ring (default 4)")
    add_seed(h, help="seed of the random states (default 0)")
    add_json(p, "print the conjecture as JSON")
    p.add_argument("--plot", type=path, metavar="FILE",
                   help="draw the points, pieces and exceptions on one fundamental diagram (.png, .svg, .pdf)")
    add_resources(p)
    p.set_defaults(handler=run)


def _check_plot(path: str | None) -> None:
    """Refuse, before computing, a figure that could not be written (format, directory, permissions)."""
    if path is None:
        return
    suffix = path.rsplit(".", 1)[-1].lower() if "." in path else ""
    if suffix not in FORMATS:
        raise UsageError(f"cannot tell the format of {path!r}: end it in .png, .svg or .pdf")
    folder = os.path.dirname(os.path.abspath(path))
    if os.path.isdir(path):
        raise UsageError(f"--plot needs a file name, {path!r} is a directory")
    if not os.path.isdir(folder):
        raise UsageError(f"cannot write {path}: its directory does not exist")
    if not os.access(folder, os.W_OK) or (os.path.exists(path) and not os.access(path, os.W_OK)):
        raise UsageError(f"cannot write {path}: permission denied")
    check_output(path, "--plot")
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise UsageError("--plot needs matplotlib: pip install recurrence[plot]") from None


def _family_args(args: argparse.Namespace) -> dict[str, Any]:
    if args.spacing is not None and args.t_wait is None:
        raise UsageError("the following arguments are required with --spacing: --t-wait")
    if args.spacing is None and args.t_wait is not None and len(set(args.t_wait)) > 1:
        raise UsageError("--booths 0 has no booths: per-booth waits are not defined")
    waits = args.t_wait if args.spacing is not None else (0,)
    return {"spacing": args.spacing or 0, "vmax": args.vmax, "t_wait": waits, "rule": args.rule}


def run(args: argparse.Namespace) -> int:
    """Run ``recurrence conjecture``; returns the exit code.

    >>> from recurrence.cli import main
    >>> main(["conjecture", "--booths", "0", "--vmax", "1", "--rule", "fi", "--max-sites", "6", "--no-held-out",
    ...       "--quiet"])  # doctest: +ELLIPSIS
    conjecture for no booths, V_max = 1, rule fi
    ...
      Fukui–Ishibashi: recovered exactly
    ...
    0
    """
    result = _compute(args)
    return _emit(args, result)


def _compute(args: argparse.Namespace) -> Conjecture:
    family = _family_args(args)
    _check_plot(args.plot)
    if args.max_sites is not None and args.max_sites < (family["spacing"] or 1) * len(family["t_wait"]):
        raise UsageError(f"--max-sites {args.max_sites} holds no ring of the family")
    result: Conjecture = conjecture(**family, max_sites=args.max_sites, held_out=not args.no_held_out,
                        held_out_rings=args.held_out_rings, large_sites=args.large_sites, samples=args.samples,
                        seed=args.seed, max_memory=args.max_memory, progress=progress(args))
    return result


def _emit(args: argparse.Namespace, result: Conjecture) -> int:
    if args.json:
        print_json(result.to_dict())
    else:
        print(result.table(), end="")
        for b in result.branches:
            if b.pieces:
                name = "" if b.branch == "single" else f" ({b.branch} branch)"
                print(f"\nsympy{name}: {piecewise(b)}")
                print(f"LaTeX{name}: {latex(b)}")
    if args.plot is not None:
        _save(result, args.plot)
    return 0


def _save(result: Conjecture, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    from recurrence.conjecture.plot import conjecture_figure

    fig = conjecture_figure(result)
    try:
        fig.savefig(path, format=path.rsplit(".", 1)[-1].lower(), dpi=150)
    except OSError as exc:
        raise UsageError(f"cannot write {path}: {exc.strerror or exc}") from None
    note(f"wrote {path}")
