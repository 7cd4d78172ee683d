"""A bijection between the state space ``S(N, n)`` and ``0 … |S|-1``, and its exact size.

``S(N, n)`` holds every placement of ``n`` cars on the ``N`` sites and, for each,
every wait ``0 … t_wait`` of the cars on booth sites (the model specification
(docs/model.md), "Orbits, averages").  With ``K`` booths and
``w = t_wait + 1``,

    ``|S(N, n)| = Σ_j C(K, j) · w^j · C(N − K, n − j)``,

``j`` the number of cars on booths (:func:`state_space_size`, exact and cheap
for any ``N``; :func:`state_space_log2` for spaces too large to count).

The index is a *weighted combinatorial number system*: sites are
read in order ``0 … N-1``; at each site an empty site comes first, then a car
with wait ``0, 1, …`` (only ``0`` off booths).  With ``W[i][k]`` the number of
ways to complete sites ``i … N-1`` with ``k`` cars,

    rank(s) = Σ over car sites i of  W[i+1][k_i] + c_i · W[i+1][k_i - 1],

where ``k_i`` is the number of cars from site ``i`` on and ``c_i`` the wait at
``i``.  For a ring without booths (or ``t_wait = 0``) this is the ordinary
combinatorial number system of the placements.  The table ``W`` has
``(N + 1)(n + 1)`` exact ints; :class:`StateIndex` refuses to build one of more
than :data:`TABLE_LIMIT` entries.  Scalar functions use Python ints and are
exact; the vectorized ones use ``int64`` and refuse spaces of ``2^63`` states
or more.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import numpy.typing as npt

from recurrence.batch import SiteArrays, WaitArray
from recurrence.errors import ModelError, ResourceError
from recurrence.model import EMPTY, Ring, State, check_ring
from recurrence.rules import wait_dtype

__all__ = [
    "SIZE_BITS_LIMIT",
    "TABLE_LIMIT",
    "SiteArrays",
    "StateIndex",
    "draw_booth_cars",
    "format_bytes",
    "format_count",
    "format_log2",
    "state_space_exceeds",
    "state_space_log2",
    "state_space_size",
    "table_entries",
]

SIZE_BITS_LIMIT = 2**16
"""Largest bit length of ``|S(N, n)|`` that :func:`state_space_size` counts exactly (about 19 700 digits)."""

TABLE_LIMIT = 100_000_000
"""Most entries ``(N + 1)(n + 1)`` of the completion table a :class:`StateIndex` builds (a few GiB)."""


def _check_cars(ring: Ring, cars: int) -> None:
    check_ring(ring)
    if isinstance(cars, bool) or not isinstance(cars, int):
        raise ModelError(f"the number of cars must be an integer, got {cars!r}")
    if not 0 <= cars <= ring.sites:
        raise ModelError(f"cannot place {cars} cars on {ring.sites} sites")


def _booth_range(ring: Ring, cars: int) -> tuple[int, int, int, int]:
    """``(K, N − K, lo, hi)``: the booth cars ``j`` run over ``lo … hi``."""
    k = len(ring.booths)
    free = ring.sites - k
    return k, free, max(0, cars - free), min(k, cars)


def _log2_comb(n: int, k: int) -> float:
    """``log2 C(n, k)`` for any ``n``: log-gamma below ``2^40``, else Stirling's difference
    ``ln Γ(n+1) − ln Γ(n−m+1)`` written without cancellation (``m = min(k, n−k)``)."""
    m = min(k, n - k)
    if m <= 0:
        return 0.0
    if n < 2**40:
        return (math.lgamma(n + 1) - math.lgamma(m + 1) - math.lgamma(n - m + 1)) / math.log(2)
    if m > 2**1000:
        return math.inf
    q = m / n
    ln = m * math.log(n) - m * (1 - q) * math.log1p(-q) / q - m - 0.5 * math.log1p(-q)
    return (ln - math.lgamma(m + 1)) / math.log(2)


def _largest_term_log2(ring: Ring, cars: int) -> tuple[float, int]:
    """``log2`` of the largest term of the closed form, and the number of terms."""
    _check_cars(ring, cars)
    k, free, lo, hi = _booth_range(ring, cars)
    w = ring.t_wait + 1
    # term(j+1)/term(j) = (k-j)(n-j)w / ((j+1)(free-n+j+1)) decreases in j: find where it drops below 1
    a, b = lo, hi
    while a < b:
        j = (a + b) // 2
        if (k - j) * (cars - j) * w > (j + 1) * (free - cars + j + 1):
            a = j + 1
        else:
            b = j
    if a > 0 and math.log2(w) * a > 2.0**1000:
        return math.inf, hi - lo + 1
    best = _log2_comb(k, a) + (a * math.log2(w) if a else 0.0) + _log2_comb(free, cars - a)
    return best, hi - lo + 1


def state_space_exceeds(ring: Ring, cars: int, bound: int) -> bool:
    """Whether ``|S(N, n)| > bound``, exactly, without counting a space far larger than ``bound``.

    >>> ring = Ring.uniform(10**6, 1, vmax=2, t_wait=0)
    >>> state_space_exceeds(ring, 5 * 10**5, 10**6), state_space_exceeds(ring, 1, 10**6)
    (True, False)
    """
    best, _ = _largest_term_log2(ring, cars)
    if best > math.log2(max(bound, 1)) + 1:  # the largest term alone exceeds the bound
        return True
    return state_space_size(ring, cars) > bound


def state_space_log2(ring: Ring, cars: int) -> float:
    """``log2 |S(N, n)|``, from log-gamma: cheap for any ``N``, for estimates only (a float).

    The largest term of the sum, found by the ratio of consecutive terms
    (which decreases in ``j``), plus ``log2`` of the number of terms: an upper
    estimate within ``log2(K + 1)`` bits (with per-booth waits the largest wait stands for every booth).

    Examples
    --------
    >>> round(state_space_log2(Ring.uniform(20, 2, vmax=3, t_wait=1), 10), 3) >= 18.657
    True
    >>> 38 < state_space_log2(Ring.uniform(10**6, 1, vmax=2, t_wait=0), 2) < 40
    True
    """
    best, terms = _largest_term_log2(ring, cars)
    return best + math.log2(terms)


def state_space_size(ring: Ring, cars: int) -> int:
    """``|S(N, n)|`` as an exact int, from the closed form (no table is built).

    Raises
    ------
    ModelError
        If ``n`` is out of range; :class:`ResourceError` if ``|S|`` has more than :data:`SIZE_BITS_LIMIT` bits.

    Examples
    --------
    >>> state_space_size(Ring.uniform(20, 2, vmax=3, t_wait=1), 10)
    413270
    >>> from math import comb
    >>> state_space_size(Ring(10, (), 2, 3), 4) == comb(10, 4)
    True
    >>> state_space_size(Ring.uniform(10**6, 1, vmax=2, t_wait=0), 3) == comb(10**6, 3)
    True
    """
    bits = state_space_log2(ring, cars)
    if bits > SIZE_BITS_LIMIT:
        raise ResourceError(f"S({ring.sites}, {cars}) has {format_log2(bits)} states, too many to count "
                            f"exactly (at most 2^{SIZE_BITS_LIMIT})")
    k, free, lo, hi = _booth_range(ring, cars)
    if not ring.equal_waits:  # booth b holds a car in t_b + 1 ways: sum_j e_j(t_b + 1) C(N - K, n - j)
        e = _elementary(ring.waits)
        return sum(e[j] * math.comb(free, cars - j) for j in range(lo, hi + 1))
    w = ring.t_wait + 1
    term: int = math.comb(k, lo) * w**lo * math.comb(free, cars - lo)
    total = term
    for j in range(lo, hi):  # each term is an integer, so the exact ratio divides
        term = term * (k - j) * (cars - j) * w // ((j + 1) * (free - cars + j + 1))
        total += term
    return total


def _elementary(waits: tuple[int, ...]) -> list[int]:
    """``e_j`` of the weights ``t_b + 1``: the ways to put a car and its wait on ``j`` of the booths.

    >>> _elementary((0, 1))  # 1, 1 + 2, 1 * 2
    [1, 3, 2]
    """
    e = [1]
    for w, count in Counter(t + 1 for t in waits).items():  # times (1 + w x)^count
        factor = [math.comb(count, i) * w**i for i in range(count + 1)]
        e = [sum(e[i] * factor[j - i] for i in range(max(0, j - count), min(j, len(e) - 1) + 1))
             for j in range(len(e) + count)]
    return e


def _ratio(ring: Ring, cars: int, m: int) -> tuple[int, int]:
    """``term(m + 1) / term(m)`` of the closed form as ``(numerator, denominator)``."""
    k, free, _, _ = _booth_range(ring, cars)
    return (k - m) * (cars - m) * (ring.t_wait + 1), (m + 1) * (free - cars + m + 1)


def _mode(ring: Ring, cars: int) -> int:
    """The ``j`` of the largest term (the ratio of consecutive terms decreases in ``j``)."""
    _, _, a, b = _booth_range(ring, cars)
    while a < b:
        j = (a + b) // 2
        num, den = _ratio(ring, cars, j)
        a, b = (j + 1, b) if num > den else (a, j)
    return a


def draw_booth_cars(ring: Ring, cars: int, below: Callable[[int], int]) -> int:
    """The number of booth cars of a state drawn uniformly from ``S(N, n)``, exactly.

    ``j`` has weight ``C(K, j) w^j C(N − K, n − j)``.  The draw is by rejection
    from an envelope of the weights relative to the largest one: ``1`` on a
    window around it and geometric tails beyond, whose ratios are the exact
    ratios of consecutive terms at the window's ends (the weights are
    log-concave, so this envelope bounds them).  Every probability is a ratio of
    integers, decided by ``below(q)``, a uniform integer in ``0 … q − 1``; no
    term of the sum is ever computed, so it costs the same for any ``N``.

    Examples
    --------
    >>> import random
    >>> ring = Ring.uniform(10**6, 10**5, vmax=3, t_wait=1)
    >>> rng = random.Random(0)
    >>> 62_000 < draw_booth_cars(ring, 5 * 10**5, rng.randrange) < 70_000
    True
    """
    _check_cars(ring, cars)
    if not ring.equal_waits:
        raise ModelError("the exact draw of random states needs one t_wait for every booth")
    _, _, lo, hi = _booth_range(ring, cars)
    mode = _mode(ring, cars)
    right, left = _window(ring, cars, mode, lo, hi)
    rho_r = _ratio(ring, cars, mode + right) if mode + right < hi else (0, 1)
    rho_l = _ratio(ring, cars, mode - left - 1)[::-1] if mode - left > lo else (0, 1)
    # masses of the window and of the tails sum_{i >= 1} rho^i = rho / (1 - rho), over one denominator
    width = right + left + 1
    tr_num, tr_den = rho_r[0], rho_r[1] - rho_r[0]
    tl_num, tl_den = rho_l[0], rho_l[1] - rho_l[0]
    masses = (width * tr_den * tl_den, tr_num * tl_den, tl_num * tr_den)
    while True:
        x = below(sum(masses))
        if x < masses[0]:
            m, envelope = mode - left + x % width, (1, 1)
        else:
            tail_r = x < masses[0] + masses[1]
            num, den = rho_r if tail_r else rho_l
            i = 1
            while below(den) < num:
                i += 1
            m = mode + right + i if tail_r else mode - left - i
            envelope = (num**i, den**i)
        if lo <= m <= hi:
            p_num, p_den = _relative_weight(ring, cars, mode, m)
            # accept with probability (weight / top weight) / envelope
            if below(p_den * envelope[0]) < p_num * envelope[1]:
                return m


def _window(ring: Ring, cars: int, mode: int, lo: int, hi: int) -> tuple[int, int]:
    """Half-widths of the envelope's window: about two standard deviations of the weights."""
    num, den = _ratio(ring, cars, mode)
    num2, den2 = _ratio(ring, cars, min(mode + 1, hi))
    slope = math.log(num * den2 + 1) - math.log(den * num2 + 1) if mode + 1 <= hi else 0.0
    half = math.ceil(2 / math.sqrt(slope)) if slope > 1e-300 else hi - lo
    return min(half, hi - mode), min(half, mode - lo)


