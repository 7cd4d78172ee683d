"""The exact points of a family of rings: per ring and car count, the ``⟨V⟩`` of every attractor.

A :class:`Family` is a ring shape grown in size: ``K`` uniform booths ``L``
sites apart (every ``K`` with ``K·L`` up to a largest ring), or no booths at all
(every ``N``); per-booth waits repeat along the ring (``t_wait = (1, 2)``:
booths alternate between waits 1 and 2, so ``K`` is even).  :func:`family_points`
explores every sector ``S(N, n)`` exhaustively (on its rotation classes,
:mod:`recurrence.exploration.quotient`) and returns one :class:`DataPoint` per ring and car
count: the distinct ``⟨V⟩`` of its attractors and the ensemble mean over
``S(N, n)``.  :func:`check_work` refuses up front a run that would not fit in
memory or in :data:`MAX_SECONDS`, with the estimate.

Examples
--------
>>> fam = Family(spacing=3, vmax=2, waits=(1,))
>>> fam.sizes(9), fam.ring(6)
((3, 6, 9), Ring(sites=6, booths=(0, 3), vmax=2, t_wait=1, rule='tollbooth'))
>>> [(p.cars, [str(v) for v in p.speeds]) for p in family_points(fam, 6) if p.sites == 6][:3]
[(1, ['1']), (2, ['1']), (3, ['1'])]
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Any

from recurrence._progress import Progress
from recurrence._resources import memory_limit
from recurrence.costs import sector_units
from recurrence.errors import MemoryLimitError, ModelError
from recurrence.exploration import explore, largest_sector
from recurrence.indexing import format_bytes, format_count
from recurrence.model import MAX_SITES, Ring, check_rule
from recurrence.validate import check_int

__all__ = ["CLASSES_PER_SECOND", "DEFAULT_CLASSES", "MAX_SECONDS", "DataPoint", "Family", "check_work",
           "default_max_sites", "family_points", "work"]

CLASSES_PER_SECOND = 500_000
"""Rotation classes the exhaustive engine explores per second (measured on a two-core machine, rounded down)."""

DEFAULT_CLASSES = 6_000_000
"""The work (classes over every sector of every ring) the default largest ring stays within: about 15 s."""

MAX_SECONDS = 3600
"""A run estimated above this is refused up front."""


@dataclass(frozen=True)
class Family:
    """Rings of one shape at every size: booths ``spacing`` sites apart (0: no booths), one ``V_max``, the
    waits of consecutive booths repeating (``waits``), one rule.

    >>> Family(spacing=2, vmax=1, waits=(1, 2)).sizes(12)
    (4, 8, 12)
    >>> Family(spacing=0, vmax=2).sizes(4), Family(spacing=0, vmax=2).ring(4).booths
    ((1, 2, 3, 4), ())
    """

    spacing: int
    vmax: int
    waits: tuple[int, ...] = ()
    rule: str = "tollbooth"

    def __post_init__(self) -> None:
        check_int("spacing", self.spacing, minimum=0, maximum=MAX_SITES)
        check_int("vmax", self.vmax, minimum=1)
        check_rule(self.rule)
        if not isinstance(self.waits, tuple):
            raise ModelError(f"waits must be a tuple of integers, got {self.waits!r}")
        for w in self.waits:
            check_int("t_wait", w, minimum=0)
        if self.spacing == 0 and len(set(self.waits)) > 1:
            raise ModelError("a family without booths has no per-booth waits to repeat")
        if self.spacing > 0 and not self.waits:
            raise ModelError("a family with booths needs a t_wait (one, or one per booth of the repeating unit)")
        if self.spacing == 0 and self.waits:
            object.__setattr__(self, "waits", ())

    @property
    def unit(self) -> int:
        """The sites of the repeating unit: the sizes of the family are its multiples."""
        if self.spacing == 0:
            return 1
        return self.spacing * (1 if self.equal_waits else len(self.waits))

    @property
    def equal_waits(self) -> bool:
        return len(set(self.waits)) <= 1

    @property
    def t_wait(self) -> int | tuple[int, ...]:
        """One wait for every booth, or the repeating unit of per-booth waits."""
        return (self.waits[0] if self.waits else 0) if self.equal_waits else self.waits

    def sizes(self, max_sites: int) -> tuple[int, ...]:
        """The ring sizes of the family up to ``max_sites``."""
        return tuple(range(self.unit, max_sites + 1, self.unit))

    def ring(self, sites: int) -> Ring:
        """The family's ring of ``sites`` sites."""
        if sites < 1 or sites % self.unit:
            raise ModelError(f"the family has no ring of {sites} sites (its sizes are multiples of {self.unit})")
        if self.spacing == 0:
            return Ring(sites, (), self.vmax, 0, self.rule)
        booths = sites // self.spacing
        if self.equal_waits:
            return Ring.uniform(sites, booths, self.vmax, self.waits[0], self.rule)
        period = len(self.waits)
        return Ring.uniform(sites, booths, self.vmax, tuple(self.waits[k % period] for k in range(booths)),
                            self.rule)

    def describe(self) -> str:
        """The family in words.

        >>> Family(spacing=3, vmax=2, waits=(1,)).describe()
        'booths every 3 sites, V_max = 2, t_wait = 1'
        >>> Family(spacing=2, vmax=2, waits=(1, 2), rule="fi").describe()
        'booths every 2 sites, V_max = 2, t_wait = 1, 2 on alternate booths, rule fi'
        """
        rule = "" if self.rule == "tollbooth" else f", rule {self.rule}"
        if self.spacing == 0:
            return f"no booths, V_max = {self.vmax}{rule}"
        if self.equal_waits:
            waits = f"t_wait = {self.waits[0]}"
        else:
            waits = f"t_wait = {', '.join(map(str, self.waits))} on " + \
                ("alternate booths" if len(self.waits) == 2 else "consecutive booths, repeating")
        return f"booths every {self.spacing} sites, V_max = {self.vmax}, {waits}{rule}"

    def to_dict(self) -> dict[str, Any]:
        return {"spacing": self.spacing, "vmax": self.vmax,
                "t_wait": self.t_wait if self.equal_waits else list(self.waits), "rule": self.rule}


