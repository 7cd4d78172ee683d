"""Up-front time estimates: a per-unit cost of each engine times the work asked for.

Memory is refused up front from an estimate (:func:`recurrence.exploration.estimate_memory`); so is
time.  Each engine's speed is a constant below, measured once with ``benchmarks/bench_costs.py``
on a two-core machine and stated conservatively (a fraction of the measured speed, so that an
estimate says more time than the run takes there).  An estimate is the work (states, rotation
classes, car-steps, site-steps) divided by its engine's speed; it is exact arithmetic on ints and
``Fraction``, so the same run gets the same estimate on every machine.

:func:`check_time` refuses an estimate above the limit (:data:`DEFAULT_MAX_TIME` unless raised,
``--max-time`` on the command line) with the estimate in the message; :func:`announce` prints an
estimate of :data:`ANNOUNCE_SECONDS` or more before the work starts.

Examples
--------
>>> from recurrence.model import Ring
>>> e = ensemble_estimate(rows=4, cars=500_000, steps=2_000)
>>> e.seconds == Fraction(4 * 500_000 * 2_000, CAR_STEPS_PER_SECOND)
True
>>> check_time(e, max_time=60)
Traceback (most recent call last):
...
recurrence.errors.TimeLimitError: 4 rows of 500,000 cars for up to 2,000 steps: at most about 3 min 20 s at
20,000,000 car-steps a second; the limit is 1 min (raise it with --max-time)
"""

from __future__ import annotations

import sys
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from fractions import Fraction

from recurrence.errors import TimeLimitError
from recurrence.indexing import format_count, state_space_size
from recurrence.model import Ring
from recurrence.orbits import reference_setup_cost
from recurrence.symmetry import Rotations, class_count
from recurrence.validate import check_int

__all__ = [
    "ANNOUNCE_SECONDS",
    "CAR_STEPS_PER_SECOND",
    "CLASSES_PER_SECOND",
    "DEFAULT_MAX_TIME",
    "MAX_TIME",
    "SECONDS_PER_CASE",
    "SITE_STEPS_PER_SECOND",
    "STATES_PER_SECOND",
    "VERIFY_UNITS_PER_SECOND",
    "Estimate",
    "TimeLimitError",
    "announce",
    "check_time",
    "ensemble_estimate",
    "explore_estimate",
    "format_seconds",
    "orbit_estimate",
    "sector_units",
    "time_limit",
    "verify_estimate",
]

DEFAULT_MAX_TIME = 1800
"""Seconds a run may be estimated at unless the limit is raised (``--max-time``): half an hour."""

MAX_TIME = 10**9
"""The largest time limit accepted, in seconds (about 30 years)."""

ANNOUNCE_SECONDS = 10
"""Estimates of this many seconds or more are printed before the work starts."""

STATES_PER_SECOND = 500_000
"""States of ``S(N, n)`` the state-space engine explores a second on the whole space (successor
table and graph analysis).  Measured: 1.09·10^6 a second on ``S(24, 12)`` with booths at 0 and 7
(6,054,958 states in 5.6 s; ``benchmarks/bench_costs.py``, two cores, load 0.8)."""

CLASSES_PER_SECOND = 300_000
"""Rotation classes the engine explores a second on a ring a rotation maps to itself.  Measured:
0.71–1.05·10^6 a second on ``S(24, 12)`` with 4 uniform booths (3,324,038 classes in 3.2–4.7 s)."""

VERIFY_UNITS_PER_SECOND = 150_000
"""States (or rotation classes, where the ring allows them) ``verify`` explores and checks every
built-in claim on, a second, in one process.  Measured: 1.9·10^5 a second on the grid ``N = 12``,
``V_max = 3``, ``t_wait`` 1–2 (1,558,980 states or classes in 8.2 s, per-case costs included)."""

SECONDS_PER_CASE = Fraction(1, 100)
"""The fixed cost of one (ring, car count) case of ``verify`` (exploring a tiny sector and running
every claim on it): 10 ms.  Measured: 2.6–3.5 ms a case on the grid ``N <= 5`` (528 cases)."""

CAR_STEPS_PER_SECOND = 20_000_000
"""Car-steps (rows times cars times steps) the batched orbit engine of ``ensemble`` does a second.
Measured: 4.9–8.3·10^7 a second on ``N = 10^4`` with 1000 booths (64 rows of 1600 or 3000 cars)."""

SITE_STEPS_PER_SECOND = 500_000
"""Site-steps (sites times steps) the reference step :func:`recurrence.rules.step` does a second in
``orbit``.  Measured: 1.7–3.0·10^6 a second on ``N = 1000`` with 334 cars."""


