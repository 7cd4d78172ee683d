"""Large rings: batched exact orbits of many states toward the thermodynamic limit.

Theorem 1 of Chau, Xu and Liu [1]_ speaks of the thermodynamic limit, exhaustive
enumeration stops near 30 sites.  This module evolves ``K`` states of one ring
together in numpy, car-major (one array row per state: the sorted car sites and
their waits), and runs Brent's cycle detection on every row, so that rings of
thousands of sites give their exact transient ``μ``, period ``λ`` and exact
``⟨V⟩`` on the attractor from many initial configurations.

- :func:`step_states` is the rule ``T`` (docs/model.md) on a batch of states (tested equal to
  :func:`recurrence.rules.step` state by state);
- :func:`batch_orbits` gives every state's :class:`RowOrbit` (tested equal to
  :func:`recurrence.orbits.analyze_orbit` state by state); states are compared
  exactly, rows that have closed stop costing work, and a row not closed within
  ``max_steps`` steps is reported open, never dropped;
- :func:`ensemble_states`, :func:`random_ensemble` and :func:`states_ensemble`
  build an :class:`EnsembleResult` from seeded random initial states (those of
  :func:`recurrence.sampler.random_states`) or from a given list;
  :func:`finite_size_scan` grows ``N`` at fixed ``d_booth``, ``V_max``, ``t_wait`` and ``ρ``.

References
----------
.. [1] H. F. Chau, H. Xu and L.-G. Liu, "Exactly solvable single lane highway
   traffic model with tollbooths", Theorem 1; the model specification of this project, docs/model.md.
"""

from __future__ import annotations

import json
from collections import Counter
from collections.abc import Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np

from recurrence import _ensemble_engine as engine
from recurrence import predictions
from recurrence._exact import exact
from recurrence._progress import Progress, sector_note
from recurrence._resources import memory_limit
from recurrence.costs import CAR_STEPS_PER_SECOND  # the engine's stated speed, one definition for every estimate
from recurrence.errors import MemoryLimitError, ModelError, ModelTypeError, StepLimitError, TimeLimitError
from recurrence.indexing import format_bytes, format_count
from recurrence.model import Ring, State, StepResult, check_ring, check_state, format_state, parse_state
from recurrence.orbits import period_lower_bound
from recurrence.records import record_dict, ring_to_dict
from recurrence.sampler import Weighting, check, random_arrays
from recurrence.theorem import ring_theorem_speed
from recurrence.validate import check_fraction, check_int, show

__all__ = [
    "EnsembleResult",
    "RowOrbit",
    "Spread",
    "Weighting",
    "batch_orbits",
    "default_ensemble_steps",
    "ensemble_memory",
    "ensemble_states",
    "finite_size_scan",
    "format_ensemble",
    "format_scan",
    "parse_states",
    "random_ensemble",
    "states_ensemble",
    "step_states",
]

_COPIES_PER_CAR = 28  # a site and a wait per car: copies, temporaries, tortoises
_BYTES_PER_SITE = 8 * 3  # the initial states kept as State tuples, and their decoding

WORK_BUDGET = 4 * 10**9
"""Car-steps (rows × cars × steps) of a run at the default step limit: a few minutes."""


MIN_DEFAULT_STEPS = 1000
"""The default step limit is refused below this: too few steps for the orbits of such a ring to close."""


@dataclass(frozen=True)
class RowOrbit:
    """The orbit of one state of a batch.

    Attributes
    ----------
    index : int
        The row's position in the batch.
    initial : State
        The state that was evolved.
    cars : int
        Number of cars ``n``.
    transient, period : int or None
        ``μ`` and ``λ``; ``None`` when the row did not close within the step bound.
    cycle_moves : int or None
        Total car movement over one period of the cycle.
    steps : int
        Applications of ``T`` spent on this row.

    Examples
    --------
    >>> from recurrence.model import Ring, parse_state
    >>> ring = Ring.uniform(12, 2, vmax=3, t_wait=2)
    >>> row = batch_orbits(ring, [parse_state(ring, "[0]01110[1:1]00101")])[0]
    >>> row.closed, row.transient, row.period, row.mean_speed
    (True, 2, 3, Fraction(2, 3))
    """

    index: int
    initial: State
    cars: int
    transient: int | None
    period: int | None
    cycle_moves: int | None
    steps: int

    @property
    def closed(self) -> bool:
        """Whether the orbit closed within the step bound."""
        return self.period is not None

    @property
    def mean_speed(self) -> Fraction | None:
        """``⟨V⟩ = cycle_moves / (n λ)``; ``None`` if open or the ring has no car."""
        if self.period is None or self.cycle_moves is None or self.cars == 0:
            return None
        return Fraction(self.cycle_moves, self.cars * self.period)


