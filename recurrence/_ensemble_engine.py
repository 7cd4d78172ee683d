"""The batched car-major engine behind :mod:`recurrence.ensemble` (private).

A batch is ``R`` states of one ring with the same number ``n`` of cars, stored
car-major: ``pos[r, i]`` is the site of car ``i`` of row ``r`` and
``wait[r, i]`` its wait (``0`` off booths).  Every row is kept *canonical*:
positions strictly increasing, so two rows hold the same state exactly when
their ``pos`` and ``wait`` rows are equal element by element.

:func:`step` applies the ring's rule ``T`` (docs/model.md; its car-major kernel of
:mod:`recurrence.rules`) to every row at once; :func:`orbits` runs
Brent's cycle detection on every row, retiring rows as they close.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from recurrence.errors import ModelError, ResourceError
from recurrence.model import EMPTY, Ring, State
from recurrence.rules import check_reference_batch, geometry, narrowest_int, rule_of

__all__ = ["Batch", "Outcome", "Tables", "cell_dtype", "decode", "encode", "equal_rows", "orbits",
           "step"]

IntArray = npt.NDArray[np.int64]
Pos = npt.NDArray[np.signedinteger[Any]]
"""Car sites, waits and speeds, in :func:`cell_dtype`."""


def cell_dtype(ring: Ring) -> type[np.signedinteger[Any]]:
    """The narrowest dtype (at least int16) holding ``x + v < 2N`` and every wait ``0 … t_wait``.

    int16 halves the memory traffic of every step against int32 (measured: about
    2x faster at ``N = 10^4``); int64 holds waits up to ``2^62``.

    Raises
    ------
    ModelError
        If ``t_wait`` is above ``2^62``.

    >>> [cell_dtype(Ring(10, (0,), 2, w)).__name__ for w in (0, 32767, 32768, 2**31)]
    ['int16', 'int16', 'int32', 'int64']
    """
    kind = narrowest_int(max(2 * ring.sites, ring.t_wait, 2**8), "t_wait" if ring.t_wait > 2 * ring.sites
                         else "2N")
    return np.int16 if kind is np.int8 else kind


@dataclass(frozen=True)
class Tables:
    """The ring's :func:`~recurrence.rules.geometry` in the batch's integer type, and its rule.

    ``cap[x] = min(V_max, b(x))`` (``b`` the distance to the nearest booth
    strictly ahead, ``V_max`` when there is none) and ``arrive[x]`` the wait a
    car gets when it moves onto ``x`` (its booth's wait on booths, ``0`` elsewhere).
    """

    sites: int
    cap: Pos
    arrive: Pos
    vmax: int
    dtype: type[np.signedinteger[Any]]
    ring: Ring

    @classmethod
    def of(cls, ring: Ring) -> Tables:
        sites = ring.sites
        if sites >= 2**30:
            raise ResourceError(f"rings of {sites} sites are too large for the batched engine")
        dtype = cell_dtype(ring)
        geo = geometry(ring)
        cap, arrive = geo.caps.astype(dtype), geo.arrive.astype(dtype)
        return cls(sites, cap, arrive, int(cap.max(initial=0)), dtype, ring)


@dataclass
class Batch:
    """``R`` canonical rows of car positions and waits.

    Only the function that creates a batch's arrays writes into them; once
    handed on they are read-only by convention, which lets Brent's phase 1
    keep its tortoises without copying them.
    """

    pos: Pos
    wait: Pos

    @property
    def rows(self) -> int:
        return int(self.pos.shape[0])

    def take(self, index: npt.NDArray[Any]) -> Batch:
        return Batch(self.pos[index], self.wait[index])

    def copy(self) -> Batch:
        return Batch(self.pos.copy(), self.wait.copy())


def encode(ring: Ring, states: list[State]) -> Batch:
    """The canonical batch of ``states`` (all with the same number of cars)."""
    counts = {s.n_cars for s in states}
    if len(counts) > 1:
        raise ModelError(f"all states of a batch must have the same number of cars, got {sorted(counts)}")
    n = counts.pop() if counts else 0
    dtype = cell_dtype(ring)
    pos = np.empty((len(states), n), dtype=dtype)
    wait = np.empty((len(states), n), dtype=dtype)
    for r, s in enumerate(states):
        if len(s.cells) != ring.sites:
            raise ModelError(f"state {r} has {len(s.cells)} sites but the ring has {ring.sites}")
        cells = np.asarray(s.cells, dtype=np.int64)
        cars = np.flatnonzero(cells != EMPTY)
        pos[r], wait[r] = cars, cells[cars]
    return Batch(pos, wait)


def decode(ring: Ring, batch: Batch) -> list[State]:
    """The states of a batch."""
    out = []
    for pos, wait in zip(batch.pos, batch.wait, strict=True):
        cells = np.full(ring.sites, EMPTY, dtype=np.int64)
        cells[pos] = wait
        out.append(State(tuple(cells.tolist())))
    return out


def step(tab: Tables, batch: Batch) -> tuple[Batch, Pos, IntArray]:
    """One timestep ``T`` of every row: ``(next batch, speeds, moves per row)``.

    ``speeds[r, i]`` is the speed of car ``i`` of row ``r`` (cars in increasing
    site order at time ``t``, as :class:`recurrence.model.StepResult` has them).
    Masks enter as 0/1 factors rather than through ``np.where``: on random
    masks the arithmetic is several times faster.
    """
    pos, wait = batch.pos, batch.wait
    rows, n = pos.shape
    stay = np.maximum(wait - 1, 0)  # rule 4 for a car that does not move
    if n == 0 or n == tab.sites:  # nobody can move: waits run down
        return Batch(pos.copy(), stay), np.zeros_like(pos), np.zeros(rows, np.int64)
    speeds = _speeds(tab, pos, wait)
    new = pos + speeds
    new_wait = stay + np.take(tab.arrive, new) * (speeds > 0)
    _wrap(tab, new, new_wait)
    return Batch(new, new_wait), speeds, speeds.sum(axis=1, dtype=np.int64)


def _speeds(tab: Tables, pos: Pos, wait: Pos) -> Pos:
    """Every car's speed by the rule's car-major kernel, or its reference (``0 < n < N``)."""
    gap = np.empty_like(pos)
    np.subtract(pos[:, 1:], pos[:, :-1], out=gap[:, :-1])
    gap[:, -1] = pos[:, 0] + (tab.sites - 1) - pos[:, -1]
    gap[:, :-1] -= 1
    rule = rule_of(tab.ring)
    if rule.car_major is not None:
        return rule.car_major(np.take(tab.cap, pos), gap, wait == 0, tab.vmax)
    check_reference_batch(tab.ring, pos.shape[0], "car-major")
    speeds = np.zeros_like(pos)
    for r, state in enumerate(decode(tab.ring, Batch(pos, wait))):
        speeds[r] = rule.speeds(tab.ring, state, state.cars)
    return speeds


def _wrap(tab: Tables, pos: Pos, wait: Pos) -> None:
    """Bring positions ``>= N`` back and rotate those rows so positions increase again.

    Only the last ``min(n, V_max)`` cars can cross site ``N-1`` in one step, and
    the cars that did are a suffix of the row (no overtaking): rotating the row
    right by their number makes it canonical.
    """
    n = pos.shape[1]
    last = pos[:, n - min(n, tab.vmax):]
    over = last >= tab.sites
    last -= over * pos.dtype.type(tab.sites)
    counts = over.sum(axis=1)
    for r in np.flatnonzero(counts).tolist():
        w = int(counts[r])
        pos[r] = np.concatenate((pos[r, n - w:], pos[r, : n - w]))
        wait[r] = np.concatenate((wait[r, n - w:], wait[r, : n - w]))


def equal_rows(a: Batch, b: Batch) -> npt.NDArray[np.bool_]:
    """Row-wise exact equality of two batches of the same shape."""
    same: npt.NDArray[np.bool_] = (a.pos == b.pos).all(axis=1)
    if same.any():
        same[same] = (a.wait[same] == b.wait[same]).all(axis=1)
    return same


@dataclass(frozen=True)
class Outcome:
    """Per-row results of :func:`orbits` (``-1`` for rows left open)."""

    transient: IntArray
    period: IntArray
    cycle_moves: IntArray
    steps: IntArray


Progress = Callable[[str, int], None]
"""Called once per batched step with the phase (``"period"`` or ``"transient"``) and
the number of rows still running in it."""


def orbits(tab: Tables, x0: Batch, max_steps: int | None, progress: Progress | None) -> Outcome:
    """Brent's method on every row; a row not closed within ``max_steps`` steps stays open.

    Rows never run past ``(2^63 - 1) / (n · V)`` steps (``V`` the largest speed), so
    the exact int64 sum of a period's moves cannot overflow.

    Phase 1 (:func:`_find_periods`) finds each row's period ``λ`` and the moves
    of one period: the hare's last ``λ`` steps run from the tortoise, which is
    on the cycle.  Brent detects a cycle at step ``2^k - 1 + λ`` for the first
    ``k`` with ``2^k - 1 >= μ`` and ``2^k >= λ`` (so before step
    ``2 max(μ, λ) + λ``); a row not detected within ``max_steps`` steps is left
    open (``-1`` in every field but ``steps``).  Phase 2
    (:func:`_find_transients`) finds ``μ`` with a tortoise and a hare ``λ``
    steps apart, started from the tortoises that phase 1 kept.
    """
    rows = x0.rows
    # the moves of a period are summed in int64: never let a row run to where they could overflow
    safe = (2**63 - 1) // max(1, tab.vmax * int(x0.pos.shape[1]))
    max_steps = safe if max_steps is None else min(max_steps, safe)
    period = np.full(rows, -1, np.int64)
    moves = np.full(rows, -1, np.int64)
    steps = np.zeros(rows, np.int64)
    stage = np.full(rows, -1, np.int64)
    snaps = _find_periods(tab, x0, max_steps, period, moves, steps, stage, progress)
    transient = np.full(rows, -1, np.int64)
    closed = np.flatnonzero(period >= 0)
    if closed.size:
        mu, extra = _find_transients(tab, snaps, closed, period[closed], stage[closed], progress)
        transient[closed] = mu
        steps[closed] += extra
    return Outcome(transient, period, moves, steps)


@dataclass(frozen=True)
class _Snapshot:
    """Phase 1's tortoise of stage ``k`` (at step ``2^k - 1``) for the rows ``live`` then."""

    live: IntArray
    batch: Batch


def _find_periods(
    tab: Tables, x0: Batch, max_steps: int | None, period: IntArray, moves: IntArray,
    steps: IntArray, stage: IntArray, progress: Progress | None,
) -> list[_Snapshot]:
    """Phase 1 of Brent for all rows in lockstep (``power`` and ``lam`` are shared).

    Returns the tortoise of every stage; arrays are never written in place, so
    keeping them costs no copy.  ``stage[r]`` is the stage in which row ``r`` closed.
    """
    live = np.arange(x0.rows)
    tortoise = x0
    snaps = [_Snapshot(live, x0)]
    hare, _, acc = step(tab, x0)
    power = lam = t = 1
    while live.size:
        same = equal_rows(tortoise, hare)
        if same.any():
            done = live[same]
            period[done], moves[done], steps[done], stage[done] = lam, acc[same], t, len(snaps) - 1
            keep = ~same
            live, tortoise, hare, acc = live[keep], tortoise.take(keep), hare.take(keep), acc[keep]
        if progress is not None:
            progress("period", int(live.size))
        if max_steps is not None and t >= max_steps:
            steps[live] = t
            break
        if power == lam and live.size:
            tortoise, power, lam = hare, power * 2, 0
            snaps.append(_Snapshot(live, hare))
            acc = np.zeros_like(acc)
        hare, _, m = step(tab, hare)
        acc += m
        lam, t = lam + 1, t + 1
    return snaps


def _find_transients(
    tab: Tables, snaps: list[_Snapshot], rows: IntArray, lam: IntArray, stage: IntArray,
    progress: Progress | None,
) -> tuple[IntArray, IntArray]:
    """Phase 2 of Brent: ``μ`` of each closed row, and the steps spent on it.

    A row that closed in stage ``K`` ran stage ``K - 1`` to its end without
    closing; if ``2^(K-1) >= λ`` its tortoise ``x_a``, ``a = 2^(K-1) - 1``, is
    therefore off the cycle and ``μ > a``.  The tortoise starts at ``x_a``
    (``a = 0`` otherwise) and the hare at ``x_(a+λ)``, reached from the last
    kept tortoise at or before ``a + λ``; both then step together until they meet.
    """
    prev = stage - 1
    start = np.where((prev >= 0) & (np.left_shift(1, np.maximum(prev, 0)) >= lam),
                     np.left_shift(1, np.maximum(prev, 0)) - 1, 0)
    target = start + lam
    near = np.minimum(np.floor(np.log2(target + 1)).astype(np.int64), stage)  # 2^j - 1 <= target
    near = np.where(np.left_shift(1, near) - 1 > target, near - 1, near)  # guard float rounding
    tortoise = _gather(snaps, np.where(start > 0, prev, 0), rows)
    hare = _advance(tab, _gather(snaps, near, rows), target - (np.left_shift(1, near) - 1), progress)
    mu = _meet(tab, tortoise, hare, progress) + start
    return mu, (target - (np.left_shift(1, near) - 1)) + 2 * (mu - start)


def _gather(snaps: list[_Snapshot], which: IntArray, rows: IntArray) -> Batch:
    """Row ``rows[i]`` of snapshot ``which[i]``, for every ``i`` (a new batch)."""
    n = snaps[0].batch.pos.shape[1]
    dtype = snaps[0].batch.pos.dtype
    out = Batch(np.empty((rows.size, n), dtype), np.empty((rows.size, n), dtype))
    for j in np.unique(which).tolist():
        sel = np.flatnonzero(which == j)
        at = np.searchsorted(snaps[j].live, rows[sel])
        out.pos[sel], out.wait[sel] = snaps[j].batch.pos[at], snaps[j].batch.wait[at]
    return out


def _advance(tab: Tables, batch: Batch, by: IntArray, progress: Progress | None) -> Batch:
    """Row ``i`` stepped ``by[i]`` times: rows sorted by ``by`` run as a shrinking prefix."""
    order = np.argsort(-by, kind="stable")
    todo, rows = by[order], batch.take(order)
    for t in range(int(todo[0]) if todo.size else 0):
        k = int(np.searchsorted(-todo, -t, side="left"))  # rows with todo > t
        head = step(tab, Batch(rows.pos[:k], rows.wait[:k]))[0]
        rows.pos[:k], rows.wait[:k] = head.pos, head.wait
        if progress is not None:
            progress("transient", int(todo.size))
    back = np.argsort(order)
    return rows.take(back)


def _meet(tab: Tables, tortoise: Batch, hare: Batch, progress: Progress | None) -> IntArray:
    """Steps until each row's tortoise and hare are equal, both stepping together."""
    live = np.arange(tortoise.rows)
    met = np.zeros(tortoise.rows, np.int64)
    t = 0
    while True:
        same = equal_rows(tortoise, hare)
        if same.any():
            met[live[same]] = t
            keep = ~same
            live, tortoise, hare = live[keep], tortoise.take(keep), hare.take(keep)
        if progress is not None:
            progress("transient", int(live.size))
        if not live.size:
            return met
        tortoise, hare = step(tab, tortoise)[0], step(tab, hare)[0]
        t += 1
