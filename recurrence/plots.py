"""Figures: fundamental diagrams, the paper's Fig. 1, space-time diagrams, image cascades, state graphs.

The paper is Chau, Xu and Liu [1]_.  This is the only module of ``recurrence`` that imports matplotlib; install it
with ``pip install recurrence[plot]``.  ``import recurrence`` never imports it.

Every number drawn is computed exactly first (``Fraction``) and converted to
``float`` only when it is handed to matplotlib.  A ring point *disagrees* with
Theorem 1 when its exact ``⟨V⟩`` differs from
:func:`recurrence.theorem.mean_speed` at its exact density; such points are
drawn circled in red and listed by :func:`disagreeing`.

Every drawing function returns a :class:`matplotlib.figure.Figure` and takes an
optional ``ax`` to draw into an existing Axes instead.  The module builds
figures with :class:`~matplotlib.figure.Figure` directly, never through pyplot,
so it holds no global figure state and works on any backend (the CLI and the
tests use Agg).

References
----------
.. [1] H. F. Chau, H. Xu and L.-G. Liu, "Exactly solvable single lane highway
   traffic model with tollbooths", Theorem 1 and Fig. 1.
"""

from __future__ import annotations

import math
import random
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import LineCollection
from matplotlib.colors import BoundaryNorm, ListedColormap
from matplotlib.figure import Figure

from recurrence._resources import memory_limit
from recurrence.indexing import draw_booth_cars, format_bytes, format_count, format_log2, state_space_log2
from recurrence.model import ModelError, Ring, State, step
from recurrence.orbits import Orbit
from recurrence.predictions import formula_speed
from recurrence.theorem import critical_densities, mean_speed, regimes, theorem_case

if TYPE_CHECKING:
    from recurrence.ensemble import EnsembleResult
    from recurrence.statespace import StateSpace

__all__ = [
    "FIG1_PARAMETERS",
    "RingPoint",
    "basins",
    "disagreeing",
    "ensemble_points",
    "figure1",
    "fundamental_diagram",
    "image_cascade",
    "orbit_points",
    "plan_ring_points",
    "random_state",
    "ring_points",
    "sampled_points",
    "sampled_steps",
    "spacetime",
    "state_space_points",
    "uniform_ring",
]

Kind = Literal["attractor", "orbit", "ensemble"]
Quantity = Literal["speed", "flux", "both"]

FIG1_PARAMETERS: tuple[tuple[int, Fraction, int], ...] = (
    (0, Fraction(1, 10), 3),
    (2, Fraction(1, 10), 3),
    (2, Fraction(1, 10), 4),
)
"""``(t_wait, d_booth, V_max)`` of the three panels of the paper's Fig. 1, cases (a), (b), (c)."""

_DISAGREE_COLOR = "#d62728"
_CURVE_COLOR = "0.15"
_KIND_MARKER: dict[str, str] = {"attractor": "o", "orbit": "^", "ensemble": "D"}
_KIND_TEXT: dict[str, str] = {
    "attractor": "every attractor",
    "orbit": "attractors of random states",
    "ensemble": "ensemble mean over S(N, n)",
}


# --- exact ring points -------------------------------------------------------------------------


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
        if self.kind not in _KIND_MARKER:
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
    space : recurrence.statespace.StateSpace
        The result of :func:`recurrence.statespace.analyze_state_space`.

    Returns
    -------
    list of RingPoint
        One ``"attractor"`` point per distinct attractor speed (its weight the
        total basin size of the attractors with that speed), then the
        ``"ensemble"`` point if the state space has one.

    Examples
    --------
    >>> from recurrence.statespace import analyze_state_space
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