@dataclass(frozen=True)
class Spread:
    """Minimum, median (exact: the mean of the middle two for an even count), maximum and mean.

    Examples
    --------
    >>> Spread.of([3, 1, 4, 2, 2])
    Spread(min=1, median=Fraction(2, 1), max=4, mean=Fraction(12, 5))
    """

    min: int
    median: Fraction
    max: int
    mean: Fraction

    @classmethod
    def of(cls, values: Iterable[int]) -> Spread:
        """The spread of a non-empty collection of integers."""
        v = sorted(values)
        if not v:
            raise ModelError("the spread of no values is undefined")
        mid = len(v) // 2
        median = Fraction(v[mid]) if len(v) % 2 else Fraction(v[mid - 1] + v[mid], 2)
        return cls(v[0], median, v[-1], Fraction(sum(v), len(v)))

    def to_dict(self) -> dict[str, Any]:
        """``{"min", "median", "max", "mean"}``, each an exact ``"p/q"`` string (one type for all four).

        >>> Spread.of([4, 1, 2]).to_dict()
        {'min': '1', 'median': '2', 'max': '4', 'mean': '7/3'}
        """
        return {"min": exact(self.min), "median": exact(self.median), "max": exact(self.max),
                "mean": exact(self.mean)}

    def to_json(self) -> str:
        """:meth:`to_dict` as JSON text.

        >>> Spread.of([1, 2]).to_json()
        '{"min": "1", "median": "3/2", "max": "2", "mean": "3/2"}'
        """
        return json.dumps(self.to_dict())


@dataclass(frozen=True)
class EnsembleResult:
    """The orbits of an ensemble of states of one ring with ``n`` cars.

    Attributes
    ----------
    ring : Ring
    cars : int
    rows : tuple of RowOrbit
        Every sample, open ones included, in input order.
    max_steps : int or None
        The step bound the rows ran under.
    seed : int or None
        The seed of a random ensemble (``None`` for a given list).
    weighting : str or None
        How a random ensemble was drawn (see :data:`Weighting`).

    Examples
    --------
    >>> from recurrence.model import Ring
    >>> res = random_ensemble(Ring.uniform(20, 2, vmax=2, t_wait=1), 8, 5, seed=1)
    >>> res.samples, res.closed, res.speeds, res.theorem
    (5, 5, {Fraction(5, 4): 5}, Fraction(5, 4))
    """

    ring: Ring
    cars: int
    rows: tuple[RowOrbit, ...]
    max_steps: int | None = None
    seed: int | None = None
    weighting: str | None = None

    @property
    def samples(self) -> int:
        """Number of rows."""
        return len(self.rows)

    @property
    def closed_rows(self) -> tuple[RowOrbit, ...]:
        """The rows whose orbit closed."""
        return tuple(r for r in self.rows if r.closed)

    @property
    def open_rows(self) -> tuple[RowOrbit, ...]:
        """The rows not closed within ``max_steps``: reported, never averaged."""
        return tuple(r for r in self.rows if not r.closed)

    @property
    def closed(self) -> int:
        """Number of closed rows."""
        return len(self.closed_rows)

    @property
    def open(self) -> int:
        """Number of open rows."""
        return self.samples - self.closed

    @property
    def density(self) -> Fraction:
        """``ρ = n/N``."""
        return Fraction(self.cars, self.ring.sites)

    @property
    def speeds(self) -> dict[Fraction, int]:
        """Distinct attractor speeds of the closed rows → how many rows reached them."""
        counts = Counter(r.mean_speed for r in self.closed_rows if r.mean_speed is not None)
        return dict(sorted(counts.items()))

    @property
    def mean_speed(self) -> Fraction | None:
        """Mean ``⟨V⟩`` over the closed rows (``None`` if none closed or ``n = 0``)."""
        v = self._speed_values()
        return sum(v, Fraction(0)) / len(v) if v else None

    @property
    def speed_variance(self) -> Fraction | None:
        """Population variance of ``⟨V⟩`` over the closed rows, exactly."""
        v, mean = self._speed_values(), self.mean_speed
        if mean is None:
            return None
        return sum(((x - mean) ** 2 for x in v), Fraction(0)) / len(v)

    @property
    def speed_range(self) -> tuple[Fraction, Fraction] | None:
        """``(min, max)`` of ``⟨V⟩`` over the closed rows."""
        v = self._speed_values()
        return (min(v), max(v)) if v else None

    @property
    def theorem(self) -> Fraction | None:
        """Theorem 1's ``⟨V⟩`` for this ring and density (``None`` if it does not apply)."""
        return ring_theorem_speed(self.ring, self.cars)

    @property
    def prediction(self) -> predictions.Prediction | None:
        """What a known result predicts here (:func:`recurrence.predictions.predict`; ``None``: nothing)."""
        return predictions.predict(self.ring, self.cars)

    @property
    def predicted(self) -> Fraction | None:
        """The predicted ``⟨V⟩`` alone."""
        p = self.prediction
        return None if p is None else p.mean_speed

    @property
    def regime(self) -> str | None:
        """The name of Theorem 1's piece for this density, e.g. ``"c3"`` (``None`` where it does not apply)."""
        p = self.prediction
        return None if p is None else p.piece

    @property
    def mismatches(self) -> tuple[RowOrbit, ...]:
        """Closed rows whose ``⟨V⟩`` differs from the prediction (none when there is none)."""
        want = self.predicted
        if want is None:
            return ()
        return tuple(r for r in self.closed_rows if r.mean_speed != want)

    @property
    def transient(self) -> Spread | None:
        """Spread of ``μ`` over the closed rows."""
        return Spread.of(r.transient for r in self.closed_rows if r.transient is not None) \
            if self.closed else None

    @property
    def period(self) -> Spread | None:
        """Spread of ``λ`` over the closed rows."""
        return Spread.of(r.period for r in self.closed_rows if r.period is not None) \
            if self.closed else None

    def to_dict(self, *, exact: bool = False) -> dict[str, Any]:
        """Every attribute, every row and the averages, exact values as ``Fraction``
        (:func:`recurrence.records.record_dict`); ``exact=True`` gives ``"p/q"`` strings, ready for JSON.

        :meth:`summary_dict` is the shorter report of ``recurrence ensemble --json`` (rows only as witnesses).

        >>> from recurrence.model import Ring
        >>> d = random_ensemble(Ring.uniform(20, 2, vmax=2, t_wait=1), 8, 3, seed=1).to_dict()
        >>> d["ring"], d["samples"], d["speeds"], d["rows"][0]["period"]
        ({'sites': 20, 'booth_sites': [0, 10], 'vmax': 2, 't_wait': 1, 'rule': 'tollbooth'}, 3, {Fraction(5, 4): 3}, 2)
        """
        return record_dict(self, "samples", "closed", "open", "density", "speeds", "mean_speed", "speed_variance",
                           "speed_range", "theorem", "regime", "transient", "period", exact=exact)

    def _speed_values(self) -> list[Fraction]:
        return [s for r in self.closed_rows if (s := r.mean_speed) is not None]

    def to_json(self) -> str:
        """:meth:`to_dict` ready for JSON (``exact=True``), as JSON text.

        >>> from recurrence.model import Ring
        >>> json.loads(random_ensemble(Ring.uniform(20, 2, vmax=2, t_wait=1), 8, 3, seed=1).to_json())["speeds"]
        {'5/4': 3}
        """
        return json.dumps(self.to_dict(exact=True))

    def summary_dict(self, witnesses: int = 0) -> dict[str, Any]:
        """The report of ``recurrence ensemble --json``: exact numbers as ``"p/q"`` strings, counts as ints.

        Parameters
        ----------
        witnesses : int
            Include up to this many open rows and rows disagreeing with Theorem 1
            with their initial states in text notation.

        Examples
        --------
        >>> from recurrence.model import Ring
        >>> res = random_ensemble(Ring.uniform(20, 2, vmax=2, t_wait=1), 8, 3, seed=1)
        >>> d = res.summary_dict()
        >>> d["samples"], d["closed"], d["open"], d["speeds"], d["mean_speed"], d["theorem"]
        (3, 3, 0, {'5/4': 3}, '5/4', '5/4')
        """
        return _json(self, witnesses)


