"""A bijection between the state space ``S(N, n)`` and ``0 … |S|-1``.

``S(N, n)`` holds every placement of ``n`` cars on the ``N`` sites and, for each,
every wait ``0 … t_wait`` of the cars on booth sites (MODEL.md, "Speeds, orbits,
averages").  The index is a *weighted combinatorial number system*: sites are
read in order ``0 … N-1``; at each site an empty site comes first, then a car
with wait ``0, 1, …`` (only ``0`` off booths).  With ``W[i][k]`` the number of
ways to complete sites ``i … N-1`` with ``k`` cars,

    rank(s) = Σ over car sites i of  W[i+1][k_i] + c_i · W[i+1][k_i - 1],

where ``k_i`` is the number of cars from site ``i`` on and ``c_i`` the wait at
``i``.  For a ring without booths (or ``t_wait = 0``) this is the ordinary
combinatorial number system of the placements.  Scalar functions use Python
ints and are exact for any ``N``; the vectorized ones use ``int64`` and refuse
spaces of ``2^63`` states or more.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import numpy.typing as npt

from recurrence.model import EMPTY, ModelError, Ring, State, _check_ring

__all__ = ["SiteArrays", "StateIndex", "state_space_size"]

SiteArrays = tuple[npt.NDArray[np.bool_], npt.NDArray[np.int8]]
"""A batch of states, site-major: ``occupied`` and ``wait``, each of shape ``(N, M)``."""


def state_space_size(ring: Ring, cars: int) -> int:
    """``|S(N, n)|`` as an exact int.

    Examples
    --------
    >>> state_space_size(Ring.uniform(20, 2, vmax=3, t_wait=1), 10)
    413270
    >>> from math import comb
    >>> state_space_size(Ring(10, (), 2, 3), 4) == comb(10, 4)
    True
    """
    return StateIndex(ring, cars).size


@dataclass(frozen=True)
class StateIndex:
    """The ranking of ``S(N, n)`` for one ring and car count.

    Examples
    --------
    >>> from recurrence.model import parse_state, format_state
    >>> ring = Ring.uniform(12, 2, vmax=3, t_wait=2)
    >>> index = StateIndex(ring, 6)
    >>> i = index.rank(parse_state(ring, "[0]01110[1:1]00101"))
    >>> format_state(ring, index.unrank(i))
    '[0]01110[1:1]00101'
    """

    ring: Ring
    cars: int
    _table: tuple[tuple[int, ...], ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        _check_ring(self.ring)
        if isinstance(self.cars, bool) or not isinstance(self.cars, int):
            raise ModelError(f"the number of cars must be an integer, got {self.cars!r}")
        if not 0 <= self.cars <= self.ring.sites:
            raise ModelError(f"cannot place {self.cars} cars on {self.ring.sites} sites")
        object.__setattr__(self, "_table", _completions(self.ring, self.cars))

    @property
    def size(self) -> int:
        """``|S(N, n)|``."""
        return self._table[0][self.cars]

    def weight(self, x: int) -> int:
        """Number of cell values a car may take at site ``x``."""
        return self.ring.t_wait + 1 if x in self.ring.booth_set else 1

    def rank(self, state: State) -> int:
        """The index of ``state`` (exact, any size)."""
        if state.n_cars != self.cars or len(state.cells) != self.ring.sites:
            raise ModelError(f"the state is not in S({self.ring.sites}, {self.cars})")
        r, k = 0, self.cars
        for i, c in enumerate(state.cells):
            if c != EMPTY:
                r += self._table[i + 1][k] + c * self._table[i + 1][k - 1]
                k -= 1
        return r

    def unrank(self, index: int) -> State:
        """The state with the given index."""
        if not 0 <= index < self.size:
            raise ModelError(f"index {index} is outside 0..{self.size - 1}")
        cells, r, k = [], index, self.cars
        for i in range(self.ring.sites):
            empty = self._table[i + 1][k]
            if r < empty:
                cells.append(EMPTY)
                continue
            r -= empty
            c, r = divmod(r, self._table[i + 1][k - 1])
            cells.append(c)
            k -= 1
        return State(tuple(cells))

    @cached_property
    def _int64_table(self) -> npt.NDArray[np.int64]:
        if self.size >= 2**63:
            raise ModelError(f"|S| = {self.size} is too large for 64-bit indices")
        return np.array(self._table, dtype=np.int64)

    def rank_batch(
        self, occupied: npt.NDArray[np.bool_], wait: npt.NDArray[np.int8]
    ) -> npt.NDArray[np.int64]:
        """Vectorized :meth:`rank` of site-major arrays of shape ``(N, M)``."""
        table = self._int64_table
        r = np.zeros(occupied.shape[1], dtype=np.int64)
        k = np.full(occupied.shape[1], self.cars, dtype=np.int64)
        for i in range(self.ring.sites):
            car = occupied[i]
            below = np.maximum(k - 1, 0)
            term = table[i + 1][k] + wait[i].astype(np.int64) * table[i + 1][below]
            r += np.where(car, term, 0)
            k -= car
        return r

    def unrank_batch(self, indices: npt.NDArray[np.int64]) -> SiteArrays:
        """Vectorized :meth:`unrank`: site-major ``(occupied, wait)`` of shape ``(N, M)``."""
        table = self._int64_table
        m = indices.shape[0]
        occupied = np.zeros((self.ring.sites, m), dtype=np.bool_)
        wait = np.zeros((self.ring.sites, m), dtype=np.int8)
        r = indices.astype(np.int64, copy=True)
        k = np.full(m, self.cars, dtype=np.int64)
        for i in range(self.ring.sites):
            empty = table[i + 1][k]
            car = r >= empty
            occupied[i] = car
            r -= np.where(car, empty, 0)
            if self.weight(i) > 1:
                per = table[i + 1][np.maximum(k - 1, 0)]
                c = np.where(car, r // np.maximum(per, 1), 0)
                wait[i] = c
                r -= c * per
            k -= car
        return occupied, wait


def _completions(ring: Ring, cars: int) -> tuple[tuple[int, ...], ...]:
    """``W[i][k]`` for ``i = 0 … N`` and ``k = 0 … n`` (Python ints)."""
    rows = [[1] + [0] * cars]
    for i in reversed(range(ring.sites)):
        nxt = rows[-1]
        w = ring.t_wait + 1 if i in ring.booth_set else 1
        rows.append([nxt[k] + (w * nxt[k - 1] if k else 0) for k in range(cars + 1)])
    return tuple(tuple(row) for row in reversed(rows))
