"""The exhaustive sweep: claims over a grid of rings, with verdicts and smallest witnesses.

:func:`verify` checks claims (:mod:`recurrence.claims`) on every car count of
every ring of a :class:`Grid`, in worker processes or on a Dask cluster, and
returns :class:`Verdicts`.  Each (claim, ring) result is stored under the
claim's fingerprint (:mod:`recurrence.fingerprint`) in a
:class:`~recurrence.store.ResultStore`, so a rerun recomputes only what changed
and a result of other code is never reported.  A claim's verdict is ``held``
(checked on every case it applies to, never failed), ``incomplete`` (held on the
cases checked, but some were skipped), ``failed`` or ``unchecked`` (checked on none).

Examples
--------
>>> v = verify(Grid(max_sites=5, vmax=(2,), t_wait=(1,)), ["lemma2", "prop3"])
>>> v["lemma2"].status, v["lemma2"].total.failed, v["lemma2"].witness.ring.sites
('failed', 1, 5)
>>> v["prop3"].status, v["prop3"].reason
('unchecked', 'no case of the grid meets its hypothesis (t_wait = 0, V_max > 1 and rho_a <= rho < 1/2)')
>>> v.exit_code
1
"""

from __future__ import annotations

import functools
import importlib
import multiprocessing as mp
import os
import signal
import sys
import uuid
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from concurrent.futures import as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field, replace
from fractions import Fraction
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

from recurrence._progress import Progress
from recurrence._resources import check_jobs, memory_limit
from recurrence._workers import end_workers, ring_pool
from recurrence.claims import Claim, resolve_claims
from recurrence.consistency import recurrent_witnesses, witness_problem
from recurrence.costs import announce, check_time, time_limit, verify_estimate
from recurrence.errors import ClaimError, MemoryLimitError, ModelError, ModelTypeError, RecurrenceError
from recurrence.fingerprint import claim_fingerprint
from recurrence.model import Ring
from recurrence.orbits import analyze_orbit, spacetime_diagram
from recurrence.records import Outcome, RingResult, Witness, ring_from_dict, ring_to_dict
from recurrence.sector import Sector
from recurrence.statespace import explore, largest_sector, state_space_size
from recurrence.store import ResultStore
from recurrence.theorem import regime, regimes
from recurrence.validate import check_bool, show

if TYPE_CHECKING:
    from recurrence.sampled import SampledGrid

__all__ = [
    "EXIT_CODES",
    "GROUPS",
    "Grid",
    "Tally",
    "Verdict",
    "Verdicts",
    "check_ring",
    "check_run_arguments",
    "group_of",
    "verify",
    "witness_diagram",
]

GROUPS = ("L=1", "L<=Vmax", "L>Vmax")

VerdictStatus = Literal["held", "failed", "unchecked", "refuted", "no counterexample", "incomplete"]
"""``held``/``failed``/``unchecked`` for an exhaustive sweep; a sampled one (:mod:`recurrence.sampled`)
says ``refuted``, ``no counterexample`` or ``unchecked``, never ``held``.  Either says ``incomplete`` when
no case failed but some were not examined (sectors skipped, sampled orbits that did not close): a verdict
with cases left out is never a clean one."""

EXIT_CODES = {0: "every claim was checked on every case and held (sampled: has no counterexample)",
              1: "a claim failed (sampled: was refuted) or could not be checked at all (unchecked)",
              2: "bad input",
              3: "no claim failed, but some cases were left out (incomplete: skipped or not closed)"}
"""The exit codes of a sweep (:attr:`Verdicts.exit_code`, and of ``recurrence verify``)."""

MAX_STATES = 1_000_000_000
"""Default cap on a sector's states: above every sector of the default grid (the largest, N = 12 with every
site a booth and t_wait = 3, has 6.9·10^7 states, explored on its 5.8·10^6 rotation classes)."""

MAX_CASES = 1_000_000
"""The most (ring, car count) cases a grid may have: beyond it, listing the cases alone takes minutes."""


def group_of(ring: Ring) -> str:
    """The spacing group of a uniform ring: ``L = 1``, ``2 <= L <= V_max`` or ``L > V_max``.

    >>> group_of(Ring.uniform(12, 3, vmax=4, t_wait=1)), group_of(Ring.uniform(12, 2, vmax=4, t_wait=1))
    ('L<=Vmax', 'L>Vmax')
    """
    spacing = ring.sites // max(len(ring.booths), 1)
    return "L=1" if spacing == 1 else ("L<=Vmax" if spacing <= ring.vmax else "L>Vmax")