def _json(res: EnsembleResult, witnesses: int) -> dict[str, Any]:
    ring, rng = res.ring, res.speed_range
    return {
        "ring": ring_to_dict(ring), "cars": res.cars, "density": exact(res.density),
        "seed": res.seed, "weighting": res.weighting, "max_steps": res.max_steps,
        "samples": res.samples, "closed": res.closed, "open": res.open,
        "speeds": {exact(k): v for k, v in res.speeds.items()},
        "mean_speed": exact(res.mean_speed),
        "speed_min": exact(rng[0]) if rng else None, "speed_max": exact(rng[1]) if rng else None,
        "speed_variance": exact(res.speed_variance),
        "theorem": exact(res.theorem), "regime": res.regime,
        "prediction": predictions.prediction_dict(ring, res.cars),
        "agree": res.closed - len(res.mismatches) if res.predicted is not None else None,
        "mismatches": len(res.mismatches),
        "transient": res.transient.to_dict() if res.transient else None,
        "period": res.period.to_dict() if res.period else None,
        "open_rows": [_row_json(ring, r) for r in res.open_rows[:witnesses]],
        "mismatch_rows": [_row_json(ring, r) for r in res.mismatches[:witnesses]],
    }


def _row_json(ring: Ring, row: RowOrbit) -> dict[str, Any]:
    return {"row": row.index, "state": format_state(ring, row.initial),
            "transient": row.transient, "period": row.period,
            "mean_speed": exact(row.mean_speed), "steps": row.steps}


# --- the batched map and orbits ------------------------------------------------------------------


def step_states(ring: Ring, states: Sequence[State]) -> tuple[StepResult, ...]:
    """One timestep ``T`` of every state, computed together (docs/model.md, "One step of T").

    The result is the same as ``tuple(step(ring, s) for s in states)`` with
    :func:`recurrence.rules.step`, computed car-major in numpy.

    Parameters
    ----------
    ring : Ring
    states : sequence of State
        Valid states of ``ring``; they may have different numbers of cars.

    Returns
    -------
    tuple of StepResult
        One per state: the next state and the speed of every car.

    Raises
    ------
    ModelError
        If a state does not fit the ring.

    Examples
    --------
    >>> from recurrence.model import Ring, format_state, parse_state
    >>> ring = Ring(10, (7,), vmax=2, t_wait=0)
    >>> r = step_states(ring, [parse_state(ring, "1100101[1]00")])[0]
    >>> format_state(ring, r.state), r.speeds
    ('0011010[1]01', (2, 2, 1, 1, 2))
    """
    _validate(ring, states)
    tab, out = engine.Tables.of(ring), [StepResult(State(()), ())] * len(states)
    for index, group in _by_cars(states).items():
        after, speeds, _ = engine.step(tab, engine.encode(ring, group))
        for i, s, v in zip(index, engine.decode(ring, after), speeds.tolist(), strict=True):
            out[i] = StepResult(s, tuple(v))
    return tuple(out)


