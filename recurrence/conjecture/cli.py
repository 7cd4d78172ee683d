"""The ``recurrence conjecture`` command: the piecewise formula of ``⟨V⟩(ρ)`` of a family, found blind.

:func:`add_subparser` adds the command to the parser of :mod:`recurrence.cli`; :func:`run` runs it.
Bad input (a family not well defined, a ``--max-sites`` beyond memory or time, an output file that cannot
be written) is one line and exit code 2, before anything is computed or written.
"""

from __future__ import annotations

import argparse
import os
from typing import Any

from recurrence.errors import ModelError
from recurrence.model import MAX_SITES

__all__ = ["add_subparser", "run"]

_FORMATS = ("png", "svg", "pdf")


def add_subparser(sub: Any) -> None:
    """Add ``conjecture`` to the subcommands ``sub`` of the ``recurrence`` parser.

    >>> from recurrence.cli import build_parser
    >>> build_parser().parse_args(["conjecture", "--spacing", "3", "--vmax", "2", "--t-wait", "1"]).spacing
    3
    """
    from recurrence import cli

    p = sub.add_parser("conjecture", help="the piecewise formula of <V>(rho) of a family of rings, found from "
                                          "exact data and checked on held-out rings",
                       description="Explore every sector of every ring of a family exhaustively, fit the fewest "
                                   "exact pieces (a + b rho)/(c + d rho) to the attractors' <V>, and test them on "
                                   "larger rings the fit never saw.")
    g = p.add_argument_group("family")
    shape = g.add_mutually_exclusive_group(required=True)
    shape.add_argument("--spacing", type=cli._integer("spacing", 1, MAX_SITES), metavar="L",
                       help="uniform booths L sites apart: every ring of K booths with K*L <= --max-sites")
    shape.add_argument("--booths", type=cli._integer("booth count", 0, 0), metavar="0",
                       help="0: rings without booths, every N <= --max-sites")
    g.add_argument("--vmax", type=cli._VMAX, required=True, metavar="V", help="V_max")
    g.add_argument("--t-wait", type=cli._T_WAITS, metavar="W[,W2,...]",
                   help="one t_wait for every booth, or the waits of consecutive booths, repeating along the ring "
                        "(1,2: alternate booths); needed with --spacing")
    g.add_argument("--rule", type=cli._rule, default="tollbooth", metavar="NAME",
                   help="the rule T: tollbooth (the paper's, default) or fi")
    g.add_argument("--max-sites", type=cli._integer("max sites", 1, MAX_SITES), metavar="N",
                   help="the largest ring fitted on (default: the largest within a work budget of about 15 s)")
    h = p.add_argument_group("held-out checks")
    h.add_argument("--no-held-out", action="store_true", help="fit only, test on no other ring")
    h.add_argument("--held-out-rings", type=cli._integer("held-out rings", 0, 10), default=1, metavar="M",
                   help="larger rings of the family explored exhaustively after the fit (default 1)")
    h.add_argument("--large-sites", type=cli._integer("large sites", 1, 100_000), default=1000, metavar="N",
                   help="about how many sites the sampled held-out ring has (default 1000)")
    h.add_argument("--samples", type=cli._integer("samples", 1, 10_000), default=4, metavar="S",
                   help="random states per density on the sampled ring (default 4)")
    h.add_argument("--seed", type=cli._SEED, default=0, metavar="SEED", help="seed of the random states")
    p.add_argument("--json", action="store_true", help="print the conjecture as JSON")
    p.add_argument("--plot", type=cli._path, metavar="FILE",
                   help="draw the points, pieces and exceptions on one fundamental diagram (.png, .svg, .pdf)")
    cli.add_resource_arguments(p)
    p.set_defaults(handler=run)


def _check_plot(path: str | None) -> None:
    """Refuse, before computing, a figure that could not be written (format, directory, permissions)."""
    from recurrence.cli import UsageError

    if path is None:
        return
    suffix = path.rsplit(".", 1)[-1].lower() if "." in path else ""
    if suffix not in _FORMATS:
        raise UsageError(f"cannot tell the format of {path!r}: end it in .png, .svg or .pdf")
    folder = os.path.dirname(os.path.abspath(path))
    if os.path.isdir(path):
        raise UsageError(f"--plot needs a file name, {path!r} is a directory")
    if not os.path.isdir(folder):
        raise UsageError(f"cannot write {path}: its directory does not exist")
    if not os.access(folder, os.W_OK) or (os.path.exists(path) and not os.access(path, os.W_OK)):
        raise UsageError(f"cannot write {path}: permission denied")
    from recurrence._paths import check_output

    try:
        check_output(path, "--plot")
    except ModelError as exc:
        raise UsageError(str(exc)) from None
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise UsageError("--plot needs matplotlib: pip install recurrence[plot]") from None


def _family_args(args: argparse.Namespace) -> dict[str, Any]:
    from recurrence.cli import UsageError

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
    from recurrence.cli import print_json
    from recurrence.conjecture.core import conjecture
    from recurrence.conjecture.record import latex, piecewise

    family = _family_args(args)
    _check_plot(args.plot)
    if args.max_sites is not None and args.max_sites < (family["spacing"] or 1) * len(family["t_wait"]):
        raise ModelError(f"--max-sites {args.max_sites} holds no ring of the family")
    result = conjecture(**family, max_sites=args.max_sites, held_out=not args.no_held_out,
                        held_out_rings=args.held_out_rings, large_sites=args.large_sites, samples=args.samples,
                        seed=args.seed, max_memory=args.max_memory, progress=False if args.quiet else None)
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
        _save(result, args.plot, quiet=args.json)  # standard output holds only the JSON
    return 0


def _save(result: Any, path: str, quiet: bool) -> None:
    import matplotlib

    matplotlib.use("Agg")
    from recurrence.cli import UsageError
    from recurrence.conjecture.plot import conjecture_figure

    fig = conjecture_figure(result)
    try:
        fig.savefig(path, format=path.rsplit(".", 1)[-1].lower(), dpi=150)
    except OSError as exc:
        raise UsageError(f"cannot write {path}: {exc.strerror or exc}") from None
    if not quiet:
        print(f"wrote {path}")