@dataclass(frozen=True)
class Grid:
    """The rings of a sweep: uniform rings with ``min_sites <= N <= max_sites`` and every booth
    count dividing ``N``, for each ``V_max`` and ``t_wait`` given, every car count ``1 … N``.

    Sectors ``S(N, n)`` with more than ``max_states`` states are skipped and counted as such.

    >>> len(Grid(max_sites=4, vmax=(2,), t_wait=(0, 1)).rings())
    16
    """

    max_sites: int = 12
    min_sites: int = 1
    vmax: tuple[int, ...] = (1, 2, 3, 4)
    t_wait: tuple[int, ...] = (0, 1, 2, 3)
    max_states: int = MAX_STATES
    rule: str = "tollbooth"

    def __post_init__(self) -> None:
        for what in ("max_sites", "min_sites", "max_states"):
            value = getattr(self, what)
            if isinstance(value, bool) or not isinstance(value, int):
                raise ModelError(f"the grid's {what} must be an integer, got {value!r}")
        if self.min_sites < 1 or self.max_sites < self.min_sites:
            raise ModelError(f"the grid needs 1 <= min sites <= max sites, got {self.min_sites}..{self.max_sites}")
        for what in ("vmax", "t_wait"):  # one value or several; each case once, in order
            value = getattr(self, what)
            values = (value,) if isinstance(value, int) else tuple(value)
            if not all(isinstance(v, int) and not isinstance(v, bool) for v in values):
                raise ModelError(f"every {what} of the grid must be an integer, got {list(values)}")
            if not values:
                raise ModelError(f"the grid needs at least one {'V_max' if what == 'vmax' else what}, got none")
            object.__setattr__(self, what, tuple(sorted(set(values))))
        if not self.vmax or min(self.vmax) < 1:
            raise ModelError(f"every V_max of the grid must be at least 1, got {list(self.vmax)}")
        if not self.t_wait or min(self.t_wait) < 0:
            raise ModelError(f"every t_wait of the grid must be at least 0, got {list(self.t_wait)}")
        if self.max_states < 1:
            raise ModelError(f"max states must be at least 1, got {self.max_states}")
        Ring(1, (), 1, 0, self.rule)  # the rule's name is checked where every ring's is
        if self.case_count() > MAX_CASES:
            raise ModelError(f"the grid has more than {MAX_CASES:,} (ring, car count) cases; narrow --max-sites, "
                             "--vmax or --t-wait")

    def case_count(self) -> int:
        """The number of (ring, car count) cases, counted without listing them (the count stops as soon
        as it passes :data:`MAX_CASES`).

        >>> Grid().case_count()
        4224
        """
        per_ring, total = len(self.vmax) * len(self.t_wait), 0
        if self.min_sites > MAX_CASES:  # a ring of N sites alone has N cases
            return self.min_sites * per_ring
        for n in range(self.min_sites, self.max_sites + 1):
            total += per_ring * n * sum(1 for k in range(1, n + 1) if n % k == 0)
            if total > MAX_CASES:
                break
        return total

    def rings(self) -> list[Ring]:
        """The grid's rings, smallest first."""
        return [
            Ring.uniform(n, k, v, t, self.rule)
            for n in range(self.min_sites, self.max_sites + 1)
            for k in range(1, n + 1) if n % k == 0
            for v in self.vmax
            for t in self.t_wait
        ]

    def regime_counts(self) -> dict[str, int]:
        """How many (ring, car count) cases of the grid fall in each piece of Theorem 1.

        >>> Grid(max_sites=2, vmax=(1,), t_wait=(0,)).regime_counts()
        {'a1': 2, 'a2': 0, 'a3': 0, 'a4': 3}
        """
        counts: dict[str, int] = {}
        for ring in self.rings():
            for r in regimes(ring.vmax, ring.t_wait, ring.booth_density):
                counts.setdefault(r.name, 0)
            for cars in range(1, ring.sites + 1):
                name = regime(Fraction(cars, ring.sites), ring.vmax, ring.t_wait, ring.booth_density).name
                counts[name] += 1
        return dict(sorted(counts.items()))

    def as_json(self) -> dict[str, Any]:
        return {"sites": [self.min_sites, self.max_sites], "booths": "every divisor of N",
                "vmax": list(self.vmax), "t_wait": list(self.t_wait), "cars": "1..N",
                **({} if self.rule == "tollbooth" else {"rule": self.rule}),
                "max_states": self.max_states, "regime_cases": self.regime_counts()}


# --- one ring ----------------------------------------------------------------------------------


class _ClaimRunError(ClaimError):
    """A claim's code raised (or returned something other than a witness) on a ring; carries the
    results of the ring's other claims so that they can still be stored."""

    def __init__(self, claim: str, message: str, results: list[RingResult]) -> None:
        super().__init__(message)
        self.claim, self.results = claim, results


def check_ring(
    ring: Ring,
    claims: Iterable[Claim | str] | None = None,
    *,
    max_states: int = MAX_STATES,
    max_memory: int | None = None,
    run: str = "",
    fingerprints: Mapping[str, str] | None = None,
    symmetry: bool = True,
) -> list[RingResult]:
    """Claims on every car count of ``ring``: one :class:`~recurrence.records.RingResult` per claim.

    A sector is explored once for all the claims that apply to it; one above
    ``max_states`` states is ``"skipped"``.  ``fingerprints`` (claim name to
    fingerprint) saves recomputing them ring after ring in a sweep.  With
    ``symmetry`` (the default) a ring mapped to itself by a rotation is explored
    on rotation classes (:mod:`recurrence.quotient`): the same outcomes and witnesses.

    Raises
    ------
    ClaimError
        If a claim's ``applies`` or ``check`` raised or returned something
        other than a witness or ``None``; the message names the claim, its
        source and the case.

    Examples
    --------
    >>> [(r.claim, [o.status for o in r.outcomes]) for r in check_ring(Ring.uniform(4, 2, 2, 0), ["lemma3"])]
    [('lemma3', ['ok', 'ok', 'ok', 'ok'])]
    """
    todo = list(_claims(claims))
    outcomes: dict[str, list[Outcome]] = {c.name: [] for c in todo}
    broken: dict[str, str] = {}  # claim name -> what went wrong; such a claim is dropped from the ring
    for c in todo:
        if c.level == "ring" and _applies(c, ring, 0, broken):
            _run(c, ring, None, lambda c=c: c.check(ring), outcomes, broken)
    for cars in range(1, ring.sites + 1):
        here = [c for c in todo if c.level == "sector" and _applies(c, ring, cars, broken)]
        if not here:
            continue
        if state_space_size(ring, cars) > max_states:
            for c in here:
                outcomes[c.name].append(Outcome(cars, "skipped"))
            continue
        sector = Sector.from_exploration(explore(ring, cars, max_memory=max_memory, symmetry=symmetry))
        for c in here:
            _run(c, ring, cars, lambda c=c, sector=sector: c.check(sector), outcomes, broken)
    keys = fingerprints or {c.name: claim_fingerprint(c) for c in todo}
    results = [RingResult(c.name, keys[c.name], ring, max_states, tuple(outcomes[c.name]), run)
               for c in todo if c.name not in broken]
    if broken:
        name, message = next(iter(broken.items()))
        raise _ClaimRunError(name, message, results)
    return results


