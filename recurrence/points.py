"""Exact ring points: the finite-ring speeds drawn over Theorem 1, computed without any plotting library.

A :class:`RingPoint` is one exact ``⟨V⟩`` measured on a finite ring: of an
attractor of an exhaustive analysis (:func:`state_space_points`), of the
attractor reached from a random state (:func:`sampled_points`,
:func:`orbit_points`, :func:`ensemble_points`), or the mean over the whole state
space.  A point *disagrees* with Theorem 1 when its exact ``⟨V⟩`` differs from
:func:`recurrence.theorem.mean_speed` at its exact density (:func:`disagreeing`).

The random states are those of the one sampler, :mod:`recurrence.sampler`:
the sampled points of car count ``n`` with seed ``s`` are the attractors of
``recurrence ensemble --cars n --samples M --seed s`` on the same ring.
:mod:`recurrence.plots` draws these points; this module needs neither
matplotlib nor a display.

References
----------
Theorem 1 and Fig. 1 of Chau, Xu and Liu; docs/model.md.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Literal

from recurrence import ensemble as ens
from recurrence._progress import Progress
from recurrence._resources import memory_limit
from recurrence.ensemble import EnsembleResult, random_ensemble
from recurrence.errors import MemoryLimitError, ModelError, TimeLimitError
from recurrence.exploration import StateSpace, analyze_state_space, check_sectors
from recurrence.indexing import format_bytes, format_count, state_space_exceeds, state_space_size
from recurrence.model import Ring
from recurrence.orbits import Orbit
from recurrence.predictions import formula_speed

__all__ = [
    "KINDS",
    "Kind",
    "RingPoint",
    "Task",
    "diagram_points",
    "diagram_tasks",
    "disagreeing",
    "ensemble_points",
    "orbit_points",
    "plan_ring_points",
    "ring_points",
    "run_tasks",
    "sampled_points",
    "sampled_steps",
    "state_space_points",
    "uniform_ring",
]

Kind = Literal["attractor", "orbit", "ensemble"]
KINDS: tuple[Kind, ...] = ("attractor", "orbit", "ensemble")
"""The kinds of point: an attractor of an exhaustive analysis, the attractor of a random state, the
ensemble mean over ``S(N, n)``."""


@dataclass(frozen=True)
class RingPoint:
    """One exact average speed measured on a finite ring, to be drawn over Theorem 1.

    Attributes
    ----------
    ring : Ring
        The ring measured.
    cars : int
        Number of cars ``n >= 1``.
    mean_speed : Fraction
        The exact ``⟨V⟩``: of one attractor (``kind="attractor"`` or ``"orbit"``)
        or of the whole state space (``kind="ensemble"``).
    kind : {"attractor", "orbit", "ensemble"}
        ``"attractor"``: an attractor of an exhaustive state-space analysis;
        ``"orbit"``: the attractor reached from sampled states;
        ``"ensemble"``: the mean over every state of ``S(N, n)``.
    weight : int
        The attractor's basin size, or how many sampled states reached it
        (``1`` for the ensemble mean).

    Examples
    --------
    >>> from fractions import Fraction as F
    >>> p = RingPoint(Ring.uniform(10, 1, vmax=3, t_wait=0), 4, F(5, 4), "attractor")
    >>> p.density, p.flux, p.theorem, p.agrees
    (Fraction(2, 5), Fraction(1, 2), Fraction(5, 4), True)
    """

    ring: Ring
    cars: int
    mean_speed: Fraction
    kind: Kind
    weight: int = 1

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ModelError(f"unknown point kind {self.kind!r} (use attractor, orbit or ensemble)")
        if not 1 <= self.cars <= self.ring.sites:
            raise ModelError(f"a point needs 1 to {self.ring.sites} cars, got {self.cars}")
        speed: object = self.mean_speed  # callers may hand in an int, or wrongly a float
        if isinstance(speed, int) and not isinstance(speed, bool):
            object.__setattr__(self, "mean_speed", Fraction(speed))
        elif not isinstance(speed, Fraction):
            raise ModelError(f"mean_speed must be an exact Fraction, got {speed!r}")

    @property
    def density(self) -> Fraction:
        """``ρ = n/N``."""
        return Fraction(self.cars, self.ring.sites)

    @property
    def flux(self) -> Fraction:
        """``J = ρ⟨V⟩``."""
        return self.density * self.mean_speed

    @property
    def theorem(self) -> Fraction | None:
        """Theorem 1's ``⟨V⟩`` for the ring's ``V_max``, ``t_wait`` and ``d_booth``.

        ``None`` when ``d_booth`` is not of the form ``1/L`` (no booth, or ``K ∤ N``),
        for another rule than the paper's and for per-booth waits
        (:func:`recurrence.predictions.formula_speed`).  The value is the
        uniform-placement formula even for a non-uniform ring of the same booth
        density, which is what the paper's remark about booth arrangements
        compares against.
        """
        return formula_speed(self.ring, self.cars)

    @property
    def agrees(self) -> bool | None:
        """Whether ``mean_speed`` equals Theorem 1 exactly (``None`` if it does not apply)."""
        theorem = self.theorem
        return None if theorem is None else self.mean_speed == theorem


def disagreeing(points: Iterable[RingPoint]) -> list[RingPoint]:
    """The points whose exact ``⟨V⟩`` differs from Theorem 1 at their density.

    The comparison is between ``Fraction``s, so a difference of ``10^-12`` counts.

    Parameters
    ----------
    points : iterable of RingPoint
        Any points; those Theorem 1 does not apply to (``RingPoint.theorem is None``) are left out.

    Returns
    -------
    list of RingPoint
        The disagreeing points, in input order.

    Examples
    --------
    >>> from fractions import Fraction as F
    >>> ring = Ring.uniform(10, 1, vmax=3, t_wait=0)
    >>> good = RingPoint(ring, 4, F(5, 4), "attractor")
    >>> bad = RingPoint(ring, 4, F(1), "attractor")
    >>> disagreeing([good, bad]) == [bad]
    True

    References
    ----------
    Theorem 1 of the paper (module references).
    """
    return [p for p in points if p.agrees is False]


def orbit_points(orbits: Iterable[Orbit]) -> list[RingPoint]:
    """One point per distinct ``(ring, n, ⟨V⟩)`` among ``orbits``, weighted by how many reached it.

    Parameters
    ----------
    orbits : iterable of Orbit
        From :func:`recurrence.orbits.analyze_orbit`; orbits of an empty ring give no point.

    Returns
    -------
    list of RingPoint
        ``kind="orbit"`` points, in order of first appearance.

    Examples
    --------
    >>> from recurrence.model import parse_state
    >>> from recurrence.orbits import analyze_orbit
    >>> ring = Ring(10, (7,), vmax=2, t_wait=0)
    >>> orbit = analyze_orbit(ring, parse_state(ring, "1100101[1]00"))
    >>> [(p.cars, p.mean_speed, p.kind, p.weight) for p in orbit_points([orbit, orbit])]
    [(5, Fraction(1, 1), 'orbit', 2)]
    """
    counts: dict[tuple[Ring, int, Fraction], int] = {}
    for orbit in orbits:
        speed = orbit.mean_speed
        if speed is None:
            continue
        key = (orbit.ring, orbit.cars, speed)
        counts[key] = counts.get(key, 0) + 1
    return [RingPoint(r, n, v, "orbit", w) for (r, n, v), w in counts.items()]


def state_space_points(space: StateSpace) -> list[RingPoint]:
    """The points of an exhaustive analysis: one per attractor, and the ensemble mean.

    Parameters
    ----------
    space : recurrence.exploration.StateSpace
        The result of :func:`recurrence.exploration.analyze_state_space`.

    Returns
    -------
    list of RingPoint
        One ``"attractor"`` point per distinct attractor speed (its weight the
        total basin size of the attractors with that speed), then the
        ``"ensemble"`` point if the state space has one.

    Examples
    --------
    >>> from recurrence.exploration import analyze_state_space
    >>> space = analyze_state_space(Ring.uniform(10, 1, vmax=3, t_wait=0), 4)
    >>> [(p.kind, p.mean_speed) for p in state_space_points(space)]
    [('attractor', Fraction(5, 4)), ('ensemble', Fraction(5, 4))]
    """
    weights: dict[Fraction, int] = {}
    for a in space.attractors:
        if a.mean_speed is not None:
            weights[a.mean_speed] = weights.get(a.mean_speed, 0) + a.basin_size
    points = [
        RingPoint(space.ring, space.cars, v, "attractor", w) for v, w in sorted(weights.items())
    ]
    if space.ensemble_mean_speed is not None:
        points.append(RingPoint(space.ring, space.cars, space.ensemble_mean_speed, "ensemble"))
    return points


def ensemble_points(results: Iterable[EnsembleResult]) -> list[RingPoint]:
    """One ``"orbit"`` point per distinct attractor speed of each ensemble, weighted by its rows.

    Parameters
    ----------
    results : iterable of recurrence.ensemble.EnsembleResult
        From :func:`recurrence.ensemble.random_ensemble` or
        :func:`~recurrence.ensemble.states_ensemble`; open rows (orbits not closed
        within the step bound) have no exact speed and give no point.

    Returns
    -------
    list of RingPoint
        ``kind="orbit"`` points, weighted by the number of rows that reached each speed.

    Examples
    --------
    >>> from recurrence.ensemble import states_ensemble
    >>> from recurrence.model import parse_state
    >>> ring = Ring.uniform(12, 2, vmax=3, t_wait=2)
    >>> res = states_ensemble(ring, [parse_state(ring, "[0]01110[1:1]00101")])
    >>> [(p.cars, p.mean_speed, p.weight) for p in ensemble_points([res])]
    [(6, Fraction(2, 3), 1)]
    """
    return [RingPoint(r.ring, r.cars, v, "orbit", w) for r in results for v, w in r.speeds.items()]


def sampled_points(
    ring: Ring, cars: Iterable[int], samples: int = 4, seed: int = 0, *, max_steps: int | None = None,
    max_memory: int | None = None,
) -> list[RingPoint]:
    """Points from the exact orbits of ``samples`` uniformly random states per car count.

    The states of car count ``n`` are those of
    :func:`recurrence.ensemble.random_ensemble` ``(ring, n, samples, seed=seed)``,
    drawn uniformly from ``S(N, n)`` by the one sampler
    (:mod:`recurrence.sampler`), so they are the states of
    ``recurrence ensemble --cars n --samples <samples> --seed <seed>``; they are
    evolved together until every orbit closes, and each point is the exact
    ``⟨V⟩`` of an attractor they reach.  This sees only the attractors the
    samples happen to reach; use :func:`ring_points` on small rings for all.

    Parameters
    ----------
    ring : Ring
        The ring.
    cars : iterable of int
        The car counts.
    samples : int
        Random states per car count.
    seed : int
        The seed of every car count's states.
    max_steps : int, optional
        Step limit of the orbits (default :func:`sampled_steps`: ``10^6``, or what
        the ensemble's work budget allows for every car count together); orbits
        not closed within it give no point.
    max_memory : int, optional
        As for :func:`recurrence.ensemble.states_ensemble`.

    Returns
    -------
    list of RingPoint
        ``kind="orbit"`` points, weighted by how many samples reached each speed.

    Raises
    ------
    ModelError
        Before any orbit is run, if the largest car count would not fit in memory
        or in the default step budget.

    Examples
    --------
    >>> ring = Ring.uniform(20, 2, vmax=3, t_wait=0)
    >>> [(p.cars, p.mean_speed, p.weight) for p in sampled_points(ring, [4], samples=2)]
    [(4, Fraction(5, 2), 2)]
    """

    counts = list(cars)
    steps = _check_sampled(ring, counts, samples, max_steps, max_memory)
    return ensemble_points([random_ensemble(ring, n, samples, seed=seed, max_steps=steps, max_memory=max_memory)
                            for n in counts])


def sampled_steps(ring: Ring, cars: Iterable[int], samples: int, max_memory: int | None = None) -> int:
    """The default step limit of :func:`sampled_points`, after checking its whole run up front.

    ``10^6``, or fewer when every sampled state of every car count together would
    exceed :data:`recurrence.ensemble.WORK_BUDGET` car-steps.

    Raises
    ------
    ModelError
        If the largest car count would not fit in memory, or the budget allows fewer
        than :data:`recurrence.ensemble.MIN_DEFAULT_STEPS` steps.

    Examples
    --------
    >>> sampled_steps(Ring.uniform(50, 5, vmax=3, t_wait=2), range(1, 51), 3)
    1000000
    """
    counts = list(cars)
    steps = _check_sampled(ring, counts, samples, None, max_memory)
    return 10**6 if steps is None else steps


def _check_sampled(
    ring: Ring, counts: list[int], samples: int, max_steps: int | None, max_memory: int | None
) -> int | None:
    """The step limit of sampled orbits; refuses up front what the largest car count cannot do."""

    if not counts:
        return max_steps
    largest = max(counts)
    need = ens.ensemble_memory(largest * samples, ring.sites * samples)
    limit = memory_limit(max_memory)
    if need > limit:
        raise MemoryLimitError(f"sampling {samples} states of {largest} cars on {ring.sites} sites needs about "
                               f"{format_bytes(need)} of memory; the limit is {format_bytes(limit)}")
    if max_steps is not None:
        return max_steps
    cars = samples * sum(counts)  # every car of every sampled state, each car count in turn
    steps = min(10**6, ens.WORK_BUDGET // max(1, cars))
    if steps < ens.MIN_DEFAULT_STEPS:
        raise TimeLimitError(f"sampling {samples} states for each of {len(counts):,} car counts on "
                             f"{ring.sites:,} sites moves {format_count(cars)} cars a step: the default budget of "
                             f"{format_count(ens.WORK_BUDGET)} car-steps allows only {steps:,} steps; use fewer "
                             f"or smaller sampled rings, or fewer samples")
    return steps


def ring_points(
    ring: Ring,
    cars: Iterable[int] | None = None,
    *,
    max_states: int = 1_000_000,
    samples: int = 4,
    seed: int = 0,
    max_memory: int | None = None,
) -> list[RingPoint]:
    """Exact points of one ring for every car count: exhaustive where small, else sampled.

    Parameters
    ----------
    ring : Ring
        The ring.
    cars : iterable of int, optional
        The car counts (default ``1 … N``).
    max_states : int
        A car count whose state space ``|S(N, n)|`` is at most this is analysed
        exhaustively (every attractor and the ensemble mean,
        :func:`recurrence.exploration.analyze_state_space`); a larger one is
        sampled (:func:`sampled_points` with ``samples`` states).
    samples, seed : int
        Sampling of the large car counts (:func:`sampled_points`).
    max_memory : int, optional
        The memory limit (default 80% of the memory available); the whole run is
        checked against it before anything is computed (:func:`plan_ring_points`).

    Returns
    -------
    list of RingPoint
        Per car count, the exhaustive points (every attractor and the ensemble
        mean) or the sampled ones.

    Examples
    --------
    >>> ring = Ring.uniform(10, 1, vmax=3, t_wait=0)
    >>> sorted({p.kind for p in ring_points(ring, [2, 5])})
    ['attractor', 'ensemble']
    """

    exhaustive, sampled = plan_ring_points(ring, cars, max_states=max_states, samples=samples,
                                           max_memory=max_memory)
    points: list[RingPoint] = []
    for n in sorted(exhaustive + sampled):
        if n in exhaustive:
            points.extend(state_space_points(analyze_state_space(ring, n, max_memory=max_memory,
                                                                 progress=False)))
        else:
            points.extend(sampled_points(ring, [n], samples, seed, max_memory=max_memory))
    return points


def plan_ring_points(
    ring: Ring, cars: Iterable[int] | None = None, *, max_states: int = 1_000_000, samples: int = 4,
    max_memory: int | None = None,
) -> tuple[list[int], list[int]]:
    """The car counts :func:`ring_points` analyses exhaustively and those it samples, after
    checking the whole run up front.

    Raises
    ------
    recurrence.errors.MemoryLimitError
        If the largest exhaustive sector would not fit (:func:`recurrence.exploration.check_sectors`).
    ModelError
        If the largest sampled car count would not fit in memory or in the default step budget.

    Examples
    --------
    >>> plan_ring_points(Ring.uniform(20, 2, vmax=3, t_wait=0), max_states=10_000)
    ([1, 2, 3, 4, 16, 17, 18, 19, 20], [5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15])
    """
    counts = list(range(1, ring.sites + 1)) if cars is None else list(cars)
    exhaustive = [n for n in counts if not state_space_exceeds(ring, n, max_states)]
    sampled = [n for n in counts if n not in exhaustive]
    check_sectors(ring, exhaustive, max_memory)
    _check_sampled(ring, sampled, samples, None, max_memory)
    return exhaustive, sampled


def uniform_ring(sites: int, booth_density: Fraction, vmax: int, t_wait: int, rule: str = "tollbooth") -> Ring:
    """The uniform ring of ``sites`` sites with ``d_booth · N`` evenly spaced booths.

    Parameters
    ----------
    sites : int
        ``N``, a multiple of ``L = 1/d_booth``.
    booth_density : Fraction
        ``d_booth``.
    vmax, t_wait : int
        ``V_max`` and ``t_wait``.
    rule : str
        The rule ``T`` of the ring (the paper's by default).

    Returns
    -------
    Ring
        ``Ring.uniform(N, d_booth N, V_max, t_wait, rule)``: booths at ``0, L, 2L, …``.

    Raises
    ------
    ModelError
        If ``d_booth · N`` is not a positive integer.

    Examples
    --------
    >>> uniform_ring(20, Fraction(1, 10), vmax=3, t_wait=2).booths
    (0, 10)
    """
    d = Fraction(booth_density)
    booths = sites * d
    if booths.denominator != 1 or booths < 1:
        raise ModelError(f"a ring of {sites} sites cannot have d_booth = {d} "
                         f"(N must be a multiple of {d.denominator})")
    return Ring.uniform(sites, int(booths), vmax, t_wait, rule)


def diagram_points(
    vmax: int, t_wait: int, booth_density: Fraction, *, sites: Sequence[int] | None = None,
    sample_sites: Sequence[int] = (), samples: int = 3, seed: int = 0, max_states: int = 1_000_000,
    max_memory: int | None = None, progress: bool | None = False, rule: str = "tollbooth",
) -> list[RingPoint]:
    """The exact points of a fundamental diagram: uniform rings analysed exhaustively and sampled.

    For every size in ``sites`` (default ``L`` and ``2L``, ``L = 1/d_booth``),
    :func:`ring_points` of its uniform ring (every attractor and the ensemble mean
    where ``|S(N, n)| <= max_states``, else sampled); for every size in
    ``sample_sites``, :func:`sampled_points` of every car count.  The whole run is
    checked before any ring is computed (:func:`diagram_tasks`).

    Parameters
    ----------
    vmax, t_wait : int
        ``V_max`` and ``t_wait``.
    booth_density : Fraction
        ``d_booth = 1/L``.
    sites, sample_sites : sequence of int
        Ring sizes, multiples of ``L``.
    samples, seed, max_states, max_memory
        As for :func:`ring_points`.
    progress : bool or None
        A progress bar over the states analysed (``None``: only on a terminal).
    rule : str
        The rule ``T`` of the rings (the paper's by default).

    Returns
    -------
    list of RingPoint

    Raises
    ------
    ModelError
        Before anything is computed, for a size that is not a multiple of ``L`` or a run
        that would not fit in memory or in the default step budget.

    Examples
    --------
    >>> points = diagram_points(3, 0, Fraction(1, 10), sites=[10])
    >>> len(points), disagreeing(points)
    (20, [])
    """
    tasks = diagram_tasks(vmax, t_wait, booth_density, sites=sites, sample_sites=sample_sites, samples=samples,
                          max_states=max_states, max_memory=max_memory, rule=rule)
    with Progress(sum(t.weight for t in tasks), "states", progress) as bar:
        return run_tasks(tasks, samples=samples, seed=seed, max_memory=max_memory, bar=bar)


@dataclass(frozen=True)
class Task:
    """One car count of one ring of a diagram: analysed exhaustively, or sampled within ``steps`` steps.

    ``weight`` is its share of the work for a progress bar: ``|S(N, n)|`` for an exhaustive
    analysis (whose cost grows with it), the number of samples for a sampled one.
    """

    ring: Ring
    cars: int
    steps: int | None
    weight: int

    @property
    def exhaustive(self) -> bool:
        return self.steps is None


def diagram_tasks(
    vmax: int, t_wait: int, booth_density: Fraction, *, sites: Sequence[int] | None = None,
    sample_sites: Sequence[int] = (), samples: int = 3, max_states: int = 1_000_000,
    max_memory: int | None = None, rule: str = "tollbooth",
) -> list[Task]:
    """The work of :func:`diagram_points`, in order, after checking all of it up front.

    Examples
    --------
    >>> tasks = diagram_tasks(3, 2, Fraction(1, 10), sample_sites=[50])
    >>> [t.ring.sites for t in tasks].count(50), tasks[-1].steps, tasks[0].weight
    (50, 1000000, 12)
    """

    d = Fraction(booth_density)
    sizes = (d.denominator, 2 * d.denominator) if sites is None else tuple(sites)
    exhaustive_rings = [uniform_ring(n, d, vmax, t_wait, rule) for n in sizes]
    sampled_rings = [uniform_ring(n, d, vmax, t_wait, rule) for n in sample_sites]
    tasks: list[Task] = []
    for ring in exhaustive_rings:
        exhaustive, sampled = plan_ring_points(ring, max_states=max_states, samples=samples, max_memory=max_memory)
        tasks += [Task(ring, n, None, state_space_size(ring, n)) if n in exhaustive else
                  Task(ring, n, sampled_steps(ring, [n], samples, max_memory), samples)  # as ring_points has them
                  for n in sorted(exhaustive + sampled)]
    for ring in sampled_rings:
        steps = sampled_steps(ring, range(1, ring.sites + 1), samples, max_memory)
        tasks += [Task(ring, n, steps, samples) for n in range(1, ring.sites + 1)]
    return tasks


def run_tasks(tasks: Iterable[Task], *, samples: int, seed: int, max_memory: int | None = None,
              bar: Progress | None = None) -> list[RingPoint]:
    """The points of ``tasks`` (from :func:`diagram_tasks`), advancing ``bar`` by each task's weight.

    >>> tasks = diagram_tasks(3, 0, Fraction(1, 10), sites=[10])
    >>> run_tasks(tasks, samples=3, seed=0) == diagram_points(3, 0, Fraction(1, 10), sites=[10])
    True
    """

    points: list[RingPoint] = []
    for t in tasks:
        if t.exhaustive:
            space = analyze_state_space(t.ring, t.cars, max_memory=max_memory, progress=False)
            points += state_space_points(space)
        else:
            points += sampled_points(t.ring, [t.cars], samples, seed, max_steps=t.steps, max_memory=max_memory)
        if bar is not None:
            bar.advance(t.weight)
    return points
