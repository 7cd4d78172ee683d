"""The sampled strategy: claims on the attractors reached from random states of a sampled grid.

:class:`Sampled` is what :func:`recurrence.verify.verify` does with a
:class:`~recurrence.verify.sampled_grid.SampledGrid`.  For each ring and each
sampled car count, :func:`recurrence.verify.sampling.case_sectors` gives the
distinct attractors reached, in chunks of whole cycles, and every sector claim
is evaluated on every state of them (:func:`check_ring_sampled`).

A sampled verdict is ``refuted`` (a counterexample was found, with a witness
that replays), ``no counterexample`` (with the number of attractors and states
examined), ``incomplete`` (no counterexample, but some sampled orbits did not
close within the step budget, or some cases were skipped: each such case is
named, with the number of orbits left out) or ``unchecked``; never ``held``.
Claims that need the whole state space (the ensemble average of Theorem 1, the
booth arrangement) are ``unchecked`` with that reason.  Results go into the same
store as the exhaustive sweep, under
:func:`~recurrence.verify.sampled_grid.sampled_fingerprint`, with
``max_states = 0``, a limit no exhaustive sweep uses.

Examples
--------
>>> grid = SampledGrid(sites=(5,), spacing=(5,), vmax=(2,), t_wait=(1,), samples=16)
>>> [o.status for o in check_ring_sampled(grid.rings()[0], ["lemma2"], grid)[0].outcomes]
['ok', 'ok', 'failed', 'ok', 'ok']
"""

from __future__ import annotations

import functools
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

from recurrence._resources import memory_limit
from recurrence.claims import Claim
from recurrence.errors import ClaimError, MemoryLimitError
from recurrence.exploration import Sector, StateSpaceNeeded
from recurrence.model import Ring
from recurrence.records import Outcome, RingResult
from recurrence.verify.executors import RingCheck
from recurrence.verify.runner import case_words, check_returned, claim_applies, raise_broken, run_check, run_claims
from recurrence.verify.sampled_grid import SampledGrid, sampled_fingerprint
from recurrence.verify.sampling import Unclosed, case_sectors, chunk_budget, estimate_case_memory
from recurrence.verify.verdicts import Tally, Verdict, VerdictStatus, tally

__all__ = ["NAMED", "STATE_SPACE_REASON", "Sampled", "check_ring_sampled", "sampled_verdict"]

STATE_SPACE_REASON = ("it needs the whole state space S(N, n), and a sampled run sees only the attractors "
                      "reached (check it exhaustively: recurrence verify)")

@dataclass(frozen=True)
class Sampled:
    """How a :class:`~recurrence.verify.sampled_grid.SampledGrid` is verified (see the module docstring)."""

    grid: SampledGrid
    max_memory: int | None = None

    rederive = False
    """Stored failures are of sampled attractors, not of whole sectors: they are not derived again."""

    max_states = 0
    """The sector limit sampled results are stored under: one no exhaustive sweep uses."""

    what = "sampled states"
    """The progress bar counts the states sampled."""

    def weigh(self, ring: Ring) -> int:
        """The states sampled on ``ring``: ``samples`` per car count."""
        return self.grid.samples * len(self.grid.cars(ring))

    def keys(self, claims: Sequence[Claim]) -> dict[str, str]:
        """The key each claim's results are stored under: its fingerprint joined to the grid's key."""
        return {c.name: sampled_fingerprint(c, self.grid) for c in claims}

    def cases(self, c: Claim, ring: Ring) -> tuple[int | None, ...]:
        """The car counts a result of ``c`` on ``ring`` has outcomes for, as :func:`check_ring_sampled` gives them."""
        if c.level == "ring":
            return (None,)
        broken: dict[str, str] = {}
        out = tuple(n for n in self.grid.cars(ring) if claim_applies(c, ring, n, broken))
        if broken:
            raise ClaimError(next(iter(broken.values())))
        return out

    def plan(self, todo: list[tuple[Ring, list[Claim]]], run: str, *, jobs: int, progress: bool | None) -> RingCheck:
        """Refuse up front a sweep whose largest case would not fit in ``jobs`` processes; else a ring's check."""
        check_grid_memory(self.grid, [r for r, _ in todo], self.max_memory, jobs)
        return functools.partial(_sampled_ring, grid=self.grid, max_memory=self.max_memory, run=run)

    def verdict(self, c: Claim, results: Sequence[RingResult], missing: int, fingerprint: str) -> Verdict:
        """The claim's verdict from its results over the grid."""
        return sampled_verdict(c, results, self.grid, missing, fingerprint)


@dataclass
class _Seen:
    """One claim on one case so far."""

    attractors: int = 0
    states: int = 0
    outcome: Outcome | None = None


