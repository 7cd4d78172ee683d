"""Claims on large rings: seeded random states evolved to their exact cycles, every claim checked there.

The exhaustive sweep (:func:`recurrence.sweep.verify`) enumerates ``S(N, n)``
and stops near ``N = 12``.  :func:`verify_sampled` asks the same claims of
uniform rings of hundreds or thousands of sites: for each ring of a
:class:`SampledGrid` and a few car counts per piece of Theorem 1, seeded
random states uniform over ``S(N, n)`` (as :func:`recurrence.ensemble.ensemble_states`
draws them) are evolved to their exact cycles by the batched engine, distinct
attractors are told apart exactly, and every sector claim is evaluated on every
state of every attractor reached, in chunks of whole cycles
(:func:`sampled_sectors`).  The key step of Lemma 2, a claim about ``T²(S)``,
is also evaluated on the second images ``T²(x0)`` of the sampled states (the
``states`` counted are those of the attractors; the key step sees the
``samples`` second images of each case besides).

A sampled verdict is ``refuted`` (a counterexample was found, with a witness
that replays), ``no counterexample`` (with the number of attractors and states
examined), ``incomplete`` (no counterexample, but some sampled orbits did not
close within the step budget, or some cases were skipped: each such case is
named, with the number of orbits left out) or ``unchecked``; never ``held``.
Claims that need the whole state space (the ensemble average of Theorem 1, the
booth arrangement) are
``unchecked`` with that reason.  Results go into the same store as the
exhaustive sweep, under the claim's fingerprint joined to a digest of the
sampling parameters and the sampling code (:meth:`SampledGrid.key`), with
``max_states = 0``, a limit no exhaustive sweep uses.

Examples
--------
>>> grid = SampledGrid(sites=(20,), spacing=(5,), vmax=(2,), t_wait=(1,), samples=8)
>>> v = verify_sampled(grid, ["lemma2", "prop4_flux", "theorem1_ensemble"])
>>> v["lemma2"].status, v["prop4_flux"].status, v["prop4_flux"].attractors > 0
('refuted', 'no counterexample', True)
>>> v["theorem1_ensemble"].status
'unchecked'
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field, replace
from fractions import Fraction
from typing import Any

import numpy as np
import numpy.typing as npt

from recurrence import _ensemble_engine as engine
from recurrence._resources import memory_limit
from recurrence.claims import Claim, resolve_claims
from recurrence.ensemble import ensemble_memory, ensemble_states
from recurrence.errors import ClaimError, MemoryLimitError, ModelError, ModelTypeError
from recurrence.fingerprint import SAMPLED_ROOTS, claim_fingerprint, closure_digest
from recurrence.model import Ring
from recurrence.records import Outcome, RingResult
from recurrence.sector import SecondImages, Sector, StateSpaceNeeded
from recurrence.store import ResultStore
from recurrence.sweep import (
    RingCheck,
    Tally,
    Verdict,
    Verdicts,
    VerdictStatus,
    _applies,
    _ClaimRunError,
    _returned_problem,
    _run,
    _where,
    check_run_arguments,
    claims_of_run,
    sweep_rings,
    tally,
)
from recurrence.theorem import regime, regimes
from recurrence.validate import check_fraction, show

__all__ = [
    "BYTES_PER_CELL",
    "CHUNK_BYTES",
    "SampledGrid",
    "check_ring_sampled",
    "chunk_budget",
    "code_key",
    "estimate_case_memory",
    "readable_sampled",
    "sampled_fingerprint",
    "sampled_sectors",
    "verify_sampled",
]

BYTES_PER_CELL = 96
"""Bytes per site and state the claims' site-major arrays take at most (the state, speeds, blockers,
clusters and their temporaries, int64 where the :class:`~recurrence.sector.Sector` makes them so)."""

CHUNK_BYTES = 256 * 2**20
"""The memory one chunk of cycle states may take for its claims' arrays (at least one whole cycle)."""


STATE_SPACE_REASON = ("it needs the whole state space S(N, n), and a sampled run sees only the attractors "
                      "reached (check it exhaustively: recurrence verify)")


