"""The sweep: every claim of the paper over a grid of rings, with verdicts and smallest witnesses.

:func:`check_ring` runs every claim of :mod:`recurrence.claims` on one ring,
for every car count, and returns a JSON-ready record; :func:`run_sweep` runs
it over a :class:`Grid` (in worker processes or on a Dask cluster), keeping
each ring's record in a :class:`~recurrence.store.ResultStore` so a rerun
recomputes nothing; :func:`verdicts` folds the records into one
:class:`Verdict` per claim, grouped by the booth spacing ``L = N/K`` against
``V_max``.
"""

from __future__ import annotations

import importlib
import multiprocessing as mp
import uuid
from collections.abc import Iterable, Iterator
from dataclasses import asdict, dataclass, field, replace
from fractions import Fraction
from typing import Any

from recurrence._progress import Progress
from recurrence.claims import CLAIM_NAMES, CLAIMS, Sector, Witness, claim
from recurrence.model import ModelError, Ring, format_state, parse_state
from recurrence.orbits import analyze_orbit, spacetime_diagram
from recurrence.statespace import explore, state_space_size
from recurrence.store import ResultStore
from recurrence.theorem import regime, regimes

__all__ = [
    "ENGINE_VERSION",
    "GROUPS",
    "Grid",
    "Verdict",
    "check_ring",
    "group_of",
    "run_sweep",
    "verdicts",
    "witness_diagram",
]

ENGINE_VERSION = "1"
"""Stored results are keyed by this; bump it whenever a change could alter any result."""

GROUPS = ("L=1", "L<=Vmax", "L>Vmax")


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
    max_states: int = 250_000

    def __post_init__(self) -> None:
        if self.min_sites < 1 or self.max_sites < self.min_sites:
            raise ModelError(f"the grid needs 1 <= min sites <= max sites, got {self.min_sites}..{self.max_sites}")
        if not self.vmax or min(self.vmax) < 1:
            raise ModelError(f"every V_max of the grid must be at least 1, got {list(self.vmax)}")
        if not self.t_wait or min(self.t_wait) < 0:
            raise ModelError(f"every t_wait of the grid must be at least 0, got {list(self.t_wait)}")
        if self.max_states < 1:
            raise ModelError(f"max states must be at least 1, got {self.max_states}")

    def rings(self) -> list[Ring]:
        """The grid's rings, smallest first."""
        return [
            Ring.uniform(n, k, v, t)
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
                "max_states": self.max_states, "regime_cases": self.regime_counts()}


# --- one ring ----------------------------------------------------------------------------------


def check_ring(ring: Ring, max_states: int, max_memory: int | None = None) -> dict[str, Any]:
    """Every claim on every car count of ``ring``: a JSON-ready record.

    ``record["results"]`` lists ``[claim, cars, status, witness]`` with status
    ``"held"``, ``"failed"`` or ``"skipped"`` (sector above ``max_states``) and
    the witness as a dict (``None`` unless failed).

    >>> rec = check_ring(Ring.uniform(4, 2, vmax=2, t_wait=0), 10_000)
    >>> sorted({r[2] for r in rec["results"]})
    ['held']
    """
    results: list[list[Any]] = []
    for c in CLAIMS.values():
        if c.level == "ring" and c.applies(ring, 0):
            results.append([c.name, None, *_outcome(c.check(ring))])
    for cars in range(1, ring.sites + 1):
        todo = [c for c in CLAIMS.values() if c.level == "sector" and c.applies(ring, cars)]
        if not todo:
            continue
        if state_space_size(ring, cars) > max_states:
            results.extend([c.name, cars, "skipped", None] for c in todo)
            continue
        sector = Sector.from_exploration(explore(ring, cars, max_memory=max_memory))
        results.extend([c.name, cars, *_outcome(c.check(sector))] for c in todo)
    return {"ring": _ring_json(ring), "results": results}


def _outcome(w: Witness | None) -> tuple[str, dict[str, Any] | None]:
    return ("held", None) if w is None else ("failed", _witness_json(w))


def _ring_json(ring: Ring) -> dict[str, Any]:
    return {"sites": ring.sites, "booth_sites": list(ring.booths), "vmax": ring.vmax, "t_wait": ring.t_wait}


def _ring_from_json(spec: dict[str, Any]) -> Ring:
    """The inverse of :func:`_ring_json` (also reads a witness, which carries the same keys)."""
    return Ring(spec["sites"], tuple(spec["booth_sites"]), spec["vmax"], spec["t_wait"])


def _witness_json(w: Witness) -> dict[str, Any]:
    return {
        **_ring_json(w.ring),
        "cars": w.cars,
        "state": None if w.state is None else format_state(w.ring, w.state),
        "start": None if w.start is None else format_state(w.ring, w.start),
        "note": w.note,
    }


def witness_diagram(witness: dict[str, Any]) -> str | None:
    """The space-time diagram of a witness's orbit (from its ``start``), or ``None`` without a state."""
    if witness.get("start") is None:
        return None
    ring = _ring_from_json(witness)
    return spacetime_diagram(analyze_orbit(ring, parse_state(ring, witness["start"])))


# --- the sweep ---------------------------------------------------------------------------------


Task = tuple[dict[str, Any], int, int | None]


