"""The linear program that searches for a certificate, and the rounding of its answer to exact rationals.

On a :class:`~recurrence.allsizes.windows.WindowGraph` the unknowns are ``φ`` (one per window key,
``|φ| ≤`` :data:`PHI_BOUND`), the node potentials ``h`` and the density multiplier ``μ ≥ 0``; every edge
``u → v`` asks ``w_e(φ, μ) + h(u) − h(v) ≤ 0``.  Feasible ⇔ no closed walk of positive weight ⇔ a
certificate.  The objective ``Σ |φ|`` keeps ``φ`` small and sparse.  scipy's HiGHS answers in floats;
:func:`round_solution` turns the answer into candidate :class:`~recurrence.allsizes.certificate.Certificate`
records with small denominators, each of which the caller must check exactly — the floats prove nothing.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from recurrence.allsizes.certificate import Certificate, Count, Density
from recurrence.allsizes.windows import WindowGraph, density_coefficients

__all__ = ["DENOMINATORS", "PHI_BOUND", "LPResult", "round_solution", "solve_lp"]

PHI_BOUND = 64
"""``|φ| ≤ PHI_BOUND`` and ``μ ≤ PHI_BOUND`` in the linear program."""

DENOMINATORS = (1, 2, 3, 4, 6, 8, 12, 24, 60, 120, 840, 2520, 10**4, 10**6)
"""The largest denominators tried, in turn, when the LP's floats are rounded."""


@dataclass(frozen=True)
class LPResult:
    """What HiGHS answered: ``feasible`` with ``φ`` per key and ``μ`` (floats), or the solver's message."""

    feasible: bool
    message: str
    phi: tuple[float, ...]
    mu: float
    variables: int
    constraints: int
    seconds: float


def solve_lp(graph: WindowGraph, density: Density | None, count: Count = "all") -> LPResult:
    """Search for ``φ``, ``μ`` and ``h`` with ``w_e + h(u) − h(v) ≤ 0`` on every edge (module docstring).

    Examples
    --------
    Rule 184 (rule ``fi``, ``V_max = 1``, no booths): a potential for ``1100`` with a window of 4 sites,
    none with one of 3.

    >>> from recurrence.allsizes.lifted import Family
    >>> from recurrence.allsizes.windows import build_window_graph
    >>> rule184 = Family(None, 1, 0, "fi")
    >>> [solve_lp(build_window_graph(rule184, m, ["1100"]), None).feasible for m in (3, 4)]
    [False, True]
    """
    from scipy.optimize import linprog  # type: ignore[import-untyped]
    from scipy.sparse import coo_matrix  # type: ignore[import-untyped]

    k, v, e = len(graph.keys), graph.nodes, graph.edges
    with_mu = density is not None
    n_var = 2 * k + v + 1  # phi, t = |phi|, h, mu
    rows = np.arange(e)
    coef = np.asarray([float(c) for c in density_coefficients(graph, density)])
    r = np.concatenate([rows, rows, rows, rows, rows])
    c = np.concatenate([graph.new, graph.old, 2 * k + graph.tails, 2 * k + graph.heads,
                        np.full(e, 2 * k + v)])
    x = np.concatenate([np.ones(e), -np.ones(e), np.ones(e), -np.ones(e), coef])
    ids = np.arange(k)
    r = np.concatenate([r, e + ids, e + ids, e + k + ids, e + k + ids])
    c = np.concatenate([c, ids, k + ids, ids, k + ids])
    x = np.concatenate([x, np.ones(k), -np.ones(k), -np.ones(k), -np.ones(k)])
    a_ub = coo_matrix((x, (r, c)), shape=(e + 2 * k, n_var)).tocsr()
    hits = graph.starts if count == "runs" else graph.hits
    b_ub = np.concatenate([-hits.astype(float), np.zeros(2 * k)])
    cost = np.concatenate([np.zeros(k), np.ones(k), np.zeros(v), [1e-3]])
    bounds = ([(-PHI_BOUND, PHI_BOUND)] * k + [(0, PHI_BOUND)] * k + [(None, None)] * v
              + [(0, PHI_BOUND if with_mu else 0)])
    start = time.perf_counter()
    res = linprog(cost, A_ub=a_ub, b_ub=b_ub, bounds=bounds, method="highs")
    seconds = time.perf_counter() - start
    if res.status != 0:
        return LPResult(False, str(res.message), (), 0.0, n_var, e + 2 * k, seconds)
    return LPResult(True, str(res.message), tuple(float(y) for y in res.x[:k]), float(res.x[-1]), n_var,
                    e + 2 * k, seconds)


def round_solution(graph: WindowGraph, density: Density | None, result: LPResult,
                   count: Count = "all") -> Iterator[Certificate]:
    """Candidate certificates from the LP's floats: each value's best rational of denominator at most
    ``D``, for each ``D`` of :data:`DENOMINATORS` in turn (each distinct candidate once)."""
    f = graph.family
    seen: set[object] = set()
    for d in DENOMINATORS:
        phi = tuple((key, q) for key, y in zip(graph.keys, result.phi, strict=True)
                    if (q := Fraction(y).limit_denominator(d)) != 0)
        mu = Fraction(result.mu).limit_denominator(d) if density is not None else Fraction(0)
        mu = max(mu, Fraction(0))
        if (phi, mu) in seen:
            continue
        seen.add((phi, mu))
        yield Certificate(f.spacing, f.vmax, f.t_wait, f.rule, graph.patterns, density, graph.window, mu, phi,
                          count=count)
