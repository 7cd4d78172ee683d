"""The ``recurrence prove`` subcommand: decide a question for every ring size of a family at once.

``--steps k`` asks whether a pattern occurs in ``T^k(S)`` (:func:`recurrence.allsizes.image.prove_image`);
``--recurrent`` searches for a certificate that no recurrent state shows it
(:func:`recurrence.allsizes.recurrent.prove_recurrent`), written with ``--certificate FILE``;
``--check-certificate FILE`` re-checks a certificate exactly, with no linear program (exit 0 valid, 1 invalid).
The family is ``--spacing L`` (a booth every ``L`` sites, the ring of ``K`` blocks has ``N = K·L`` sites)
or ``--booths 0`` (no booths, ``N = K``).
"""

from __future__ import annotations

import argparse
import os
import shlex
import tempfile
import time
from pathlib import Path
from typing import Any

from recurrence._paths import check_output
from recurrence.allsizes.certificate import parse_density, read_certificate
from recurrence.allsizes.graph import MAX_NODES
from recurrence.allsizes.image import prove_image
from recurrence.allsizes.lifted import MAX_FAMILY, Family
from recurrence.allsizes.proof import Proof
from recurrence.allsizes.recurrent import MAX_WINDOW, check_certificate, prove_recurrent
from recurrence.cli.options import UsageError, add_json, add_rule, add_t_wait
from recurrence.cli.output import print_json
from recurrence.cli.values import integer
from recurrence.model import format_state

__all__ = ["MAX_STEPS_OPTION", "add", "family_from_args", "replay_command", "run"]

MAX_STEPS_OPTION = 16


def add(sub: Any) -> None:
    """Add ``prove`` to the subcommands ``sub``.

    >>> from recurrence.cli import build_parser
    >>> build_parser().parse_args(["prove", "--steps", "2", "--booths", "0", "--vmax", "1"]).steps
    2
    """
    p = sub.add_parser("prove", help="decide a pattern question for every ring size of a family at once",
                       description="Decide for every ring size K at once whether patterns occur in T^k(S) "
                                   "of the ring of K blocks (--steps), or certify that they never occur in a "
                                   "recurrent state (--recurrent; --check-certificate re-checks a certificate).")
    p.add_argument("--pattern", action="append", metavar="P",
                   help="a pattern in the notation of recurrence.patterns, e.g. '[1]01' (repeatable: any of them)")
    question = p.add_mutually_exclusive_group(required=True)
    question.add_argument("--steps", type=integer("steps", 1, MAX_STEPS_OPTION), metavar="k",
                          help=f"the image question: does a pattern occur in T^k(S)? (1 <= k <= {MAX_STEPS_OPTION})")
    question.add_argument("--recurrent", action="store_true",
                          help="certify that no recurrent state shows a pattern (a potential found by an LP, "
                               "checked exactly)")
    question.add_argument("--check-certificate", metavar="FILE",
                          help="re-check a certificate file exactly, no LP (exit 0 valid, 1 invalid)")
    g = p.add_argument_group("family (not with --check-certificate: the file names it)")
    where = g.add_mutually_exclusive_group()
    where.add_argument("--spacing", type=integer("spacing", 1, MAX_FAMILY), metavar="L",
                       help="a booth every L sites, on each block's first site (N = K L)")
    where.add_argument("--booths", type=_no_booths, metavar="0",
                       help="0: no booths (N = K); for booths give --spacing")
    g.add_argument("--vmax", type=integer("vmax", 1, MAX_FAMILY), metavar="V",
                   help=f"1 <= V_max <= {MAX_FAMILY}")
    add_t_wait(g, "one", help=f"every booth's wait, at most {MAX_FAMILY} (needed with --spacing)")
    add_rule(g)
    p.add_argument("--max-nodes", type=integer("max nodes", 1, 10**8), default=None, metavar="M",
                   help="refuse a graph above M nodes (default 400,000)")
    _add_certificate_arguments(p)
    add_json(p)
    p.set_defaults(handler=run)


