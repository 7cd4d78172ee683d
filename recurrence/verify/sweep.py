"""The sweep: claims over a grid of rings, results read from a store or computed, and their verdicts.

:func:`verify` is the one door: the grid's type picks the strategy — a
:class:`~recurrence.verify.grid.Grid` is checked exhaustively
(:class:`~recurrence.verify.exhaustive.Exhaustive`), a
:class:`~recurrence.verify.sampled_grid.SampledGrid` on sampled attractors
(:class:`~recurrence.verify.sampled.Sampled`; :mod:`recurrence.verify.strategy`) — and both run the same sweep
(:func:`sweep_rings`): each (claim, ring) result is read from a
:class:`~recurrence.store.ResultStore` under the strategy's key, or computed by
an executor (:mod:`recurrence.verify.executors`) and stored, so a rerun
recomputes only what changed and a result of other code is never reported.

A claim's exhaustive verdict is ``held`` (checked on every case it applies to,
never failed), ``incomplete`` (held on the cases checked, but some were
skipped), ``failed`` or ``unchecked`` (checked on none); a sampled one is
``refuted``, ``no counterexample``, ``incomplete`` or ``unchecked``.

Examples
--------
>>> v = verify(Grid(max_sites=5, vmax=(2,), t_wait=(1,)), ["lemma2", "prop3"])
>>> v["lemma2"].status, v["lemma2"].total.failed, v["lemma2"].witness.ring.sites
('failed', 1, 5)
>>> v["prop3"].status, v["prop3"].reason
('unchecked', 'no case of the grid meets its hypothesis (t_wait = 0, V_max > 1 and rho_a <= rho < 1/2)')
>>> v.exit_code
1
>>> grid = SampledGrid(sites=(20,), spacing=(5,), vmax=(2,), t_wait=(1,), samples=8)
>>> v = verify(grid, ["lemma2", "prop4_flux", "theorem1_ensemble"])
>>> v.mode, v["lemma2"].status, v["prop4_flux"].status, v["theorem1_ensemble"].status
('sampled', 'refuted', 'no counterexample', 'unchecked')
"""

from __future__ import annotations

import os
import sys
import uuid
from collections.abc import Iterable, Mapping, Sequence

from recurrence._progress import Progress, sector_note
from recurrence._resources import check_jobs, memory_limit
from recurrence.claims import Claim
from recurrence.consistency import recurrent_witnesses
from recurrence.errors import ModelTypeError, RecurrenceError
from recurrence.exploration import Sector, explore
from recurrence.indexing import state_space_size
from recurrence.model import Ring
from recurrence.records import RingResult, Witness
from recurrence.store import ResultStore
from recurrence.validate import check_bool, show
from recurrence.verify.executors import run_rings
from recurrence.verify.grid import Grid
from recurrence.verify.runner import claims_of_run
from recurrence.verify.sampled_grid import SampledGrid
from recurrence.verify.strategy import Strategy, strategy_of
from recurrence.verify.verdicts import Verdicts

__all__ = ["RECHECKED", "RECHECK_STATES", "check_run_arguments", "kept_note", "sweep_rings", "verify", "verify_sampled"]

RECHECKED = 3
"""How many stored failures of each claim, the smallest, are derived again when they are read."""

RECHECK_STATES = 200_000
"""The largest sector a stored failure is derived again on."""