def _claims(claims: Iterable[Claim | str] | None) -> tuple[Claim, ...]:
    """Claim objects from claims or built-in names; ``None`` is every built-in claim."""
    if claims is None:
        return resolve_claims()
    if not isinstance(claims, str | Claim | Iterable):
        raise ModelTypeError(f"claims must be Claim objects or claim names, got {show(claims)}")
    claims = [claims] if isinstance(claims, (str, Claim)) else list(claims)
    wrong = [c for c in claims if not isinstance(c, (str, Claim))]
    if wrong:
        raise ModelTypeError(f"claims must be Claim objects or claim names, got {show(wrong[0])}")
    out = tuple(c if isinstance(c, Claim) else resolve_claims([c])[0] for c in claims)
    if not out:
        raise ClaimError("no claim to check (claims=None checks every built-in claim)")
    return out


def claims_of_run(claims: Iterable[Claim | str] | None) -> tuple[Claim, ...]:
    """The claims of a sweep (default: every built-in one), each name once."""
    chosen = _claims(claims)
    names = [c.name for c in chosen]
    twice = next((n for n in names if names.count(n) > 1), None)
    if twice is not None:
        sources = " and ".join(sorted({c.source for c in chosen if c.name == twice}))
        raise ClaimError(f"two claims of the run are named {twice} (from {sources})")
    return chosen


def _where(c: Claim, ring: Ring, cars: int | None) -> str:
    case = f"N = {ring.sites}, booths {list(ring.booths)}, V_max = {ring.vmax}, t_wait = {ring.t_wait}"
    return f"claim {c.name} ({c.source}) on {case}" + ("" if cars is None else f", n = {cars}")


def _applies(c: Claim, ring: Ring, cars: int, broken: dict[str, str]) -> bool:
    if c.name in broken or ring.rule not in c.rules:
        return False
    try:
        return bool(c.applies(ring, cars))
    except (Exception, SystemExit) as exc:  # a user's predicate may raise anything, exit included
        broken[c.name] = f"{_where(c, ring, cars)}: applies raised {type(exc).__name__}: {exc}"
        return False


def _run(c: Claim, ring: Ring, cars: int | None, check: Any, outcomes: dict[str, list[Outcome]],
         broken: dict[str, str]) -> None:
    try:
        w = check()
    except (Exception, SystemExit) as exc:  # a user's check may raise anything, exit included
        broken[c.name] = f"{_where(c, ring, cars)}: check raised {type(exc).__name__}: {exc}"
        return
    problem = _returned_problem(c, w, ring, cars)
    if problem is not None:
        broken[c.name] = f"{_where(c, ring, cars)}: check returned {problem}"
        return
    outcomes[c.name].append(Outcome(cars, "ok") if w is None else Outcome(cars, "failed", w))


def _returned_problem(c: Claim, w: object, ring: Ring, cars: int | None) -> str | None:
    """What is wrong with what a check returned for a case (words after "check returned"), or ``None``:
    a witness must be one the store would read back (:func:`recurrence.consistency.witness_problem`)."""
    if w is None:
        return None
    if not isinstance(w, Witness):
        return f"{type(w).__name__}, not a Witness or None"
    problem = witness_problem(w, ring, cars, recurrent=bool(recurrent_witnesses([c])))
    return None if problem is None else f"a witness that {problem}"


def witness_diagram(witness: Witness) -> str | None:
    """The space-time diagram of a witness's orbit (from its ``start``), or ``None`` without a state."""
    if witness.start is None:
        return None
    return spacetime_diagram(analyze_orbit(witness.ring, witness.start))