# --- the grid ------------------------------------------------------------------------------------


def _ints(value: Iterable[int], what: str, least: int) -> tuple[int, ...]:
    out = tuple(value)
    if not out or any(isinstance(v, bool) or not isinstance(v, int) or v < least for v in out):
        raise ModelError(f"every {what} of the sampled grid must be an integer >= {least}, got {list(out)}")
    return out


@dataclass(frozen=True)
class SampledGrid:
    """The rings and car counts of a sampled sweep, and how they are sampled.

    The rings are uniform, of ``N`` sites in ``sites`` with ``N/L`` booths for
    each spacing ``L`` in ``spacing`` that divides ``N``, for every ``V_max``
    and ``t_wait`` given.  The car counts of a ring are, per piece of Theorem 1,
    the lowest, middle and highest inside the piece, or ``ρN`` for each
    density of ``densities``.  Each case (ring, ``n``) gets ``samples`` random
    states of its own seed, derived from ``seed`` and the case
    (:meth:`case_seed`); an orbit not closed within ``max_steps`` steps is not
    examined.

    Examples
    --------
    >>> grid = SampledGrid(sites=(100,), spacing=(3, 5), vmax=(2,), t_wait=(1,))
    >>> [(r.sites, len(r.booths)) for r in grid.rings()]
    [(100, 20)]
    >>> grid.cars(grid.rings()[0])
    (1, 20, 40, 41, 70, 99, 100)
    >>> SampledGrid(sites=(100,), spacing=(5,), densities=(Fraction(1, 3),))
    Traceback (most recent call last):
    ...
    recurrence.errors.ModelError: density 1/3 gives 100/3 cars on 100 sites, not a whole number
    """

    sites: tuple[int, ...] = (100, 1000)
    spacing: tuple[int, ...] = (3, 5, 10)
    vmax: tuple[int, ...] = (1, 2, 3, 4)
    t_wait: tuple[int, ...] = (0, 1, 2, 3)
    samples: int = 32
    seed: int = 0
    densities: tuple[Fraction, ...] | None = None
    max_steps: int | None = 10**6
    rule: str = "tollbooth"
    _rings: tuple[Ring, ...] = field(default=(), init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for what, least in (("sites", 1), ("spacing", 1), ("vmax", 1), ("t_wait", 0)):
            object.__setattr__(self, what, _ints(getattr(self, what), what, least))
        _ints([self.samples], "samples", 1)
        _ints([self.seed], "seed", 0)
        if self.max_steps is not None:
            _ints([self.max_steps], "max_steps", 1)
        rings = tuple(Ring.uniform(n, n // s, v, t, self.rule) for n in sorted(set(self.sites))
                      for s in sorted(set(self.spacing)) if n % s == 0 for v in self.vmax for t in self.t_wait)
        if not rings:
            raise ModelError(f"no ring size of {list(self.sites)} is a multiple of a spacing of {list(self.spacing)}")
        object.__setattr__(self, "_rings", rings)
        if self.densities is not None:
            given: object = self.densities
            if isinstance(given, str | bytes) or not isinstance(given, Iterable):
                raise ModelTypeError(f"densities must be a sequence of Fraction, got {show(given)}")
            object.__setattr__(self, "densities", tuple(check_fraction("density", d) for d in given))
            self._check_densities()

    def _check_densities(self) -> None:
        assert self.densities is not None
        if not self.densities:
            raise ModelError("the list of densities is empty")
        for d in self.densities:
            if not 0 < d <= 1:
                raise ModelError(f"a density must be in (0, 1], got {d}")
            for n in sorted(set(self.sites)):
                if (d * n).denominator != 1:
                    raise ModelError(f"density {d} gives {d * n} cars on {n} sites, not a whole number")

    def rings(self) -> list[Ring]:
        """The grid's rings, smallest first."""
        return list(self._rings)

    def cars(self, ring: Ring) -> tuple[int, ...]:
        """The car counts sampled on ``ring``, increasing."""
        if self.densities is not None:
            return tuple(sorted({int(d * ring.sites) for d in self.densities}))
        out: set[int] = set()
        n, d = ring.sites, ring.booth_density
        for r in regimes(ring.vmax, ring.t_wait, d):
            lo = int(r.lower * n) + 1 if r.lower < r.upper else int(r.upper * n)
            hi = (-int(-r.upper * n) - 1) if r.upper_open else int(r.upper * n)
            inside = [c for c in (lo, (lo + hi) // 2, hi) if 1 <= c <= n
                      and regime(Fraction(c, n), ring.vmax, ring.t_wait, d).name == r.name]
            out.update(inside)
        return tuple(sorted(out))

    def case_seed(self, ring: Ring, cars: int) -> int:
        """The seed of one case, derived from :attr:`seed` and the case (reproducible, distinct per case).

        >>> g = SampledGrid(sites=(20,), spacing=(5,))
        >>> g.case_seed(g.rings()[0], 4) == g.case_seed(g.rings()[0], 4) != g.case_seed(g.rings()[0], 5)
        True
        """
        words = [self.seed, ring.sites, len(ring.booths), ring.vmax, ring.t_wait, cars]
        return int(np.random.SeedSequence(words).generate_state(1, np.uint64)[0] >> np.uint64(1))

    def parameters(self) -> dict[str, Any]:
        """What, besides the ring, decides a sampled result: seed, samples, densities, max steps."""
        return {"samples": self.samples, "seed": self.seed, "weighting": "state", "max_steps": self.max_steps,
                "densities": "3 per piece of Theorem 1" if self.densities is None
                else [str(d) for d in self.densities]}

    def key(self) -> str:
        """32 hex digits: 16 of the sampling parameters, then 16 of the sampling code's source (every module
        of the package the sampled sweep may import, :func:`recurrence.fingerprint.sampled_modules`), so that
        a result of other sampling code can be told apart from one of other parameters.

        >>> len(SampledGrid().key()), SampledGrid().key()[16:] == SampledGrid(seed=1).key()[16:] == code_key()
        (32, True)
        """
        return hashlib.sha256(json.dumps(self.parameters(), sort_keys=True).encode()).hexdigest()[:16] + code_key()

    def as_json(self) -> dict[str, Any]:
        return {"sites": sorted(set(self.sites)), "spacing": sorted(set(self.spacing)), "booths": "N/L uniform",
                "vmax": list(self.vmax), "t_wait": list(self.t_wait), **self.parameters(),
                **({} if self.rule == "tollbooth" else {"rule": self.rule})}

    def describe(self) -> list[str]:
        """The lines the verdict table opens with."""
        dens = ("the lowest, middle and highest n inside each piece of Theorem 1" if self.densities is None
                else "rho = " + ", ".join(str(d) for d in self.densities))
        return [f"sampled grid: N {sorted(set(self.sites))}, spacing L {sorted(set(self.spacing))} (K = N/L), "
                f"V_max {list(self.vmax)}, t_wait {list(self.t_wait)}"
                + ("" if self.rule == "tollbooth" else f", rule {self.rule}") + f"; {len(self._rings)} rings",
                f"per ring: {dens}; {self.samples} random states of S(N, n) per case (seed {self.seed}), "
                f"max steps {self.max_steps if self.max_steps is not None else 'none'}"]


# --- one case: sampled states to chunks of whole cycles ------------------------------------------

IntArray = npt.NDArray[np.int64]


def sampled_sectors(
    ring: Ring, cars: int, samples: int, *, seed: int = 0, max_steps: int | None = 10**6,
    max_memory: int | None = None, chunk_bytes: int | None = None,
) -> Iterator[Sector]:
    """The distinct attractors reached from ``samples`` random states of ``S(N, n)``, as sectors of whole cycles.

    The states are :func:`recurrence.ensemble.ensemble_states` (weighting
    ``"state"``) of ``seed``; their orbits are found by the batched engine,
    each row is stepped to its cycle, and two rows are the same attractor
    when one's cycle passes through the other's first cycle state (states
    compared exactly).  Each yielded :class:`~recurrence.sector.Sector` holds
    whole cycles, at most ``chunk_bytes // (N * BYTES_PER_CELL)`` states unless
    one cycle alone is longer (``chunk_bytes`` defaults to :func:`chunk_budget`);
    the first also carries the second images ``T²(x0)`` of the sampled states (``second_images``), the others none.
    Orbits not closed within ``max_steps`` are left out (:func:`check_ring_sampled` counts them).

    Raises
    ------
    MemoryLimitError
        If one cycle's arrays would exceed ``max_memory`` (default 80% of the
        memory available), before they are made.

    Examples
    --------
    >>> ring = Ring.uniform(5, 1, vmax=2, t_wait=1)
    >>> sectors = list(sampled_sectors(ring, 3, 16, seed=0))
    >>> [s.periods.tolist() for s in sectors], sectors[0].second_images.size
    ([[2, 2]], 16)
    >>> from recurrence.model import format_state
    >>> [format_state(ring, s) for s in sectors[0].states()]
    ['[1:1]0101', '[1]0011', '[1]0101', '[1:1]1010']
    """
    yield from _case_sectors(ring, cars, samples, seed, max_steps, max_memory, chunk_bytes, _Unclosed())


@dataclass
class _Unclosed:
    """How many sampled orbits of a case did not close within the step budget (known before the first chunk)."""

    rows: int = 0


def _case_sectors(ring: Ring, cars: int, samples: int, seed: int, max_steps: int | None, max_memory: int | None,
                  chunk_bytes: int | None, unclosed: _Unclosed) -> Iterator[Sector]:
    """:func:`sampled_sectors`, setting ``unclosed.rows`` before anything is yielded."""
    tab = engine.Tables.of(ring)
    x0 = engine.encode(ring, list(ensemble_states(ring, cars, samples, seed=seed, weighting="state",
                                               max_memory=max_memory)))
    out = engine.orbits(tab, x0, max_steps, None)
    images = _second_images(tab, ring, x0)
    closed = np.flatnonzero(out.period >= 0)
    unclosed.rows = samples - int(closed.size)
    if not closed.size:
        return
    entries = _advance(tab, x0.take(closed), out.transient[closed])
    periods = out.period[closed]
    reps = _distinct(tab, entries, periods, out.cycle_moves[closed])
    limit = memory_limit(max_memory)
    budget = chunk_budget(limit) if chunk_bytes is None else chunk_bytes
    per_chunk = max(1, budget // (ring.sites * BYTES_PER_CELL))
    none, zero = np.zeros((ring.sites, 0), dtype=np.bool_), np.zeros((ring.sites, 0), dtype=np.int16)
    empty = SecondImages(none, zero, none.copy(), zero.copy())
    for chunk in _chunks(reps, periods, per_chunk):
        _check_cycle_memory(ring, int(periods[chunk].sum()), limit)
        occ, wait, starts = _cycle_arrays(tab, ring, entries.take(chunk), periods[chunk])
        yield Sector(ring, cars, occ, wait, starts, periods[chunk].copy(), second_images=images)
        images = empty


def _site_major(ring: Ring, batch: engine.Batch) -> tuple[npt.NDArray[np.bool_], npt.NDArray[Any]]:
    rows = batch.rows
    occ = np.zeros((ring.sites, rows), dtype=np.bool_)
    wait = np.zeros((ring.sites, rows), dtype=batch.wait.dtype)
    cols = np.broadcast_to(np.arange(rows)[:, None], batch.pos.shape)
    occ[batch.pos, cols] = True
    wait[batch.pos, cols] = batch.wait
    return occ, wait


def _second_images(tab: engine.Tables, ring: Ring, x0: engine.Batch) -> SecondImages:
    twice = engine.step(tab, engine.step(tab, x0)[0])[0]
    return SecondImages(*_site_major(ring, twice), *_site_major(ring, x0))


def _advance(tab: engine.Tables, batch: engine.Batch, by: IntArray) -> engine.Batch:
    """Row ``i`` stepped ``by[i]`` times."""
    cur = batch.copy()
    for t in range(int(by.max(initial=0))):
        live = np.flatnonzero(by > t)
        nxt = engine.step(tab, cur.take(live))[0]
        cur.pos[live], cur.wait[live] = nxt.pos, nxt.wait
    return cur


def _row_key(batch: engine.Batch, r: int) -> bytes:
    return bytes(batch.pos[r].tobytes()) + bytes(batch.wait[r].tobytes())


def _distinct(tab: engine.Tables, entries: engine.Batch, periods: IntArray, moves: IntArray) -> list[int]:
    """One row per distinct attractor (the first to reach it).  Rows on one attractor have the same period
    and moves per period; among rows that share them, a row whose cycle passes through another row's entry
    state is merged with it (exact byte equality of canonical rows)."""
    parent = list(range(entries.rows))

    def root(r: int) -> int:
        while parent[r] != r:
            parent[r] = parent[parent[r]]
            r = parent[r]
        return r

    _, group, size = np.unique(np.stack([periods, moves], axis=1), axis=0, return_inverse=True,
                               return_counts=True)
    shared = np.flatnonzero(size[group.ravel()] > 1)  # rows that may be on another row's attractor
    first: dict[bytes, int] = {}
    for r in shared.tolist():
        first.setdefault(_row_key(entries, r), r)
    live, cur = shared, entries.take(shared)
    for t in range(int(periods[shared].max(initial=0))):
        for i, r in enumerate(live.tolist()):
            other = first.get(_row_key(cur, i))
            if other is not None and root(other) != root(r):
                a, b = sorted((root(other), root(r)))
                parent[b] = a
        keep = periods[live] > t + 1
        live, cur = live[keep], engine.step(tab, cur.take(keep))[0]
    return sorted({root(r) for r in range(entries.rows)})


def _chunks(reps: list[int], periods: IntArray, per_chunk: int) -> Iterator[IntArray]:
    chunk: list[int] = []
    size = 0
    for r in reps:
        if chunk and size + int(periods[r]) > per_chunk:
            yield np.array(chunk, dtype=np.int64)
            chunk, size = [], 0
        chunk.append(r)
        size += int(periods[r])
    if chunk:
        yield np.array(chunk, dtype=np.int64)


def _check_cycle_memory(ring: Ring, states: int, limit: int) -> None:
    need = ring.sites * states * BYTES_PER_CELL
    if need > limit:
        raise MemoryLimitError(
            f"an attractor of {states:,} states on N = {ring.sites} sites (booths {len(ring.booths)}, V_max = "
            f"{ring.vmax}, t_wait = {ring.t_wait}) needs about {need / 2**30:.2f} GiB for its claims' arrays; "
            f"the limit is {limit / 2**30:.2f} GiB (raise --max-memory)")


def _cycle_arrays(tab: engine.Tables, ring: Ring, entries: engine.Batch,
                  periods: IntArray) -> tuple[npt.NDArray[np.bool_], npt.NDArray[Any], IntArray]:
    """Every state of each row's cycle, site-major, cycle after cycle in orbit order from the entry state."""
    starts = np.concatenate(([0], np.cumsum(periods)[:-1])).astype(np.int64)
    total = int(periods.sum())
    occ = np.zeros((ring.sites, total), dtype=np.bool_)
    wait = np.zeros((ring.sites, total), dtype=entries.wait.dtype)
    live, cur = np.arange(entries.rows), entries
    for t in range(int(periods.max(initial=0))):
        cols = np.broadcast_to((starts[live] + t)[:, None], cur.pos.shape)
        occ[cur.pos, cols] = True
        wait[cur.pos, cols] = cur.wait
        keep = periods[live] > t + 1
        live, cur = live[keep], engine.step(tab, cur.take(keep))[0]
    return occ, wait, starts


# --- one ring ------------------------------------------------------------------------------------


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
    todo = [c if isinstance(c, Claim) else resolve_claims([c])[0] for c in (claims or resolve_claims())]
    outcomes: dict[str, list[Outcome]] = {c.name: [] for c in todo}
    broken: dict[str, str] = {}
    for c in todo:
        if c.level == "ring":
            _run(c, ring, None, lambda c=c: c.check(ring), outcomes, broken)
    for cars in grid.cars(ring):
        here = [c for c in todo if c.level == "sector" and _applies(c, ring, cars, broken)]
        if here:
            for name, o in _check_case(ring, cars, here, grid, max_memory, broken).items():
                outcomes[name].append(o)
    keys = fingerprints or {c.name: sampled_fingerprint(c, grid) for c in todo}
    results = [RingResult(c.name, keys[c.name], ring, 0, tuple(outcomes[c.name]), run)
               for c in todo if c.name not in broken]
    if broken:
        name, message = next(iter(broken.items()))
        raise _ClaimRunError(name, message, results)
    return results


def _check_case(ring: Ring, cars: int, claims: list[Claim], grid: SampledGrid, max_memory: int | None,
                broken: dict[str, str]) -> dict[str, Outcome]:
    seen = {c.name: _Seen() for c in claims}
    unclosed = _Unclosed()
    for sector in _case_sectors(ring, cars, grid.samples, grid.case_seed(ring, cars), grid.max_steps, max_memory,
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
        broken[c.name] = f"{_where(c, ring, cars)}: check raised {type(exc).__name__}: {exc}"
        return None
    problem = _returned_problem(c, w, ring, cars)
    if problem is not None:
        broken[c.name] = f"{_where(c, ring, cars)}: check returned {problem}"
        return None
    seen.attractors += int(sector.periods.size)
    seen.states += sector.size
    return None if w is None else Outcome(cars, "failed", w, seen.attractors, seen.states)


@functools.cache
def code_key() -> str:
    """16 hex digits of the source of every module of the package the sampled sweep may import."""
    return closure_digest(SAMPLED_ROOTS)[:16]


def sampled_fingerprint(c: Claim, grid: SampledGrid) -> str:
    """The key a sampled result of ``c`` is stored under: its fingerprint and the grid's :meth:`~SampledGrid.key`."""
    return f"{claim_fingerprint(c)}-{grid.key()}"


def readable_sampled(fingerprint: str, c: Claim) -> bool:
    """Whether a sampled result stored under ``fingerprint`` is of ``c``'s current code and the current
    sampling code (for some sampling parameters): one that a sweep of this code may read.

    >>> from recurrence.claims import claim
    >>> readable_sampled(sampled_fingerprint(claim("prop1"), SampledGrid(seed=5)), claim("prop1"))
    True
    >>> readable_sampled(sampled_fingerprint(claim("prop1"), SampledGrid())[:-1] + "x", claim("prop1"))
    False
    """
    head, _, key = fingerprint.partition("-")
    return head == claim_fingerprint(c) and len(key) == 32 and key[16:] == code_key()


# --- verdicts ------------------------------------------------------------------------------------


def _verdict(c: Claim, results: list[RingResult], grid: SampledGrid, missing: int, fingerprint: str) -> Verdict:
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


def _left_out(total: Tally, results: list[RingResult], grid: SampledGrid) -> str:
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


# --- the sweep -----------------------------------------------------------------------------------


def verify_sampled(
    grid: SampledGrid | None = None,
    claims: Iterable[Claim | str] | None = None,
    *,
    store: ResultStore | str | os.PathLike[str] | None = None,
    jobs: int = 1,
    scheduler: str | None = None,
    max_memory: int | None = None,
    progress: bool | None = False,
    from_store: bool = False,
) -> Verdicts:
    """Check claims on the attractors reached from random states of every ring of a sampled grid.

    Parameters
    ----------
    grid : SampledGrid, optional
        Default: ``SampledGrid()`` (``N`` 100 and 1000, ``L`` 3, 5, 10, ``V_max``
        1–4, ``t_wait`` 0–3, 32 samples per case, seed 0).
    claims, store, jobs, scheduler, max_memory, progress, from_store
        As for :func:`recurrence.sweep.verify`; results are stored under
        :func:`sampled_fingerprint`, so a rerun with the same sampling computes
        nothing and one with another seed or sample count recomputes.

    Returns
    -------
    Verdicts
        ``mode == "sampled"``: each verdict ``refuted``, ``no counterexample``
        (with ``attractors`` and ``states`` examined) or ``unchecked``.

    Raises
    ------
    MemoryLimitError
        If a case's batch of orbits and one chunk of cycle states would not fit
        (nothing is computed).
    ClaimError
        If a claim's code raised; the other results are kept in the store.

    Examples
    --------
    >>> grid = SampledGrid(sites=(20,), spacing=(5, 10), vmax=(3,), t_wait=(0,), samples=4)
    >>> v = verify_sampled(grid, ["prop3"])
    >>> v.mode, v["prop3"].status, v["prop3"].states > 0
    ('sampled', 'no counterexample', True)
    """
    grid = SampledGrid() if grid is None else grid
    if not isinstance(grid, SampledGrid):
        raise ModelTypeError(f"grid must be a SampledGrid (recurrence.verify takes a Grid), got {show(grid)}")
    check_run_arguments(store=store, jobs=jobs, max_memory=max_memory, from_store=from_store, progress=progress,
                        scheduler=scheduler)
    chosen = claims_of_run(claims)
    if isinstance(store, ResultStore):
        return _verify(grid, chosen, store, jobs, scheduler, max_memory, progress, from_store)
    with ResultStore(":memory:" if store is None else store, readonly=from_store) as opened:
        return _verify(grid, chosen, opened, jobs, scheduler, max_memory, progress, from_store)


def _verify(grid: SampledGrid, claims: tuple[Claim, ...], store: ResultStore, jobs: int, scheduler: str | None,
            max_memory: int | None, progress: bool | None, from_store: bool) -> Verdicts:
    rings = grid.rings()
    keys = {c.name: sampled_fingerprint(c, grid) for c in claims}

    def plan(todo: list[tuple[Ring, list[Claim]]], run: str) -> RingCheck:
        _check_grid_memory(grid, [r for r, _ in todo], max_memory, jobs if scheduler is None else 1)
        return functools.partial(_sampled_ring, grid=grid, max_memory=max_memory, run=run)

    def cases(c: Claim, ring: Ring) -> tuple[int | None, ...]:  # as check_ring_sampled gives outcomes
        if c.level == "ring":
            return (None,)
        broken: dict[str, str] = {}
        out = tuple(n for n in grid.cars(ring) if _applies(c, ring, n, broken))
        if broken:
            raise ClaimError(next(iter(broken.values())))
        return out

    have = sweep_rings(rings, claims, keys, store, 0, plan, jobs=jobs, scheduler=scheduler, progress=progress,
                       from_store=from_store, cases=cases, exhaustive=False)
    out = []
    for c in claims:
        results = [have[(c.name, r)] for r in rings if (c.name, r) in have]
        out.append(_verdict(c, results, grid, len(rings) - len(results), keys[c.name]))
    return Verdicts(out, grid)


def chunk_budget(limit: int) -> int:
    """The bytes a chunk of cycle states may take under a memory limit: :data:`CHUNK_BYTES`, or a quarter
    of the limit when that is less.

    >>> chunk_budget(2**40) == CHUNK_BYTES, chunk_budget(2**20)
    (True, 262144)
    """
    return min(CHUNK_BYTES, limit // 4)


def estimate_case_memory(ring: Ring, cars: int, samples: int, chunk_bytes: int = CHUNK_BYTES) -> int:
    """Bytes one case needs, roughly: the batched orbits of its samples and one chunk (of at least one
    state) of cycle states.

    >>> estimate_case_memory(Ring.uniform(1000, 100, 4, 2), 500, 32) // 2**20
    260
    """
    chunk = max(1, chunk_bytes // (ring.sites * BYTES_PER_CELL)) * ring.sites * BYTES_PER_CELL
    return ensemble_memory(cars * samples, ring.sites * samples) + chunk


def _check_grid_memory(grid: SampledGrid, rings: list[Ring], max_memory: int | None, workers: int) -> None:
    """Refuse up front when the largest case, in each of ``workers`` processes at once, would not fit."""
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
    """One ring of a sampled sweep, as :func:`recurrence.sweep.run_rings` calls it."""
    return check_ring_sampled(ring, claims, grid, max_memory=max_memory, run=run, fingerprints=fingerprints)
