"""``recurrence pattern``: how long a local pattern survives, the smallest ``k`` with it absent from ``T^k(S)``."""

from __future__ import annotations

import argparse
from typing import Any

from recurrence import exploration
from recurrence._progress import Progress, sector_note
from recurrence.cli.options import CARS, add_json, add_resources, add_ring, add_symmetry, progress, ring_from_args
from recurrence.cli.output import print_json, ring_words
from recurrence.cli.states import check_explore_time
from recurrence.errors import RecurrenceError
from recurrence.indexing import state_space_size
from recurrence.model import Ring, format_state
from recurrence.orbits import analyze_orbit, spacetime_diagram
from recurrence.patterns import Pattern, PatternResult, check_pattern, parse_pattern
from recurrence.records import ring_to_dict

__all__ = ["add", "pattern_json", "run"]


def add(sub: Any) -> None:
    """Add ``pattern`` to the subcommands ``sub``."""
    p = sub.add_parser("pattern", help="how long a local pattern survives: smallest k absent from T^k(S)",
                       description="For each car count, the smallest k with the pattern absent from "
                                   "T^k(S), or that it survives into the recurrent states, with a witness.")
    add_ring(p)
    p.add_argument("--pattern", required=True, help="e.g. '[1]01' (see recurrence.patterns)")
    p.add_argument("--cars", type=CARS, metavar="n", help="one car count (default: every 1..N)")
    add_resources(p)
    add_symmetry(p)
    p.add_argument("--diagram", action="store_true", help="print each witness's orbit")
    add_json(p)
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """Handle ``recurrence pattern``: each car count's row is printed as soon as it is found."""
    ring = ring_from_args(args)
    pattern = parse_pattern(args.pattern, ring)
    counts = [args.cars] if args.cars is not None else list(range(1, ring.sites + 1))
    exploration.check_sectors(ring, counts, args.max_memory, symmetry=not args.no_symmetry)  # the whole run, up front
    check_explore_time(args, [(ring, n) for n in counts if n <= ring.sites], not args.no_symmetry)
    if not args.json:
        print(f"pattern {pattern.text} on {ring_words(ring)}")
    rows: list[PatternResult] = []
    sizes = [state_space_size(ring, n) for n in counts]
    try:
        with Progress(sum(sizes), "states", progress(args)) as bar:
            for n, size in zip(counts, sizes, strict=True):
                bar.note(sector_note(ring, n, size))
                e = exploration.explore(ring, n, max_memory=args.max_memory, progress=progress(args),
                                       symmetry=not args.no_symmetry)
                rows.append(check_pattern(e, pattern))
                bar.advance(size)
                if not args.json:
                    with bar.aside():
                        _print_row(ring, args.diagram, rows[-1])
            bar.note("")
    except RecurrenceError as exc:  # show what was finished before stopping
        if args.json:
            print_json({**pattern_json(ring, pattern, rows), "stopped": str(exc)})
        raise
    if args.json:
        print_json(pattern_json(ring, pattern, rows))
    return 0


def pattern_json(ring: Ring, pattern: Pattern, rows: list[PatternResult]) -> dict[str, Any]:
    """What ``pattern --json`` prints: the ring, the pattern and each car count's own record
    (:meth:`~recurrence.patterns.PatternResult.to_dict`) with ``survives`` added.

    >>> ring = Ring.uniform(6, 1, vmax=2, t_wait=1)
    >>> r = check_pattern(exploration.explore(ring, 2), "[1]01")
    >>> pattern_json(ring, parse_pattern("[1]01", ring), [r])["results"][0]["survives"]
    False
    """
    return {"ring": ring_to_dict(ring), "pattern": pattern.text,
            "results": [{**r.to_dict(exact=True), "survives": r.matching > 0 and r.absent_from is None} for r in rows]}


def _print_row(ring: Ring, diagram: bool, r: PatternResult) -> None:
    verdict = ("never occurs" if r.matching == 0 else
               "survives into the recurrent states" if r.absent_from is None else
               f"absent from T^{r.absent_from}(S)")
    witness = "" if r.witness is None else f"; witness {format_state(ring, r.witness)}"
    print(f"  n = {r.cars:>3}: {r.matching:,} states match, {verdict}{witness}", flush=True)
    if diagram and r.start is not None:
        print(spacetime_diagram(analyze_orbit(ring, r.start)))
