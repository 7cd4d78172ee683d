"""The rotations that map a ring to itself, and the canonical representatives of their classes.

A ring whose booth set is invariant under the rotation by ``r`` sites (every
uniform ring, with ``r = L``) has a rule ``T`` that commutes with it
(docs/model.md, "One step of ``T``": the rule sees only the cars and the booth
sites).  The rotations by multiples of ``r`` form a cyclic group of
``m = N / r`` elements; its orbits on ``S(N, n)`` are the *rotation classes*.

A state is cut into ``m`` *blocks* of ``r`` consecutive sites and written as
one integer, its *word*: a mixed-radix number whose digit at site ``x`` is
``0`` for an empty site and ``c + 1`` for a car of wait ``c``, site ``0`` the
most significant.  Word order is the order of
:class:`~recurrence.indexing.StateIndex` ranks (both are the lexicographic
order of the sites, empty first, then the waits upwards), and all blocks share
one radix ``R``, so rotating a state by one block is a shift of its word in
base ``R``.  The *representative* of a class is its smallest word (equivalently
its smallest rank): a *necklace* of ``m`` letters, generated directly in
increasing order, without visiting the other states, by the prenecklace
recursion of Fredricksen, Kessler and Maiorana.

Examples
--------
>>> from recurrence.model import Ring, format_state, parse_state
>>> ring = Ring.uniform(6, 2, vmax=2, t_wait=1)
>>> rotation_step(ring), rotation_step(Ring(6, (0, 1), 2, 1))
(3, 6)
>>> rot = Rotations.of(ring)
>>> w = rot.word(parse_state(ring, "[1]00[0]10"))
>>> format_state(ring, rot.state(int(rot.canonical(np.array([w], dtype=np.uint64))[0][0])))
'[0]10[1]00'
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import numpy.typing as npt

from recurrence.batch import WaitArray
from recurrence.indexing import StateIndex, state_space_size
from recurrence.model import EMPTY, Ring, State, check_ring
from recurrence.rules import wait_dtype

__all__ = [
    "BLOCK_LIMIT",
    "Rotations",
    "class_count",
    "cycle_classes",
    "rotate_state",
    "rotation_step",
]

BLOCK_LIMIT = 1 << 22
"""Most values ``R`` one block may take for the quotient engine (its tables have ``R`` entries)."""

TABLE_CELLS = 1 << 22
"""Most cells ``R r`` of the block tables :meth:`Rotations.arrays` looks blocks up in."""

WORD_LIMIT = 1 << 63
"""Words must stay below this (``R^m``): they are unsigned 64-bit integers with room for a shift."""

U64 = npt.NDArray[np.uint64]


def rotation_step(ring: Ring) -> int:
    """The smallest ``r > 0`` such that the rotation by ``r`` sites maps the ring to itself (``N`` if none
    smaller does): the only place that decides which rotations are symmetries.

    The rotation must map every booth onto a booth with the same wait; every rule
    (:mod:`recurrence.rules`) depends only on where the cars are relative to each
    other and to the booths, so it commutes with such a rotation.  ``r`` always
    divides ``N``.

    >>> rotation_step(Ring.uniform(12, 4, 3, 1)), rotation_step(Ring(12, (0, 1, 6, 7), 3, 1))
    (3, 6)
    >>> rotation_step(Ring(12, (), 3, 1)), rotation_step(Ring(12, (0, 5), 3, 1))
    (1, 12)
    >>> rotation_step(Ring(12, (0, 1, 6, 7), 3, (1, 2, 1, 2))), rotation_step(Ring(12, (0, 6), 3, (1, 2)))
    (6, 12)
    """
    check_ring(ring)
    n, booths = ring.sites, ring.booth_set
    for r in range(1, n):
        if n % r == 0 and all((b + r) % n in booths and ring.wait_at((b + r) % n) == ring.wait_at(b)
                              for b in booths):
            return r
    return n


def rotate_state(ring: Ring, state: State, sites: int) -> State:
    """The state moved ``sites`` sites forward round the ring (the reference rotation).

    >>> from recurrence.model import format_state, parse_state
    >>> ring = Ring.uniform(6, 2, vmax=2, t_wait=1)
    >>> format_state(ring, rotate_state(ring, parse_state(ring, "[1]00[0]10"), 3))
    '[0]10[1]00'
    """
    n = ring.sites
    return State(tuple(state.cells[(x - sites) % n] for x in range(n)))


def class_count(ring: Ring, cars: int) -> int:
    """The number of rotation classes of ``S(N, n)``, exactly, by Burnside's lemma.

    The rotation by ``j`` blocks fixes exactly the states of period ``d = gcd(j, m)``
    blocks, which are the states of the first ``d`` blocks with ``n d / m`` cars.

    >>> ring = Ring.uniform(12, 2, vmax=3, t_wait=2)
    >>> class_count(ring, 6), state_space_size(ring, 6)
    (1826, 3612)
    """
    r = rotation_step(ring)
    m = ring.sites // r
    total = 0
    for j in range(m):
        d = math.gcd(j, m)
        if cars * d % m == 0:
            booths = tuple(b for b in ring.booths if b < d * r)
            part = Ring(d * r, booths, ring.vmax, tuple(ring.wait_at(b) for b in booths) or 0, ring.rule)
            total += state_space_size(part, cars * d // m)
    return total // m


def cycle_classes(
    ring: Ring, index: StateIndex, cycle_states: npt.NDArray[np.int64], cycle_starts: npt.NDArray[np.int64]
) -> tuple[int, ...]:
    """For each cycle, the first cycle (in the given order) that is a rotation of it.

    Two cycles are rotations of each other iff their states have the same smallest rank over all
    rotations; the key is computed from the ranks of every rotation of every recurrent state.

    Four one-state "cycles" of ``S(4, 1)`` with booths at 0 and 2 (index 0 is ``[0]0[0]1``, index 2 its
    rotation by two sites):

    >>> ring = Ring.uniform(4, 2, vmax=1, t_wait=0)
    >>> index = StateIndex(ring, 1)
    >>> cycle_classes(ring, index, np.array([0, 1, 2, 3]), np.array([0, 1, 2, 3]))
    (0, 1, 0, 1)
    """
    count = int(cycle_starts.size)
    r = rotation_step(ring)
    if count == 0 or r == ring.sites:
        return tuple(range(count))
    occupied, wait = index.unrank_batch(np.asarray(cycle_states, dtype=np.int64))
    key = index.rank_batch(occupied, wait)
    for j in range(1, ring.sites // r):
        key = np.minimum(key, index.rank_batch(np.roll(occupied, j * r, axis=0), np.roll(wait, j * r, axis=0)))
    per_cycle = np.minimum.reduceat(key, cycle_starts).tolist()
    first: dict[int, int] = {}
    return tuple(first.setdefault(k, i) for i, k in enumerate(per_cycle))


@dataclass(frozen=True, eq=False)
class Rotations:
    """The rotation group of a ring acting on words; built by :meth:`of` (``None`` without symmetry).

    Attributes
    ----------
    ring : Ring
    step : int
        ``r``, the sites of one block (:func:`rotation_step`).
    blocks : int
        ``m = N / r``, the order of the group.
    radix : int
        ``R``, the values one block takes.
    place : ndarray of uint64
        The place value of each site's digit in the word.
    site_radix : tuple of int
        The values each site's digit takes: 2, or ``t_b + 2`` on booth ``b`` (its wait plus two).
    """

    ring: Ring
    step: int
    blocks: int
    radix: int
    place: U64
    site_radix: tuple[int, ...]

    @classmethod
    def of(cls, ring: Ring) -> Rotations | None:
        """The group of ``ring``, or ``None`` when it is trivial (``m = 1``) or its words or block tables
        would not fit (``R^m >= 2^63`` or ``R >`` :data:`BLOCK_LIMIT`): such rings are explored whole.

        >>> Rotations.of(Ring.uniform(12, 4, 3, 1)).radix, Rotations.of(Ring(12, (0, 5), 3, 1))
        (12, None)
        """
        r = rotation_step(ring)
        m = ring.sites // r
        digits = tuple(ring.wait_at(x) + 2 if x in ring.booth_set else 2 for x in range(ring.sites))
        radix = math.prod(digits[:r])
        if m == 1 or radix > BLOCK_LIMIT or radix**m >= WORD_LIMIT:
            return None
        place = [1] * ring.sites
        for x in range(ring.sites - 2, -1, -1):
            place[x] = place[x + 1] * digits[x + 1]
        return cls(ring, r, m, radix, np.array(place, dtype=np.uint64), digits)

    # --- words ---------------------------------------------------------------------------------

    def word(self, state: State) -> int:
        """The word of one state (the reference: a sum of digits times place values)."""
        return sum((c + 1) * int(p) for c, p in zip(state.cells, self.place.tolist(), strict=True) if c != EMPTY)

    def state(self, word: int) -> State:
        """The state of a word."""
        cells = []
        for p, d in zip(self.place.tolist(), self.site_radix, strict=True):
            cells.append((word // p) % d - 1)
        return State(tuple(cells))

    def words(self, occupied: npt.NDArray[np.bool_], wait: WaitArray) -> U64:
        """Vectorized :meth:`word` of site-major arrays of shape ``(N, M)``."""
        out = np.zeros(occupied.shape[1], dtype=np.uint64)
        for x in range(self.ring.sites):
            digit = occupied[x].astype(np.uint64)
            if self.site_radix[x] > 2:
                digit *= wait[x].astype(np.uint64) + np.uint64(1)
            out += digit * self.place[x]
        return out

    def arrays(self, words: U64) -> tuple[npt.NDArray[np.bool_], WaitArray]:
        """Vectorized :meth:`state`: site-major ``(occupied, wait)``, the waits in the ring's wait dtype.

        The words are cut into blocks and each block is looked up in a table of its sites (when the
        table has at most :data:`TABLE_CELLS` cells), else every digit is divided out."""
        if self.radix * self.step > TABLE_CELLS:
            return self._arrays_by_division(words)
        occ_table, wait_table = self._block_tables
        n, r, size = self.ring.sites, self.step, words.shape[0]
        occupied = np.empty((n, size), dtype=np.bool_)
        wait = np.zeros((n, size), dtype=wait_dtype(self.ring))
        rest, radix = words.copy(), np.uint64(self.radix)
        for j in reversed(range(self.blocks)):
            block = (rest % radix).astype(np.intp)
            rest //= radix
            for i in range(r):
                occupied[j * r + i] = occ_table[i][block]
                if self.site_radix[i] > 2:
                    wait[j * r + i] = wait_table[i][block]
        return occupied, wait

    @cached_property
    def _block_tables(self) -> tuple[npt.NDArray[np.bool_], WaitArray]:
        """Per site of a block, its occupancy and wait for each block value (shape ``(r, R)``)."""
        codes = np.arange(self.radix, dtype=np.int64)
        occ = np.empty((self.step, self.radix), dtype=np.bool_)
        wait = np.zeros((self.step, self.radix), dtype=wait_dtype(self.ring))
        for i in reversed(range(self.step)):
            digit = codes % self.site_radix[i]
            codes = codes // self.site_radix[i]
            occ[i], wait[i] = digit > 0, np.maximum(digit - 1, 0)
        return occ, wait

    def _arrays_by_division(self, words: U64) -> tuple[npt.NDArray[np.bool_], WaitArray]:
        """:meth:`arrays` digit by digit (place values)."""
        n, size = self.ring.sites, words.shape[0]
        occupied = np.empty((n, size), dtype=np.bool_)
        wait = np.zeros((n, size), dtype=wait_dtype(self.ring))
        for x in range(n):
            digit = (words // self.place[x]) % np.uint64(self.site_radix[x])
            occupied[x] = digit > 0
            if self.site_radix[x] > 2:
                wait[x] = np.where(digit > 0, digit - np.uint64(1), 0)
        return occupied, wait

    def rotate(self, words: U64, blocks: int = 1) -> U64:
        """The words of the states moved ``blocks`` blocks forward (``blocks * r`` sites).

        >>> from recurrence.model import format_state, parse_state
        >>> ring = Ring.uniform(6, 2, vmax=2, t_wait=1)
        >>> rot = Rotations.of(ring)
        >>> w = np.array([rot.word(parse_state(ring, "[1:1]00[0]10"))], dtype=np.uint64)
        >>> format_state(ring, rot.state(int(rot.rotate(w)[0])))
        '[0]10[1:1]00'
        """
        r, top = np.uint64(self.radix), np.uint64(self.radix ** (self.blocks - 1))
        out = words.copy()
        for _ in range(blocks % self.blocks):
            out = (out % r) * top + out // r
        return out

    def canonical(self, words: U64) -> tuple[U64, npt.NDArray[np.int64]]:
        """The representative of each word's class and the least ``j`` with ``rotate(word, j)`` equal to it.

        >>> rot = Rotations.of(Ring.uniform(4, 2, vmax=1, t_wait=0))
        >>> [rot.state(w).cells for w in (1, 4)], [c.tolist() for c in rot.canonical(np.array([1, 4], np.uint64))]
        ([(-1, -1, -1, 0), (-1, 0, -1, -1)], [[1, 1], [0, 1]])
        """
        best, offset, cur = words.copy(), np.zeros(words.shape[0], dtype=np.int64), words
        for j in range(1, self.blocks):
            cur = self.rotate(cur)
            better = cur < best
            best = np.where(better, cur, best)
            offset[better] = j
        return best, offset

    def period(self, words: U64) -> npt.NDArray[np.int64]:
        """The size of each word's class: the least ``q >= 1`` with ``rotate(word, q) == word``.

        >>> rot = Rotations.of(Ring.uniform(4, 2, vmax=1, t_wait=0))
        >>> rot.period(np.array([1, 5], dtype=np.uint64)).tolist()  # one car; a car in each block
        [2, 1]
        """
        out = np.full(words.shape[0], self.blocks, dtype=np.int64)
        cur = words
        for q in range(1, self.blocks):
            cur = self.rotate(cur)
            if self.blocks % q == 0:
                out = np.where((cur == words) & (out == self.blocks), q, out)
        return out

    # --- the representatives -------------------------------------------------------------------

    def block_cars(self) -> npt.NDArray[np.int64]:
        """The number of cars of each block value ``0 … R − 1``.

        >>> Rotations.of(Ring.uniform(4, 2, vmax=1, t_wait=1)).block_cars().tolist()  # booth digit 0..2, site 0..1
        [0, 1, 1, 2, 1, 2]
        """
        cars = np.zeros(self.radix, dtype=np.int64)
        codes = np.arange(self.radix, dtype=np.int64)
        for d in reversed(self.site_radix[:self.step]):
            cars += (codes % d) > 0
            codes //= d
        return cars

    def representatives(self, cars: int, chunk: int) -> Iterator[tuple[U64, npt.NDArray[np.int64]]]:
        """The representatives of the classes of ``S(N, n)`` in increasing order, in pieces of at most
        about ``chunk``, with each class's size.

        Prefixes of ``t`` blocks are prenecklaces with their period ``p``; a block ``b`` extends one iff
        ``b >=`` its block ``t − p`` (the period grows to ``t + 1`` when ``b`` is larger), and the cars
        left must fit in the blocks left.  A full word is a representative iff ``p`` divides ``m``; ``p``
        is then its class size.

        >>> from recurrence.model import format_state
        >>> ring = Ring.uniform(4, 2, vmax=1, t_wait=0)
        >>> rot = Rotations.of(ring)
        >>> [([format_state(ring, rot.state(w)) for w in ws.tolist()], q.tolist())
        ...  for ws, q in rot.representatives(2, 64)]
        [(['[0]0[1]1', '[0]1[0]1', '[0]1[1]0', '[1]0[1]0'], [2, 1, 2, 1])]
        """
        per = self.block_cars()
        groups = [np.flatnonzero(per == c).astype(np.uint64) for c in range(self.step + 1)]
        start = np.arange(self.radix, dtype=np.uint64), per.astype(np.int32), np.ones(self.radix, dtype=np.int32)
        yield from self._grow(*start, 1, cars, per, groups, chunk)

    def _grow(self, prefix: U64, used: npt.NDArray[np.int32], period: npt.NDArray[np.int32], t: int, cars: int,
              per: npt.NDArray[np.int64], groups: list[npt.NDArray[np.uint64]],
              chunk: int) -> Iterator[tuple[U64, npt.NDArray[np.int64]]]:
        """The representatives extending prenecklaces of ``t`` blocks, depth first in pieces (so that no
        level holds more than about ``chunk`` prefixes), in increasing order."""
        m = self.blocks
        keep = (used <= cars) & (cars - used <= (m - t) * self.step)
        prefix, used, period = prefix[keep], used[keep], period[keep]
        step = max(1, chunk // self.radix)
        for a in range(0, prefix.size, step):
            piece = prefix[a:a + step], used[a:a + step], period[a:a + step]
            if t == m - 1:
                words, size = self._close(*piece, cars, groups, np.uint64(self.radix))
                if words.size:
                    yield words, size
            else:
                yield from self._grow(*self._extend(*piece, t, per), t + 1, cars, per, groups, chunk)

    def _bound(self, prefix: U64, period: npt.NDArray[np.int32]) -> U64:
        """Block ``t − p`` of each prefix: the least block that may follow it."""
        radix = self.radix
        scale = np.array([radix**k for k in range(self.blocks)], dtype=np.uint64)
        return (prefix // scale[period - 1]) % np.uint64(radix)

    def _extend(self, prefix: U64, used: npt.NDArray[np.int32], period: npt.NDArray[np.int32], t: int,
                per: npt.NDArray[np.int64]) -> tuple[U64, npt.NDArray[np.int32], npt.NDArray[np.int32]]:
        """Every prenecklace of ``t + 1`` blocks, in increasing order, from those of ``t`` blocks."""
        low = self._bound(prefix, period).astype(np.int64)
        count = self.radix - low
        owner = np.repeat(np.arange(prefix.size), count)
        first = np.cumsum(count) - count
        block = (np.arange(owner.size) - first[owner] + low[owner]).astype(np.int64)
        new_period = np.where(block == low[owner], period[owner], t + 1)
        return (prefix[owner] * np.uint64(self.radix) + block.astype(np.uint64),
                (used[owner] + per[block]).astype(np.int32), new_period.astype(np.int32))

    def _close(self, prefix: U64, used: npt.NDArray[np.int32], period: npt.NDArray[np.int32], cars: int,
               groups: list[npt.NDArray[np.uint64]], big: np.uint64) -> tuple[U64, npt.NDArray[np.int64]]:
        """The representatives whose first ``m − 1`` blocks are the given prefixes (increasing)."""
        need = cars - used
        low = self._bound(prefix, period)
        words, sizes = [], []
        starts = np.zeros(prefix.size, dtype=np.int64)
        counts = np.zeros(prefix.size, dtype=np.int64)
        for c in np.unique(need).tolist():
            at = need == c
            starts[at] = np.searchsorted(groups[c], low[at])
            counts[at] = groups[c].size - starts[at]
        owner = np.repeat(np.arange(prefix.size), counts)
        pos = np.arange(owner.size) - (np.cumsum(counts) - counts)[owner] + starts[owner]
        block = np.empty(owner.size, dtype=np.uint64)
        for c in np.unique(need).tolist():
            at = need[owner] == c
            block[at] = groups[c][pos[at]]
        q = np.where(block == low[owner], period[owner], self.blocks)
        ok = self.blocks % q == 0
        words.append((prefix[owner] * big + block)[ok])
        sizes.append(q[ok])
        return np.concatenate(words), np.concatenate(sizes)