@dataclass(frozen=True)
class Estimate:
    """The time a run is estimated to take.

    Attributes
    ----------
    seconds : Fraction
        The estimate (exact: the work over the engine's stated speed).
    work : str
        The work in words, for messages: ``"S(20, 10), 184,756 states"``.
    rate : str
        The speed it was estimated at, in words: ``"500,000 states a second"``.
    upper : bool
        Whether it is an upper bound (a step limit that orbits closing early do not reach).
    """

    seconds: Fraction
    work: str
    rate: str
    upper: bool = False

    def sentence(self) -> str:
        """The estimate in words: ``"<work>: about <time> at <rate>"``.

        >>> Estimate(Fraction(90), "the grid", "1 state a second").sentence()
        'the grid: about 1 min 30 s at 1 state a second'
        """
        about = "at most about" if self.upper else "about"
        return f"{self.work}: {about} {format_seconds(self.seconds)} at {self.rate}"


def time_limit(max_time: int | None) -> int:
    """The seconds a run may take: ``max_time`` when given (an int, ``1 … MAX_TIME``), else
    :data:`DEFAULT_MAX_TIME`.

    >>> time_limit(None) == DEFAULT_MAX_TIME, time_limit(3600)
    (True, 3600)
    >>> time_limit(0)
    Traceback (most recent call last):
    ...
    recurrence.errors.ModelError: max_time must be at least 1, got 0
    """
    if max_time is None:
        return DEFAULT_MAX_TIME
    return check_int("max_time", max_time, 1, MAX_TIME)


def check_time(estimate: Estimate, max_time: int | None = None) -> Estimate:
    """``estimate`` if it is within the limit (:func:`time_limit`), else :class:`TimeLimitError`.

    >>> check_time(Estimate(Fraction(5), "a sector", "1 state a second")).seconds
    Fraction(5, 1)
    """
    limit = time_limit(max_time)
    if estimate.seconds > limit:
        raise TimeLimitError(f"{estimate.sentence()}; the limit is {format_seconds(Fraction(limit))} "
                             "(raise it with --max-time)")
    return estimate


def announce(estimate: Estimate, show: bool | None) -> None:
    """Print the estimate on standard error when it is :data:`ANNOUNCE_SECONDS` or more, as progress
    bars are drawn: ``show=True`` always, ``None`` only on a terminal, ``False`` never."""
    if estimate.seconds < ANNOUNCE_SECONDS or show is False:
        return
    if show is None and not (sys.stderr is not None and sys.stderr.isatty()):
        return
    print(f"estimate: {estimate.sentence()}", file=sys.stderr, flush=True)


