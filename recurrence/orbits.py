"""Exact orbits: cycle detection, the exact average speed on the cycle, space-time diagrams.

Floyd's and Brent's algorithms find the transient ``μ`` and period ``λ`` of the
orbit ``x0, f(x0), f(f(x0)), …`` of any hashable state under any step function,
comparing states exactly.  :func:`analyze_orbit` applies them to a ring state
and computes ``⟨V⟩`` on the cycle as a ``Fraction`` (MODEL.md, "Speeds, orbits,
averages").
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction
from typing import Literal, TypeVar

from recurrence.model import ModelError, ModelTypeError, Ring, State, _check_int, _show, format_state, step

__all__ = [
    "Orbit",
    "analyze_orbit",
    "brent",
    "floyd",
    "spacetime_diagram",
]

S = TypeVar("S")
Method = Literal["brent", "floyd"]


def floyd(x0: S, f: Callable[[S], S]) -> tuple[int, int]:
    """Floyd's tortoise and hare: ``(μ, λ)`` of the orbit of ``x0`` under ``f``.

    Examples
    --------
    >>> floyd(0, lambda x: (x + 1) % 5 if x < 7 else 3)
    (0, 5)
    >>> floyd(10, lambda x: x - 1 if x > 2 else 4)
    (6, 3)
    """
    _check_callable(f)
    tortoise, hare = f(x0), f(f(x0))
    while tortoise != hare:
        tortoise, hare = f(tortoise), f(f(hare))
    mu, tortoise = 0, x0
    while tortoise != hare:
        tortoise, hare, mu = f(tortoise), f(hare), mu + 1
    lam, hare = 1, f(tortoise)
    while tortoise != hare:
        hare, lam = f(hare), lam + 1
    return mu, lam


def brent(x0: S, f: Callable[[S], S]) -> tuple[int, int]:
    """Brent's cycle detection: ``(μ, λ)`` of the orbit of ``x0`` under ``f``.

    Examples
    --------
    >>> brent(10, lambda x: x - 1 if x > 2 else 4)
    (6, 3)
    """
    _check_callable(f)
    power = lam = 1
    tortoise, hare = x0, f(x0)
    while tortoise != hare:
        if power == lam:
            tortoise, power, lam = hare, power * 2, 0
        hare, lam = f(hare), lam + 1
    tortoise = hare = x0
    for _ in range(lam):
        hare = f(hare)
    mu = 0
    while tortoise != hare:
        tortoise, hare, mu = f(tortoise), f(hare), mu + 1
    return mu, lam


def _check_callable(f: object) -> None:
    if not callable(f):
        raise ModelTypeError(f"f must be a callable step function, got {_show(f)}")


_METHODS: dict[str, Callable[[State, Callable[[State], State]], tuple[int, int]]] = {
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

    def states(self) -> list[State]:
        """The transient followed by one period: ``T^0 … T^(μ+λ-1)`` of the initial state."""
        out, s = [], self.initial
        for _ in range(self.transient + self.period):
            out.append(s)
            s = step(self.ring, s).state
        return out


def analyze_orbit(ring: Ring, state: State, method: Method = "brent") -> Orbit:
    """Evolve ``state`` until its orbit closes and measure the cycle exactly.

    Parameters
    ----------
    method : {"brent", "floyd"}
        The cycle-detection algorithm; both give the same ``(μ, λ)``.

    Examples
    --------
    The second worked example of MODEL.md:

    >>> from recurrence.model import parse_state
    >>> ring = Ring.uniform(12, 2, vmax=3, t_wait=2)
    >>> orbit = analyze_orbit(ring, parse_state(ring, "[0]01110[1:1]00101"))
    >>> orbit.transient, orbit.period, orbit.mean_speed
    (2, 3, Fraction(2, 3))
    """
    if not isinstance(method, str) or method not in _METHODS:
        raise ModelError(f"unknown cycle-detection method {method!r} (use brent or floyd)")
    format_state(ring, state)  # validates the state against the ring
    mu, lam = _METHODS[method](state, lambda s: step(ring, s).state)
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
        raise ModelTypeError(f"orbit must be an Orbit (from analyze_orbit), got {_show(orbit)}")
    _check_int("extra_periods", extra_periods, minimum=0)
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