def random_state(ring: Ring, cars: int, rng: random.Random) -> State:
    """A state drawn uniformly from ``S(N, n)`` (every wait value of every booth car counted).

    The number ``j`` of cars on booths is drawn with weight
    ``C(K, j) C(N-K, n-j) (t_wait+1)^j``, then the sites and the waits
    uniformly, so every state of ``S(N, n)`` is equally likely.

    Parameters
    ----------
    ring : Ring
        The ring.
    cars : int
        ``0 <= n <= N``.
    rng : random.Random
        The generator; the same seed gives the same state.

    Returns
    -------
    State

    Raises
    ------
    ModelError
        If ``n`` is out of range.

    Examples
    --------
    >>> ring = Ring.uniform(12, 2, vmax=3, t_wait=2)
    >>> s = random_state(ring, 6, random.Random(1))
    >>> s.n_cars, len(s.cells)
    (6, 12)
    """
    n_sites, booths = ring.sites, list(ring.booths)
    if not 0 <= cars <= n_sites:
        raise ModelError(f"cannot place {cars} cars on {n_sites} sites")
    k = len(booths)
    if not ring.equal_waits:
        raise ModelError("random states need one t_wait for every booth")
    if state_space_log2(ring, cars) > 52:  # float weights would be inexact or overflow: draw exactly
        j = draw_booth_cars(ring, cars, rng.randrange)
    else:
        weights = [
            math.comb(k, j) * math.comb(n_sites - k, cars - j) * (ring.t_wait + 1) ** j
            for j in range(min(k, cars) + 1)
        ]
        j = rng.choices(range(len(weights)), weights=weights)[0]
    plain = [x for x in range(n_sites) if x not in ring.booth_set]
    on_booths = rng.sample(booths, j)
    sites = on_booths + rng.sample(plain, cars - j)
    waits = {x: rng.randint(0, ring.t_wait) for x in on_booths}
    return State.from_cars(n_sites, sites, waits)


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

    The states are drawn by :func:`random_state` (seeded, uniform over
    ``S(N, n)``) and evolved together until every orbit closes
    (:func:`recurrence.ensemble.states_ensemble`); each point is the exact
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
        Seed of the :class:`random.Random` that draws all the states.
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
    from recurrence.ensemble import states_ensemble

    counts = list(cars)
    steps = _check_sampled(ring, counts, samples, max_steps, max_memory)
    rng = random.Random(seed)
    results = []
    for n in counts:
        states = [random_state(ring, n, rng) for _ in range(samples)]
        results.append(states_ensemble(ring, states, max_steps=steps, max_memory=max_memory))
    return ensemble_points(results)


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
    from recurrence import ensemble as ens

    if not counts:
        return max_steps
    largest = max(counts)
    need = ens.estimate_memory(largest * samples, ring.sites * samples)
    limit = memory_limit(max_memory)
    if need > limit:
        raise ModelError(f"sampling {samples} states of {largest} cars on {ring.sites} sites needs about "
                         f"{format_bytes(need)} of memory; the limit is {format_bytes(limit)}")
    if max_steps is not None:
        return max_steps
    cars = samples * sum(counts)  # every car of every sampled state, each car count in turn
    steps = min(10**6, ens.WORK_BUDGET // max(1, cars))
    if steps < ens.MIN_DEFAULT_STEPS:
        raise ModelError(f"sampling {samples} states for each of {len(counts):,} car counts on {ring.sites:,} "
                         f"sites moves {format_count(cars)} cars a step: the default budget of "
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
        :func:`recurrence.statespace.analyze_state_space`); a larger one is
        sampled (:func:`sampled_points` with ``samples`` states).
    samples, seed : int
        Sampling of the large car counts.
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
    from recurrence.statespace import analyze_state_space

    exhaustive, sampled = plan_ring_points(ring, cars, max_states=max_states, samples=samples,
                                           max_memory=max_memory)
    points: list[RingPoint] = []
    for n in sorted(exhaustive + sampled):
        if n in exhaustive:
            points.extend(state_space_points(analyze_state_space(ring, n, max_memory=max_memory,
                                                                 progress=False)))
        else:
            points.extend(sampled_points(ring, [n], samples, seed + n, max_memory=max_memory))
    return points


def plan_ring_points(
    ring: Ring, cars: Iterable[int] | None = None, *, max_states: int = 1_000_000, samples: int = 4,
    max_memory: int | None = None,
) -> tuple[list[int], list[int]]:
    """The car counts :func:`ring_points` analyses exhaustively and those it samples, after
    checking the whole run up front.

    Raises
    ------
    recurrence.statespace.MemoryLimitError
        If the largest exhaustive sector would not fit (:func:`recurrence.statespace.check_sectors`).
    ModelError
        If the largest sampled car count would not fit in memory or in the default step budget.

    Examples
    --------
    >>> plan_ring_points(Ring.uniform(20, 2, vmax=3, t_wait=0), max_states=10_000)
    ([1, 2, 3, 4, 16, 17, 18, 19, 20], [5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15])
    """
    from recurrence.indexing import state_space_exceeds
    from recurrence.statespace import check_sectors

    counts = list(range(1, ring.sites + 1)) if cars is None else list(cars)
    exhaustive = [n for n in counts if not state_space_exceeds(ring, n, max_states)]
    sampled = [n for n in counts if n not in exhaustive]
    check_sectors(ring, exhaustive, max_memory)
    _check_sampled(ring, sampled, samples, None, max_memory)
    return exhaustive, sampled


# --- fundamental diagram -----------------------------------------------------------------------


def _check_curve_parameters(vmax: int, t_wait: int, booth_density: Fraction) -> Fraction:
    d = Fraction(booth_density)
    theorem_case(vmax, t_wait, d)  # validates
    return d


def _curve(vmax: int, t_wait: int, d: Fraction, resolution: int) -> list[Fraction]:
    """Exact densities at which to evaluate the curve: a grid plus every transition."""
    grid = {Fraction(k, resolution) for k in range(1, resolution)}
    for r in regimes(vmax, t_wait, d):
        if 0 < r.upper < 1:
            grid.add(r.upper)
    return sorted(grid)


def _value(rho: Fraction, speed: Fraction, quantity: str) -> Fraction:
    return speed if quantity == "speed" else rho * speed


def _transition_names(vmax: int, t_wait: int, d: Fraction) -> list[tuple[str, Fraction]]:
    """Named transitions below ``ρ = 1``: the paper's critical densities (and ``1/2`` in case (a))."""
    names = list(critical_densities(vmax, t_wait, d).items())
    if theorem_case(vmax, t_wait, d) == "a":
        names.append(("1/2", Fraction(1, 2)))
    return sorted(names, key=lambda item: item[1])


def _tex_name(name: str) -> str:
    if name == "1/2":
        return r"$\rho = 1/2$"
    sub = name.removeprefix("rho_")
    return rf"$\rho_{{{sub}}}$"


def _frac_tex(value: Fraction) -> str:
    return str(value.numerator) if value.denominator == 1 else f"{value.numerator}/{value.denominator}"


def _speed_tex(value: Fraction | None) -> str:
    return "-" if value is None else _frac_tex(value)


def _ylabel(quantity: str) -> str:
    if quantity == "speed":
        return r"mean speed $\langle V\rangle$ (sites per timestep)"
    return r"flux $J = \rho\langle V\rangle$ (cars per timestep)"


def _params_tex(vmax: int, t_wait: int, d: Fraction) -> str:
    return (rf"$t_{{\rm wait}} = {t_wait}$, $d_{{\rm booth}} = {_frac_tex(d)}$, "
            rf"$V_{{\max}} = {vmax}$")


def _draw_curve(ax: Axes, vmax: int, t_wait: int, d: Fraction, quantity: str,
                resolution: int) -> float:
    """Draw Theorem 1 on ``ax``; returns the largest value drawn."""
    rhos = _curve(vmax, t_wait, d, resolution)
    values = [_value(r, mean_speed(r, vmax, t_wait, d), quantity) for r in rhos]
    ax.plot([float(r) for r in rhos], [float(v) for v in values], color=_CURVE_COLOR, lw=1.6,
            label="Theorem 1", gid="theorem-curve", zorder=2)
    below_jam = regimes(vmax, t_wait, d)[-2]  # the piece just below ρ = 1
    limit = (Fraction(1) if below_jam.formula == "1" else Fraction(1, t_wait + 1))
    ax.plot([1.0], [float(limit)], marker="o", mfc="white", mec=_CURVE_COLOR, ls="none",
            ms=5, zorder=3, gid="theorem-limit")
    ax.plot([1.0], [0.0], marker="o", color=_CURVE_COLOR, ls="none", ms=5, zorder=3,
            gid="theorem-jam")
    return float(max(values))


def _label_rows(ax: Axes, names: Sequence[tuple[str, Fraction]]) -> list[int]:
    """Rows for the transition labels, greedily, so that no two labels of a row overlap."""
    fig = _figure_of(ax)
    width_pt = ax.get_position().width * fig.get_size_inches()[0] * 72
    char = 5.0 / (width_pt * 1.0)  # data units (x spans about 1) taken by one character
    ends: list[float] = []
    rows = []
    for name, rho in names:
        x = float(rho)
        length = (len("rho_c1 = 1/20") if name != "1/2" else 7) * char
        row = next((i for i, end in enumerate(ends) if end < x), len(ends))
        if row == len(ends):
            ends.append(0.0)
        ends[row] = x + 0.02 + length
        rows.append(row)
    return rows


_ROW_TOP, _ROW_STEP = 0.97, 0.075


def _draw_critical(ax: Axes, names: Sequence[tuple[str, Fraction]], rows: Sequence[int],
                   top: float) -> None:
    """Dotted verticals at the named transitions, labelled in the given rows."""
    for (name, rho), row in zip(names, rows, strict=True):
        x = float(rho)
        ax.axvline(x, color="0.45", ls=":", lw=1.0, zorder=1, gid=f"critical:{name}")
        text = f"{_tex_name(name)} = {_frac_tex(rho)}" if name != "1/2" else _tex_name(name)
        ax.text(x + 0.008, top * (_ROW_TOP - _ROW_STEP * row), text, fontsize=8.5, va="top",
                ha="left", color="0.25", gid=f"critical-label:{name}", zorder=4,
                bbox={"boxstyle": "square,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.85})


def _ring_name(ring: Ring) -> str:
    if ring.booths == tuple(range(0, ring.sites, ring.spacing or ring.sites)):
        return f"N = {ring.sites}"
    return f"N = {ring.sites}, booths at {list(ring.booths)}"


def _point_gid(kind: str, ring: Ring) -> str:
    if _ring_name(ring) == f"N = {ring.sites}":
        return f"points:{kind}:{ring.sites}"
    return f"points:{kind}:{ring.sites}:" + ",".join(map(str, ring.booths))


def _draw_points(ax: Axes, points: Sequence[RingPoint], quantity: str, vmax: int,
                 t_wait: int, d: Fraction) -> None:
    for p in points:
        r = p.ring
        if (r.vmax, r.t_wait, r.booth_density) != (vmax, t_wait, d):
            raise ModelError(
                f"a point from a ring with V_max = {r.vmax}, t_wait = {r.t_wait}, "
                f"d_booth = {r.booth_density} cannot be drawn over the curve of "
                f"V_max = {vmax}, t_wait = {t_wait}, d_booth = {d}")
    groups: dict[tuple[str, Ring], list[RingPoint]] = {}
    for p in points:
        groups.setdefault((p.kind, p.ring), []).append(p)
    rings = sorted({p.ring for p in points}, key=lambda r: (r.sites, _ring_name(r) != f"N = {r.sites}",
                                                            r.booths))
    palette = ["#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#17becf", "#e377c2"]
    colour = {r: palette[i % len(palette)] for i, r in enumerate(rings)}
    order = {"attractor": 0, "orbit": 1, "ensemble": 2}
    # Larger rings first, so the smaller rings' points (a subset of densities) stay visible on top.
    for (kind, ring), group in sorted(groups.items(),
                                      key=lambda g: (-rings.index(g[0][1]), order[g[0][0]])):
        xs = [float(p.density) for p in group]
        ys = [float(_value(p.density, p.mean_speed, quantity)) for p in group]
        hollow = kind == "ensemble"
        rank = rings.index(ring)
        ax.scatter(xs, ys, marker=_KIND_MARKER[kind], s=30 if hollow else 18,
                   facecolors="none" if hollow else colour[ring], edgecolors=colour[ring],
                   linewidths=1.1, zorder=(5 if hollow else 4) + 0.1 * (len(rings) - rank),
                   label=f"{_ring_name(ring)}: {_KIND_TEXT[kind]}", gid=_point_gid(kind, ring))
    bad = disagreeing(points)
    if bad:
        ax.scatter([float(p.density) for p in bad],
                   [float(_value(p.density, p.mean_speed, quantity)) for p in bad],
                   marker="o", s=110, facecolors="none", edgecolors=_DISAGREE_COLOR,
                   linewidths=1.6, zorder=6, label="differs from Theorem 1 (exactly)",
                   gid="disagreeing")


def _agreement_note(points: Sequence[RingPoint]) -> str | None:
    """How many points equal Theorem 1 exactly, in words (``None`` without points)."""
    if not points:
        return None
    bad = disagreeing(points)
    if not bad:
        return f"all {len(points)} exact ring points equal Theorem 1"
    return f"{len(bad)} of {len(points)} exact ring points differ from Theorem 1 (circled)"


def _note_in_axes(ax: Axes, points: Sequence[RingPoint]) -> None:
    """The agreement note in the lower left, which a decreasing ⟨V⟩(ρ) always leaves free."""
    note = _agreement_note(points)
    if note is not None:
        ax.text(0.03, 0.03, note, transform=ax.transAxes, fontsize=8, ha="left", va="bottom",
                color=_DISAGREE_COLOR if disagreeing(points) else "0.3", gid="agreement-note",
                zorder=7, bbox={"boxstyle": "square,pad=0.15", "fc": "white", "ec": "none",
                                "alpha": 0.85})


def _sorted_legend_entries(axes: Iterable[Axes]) -> tuple[list[Any], list[str]]:
    """The legend entries of ``axes``, each label once, in reading order."""
    entries: dict[str, Any] = {}
    for a in axes:
        for h, label in zip(*a.get_legend_handles_labels(), strict=True):
            entries.setdefault(label, h)
    labels = sorted(entries, key=_legend_order)
    return [entries[k] for k in labels], labels


def _panel(ax: Axes, vmax: int, t_wait: int, d: Fraction, points: Sequence[RingPoint],
           quantity: str, resolution: int) -> None:
    top = _draw_curve(ax, vmax, t_wait, d, quantity, resolution)
    values = [float(_value(p.density, p.mean_speed, quantity)) for p in points]
    names = _transition_names(vmax, t_wait, d)
    rows = _label_rows(ax, names)
    # Headroom: the lowest row of labels stays clear above the highest curve value or point.
    lowest = _ROW_TOP - _ROW_STEP * (max(rows) + 1) - 0.03
    top = max([top, *values]) * 1.04 / lowest
    ax.set_xlim(0, 1.02)
    ax.set_ylim(0, top)
    _draw_critical(ax, names, rows, top)
    _draw_points(ax, points, quantity, vmax, t_wait, d)
    ax.set_xlabel(r"density $\rho = n/N$")
    ax.set_ylabel(_ylabel(quantity))


def fundamental_diagram(
    vmax: int,
    t_wait: int,
    booth_density: Fraction,
    points: Sequence[RingPoint] = (),
    *,
    quantity: Quantity = "both",
    ax: Axes | None = None,
    resolution: int = 1000,
) -> Figure:
    """Theorem 1's ``⟨V⟩(ρ)`` and ``J(ρ)`` with exact finite-ring points over it.

    The curve is the exact formula (Theorem 1, Eqs. (2a)–(2c)) evaluated at the
    densities ``k/resolution`` and at every transition; the paper's critical
    densities (and ``ρ = 1/2`` in case (a)) are dotted verticals labelled with
    their names and exact values; the open circle at ``ρ = 1`` is the limit
    from below, the filled one the jam value ``0``.  Points are coloured by ring
    size, shaped by kind (circle: an attractor of an exhaustive analysis;
    triangle: the attractor of a random state; hollow diamond: the ensemble
    mean), and circled in red when they differ from the curve exactly.

    Parameters
    ----------
    vmax, t_wait : int
        ``V_max`` and ``t_wait``.
    booth_density : Fraction
        ``d_booth = 1/L``.
    points : sequence of RingPoint
        Exact ring points (from :func:`ring_points`, :func:`sampled_points`,
        :func:`state_space_points` or :func:`orbit_points`); their rings must
        have these ``V_max``, ``t_wait`` and ``d_booth``.
    quantity : {"both", "speed", "flux"}
        ``⟨V⟩``, ``J = ρ⟨V⟩``, or both side by side.
    ax : Axes, optional
        Draw into this Axes (``quantity`` must then be ``"speed"`` or ``"flux"``).
    resolution : int
        The density grid of the curve.

    Returns
    -------
    Figure

    Raises
    ------
    ModelError
        For parameters outside Theorem 1, or a point from a ring with other parameters.

    Examples
    --------
    >>> from fractions import Fraction as F
    >>> fig = fundamental_diagram(3, 0, F(1, 10), resolution=50)
    >>> len(fig.axes)
    2
    >>> sorted(ln.get_gid() for ln in fig.axes[0].lines if ln.get_gid().startswith("critical"))
    ['critical:1/2', 'critical:rho_a']

    References
    ----------
    Theorem 1 and Fig. 1 of the paper (module references).
    """
    d = _check_curve_parameters(vmax, t_wait, booth_density)
    quantities = ["speed", "flux"] if quantity == "both" else [quantity]
    if quantity not in ("speed", "flux", "both"):
        raise ModelError(f"unknown quantity {quantity!r} (use speed, flux or both)")
    if ax is not None:
        if quantity == "both":
            raise ModelError("give quantity='speed' or 'flux' when drawing into one Axes")
        fig = _figure_of(ax)
        axes = [ax]
    else:
        fig = Figure(figsize=(5.6 * len(quantities), 5.2), layout="constrained")
        axes = list(fig.subplots(1, len(quantities), squeeze=False)[0])
    for a, q in zip(axes, quantities, strict=True):
        _panel(a, vmax, t_wait, d, points, q, resolution)
    handles, labels = _sorted_legend_entries(axes)
    note = _agreement_note(points)
    if ax is None:  # one legend for the figure, below the panels, so it hides nothing
        legend = fig.legend(handles, labels, loc="outside lower center", ncol=min(3, len(labels)),
                            fontsize=8.5, frameon=False, title=note, title_fontsize=9)
    else:
        legend = ax.legend(handles, labels, loc="best", fontsize=7.5, framealpha=0.9, title=note,
                           title_fontsize=8)
    if disagreeing(points):
        legend.get_title().set_color(_DISAGREE_COLOR)
    case = theorem_case(vmax, t_wait, d)
    if ax is None:
        fig.suptitle(f"Theorem 1, case ({case}): " + _params_tex(vmax, t_wait, d))
    return fig


def _figure_of(ax: Axes) -> Figure:
    fig = ax.get_figure(root=True)
    if not isinstance(fig, Figure):  # pragma: no cover - an Axes always has a figure
        raise ModelError("the Axes has no figure")
    return fig


def figure1(
    *,
    sites: Sequence[int] = (10, 20),
    sample_sites: Sequence[int] = (50,),
    samples: int = 3,
    seed: int = 0,
    max_states: int = 1_000_000,
    resolution: int = 1000,
    zoom: bool = True,
) -> Figure:
    """The paper's Fig. 1 reproduced: ``⟨V⟩`` against ``ρ`` in its three cases, with exact ring points.

    Panels (a), (b), (c) use ``(t_wait, d_booth, V_max) = (0, 1/10, 3)``,
    ``(2, 1/10, 3)`` and ``(2, 1/10, 4)`` (:data:`FIG1_PARAMETERS`).  Over each
    curve: for every ring size in ``sites`` (uniform rings, ``N/10`` booths) and
    every car count, every attractor's exact ``⟨V⟩`` and the ensemble mean
    (:func:`ring_points`); for every size in ``sample_sites``, the attractors
    reached from ``samples`` random states per car count
    (:func:`sampled_points`).  Points that differ from the curve are circled in red.

    Parameters
    ----------
    sites, sample_sites : sequence of int
        Ring sizes (multiples of 10) for exhaustive and sampled points.
    samples, seed, max_states : int
        Passed to :func:`ring_points` / :func:`sampled_points`.
    resolution : int
        The density grid of the curves.
    zoom : bool
        Add an inset to panel (c) magnifying its three close transitions
        ``ρ_c1 < ρ_c2 < ρ_c3``, where the paper's case (c) differs from (b).

    Returns
    -------
    Figure
        Three Axes, one per case (panel (c)'s inset is its child), and one legend below them.

    Examples
    --------
    >>> fig = figure1(sites=(), sample_sites=(), resolution=50)
    >>> [ax.get_title(loc="left")[:3] for ax in fig.axes]
    ['(a)', '(b)', '(c)']

    References
    ----------
    Fig. 1 and Theorem 1 of the paper (module references).
    """
    for t_wait, d, vmax in FIG1_PARAMETERS:  # the whole run is checked before any ring is computed
        for n_sites in sites:
            plan_ring_points(uniform_ring(n_sites, d, vmax, t_wait), max_states=max_states, samples=samples)
        for n_sites in sample_sites:
            sampled_steps(uniform_ring(n_sites, d, vmax, t_wait), range(1, n_sites + 1), samples)
    fig = Figure(figsize=(15, 5.4), layout="constrained")
    axes = list(fig.subplots(1, 3, sharey=False))
    for ax, (t_wait, d, vmax), letter in zip(axes, FIG1_PARAMETERS, "abc", strict=True):
        points: list[RingPoint] = []
        for n_sites in sites:
            points.extend(ring_points(uniform_ring(n_sites, d, vmax, t_wait),
                                      max_states=max_states, samples=samples, seed=seed))
        for n_sites in sample_sites:
            ring = uniform_ring(n_sites, d, vmax, t_wait)
            points.extend(sampled_points(ring, range(1, n_sites + 1), samples, seed))
        _panel(ax, vmax, t_wait, d, points, "speed", resolution)
        _note_in_axes(ax, points)
        ax.set_title(f"({letter}) " + _params_tex(vmax, t_wait, d),
                     loc="left", fontsize=10.5)
        if zoom and letter == "c":
            _zoom_transitions(ax, vmax, t_wait, d, points, resolution)
    handles, labels = _sorted_legend_entries(axes)
    fig.legend(handles, labels, loc="outside lower center", ncol=min(3, max(1, len(labels))),
               fontsize=9, frameon=False)
    fig.suptitle(r"Fig. 1 of Chau, Xu and Liu reproduced: $\langle V\rangle$ against $\rho$ in the "
                 "three cases of Theorem 1, with exact points from finite uniform rings",
                 fontsize=12)
    return fig


def _zoom_transitions(ax: Axes, vmax: int, t_wait: int, d: Fraction, points: Sequence[RingPoint],
                      resolution: int) -> Axes:
    """An inset of ``ax`` (upper right, where ``⟨V⟩`` is low) magnifying the named transitions."""
    names = _transition_names(vmax, t_wait, d)
    lo, hi = float(names[0][1]), float(names[-1][1])
    margin = max(0.25 * (hi - lo), 0.02)
    inset = ax.inset_axes((0.5, 0.45, 0.47, 0.4))
    inset.set_gid("zoom")
    _draw_curve(inset, vmax, t_wait, d, "speed", max(resolution, 4000))
    _draw_points(inset, points, "speed", vmax, t_wait, d)
    for name, rho in names:
        inset.axvline(float(rho), color="0.45", ls=":", lw=1.0, zorder=1, gid=f"zoom-critical:{name}")
    speeds = [mean_speed(Fraction(k, 1000), vmax, t_wait, d)
              for k in range(math.floor((lo - margin) * 1000), math.ceil((hi + margin) * 1000) + 1)
              if k > 0]
    y0, y1 = float(min(speeds)), float(max(speeds))
    pad = 0.15 * (y1 - y0)
    inset.set_xlim(lo - margin, hi + margin)
    inset.set_ylim(y0 - pad, y1 + pad)
    inset.set_xticks([float(r) for _, r in names],
                     labels=[f"{_tex_name(n)}\n{_frac_tex(r)}" for n, r in names], fontsize=7.5)
    inset.tick_params(axis="y", labelsize=7.5)
    inset.set_title("zoom on the transitions", fontsize=8)
    ax.indicate_inset_zoom(inset, edgecolor="0.5")
    return inset


def _legend_order(label: str) -> tuple[int, int, str, int]:
    if label == "Theorem 1":
        return (0, 0, "", 0)
    if label.startswith("differs"):
        return (2, 0, "", 0)
    head, text = label.split(": ", 1)
    sites = int(head.split(",")[0].removeprefix("N = "))
    return (1, sites, head, list(_KIND_TEXT.values()).index(text))


def uniform_ring(sites: int, booth_density: Fraction, vmax: int, t_wait: int) -> Ring:
    """The uniform ring of ``sites`` sites with ``d_booth · N`` evenly spaced booths.

    Parameters
    ----------
    sites : int
        ``N``, a multiple of ``L = 1/d_booth``.
    booth_density : Fraction
        ``d_booth``.
    vmax, t_wait : int
        ``V_max`` and ``t_wait``.

    Returns
    -------
    Ring
        ``Ring.uniform(N, d_booth N, V_max, t_wait)``: booths at ``0, L, 2L, …``.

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
    return Ring.uniform(sites, int(booths), vmax, t_wait)


# --- space-time diagram ------------------------------------------------------------------------


def spacetime(
    orbit: Orbit,
    *,
    periods: int = 1,
    ax: Axes | None = None,
    show_waits: bool | None = None,
    max_cells: int = 1_000_000,
) -> Figure:
    """A space-time diagram of an orbit: cars as squares coloured by speed, time downwards.

    Row ``t`` shows the state ``T^t(initial)``; each car is coloured by the
    speed it moves in the step from that row to the next.  Booth columns are
    shaded and marked "booth" on top, a car that must still wait ``c > 0``
    carries the number ``c`` (when the squares are large enough to read), and a
    dashed line marks the first cycle state ``t = μ``.

    Parameters
    ----------
    orbit : Orbit
        From :func:`recurrence.orbits.analyze_orbit`.
    periods : int
        How many periods of the cycle to show after the transient (``>= 1``).
    ax : Axes, optional
        Draw into this Axes.
    show_waits : bool, optional
        Write the waits into the squares (default: when at most 40 sites).
    max_cells : int
        Refuse diagrams of more than this many sites × timesteps (they would
        draw for minutes and show nothing readable).

    Returns
    -------
    Figure

    Raises
    ------
    ModelError
        If ``periods < 1`` or the diagram has more than ``max_cells`` cells.

    Examples
    --------
    >>> from recurrence.model import parse_state
    >>> from recurrence.orbits import analyze_orbit
    >>> ring = Ring.uniform(12, 2, vmax=3, t_wait=2)
    >>> orbit = analyze_orbit(ring, parse_state(ring, "[0]01110[1:1]00101"))
    >>> fig = spacetime(orbit, periods=2)
    >>> fig.axes[0].get_ylabel()
    'time $t$ (timesteps)'

    References
    ----------
    The worked examples of the model; the queues behind booths of the paper's Lemma 2 and Prop. 4.
    """
    if periods < 1:
        raise ModelError(f"periods must be at least 1, got {periods}")
    ring = orbit.ring
    rows = orbit.transient + orbit.period * periods
    if rows * ring.sites > max_cells:
        raise ModelError(f"the diagram would have {rows} timesteps × {ring.sites} sites, more than "
                         f"{max_cells:,} cells (transient {orbit.transient}, period {orbit.period}); "
                         f"use fewer periods or a smaller ring")
    states, speeds = [], []
    s = orbit.initial
    for _ in range(rows):
        r = step(ring, s)
        states.append(s)
        speeds.append(dict(zip(s.cars, r.speeds, strict=True)))
        s = r.state
    own = ax is None
    if ax is None:
        cell = min(0.3, 11.0 / ring.sites, 13.0 / rows)  # inches per site and per timestep
        fig = Figure(figsize=(max(5.5, cell * ring.sites + 2.6), cell * rows + 2.0),
                     layout="constrained")
        ax = fig.add_subplot()
    else:
        fig = _figure_of(ax)
    cmap = ListedColormap(_speed_colours(ring.vmax))
    norm = BoundaryNorm(np.arange(-0.5, ring.vmax + 1.5), cmap.N)
    for b in ring.booths:
        ax.axvspan(b - 0.5, b + 0.5, color="#fde9b8", zorder=0, gid=f"booth:{b}")
    xs = [x for t, st in enumerate(states) for x in st.cars]
    ts = [t for t, st in enumerate(states) for _ in st.cars]
    vs = [speeds[t][x] for t, st in enumerate(states) for x in st.cars]
    if own:
        cell_pt = cell * 72
    else:
        pos = ax.get_position()
        cell_pt = min(pos.width * fig.get_size_inches()[0] * 72 / ring.sites,
                      pos.height * fig.get_size_inches()[1] * 72 / rows)
    marks = ax.scatter(xs, ts, c=vs, cmap=cmap, norm=norm, marker="s",
                       s=max(4.0, (0.72 * cell_pt) ** 2), edgecolors="0.2", linewidths=0.4,
                       zorder=3, gid="cars")
    if show_waits is None:
        show_waits = ring.sites <= 40 and rows <= 60
    if show_waits:
        for t, st in enumerate(states):
            for x in st.cars:
                if st.cells[x] > 0:
                    ax.text(x, t, str(st.cells[x]), ha="center", va="center", fontsize=6.5,
                            color="white", zorder=4, gid="wait")
    ax.axhline(orbit.transient - 0.5, color="#d62728", ls="--", lw=1.2, zorder=2, gid="cycle-start")
    ax.text(1.01, orbit.transient - 0.5, f"cycle\nstarts\n$t = \\mu = {orbit.transient}$",
            transform=ax.get_yaxis_transform(), va="center", ha="left", fontsize=8,
            color="#d62728", clip_on=False)
    ax.set_xlim(-0.5, ring.sites - 0.5)
    ax.set_ylim(rows - 0.5, -0.5)
    if own:
        ax.set_aspect("equal")
    ax.set_xlabel("site $x$ (cars move to the right)")
    ax.set_ylabel("time $t$ (timesteps)")
    ax.xaxis.set_major_locator(_integer_locator())
    ax.yaxis.set_major_locator(_integer_locator())
    top = ax.secondary_xaxis("top")
    top.set_xticks(list(ring.booths), labels=["booth"] * len(ring.booths), fontsize=7.5)
    speed = orbit.mean_speed
    ax.set_title(
        rf"$N = {ring.sites}$, booths at {list(ring.booths)}, $V_{{\max}} = {ring.vmax}$, "
        rf"$t_{{\rm wait}} = {ring.t_wait}$, $n = {orbit.cars}$: "
        rf"$\mu = {orbit.transient}$, $\lambda = {orbit.period}$, "
        rf"$\langle V\rangle = {_speed_tex(speed)}$",
        fontsize=9.5)
    bar = fig.colorbar(marks, ax=ax, ticks=range(ring.vmax + 1), orientation="horizontal",
                       location="bottom", shrink=0.5, aspect=40, pad=0.01)
    bar.set_label("car colour: speed $v$ in the step to the next row (sites per timestep)",
                  fontsize=8.5)
    return fig


def _speed_colours(vmax: int) -> list[str]:
    """Stopped red through slow orange and yellow to fast blue, one colour per speed ``0 … V_max``."""
    stops = ["#b2182b", "#ef8a62", "#f6d155", "#67a9cf", "#2166ac"]
    if vmax <= 4:
        return [stops[round(i)] for i in np.linspace(0, 4, vmax + 1)]
    from matplotlib import colormaps

    cmap = colormaps["RdYlBu"]  # the same red-to-blue order, finer
    return [_hex(cmap(0.02 + 0.96 * i / vmax)) for i in range(vmax + 1)]


def _hex(rgba: tuple[float, float, float, float]) -> str:
    return "#" + "".join(f"{round(255 * c):02x}" for c in rgba[:3])


def _integer_locator() -> Any:
    from matplotlib.ticker import MaxNLocator

    return MaxNLocator(integer=True, nbins="auto")


# --- image cascade -----------------------------------------------------------------------------


def image_cascade(spaces: Sequence[StateSpace], *, ax: Axes | None = None) -> Figure:
    """The image cascade ``|T^k(S(N, n))|`` against ``k`` on a log scale, one line per car count.

    Each line starts at ``|S(N, n)|`` (``k = 0``) and ends where the images stop
    shrinking, at the number of recurrent states (marked with a star).

    Parameters
    ----------
    spaces : sequence of StateSpace
        Results of :func:`recurrence.statespace.analyze_state_space`, usually
        of one ring for several car counts.
    ax : Axes, optional
        Draw into this Axes.

    Returns
    -------
    Figure

    Examples
    --------
    >>> from recurrence.statespace import analyze_state_space
    >>> ring = Ring.uniform(6, 1, vmax=2, t_wait=1)
    >>> fig = image_cascade([analyze_state_space(ring, n) for n in (2, 3)])
    >>> fig.axes[0].get_yscale()
    'log'

    References
    ----------
    The recurrent states of the paper's Lemmas 2 and 3 are ``∩_k T^k(S)``.
    """
    if not spaces:
        raise ModelError("give at least one state space")
    if ax is None:
        fig = Figure(figsize=(7, 4.6), layout="constrained")
        ax = fig.add_subplot()
    else:
        fig = _figure_of(ax)
    from matplotlib import colormaps

    ordered = sorted(spaces, key=lambda s: (s.ring.sites, s.cars))
    cmap = colormaps["viridis"]
    for i, space in enumerate(ordered):
        ks = list(range(len(space.image_sizes)))
        label = (rf"$n = {space.cars}$ ($\rho = {_frac_tex(Fraction(space.cars, space.ring.sites))}$):"
                 f" {space.size} states, {space.recurrent} recurrent")
        if len({s.ring for s in spaces}) > 1:
            label = f"N = {space.ring.sites}, " + label
        # Colour runs with the density (viridis, dark = sparse), so that many lines stay apart.
        colour = cmap(0.9 * i / max(1, len(ordered) - 1))
        (line,) = ax.plot(ks, space.image_sizes, marker="o", ms=3.5, lw=1.3, label=label,
                          color=colour, gid=f"cascade:{space.ring.sites}:{space.cars}")
        ax.plot([ks[-1]], [space.image_sizes[-1]], marker="*", ms=10, color=line.get_color(),
                ls="none", zorder=4)
    ax.set_yscale("log")
    _plain_log_labels(ax, [v for sp in spaces for v in sp.image_sizes])
    ax.set_xlabel(r"$k$ (applications of $T$)")
    ax.set_ylabel(r"$|T^k(S(N, n))|$ (states)")
    ax.xaxis.set_major_locator(_integer_locator())
    ring = spaces[0].ring
    ax.set_title(rf"Image cascade: $N = {ring.sites}$, booths at {list(ring.booths)}, "
                 rf"$V_{{\max}} = {ring.vmax}$, $t_{{\rm wait}} = {ring.t_wait}$"
                 "\n(star: recurrent states, where the images stop shrinking)", fontsize=10)
    ax.grid(True, which="major", alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    return fig


def _plain_log_labels(ax: Axes, values: Sequence[int]) -> None:
    """Plain integer tick labels on a log axis (minor ones too when it spans little)."""
    from matplotlib.ticker import FuncFormatter, NullFormatter

    plain = FuncFormatter(lambda v, _pos: f"{v:,.0f}")
    ax.yaxis.set_major_formatter(plain)
    narrow = max(values) <= 30 * min(values)
    ax.yaxis.set_minor_formatter(plain if narrow else NullFormatter())


# --- basins ------------------------------------------------------------------------------------

_RECURRENT_COLOUR = "#e6550d"
_TRANSIENT_COLOUR = "#6baed6"


def _radial_layout(graph: Any, nodes: Sequence[str]) -> tuple[dict[str, tuple[float, float]], float]:
    """A sunburst layout of one basin: the cycle on an inner circle, trees radiating outward.

    Each node gets an angular sector proportional to the leaves under it; depth
    ``k`` (steps to the cycle) sits at radius ``r0 + k``.  Returns the positions
    and the outer radius.
    """
    node_set = set(nodes)
    cycle_start = next(v for v in nodes if graph.nodes[v]["recurrent"])
    cycle = [cycle_start]
    while True:
        nxt = next(iter(graph.successors(cycle[-1])))
        if nxt == cycle_start:
            break
        cycle.append(nxt)
    cycle_set = set(cycle)

    def children(v: str) -> list[str]:
        return sorted(u for u in graph.predecessors(v) if u in node_set and u not in cycle_set)

    leaves: dict[str, int] = {}

    def count(v: str) -> int:
        stack, order = [v], []
        while stack:
            u = stack.pop()
            order.append(u)
            stack.extend(children(u))
        for u in reversed(order):
            kids = children(u)
            leaves[u] = sum(leaves[k] for k in kids) if kids else 1
        return leaves[v]

    r0 = 0.0 if len(cycle) == 1 else max(0.8, len(cycle) / (2 * math.pi) * 0.9)
    weights = [sum(count(k) for k in children(c)) or 1 for c in cycle]
    total = sum(weights)
    pos: dict[str, tuple[float, float]] = {}
    depth_max = 0
    start = math.pi / 2
    for c, w in zip(cycle, weights, strict=True):
        span = 2 * math.pi * w / total
        centre = start + span / 2
        pos[c] = (r0 * math.cos(centre), r0 * math.sin(centre))
        stack: list[tuple[str, float, float, int]] = [(c, start, span, 0)]
        while stack:
            v, lo, width, depth = stack.pop()
            depth_max = max(depth_max, depth)
            kids = children(v)
            n_leaves = sum(leaves[k] for k in kids)
            a = lo
            for k in kids:
                kw = width * leaves[k] / n_leaves
                ang, rad = a + kw / 2, r0 + depth + 1
                pos[k] = (rad * math.cos(ang), rad * math.sin(ang))
                stack.append((k, a, kw, depth + 1))
                a += kw
        start += span
    return pos, r0 + depth_max


def basins(
    ring: Ring,
    cars: int,
    *,
    part: str | int = "all",
    ax: Axes | None = None,
    labels: bool | None = None,
    max_states: int = 3000,
) -> Figure:
    """The state graph of a tiny ring drawn basin by basin: each attractor's cycle and its trees.

    Every state is a node with an arrow to its image ``T(s)``.  Each basin is
    drawn as a sunburst: the attractor's cycle on an inner circle (orange,
    ringed), the transient trees radiating outward with depth = steps to the
    cycle (blue), and the Garden-of-Eden states, which have no preimage, as
    white squares (the trees' leaves).

    Parameters
    ----------
    ring : Ring
        A tiny ring.
    cars : int
        Number of cars.
    part : "all", "recurrent" or int
        Draw every state, only the recurrent ones, or only the basin of that attractor index.
    ax : Axes, optional
        Draw into this Axes.
    labels : bool, optional
        Write each state's text notation beside it (default: at most 30 states).
    max_states : int
        Refuse larger graphs, which are no longer readable.

    Returns
    -------
    Figure

    Raises
    ------
    ModelError
        If the graph has more than ``max_states`` states.

    Examples
    --------
    >>> fig = basins(Ring.uniform(5, 1, vmax=2, t_wait=1), 2)
    >>> fig.axes[0].get_title().startswith("State graph")
    True

    References
    ----------
    The recurrent states of the paper's Lemmas 2 and 3; Garden-of-Eden states are ``S \\ T(S)``.
    """
    from recurrence.indexing import state_space_exceeds
    from recurrence.statespace import analyze_state_space, state_graph

    if state_space_exceeds(ring, cars, max_states):
        raise ModelError(f"the state space has {format_log2(state_space_log2(ring, cars))} states, too "
                         f"many to draw (at most {max_states}); use a smaller ring or fewer cars")
    space = analyze_state_space(ring, cars, progress=False)
    graph = state_graph(ring, cars, part=part)
    by_attractor: dict[int, list[str]] = {}
    for v, data in graph.nodes(data=True):
        by_attractor.setdefault(int(data["attractor"]), []).append(v)
    layouts = {i: _radial_layout(graph, sorted(nodes)) for i, nodes in by_attractor.items()}
    # Shelf packing: basins left to right, wrapping into rows of about the same total width.
    gap = 1.4
    widths = {i: 2 * max(r, 0.6) + gap for i, (_, r) in layouts.items()}
    row_limit = max(max(widths.values()), 1.8 * math.sqrt(sum(w * w for w in widths.values())))
    pos: dict[str, tuple[float, float]] = {}
    centres: dict[str, tuple[float, float]] = {}
    captions: list[tuple[float, float, str]] = []
    x, y_top, row_height, extent_x = 0.0, 0.0, 0.0, 0.0
    for index in sorted(layouts):
        layout, radius = layouts[index]
        radius = max(radius, 0.6)
        if x > 0 and x + widths[index] > row_limit:
            x, y_top, row_height = 0.0, y_top - row_height, 0.0
        cx, cy = x + radius, y_top - radius
        for v, (px, py) in layout.items():
            pos[v] = (px + cx, py + cy)
            centres[v] = (cx, cy)
        a = space.attractors[index]
        captions.append((cx, cy + min(py for _, py in layout.values()) - 0.45,
                         f"attractor {index}: " + rf"$\lambda = {a.period}$, "
                         rf"$\langle V\rangle = {_speed_tex(a.mean_speed)}$"
                         f"\nbasin {a.basin_size} states"))
        x += widths[index]
        extent_x = max(extent_x, x - gap)
        row_height = max(row_height, 2 * radius + 1.6)
    extent_y = -(y_top - row_height)
    if ax is None:
        scale = min(0.6, 14.0 / max(extent_x, 1.0), 11.0 / max(extent_y, 1.0))
        fig = Figure(figsize=(max(6.5, extent_x * scale + 0.6), extent_y * scale + 2.0),
                     layout="constrained")
        ax = fig.add_subplot()
    else:
        fig = _figure_of(ax)
    edges = [(pos[u], pos[v], bool(graph.nodes[u]["recurrent"])) for u, v in graph.edges() if u != v]
    if len(edges) <= 400:
        for (x0, y0), (x1, y1), on_cycle in edges:
            # Cycle edges bend, so that the two arrows of a 2-cycle do not lie on one line.
            ax.annotate("", xy=(x1, y1), xytext=(x0, y0), zorder=1,
                        arrowprops={"arrowstyle": "-|>", "lw": 1.0 if on_cycle else 0.7,
                                    "color": _RECURRENT_COLOUR if on_cycle else "0.55",
                                    "shrinkA": 5, "shrinkB": 6, "mutation_scale": 8,
                                    "connectionstyle": f"arc3,rad={0.3 if on_cycle else 0}"})
    else:
        ax.add_collection(LineCollection([[a, b] for a, b, _ in edges], colors="0.6",
                                         linewidths=0.5, zorder=1))
    kinds = {"recurrent": [], "transient": [], "garden": []}  # type: dict[str, list[str]]
    for v, data in graph.nodes(data=True):
        kind = "recurrent" if data["recurrent"] else "garden" if data["garden_of_eden"] else "transient"
        kinds[kind].append(v)
    style = {
        "recurrent": {"marker": "o", "s": 80, "c": _RECURRENT_COLOUR, "edgecolors": "black",
                      "linewidths": 1.2, "label": "recurrent (on an attractor cycle)"},
        "transient": {"marker": "o", "s": 30, "c": _TRANSIENT_COLOUR, "edgecolors": "0.3",
                      "linewidths": 0.5, "label": "transient, with a preimage"},
        "garden": {"marker": "s", "s": 26, "c": "white", "edgecolors": "black",
                   "linewidths": 0.8, "label": "Garden of Eden (no preimage)"},
    }
    for kind, members in kinds.items():
        if members:
            ax.scatter([pos[v][0] for v in members], [pos[v][1] for v in members],
                       zorder=3, gid=f"nodes:{kind}", **style[kind])  # type: ignore[arg-type]
    loops = [v for v in graph.nodes if graph.has_edge(v, v)]
    if loops:
        ax.scatter([pos[v][0] for v in loops], [pos[v][1] for v in loops], marker="o", s=260,
                   facecolors="none", edgecolors=_RECURRENT_COLOUR, linewidths=1.2, zorder=2,
                   gid="fixed-points", label="fixed point (period 1)")
    if labels is None:
        labels = graph.number_of_nodes() <= 30
    if labels:
        for v, (px, py) in pos.items():
            dx, dy = px - centres[v][0], py - centres[v][1]
            norm = math.hypot(dx, dy)
            ux, uy = (dx / norm, dy / norm) if norm > 1e-9 else (0.0, -1.0)
            ha = "left" if ux > 0.35 else "right" if ux < -0.35 else "center"
            va = "bottom" if uy > 0.35 else "top" if uy < -0.35 else "center"
            ax.annotate(v, (px, py), xytext=(6 * ux, 6 * uy), textcoords="offset points",
                        fontsize=6.5, family="monospace", color="0.2", zorder=4, ha=ha, va=va,
                        gid="state-label")
    for cx, cy, text in captions:
        ax.text(cx, cy, text, ha="center", va="top", fontsize=8, gid="caption")
    ax.set_aspect("equal")
    ax.set_axis_off()
    ax.set_xlim(-0.6, extent_x + 0.6)
    ax.set_ylim(-extent_y - 0.2, 0.4)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, 0.0), ncol=4, fontsize=8, frameon=False)
    what = {"all": "every state", "recurrent": "recurrent states"}.get(str(part),
                                                                        f"basin of attractor {part}")
    ax.set_title(
        f"State graph ({what}): N = {ring.sites}, booths at {list(ring.booths)}, "
        f"V_max = {ring.vmax}, t_wait = {ring.t_wait}, n = {cars}\n"
        f"|S| = {space.size}, Garden of Eden {space.garden_of_eden}, recurrent {space.recurrent},"
        f" {len(space.attractors)} attractor(s); arrows s → T(s)", fontsize=9.5)
    return fig