def format_seconds(t: Fraction) -> str:
    """A duration for a message, rounded up to the second: ``"45 s"``, ``"6 min 40 s"``, ``"3 h 5 min"``,
    ``"12 days"``.

    >>> [format_seconds(Fraction(x)) for x in (Fraction(1, 3), 45, 400, 11100, 10**7)]
    ['1 s', '45 s', '6 min 40 s', '3 h 5 min', '115 days']
    """
    s = max(1, -(-t.numerator // t.denominator))
    if s < 60:
        return f"{s} s"
    if s < 3600:
        return f"{s // 60} min" + (f" {s % 60} s" if s % 60 else "")
    if s < 2 * 86400:
        return f"{s // 3600} h" + (f" {s // 60 % 60} min" if s // 60 % 60 else "")
    return f"{s // 86400:,} days"


def sector_units(ring: Ring, cars: int, symmetry: bool = True) -> int:
    """What exploring ``S(N, n)`` costs in: its rotation classes when the engine works on them (a ring a
    rotation maps to itself, ``symmetry`` on), else its states.

    >>> from recurrence.model import Ring
    >>> sector_units(Ring.uniform(12, 2, 3, 2), 6), sector_units(Ring.uniform(12, 2, 3, 2), 6, symmetry=False)
    (1826, 3612)
    """
    return class_count(ring, cars) if _on_classes(ring, symmetry) else state_space_size(ring, cars)


def _on_classes(ring: Ring, symmetry: bool) -> bool:
    """Whether :func:`recurrence.exploration.explore` works on the rotation classes of ``ring``."""

    return symmetry and Rotations.of(ring) is not None


def explore_estimate(cases: Sequence[tuple[Ring, int]], symmetry: bool = True) -> Estimate:
    """The time :func:`recurrence.exploration.explore` takes on every sector of ``cases``, one after the
    other: :data:`STATES_PER_SECOND` on the whole space, :data:`CLASSES_PER_SECOND` on rotation classes.

    >>> from recurrence.model import Ring
    >>> e = explore_estimate([(Ring(20, (0, 7), 3, 1), 10)])
    >>> e.seconds == Fraction(413_270, STATES_PER_SECOND), e.work
    (True, 'S(20, 10) of 413,270 states')
    >>> e = explore_estimate([(Ring.uniform(12, 2, 3, 2), n) for n in (5, 6)])
    >>> e.seconds == Fraction(1296 + 1826, CLASSES_PER_SECOND), e.work
    (True, '2 sectors of 3,122 rotation classes')
    """
    states = classes = 0
    for ring, cars in cases:
        if _on_classes(ring, symmetry):
            classes += class_count(ring, cars)
        else:
            states += state_space_size(ring, cars)
    seconds = Fraction(states, STATES_PER_SECOND) + Fraction(classes, CLASSES_PER_SECOND)
    where = f"S({cases[0][0].sites}, {cases[0][1]})" if len(cases) == 1 else f"{len(cases):,} sectors"
    what = " and ".join(x for x in (f"{format_count(states)} states" if states else "",
                                    f"{format_count(classes)} rotation classes" if classes else "") if x)
    rate = (f"{STATES_PER_SECOND:,} states" if states or not classes else "") + \
           (" or " if states and classes else "") + (f"{CLASSES_PER_SECOND:,} classes" if classes else "")
    return Estimate(seconds, f"{where} of {what or '0 states'}", f"{rate} a second")


def verify_estimate(cases: Iterable[tuple[Ring, int]], jobs: int = 1, symmetry: bool = True) -> Estimate:
    """The time ``verify`` takes on the (ring, car count) ``cases`` it computes: per case
    :data:`SECONDS_PER_CASE` plus its :func:`sector_units` over :data:`VERIFY_UNITS_PER_SECOND`, shared
    among ``jobs`` processes (but never less than the largest ring alone).

    >>> from recurrence.model import Ring
    >>> ring = Ring.uniform(12, 2, 3, 2)
    >>> e = verify_estimate([(ring, 6)])
    >>> e.seconds == SECONDS_PER_CASE + Fraction(1826, VERIFY_UNITS_PER_SECOND)
    True
    """

    per_ring: dict[Ring, Fraction] = {}
    count = units = 0
    for ring, cars in cases:
        u = sector_units(ring, cars, symmetry)
        per_ring[ring] = per_ring.get(ring, Fraction(0)) + SECONDS_PER_CASE + Fraction(u, VERIFY_UNITS_PER_SECOND)
        count, units = count + 1, units + u
    total = sum(per_ring.values(), Fraction(0))
    workers = max(1, min(jobs, len(per_ring)))
    seconds = max(total / workers, max(per_ring.values(), default=Fraction(0)))
    where = f"{count:,} cases ({format_count(units)} states or rotation classes)"
    procs = "" if workers == 1 else f", in {workers} processes"
    return Estimate(seconds, where, f"{VERIFY_UNITS_PER_SECOND:,} a second and "
                                    f"{float(SECONDS_PER_CASE) * 1000:g} ms a case{procs}")


def ensemble_estimate(rows: int, cars: int, steps: int) -> Estimate:
    """The most time the batched orbit engine takes on ``rows`` states of ``cars`` cars for up to
    ``steps`` steps (an upper bound: rows that close stop): :data:`CAR_STEPS_PER_SECOND`.

    >>> ensemble_estimate(16, 1000, 10**6).seconds == Fraction(16 * 1000 * 10**6, CAR_STEPS_PER_SECOND)
    True
    """

    work = rows * max(1, cars) * steps
    return Estimate(Fraction(work, CAR_STEPS_PER_SECOND),
                    f"{rows:,} rows of {format_count(cars)} cars for up to {steps:,} steps",
                    f"{CAR_STEPS_PER_SECOND:,} car-steps a second", upper=True)


def orbit_estimate(ring: Ring, steps: int) -> Estimate:
    """The most time ``orbit`` takes with a step limit of ``steps`` (an upper bound: an orbit that closes
    stops): the reference step at :data:`SITE_STEPS_PER_SECOND`, plus its one-time booth-distance table.

    >>> from recurrence.model import Ring
    >>> orbit_estimate(Ring(1000, (), 2, 0), 10**4).seconds == Fraction(10**4 * 1000 + 1000**2,
    ...                                                                 SITE_STEPS_PER_SECOND)
    True
    """

    work = steps * ring.sites + reference_setup_cost(ring)
    return Estimate(Fraction(work, SITE_STEPS_PER_SECOND),
                    f"{steps:,} steps of T on {ring.sites:,} sites",
                    f"{SITE_STEPS_PER_SECOND:,} site-steps a second", upper=True)