def check_ring_sampled(
    ring: Ring,
    claims: Iterable[Claim | str] | None = None,
    grid: SampledGrid | None = None,
    *,
    max_memory: int | None = None,
    run: str = "",
    fingerprints: Mapping[str, str] | None = None,
) -> list[RingResult]:
    """Claims on the sampled car counts of one ring: one :class:`~recurrence.records.RingResult` per claim.

    Each outcome counts the distinct attractors and their states examined, and
    the sampled orbits that did not close within ``grid.max_steps`` (``unclosed``,
    when there are any); a claim that needs the whole state space, or a case
    none of whose orbits closed, is ``"skipped"`` with the reason.
    ``fingerprints`` (claim name to stored fingerprint) default to
    :func:`sampled_fingerprint` of each claim.

    Raises
    ------
    ClaimError
        If a claim's ``applies`` or ``check`` raised or returned something other
        than a witness or ``None``.

    Examples
    --------
    >>> grid = SampledGrid(sites=(5,), spacing=(5,), vmax=(2,), t_wait=(1,), samples=16)
    >>> [o.status for o in check_ring_sampled(grid.rings()[0], ["lemma2"], grid)[0].outcomes]
    ['ok', 'ok', 'failed', 'ok', 'ok']
    """
    grid = SampledGrid() if grid is None else grid
    todo = list(run_claims(claims))
    outcomes: dict[str, list[Outcome]] = {c.name: [] for c in todo}
    broken: dict[str, str] = {}
    for c in todo:
        if c.level == "ring":
            run_check(c, ring, None, lambda c=c: c.check(ring), outcomes, broken)
    for cars in grid.cars(ring):
        here = [c for c in todo if c.level == "sector" and claim_applies(c, ring, cars, broken)]
        if here:
            for name, o in _check_case(ring, cars, here, grid, max_memory, broken).items():
                outcomes[name].append(o)
    keys = fingerprints or {c.name: sampled_fingerprint(c, grid) for c in todo}
    results = [RingResult(c.name, keys[c.name], ring, 0, tuple(outcomes[c.name]), run)
               for c in todo if c.name not in broken]
    raise_broken(broken, results)
    return results


def _check_case(ring: Ring, cars: int, claims: list[Claim], grid: SampledGrid, max_memory: int | None,
                broken: dict[str, str]) -> dict[str, Outcome]:
    seen = {c.name: _Seen() for c in claims}
    unclosed = Unclosed()
    for sector in case_sectors(ring, cars, grid.samples, grid.case_seed(ring, cars), grid.max_steps, max_memory,
                                None, unclosed):
        for c in claims:
            s = seen[c.name]
            if s.outcome is None and c.name not in broken:
                s.outcome = _check_chunk(c, sector, s, broken)
        if all(s.outcome is not None for s in seen.values()):
            break
    out = {}
    for c in claims:
        s = seen[c.name]
        if c.name in broken:
            continue
        if s.outcome is not None:
            o = s.outcome
        elif s.attractors == 0:
            o = Outcome(cars, "skipped", reason=f"no sampled orbit closed within {grid.max_steps} steps")
        else:
            o = Outcome(cars, "ok", attractors=s.attractors, states=s.states)
        out[c.name] = replace(o, unclosed=unclosed.rows or None) if o.reason != STATE_SPACE_REASON else o
    return out


def _check_chunk(c: Claim, sector: Sector, seen: _Seen, broken: dict[str, str]) -> Outcome | None:
    """Run one claim on one chunk; the case's outcome when this chunk settles it, else ``None``."""
    ring, cars = sector.ring, sector.cars
    try:
        w: Any = c.check(sector)  # a user's check may return anything
    except StateSpaceNeeded:
        return Outcome(cars, "skipped", reason=STATE_SPACE_REASON)
    except Exception as exc:  # a user's check may raise anything
        broken[c.name] = f"{case_words(c, ring, cars)}: check raised {type(exc).__name__}: {exc}"
        return None
    problem = check_returned(c, w, ring, cars)
    if problem is not None:
        broken[c.name] = f"{case_words(c, ring, cars)}: check returned {problem}"
        return None
    seen.attractors += int(sector.periods.size)
    seen.states += sector.size
    return None if w is None else Outcome(cars, "failed", w, seen.attractors, seen.states)


