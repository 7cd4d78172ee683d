"""Proving that patterns never occur in a recurrent state, on every ring size, by a certificate.

:func:`prove_recurrent` tries windows ``m = 1, 2, …``: it builds the window graph
(:mod:`recurrence.allsizes.windows`), solves the linear program (:mod:`recurrence.allsizes.lp`),
rounds its answer to rationals and keeps the first rounding that :func:`check_certificate` accepts
exactly.  Only an exactly checked certificate is a proof; an infeasible program, or a rounding that
fails its exact check, leaves the answer ``unknown`` up to that window — never "false": recurrent
states are not a regular language in general, and the sweeps over small rings stay the refuters.
"""

from __future__ import annotations

import json
import time
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from math import lcm
from typing import Any

import numpy as np

from recurrence.allsizes.certificate import Certificate, Count, Density, parse_density
from recurrence.allsizes.cycles import find_positive_cycle
from recurrence.allsizes.lifted import Family, Symbol, is_true_lift_walk
from recurrence.allsizes.lp import round_solution, solve_lp
from recurrence.allsizes.proof import BlockSet, GraphSize, Proof
from recurrence.allsizes.windows import (
    WindowGraph,
    build_window_graph,
    density_coefficients,
    edge_estimate,
    edge_weights,
    window_width,
)
from recurrence.errors import CertificateError, ModelError, ResourceError
from recurrence.model import EMPTY, State, format_state
from recurrence.patterns import Pattern
from recurrence.records import Witness
from recurrence.validate import show

__all__ = ["MAX_WINDOW", "CertificateCheck", "check_certificate", "everywhere_cycle", "family_of", "prove_recurrent"]

MAX_WINDOW = 12
"""The largest window accepted at all (a graph's size is also estimated and refused up front)."""


@dataclass(frozen=True)
class CertificateCheck:
    """The exact check of a certificate on its window graph.

    Attributes
    ----------
    valid : bool
        No closed walk has positive weight: the certificate holds on every ring of its family.
    graph : GraphSize
    cycle : tuple of Symbol or None
        When invalid, the lifted sites of the failing closed walk from a site of phase 0.
    weight : Fraction or None
        Its weight ``ΔΦ + (pattern occurrences or runs) − μ · slack``, when that is what fails.
    witness : Witness or None
        The ring and state of the cycle when it is a true lift (else the cycle is a full ring's
        spurious lift, which the certificate must still respect).
    seconds : float
        Time of the check (display only).
    note : str
        What fails on the walk.
    """

    valid: bool
    graph: GraphSize
    cycle: tuple[Symbol, ...] | None
    weight: Fraction | None
    witness: Witness | None
    seconds: float
    note: str = ""

    def describe(self) -> str:
        """One line: ``valid`` or ``invalid`` with the first failing cycle."""
        size = f"{self.graph.nodes:,} nodes, {self.graph.edges:,} edges"
        if self.valid:
            return f"valid: no closed walk of positive weight ({size})"
        assert self.cycle is not None
        lifted = " ".join("0" if c == EMPTY else (f"1:{c}" if c else "1") + f"({d})" for c, d in self.cycle)
        where = (f"the state {format_state(self.witness.ring, self.witness.state)} of {self.witness.ring.sites} sites"
                 if self.witness is not None and self.witness.state is not None
                 else "a full ring's spurious lift")
        return (f"invalid: {self.note} on a closed walk of {len(self.cycle)} sites: {where} "
                f"(each car with its displacement: {lifted}) ({size})")

    def to_dict(self) -> dict[str, Any]:
        """``valid``, the graph size, the cycle (``[cell, d]`` per site), its weight and witness."""
        return {"valid": self.valid, "graph": self.graph.to_dict(),
                "cycle": None if self.cycle is None else [list(s) for s in self.cycle],
                "weight": None if self.weight is None else str(self.weight),
                "witness": None if self.witness is None else self.witness.to_dict()}

    def to_json(self) -> str:
        """:meth:`to_dict` as JSON text."""
        return json.dumps(self.to_dict())


def family_of(cert: Certificate) -> Family:
    """The certificate's ring family."""
    return Family(cert.spacing, cert.vmax, cert.t_wait, cert.rule)


