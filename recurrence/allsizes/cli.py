"""The ``prove`` subcommand: decide patterns for every ring size of a family at once.

``--steps k`` asks whether a pattern occurs in ``T^k(S)`` (:func:`~recurrence.allsizes.image.prove_image`);
``--recurrent`` searches for a certificate that no recurrent state shows it
(:func:`~recurrence.allsizes.recurrent.prove_recurrent`), optionally written with ``--certificate FILE``;
``--check-certificate FILE`` re-checks a certificate exactly, with no linear program (exit 0 valid, 1 invalid).
"""

from __future__ import annotations

import argparse
import importlib
import os
import tempfile
import time
from pathlib import Path
from typing import Any

__all__ = ["add_subparser", "run", "run_all_sizes"]


def add_subparser(sub: Any) -> None:
    """Register ``prove`` on the subcommand table of :func:`recurrence.cli.build_parser`."""
    from recurrence.allsizes.recurrent import MAX_WINDOW
    from recurrence.cli import _VMAX, _integer, _rule

    p = sub.add_parser("prove", help="decide patterns for every ring size at once",
                       description="Prove, for every ring size of a family at once, that a pattern occurs "
                                   "in T^k(S) for which K, or never occurs in a recurrent state.")
    mode = p.add_mutually_exclusive_group(required=True)
    mode.add_argument("--steps", type=_integer("steps", 1, 64), metavar="k", help="the image question T^k(S)")
    mode.add_argument("--recurrent", action="store_true", help="certify that no recurrent state shows a pattern")
    mode.add_argument("--check-certificate", metavar="FILE", help="re-check a certificate file exactly (no LP)")
    p.add_argument("--pattern", action="append", metavar="P", help="a pattern (repeatable), e.g. '11' or '[1]01'")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--spacing", type=_integer("spacing", 1, 64), metavar="L",
                       help="a booth every L sites (rings of K blocks of L sites)")
    where.add_argument("--booths", type=_integer("booths", 0, 0), metavar="0", help="0: rings without booths")
    p.add_argument("--vmax", type=_VMAX, metavar="V", help="V_max")
    p.add_argument("--t-wait", type=_integer("t_wait", 0, 64), metavar="W", help="every booth's wait")
    p.add_argument("--rule", type=_rule, default="tollbooth", metavar="NAME", help="the rule (default tollbooth)")
    p.add_argument("--density", metavar="'<=P/Q'", help="with --recurrent: only the densities rho <= P/Q (or >=)")
    p.add_argument("--max-window", type=_integer("max window", 1, MAX_WINDOW), default=4, metavar="m",
                   help=f"with --recurrent: the largest potential window tried (default 4, at most {MAX_WINDOW})")
    p.add_argument("--certificate", metavar="FILE", help="with --recurrent: write the certificate found here")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """Run ``prove``: 0 when answered (proved, occurs or unknown) or a certificate is valid, 1 when invalid."""
    from recurrence.cli import UsageError

    if args.check_certificate is not None:
        extra = [o for o, v in (("--pattern", args.pattern), ("--spacing", args.spacing), ("--vmax", args.vmax),
                                ("--certificate", args.certificate), ("--density", args.density)) if v is not None]
        if extra:
            raise UsageError(f"--check-certificate reads the family from the file; drop {extra[0]}")
        return _run_check(args)
    if not args.recurrent and (args.density is not None or args.certificate is not None):
        raise UsageError(f"{'--density' if args.density is not None else '--certificate'} needs --recurrent")
    family = _family(args)
    if not args.pattern:
        raise UsageError("give at least one --pattern")
    if args.steps is not None:
        return _run_image(args, family)
    return _run_recurrent(args, family)


def _family(args: argparse.Namespace) -> Any:
    from recurrence.allsizes.lifted import Family
    from recurrence.cli import UsageError

    if args.spacing is None and args.booths is None:
        raise UsageError("give --spacing L (a booth every L sites) or --booths 0 (no booths)")
    if args.vmax is None:
        raise UsageError("give --vmax")
    if args.spacing is not None and args.t_wait is None:
        raise UsageError("rings with booths need --t-wait")
    return Family(args.spacing, args.vmax, args.t_wait or 0, args.rule)