def verify(
    grid: Grid | SampledGrid | None = None,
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
    """Check claims over every ring of a grid; return their :class:`~recurrence.verify.verdicts.Verdicts`.

    Parameters
    ----------
    grid : Grid or SampledGrid, optional
        Default: ``Grid()`` (``N <= 12``, ``V_max`` 1–4, ``t_wait`` 0–3).  A
        ``SampledGrid`` is checked on the attractors reached from its random states.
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
        Refuse, before computing anything, a grid whose largest sector's (sampled: case's)
        estimate exceeds this many bytes (default 80% of the memory available).
    progress : bool or None
        Draw a progress bar (``None``: when stderr is a terminal).
    from_store : bool
        Report only what ``store`` holds; compute nothing.
    symmetry : bool
        Explore rings with a rotation symmetry on rotation classes (default; the verdicts and
        witnesses are those of the whole space); ``False`` explores every state.  Exhaustive only.
    max_time : int, optional
        Refuse, before computing anything, a sweep whose time estimate
        (:func:`recurrence.costs.verify_estimate` of the cases still to compute) exceeds this many
        seconds (default :data:`recurrence.costs.DEFAULT_MAX_TIME`).  Exhaustive only.

    Raises
    ------
    MemoryLimitError
        If a sector of the grid would not fit (nothing is computed).
    recurrence.errors.TimeLimitError
        If the sweep is estimated to take longer than ``max_time`` (nothing is computed).
    ClaimError
        If a claim's code raised; the other results are kept in the store.

    Examples
    --------
    >>> verify(Grid(max_sites=3, vmax=(1,), t_wait=(0,)), ["prop1"])
    Verdicts(prop1=held)
    """
    check_run_arguments(store=store, jobs=jobs, max_memory=max_memory, from_store=from_store, progress=progress,
                        scheduler=scheduler)
    strategy = strategy_of(Grid() if grid is None else grid, symmetry=symmetry, max_time=max_time,
                           max_memory=max_memory)
    chosen = claims_of_run(claims)
    workers = jobs if scheduler is None else 1
    if isinstance(store, ResultStore):
        return _verdicts(strategy, chosen, store, workers, scheduler, progress, from_store)
    with ResultStore(":memory:" if store is None else store, readonly=from_store) as opened:
        return _verdicts(strategy, chosen, opened, workers, scheduler, progress, from_store)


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
    """:func:`verify` of a :class:`~recurrence.verify.sampled_grid.SampledGrid`, ``SampledGrid()`` by default
    (``N`` 100 and 1000, ``L`` 3, 5, 10, ``V_max`` 1–4, ``t_wait`` 0–3, 32 samples per case, seed 0).

    Kept because the package root has always offered it; ``verify(grid, ...)`` does the same.

    >>> verify_sampled(Grid())
    Traceback (most recent call last):
    ...
    recurrence.errors.ModelTypeError: grid must be a SampledGrid (verify takes a Grid too), got Grid(max_sites=12, ...
    """
    grid = SampledGrid() if grid is None else grid
    if not isinstance(grid, SampledGrid):
        raise ModelTypeError(f"grid must be a SampledGrid (verify takes a Grid too), got {show(grid)}")
    return verify(grid, claims, store=store, jobs=jobs, scheduler=scheduler, max_memory=max_memory,
                  progress=progress, from_store=from_store)


def check_run_arguments(*, store: object, jobs: object, max_memory: object, from_store: object,
                        progress: object = None, scheduler: object = None) -> None:
    """Refuse, naming the argument, what :func:`verify` takes: a store that is not a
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


def _verdicts(strategy: Strategy, claims: tuple[Claim, ...], store: ResultStore, jobs: int, scheduler: str | None,
              progress: bool | None, from_store: bool) -> Verdicts:
    rings = strategy.grid.rings()
    keys = strategy.keys(claims)
    have = sweep_rings(rings, claims, keys, store, strategy, jobs=jobs, scheduler=scheduler, progress=progress,
                       from_store=from_store)
    out = []
    for c in claims:
        results = [have[(c.name, r)] for r in rings if (c.name, r) in have]
        out.append(strategy.verdict(c, results, len(rings) - len(results), keys[c.name]))
    return Verdicts(out, strategy.grid)


def sweep_rings(rings: list[Ring], claims: Sequence[Claim], keys: dict[str, str], store: ResultStore,
                strategy: Strategy, *, jobs: int, scheduler: str | None, progress: bool | None,
                from_store: bool) -> dict[tuple[str, Ring], RingResult]:
    """Every (claim, ring) result of a sweep: those in the store under ``keys`` and the strategy's
    ``max_states``, and (unless ``from_store``) the others computed and stored.  A stored result with
    outcomes for other car counts than ``strategy.cases`` gives (one whose failed case was taken out, say)
    refuses the store; with ``strategy.rederive`` the smallest stored failures are derived again first."""
    have = store.load(keys, rings, strategy.max_states, recurrent=recurrent_witnesses(claims))
    _check_cases(have, claims, strategy, store)
    if strategy.rederive:
        _recheck_failures(have, claims, store)
    if from_store:
        return have
    todo = [(r, [c for c in claims if (c.name, r) not in have]) for r in rings]
    todo = [(r, cs) for r, cs in todo if cs]
    check = strategy.plan(todo, uuid.uuid4().hex, jobs=jobs, progress=progress)
    if todo and len(todo) < len(rings) and not store.memory:
        _tell(f"resuming: {len(rings) - len(todo):,} of the grid's {len(rings):,} rings are stored in {store.path}; "
              f"{len(todo):,} to compute", progress)
    computed = 0
    weight = {r: strategy.weigh(r) for r in rings}
    left = dict.fromkeys(r for r, _ in todo)  # in the order the rings start: the oldest one left is running
    try:
        with Progress(sum(weight.values()), strategy.what, progress,
                      done=sum(weight[r] for r in rings if r not in left)) as bar:
            _name_running(bar, left, weight)
            for results in run_rings(todo, keys, check, store, jobs=jobs, scheduler=scheduler):
                store.put_many(results)
                have.update({(r.claim, r.ring): r for r in results})
                computed += 1
                for ring in {r.ring for r in results} & left.keys():
                    del left[ring]
                    bar.advance(weight[ring])
                _name_running(bar, left, weight)
    except BaseException as exc:
        if not isinstance(exc, Exception):  # an interrupt (Ctrl-C, SIGTERM): what is kept, and how to go on
            exc.add_note(kept_note(store, len(rings) - len(todo) + computed, len(rings), computed))
        raise
    return have


def _name_running(bar: Progress, left: Mapping[Ring, None], weight: Mapping[Ring, int]) -> None:
    """Note on the bar the oldest ring not finished (the one running when the rings run one at a time)
    with its share of the work; nothing once every ring is."""
    ring = next(iter(left), None)
    bar.note("" if ring is None else f"{sector_note(ring)}: {weight[ring]:,} {bar.what}")


def _tell(line: str, show: bool | None) -> None:
    """Print a line on standard error unless ``show`` is ``False`` (``--quiet``): what a resumed run found
    stored is said wherever its standard error goes, a terminal or a log."""
    if show is False or sys.stderr is None:
        return
    print(line, file=sys.stderr, flush=True)


def kept_note(store: ResultStore, stored: int, rings: int, computed: int) -> str:
    """What an interrupted sweep kept: the rings whose results are stored, and how to resume.

    >>> with ResultStore(":memory:") as store:
    ...     kept_note(store, 3, 10, 1)
    '1 ring was computed, but nothing is kept without a results store'
    """
    done = f"{computed:,} ring{'' if computed == 1 else 's'} {'was' if computed == 1 else 'were'} computed"
    if store.memory:
        return f"{done}, but nothing is kept without a results store"
    return (f"{stored:,} of the grid's {rings:,} rings are stored in {store.path} ({done} by this run); "
            "the same command resumes from them")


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


def _check_cases(have: Mapping[tuple[str, Ring], RingResult], claims: Sequence[Claim], strategy: Strategy,
                 store: ResultStore) -> None:
    """Refuse a store whose result of a claim on a ring has outcomes for other car counts than it is checked on."""
    by_name = {c.name: c for c in claims}
    for (name, ring), result in have.items():
        want, got = strategy.cases(by_name[name], ring), tuple(o.cars for o in result.outcomes)
        if got != want:
            raise store.damaged(name, ring, f"it has outcomes for n = {_counts(got)}, the claim is checked on "
                                            f"n = {_counts(want)}")


def _counts(cars: tuple[int | None, ...]) -> str:
    shown = ", ".join("the ring" if n is None else str(n) for n in cars[:12])
    return f"[{shown}{', ...' if len(cars) > 12 else ''}]"