def check_grid_memory(grid: SampledGrid, rings: list[Ring], max_memory: int | None, workers: int) -> None:
    """Refuse up front when the largest case, in each of ``workers`` processes at once, would not fit.

    >>> check_grid_memory(SampledGrid(sites=(20,), spacing=(5,)), [], None, 1)
    """
    limit = memory_limit(max_memory)
    chunk = chunk_budget(limit // max(1, min(workers, len(rings))))
    worst = max(((estimate_case_memory(r, n, grid.samples, chunk), r, n) for r in rings for n in grid.cars(r)),
                default=None, key=lambda x: x[0])
    if worst is None:
        return
    need, ring, cars = worst
    together = need * max(1, min(workers, len(rings)))
    if together > limit:
        raise MemoryLimitError(
            f"the grid's largest case, N = {ring.sites} (K = {len(ring.booths)}), n = {cars} with "
            f"{grid.samples} samples, needs about {need / 2**30:.2f} GiB ({together / 2**30:.2f} GiB in "
            f"{min(workers, len(rings))} processes); the limit is {limit / 2**30:.2f} GiB (use fewer samples or "
            "jobs, or raise --max-memory)")


def _sampled_ring(ring: Ring, claims: list[Claim], *, fingerprints: dict[str, str], grid: SampledGrid,
                  max_memory: int | None, run: str) -> list[RingResult]:
    """One ring of a sampled sweep, as :func:`recurrence.verify.executors.run_rings` calls it."""
    return check_ring_sampled(ring, claims, grid, max_memory=max_memory, run=run, fingerprints=fingerprints)


def sampled_verdict(c: Claim, results: Sequence[RingResult], grid: SampledGrid, missing: int,
                    fingerprint: str) -> Verdict:
    """``refuted`` on a counterexample; ``unchecked`` when rings are missing or nothing was examined;
    ``incomplete`` when orbits did not close or cases were skipped; else ``no counterexample``.

    >>> from recurrence.claims import claim
    >>> sampled_verdict(claim("prop1"), [], SampledGrid(sites=(20,), spacing=(5,)), 0, "").status
    'unchecked'
    """
    total, groups = tally(results)
    reasons = list(dict.fromkeys(o.reason for r in results for o in r.outcomes if o.reason is not None))
    status: VerdictStatus = "no counterexample"
    reason = None
    if total.failed:
        status = "refuted"
    elif missing:
        status, reason = "unchecked", f"{missing} of the grid's {len(grid.rings())} rings are not in the store"
    elif total.checked == 0 and grid.rule not in c.rules:
        status, reason = "unchecked", f"it speaks of rule {', '.join(c.rules)}; the grid's rings run rule {grid.rule}"
    elif total.checked == 0 or (c.level == "sector" and total.attractors == 0):
        status = "unchecked"
        reason = ("; ".join(reasons) if reasons else "no case of the grid meets its hypothesis"
                  + (f" ({c.hypothesis})" if c.hypothesis else ""))
    elif total.skipped or total.unclosed:
        status, reason = "incomplete", _left_out(total, results, grid)
    unclosed = tuple((r.ring, o.cars, o.unclosed) for r in results for o in r.outcomes
                     if o.unclosed and o.cars is not None)
    return Verdict(c, status, reason, total, groups, missing, fingerprint, mode="sampled", unclosed=unclosed)


NAMED = 12
"""The most cases a verdict's reason names one by one (``--json`` lists every one)."""


def _left_out(total: Tally, results: Sequence[RingResult], grid: SampledGrid) -> str:
    """What an incomplete sampled verdict left out: the orbits that did not close and the cases skipped, named.

    >>> grid = SampledGrid(sites=(10,), spacing=(5,), vmax=(2,), t_wait=(1,), samples=8, max_steps=60)
    >>> r = RingResult("c", "f", grid.rings()[0], 0, (
    ...     Outcome(2, "ok", attractors=1, states=4, unclosed=3),
    ...     Outcome(5, "skipped", reason="no sampled orbit closed within 60 steps", unclosed=8)))
    >>> print(*_left_out(tally([r])[0], [r], grid).split(": "), sep="\\n")
    no counterexample on 1, 1 skipped; 11 sampled orbits did not close within 60 steps
    N = 10 (K = 2, V_max = 2, t_wait = 1) n = 2 (3 of 8), n = 5 (8 of 8)
    """
    words = [f"no counterexample on {total.checked}" + (f", {total.skipped} skipped" if total.skipped else "")]
    if total.unclosed:
        by_ring = [f"{_ring_words(r.ring)} " + ", ".join(f"n = {o.cars} ({o.unclosed} of {grid.samples})"
                                                         for o in r.outcomes if o.unclosed)
                   for r in results if any(o.unclosed for o in r.outcomes)]
        words.append(f"{total.unclosed:,} sampled orbits did not close within {grid.max_steps} steps: "
                     + _named(by_ring))
    skipped = [(o.reason, f"n = {o.cars} on N = {r.ring.sites}") for r in results for o in r.outcomes
               if o.status == "skipped" and not o.unclosed]
    for why in dict.fromkeys(w for w, _ in skipped):
        words.append(f"skipped: {_named([case for w, case in skipped if w == why])} ({why})")
    return "; ".join(words)


def _named(items: list[str]) -> str:
    shown = items[:NAMED]
    more = "" if len(items) <= NAMED else f", and {len(items) - NAMED} more (every one in --json)"
    return ", ".join(shown) + more


def _ring_words(ring: Ring) -> str:
    return f"N = {ring.sites} (K = {len(ring.booths)}, V_max = {ring.vmax}, t_wait = {ring.t_wait})"