# --- verdicts ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Tally:
    """Cases checked, failed and skipped; the smallest witness; the largest ring that failed; for a
    sampled sweep, the attractors and states examined."""

    checked: int = 0
    failed: int = 0
    skipped: int = 0
    witness: Witness | None = None
    largest_failing_sites: int | None = None
    attractors: int = 0
    states: int = 0
    unclosed: int = 0

    def add(self, o: Outcome) -> Tally:
        seen = replace(self, attractors=self.attractors + (o.attractors or 0), states=self.states + (o.states or 0),
                       unclosed=self.unclosed + (o.unclosed or 0))
        if o.status == "skipped":
            return replace(seen, skipped=self.skipped + 1)
        if o.status == "ok":
            return replace(seen, checked=self.checked + 1)
        w = o.witness
        assert w is not None
        best = w if self.witness is None or w.size < self.witness.size else self.witness
        largest = max(self.largest_failing_sites or 0, w.ring.sites)
        return replace(seen, checked=self.checked + 1, failed=self.failed + 1, witness=best,
                       largest_failing_sites=largest)

    def to_json(self, *, sampled: bool = False) -> dict[str, Any]:
        out = {"checked": self.checked, "failed": self.failed, "skipped": self.skipped,
               "witness": None if self.witness is None else _witness_json(self.witness),
               "largest_failing_sites": self.largest_failing_sites}
        return {**out, "attractors": self.attractors, "states": self.states, "unclosed": self.unclosed} \
            if sampled else out


DIAGRAM_SITES = 40
"""Rings up to this many sites get a witness's space-time diagram in the table and the JSON."""


def _witness_json(w: Witness) -> dict[str, Any]:
    diagram = witness_diagram(w) if w.ring.sites <= DIAGRAM_SITES else None
    return {**w.to_dict(), "diagram": None if diagram is None else diagram.splitlines()}


@dataclass(frozen=True)
class Verdict:
    """One claim's result over a grid, overall and per spacing group.

    Attributes
    ----------
    claim : Claim
    status : {"held", "failed", "incomplete", "unchecked"}
        ``held`` only when checked on every case it applies to (at least one),
        never failed, and no ring of the grid is missing; ``incomplete`` when it
        held on the cases checked but others were skipped (sampled:
        ``refuted``, ``no counterexample``, ``incomplete`` or ``unchecked``).
    reason : str or None
        Why the claim is ``unchecked`` or ``incomplete`` (what was left out), or what is missing.
    total : Tally
    groups : mapping of str to Tally
        Per spacing group (:data:`GROUPS`).
    missing : int
        Rings of the grid whose result was not available (``from_store``).
    mode : {"exhaustive", "sampled"}
    unclosed : tuple of (Ring, int, int)
        A sampled sweep's cases with orbits that did not close: ``(ring, cars, how many)``.
    """

    claim: Claim
    status: VerdictStatus
    reason: str | None
    total: Tally
    groups: Mapping[str, Tally] = field(default_factory=dict)
    missing: int = 0
    fingerprint: str = ""
    mode: Literal["exhaustive", "sampled"] = "exhaustive"
    unclosed: tuple[tuple[Ring, int, int], ...] = ()

    @property
    def name(self) -> str:
        return self.claim.name

    @property
    def attractors(self) -> int:
        """Distinct attractors examined over the grid (a sampled sweep)."""
        return self.total.attractors

    @property
    def states(self) -> int:
        """States examined over the grid (a sampled sweep)."""
        return self.total.states

    @property
    def witness(self) -> Witness | None:
        """The smallest witness (fewest sites, then cars), or ``None``."""
        return self.total.witness

    def to_json(self) -> dict[str, Any]:
        sampled = self.mode == "sampled"
        out = {"status": self.status, "reason": self.reason, **self.total.to_json(sampled=sampled),
               "missing_rings": self.missing,
               "groups": {g: self.groups.get(g, Tally()).to_json(sampled=sampled) for g in GROUPS},
               "source": self.claim.source, "fingerprint": self.fingerprint}
        if sampled:
            out["unclosed_cases"] = [{"ring": ring_to_dict(r), "cars": n, "unclosed": k} for r, n, k in self.unclosed]
        return out


def tally(results: Iterable[RingResult]) -> tuple[Tally, dict[str, Tally]]:
    """Every outcome of the results, overall and per spacing group (:func:`group_of`)."""
    total, groups = Tally(), dict[str, Tally]()
    for r in results:
        g = group_of(r.ring)
        for o in r.outcomes:
            total, groups[g] = total.add(o), groups.get(g, Tally()).add(o)
    return total, groups


def _verdict(c: Claim, results: Sequence[RingResult], grid: Grid, missing: int, fingerprint: str) -> Verdict:
    total, groups = tally(results)
    status: VerdictStatus
    reason = None
    if total.failed:
        status = "failed"
    elif missing:
        status, reason = "unchecked", f"{missing} of the grid's {len(grid.rings())} rings are not in the store"
    elif total.checked == 0 and getattr(grid, "rule", "tollbooth") not in c.rules:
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


