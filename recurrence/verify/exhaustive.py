"""The exhaustive strategy: every state of every sector of a :class:`~recurrence.verify.grid.Grid`.

:class:`Exhaustive` is what :func:`recurrence.verify.verify` does with a
``Grid``: results keyed by each claim's fingerprint and the grid's sector limit,
a sweep refused up front when its time estimate or its largest sector would not
fit, each ring checked by :func:`~recurrence.verify.runner.check_ring`, and the
verdicts ``held``, ``failed``, ``incomplete`` or ``unchecked``.

Examples
--------
>>> from recurrence.claims import claim
>>> strategy = Exhaustive(Grid(max_sites=3, vmax=(1,), t_wait=(0,)))
>>> strategy.cases(claim("lemma3"), Ring.uniform(4, 2, 2, 0)), strategy.max_states
((1, 2, 3, 4), 1000000000)
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass

from recurrence._resources import memory_limit
from recurrence.claims import Claim
from recurrence.costs import announce, check_time, sector_units, verify_estimate
from recurrence.errors import ClaimError, MemoryLimitError
from recurrence.exploration import largest_sector
from recurrence.indexing import state_space_size
from recurrence.model import Ring
from recurrence.records import RingResult
from recurrence.verify.executors import RingCheck
from recurrence.verify.fingerprint import claim_fingerprint
from recurrence.verify.grid import Grid
from recurrence.verify.runner import check_ring, claim_applies, exhaustive_cases
from recurrence.verify.verdicts import Verdict, VerdictStatus, tally

__all__ = ["Exhaustive", "exhaustive_verdict"]


@dataclass(frozen=True)
class Exhaustive:
    """How a :class:`~recurrence.verify.grid.Grid` is verified (see the module docstring)."""

    grid: Grid
    symmetry: bool = True
    max_time: int | None = None
    max_memory: int | None = None

    rederive = True
    """Stored failures are of whole sectors: the smallest are derived again when read."""

    @property
    def max_states(self) -> int:
        """The sector limit the results are stored under."""
        return self.grid.max_states

    what = "states or classes"
    """The progress bar counts what the engine explores: the rotation classes of a ring a rotation maps to
    itself (with ``symmetry``), else the states (:func:`recurrence.costs.sector_units`)."""

    def weigh(self, ring: Ring) -> int:
        """What the sweep explores on ``ring``: the states or rotation classes of every sector ``S(N, n)``,
        ``1 <= n <= N``, of at most ``max_states`` states.

        >>> ring = Ring(4, (), 1, 0)
        >>> Exhaustive(Grid(max_states=10**6), symmetry=False).weigh(ring)
        15
        >>> Exhaustive(Grid(max_states=4), symmetry=False).weigh(ring), Exhaustive(Grid(max_states=4)).weigh(ring)
        (9, 3)
        """
        return sum(sector_units(ring, n, self.symmetry) for n in range(1, ring.sites + 1)
                   if state_space_size(ring, n) <= self.grid.max_states)

    def keys(self, claims: Sequence[Claim]) -> dict[str, str]:
        """The key each claim's results are stored under: its fingerprint."""
        return {c.name: claim_fingerprint(c) for c in claims}

    def cases(self, c: Claim, ring: Ring) -> tuple[int | None, ...]:
        """The car counts a result of ``c`` on ``ring`` has outcomes for (``None``: the ring itself)."""
        return exhaustive_cases(c, ring)

    def plan(self, todo: list[tuple[Ring, list[Claim]]], run: str, *, jobs: int, progress: bool | None) -> RingCheck:
        """Refuse up front a sweep of ``todo`` that would take too long or not fit; else the check of one ring."""
        cases = [(r, n) for r, _ in todo for n in range(1, r.sites + 1)
                 if state_space_size(r, n) <= self.grid.max_states]
        estimate = check_time(verify_estimate(cases, jobs, self.symmetry), self.max_time)
        check_grid_memory(todo, self.grid.max_states, self.max_memory, self.symmetry)  # the time first: quicker
        announce(estimate, progress)
        return functools.partial(_exhaustive_ring, max_states=self.grid.max_states, max_memory=self.max_memory,
                                 run=run, symmetry=self.symmetry)

    def verdict(self, c: Claim, results: Sequence[RingResult], missing: int, fingerprint: str) -> Verdict:
        """The claim's verdict from its results over the grid."""
        return exhaustive_verdict(c, results, self.grid, missing, fingerprint)


