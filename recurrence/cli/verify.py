"""``recurrence verify``: check the paper's claims (or claims of your own) over a grid of rings.

Five modes, chosen by one flag each: the exhaustive sweep (no flag), ``--sampled``, ``--all-sizes``,
``--prune`` and ``--list-claims``.  An option given in a mode it does not apply to is refused with the
same words in every mode (``--seed does not apply to the exhaustive sweep; it is for --sampled``);
``--list-claims`` only names the claims, whatever else is given.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from recurrence._text import printable
from recurrence.allsizes.table import all_sizes_table, families
from recurrence.claims import CLAIMS, Claim, load_claims, resolve_claims
from recurrence.cli.measures import densities
from recurrence.cli.options import (
    UsageError,
    add_jobs,
    add_json,
    add_max_steps,
    add_resources,
    add_rule,
    add_seed,
    add_symmetry,
    add_t_wait,
    refuse_outside,
)
from recurrence.cli.output import print_json
from recurrence.cli.values import integer, path, ranges
from recurrence.cli.verdicts import compute_verdicts, emit_verdicts
from recurrence.model import MAX_SITES, MAX_VMAX
from recurrence.store import ResultStore, default_store_path
from recurrence.verify.prune import prune

__all__ = ["DEFAULT_T_WAIT", "DEFAULT_VMAX", "MODES", "add", "mode_of", "run"]

DEFAULT_VMAX = (1, 2, 3, 4)
"""The ``--vmax`` of a grid when none is given."""

DEFAULT_T_WAIT = (0, 1, 2, 3)
"""The ``--t-wait`` of a grid when none is given."""

_EXHAUSTIVE, _SAMPLED, _ALL_SIZES, _PRUNE = "the exhaustive sweep", "--sampled", "--all-sizes", "--prune"
_GRIDS = (_EXHAUSTIVE, _SAMPLED, _ALL_SIZES)
_SWEEPS = (_EXHAUSTIVE, _SAMPLED)

MODES: dict[str, tuple[str, ...]] = {
    "max_sites": (_EXHAUSTIVE, _ALL_SIZES), "min_sites": (_EXHAUSTIVE,), "max_states": (_EXHAUSTIVE,),
    "quick": (_EXHAUSTIVE,), "no_symmetry": (_EXHAUSTIVE,), "max_time": (_EXHAUSTIVE,),
    "vmax": _GRIDS, "t_wait": _GRIDS, "rule": _SWEEPS, "jobs": _SWEEPS, "scheduler": _SWEEPS,
    "store": (*_SWEEPS, _PRUNE), "from_store": _SWEEPS, "report": _SWEEPS, "max_memory": _SWEEPS,
    "json": (*_GRIDS, _PRUNE), "sites": (_SAMPLED,), "samples": (_SAMPLED,), "seed": (_SAMPLED,),
    "density": (_SAMPLED,), "max_steps": (_SAMPLED,), "spacing": (_SAMPLED, _ALL_SIZES),
}
"""Each option that some mode does not take (its ``dest``) → the modes it is for."""


def add(sub: Any) -> None:
    """Add ``verify`` to the subcommands ``sub``."""
    p = sub.add_parser("verify", help="check every claim of the paper over a grid of rings, with witnesses",
                       description="Check Theorem 1 and every lemma and proposition of the paper (or claims "
                                   "of your own, --claims-from) on every ring of a grid. Exit codes: 0 every "
                                   "claim was checked on every case and held (--sampled: has no "
                                   "counterexample); 1 a claim failed (refuted) or could not be checked "
                                   "(unchecked); 2 bad input; 3 no claim failed but cases were left out "
                                   "(incomplete: sectors above --max-states skipped, sampled orbits not "
                                   "closed within --max-steps); 130 interrupted.")
    p.add_argument("--max-sites", type=integer("max sites", 1, MAX_SITES), metavar="N",
                   help="largest ring (default 12; 7 with --quick; 8 with --all-sizes)")
    p.add_argument("--min-sites", type=integer("min sites", 1, MAX_SITES), metavar="N",
                   help="smallest ring (default 1)")
    p.add_argument("--vmax", type=ranges("vmax", 1, MAX_VMAX), metavar="LIST", help="default 1-4")
    add_t_wait(p, "axis", help="values of t_wait, e.g. 0-2 or 0,3, one wait for every booth (default 0-3)")
    p.add_argument("--max-states", type=integer("max states", 1, 2**62), metavar="M",
                   help="skip sectors S(N, n) larger than this (default 1000000000)")
    p.add_argument("--quick", action="store_true", help="a grid of seconds: N <= 7, every sector (<= 30000 states)")
    add_rule(p, default=None, help="the rule of every ring of the grid (default tollbooth, the paper's; a claim "
                                   "speaks of the rules it declares and is unchecked on the others)")
    p.add_argument("--claims", metavar="NAMES",
                   help="comma-separated claims to compute, 'all' for every built-in one (default: every "
                        "built-in claim, or every claim of --claims-from); --list-claims names the built-in ones")
    p.add_argument("--claims-from", action="append", default=[], metavar="FILE.py",
                   help="load every Claim defined at module level in this Python file (repeatable)")
    add_jobs(p, "worker processes, at most the processors this process may use (default: all)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="run the rings on this Dask scheduler")
    p.add_argument("--store", type=path, metavar="FILE", help=f"results database (default {default_store_path()})")
    p.add_argument("--from-store", action="store_true", help="report stored results, compute nothing")
    p.add_argument("--report", metavar="FILE", help="also write the verdicts as Markdown")
    add_symmetry(p)
    add_json(p)
    add_resources(p)
    _add_modes(p)
    _add_sampled(p)
    p.set_defaults(handler=run)


def _add_modes(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("modes", "one at most; without one, the exhaustive sweep of every sector")
    modes = g.add_mutually_exclusive_group()
    modes.add_argument("--sampled", action="store_true",
                       help="check the claims on the attractors reached from random states of large uniform rings")
    modes.add_argument("--all-sizes", action="store_true",
                       help="decide the claims stated as patterns for every ring size of each family (--spacing, "
                            "--vmax, --t-wait): proved / fails / unknown")
    modes.add_argument("--prune", action="store_true",
                       help="remove the store's rows of the claims of the run that no current fingerprint reads "
                            "(results of earlier code), say how many, compute nothing")
    modes.add_argument("--list-claims", action="store_true",
                       help="print every claim's name, the sentence it checks and its precise form, then exit")


def _add_sampled(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("sampled", "large rings: random states evolved to their exact cycles (--sampled)")
    g.add_argument("--sites", type=ranges("sites", 1, MAX_SITES), metavar="LIST",
                   help="ring sizes N (default 100,1000)")
    g.add_argument("--spacing", type=ranges("spacing", 1, MAX_SITES), metavar="LIST",
                   help="booth spacings L = N/K (default 3,5,10; 1-4 with --all-sizes)")
    g.add_argument("--samples", type=integer("samples", 1, 10**6), metavar="K",
                   help="random states per (ring, n) (default 32)")
    add_seed(g, default=None, help="seed; each case derives its own (default 0)")
    g.add_argument("--density", type=densities, metavar="LIST",
                   help="densities P/Q,... (default: the lowest, middle and highest n of each piece of Theorem 1)")
    add_max_steps(g, "orbits not closed within M steps are not examined (default 10^6)")


def mode_of(args: argparse.Namespace) -> str:
    """The mode the flags choose, in the words of the refusals.

    >>> mode_of(argparse.Namespace(sampled=False, all_sizes=True, prune=False))
    '--all-sizes'
    """
    return next((m for m, on in ((_SAMPLED, args.sampled), (_ALL_SIZES, args.all_sizes), (_PRUNE, args.prune))
                 if on), _EXHAUSTIVE)


def run(args: argparse.Namespace) -> int:
    """Handle ``recurrence verify`` in the mode its flags choose."""
    if args.list_claims:
        return _list_claims(chosen_claims(args))
    mode = mode_of(args)
    refuse_outside(args, mode, MODES)
    args.vmax, args.t_wait = args.vmax or DEFAULT_VMAX, args.t_wait or DEFAULT_T_WAIT
    if mode == _PRUNE:
        return _prune(args)
    if mode == _ALL_SIZES:
        return _all_sizes(args)
    verdicts = compute_verdicts(args, chosen_claims(args))
    return emit_verdicts(args, verdicts)


def chosen_claims(args: argparse.Namespace) -> tuple[Claim, ...]:
    """The claims of ``--claims`` and ``--claims-from`` (each file read once)."""
    files = list({str(Path(p).resolve()): p for p in args.claims_from}.values())
    extra = [c for name in files for c in load_claims(name)]
    names = None if args.claims is None else [n.strip() for n in args.claims.split(",")]
    if names is not None and not all(names):
        raise UsageError(f"--claims expects comma-separated claim names, got {args.claims!r} (an empty item)")
    return resolve_claims(names, extra)


def _list_claims(claims: tuple[Claim, ...]) -> int:
    for c in claims:
        print(printable(f"{c.name}  ({c.source})", newlines=False))
        print(printable(f"  claim:   {c.quote}", newlines=False))
        print(printable(f"  checked: {c.precise}", newlines=False))
        if c.hypothesis:
            print(printable(f"  when:    {c.hypothesis}", newlines=False))
    return 0


def _prune(args: argparse.Namespace) -> int:
    store = Path(args.store) if args.store is not None else default_store_path()
    if not store.exists():
        raise UsageError(f"there is no results store at {store}")
    claims = {**CLAIMS, **{c.name: c for c in chosen_claims(args)}}  # every built-in claim, and those given
    with ResultStore(store) as opened:
        done = prune(opened, claims.values())
    print(done.to_json() if args.json else done.line())
    return 0


def _all_sizes(args: argparse.Namespace) -> int:
    """``verify --all-sizes``: one line per claim stated as patterns and family; 0 when every one is proved."""
    grid = families(args.spacing or (1, 2, 3, 4), args.vmax, args.t_wait)
    if len(grid) > 200:
        raise UsageError(f"--all-sizes over {len(grid)} families is more than 200: give shorter lists")
    cells = all_sizes_table(chosen_claims(args), grid, max_sites=args.max_sites or 8)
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