def _add_certificate_arguments(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("certificates (--recurrent)")
    g.add_argument("--density", metavar="'<=P/Q'",
                   help="only the sectors with rho <= P/Q (or >=P/Q), 0 < P/Q <= 1")
    g.add_argument("--max-window", type=integer("max window", 1, MAX_WINDOW), default=4, metavar="m",
                   help=f"the largest potential window tried (default 4, at most {MAX_WINDOW})")
    g.add_argument("--certificate", metavar="FILE", help="write the certificate found here (whole or not at all)")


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
    if args.spacing is None and args.booths is None:
        raise UsageError("one of the arguments --spacing --booths is required")
    if args.vmax is None:
        raise UsageError("the following arguments are required: --vmax")
    if args.spacing is not None and args.t_wait is None:
        raise UsageError("the following arguments are required for a family with booths: --t-wait")
    return Family(args.spacing, args.vmax, 0 if args.t_wait is None else args.t_wait, args.rule)


def replay_command(proof: Proof) -> str | None:
    """The ``recurrence orbit`` command showing the witness's orbit from ``x``.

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
    """Handle ``recurrence prove``: 0 when answered or a certificate is valid, 1 when it is invalid.

    >>> from recurrence.cli import main
    >>> main(["prove", "--pattern", "1100", "--steps", "1", "--booths", "0", "--vmax", "1", "--rule", "fi",
    ...       "--json"]) == 0  # doctest: +ELLIPSIS
    {...
      "status": "proved",...
    True
    """
    if args.check_certificate is not None:
        given = [o for o, v in (("--pattern", args.pattern), ("--spacing", args.spacing), ("--booths", args.booths),
                                ("--vmax", args.vmax), ("--t-wait", args.t_wait), ("--certificate", args.certificate),
                                ("--density", args.density)) if v is not None]
        if given:
            raise UsageError(f"--check-certificate reads the family and patterns from the file; drop {given[0]}")
        return _run_check(args)
    if not args.recurrent and (args.density is not None or args.certificate is not None):
        raise UsageError(f"{'--density' if args.density is not None else '--certificate'} needs --recurrent")
    if not args.pattern:
        raise UsageError("give at least one --pattern")
    family = family_from_args(args)
    if args.recurrent:
        return _run_recurrent(args, family)
    return _run_image(args, family)


def _run_image(args: argparse.Namespace, family: Family) -> int:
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


def _run_recurrent(args: argparse.Namespace, family: Family) -> int:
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
        print_json({**d, "seconds": f"{seconds:.3f}"})
        return 0
    sites = "K" if family.period == 1 else f"{family.period}K"
    where = "" if density is None else f", rho {density}"
    print(f"family: {family.describe()} (the ring of K blocks has N = {sites} sites)")
    print(f"question: {' or '.join(proof.patterns)} never in a recurrent state{where}")
    print(f"answer: {proof.summary()}")
    if proof.status == "proved":
        print(f"  {proof.reason}")
    if target is not None:
        print(f"  certificate written to {written}" if written else "  no certificate: nothing written")
    print(f"graph: {proof.graph.nodes:,} nodes, {proof.graph.edges:,} edges; {seconds:.2f} s")
    return 0


def _run_check(args: argparse.Namespace) -> int:
    cert = read_certificate(args.check_certificate)
    result = check_certificate(cert)
    if args.json:
        print_json(result.to_dict())
    else:
        print(result.describe())
        print(f"  checked in {result.seconds:.2f} s")
    return 0 if result.valid else 1


def _writable(path: str) -> Path:
    """``path`` if its directory exists and it is not a directory (checked before any work)."""
    target = Path(path)
    if target.is_dir() or not target.parent.is_dir():
        raise UsageError(f"cannot write the certificate to {path}: "
                         f"{'it is a directory' if target.is_dir() else 'no such directory'}")
    return check_output(target, "the certificate")


def _write(target: Path, text: str) -> None:
    """Write ``text`` to ``target`` whole or not at all (a temporary file renamed over it)."""
    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, target)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        raise UsageError(f"cannot write the certificate to {target}: {exc.strerror or exc}") from None
