"""``recurrence scan``: a tidy table, one row per (ring, car count, attractor), as text, CSV or JSON.

The CSV has the columns of :data:`recurrence.tables.COLUMNS` with a ``<name>_float`` column beside each
exact one (as :meth:`recurrence.tables.Scan.to_pandas` has), exact values as ``p/q`` and lists (booth
sites, per-booth waits) as JSON arrays; a file written is said on standard error.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import sys
from fractions import Fraction
from typing import Any

from recurrence import tables
from recurrence._exact import exact
from recurrence._paths import check_output
from recurrence.cli.options import BOOTHS, UsageError, add_json, add_resources, add_t_wait, progress
from recurrence.cli.output import note, write_text
from recurrence.cli.values import path, ranges, rules
from recurrence.model import MAX_SITES, MAX_VMAX, Ring
from recurrence.tables import COLUMNS, Scan

__all__ = ["CSV_COLUMNS", "EXACT_COLUMNS", "add", "run", "scan_csv"]

EXACT_COLUMNS = ("density", "mean_speed", "flux", "ensemble_mean_speed", "prediction")
"""The exact columns of a scan, each followed in the CSV by its ``_float`` column."""

CSV_COLUMNS = tuple(c for name in COLUMNS for c in ((name, f"{name}_float") if name in EXACT_COLUMNS else (name,)))
"""The columns of ``scan --csv``, in order."""


def add(sub: Any) -> None:
    """Add ``scan`` to the subcommands ``sub``."""
    p = sub.add_parser("scan", help="a tidy table: one row per (ring, car count, attractor), CSV or JSON",
                       description="Explore S(N, n) for every ring and car count given and print one row per "
                                   "attractor: the ring, n, rho, the period, exact <V>, flux, basin size, the "
                                   "ensemble <V> and Theorem 1's prediction.")
    p.add_argument("--sites", type=ranges("sites", 1, MAX_SITES), required=True, metavar="LIST",
                   help="ring sizes, e.g. 10,12 or 8-12")
    p.add_argument("--booths", type=BOOTHS, required=True, metavar="K",
                   help="K uniform booths on each ring (0: no booths)")
    p.add_argument("--vmax", type=ranges("vmax", 1, MAX_VMAX), required=True, metavar="LIST",
                   help="values of V_max, e.g. 1-3 or 2,4: one ring each")
    add_t_wait(p, "axis", required=True)
    p.add_argument("--rule", type=rules, default=("tollbooth",), metavar="LIST",
                   help="rules, e.g. tollbooth,fi (default: tollbooth, the paper's)")
    p.add_argument("--cars", type=ranges("cars", 0, MAX_SITES), metavar="LIST",
                   help="car counts (default 1..N of each ring)")
    p.add_argument("--compare", action="store_true",
                   help="print one line per car count with each rule's attractor <V> side by side")
    p.add_argument("--csv", type=path, metavar="FILE",
                   help="write the table as CSV to FILE ('-' for standard output)")
    add_json(p, "print the table as JSON")
    add_resources(p)
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """Handle ``recurrence scan``."""
    table = _compute(args)
    return _emit(args, table)


def _compute(args: argparse.Namespace) -> Scan:
    if args.csv == "-" and (args.json or args.compare):
        raise UsageError(f"--csv - and {'--json' if args.json else '--compare'} both write to standard output: "
                         "choose one")
    if args.compare and args.json:
        raise UsageError("--compare and --json both write to standard output: choose one")
    if args.csv not in (None, "-"):
        check_output(args.csv, "--csv")
    rings = [Ring.uniform(n, args.booths, v, t, rule) for n in args.sites for v in args.vmax for t in args.t_wait
             for rule in args.rule]
    return tables.scan(rings, args.cars, max_memory=args.max_memory, progress=progress(args), max_time=args.max_time)


def scan_csv(table: Scan) -> str:
    """The table as CSV: :data:`CSV_COLUMNS`, exact values as ``p/q`` beside their floats, lists as JSON arrays.

    >>> text = scan_csv(tables.scan(Ring(4, (0, 2), vmax=1, t_wait=(0, 1)), cars=[2]))
    >>> print(text.splitlines()[0][:80])
    sites,booth_sites,vmax,t_wait,rule,cars,density,density_float,period,mean_speed,
    >>> print(text.splitlines()[1])
    4,"[0, 2]",1,"[0, 1]",tollbooth,2,1/2,0.5,...
    """
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for row in table:
        cells = {k: _cell(v) for k, v in row.to_dict().items()}
        cells.update({f"{k}_float": _float(getattr(row, k)) for k in EXACT_COLUMNS})
        writer.writerow([cells[c] for c in CSV_COLUMNS])
    return out.getvalue()


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, list):
        return json.dumps(value)
    return str(exact(value)) if isinstance(value, Fraction) else str(value)


def _float(value: Fraction | None) -> str:
    return "" if value is None else repr(float(value))


def _emit(args: argparse.Namespace, table: Scan) -> int:
    if args.compare:
        print(table.compare(), end="")
    elif args.csv == "-":
        sys.stdout.write(scan_csv(table))
    elif args.csv is not None:
        write_text(args.csv, scan_csv(table))
        note(f"wrote {len(table)} rows to {args.csv}")
    if args.json:
        print(table.to_json())
    elif args.csv is None and not args.compare:
        print(table.to_csv().replace(",", "\t"), end="")
    return 0