class Verdicts(Mapping[str, Verdict]):
    """The verdicts of a sweep, by claim name, with the grid; renders as a table, JSON or Markdown.

    ``grid`` is a :class:`Grid`, or a :class:`~recurrence.sampled.SampledGrid` for a sampled sweep
    (``mode`` is then ``"sampled"``).
    """

    def __init__(self, verdicts: Iterable[Verdict], grid: Grid | SampledGrid) -> None:
        self._by_name = {v.name: v for v in verdicts}
        self.grid = grid
        self.mode: Literal["exhaustive", "sampled"] = "exhaustive" if isinstance(grid, Grid) else "sampled"

    def __getitem__(self, name: str) -> Verdict:
        return self._by_name[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._by_name)

    def __len__(self) -> int:
        return len(self._by_name)

    def __repr__(self) -> str:
        return "Verdicts(" + ", ".join(f"{k}={v.status}" for k, v in self.items()) + ")"

    @property
    def exit_code(self) -> int:
        """``0`` when every claim was checked on every case and held (sampled: has no counterexample);
        ``1`` when one failed, was refuted or is unchecked (or there is no claim); else ``3``: some are
        ``incomplete`` (:data:`EXIT_CODES`).

        >>> Verdicts([], Grid(max_sites=1)).exit_code
        1
        """
        statuses = {v.status for v in self.values()}
        if not statuses or statuses & {"failed", "refuted", "unchecked"}:
            return 1
        return 3 if "incomplete" in statuses else 0

    def to_dict(self) -> dict[str, Any]:
        """``{"claims": {name: {"status", "checked", "failed", "skipped", "witness", "groups", …}}, "grid"}``,
        and ``"mode": "sampled"`` with per claim ``"attractors"`` and ``"states"`` for a sampled sweep."""
        out = {"claims": {k: v.to_json() for k, v in self.items()}, "grid": self.grid.as_json()}
        return out if self.mode == "exhaustive" else {"mode": self.mode, **out}

    def to_json(self) -> str:
        """:meth:`to_dict` as indented JSON text."""
        import json

        return json.dumps(self.to_dict(), indent=2)

    def table(self, *, diagrams: bool = True, witness_dir: str | os.PathLike[str] | None = None) -> str:
        """The terminal table (:func:`recurrence.report.verdicts_table`)."""
        from recurrence.report import verdicts_table

        return verdicts_table(self, diagrams=diagrams, witness_dir=witness_dir)

    def to_markdown(self) -> str:
        """The Markdown report (:func:`recurrence.report.verdicts_markdown`)."""
        from recurrence.report import verdicts_markdown

        return verdicts_markdown(self)


# --- the sweep ---------------------------------------------------------------------------------


def verify(
    grid: Grid | None = None,
    claims: Iterable[Claim | str] | None = None,
    *,
    store: ResultStore | str | os.PathLike[str] | None = None,
    jobs: int = 1,
    scheduler: str | None = None,
    max_memory: int | None = None,
    progress: bool | None = False,
    from_store: bool = False,
    symmetry: bool = True,
    max_time: int | None = None,
) -> Verdicts:
    """Check claims over every ring of a grid; return their :class:`Verdicts`.

    Parameters
    ----------
    grid : Grid, optional
        Default: ``Grid()`` (``N <= 12``, ``V_max`` 1–4, ``t_wait`` 0–3).
    claims : iterable of Claim or str, optional
        Claim objects or built-in names; default every built-in claim.  Only
        these are computed.
    store : ResultStore or path, optional
        Where results are kept, keyed by each claim's fingerprint; a rerun
        computes only what is not there.  Default: nothing is kept.
    jobs : int
        Worker processes (forked) for the rings.
    scheduler : str, optional
        Address of a ``dask.distributed`` scheduler to run the rings on.
    max_memory : int, optional
        Refuse, before computing anything, a grid whose largest sector's
        estimate exceeds this many bytes (default 80% of the memory available).
    from_store : bool
        Report only what ``store`` holds; compute nothing.
    symmetry : bool
        Explore rings with a rotation symmetry on rotation classes (default; the verdicts and
        witnesses are those of the whole space); ``False`` explores every state.
    max_time : int, optional
        Refuse, before computing anything, a sweep whose time estimate
        (:func:`recurrence.costs.verify_estimate` of the cases still to compute) exceeds this many
        seconds (default :data:`recurrence.costs.DEFAULT_MAX_TIME`).

    Raises
    ------
    MemoryLimitError
        If a sector of the grid would not fit (nothing is computed).
    recurrence.errors.TimeLimitError
        If the sweep is estimated to take longer than ``max_time`` (nothing is computed).
    ClaimError
        If a claim's code raised; the other results are kept in the store.
    """
    grid = Grid() if grid is None else grid
    if not isinstance(grid, Grid):
        raise ModelTypeError(f"grid must be a Grid (recurrence.sampled.verify_sampled takes a SampledGrid), "
                             f"got {show(grid)}")
    check_run_arguments(store=store, jobs=jobs, max_memory=max_memory, from_store=from_store, progress=progress,
                        scheduler=scheduler)
    check_bool("symmetry", symmetry)
    time_limit(max_time)
    chosen = claims_of_run(claims)
    run = functools.partial(_verify, grid, chosen, jobs=jobs, scheduler=scheduler, max_memory=max_memory,
                            progress=progress, from_store=from_store, symmetry=symmetry, max_time=max_time)
    if isinstance(store, ResultStore):
        return run(store)
    with ResultStore(":memory:" if store is None else store, readonly=from_store) as opened:
        return run(opened)