def _run_image(args: argparse.Namespace, family: Any) -> int:
    from recurrence.cli import print_json

    prove_image = importlib.import_module("recurrence.allsizes.image").prove_image
    start = time.perf_counter()
    proof = prove_image(family, args.pattern, args.steps)
    if args.json:
        print_json(proof.to_dict())
    else:
        print(f"patterns {', '.join(proof.patterns)} in T^{args.steps}(S), {family.describe()}")
        print(proof.summary())
        print(f"  {proof.reason}")
        print(f"  graph: {proof.graph.nodes:,} nodes, {proof.graph.edges:,} edges; {time.perf_counter() - start:.2f} s")
    return 0


def _run_recurrent(args: argparse.Namespace, family: Any) -> int:
    from recurrence.allsizes.certificate import parse_density
    from recurrence.allsizes.recurrent import prove_recurrent
    from recurrence.cli import print_json

    density = None if args.density is None else parse_density(args.density)
    target = None if args.certificate is None else _writable(args.certificate)
    start = time.perf_counter()
    proof = prove_recurrent(family, args.pattern, density=density, max_window=args.max_window)
    seconds = time.perf_counter() - start
    written = None
    if target is not None and proof.certificate is not None:
        _write(target, proof.certificate.to_json())
        written = str(target)
    if args.json:
        d = proof.to_dict()
        d["certificate_record"], d["certificate"] = d["certificate"], written
        print_json(d)
        return 0
    where = "" if density is None else f", density {density}"
    print(f"patterns {', '.join(proof.patterns)} never in a recurrent state? {family.describe()}{where}")
    print(proof.summary())
    if proof.status == "proved":
        print(f"  {proof.reason}")
    print(f"  graph: {proof.graph.nodes:,} nodes, {proof.graph.edges:,} edges; {seconds:.2f} s")
    if target is not None:
        print(f"  certificate written to {written}" if written else "  no certificate: nothing written")
    return 0


def _run_check(args: argparse.Namespace) -> int:
    from recurrence.allsizes.certificate import read_certificate
    from recurrence.allsizes.recurrent import check_certificate
    from recurrence.cli import print_json

    cert = read_certificate(args.check_certificate)
    result = check_certificate(cert)
    if args.json:
        print_json(result.to_dict())
    else:
        print(result.describe())
        print(f"  checked in {result.seconds:.2f} s")
    return 0 if result.valid else 1


def run_all_sizes(args: argparse.Namespace, claims: Any) -> int:
    """``verify --all-sizes``: one line per claim stated as patterns and family; 0 when every one is proved."""
    from recurrence.allsizes.table import all_sizes_table, families
    from recurrence.cli import UsageError, print_json

    if args.sampled or args.from_store or args.report is not None:
        raise UsageError("--all-sizes runs on its own: drop --sampled, --from-store and --report")
    grid = families(args.spacing or (1, 2, 3, 4), args.vmax, args.t_wait)
    if len(grid) > 200:
        raise UsageError(f"--all-sizes over {len(grid)} families is more than 200: give shorter lists")
    cells = all_sizes_table(claims, grid, max_sites=args.max_sites or 8)
    if not cells:
        raise UsageError("no claim stated as patterns applies to a family of this grid")
    if args.json:
        print_json([c.to_dict() for c in cells])
    else:
        print(f"{'claim':18} {'L':>2} {'V_max':>5} {'t_wait':>6}  every ring size")
        for c in cells:
            f = c.family
            print(f"{c.claim:18} {f.spacing:>2} {f.vmax:>5} {f.t_wait:>6}  {c.describe()}")
    return 0 if all(c.answer == "proved" for c in cells) else 1


def _writable(path: str) -> Path:
    """``path`` if its directory exists and it is not a directory (checked before any work)."""
    from recurrence.cli import UsageError

    target = Path(path)
    if target.is_dir() or not target.parent.is_dir():
        raise UsageError(f"cannot write the certificate to {path}: "
                         f"{'it is a directory' if target.is_dir() else 'no such directory'}")
    return target


def _write(target: Path, text: str) -> None:
    """Write ``text`` to ``target`` whole or not at all (a temporary file renamed over it)."""
    from recurrence.cli import UsageError

    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, target)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        raise UsageError(f"cannot write the certificate to {target}: {exc.strerror or exc}") from None