def _ring_task(args: Task) -> dict[str, Any]:
    spec, max_states, max_memory = args
    return check_ring(_ring_from_json(spec), max_states, max_memory)


def run_sweep(
    grid: Grid,
    store: ResultStore,
    *,
    jobs: int = 1,
    scheduler: str | None = None,
    progress: bool | None = False,
    max_memory: int | None = None,
) -> list[dict[str, Any]]:
    """Check every ring of the grid not already in ``store``; return every ring's record.

    Rings run in ``jobs`` worker processes, or on the Dask scheduler at
    ``scheduler``; each finished ring is committed to the store at once, so an
    interrupted sweep loses at most the rings in flight.  A sector whose memory
    estimate exceeds ``max_memory`` (default: 80% of the memory available) stops
    the sweep with :class:`~recurrence.statespace.MemoryLimitError`.
    """
    rings = grid.rings()
    run = uuid.uuid4().hex
    todo = [r for r in rings if store.get(r, grid.max_states) is None]
    tasks: list[Task] = [(_ring_json(r), grid.max_states, max_memory) for r in todo]
    with Progress(len(rings), "rings", progress) as bar:
        bar.advance(len(rings) - len(todo))
        for record in _execute(tasks, jobs, scheduler):
            store.put(_ring_from_json(record["ring"]), grid.max_states, {**record, "run": run})
            bar.advance(1)
    return [_stored(store, r, grid.max_states) for r in rings]


def _stored(store: ResultStore, ring: Ring, max_states: int) -> dict[str, Any]:
    record = store.get(ring, max_states)
    if record is None:  # pragma: no cover - every ring was just stored
        raise ModelError(f"ring {ring} is missing from the store")
    return record


def _execute(tasks: list[Task], jobs: int, scheduler: str | None) -> Iterator[dict[str, Any]]:
    if not tasks:
        return
    if scheduler is not None:
        yield from _execute_dask(tasks, scheduler)
    elif jobs <= 1:
        yield from map(_ring_task, tasks)
    else:
        method = "fork" if "fork" in mp.get_all_start_methods() else "spawn"  # fork: no __main__ guard needed
        with mp.get_context(method).Pool(jobs) as pool:
            yield from pool.imap_unordered(_ring_task, tasks)


def _execute_dask(tasks: list[Task], scheduler: str) -> Iterator[dict[str, Any]]:
    try:
        distributed: Any = importlib.import_module("dask.distributed")
    except ImportError:
        raise ModelError("--scheduler needs Dask: pip install 'recurrence[distributed]'") from None
    try:
        client = distributed.Client(scheduler, timeout=10)
    except (OSError, TimeoutError, ValueError) as exc:
        raise ModelError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
    try:
        futures = client.map(_ring_task, tasks, pure=False)
        for future in distributed.as_completed(futures):
            yield future.result()
    finally:
        client.close()


# --- verdicts ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Tally:
    """How many (ring, car count) cases a claim was checked on, failed on, skipped; the smallest witness
    and the largest ring it failed on (so a failure confined to tiny rings shows as such)."""

    checked: int = 0
    failed: int = 0
    skipped: int = 0
    witness: dict[str, Any] | None = None
    largest_failing_sites: int | None = None

    def add(self, status: str, witness: dict[str, Any] | None) -> Tally:
        if status == "skipped":
            return replace(self, skipped=self.skipped + 1)
        if status == "held":
            return replace(self, checked=self.checked + 1)
        assert witness is not None
        best = witness if self.witness is None or _size(witness) < _size(self.witness) else self.witness
        largest = max(self.largest_failing_sites or 0, witness["sites"])
        return Tally(self.checked + 1, self.failed + 1, self.skipped, best, largest)


def _size(w: dict[str, Any]) -> tuple[int, int, int, int, int]:
    """Smallest ring first: fewest sites, then fewest cars (then booths, V_max, t_wait)."""
    return (w["sites"], w["cars"] or 0, len(w["booth_sites"]), w["vmax"], w["t_wait"])


@dataclass(frozen=True)
class Verdict:
    """A claim's result over the grid, overall and per spacing group."""

    name: str
    total: Tally
    groups: dict[str, Tally] = field(default_factory=dict)

    @property
    def held(self) -> bool:
        return self.total.failed == 0

    def as_json(self) -> dict[str, Any]:
        out = asdict(self.total)
        out["groups"] = {g: asdict(self.groups.get(g, Tally())) for g in GROUPS}
        return out


def verdicts(records: Iterable[dict[str, Any]], names: Iterable[str] = CLAIM_NAMES) -> dict[str, Verdict]:
    """Fold ring records into one :class:`Verdict` per claim (in the order of ``names``)."""
    wanted = [claim(n).name for n in names]
    total = {n: Tally() for n in wanted}
    groups: dict[str, dict[str, Tally]] = {n: {} for n in wanted}
    for record in records:
        g = group_of(_ring_from_json(record["ring"]))
        for name, _cars, status, witness in record["results"]:
            if name in total:
                total[name] = total[name].add(status, witness)
                groups[name][g] = groups[name].get(g, Tally()).add(status, witness)
    return {n: Verdict(n, total[n], groups[n]) for n in wanted}