def check_run_arguments(*, store: object, jobs: object, max_memory: object, from_store: object,
                        progress: object = None, scheduler: object = None) -> None:
    """Refuse, naming the argument, what :func:`verify` and ``verify_sampled`` take: a store that is not a
    :class:`~recurrence.store.ResultStore`, a file name or ``None``; ``jobs`` out of
    :func:`~recurrence._resources.check_jobs`; a ``max_memory`` that is not a positive int; a
    ``from_store`` that is not a bool, a ``progress`` neither a bool nor ``None``, a ``scheduler``
    neither a str nor ``None``.

    >>> check_run_arguments(store=5, jobs=1, max_memory=None, from_store=False)
    Traceback (most recent call last):
    ...
    recurrence.errors.ModelTypeError: store must be a ResultStore, a file name or None, got 5
    """
    if store is not None and not isinstance(store, ResultStore | str | os.PathLike):
        raise ModelTypeError(f"store must be a ResultStore, a file name or None, got {show(store)}")
    check_jobs(jobs)
    if max_memory is not None:
        memory_limit(max_memory)  # type: ignore[arg-type]  # checks it
    check_bool("from_store", from_store)
    if progress is not None:
        check_bool("progress", progress)
    if scheduler is not None and not isinstance(scheduler, str):
        raise ModelTypeError(f"scheduler must be the address of a Dask scheduler (a str), got {show(scheduler)}")


def _verify(grid: Grid, claims: tuple[Claim, ...], store: ResultStore, *, jobs: int, scheduler: str | None,
            max_memory: int | None, progress: bool | None, from_store: bool, symmetry: bool,
            max_time: int | None) -> Verdicts:
    rings = grid.rings()
    keys = {c.name: claim_fingerprint(c) for c in claims}

    def plan(todo: list[tuple[Ring, list[Claim]]], run: str) -> RingCheck:
        cases = [(r, n) for r, _ in todo for n in range(1, r.sites + 1)
                 if state_space_size(r, n) <= grid.max_states]
        estimate = check_time(verify_estimate(cases, jobs if scheduler is None else 1, symmetry), max_time)
        _check_grid_memory(todo, grid.max_states, max_memory, symmetry)  # the time first: it is quicker
        announce(estimate, progress)
        return functools.partial(_exhaustive, max_states=grid.max_states, max_memory=max_memory, run=run,
                                 symmetry=symmetry)

    have = sweep_rings(rings, claims, keys, store, grid.max_states, plan, jobs=jobs, scheduler=scheduler,
                       progress=progress, from_store=from_store, cases=exhaustive_cases)
    out = []
    for c in claims:
        results = [have[(c.name, r)] for r in rings if (c.name, r) in have]
        out.append(_verdict(c, results, grid, len(rings) - len(results), keys[c.name]))
    return Verdicts(out, grid)


def sweep_rings(rings: list[Ring], claims: Sequence[Claim], keys: dict[str, str], store: ResultStore,
                key: int, plan: Callable[[list[tuple[Ring, list[Claim]]], str], RingCheck], *, jobs: int,
                scheduler: str | None, progress: bool | None, from_store: bool,
                cases: Callable[[Claim, Ring], tuple[int | None, ...]] | None = None, exhaustive: bool = True,
                ) -> dict[tuple[str, Ring], RingResult]:
    """Every (claim, ring) result of a sweep: those in the store under ``keys`` and ``key``, and (unless
    ``from_store``) the others computed and stored.  ``plan(todo, run)`` refuses up front what would not
    fit, then gives the check of one ring.  ``cases(claim, ring)`` gives the car counts a result must
    have outcomes for, in order (``None`` for a claim about the ring): a stored result with others (one
    whose failed case was taken out, say) refuses the store.  With ``exhaustive`` (the results are of whole
    sectors, not of sampled attractors) the smallest stored failures are derived again first."""
    have = store.load(keys, rings, key, recurrent=recurrent_witnesses(claims))
    if cases is not None:
        _check_cases(have, claims, cases, store)
    if exhaustive:
        _recheck_failures(have, claims, store)
    if from_store:
        return have
    todo = [(r, [c for c in claims if (c.name, r) not in have]) for r in rings]
    todo = [(r, cs) for r, cs in todo if cs]
    check = plan(todo, uuid.uuid4().hex)
    with Progress(len(rings), "rings", progress) as bar:
        bar.advance(len(rings) - len(todo))
        for results in run_rings(todo, keys, check, store, jobs=jobs, scheduler=scheduler):
            store.put_many(results)
            have.update({(r.claim, r.ring): r for r in results})
            bar.advance(1)
    return have


RECHECKED = 3
"""How many stored failures of each claim, the smallest, are derived again when they are read."""

RECHECK_STATES = 200_000
"""The largest sector a stored failure is derived again on."""


def _recheck_failures(have: Mapping[tuple[str, Ring], RingResult], claims: Sequence[Claim],
                      store: ResultStore) -> None:
    """Refuse a store whose smallest failures of a claim (the headline witnesses, at most :data:`RECHECKED`
    per claim, on sectors of at most :data:`RECHECK_STATES` states) the claim's own check does not find again,
    with the same witness: a failure read from a store is shown only if the code there now derives it."""
    for c in claims:
        if c.level != "sector":
            continue
        failed = sorted(((r.ring.sites, o.cars, i, j) for i, ((name, _), r) in enumerate(have.items())
                         if name == c.name for j, o in enumerate(r.outcomes)
                         if o.status == "failed" and o.cars is not None), key=lambda f: f[:2])
        results = list(have.values())
        for _, cars, i, j in failed[:RECHECKED]:
            ring, stored = results[i].ring, results[i].outcomes[j].witness
            try:
                small = state_space_size(ring, cars) <= RECHECK_STATES
            except RecurrenceError:  # too large to count
                small = False
            if small and not _derived_again(c, ring, cars, stored):
                raise store.damaged(c.name, ring, f"it says n = {cars} fails with a witness the claim's check "
                                                  "does not find there")


