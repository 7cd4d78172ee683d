"""The exhaustive grid: the uniform rings of a sweep, each checked on every car count.

A :class:`Grid` names the rings (every ``N`` of a range, every booth count
dividing ``N``, each ``V_max`` and ``t_wait`` given) and the largest sector it
explores; :func:`group_of` sorts a uniform ring into one of the spacing
:data:`GROUPS` that the verdict tables count separately.

Examples
--------
>>> grid = Grid(max_sites=4, vmax=(2,), t_wait=(0, 1))
>>> len(grid.rings()), grid.mode
(16, 'exhaustive')
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Any, ClassVar, Literal

from recurrence.errors import ModelError
from recurrence.model import Ring
from recurrence.theorem import regime, regimes

__all__ = ["GROUPS", "MAX_CASES", "MAX_STATES", "Grid", "group_of"]

GROUPS = ("L=1", "L<=Vmax", "L>Vmax")
"""The spacing groups of uniform rings, in the order the tables show them."""

MAX_STATES = 1_000_000_000
"""Default cap on a sector's states: above every sector of the default grid (the largest, N = 12 with every
site a booth and t_wait = 3, has 6.9·10^7 states, explored on its 5.8·10^6 rotation classes)."""

MAX_CASES = 1_000_000
"""The most (ring, car count) cases a grid may have: beyond it, listing the cases alone takes minutes."""


def group_of(ring: Ring) -> str:
    """The spacing group of a uniform ring: ``L = 1``, ``2 <= L <= V_max`` or ``L > V_max``.

    >>> group_of(Ring.uniform(12, 3, vmax=4, t_wait=1)), group_of(Ring.uniform(12, 2, vmax=4, t_wait=1))
    ('L<=Vmax', 'L>Vmax')
    """
    spacing = ring.sites // max(len(ring.booths), 1)
    return "L=1" if spacing == 1 else ("L<=Vmax" if spacing <= ring.vmax else "L>Vmax")


def _values(value: object, what: str) -> tuple[int, ...]:
    """One integer or several, each once and in order."""
    values = (value,) if isinstance(value, int) else tuple(value)  # type: ignore[arg-type]
    if not all(isinstance(v, int) and not isinstance(v, bool) for v in values):
        raise ModelError(f"every {what} of the grid must be an integer, got {list(values)}")
    if not values:
        raise ModelError(f"the grid needs at least one {'V_max' if what == 'vmax' else what}, got none")
    return tuple(sorted(set(values)))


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
    max_states: int = MAX_STATES
    rule: str = "tollbooth"

    mode: ClassVar[Literal["exhaustive", "sampled"]] = "exhaustive"
    """How the grid is verified: every state of every sector."""

    def __post_init__(self) -> None:
        for what in ("max_sites", "min_sites", "max_states"):
            value = getattr(self, what)
            if isinstance(value, bool) or not isinstance(value, int):
                raise ModelError(f"the grid's {what} must be an integer, got {value!r}")
        if self.min_sites < 1 or self.max_sites < self.min_sites:
            raise ModelError(f"the grid needs 1 <= min sites <= max sites, got {self.min_sites}..{self.max_sites}")
        for what in ("vmax", "t_wait"):
            object.__setattr__(self, what, _values(getattr(self, what), what))
        if min(self.vmax) < 1:
            raise ModelError(f"every V_max of the grid must be at least 1, got {list(self.vmax)}")
        if min(self.t_wait) < 0:
            raise ModelError(f"every t_wait of the grid must be at least 0, got {list(self.t_wait)}")
        if self.max_states < 1:
            raise ModelError(f"max states must be at least 1, got {self.max_states}")
        Ring(1, (), 1, 0, self.rule)  # the rule's name is checked where every ring's is
        if self.case_count() > MAX_CASES:
            raise ModelError(f"the grid has more than {MAX_CASES:,} (ring, car count) cases; narrow --max-sites, "
                             "--vmax or --t-wait")

    def case_count(self) -> int:
        """The number of (ring, car count) cases, counted without listing them (the count stops as soon
        as it passes :data:`MAX_CASES`).

        >>> Grid().case_count()
        4224
        """
        per_ring, total = len(self.vmax) * len(self.t_wait), 0
        if self.min_sites > MAX_CASES:  # a ring of N sites alone has N cases
            return self.min_sites * per_ring
        for n in range(self.min_sites, self.max_sites + 1):
            total += per_ring * n * sum(1 for k in range(1, n + 1) if n % k == 0)
            if total > MAX_CASES:
                break
        return total

    def rings(self) -> list[Ring]:
        """The grid's rings, smallest first.

        >>> [(r.sites, len(r.booths)) for r in Grid(max_sites=2, vmax=(1,), t_wait=(0,)).rings()]
        [(1, 1), (2, 1), (2, 2)]
        """
        return [
            Ring.uniform(n, k, v, t, self.rule)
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
        """The grid as the JSON of ``verify --json`` gives it.

        >>> Grid(max_sites=2, vmax=(1,), t_wait=(0,)).as_json()["sites"]
        [1, 2]
        """
        return {"sites": [self.min_sites, self.max_sites], "booths": "every divisor of N",
                "vmax": list(self.vmax), "t_wait": list(self.t_wait), "cars": "1..N",
                **({} if self.rule == "tollbooth" else {"rule": self.rule}),
                "max_states": self.max_states, "regime_cases": self.regime_counts()}

    def describe(self) -> list[str]:
        """The lines the verdict table and the report open with.

        >>> print(*Grid(max_sites=2, vmax=(1,), t_wait=(0,)).describe(), sep="\\n")
        grid: N = 1..2, every K | N, V_max [1], t_wait [0], n = 1..N, sectors above 1,000,000,000 states skipped
        cases per piece of Theorem 1: a1 2, a2 0, a3 0, a4 3
        """
        return [f"grid: N = {self.min_sites}..{self.max_sites}, every K | N, V_max {list(self.vmax)}, "
                f"t_wait {list(self.t_wait)}, n = 1..N, sectors above {self.max_states:,} states skipped",
                "cases per piece of Theorem 1: " + ", ".join(f"{k} {v}" for k, v in self.regime_counts().items())]
