"""The ``recurrence prove`` subcommand: decide a question for every ring size of a family at once.

``--steps k`` asks whether a pattern occurs in ``T^k(S)`` (:func:`recurrence.allsizes.image.prove_image`).
The family is ``--spacing L`` (a booth every ``L`` sites, the ring of ``K`` blocks has ``N = K·L`` sites)
or ``--booths 0`` (no booths, ``N = K``).
"""

from __future__ import annotations

import argparse
import shlex
import time
from typing import Any

from recurrence.allsizes.lifted import MAX_FAMILY, Family
from recurrence.allsizes.proof import Proof
from recurrence.cli import UsageError, _integer, _rule, print_json
from recurrence.model import format_state

__all__ = ["add_subparser", "family_from_args", "replay_command", "run"]

MAX_STEPS_OPTION = 16


def add_subparser(sub: Any) -> argparse.ArgumentParser:
    """Add ``prove`` to the subcommands; returns its parser (further questions add their options).

    >>> from recurrence.cli import build_parser
    >>> build_parser().parse_args(["prove", "--steps", "2", "--booths", "0", "--vmax", "1"]).steps
    2
    """
    p = sub.add_parser("prove", help="decide a pattern question for every ring size of a family at once",
                       description="Decide for every ring size K at once whether patterns occur in T^k(S) "
                                   "of the ring of K blocks.")
    p.add_argument("--pattern", action="append", metavar="P",
                   help="a pattern in the notation of recurrence.patterns, e.g. '[1]01' (repeatable: any of them)")
    question = p.add_mutually_exclusive_group(required=True)
    question.add_argument("--steps", type=_integer("steps", 1, MAX_STEPS_OPTION), metavar="k",
                          help=f"the image question: does a pattern occur in T^k(S)? (1 <= k <= {MAX_STEPS_OPTION})")
    g = p.add_argument_group("family")
    where = g.add_mutually_exclusive_group(required=True)
    where.add_argument("--spacing", type=_integer("spacing", 1, MAX_FAMILY), metavar="L",
                       help="a booth every L sites, on each block's first site (N = K L)")
    where.add_argument("--booths", type=_no_booths, metavar="0",
                       help="0: no booths (N = K); for booths give --spacing")
    g.add_argument("--vmax", type=_integer("vmax", 1, MAX_FAMILY), required=True, metavar="V",
                   help=f"1 <= V_max <= {MAX_FAMILY}")
    g.add_argument("--t-wait", type=_integer("t_wait", 0, MAX_FAMILY), metavar="W",
                   help="every booth's wait (needed with --spacing)")
    g.add_argument("--rule", type=_rule, default="tollbooth", metavar="NAME",
                   help="the rule T: tollbooth (the paper's, default) or fi (no green wave)")
    p.add_argument("--max-nodes", type=_integer("max nodes", 1, 10**8), default=None, metavar="M",
                   help="refuse a graph above M nodes (default 400,000)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(handler=run)
    parser: argparse.ArgumentParser = p
    return parser


def _no_booths(text: str) -> int:
    """An argparse type: ``0`` only (a family with booths is given by its spacing)."""
    if text.strip() != "0":
        raise argparse.ArgumentTypeError(f"prove takes --booths 0 (no booths) only, got {text[:20]!r}; "
                                         "for booths give --spacing L")
    return 0


def family_from_args(args: argparse.Namespace) -> Family:
    """The :class:`Family` of ``--spacing | --booths 0``, ``--vmax``, ``--t-wait``, ``--rule``.

    >>> from recurrence.cli import build_parser
    >>> family_from_args(build_parser().parse_args(["prove", "--steps", "1", "--spacing", "3", "--vmax", "2",
    ...                                              "--t-wait", "1"]))
    Family(spacing=3, vmax=2, t_wait=1, rule='tollbooth')
    """
    if args.spacing is not None and args.t_wait is None:
        raise UsageError("the following arguments are required for a family with booths: --t-wait")
    return Family(args.spacing, args.vmax, 0 if args.t_wait is None else args.t_wait, args.rule)


def replay_command(proof: Proof) -> str | None:
    """The ``recurrence orbit`` command showing the witness's orbit from ``x``.

    >>> from recurrence.allsizes.image import prove_image
    >>> replay_command(prove_image(Family(2, 2, 1), ["[1]01"], 2))
    "recurrence orbit --sites 2 --booths 1 --vmax 2 --t-wait 1 --state '[0]1' --diagram"
    """
    w = proof.witness
    if w is None or w.state is None:
        return None
    r = w.ring
    words = ["recurrence", "orbit", "--sites", str(r.sites), "--booths", str(len(r.booths)),
             "--vmax", str(r.vmax)]
    if r.booths:
        words += ["--t-wait", str(r.t_wait)]
    if r.rule != "tollbooth":
        words += ["--rule", r.rule]
    return shlex.join([*words, "--state", format_state(r, w.state), "--diagram"])


def run(args: argparse.Namespace) -> int:
    """Handle ``recurrence prove``: print the answer (or JSON); returns the exit code.

    >>> from recurrence.cli import main
    >>> main(["prove", "--pattern", "1100", "--steps", "1", "--booths", "0", "--vmax", "1", "--rule", "fi",
    ...       "--json"]) == 0  # doctest: +ELLIPSIS
    {...
      "status": "proved",...
    True
    """
    from recurrence.allsizes.graph import MAX_NODES
    from recurrence.allsizes.image import prove_image

    if not args.pattern:
        raise UsageError("give at least one --pattern")
    family = family_from_args(args)
    begun = time.perf_counter()
    proof = prove_image(family, args.pattern, args.steps,
                        max_nodes=MAX_NODES if args.max_nodes is None else args.max_nodes)
    seconds = time.perf_counter() - begun
    if args.json:
        print_json({**proof.to_dict(), "seconds": f"{seconds:.3f}", "replay": replay_command(proof)})
        return 0
    sites = "K" if family.period == 1 else f"{family.period}K"
    print(f"family: {family.describe()} (the ring of K blocks has N = {sites} sites)")
    print(f"question: {' or '.join(proof.patterns)} in T^{proof.steps}(S)")
    print(f"answer: {proof.summary()}")
    w = proof.witness
    if w is not None and w.state is not None:
        blocks = w.ring.sites // family.period
        cars = f"{w.cars} car" + ("" if w.cars == 1 else "s")
        print(f"smallest witness: K = {blocks} (N = {w.ring.sites}, {cars}), "
              f"x = {format_state(w.ring, w.state)}: {w.note}")
        print(f"  replay: {replay_command(proof)}")
    print(f"graph: {proof.graph.nodes:,} nodes, {proof.graph.edges:,} edges; {seconds:.2f} s")
    return 0