def _derived_again(c: Claim, ring: Ring, cars: int, stored: Witness | None) -> bool:
    """Whether the claim's check, on the sector explored on rotation classes or on every state (the two
    ways a sweep may have run), fails with the stored witness's states."""
    for symmetry in (True, False):
        found = c.check(Sector.from_exploration(explore(ring, cars, symmetry=symmetry)))
        if found is not None and (stored is None or (found.state, found.start) == (stored.state, stored.start)):
            return True
    return False


def _check_cases(have: Mapping[tuple[str, Ring], RingResult], claims: Sequence[Claim],
                 cases: Callable[[Claim, Ring], tuple[int | None, ...]], store: ResultStore) -> None:
    """Refuse a store whose result of a claim on a ring has outcomes for other car counts than it is checked on."""
    by_name = {c.name: c for c in claims}
    for (name, ring), result in have.items():
        want, got = cases(by_name[name], ring), tuple(o.cars for o in result.outcomes)
        if got != want:
            raise store.damaged(name, ring, f"it has outcomes for n = {_counts(got)}, the claim is checked on "
                                            f"n = {_counts(want)}")


def _counts(cars: tuple[int | None, ...]) -> str:
    shown = ", ".join("the ring" if n is None else str(n) for n in cars[:12])
    return f"[{shown}{', ...' if len(cars) > 12 else ''}]"


def exhaustive_cases(c: Claim, ring: Ring) -> tuple[int | None, ...]:
    """The car counts :func:`check_ring` gives ``c`` outcomes for on ``ring`` (``None``: the ring itself).

    >>> exhaustive_cases(resolve_claims(["lemma3"])[0], Ring.uniform(4, 2, 2, 0))
    (1, 2, 3, 4)
    """
    broken: dict[str, str] = {}
    if c.level == "ring":
        out: tuple[int | None, ...] = (None,) if _applies(c, ring, 0, broken) else ()
    else:
        out = tuple(n for n in range(1, ring.sites + 1) if _applies(c, ring, n, broken))
    if broken:
        raise ClaimError(next(iter(broken.values())))
    return out


def _check_grid_memory(todo: list[tuple[Ring, list[Claim]]], max_states: int, max_memory: int | None,
                       symmetry: bool = True) -> None:
    """Refuse up front when the largest sector to be explored would not fit."""
    limit = memory_limit(max_memory)
    cases: list[tuple[Ring, int]] = []
    broken: dict[str, str] = {}
    for ring, claims in todo:
        for cars in range(1, ring.sites + 1):
            if state_space_size(ring, cars) > max_states:
                continue
            if any([c.level == "sector" and _applies(c, ring, cars, broken) for c in claims]):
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


RingCheck = Callable[..., list[RingResult]]
"""What a sweep does on one ring: ``check(ring, claims, fingerprints=...) -> [RingResult]`` (a picklable
module-level function, or a ``functools.partial`` of one); it raises :class:`_ClaimRunError` for a broken claim."""

Task = tuple[RingCheck, dict[str, Any], tuple[str, ...], dict[str, str]]

_REGISTRY: dict[str, Claim] = {}
"""The claims of the sweep in progress, inherited by forked workers (claims need not pickle)."""


_Done = tuple[list[RingResult], tuple[str, str] | None]
"""A ring's results, and the claim that broke on it with what went wrong (or ``None``)."""


def _exhaustive(ring: Ring, claims: list[Claim], *, fingerprints: dict[str, str], max_states: int,
                max_memory: int | None, run: str, symmetry: bool = True) -> list[RingResult]:
    return check_ring(ring, claims, max_states=max_states, max_memory=max_memory, run=run,
                      fingerprints=fingerprints, symmetry=symmetry)


def _guarded(check: RingCheck, spec: dict[str, Any], claims: list[Claim], keys: dict[str, str]) -> _Done:
    try:
        return check(ring_from_dict(spec), claims, fingerprints=keys), None
    except _ClaimRunError as exc:
        return exc.results, (exc.claim, str(exc))


def _ring_task(task: Task) -> _Done:
    check, spec, names, keys = task
    return _guarded(check, spec, [_REGISTRY[n] for n in names], keys)


def _dask_task(check: RingCheck, spec: dict[str, Any], claims: bytes, keys: dict[str, str]) -> _Done:
    cloudpickle: Any = importlib.import_module("cloudpickle")
    return _guarded(check, spec, cloudpickle.loads(claims), keys)


def run_rings(todo: list[tuple[Ring, list[Claim]]], keys: dict[str, str], check: RingCheck, store: ResultStore, *,
              jobs: int = 1, scheduler: str | None = None) -> Iterator[list[RingResult]]:
    """Run ``check`` on each ring with its claims, in this process, ``jobs`` forked processes or on Dask;
    yield each ring's results as it finishes.  A claim that raised stops the sweep: the ring's other
    results are stored, and every result of the broken claim is taken out of the store."""
    if not todo:
        return
    if scheduler is not None:
        stream = _execute_dask(todo, keys, check, scheduler)
    else:
        stream = _execute_local(todo, keys, check, jobs)
    for results, error in stream:
        if error is not None:
            store.put_many(results)
            store.discard(error[0], keys[error[0]])
            raise ClaimError(error[1])
        yield results


