"""``recurrence plot``: draw a figure (fig1, diagram, spacetime, cascade, basins) to PNG, SVG or PDF.

Plotting needs matplotlib (``pip install recurrence[plot]``), imported only when a figure is drawn.
"""

from __future__ import annotations

import argparse
from typing import Any

from recurrence._paths import check_output
from recurrence.cli.measures import read_density
from recurrence.cli.options import (
    CARS,
    Parser,
    UsageError,
    add_max_memory,
    add_quiet,
    add_ring,
    add_rule,
    add_seed,
    add_t_wait,
    progress,
    ring_from_args,
)
from recurrence.cli.values import MAX_SAMPLES, VMAX, integer, integers, read_int
from recurrence.errors import RecurrenceError
from recurrence.exploration import analyze_state_space, check_sectors
from recurrence.model import MAX_SITES, parse_state
from recurrence.orbits import analyze_orbit
from recurrence.plots.style import figure_width

__all__ = ["FORMATS", "MAX_PIXELS", "add", "run"]

FORMATS = ("png", "svg", "pdf")
"""The formats a figure is written in, told by the extension of ``-o``."""

MAX_PIXELS = 10**8
"""The most pixels a figure is drawn with (``--dpi`` times the figure's size in inches, squared)."""

_RING_SIZES = integers("ring size", 1, MAX_SITES, empty=True)


def add(sub: Any) -> None:
    """Add ``plot`` and its figures to the subcommands ``sub``."""
    p = sub.add_parser(
        "plot", help="draw a figure (fig1, diagram, spacetime, cascade, basins) to PNG, SVG or PDF",
        description="Draw a figure; the format follows the extension of -o FILE (.png, .svg, .pdf). "
                    "Needs matplotlib: pip install recurrence[plot].")
    figures = p.add_subparsers(dest="figure", required=True, parser_class=Parser)
    q = _figure(figures, "fig1", "the paper's Fig. 1: <V> against rho in its three cases, with exact ring points "
                                 "(about 15 s with the defaults; the README's docs/fig1.png)")
    _add_points(q, "10,20", "50")
    q = _figure(figures, "diagram", "fundamental diagram <V>(rho) and J(rho) of Theorem 1 with exact ring points")
    q.add_argument("--vmax", type=VMAX, required=True, metavar="V", help="V_max, at least 1")
    add_t_wait(q, "one", required=True)
    q.add_argument("--booth-density", required=True, metavar="P/Q", help="d_booth = 1/L")
    q.add_argument("--quantity", choices=("both", "speed", "flux"), default="both",
                   help="draw <V>(rho), J(rho) or both (default both)")
    add_rule(q, help="the rule of the rings: tollbooth (the paper's, default, with Theorem 1's curve) or fi "
                     "(points only: no formula)")
    _add_points(q, "", "")
    add_max_memory(q)
    q = _figure(figures, "spacetime", "space-time diagram of the orbit of one state")
    add_ring(q)
    q.add_argument("--state", required=True, help="the initial state in text notation")
    q.add_argument("--periods", type=integer("periods", None, 10**6), default=2,
                   help="periods of the cycle shown (default 2)")
    q = _figure(figures, "cascade", "the image cascade, the size of T^k(S) against k, one line per car count")
    add_ring(q)
    q.add_argument("--cars", type=integers("cars", 0, MAX_SITES), metavar="n,...", help="car counts (default 1..N-1)")
    add_max_memory(q)
    q = _figure(figures, "basins", "the state graph of a tiny ring: attractor cycles, transient trees, "
                                   "Garden-of-Eden leaves")
    add_ring(q)
    q.add_argument("--cars", type=CARS, required=True, metavar="n", help="the number of cars n")
    q.add_argument("--part", type=_part, default="all", help="all, recurrent, or an attractor index")
    q.add_argument("--labels", action=argparse.BooleanOptionalAction, default=None,
                   help="write state labels (default: for at most 30 states, when no two overlap)")
    p.set_defaults(handler=run)