def check_certificate(cert: Certificate, graph: WindowGraph | None = None) -> CertificateCheck:
    """Check a certificate exactly, with no linear program: no closed walk of positive weight.

    Raises
    ------
    ResourceError
        Up front, when its window graph would not fit.

    Examples
    --------
    >>> c = Certificate(None, 1, 0, "fi", ("1100",), None, 1, Fraction(0), ())
    >>> r = check_certificate(c)  # no potential at all: where 1100 occurs, Delta Phi = 0 > -1
    >>> r.valid, r.weight, format_state(r.witness.ring, r.witness.state)
    (False, Fraction(1, 1), '1001')
    """
    start = time.perf_counter()
    family = family_of(cert)
    if graph is None:
        graph = build_window_graph(family, cert.window, cert.patterns)
    size = GraphSize(graph.nodes, graph.edges)
    if cert.count == "runs":
        for i, pattern in enumerate(cert.patterns):
            loop = everywhere_cycle(graph, cert.density, i)
            if loop is not None:
                note = f"pattern {pattern} occurs at every site, at a density the certificate speaks of"
                return CertificateCheck(False, size, loop, None, _witness(family, loop, note),
                                        time.perf_counter() - start, note)
    result = find_positive_cycle(graph.nodes, graph.tails, graph.heads, edge_weights(graph, cert))
    if result.cycle is None:
        return CertificateCheck(True, size, None, None, None, time.perf_counter() - start)
    cycle = _from_phase_zero(graph, result.cycle)
    note = f"Delta Phi + pattern {'runs' if cert.count == 'runs' else 'occurrences'} - mu * slack = {result.weight} > 0"
    return CertificateCheck(False, size, cycle, result.weight, _witness(family, cycle, note),
                            time.perf_counter() - start, note)


def everywhere_cycle(graph: WindowGraph, density: Density | None, index: int) -> tuple[Symbol, ...] | None:
    """A closed walk with pattern ``index`` at every site and a density the restriction admits, or ``None``.

    On the edges where the pattern is anchored at the first site, such a walk is a cycle with
    ``Σ b_e ≥ 0`` for the density coefficients ``b_e`` (``ρ* − occ`` for ``<=``, ``occ − ρ*`` for ``>=``,
    ``0`` without a restriction).  Scaled to integers, a cycle of weight ``≥ 0`` contains a simple one,
    which ``+1/(V+1)`` on every edge makes positive while every simple cycle of weight ``≤ −1`` stays
    negative: one exact positive-cycle search decides it.
    """
    keep = [int(e) for e in np.flatnonzero(graph.matched[index])]
    if not keep:
        return None
    coef = density_coefficients(graph, density)
    scale = lcm(1, *(coef[e].denominator for e in keep))
    nudge = Fraction(1, graph.nodes + 1)
    result = find_positive_cycle(graph.nodes, graph.tails[keep].tolist(), graph.heads[keep].tolist(),
                                 [coef[e] * scale + nudge for e in keep])
    if result.cycle is None:
        return None
    return _from_phase_zero(graph, [keep[e] for e in result.cycle])


def _from_phase_zero(graph: WindowGraph, cycle: Sequence[int]) -> tuple[Symbol, ...]:
    """The first lifted site of each edge of the cycle, rotated to start on a site of phase 0."""
    first = next(i for i, e in enumerate(cycle) if graph.phases[e] == 0)
    return tuple(graph.runs[e][0] for e in (*cycle[first:], *cycle[:first]))