def _execute_local(todo: list[tuple[Ring, list[Claim]]], keys: dict[str, str], check: RingCheck,
                   jobs: int) -> Iterator[_Done]:
    _REGISTRY.clear()
    _REGISTRY.update({c.name: c for _, cs in todo for c in cs})
    tasks: list[Task] = [(check, ring_to_dict(r), tuple(c.name for c in cs), {c.name: keys[c.name] for c in cs})
                         for r, cs in todo]
    try:
        if jobs <= 1 or len(tasks) == 1 or "fork" not in mp.get_all_start_methods():
            yield from map(_ring_task, tasks)
        else:
            yield from _in_processes(tasks, jobs)
    finally:
        _REGISTRY.clear()


def _in_processes(tasks: list[Task], jobs: int) -> Iterator[_Done]:
    """The tasks in forked worker processes, as they finish; a worker that dies is one line, not a hang.
    The workers die with this process (:mod:`recurrence._workers`), and are ended at once when the sweep
    stops early (an error, an interrupt)."""
    global _RUNNING
    _RUNNING = mp.get_context("fork").RawArray("q", len(tasks))
    pool = ring_pool(jobs)
    finished = False
    try:
        futures = [pool.submit(_tracked_task, i, t) for i, t in enumerate(tasks)]
        workers = dict(getattr(pool, "_processes", None) or {})
        for future in as_completed(futures):
            try:
                yield future.result()
            except BrokenProcessPool:
                end_workers(pool)
                raise ModelError(_died(tasks, workers)) from None
        finished = True
    finally:
        if finished:
            pool.shutdown(wait=True)
        else:  # an error, an interrupt or a consumer that stopped early: the rings in flight are dropped
            end_workers(pool)
        _RUNNING = None


_RUNNING: Any = None
"""Per task of the pool in progress, the process id of the worker running it (0 when none is), in memory
shared with the forked workers: what a dead worker was doing."""


def _tracked_task(index: int, task: Task) -> _Done:
    _RUNNING[index] = os.getpid()
    done = _ring_task(task)
    _RUNNING[index] = 0
    return done


def _died(tasks: list[Task], workers: Mapping[int, Any]) -> str:
    """The line for a worker that died: the ring it was checking (the workers the pool ended afterwards
    exit by ``SIGTERM``; when that does not tell, every ring that was in flight)."""
    running = [(i, pid) for i, pid in enumerate(_RUNNING) if pid]
    dead = [i for i, pid in running if pid in workers and workers[pid].exitcode != -signal.SIGTERM]
    rings = [ring_from_dict(tasks[i][1]) for i in (dead if len(dead) == 1 else [i for i, _ in running])]
    where = " or ".join(f"N = {r.sites}, booths {list(r.booths)}, V_max = {r.vmax}, t_wait = {r.t_wait}"
                        for r in rings[:3]) + (f" or {len(rings) - 3} more rings" if len(rings) > 3 else "")
    return (f"a worker process died while checking {where or 'a ring'} (killed, out of memory, or a claim that "
            "exits the process); finished rings are stored")


def _execute_dask(todo: list[tuple[Ring, list[Claim]]], keys: dict[str, str], check: RingCheck,
                  scheduler: str) -> Iterator[_Done]:
    try:
        distributed: Any = importlib.import_module("dask.distributed")
        cloudpickle: Any = importlib.import_module("cloudpickle")
    except ImportError:
        raise ModelError("--scheduler needs Dask: pip install 'recurrence[distributed]'") from None
    payloads = {id(cs): _pickled(cloudpickle, cs) for _, cs in todo}  # user claims travel by value
    try:
        client = distributed.Client(scheduler, timeout=10)
    except (OSError, TimeoutError, ValueError) as exc:
        raise ModelError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
    try:
        futures = [client.submit(_dask_task, check, ring_to_dict(r), payloads[id(cs)],
                                 {c.name: keys[c.name] for c in cs}, pure=False) for r, cs in todo]
        for future in distributed.as_completed(futures):
            try:
                done = future.result()
            except Exception as exc:  # a worker that died (KilledWorker) or a scheduler that went away
                raise ModelError(f"the Dask cluster failed a ring: {type(exc).__name__}: {exc}; finished "
                                 "rings are stored") from None
            yield done
    finally:
        client.close()


def _pickled(cloudpickle: Any, claims: list[Claim]) -> bytes:
    """The claims as bytes a worker can load without their files: a user's claims file and the helper
    modules beside it go by value."""
    folders = {Path(c.source).resolve().parent for c in claims if c.source != "built-in"}
    for module in list(sys.modules.values()):
        path = getattr(module, "__file__", None)
        ours = module.__name__ == "recurrence" or module.__name__.startswith("recurrence.")
        if path and not ours and Path(path).resolve().parent in folders:
            cloudpickle.register_pickle_by_value(module)
    for c in claims:
        for fn in (c.applies, c.check):
            own = sys.modules.get(getattr(fn, "__module__", None) or "")
            if c.source != "built-in" and own is not None and not own.__name__.startswith("recurrence."):
                cloudpickle.register_pickle_by_value(own)
    data: bytes = cloudpickle.dumps(claims)
    return data