def _relative_weight(ring: Ring, cars: int, mode: int, m: int) -> tuple[int, int]:
    """``term(m) / term(mode)`` as ``(numerator, denominator)``, a product of consecutive ratios."""
    nums, dens = [1], [1]
    for j in range(mode, m):  # m > mode: the ratios from mode up
        a, b = _ratio(ring, cars, j)
        nums.append(a)
        dens.append(b)
    for j in range(m, mode):  # m < mode: the inverse ratios down
        a, b = _ratio(ring, cars, j)
        nums.append(b)
        dens.append(a)
    return math.prod(nums), math.prod(dens)


def table_entries(ring: Ring, cars: int) -> int:
    """Entries ``(N + 1)(n + 1)`` of the completion table of :class:`StateIndex`.

    >>> table_entries(Ring(10, (), 1, 0), 4)
    55
    """
    return (ring.sites + 1) * (cars + 1)


def format_count(value: int) -> str:
    """An exact int for a message: with thousands separators, or ``d.dd×10^e`` when long.

    Integer arithmetic only, so any size formats (no float overflow).

    >>> format_count(1234567), format_count(3 * 10**40 + 7), format_count(-5)
    ('1,234,567', '3.00×10^40', '-5')
    """
    if abs(value) < 10**16:
        return f"{value:,}"
    sign, v = ("-" if value < 0 else ""), abs(value)
    e = int((v.bit_length() - 1) * 0.30102999566398120)  # log10(2), an under-estimate of the digits
    while 10 ** (e + 1) <= v:
        e += 1
    scaled = v * 100 // 10**e  # 100 … 999
    return f"{sign}{scaled // 100}.{scaled % 100:02d}×10^{e}"


