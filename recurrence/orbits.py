"""Exact orbits: cycle detection, the exact average speed on the cycle, space-time diagrams.

Floyd's and Brent's algorithms find the transient ``μ`` and period ``λ`` of the
orbit ``x0, f(x0), f(f(x0)), …`` of any hashable state under any step function,
comparing states exactly.  :func:`analyze_orbit` applies them to a ring state
and computes ``⟨V⟩`` on the cycle as a ``Fraction`` (docs/model.md, "Orbits,
averages").

Long orbits are bounded: :func:`analyze_orbit` takes a step limit
(``max_steps``, refused up front when :func:`period_lower_bound` already
exceeds it) and a memory limit for the cycle it keeps, and raises
:class:`StepLimitError` with what it found when the orbit has not closed.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Literal, TypeVar

from recurrence._progress import Progress
from recurrence._resources import memory_limit
from recurrence.errors import MemoryLimitError, ModelError, ModelTypeError, StepLimitError
from recurrence.indexing import format_bytes
from recurrence.model import Ring, State, format_state
from recurrence.records import record_dict
from recurrence.rules import step
from recurrence.validate import check_int, show

__all__ = [
    "Orbit",
    "StepLimitError",
    "analyze_orbit",
    "brent",
    "default_orbit_steps",
    "floyd",
    "orbit_memory",
    "period_lower_bound",
    "reference_setup_cost",
    "spacetime_diagram",
]

SETUP_BUDGET = 2 * 10**9
"""Most iterations the reference step may spend tabulating booth distances for a bounded run (minutes)."""


def _limit_reached(steps: int, at_least: int) -> StepLimitError:
    return StepLimitError(f"no cycle found within the step limit of {steps:,} steps of T; the transient "
                          f"plus the period is at least {at_least:,} (raise it with --max-steps)",
                          steps, at_least)


def period_lower_bound(ring: Ring, cars: int) -> int:
    """A lower bound on the period of every cycle with ``cars`` cars: ``t_wait + 1`` when ``0 < n < N``
    and the ring has a booth, else ``1``.

    With a free site some car moves within every ``t_wait + 1`` steps, so on a
    cycle the cars advance; since they return to the same sites in order, their
    paths over one period cover the whole ring, so some car lands on a booth,
    which holds it ``t_wait + 1`` timesteps, and only one car stands on a booth
    at a time; its wait returns to the same value one period later.

    >>> period_lower_bound(Ring.uniform(3, 1, vmax=2, t_wait=255), 1)
    256
    >>> period_lower_bound(Ring.uniform(3, 1, vmax=2, t_wait=255), 3)  # a full ring stands still
    1
    """
    return ring.t_wait + 1 if ring.booths and 0 < cars < ring.sites else 1


def reference_setup_cost(ring: Ring) -> int:
    """Iterations :func:`recurrence.rules.step` spends once per ring tabulating, for every site, the
    distance to the next booth: ``Σ_x b(x)``, that is ``g (g + 1) / 2`` per gap ``g`` between booths
    (``N²`` without booths).

    >>> reference_setup_cost(Ring(10, (7,), 2, 0)), reference_setup_cost(Ring(10, (), 2, 0))
    (55, 100)
    """
    if not ring.booths:
        return ring.sites * ring.sites
    gaps = [b - a for a, b in zip(ring.booths, [*ring.booths[1:], ring.booths[0] + ring.sites], strict=True)]
    return sum(g * (g + 1) // 2 for g in gaps)


def default_orbit_steps(ring: Ring) -> int:
    """The step limit of ``recurrence orbit``: about ``10^8`` site updates of the reference step
    (a few minutes), between ``10^3`` and ``10^7`` steps.

    >>> default_orbit_steps(Ring.uniform(10, 1, vmax=2, t_wait=0)), default_orbit_steps(Ring(10**5, (), 2, 0))
    (10000000, 1000)
    """
    return min(10**7, max(10**3, 10**8 // ring.sites))


def orbit_memory(ring: Ring, period: int) -> int:
    """Bytes :func:`analyze_orbit` needs to keep a cycle of ``period`` states (an upper estimate).

    Each cycle state is a tuple of ``N`` cells (8 bytes a cell and about 200
    bytes of objects), with its moves and per-booth departures.

    >>> orbit_memory(Ring(100_000, (), 2, 0), 25_000) // 2**30
    18
    """
    return period * (8 * ring.sites + 8 * len(ring.booths) + 200)

S = TypeVar("S")
Method = Literal["brent", "floyd"]


def floyd(
    x0: S, f: Callable[[S], S], *, max_steps: int | None = None, progress: Progress | None = None
) -> tuple[int, int]:
    """Floyd's tortoise and hare: ``(μ, λ)`` of the orbit of ``x0`` under ``f``.

    Parameters
    ----------
    max_steps : int, optional
        Raise :class:`StepLimitError` when the tortoise and the hare have not met
        after this many applications of ``f`` (counted in rounds of three; the
        first round always runs).
    progress : Progress, optional
        Advanced once per application of ``f`` while searching.

    Examples
    --------
    >>> floyd(0, lambda x: (x + 1) % 5 if x < 7 else 3)
    (0, 5)
    >>> floyd(10, lambda x: x - 1 if x > 2 else 4)
    (6, 3)
    >>> floyd(0, lambda x: x + 1, max_steps=30)
    Traceback (most recent call last):
    ...
    recurrence.errors.StepLimitError: no cycle found within the step limit of 30 steps of T; the transient
    plus the period is at least 11 (raise it with --max-steps)
    """
    _check_callable(f)
    _check_max_steps(max_steps)
    tortoise, hare = f(x0), f(f(x0))
    rounds = 1
    while tortoise != hare:  # they meet after i rounds, the first multiple i of λ with i >= μ: i < μ + λ
        if max_steps is not None and 3 * (rounds + 1) > max_steps:
            raise _limit_reached(3 * rounds, rounds + 1)
        tortoise, hare = f(tortoise), f(f(hare))
        rounds += 1
        if progress is not None:
            progress.advance(3)
    mu, tortoise = 0, x0
    while tortoise != hare:
        tortoise, hare, mu = f(tortoise), f(hare), mu + 1
    lam, hare = 1, f(tortoise)
    while tortoise != hare:
        hare, lam = f(hare), lam + 1
    return mu, lam


def brent(
    x0: S, f: Callable[[S], S], *, max_steps: int | None = None, progress: Progress | None = None
) -> tuple[int, int]:
    """Brent's cycle detection: ``(μ, λ)`` of the orbit of ``x0`` under ``f``.

    Parameters
    ----------
    max_steps : int, optional
        Raise :class:`StepLimitError` when no cycle is detected within this many
        applications of ``f`` (detection needs fewer than ``3 max(μ + 1, λ)``).
    progress : Progress, optional
        Advanced once per application of ``f`` while searching.

    Examples
    --------
    >>> brent(10, lambda x: x - 1 if x > 2 else 4)
    (6, 3)
    >>> brent(0, lambda x: x + 1, max_steps=30)
    Traceback (most recent call last):
    ...
    recurrence.errors.StepLimitError: no cycle found within the step limit of 30 steps of T; the transient
    plus the period is at least 11 (raise it with --max-steps)
    """
    _check_callable(f)
    _check_max_steps(max_steps)
    power = lam = 1
    tortoise, hare = x0, f(x0)
    steps = 1
    while tortoise != hare:
        # detection comes at step 2^k - 1 + λ, 2^k the least power >= m = max(μ + 1, λ), so
        # 2^k <= 2m - 1 and λ <= m: not detected by step t means 3m - 2 > t, and μ + λ >= m
        if max_steps is not None and steps >= max_steps:
            raise _limit_reached(steps, -(-(steps + 3) // 3))
        if power == lam:
            tortoise, power, lam = hare, power * 2, 0
        hare, lam = f(hare), lam + 1
        steps += 1
        if progress is not None:
            progress.advance(1)
    tortoise = hare = x0
    for _ in range(lam):
        hare = f(hare)
    mu = 0
    while tortoise != hare:
        tortoise, hare, mu = f(tortoise), f(hare), mu + 1
    return mu, lam


def _check_max_steps(max_steps: object) -> None:
    if max_steps is not None:
        check_int("max_steps", max_steps, 1)


def _check_callable(f: object) -> None:
    if not callable(f):
        raise ModelTypeError(f"f must be a callable step function, got {show(f)}")


_METHODS: dict[str, Callable[..., tuple[int, int]]] = {
    "brent": brent,
    "floyd": floyd,
}


@dataclass(frozen=True)
class Orbit:
    """The orbit of a ring state under ``T``, with exact averages on its cycle.

    Attributes
    ----------
    ring, initial : Ring, State
        What was evolved.
    transient, period : int
        ``μ`` and ``λ``: ``T^μ(initial)`` is the first cycle state.
    cycle : tuple of State
        The ``λ`` cycle states, starting at ``T^μ(initial)``.
    cycle_moves : tuple of int
        Total car movement of each cycle step.
    booth_departures : tuple of tuple of int
        For each booth (in ``ring.booths`` order), the number of cars that left
        it in each cycle step.
    """

    ring: Ring
    initial: State
    transient: int
    period: int
    cycle: tuple[State, ...]
    cycle_moves: tuple[int, ...]
    booth_departures: tuple[tuple[int, ...], ...]

    @property
    def cars(self) -> int:
        """Number of cars ``n``."""
        return self.initial.n_cars

    @property
    def density(self) -> Fraction:
        """``ρ = n/N``."""
        return Fraction(self.cars, self.ring.sites)

    @property
    def mean_speed(self) -> Fraction | None:
        """``⟨V⟩ = Σ moves over one period / (n λ)``; ``None`` for an empty ring."""
        if self.cars == 0:
            return None
        return Fraction(sum(self.cycle_moves), self.cars * self.period)

    @property
    def flux(self) -> Fraction:
        """``J = ρ⟨V⟩`` (``0`` for an empty ring)."""
        return Fraction(sum(self.cycle_moves), self.ring.sites * self.period)

    @property
    def booth_throughput(self) -> dict[int, Fraction]:
        """Booth site → cars let through per timestep on the cycle."""
        return {
            b: Fraction(sum(d), self.period)
            for b, d in zip(self.ring.booths, self.booth_departures, strict=True)
        }

    def to_dict(self, *, exact: bool = False) -> dict[str, Any]:
        """Every attribute and the averages, exact values as ``Fraction`` (:func:`recurrence.records.record_dict`).

        ``exact=True`` gives the JSON-ready form (``"p/q"`` strings, states in text notation, string keys)
        that :meth:`to_json` writes.

        >>> from recurrence.model import parse_state
        >>> ring = Ring(10, (7,), vmax=2, t_wait=0)
        >>> d = analyze_orbit(ring, parse_state(ring, "1100101[1]00")).to_dict(exact=True)
        >>> d["transient"], d["period"], d["mean_speed"], d["booth_throughput"]
        (6, 2, '1', {'7': '1/2'})
        """
        return record_dict(self, *_ORBIT_PROPERTIES, exact=exact)

    def to_json(self) -> str:
        """:meth:`to_dict` with ``exact=True`` as JSON text.

        >>> from recurrence.model import parse_state
        >>> ring = Ring(10, (7,), vmax=2, t_wait=0)
        >>> json.loads(analyze_orbit(ring, parse_state(ring, "1100101[1]00")).to_json())["mean_speed"]
        '1'
        """
        return json.dumps(self.to_dict(exact=True))

    def states(self) -> list[State]:
        """The transient followed by one period: ``T^0 … T^(μ+λ-1)`` of the initial state."""
        out, s = [], self.initial
        for _ in range(self.transient + self.period):
            out.append(s)
            s = step(self.ring, s).state
        return out


_ORBIT_PROPERTIES = ("cars", "density", "mean_speed", "flux", "booth_throughput")


def analyze_orbit(
    ring: Ring, state: State, method: Method = "brent", *, max_steps: int | None = None,
    max_memory: int | None = None, progress: bool | None = False,
) -> Orbit:
    """Evolve ``state`` until its orbit closes and measure the cycle exactly.

    Parameters
    ----------
    method : {"brent", "floyd"}
        The cycle-detection algorithm; both give the same ``(μ, λ)``.
    max_steps : int, optional
        Stop when the cycle is not found within this many steps of ``T``
        (default: no limit).  Refused up front when :func:`period_lower_bound`
        exceeds it, or when the ring is too large for the reference step
        (:func:`reference_setup_cost` above :data:`SETUP_BUDGET`).
    max_memory : int, optional
        Refuse to keep a cycle whose states need more bytes than this
        (:func:`orbit_memory`; default 80% of the memory available).
    progress : bool or None
        Count the steps on a progress bar; ``None``: only on a terminal.

    Raises
    ------
    StepLimitError
        If the orbit does not close within ``max_steps`` (with the steps done
        and a lower bound on ``μ + λ``), or cannot.
    recurrence.errors.MemoryLimitError
        If the cycle is too long to keep (with ``μ`` and ``λ``).

    Examples
    --------
    The second worked example of the model specification (docs/model.md):

    >>> from recurrence.model import parse_state
    >>> ring = Ring.uniform(12, 2, vmax=3, t_wait=2)
    >>> orbit = analyze_orbit(ring, parse_state(ring, "[0]01110[1:1]00101"))
    >>> orbit.transient, orbit.period, orbit.mean_speed
    (2, 3, Fraction(2, 3))
    >>> ring = Ring.uniform(3, 1, vmax=2, t_wait=10**9)
    >>> analyze_orbit(ring, parse_state(ring, "[1]00"), max_steps=10**6)
    Traceback (most recent call last):
    ...
    recurrence.errors.StepLimitError: every cycle of this ring with n = 1 has period at least t_wait + 1 =
    1,000,000,001, more than the step limit of 1,000,000 steps (raise it with --max-steps)
    """
    if not isinstance(method, str) or method not in _METHODS:
        raise ModelError(f"unknown cycle-detection method {method!r} (use brent or floyd)")
    format_state(ring, state)  # validates the state against the ring
    if max_steps is not None:
        if isinstance(max_steps, bool) or not isinstance(max_steps, int) or max_steps < 1:
            raise ModelError(f"max_steps must be a positive integer, got {max_steps!r}")
        setup = reference_setup_cost(ring)
        if setup > SETUP_BUDGET:
            raise StepLimitError(f"a ring of {ring.sites:,} sites with booths up to {_widest_gap(ring):,} sites "
                                 f"apart is too large for the reference step (its booth-distance table alone "
                                 f"takes {setup:,} Python iterations); evolve large rings with recurrence "
                                 f"ensemble --states-file", 0, 1)
        bound = period_lower_bound(ring, state.n_cars)
        if bound > max_steps:
            raise StepLimitError(f"every cycle of this ring with n = {state.n_cars} has period at least "
                                 f"t_wait + 1 = {bound:,}, more than the step limit of {max_steps:,} steps "
                                 f"(raise it with --max-steps)", 0, bound)
    with Progress(max_steps, "orbit steps", progress) as bar:
        mu, lam = _METHODS[method](state, lambda s: step(ring, s).state, max_steps=max_steps,
                                   progress=bar)
    _check_cycle_memory(ring, mu, lam, max_memory)
    s = state
    for _ in range(mu):
        s = step(ring, s).state
    cycle, moves, departures = [], [], []
    for _ in range(lam):
        r = step(ring, s)
        cycle.append(s)
        moves.append(r.moves)
        departures.append(_departures(ring, s, r.speeds))
        s = r.state
    per_booth = tuple(tuple(d[k] for d in departures) for k in range(len(ring.booths)))
    return Orbit(ring, state, mu, lam, tuple(cycle), tuple(moves), per_booth)


def _widest_gap(ring: Ring) -> int:
    if not ring.booths:
        return ring.sites
    ends = [*ring.booths[1:], ring.booths[0] + ring.sites]
    return max(b - a for a, b in zip(ring.booths, ends, strict=True))


def _check_cycle_memory(ring: Ring, mu: int, lam: int, max_memory: int | None) -> None:
    need = orbit_memory(ring, lam)
    limit = memory_limit(max_memory)
    if need > limit:
        raise MemoryLimitError(f"the orbit closes (transient mu = {mu:,}, period lambda = {lam:,}), but its "
                               f"{lam:,} cycle states of {ring.sites:,} sites need about {format_bytes(need)} "
                               f"of memory; the limit is {format_bytes(limit)} (raise it with --max-memory)")


def _departures(ring: Ring, state: State, speeds: tuple[int, ...]) -> tuple[int, ...]:
    moved = {x for x, v in zip(state.cars, speeds, strict=True) if v > 0}
    return tuple(int(b in moved) for b in ring.booths)


def spacetime_diagram(orbit: Orbit, *, extra_periods: int = 0) -> str:
    """A text space-time diagram: one line per timestep, booths in brackets.

    Each line is ``t``, the state in aligned text notation (it parses back
    with :func:`~recurrence.model.parse_state`) and the total car movement of
    the step from it; the first cycle state is marked ``<- cycle``.

    Examples
    --------
    >>> from recurrence.model import parse_state
    >>> ring = Ring(10, (7,), vmax=2, t_wait=0)
    >>> print(spacetime_diagram(analyze_orbit(ring, parse_state(ring, "1100101[1]00"))))
     t  state         moves
     0  1100101[1]00      8
     1  0011010[1]01      6
     2  0101101[0]10      6
     3  1010110[1]00      6
     4  0101011[0]01      5
     5  1010101[1]00      6
     6  0101010[1]01      5 <- cycle
     7  1010101[0]10      5
    """
    if not isinstance(orbit, Orbit):
        raise ModelTypeError(f"orbit must be an Orbit (from analyze_orbit), got {show(orbit)}")
    check_int("extra_periods", extra_periods, minimum=0)
    states, moves, x = [], [], orbit.initial
    for _ in range(orbit.transient + orbit.period * (1 + extra_periods)):
        r = step(orbit.ring, x)
        states.append(x)
        moves.append(r.moves)
        x = r.state
    rows = [format_state(orbit.ring, x, align=True) for x in states]
    width = max(len(r) for r in rows)
    tw = max(2, len(str(len(rows))))
    lines = [f"{'t':>{tw}}  {'state':<{width}}  moves"]
    for t, (text, m) in enumerate(zip(rows, moves, strict=True)):
        mark = " <- cycle" if t == orbit.transient else ""
        lines.append(f"{t:>{tw}}  {text:<{width}}  {m:>5}{mark}".rstrip())
    return "\n".join(lines)