@dataclass(frozen=True)
class DataPoint:
    """One sector ``S(N, n)``: the distinct ``⟨V⟩`` of its attractors (increasing) and the ensemble mean."""

    sites: int
    cars: int
    speeds: tuple[Fraction, ...]
    ensemble: Fraction
    attractors: int

    @property
    def density(self) -> Fraction:
        return Fraction(self.cars, self.sites)

    @property
    def multistable(self) -> bool:
        """Whether its attractors have more than one ``⟨V⟩``."""
        return len(self.speeds) > 1

    def to_dict(self) -> dict[str, Any]:
        return {"sites": self.sites, "cars": self.cars, "density": str(self.density),
                "speeds": [str(v) for v in self.speeds], "ensemble": str(self.ensemble),
                "attractors": self.attractors}


def work(family: Family, sizes: tuple[int, ...]) -> int:
    """Classes (states, on a ring without rotation symmetry) over every sector of the given ring sizes.

    >>> work(Family(spacing=3, vmax=2, waits=(1,)), (3, 6))
    88
    """
    return sum(sector_units(family.ring(n), k) for n in sizes for k in range(1, n + 1))


def default_max_sites(family: Family, budget: int = DEFAULT_CLASSES) -> int:
    """The largest ring size of the family whose run stays within ``budget`` classes (at least the smallest).

    >>> default_max_sites(Family(spacing=3, vmax=2, waits=(1,)))
    21
    """
    total, best = 0, 0
    for n in range(1, MAX_SITES + 1):
        if n % family.unit:
            continue
        total += work(family, (n,))
        if total > budget and best:
            return best
        best = n
    return best  # pragma: no cover - the budget is reached long before MAX_SITES


def check_work(family: Family, sizes: tuple[int, ...], max_memory: int | None) -> int:
    """Refuse up front a run over ``sizes`` beyond the memory limit or :data:`MAX_SECONDS`; returns its work.

    >>> check_work(Family(spacing=3, vmax=2, waits=(1,)), (3, 6, 60), None)
    Traceback (most recent call last):
    ...
    recurrence.errors.MemoryLimitError: the largest ring, 60 sites, is beyond what the exhaustive engine can do: ...
    """
    if not sizes:
        raise ModelError("the family has no ring of at most --max-sites sites")
    cases = [(family.ring(sizes[-1]), k) for k in range(1, sizes[-1] + 1)]
    try:
        worst = largest_sector(cases)
    except MemoryLimitError as exc:
        raise MemoryLimitError(f"the largest ring, {sizes[-1]} sites, is beyond what the exhaustive engine can "
                               f"do: {exc}") from None
    assert worst is not None
    need, ring, cars = worst
    limit = memory_limit(max_memory)
    if need > limit:
        raise MemoryLimitError(f"the largest sector S({ring.sites}, {cars}) needs about {format_bytes(need)} of "
                               f"memory; the limit is {format_bytes(limit)} (lower --max-sites or raise "
                               "--max-memory); nothing was computed")
    total = work(family, sizes)
    seconds = total // CLASSES_PER_SECOND
    if seconds > MAX_SECONDS:
        raise MemoryLimitError(f"--max-sites {sizes[-1]} means {format_count(total)} classes to explore, about "
                               f"{seconds // 60:,} min (more than {MAX_SECONDS // 60} min); lower --max-sites")
    return total


def family_points(
    family: Family, max_sites: int, *, max_memory: int | None = None, progress: bool | None = False,
) -> tuple[DataPoint, ...]:
    """Every sector ``S(N, n)``, ``1 <= n <= N``, of every ring of the family up to ``max_sites`` sites.

    >>> [(p.sites, p.cars) for p in family_points(Family(spacing=2, vmax=1, waits=(0,)), 4)]
    [(2, 1), (2, 2), (4, 1), (4, 2), (4, 3), (4, 4)]
    """
    sizes = family.sizes(max_sites)
    check_work(family, sizes, max_memory)
    out = []
    with Progress(sum(sizes), "sectors", progress) as bar:
        for n in sizes:
            ring = family.ring(n)
            for k in range(1, n + 1):
                out.append(sector_point(ring, k, max_memory))
                bar.advance(1)
    return tuple(out)


def sector_point(ring: Ring, cars: int, max_memory: int | None = None) -> DataPoint:
    """The :class:`DataPoint` of one sector, explored exhaustively.

    >>> sector_point(Ring.uniform(12, 2, vmax=3, t_wait=2), 6).speeds
    (Fraction(2, 3),)
    """
    summary = explore(ring, cars, max_memory=max_memory).summary()
    speeds = tuple(sorted({a.mean_speed for a in summary.attractors if a.mean_speed is not None}))
    assert summary.ensemble_mean_speed is not None
    return DataPoint(ring.sites, cars, speeds, summary.ensemble_mean_speed, len(summary.attractors))