def _witness(family: Family, cycle: tuple[Symbol, ...], note: str) -> Witness | None:
    if not is_true_lift_walk(cycle):
        return None
    ring = family.ring(len(cycle) // family.period)
    state = State(tuple(c for c, _ in cycle))
    return Witness(ring, state.n_cars, state, note)


def _check_patterns(family: Family, patterns: Sequence[str]) -> tuple[Pattern, ...]:
    """Parse the patterns; refuse one that matches no site of any ring of the family."""
    from recurrence.allsizes.image import check_patterns

    parsed = check_patterns(family, patterns)
    for p in parsed:
        if not any(_can_match(family, p, r) for r in range(family.period)):
            raise ModelError(f"pattern {p.text!r} matches no site of these rings: its tokens ask for booths "
                             f"or waits where the rings have none")
    return parsed


def _can_match(family: Family, p: Pattern, r: int) -> bool:
    for j, t in enumerate(p.sites):
        booth = family.is_booth(r + j)
        if t.booth is not None and t.booth != booth:
            return False
        if ((t.wait is not None and t.wait > 0) or t.waiting) and not (booth and family.t_wait > 0):
            return False
    return True


def _check_window(family: Family, patterns: Sequence[Pattern], max_window: object) -> int:
    if isinstance(max_window, bool) or not isinstance(max_window, int) or not 1 <= max_window <= MAX_WINDOW:
        raise ModelError(f"the window must be an integer from 1 to {MAX_WINDOW}, got {show(max_window)}")
    width = window_width(family, max_window, patterns)
    from recurrence.allsizes.windows import MAX_EDGES

    if (estimate := edge_estimate(family, width)) > MAX_EDGES:
        raise ResourceError(f"window {max_window} needs up to {estimate:,} edges of {width} lifted sites "
                            f"(more than {MAX_EDGES:,}); give a smaller --max-window")
    return max_window


def _count(graph: WindowGraph, density: Density | None) -> Count:
    """``"runs"`` when no admitted state has a pattern at every site (then runs suffice), else ``"all"``."""
    ok = all(everywhere_cycle(graph, density, i) is None for i in range(len(graph.patterns)))
    return "runs" if ok else "all"


def prove_recurrent(family: Family, patterns: Sequence[str], *, density: str | Density | None = None,
                    max_window: int = 4) -> Proof:
    """Prove that no recurrent state of any ring of ``family`` (with the density restriction) shows a pattern.

    Parameters
    ----------
    family : Family
    patterns : sequence of str
        Pattern notation of :mod:`recurrence.patterns`; booth tokens allowed.
    density : str or Density, optional
        ``"<=p/q"`` or ``">=p/q"``: only the sectors meeting it are spoken of.
    max_window : int
        The largest window ``m`` tried (refused up front if its graph would not fit).

    Returns
    -------
    Proof
        ``status="proved"`` with the exactly checked :attr:`~Proof.certificate` and its window, or
        ``"unknown"`` with the reason; never ``"occurs"`` (a certificate can only prove).

    Examples
    --------
    Rule 184 (rule ``fi``, ``V_max = 1``, no booths) never has ``1100`` in a recurrent state:

    >>> p = prove_recurrent(Family(None, 1, 0, "fi"), ["1100"])
    >>> p.summary(), p.window
    ('proved for every K ≥ 1', 4)
    >>> p.certificate.to_dict()["phi"]
    {'0|1100': '1'}
    """
    parsed = _check_patterns(family, patterns)
    texts = tuple(p.text for p in parsed)
    dens = parse_density(density) if isinstance(density, str) else density
    if dens is not None and not isinstance(dens, Density):
        raise CertificateError(f"density must be a string such as '<=1/2', got {show(density)}")
    _check_window(family, parsed, max_window)
    infeasible, unrounded, size, count = [], [], GraphSize(0, 0), None
    for m in range(1, max_window + 1):
        graph = build_window_graph(family, m, texts)
        size = GraphSize(graph.nodes, graph.edges)
        if count is None:
            count = _count(graph, dens)
        lp = solve_lp(graph, dens, count)
        if not lp.feasible:
            infeasible.append(m)
            continue
        for cert in round_solution(graph, dens, lp, count):
            if check_certificate(cert, graph).valid:
                reason = (f"certificate of window {m} with {len(cert.phi)} non-zero terms, mu = {cert.mu}, "
                          f"checked exactly on {graph.nodes:,} nodes and {graph.edges:,} edges")
                return Proof("recurrent", family, texts, None, None if dens is None else str(dens), "proved",
                             BlockSet.of([], []), None, size, reason, cert, m)
        unrounded.append(m)
    return Proof("recurrent", family, texts, None, None if dens is None else str(dens), "unknown",
                 BlockSet.of([], []), None, size, _unknown(max_window, infeasible, unrounded, dens), None, None)


def _unknown(max_window: int, infeasible: list[int], unrounded: list[int], density: Density | None) -> str:
    parts = []
    if infeasible:
        parts.append(f"no potential exists with window {_windows(infeasible)} (the LP is infeasible)")
    if unrounded:
        parts.append(f"the LP's answer at window {_windows(unrounded)} rounds to no exactly valid certificate")
    if density is not None:
        parts.append("a density restriction only excludes states with a pattern at every site: "
                     "the multiplier mu is 0 in every valid certificate (docs/certificates.md)")
    return f"nothing found up to window {max_window}: " + "; ".join(parts)


def _windows(ms: list[int]) -> str:
    return str(ms[0]) if len(ms) == 1 else f"{ms[0]}-{ms[-1]}" if ms == list(range(ms[0], ms[-1] + 1)) \
        else ", ".join(map(str, ms))