def batch_orbits(
    ring: Ring, states: Sequence[State], *, max_steps: int | None = None,
    max_memory: int | None = None, progress: bool | None = False,
) -> tuple[RowOrbit, ...]:
    """Exact orbits of many states of one ring, evolved together.

    Each row runs Brent's method on its own, comparing whole states exactly
    (sorted car sites and waits, never a hash); ``μ``, ``λ`` and ``⟨V⟩`` equal
    :func:`recurrence.orbits.analyze_orbit`'s.  ``⟨V⟩`` on the cycle is
    ``Σ moves over one period / (n λ)`` (docs/model.md, "Orbits, averages").

    Parameters
    ----------
    ring : Ring
    states : sequence of State
        Any valid states of ``ring`` (rows with different car numbers are run
        as separate batches).
    max_steps : int, optional
        A row whose cycle Brent's method has not found within this many steps
        is returned open (``transient = period = None``).
    max_memory : int, optional
        Refuse batches estimated (:func:`ensemble_memory`) above this many bytes;
        default 80% of the memory available.
    progress : bool or None
        Show a tqdm progress bar on stderr; ``None``: only when stderr is a terminal.

    Returns
    -------
    tuple of RowOrbit
        One per state, in order.

    Raises
    ------
    ModelError
        If a state does not fit the ring, ``max_steps < 1``, or the batch would
        not fit in memory.

    Examples
    --------
    >>> from recurrence.model import Ring, parse_state
    >>> ring = Ring(10, (7,), vmax=2, t_wait=0)
    >>> [(r.transient, r.period, r.mean_speed) for r in
    ...  batch_orbits(ring, [parse_state(ring, "1100101[1]00"), parse_state(ring, "0000000[0]00")])]
    [(6, 2, Fraction(1, 1)), (0, 1, None)]
    """
    _validate(ring, states)
    _check_steps(max_steps)
    _check_memory(ring, sum(s.n_cars for s in states), len(states) * ring.sites, max_memory)
    for n in sorted({s.n_cars for s in states}):
        _check_period_bound(ring, n, max_steps)
    rows: list[RowOrbit | None] = [None] * len(states)
    with _progress_bar(progress, len(states)) as bar:
        for index, group in _by_cars(states).items():
            batch = engine.encode(ring, group)
            for i, row in zip(index, _run(ring, batch, group, max_steps, bar), strict=True):
                rows[i] = RowOrbit(i, row.initial, row.cars, row.transient, row.period,
                                   row.cycle_moves, row.steps)
    return tuple(r for r in rows if r is not None)


def _run(
    ring: Ring, batch: engine.Batch, initial: Sequence[State], max_steps: int | None,
    bar: Progress,
) -> list[RowOrbit]:
    counted = [0]
    out = engine.orbits(engine.Tables.of(ring), batch, max_steps, _counting(bar, ring, batch, counted))
    bar.advance(batch.rows - counted[0])  # the rows left open are done too
    bar.note(sector_note(ring, int(batch.pos.shape[1])))  # what was done, without the phase
    rows = []
    n = int(batch.pos.shape[1])
    for i, s in enumerate(initial):
        closed = bool(out.period[i] >= 0)
        rows.append(RowOrbit(
            i, s, n,
            int(out.transient[i]) if closed else None,
            int(out.period[i]) if closed else None,
            int(out.cycle_moves[i]) if closed else None,
            int(out.steps[i]),
        ))
    return rows


def _validate(ring: Ring, states: Sequence[State]) -> None:
    """Every state checked as :func:`~recurrence.model.format_state` checks one, its index named."""
    check_ring(ring)
    given: object = states
    if isinstance(given, str | bytes) or not isinstance(given, Sequence):
        raise ModelTypeError(f"states must be a sequence of State, got {show(given)}")
    for i, s in enumerate(states):
        if not isinstance(s, State):
            raise ModelTypeError(f"state {i} is not a State: {show(s)}")
        try:
            check_state(ring, s)
        except ModelError as exc:
            raise ModelError(f"state {i}: {exc}") from None


def _by_cars(states: Sequence[State]) -> dict[tuple[int, ...], list[State]]:
    groups: dict[int, list[int]] = {}
    for i, s in enumerate(states):
        groups.setdefault(s.n_cars, []).append(i)
    return {tuple(ix): [states[i] for i in ix] for ix in groups.values()}


def _check_steps(max_steps: int | None) -> None:
    if max_steps is not None and (isinstance(max_steps, bool) or not isinstance(max_steps, int)
                                  or max_steps < 1):
        raise ModelError(f"max_steps must be a positive integer, got {max_steps!r}")


def ensemble_memory(cars: int, sites: int, itemsize: int = 4) -> int:
    """Bytes a batch of ``cars`` cars in all on ``sites`` sites in all needs, roughly.

    The engine keeps every car's site and wait (``itemsize`` bytes each: int32
    by default; int16 below 16384 sites counts as int32, an over-estimate; int64
    for waits above ``2^31``) in its working copies, temporaries and the
    tortoises of Brent's phase 1 (one per doubling); the initial states are kept
    as :class:`~recurrence.model.State` tuples.  The figure is calibrated on the
    benchmark's two cases (peaks of 36 and 143 MiB measured with int32 arrays).

    >>> ensemble_memory(cars=64 * 1600, sites=64 * 10_000) // 2**20
    36
    """
    return cars * _COPIES_PER_CAR * 2 * max(itemsize, 4) + sites * _BYTES_PER_SITE