def _figure(figures: Any, name: str, help_text: str) -> argparse.ArgumentParser:
    q: argparse.ArgumentParser = figures.add_parser(name, help=help_text, description=help_text)
    q.add_argument("-o", "--output", required=True, metavar="FILE", help="output file: .png, .svg or .pdf")
    q.add_argument("--dpi", type=integer("dpi", None, 10_000), default=150,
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


def _add_points(q: argparse.ArgumentParser, sites: str, sample_sites: str) -> None:
    q.add_argument("--sites", type=_RING_SIZES, default=_RING_SIZES(sites) if sites else None, metavar="N,...",
                   help=f"ring sizes analysed exhaustively: every attractor and the ensemble mean; car counts "
                        f"with more than 10^6 states are sampled instead "
                        f"(default {sites or 'L and 2L, L = 1/d_booth'})")
    q.add_argument("--sample-sites", type=_RING_SIZES, default=_RING_SIZES(sample_sites), metavar="N,...",
                   help=f"ring sizes sampled with random states (default {sample_sites or 'none'})")
    q.add_argument("--samples", type=integer("samples", None, MAX_SAMPLES), default=3, metavar="M",
                   help="random states per car count on sampled rings (default 3)")
    add_seed(q, help="seed of the random states of sampled rings, as for recurrence ensemble (default 0)")
    add_quiet(q)


def run(args: argparse.Namespace) -> int:
    """Handle ``recurrence plot``."""
    fig = _draw(args)
    return _save(fig, args)


def _draw(args: argparse.Namespace) -> Any:
    """The figure asked for, after checking the output format, the options and matplotlib."""
    suffix = args.output.rsplit(".", 1)[-1].lower() if "." in args.output else ""
    if suffix not in FORMATS:
        raise UsageError(f"cannot tell the format of {args.output!r}: end it in .png, .svg or .pdf")
    if args.dpi < 1:  # the plot's options are kept as they were: some of their bounds are checked here
        raise UsageError(f"--dpi must be at least 1, got {args.dpi}")
    if getattr(args, "samples", 1) < 1:
        raise UsageError(f"--samples must be at least 1, got {args.samples}")
    check_output(args.output, "")
    try:  # matplotlib is optional: imported only to draw
        import matplotlib

        matplotlib.use("Agg")
        from recurrence import plots
    except ImportError:
        raise UsageError("plotting needs matplotlib: pip install recurrence[plot]") from None
    look: dict[str, Any] = {"width": args.width, **({"title": None} if args.no_title else {})}
    if args.figure == "fig1":
        return plots.figure1(sites=args.sites, sample_sites=args.sample_sites, samples=args.samples,
                             seed=args.seed, progress=progress(args), **look)
    if args.figure == "diagram":
        d = read_density(args.booth_density, "booth density")
        points = plots.diagram_points(args.vmax, args.t_wait, d, sites=args.sites, sample_sites=args.sample_sites,
                                      samples=args.samples, seed=args.seed, max_memory=args.max_memory,
                                      progress=progress(args), rule=args.rule)
        return plots.fundamental_diagram(args.vmax, args.t_wait, d, points, quantity=args.quantity, rule=args.rule,
                                         **look)
    ring = ring_from_args(args)
    if args.figure == "spacetime":
        return plots.spacetime(analyze_orbit(ring, parse_state(ring, args.state)), periods=args.periods, **look)
    if args.figure == "cascade":
        cars = list(args.cars if args.cars is not None else range(1, ring.sites))
        check_sectors(ring, cars, args.max_memory)  # the whole run, before any sector is built
        return plots.image_cascade([analyze_state_space(ring, n, max_memory=args.max_memory) for n in cars], **look)
    return plots.basins(ring, args.cars, part=args.part, labels=args.labels, **look)


def _save(fig: Any, args: argparse.Namespace) -> int:
    width, height = (round(float(x) * args.dpi) for x in fig.get_size_inches())
    if width * height > MAX_PIXELS:
        raise UsageError(f"--dpi {args.dpi} would draw {width:,} x {height:,} pixels, more than {MAX_PIXELS:,}; "
                         f"use a smaller --dpi")
    try:
        fig.savefig(args.output, format=args.output.rsplit(".", 1)[-1].lower(), dpi=args.dpi)
    except OSError as exc:
        raise UsageError(f"cannot write {args.output}: {exc.strerror or exc}") from None
    print(f"wrote {args.output}")  # a figure is the result: its name is what plot prints
    return 0


def _figure_width(text: str) -> float:
    """A print width in inches (``7in``, ``17.8cm``, ``85mm``, ``504pt``) or a column preset."""
    try:
        return figure_width(text)
    except RecurrenceError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _part(text: str) -> str | int:
    """``all``, ``recurrent`` or an attractor index (ASCII digits)."""
    if text in ("all", "recurrent"):
        return text
    if not text.strip().isascii() or not text.strip().isdigit():
        raise argparse.ArgumentTypeError(f"expected all, recurrent or an attractor index, got {text!r}")
    return read_int(text, "attractor index", 0, 10**9)