def format_bytes(n: int) -> str:
    """A byte count for a message, in GiB with two decimals (integer arithmetic: any size).

    >>> format_bytes(3 * 2**29), format_bytes(10**40)
    ('1.50 GiB', '9.31×10^30 GiB')
    """
    hundredths = (n * 100 + 2**29) // 2**30
    if hundredths < 10**16:
        return f"{hundredths // 100}.{hundredths % 100:02d} GiB"
    return f"{format_count(n // 2**30)} GiB"


def format_log2(bits: float) -> str:
    """``about d.dd×10^e`` for the number ``2^bits`` (an estimate, from its logarithm).

    >>> format_log2(10.0), format_log2(2000.0)
    ('about 1,024', 'about 1.15×10^602')
    """
    if bits < 53:
        return f"about {round(2**bits):,}"
    if math.isinf(bits):
        return "more than 10^300"
    e10 = bits * math.log10(2)
    e = math.floor(e10)
    return f"about {10 ** (e10 - e):.2f}×10^{e}"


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
        check_ring(self.ring)
        _check_cars(self.ring, self.cars)
        entries = table_entries(self.ring, self.cars)
        if entries > TABLE_LIMIT:
            raise ResourceError(f"the index of S({self.ring.sites}, {self.cars}) needs a table of "
                                f"{format_count(entries)} exact integers, more than {format_count(TABLE_LIMIT)}")
        object.__setattr__(self, "_table", _completions(self.ring, self.cars))

    @property
    def size(self) -> int:
        """``|S(N, n)|``."""
        return self._table[0][self.cars]

    def weight(self, x: int) -> int:
        """Number of cell values a car may take at site ``x``."""
        return self.ring.wait_at(x) + 1 if x in self.ring.booth_set else 1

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
            raise ResourceError(f"|S| = {self.size} is too large for 64-bit indices")
        return np.array(self._table, dtype=np.int64)

    def rank_batch(
        self, occupied: npt.NDArray[np.bool_], wait: WaitArray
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
        """Vectorized :meth:`unrank`: site-major ``(occupied, wait)`` of shape ``(N, M)``,
        the waits in :func:`~recurrence.rules.wait_dtype` of the ring."""
        table = self._int64_table
        m = indices.shape[0]
        occupied = np.zeros((self.ring.sites, m), dtype=np.bool_)
        wait = np.zeros((self.ring.sites, m), dtype=wait_dtype(self.ring))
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
        w = ring.wait_at(i) + 1 if i in ring.booth_set else 1
        rows.append([nxt[k] + (w * nxt[k - 1] if k else 0) for k in range(cars + 1)])
    return tuple(tuple(row) for row in reversed(rows))
