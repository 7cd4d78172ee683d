"""Held-out checks: a conjecture tested on rings it was not fitted on.

Two sources of rings the fit never saw:

- **exhaustive**: the family's next ring sizes beyond the fit's largest, every
  sector within a work budget explored exhaustively (every attractor);
- **sampled**: a ring of about a thousand sites, at densities inside every piece
  and just below and above every breakpoint, the exact orbits of seeded random
  states (:func:`recurrence.ensemble.random_ensemble`: uniform over ``S(N, n)``, or with per-booth waits
  a uniform placement of the cars, then uniform waits).

A check compares the observed ``⟨V⟩`` with the piece's function at ``ρ = n/N``:
for a single-valued conjecture every attractor must have it; for the lowest
(highest) branch the least (greatest) ``⟨V⟩`` must be it.  A sampled check of a
branch sees only some attractors: a value beyond the branch refutes it, the
branch's value met confirms it, neither leaves the check ``not reached``.

Examples
--------
>>> from fractions import Fraction as F
>>> judge("single", (F(1),), F(1), exhaustive=True), judge("lowest", (F(1, 2), F(1)), F(1, 3), exhaustive=False)
('agrees', 'not reached')
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction
from itertools import pairwise
from typing import Any

from recurrence.conjecture.data import Family, sector_point
from recurrence.costs import sector_units

__all__ = ["EXHAUSTIVE_CLASSES", "LARGE_SITES", "Check", "exhaustive_checks", "judge", "probe_densities",
           "sampled_checks"]

EXHAUSTIVE_CLASSES = 2_000_000
"""The classes a held-out exhaustive sector may have (larger sectors of the held-out rings are skipped, said so)."""

LARGE_SITES = 1000
"""About how many sites the sampled held-out ring has (a multiple of the family's unit)."""

Locate = Callable[[Fraction], tuple[int, Fraction] | None]
"""Per density, the piece that claims it and the function's value there (``None``: no piece claims it)."""


@dataclass(frozen=True)
class Check:
    """One held-out sector against the conjecture.

    ``verdict``: ``"agrees"``, ``"refutes"``, ``"not reached"`` (a sampled branch check that saw neither),
    ``"open"`` (an orbit did not close within the step limit) or ``"unclaimed"`` (no piece claims ``ρ``).
    """

    branch: str
    source: str
    sites: int
    cars: int
    observed: tuple[Fraction, ...]
    expected: Fraction | None
    piece: int | None
    verdict: str
    samples: int = 0

    @property
    def density(self) -> Fraction:
        return Fraction(self.cars, self.sites)

    def to_dict(self) -> dict[str, Any]:
        return {"source": self.source, "sites": self.sites, "cars": self.cars, "density": str(self.density),
                "observed": [str(v) for v in self.observed],
                "expected": None if self.expected is None else str(self.expected),
                "piece": None if self.piece is None else self.piece + 1, "verdict": self.verdict,
                "samples": self.samples}


def judge(branch: str, observed: tuple[Fraction, ...], expected: Fraction, *, exhaustive: bool) -> str:
    """The verdict of observed attractor speeds (increasing) against a branch's value."""
    if branch == "single":
        return "agrees" if set(observed) == {expected} else "refutes"
    seen = observed[0] if branch == "lowest" else observed[-1]
    beyond = seen < expected if branch == "lowest" else seen > expected
    if seen == expected:
        return "agrees"
    if beyond or exhaustive:
        return "refutes"
    return "not reached"


def exhaustive_checks(
    family: Family, sizes: Sequence[int], branches: Mapping[str, Locate], *, max_memory: int | None = None,
    budget: int = EXHAUSTIVE_CLASSES,
) -> tuple[tuple[Check, ...], tuple[tuple[int, int], ...]]:
    """Every sector within ``budget`` classes of each ring size, against each branch; also the skipped sectors.

    >>> claim = lambda rho: (0, Fraction(1))  # <V> = 1 everywhere
    >>> checks, skipped = exhaustive_checks(Family(spacing=3, vmax=2, waits=(1,)), [6], {"single": claim}, budget=10)
    >>> [(c.cars, c.verdict) for c in checks], skipped  # Theorem 1: 1 up to rho = 1/2, 3/5 at 5/6, 0 at 1
    ([(1, 'agrees'), (5, 'refutes'), (6, 'refutes')], ((6, 2), (6, 3), (6, 4)))
    """
    checks: list[Check] = []
    skipped: list[tuple[int, int]] = []
    for n in sizes:
        ring = family.ring(n)
        for k in range(1, n + 1):
            if sector_units(ring, k) > budget:
                skipped.append((n, k))
                continue
            point = sector_point(ring, k, max_memory)
            for name, locate in branches.items():
                checks.append(_check(name, "exhaustive", n, k, point.speeds, locate, exhaustive=True))
    return tuple(checks), tuple(skipped)


def _check(branch: str, source: str, sites: int, cars: int, observed: tuple[Fraction, ...], locate: Locate, *,
           exhaustive: bool, samples: int = 0) -> Check:
    claim = locate(Fraction(cars, sites))
    if claim is None:
        return Check(branch, source, sites, cars, observed, None, None, "unclaimed", samples)
    piece, value = claim
    verdict = judge(branch, observed, value, exhaustive=exhaustive) if observed else "open"
    return Check(branch, source, sites, cars, observed, value, piece, verdict, samples)


def probe_densities(intervals: Sequence[tuple[Fraction, Fraction]], sites: int) -> tuple[int, ...]:
    """Car counts on a ring of ``sites`` sites: the middle of every piece ``(lower, upper)`` and the counts
    just below and just above every boundary between pieces (the jam and the empty ring left out).

    >>> probe_densities([(Fraction(0), Fraction(1, 2)), (Fraction(1, 2), Fraction(1))], 100)
    (25, 49, 51, 75)
    """
    counts: set[int] = set()
    for lo, hi in intervals:
        counts.add(int((lo + hi) / 2 * sites))
    for (_, hi), (lo, _) in pairwise(intervals):
        below, above = hi * sites, lo * sites
        counts.add(int(below) - 1 if below == int(below) else int(below))
        counts.add(int(above) + 1)
    return tuple(sorted(k for k in counts if 0 < k < sites))


def sampled_checks(
    family: Family, sites: int, counts: Sequence[int], branches: Mapping[str, Locate], *, samples: int, seed: int,
    max_memory: int | None = None,
) -> tuple[Check, ...]:
    """Exact orbits of ``samples`` seeded random states at each car count, against each branch.

    >>> claim = lambda rho: (0, min(Fraction(2), (1 - rho) / rho))  # Fukui–Ishibashi, V_max = 2
    >>> checks = sampled_checks(Family(spacing=0, vmax=2, rule="fi"), 100, [20, 60], {"single": claim}, samples=2,
    ...                         seed=0)
    >>> [(c.cars, [str(v) for v in c.observed], c.verdict) for c in checks]
    [(20, ['2'], 'agrees'), (60, ['2/3'], 'agrees')]
    """
    from recurrence.ensemble import Weighting, random_ensemble

    ring = family.ring(sites)
    checks = []
    weighting: Weighting = "state" if ring.equal_waits else "placement"  # per-booth waits: the table is too large
    for k in counts:
        res = random_ensemble(ring, k, samples, seed=seed, weighting=weighting, max_memory=max_memory)
        observed = tuple(sorted(res.speeds)) if res.open == 0 else ()
        for name, locate in branches.items():
            checks.append(_check(name, "sampled", sites, k, observed, locate, exhaustive=False, samples=samples))
    return tuple(checks)