def _exhaustive_ring(ring: Ring, claims: list[Claim], *, fingerprints: dict[str, str], max_states: int,
                     max_memory: int | None, run: str, symmetry: bool = True) -> list[RingResult]:
    """One ring of an exhaustive sweep, as :func:`recurrence.verify.executors.run_rings` calls it."""
    return check_ring(ring, claims, max_states=max_states, max_memory=max_memory, run=run,
                      fingerprints=fingerprints, symmetry=symmetry)


def exhaustive_verdict(c: Claim, results: Sequence[RingResult], grid: Grid, missing: int,
                       fingerprint: str) -> Verdict:
    """``failed`` on a failure; ``unchecked`` when rings are missing or no case was checked; ``incomplete``
    when some were skipped; else ``held``.

    >>> from recurrence.claims import claim
    >>> exhaustive_verdict(claim("prop1"), [], Grid(max_sites=2), 0, "").reason
    'no case of the grid meets its hypothesis (the first piece a1, b1 or c1)'
    """
    total, groups = tally(results)
    status: VerdictStatus
    reason = None
    if total.failed:
        status = "failed"
    elif missing:
        status, reason = "unchecked", f"{missing} of the grid's {len(grid.rings())} rings are not in the store"
    elif total.checked == 0 and grid.rule not in c.rules:
        status = "unchecked"
        reason = (f"it speaks of rule {', '.join(c.rules)}; the grid's rings run rule {grid.rule}")
    elif total.checked == 0:
        status = "unchecked"
        reason = (f"every one of its {total.skipped} cases was skipped (sectors above {grid.max_states:,} states)"
                  if total.skipped else "no case of the grid meets its hypothesis"
                  + (f" ({c.hypothesis})" if c.hypothesis else ""))
    elif total.skipped:
        status = "incomplete"
        reason = (f"held on {total.checked}, {total.skipped} skipped (sectors above {grid.max_states:,} states "
                  "are not checked)")
    else:
        status = "held"
    return Verdict(c, status, reason, total, groups, missing, fingerprint)


def check_grid_memory(todo: list[tuple[Ring, list[Claim]]], max_states: int, max_memory: int | None,
                      symmetry: bool = True) -> None:
    """Refuse up front when the largest sector to be explored would not fit.

    >>> check_grid_memory([], 10, None)
    """
    limit = memory_limit(max_memory)
    cases: list[tuple[Ring, int]] = []
    broken: dict[str, str] = {}
    for ring, claims in todo:
        for cars in range(1, ring.sites + 1):
            if state_space_size(ring, cars) > max_states:
                continue
            if any([c.level == "sector" and claim_applies(c, ring, cars, broken) for c in claims]):
                cases.append((ring, cars))
    if broken:
        raise ClaimError(next(iter(broken.values())))
    worst = largest_sector(cases, symmetry=symmetry)
    if worst is not None and worst[0] > limit:
        need, ring, cars = worst
        raise MemoryLimitError(
            f"the grid's largest sector S({ring.sites}, {cars}) (booths {list(ring.booths)}, V_max = {ring.vmax}, "
            f"t_wait = {ring.t_wait}) has {state_space_size(ring, cars):,} states and needs about "
            f"{need / 2**30:.2f} GiB of memory; the limit is {limit / 2**30:.2f} GiB (lower --max-states or "
            "raise --max-memory)")