def _check_memory(ring: Ring, cars: int, sites: int, max_memory: int | None) -> None:
    """Refuse up front a batch whose working arrays would not fit in memory."""
    need = ensemble_memory(cars, sites, engine.cell_dtype(ring)().itemsize)
    limit = memory_limit(max_memory)
    if need > limit:
        raise MemoryLimitError(f"the batch needs about {format_bytes(need)} of memory; the limit is "
                               f"{format_bytes(limit)} (use fewer samples or raise --max-memory)")


def default_ensemble_steps(cars: int, samples: int) -> int:
    """The default step limit of an ensemble: ``10^6``, or what :data:`WORK_BUDGET` allows.

    Raises
    ------
    TimeLimitError
        When the budget allows fewer than :data:`MIN_DEFAULT_STEPS` steps, with the
        time estimate: such a run is refused unless a step limit is given.

    Examples
    --------
    >>> default_ensemble_steps(1000, 16), default_ensemble_steps(100_000, 16)
    (250000, 2500)
    >>> default_ensemble_steps(5_000_000, 16)
    Traceback (most recent call last):
    ...
    recurrence.errors.TimeLimitError: 16 rows of 5,000,000 cars take about 4 s a step: the default budget (200 s)
    allows only 50 steps, too few for such orbits to close; use fewer samples or a smaller ring, or give
    --max-steps (about 66 min per 1,000 steps)
    """
    work = max(1, cars * samples)
    steps = min(10**6, WORK_BUDGET // work)
    if steps < MIN_DEFAULT_STEPS:
        per_step = Fraction(work, CAR_STEPS_PER_SECOND)
        raise TimeLimitError(
            f"{samples} rows of {format_count(cars)} cars take about {_seconds(per_step)} a step: "
            f"the default budget ({_seconds(Fraction(WORK_BUDGET, CAR_STEPS_PER_SECOND))}) allows "
            f"only {steps:,} steps, too few for such orbits to close; use fewer samples or a smaller "
            f"ring, or give --max-steps (about {_seconds(per_step * MIN_DEFAULT_STEPS)} per "
            f"{MIN_DEFAULT_STEPS:,} steps)")
    return steps


def _seconds(t: Fraction) -> str:
    if t < 1:
        return f"{float(t):.2f} s"
    s = int(t)
    return f"{s:,} s" if s < 600 else f"{s // 60:,} min" if s < 2 * 86400 else f"{s // 86400:,} days"


def _check_period_bound(ring: Ring, cars: int, max_steps: int | None) -> None:
    """Refuse a step limit below the period every cycle must have (:func:`period_lower_bound`)."""
    bound = period_lower_bound(ring, cars)
    if max_steps is not None and bound > max_steps:
        raise StepLimitError(f"every cycle of this ring with n = {cars} has period at least t_wait + 1 = "
                             f"{bound:,}, more than the step limit of {max_steps:,} steps "
                             f"(raise it with --max-steps)", 0, bound)


@contextmanager
def _progress_bar(show: bool | None, rows: int) -> Iterator[Progress]:
    """The shared progress bar (:class:`~recurrence._progress.Progress`) counting the ``rows`` orbits;
    ``show=None``: only on a terminal."""
    with Progress(rows, "orbits", enabled=show) as bar:
        yield bar


def _counting(bar: Progress, ring: Ring, batch: engine.Batch, counted: list[int]) -> engine.Progress:
    """The engine's report of each batched step, on ``bar``: a row counts as done once its period is
    found (``counted[0]`` of the batch so far); the note names the ring, the phase and the rows running."""
    last: list[tuple[str, int]] = []
    head = sector_note(ring, int(batch.pos.shape[1]))

    def report(phase: str, live: int) -> None:
        if phase == "period" and batch.rows - live > counted[0]:
            bar.advance(batch.rows - live - counted[0])
            counted[0] = batch.rows - live
        if last != [(phase, live)]:
            last[:] = [(phase, live)]
            bar.note(f"{head}; {phase}: {live} rows running")

    return report


# --- random initial ensembles --------------------------------------------------------------------


def ensemble_states(
    ring: Ring, cars: int, samples: int, *, seed: int = 0, weighting: Weighting = "state",
    max_memory: int | None = None,
) -> tuple[State, ...]:
    """The seeded random states of an ensemble: :func:`recurrence.sampler.random_states`, drawn as the
    engine's batch after refusing up front a batch that would not fit in memory.

    Parameters
    ----------
    ring : Ring
    cars : int
        ``0 <= n <= N``.
    samples : int
        How many states, at least 1.
    seed : int
        Seed of the one sampler, :mod:`recurrence.sampler`; the same seed gives the same states
        (those of :func:`recurrence.sampler.random_states`, of the sampled checks and of the figures).
    weighting : {"state", "placement"}
        ``"state"``: uniform over ``S(N, n)`` (docs/model.md); ``"placement"``:
        uniform placement of the ``n`` cars, then uniform waits.
    max_memory : int, optional
        As for :func:`batch_orbits`.

    Raises
    ------
    ModelError
        If ``cars`` or ``samples`` is out of range or ``weighting`` unknown.
    MemoryLimitError
        If the batch would not fit in ``max_memory``.

    Examples
    --------
    >>> from recurrence.model import Ring, format_state
    >>> ring = Ring.uniform(12, 2, vmax=3, t_wait=2)
    >>> [format_state(ring, s) for s in ensemble_states(ring, 5, 2, seed=7)]
    ['[1]00000[1]10101', '[0]10001[1:1]01010']
    >>> from recurrence.sampler import random_states
    >>> ensemble_states(ring, 5, 2, seed=7) == random_states(ring, 5, 2, seed=7)
    True
    """
    batch = _random_batch(ring, cars, samples, seed, weighting, max_memory)
    return tuple(engine.decode(ring, batch))


def _random_batch(
    ring: Ring, cars: int, samples: int, seed: int, weighting: Weighting, max_memory: int | None
) -> engine.Batch:
    """The states of :func:`recurrence.sampler.random_arrays`, after checking the arguments and the memory."""
    check(ring, cars, samples, weighting)
    check_int("seed", seed, minimum=0)
    _check_memory(ring, cars * samples, ring.sites * samples, max_memory)
    return engine.Batch(*random_arrays(ring, cars, samples, seed, weighting=weighting, dtype=engine.cell_dtype(ring)))


def random_ensemble(
    ring: Ring, cars: int, samples: int, *, seed: int = 0, weighting: Weighting = "state",
    max_steps: int | None = None, max_memory: int | None = None, progress: bool | None = False,
) -> EnsembleResult:
    """Exact orbits of ``samples`` seeded random states with ``cars`` cars.

    Parameters
    ----------
    ring, cars, samples, seed, weighting
        As for :func:`ensemble_states`.
    max_steps, max_memory, progress
        As for :func:`batch_orbits`.

    Returns
    -------
    EnsembleResult

    Raises
    ------
    ModelError
        For parameters out of range or a batch that would not fit in memory.

    References
    ----------
    docs/model.md, "Orbits, averages": the ``"state"`` weighting samples ``S(N, n)``
    uniformly, as the paper's ensemble averages weigh it.

    Examples
    --------
    >>> from recurrence.model import Ring
    >>> res = random_ensemble(Ring.uniform(30, 3, vmax=3, t_wait=2), 9, 4, seed=3)
    >>> res.speeds, res.theorem, res.regime
    ({Fraction(10, 9): 4}, Fraction(10, 9), 'b2')
    """
    _check_steps(max_steps)
    check(ring, cars, samples, weighting)
    _check_period_bound(ring, cars, max_steps)
    batch = _random_batch(ring, cars, samples, seed, weighting, max_memory)
    initial = engine.decode(ring, batch)
    with _progress_bar(progress, len(initial)) as bar:
        rows = _run(ring, batch, initial, max_steps, bar)
    return EnsembleResult(ring, cars, tuple(rows), max_steps, seed, weighting)


def states_ensemble(
    ring: Ring, states: Sequence[State], *, max_steps: int | None = None,
    max_memory: int | None = None, progress: bool | None = False,
) -> EnsembleResult:
    """Exact orbits of a given list of states (all with the same number of cars).

    Parameters
    ----------
    ring : Ring
    states : sequence of State
        The initial states, e.g. from :func:`parse_states`.
    max_steps, max_memory, progress
        As for :func:`batch_orbits`.

    Returns
    -------
    EnsembleResult
        With ``seed`` and ``weighting`` ``None``.

    Raises
    ------
    ModelError
        If the list is empty, the car numbers differ or a state does not fit.

    Examples
    --------
    >>> from recurrence.model import Ring, parse_state
    >>> ring = Ring.uniform(12, 2, vmax=3, t_wait=2)
    >>> res = states_ensemble(ring, [parse_state(ring, "[0]01110[1:1]00101"),
    ...                              parse_state(ring, "[1]11111[0]00000")])
    >>> res.speeds, res.transient
    ({Fraction(2, 3): 2}, Spread(min=2, median=Fraction(11, 2), max=9, mean=Fraction(11, 2)))
    """
    _validate(ring, states)
    if not states:
        raise ModelError("the list of states is empty")
    counts = sorted({s.n_cars for s in states})
    if len(counts) > 1:
        raise ModelError(f"the states have different numbers of cars: {counts}")
    rows = batch_orbits(ring, states, max_steps=max_steps, max_memory=max_memory,
                        progress=progress)
    return EnsembleResult(ring, counts[0], rows, max_steps)


# --- finite-size scans ---------------------------------------------------------------------------


def finite_size_scan(
    sizes: Iterable[int], *, spacing: int, vmax: int, t_wait: int, density: Fraction,
    samples: int, seed: int = 0, weighting: Weighting = "state",
    max_steps: int | None = None, max_memory: int | None = None, progress: bool | None = False,
    rule: str = "tollbooth",
) -> tuple[EnsembleResult, ...]:
    """Random ensembles on uniform rings of growing ``N`` at fixed ``d_booth``, ``V_max``,
    ``t_wait`` and ``ρ``: how ``⟨V⟩`` approaches Theorem 1 and how ``μ``, ``λ`` grow with ``N``.

    Parameters
    ----------
    sizes : iterable of int
        The ring sizes ``N``, each a multiple of ``spacing`` with ``ρN`` an integer;
        all are checked before any is run.
    spacing : int
        ``L = 1/d_booth``: size ``N`` gets ``N/L`` uniform booths.
    vmax, t_wait : int
        ``V_max`` and ``t_wait``.
    density : Fraction
        ``ρ``; size ``N`` gets ``ρN`` cars.
    samples, seed, weighting, max_steps, max_memory, progress
        As for :func:`random_ensemble`; size ``N`` runs with its own seed derived
        from ``(seed, N)``.
    rule : str
        The rule of every ring (the paper's by default).

    Returns
    -------
    tuple of EnsembleResult
        One per size, in order (see :func:`format_scan`).

    Raises
    ------
    ModelError
        If a size is not a multiple of ``spacing``, ``ρN`` is not an integer, or
        another parameter is out of range.

    References
    ----------
    Theorem 1 of Chau, Xu and Liu is stated in the thermodynamic limit
    ``N → ∞`` at fixed ``d_booth`` and ``ρ``.

    Examples
    --------
    >>> from fractions import Fraction
    >>> scan = finite_size_scan([20, 40], spacing=10, vmax=4, t_wait=2,
    ...                         density=Fraction(1, 5), samples=3)
    >>> [(r.ring.sites, r.cars, r.speeds, r.theorem) for r in scan]
    [(20, 4, {Fraction(5, 3): 3}, Fraction(5, 3)), (40, 8, {Fraction(5, 3): 3}, Fraction(5, 3))]
    """
    out = []
    for ring, cars in _scan_rings(sizes, spacing, vmax, t_wait, density, rule):
        sub_seed = int(np.random.SeedSequence([seed, ring.sites]).generate_state(1)[0])
        out.append(random_ensemble(ring, cars, samples, seed=sub_seed, weighting=weighting,
                                   max_steps=max_steps, max_memory=max_memory, progress=progress))
    return tuple(out)


def _scan_rings(
    sizes: Iterable[int], spacing: int, vmax: int, t_wait: int, density: Fraction, rule: str
) -> list[tuple[Ring, int]]:
    rho = check_fraction("density", density)
    if not 0 <= rho <= 1:
        raise ModelError(f"density must be in [0, 1], got {rho}")
    if isinstance(sizes, str | bytes) or not isinstance(sizes, Iterable):
        raise ModelTypeError(f"sizes must be an iterable of ring sizes, got {show(sizes)}")
    if isinstance(spacing, bool) or not isinstance(spacing, int) or spacing < 1:
        raise ModelError(f"the booth spacing must be a positive integer, got {spacing!r}")
    out = []
    for n_sites in sizes:
        if isinstance(n_sites, bool) or not isinstance(n_sites, int) or n_sites < 1:
            raise ModelError(f"ring sizes must be positive integers, got {n_sites!r}")
        if n_sites % spacing:
            raise ModelError(f"size {n_sites} is not a multiple of the booth spacing {spacing}")
        cars = rho * n_sites
        if cars.denominator != 1:
            raise ModelError(f"density {rho} gives {cars} cars on {n_sites} sites, not an integer")
        out.append((Ring.uniform(n_sites, n_sites // spacing, vmax, t_wait, rule), int(cars)))
    return out


# --- text reports --------------------------------------------------------------------------------


def format_ensemble(result: EnsembleResult, *, witnesses: int = 3) -> str:
    """A plain-text report of an ensemble, Theorem 1 beside it.

    Open rows and rows whose ``⟨V⟩`` differs from Theorem 1 are counted, and up
    to ``witnesses`` of each are shown with their initial state.

    Examples
    --------
    >>> from recurrence.model import Ring
    >>> print(format_ensemble(random_ensemble(Ring.uniform(20, 2, 2, 1), 8, 5, seed=1)))
    ring: N = 20, 2 uniform booths (d_booth = 1/10), V_max = 2, t_wait = 1
    cars: n = 8, rho = 2/5; 5 samples (seed 1, weighting state)
    orbits: 5 closed, 0 open (max steps: none)
    attractor speeds: 5/4 (5)
    <V> over the closed rows: mean 5/4, min 5/4, max 5/4, variance 0
    Theorem 1: 5/4 (regime c4); agrees on 5 of 5 closed rows
    transient mu: min 5, median 7, max 15, mean 44/5
    period lambda: min 2, median 2, max 2, mean 2
    """
    res, ring = result, result.ring
    waits = ring.t_wait if ring.equal_waits else list(ring.waits)
    lines = [f"ring: N = {ring.sites}, {_booth_text(ring)}, V_max = {ring.vmax}, "
             f"t_wait = {waits}" + ("" if ring.rule == "tollbooth" else f", rule {ring.rule}"),
             f"cars: n = {res.cars}, rho = {res.density}; {res.samples} samples"
             + (f" (seed {res.seed}, weighting {res.weighting})" if res.seed is not None else ""),
             f"orbits: {res.closed} closed, {res.open} open (max steps: "
             f"{res.max_steps if res.max_steps is not None else 'none'})",
             "attractor speeds: " + (", ".join(f"{v} ({c})" for v, c in res.speeds.items()) or "-")]
    if res.speed_range is not None:
        lo, hi = res.speed_range
        lines.append(f"<V> over the closed rows: mean {res.mean_speed}, min {lo}, max {hi}, "
                     f"variance {res.speed_variance}")
    p = res.prediction
    if p is None:
        lines.append("Theorem 1: n/a (booths not uniform, or no car)" if ring.rule == "tollbooth"
                     and ring.equal_waits else predictions.describe(ring, res.cars))
    else:
        piece = f" (regime {p.piece})" if p.piece else ""
        lines.append(f"{p.source}: {p.mean_speed}{piece}; agrees on "
                     f"{res.closed - len(res.mismatches)} of {res.closed} closed rows")
    for name, spread in (("transient mu", res.transient), ("period lambda", res.period)):
        if spread is not None:
            lines.append(f"{name}: min {spread.min}, median {spread.median}, max {spread.max}, "
                         f"mean {spread.mean}")
    lines += _witness_lines(ring, "open rows", res.open_rows, witnesses)
    lines += _witness_lines(ring, f"rows disagreeing with {p.source if p else 'Theorem 1'}", res.mismatches,
                            witnesses)
    return "\n".join(lines)


def _booth_text(ring: Ring) -> str:
    if ring.is_uniform:
        return f"{len(ring.booths)} uniform booths (d_booth = {ring.booth_density})"
    shown = ", ".join(map(str, ring.booths[:12])) + (", ..." if len(ring.booths) > 12 else "")
    return f"{len(ring.booths)} booths at [{shown}]"


def _witness_lines(ring: Ring, what: str, rows: Sequence[RowOrbit], limit: int) -> list[str]:
    if not rows:
        return []
    out = [f"{what}: {len(rows)}" + (f"; the first {min(limit, len(rows))}:" if limit else "")]
    for r in rows[:limit]:
        orbit = (f"<V> = {r.mean_speed}, mu = {r.transient}, lambda = {r.period}" if r.closed
                 else f"open after {r.steps} steps")
        out.append(f"  row {r.index} ({orbit}): {format_state(ring, r.initial)}")
    return out


def format_scan(results: Sequence[EnsembleResult]) -> str:
    """A table of a :func:`finite_size_scan`: one line per ``N``.

    Columns: ``N``, ``n``, closed and open rows, the number of distinct
    attractor speeds, the mean ``⟨V⟩`` and its difference from Theorem 1, and
    the spreads of ``μ`` and ``λ``.

    Examples
    --------
    >>> from fractions import Fraction
    >>> scan = finite_size_scan([20, 40], spacing=10, vmax=4, t_wait=2,
    ...                         density=Fraction(1, 5), samples=3)
    >>> print(format_scan(scan))
    finite-size scan: d_booth = 1/10, V_max = 4, t_wait = 2, rho = 1/5; Theorem 1: 5/3
         N      n  closed  open  speeds  mean <V>  - Theorem  mu min/med/max   lambda min/med/max
        20      4       3     0       1       5/3          0  10 / 11 / 12     3 / 3 / 3
        40      8       3     0       1       5/3          0  21 / 26 / 30     3 / 3 / 3
    """
    if not results:
        return "finite-size scan: no sizes"
    first = results[0]
    lines = [f"finite-size scan: d_booth = {first.ring.booth_density}, V_max = {first.ring.vmax}, "
             f"t_wait = {first.ring.t_wait}" + ("" if first.ring.rule == "tollbooth" else f", rule {first.ring.rule}")
             + f", rho = {first.density}; "
             + (f"Theorem 1: {exact(first.theorem) or 'n/a'}" if first.ring.rule == "tollbooth"
                else predictions.describe(first.ring, first.cars)),
             f"{'N':>6}  {'n':>5}  {'closed':>6}  {'open':>4}  {'speeds':>6}  {'mean <V>':>8}  "
             f"{'- Theorem':>9}  {'mu min/med/max':<15}  lambda min/med/max"]
    for r in results:
        diff = r.mean_speed - r.predicted if r.mean_speed is not None and r.predicted is not None \
            else None
        lines.append(f"{r.ring.sites:>6}  {r.cars:>5}  {r.closed:>6}  {r.open:>4}  "
                     f"{len(r.speeds):>6}  {exact(r.mean_speed) or '-':>8}  {exact(diff) or '-':>9}  "
                     f"{_spread_text(r.transient):<15}  {_spread_text(r.period)}")
    return "\n".join(lines)


def _spread_text(s: Spread | None) -> str:
    return "-" if s is None else f"{s.min} / {s.median} / {s.max}"


def parse_states(ring: Ring, text: str, *, source: str = "line") -> tuple[State, ...]:
    """Parse one state per line in the text notation; blank lines and ``#`` comments are skipped.

    Raises
    ------
    ModelError
        Naming ``source`` and the line of the first state that does not parse.

    Examples
    --------
    >>> from recurrence.model import Ring
    >>> ring = Ring(10, (7,), vmax=2, t_wait=0)
    >>> len(parse_states(ring, "# two states\\n1100101[1]00\\n\\n0000000[0]01\\n"))
    2
    >>> parse_states(ring, "1100101[1]00\\n1100101[1]000", source="in.txt")
    Traceback (most recent call last):
    ...
    recurrence.errors.ModelError: in.txt, line 2: the state has 11 sites but the ring has 10
    """
    states = []
    for i, line in enumerate(text.splitlines(), 1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        try:
            states.append(parse_state(ring, line))
        except ModelError as exc:
            raise ModelError(f"{source}, line {i}: {exc}") from None
    return tuple(states)
