"""A read-only view of one sector ``S(N, n)``: its recurrent states, for writing claims.

A :class:`Sector` holds the recurrent states of one ring and car count, cycle
after cycle, both as :class:`~recurrence.model.State` objects
(:meth:`Sector.states`, :meth:`Sector.cycles`) and as site-major numpy arrays
(``occupied``, ``wait``, ``speed``, ``blocked``, ``blocker``, …: shape
``(N, R)``, one column per recurrent state).  A claim may be a plain loop over
the states or a vectorized predicate over the arrays; either way it reports a
failure with :meth:`Sector.witness`.  Every array, the exploration's included,
is read-only, so one claim cannot disturb the next.

Terms (docs/model.md, "The paper's other claims"): a car that may move is
*blocked* when ``v < min(V_max, b)``; its *blocker* is the first waiting car met
walking forward through its own cluster, else the first car ahead of the
cluster's leader.  On a full ring there is no leader: the walk goes once round
the ring, and a ring with no waiting car gives the car directly ahead.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from fractions import Fraction
from functools import cached_property
from typing import Any

import numpy as np
import numpy.typing as npt

from recurrence.batch import batch_speeds, booth_caps, booth_mask
from recurrence.errors import ModelError
from recurrence.exploration.explored import Explored
from recurrence.exploration.summary import Attractor
from recurrence.model import EMPTY, Ring, State
from recurrence.records import Witness
from recurrence.rules import step

__all__ = ["SecondImages", "Sector", "StateSpaceNeeded"]

BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.int64]


def _frozen(a: npt.NDArray[Any]) -> npt.NDArray[Any]:
    a.flags.writeable = False
    return a


class StateSpaceNeeded(ModelError):
    """A claim asked for the whole state space of a sector built from given cycles."""


def _state_of(occupied: BoolArray, wait: npt.NDArray[Any], column: int) -> State:
    occ, w = occupied[:, column].tolist(), wait[:, column].tolist()
    return State(tuple(int(c) if o else EMPTY for o, c in zip(occ, w, strict=True)))


@dataclass(frozen=True, eq=False)
class SecondImages:
    """States known to lie in ``T²(S)`` without being known recurrent: ``T²(x0)`` of given ``x0``.

    Column ``p`` of ``occupied``/``wait`` is ``T²`` of column ``p`` of
    ``start_occupied``/``start_wait`` (all site-major, shape ``(N, M)``).

    Examples
    --------
    >>> from recurrence.model import parse_state
    >>> from recurrence.rules import step
    >>> ring = Ring.uniform(5, 1, vmax=2, t_wait=1)
    >>> x0 = parse_state(ring, "[0]1100")
    >>> img = SecondImages.of(ring, [x0])
    >>> img.state(0) == step(ring, step(ring, x0).state).state, img.start(0) == x0
    (True, True)
    """

    occupied: BoolArray
    wait: npt.NDArray[np.integer[Any]]
    start_occupied: BoolArray
    start_wait: npt.NDArray[np.integer[Any]]

    def __post_init__(self) -> None:
        for a in (self.occupied, self.wait, self.start_occupied, self.start_wait):
            _frozen(a)

    @classmethod
    def of(cls, ring: Ring, starts: list[State]) -> SecondImages:
        """``T²`` of each given state, by the reference step (small examples and tests)."""
        images = [step(ring, step(ring, s).state).state for s in starts]
        return cls(*_site_major(ring, images), *_site_major(ring, starts))

    @property
    def size(self) -> int:
        """The number of states ``M``."""
        return int(self.occupied.shape[1])

    def state(self, column: int) -> State:
        """``T²`` of the start in ``column``."""
        return _state_of(self.occupied, self.wait, column)

    def start(self, column: int) -> State:
        """The state whose second image is in ``column``."""
        return _state_of(self.start_occupied, self.start_wait, column)


def _site_major(ring: Ring, states: list[State]) -> tuple[BoolArray, IntArray]:
    occ = np.array([[c != EMPTY for c in s.cells] for s in states], dtype=np.bool_).T
    wait = np.array([[max(c, 0) for c in s.cells] for s in states], dtype=np.int64).T
    return (np.ascontiguousarray(occ.reshape(ring.sites, -1)),
            np.ascontiguousarray(wait.reshape(ring.sites, -1)))


@dataclass(frozen=True, eq=False)
class Sector:
    """The recurrent states of one ``S(N, n)``.

    Columns are the recurrent states cycle after cycle, each cycle in orbit
    order: cycle ``i`` starts at column ``cycle_starts[i]`` and has
    ``periods[i]`` states, and ``successor[p]`` is the column of ``T`` of
    column ``p``.  Build one from a whole exploration (:meth:`from_exploration`)
    or from given cycles (:meth:`from_cycles`, for hand-made examples).

    Attributes
    ----------
    ring : Ring
    cars : int
    occupied, wait : ndarray, shape (N, R)
        Whether site ``x`` of recurrent state ``p`` holds a car, and its wait.
    cycle_starts, periods : ndarray of int64
    exploration : Explored or None
        The whole state space, when the sector was built from it (needed by
        claims about ``T^k(S)`` or basins); on a ring with a rotation symmetry
        it is explored on rotation classes, and answers as the whole space
        through the :class:`~recurrence.exploration.explored.Explored` protocol
        (read it only through the protocol: the engine on classes names its
        per-class arrays apart, so that code indexing the whole space's
        ``successor`` fails instead of misreading).
    second_images : SecondImages or None
        States known to lie in ``T²(S)`` besides the recurrent ones (a sampled
        sector: the second images of its sampled initial states), for claims
        about ``T²(S)`` when there is no exploration.

    Examples
    --------
    >>> from recurrence.model import parse_state
    >>> ring = Ring.uniform(5, 1, vmax=2, t_wait=1)
    >>> sec = Sector.from_cycles(ring, [[parse_state(ring, "[1]0101"), parse_state(ring, "[1:1]1010")]])
    >>> sec.density, sec.periods.tolist(), sec.blocked[:, 0].tolist()
    (Fraction(3, 5), [2], [True, False, True, False, False])
    >>> [s.cars for s in sec.states()]
    [(0, 2, 4), (0, 1, 3)]
    """

    ring: Ring
    cars: int
    occupied: BoolArray
    wait: npt.NDArray[np.integer[Any]]
    cycle_starts: IntArray
    periods: IntArray
    exploration: Explored | None = None
    second_images: SecondImages | None = None

    def __post_init__(self) -> None:
        for a in (self.occupied, self.wait, self.cycle_starts, self.periods):
            _frozen(a)

    @classmethod
    def from_exploration(cls, e: Explored) -> Sector:
        """The recurrent states of a whole exploration (:func:`recurrence.exploration.explore`), in the
        order of the whole space's cycles whether it was explored whole or on rotation classes."""
        occ, wait = e.index.unrank_batch(e.cycle_states)
        e.freeze()  # shared by every claim of the sector: none may change it
        return cls(e.ring, e.cars, occ, wait, np.array(e.cycle_starts, dtype=np.int64),
                   np.array(e.periods, dtype=np.int64), e)

    @classmethod
    def from_cycles(cls, ring: Ring, cycles: list[list[State]], second_images: SecondImages | None = None) -> Sector:
        """A sector holding just the given cycles (each a list of states in orbit order), and optionally
        further states known to lie in ``T²(S)``."""
        states = [s for c in cycles for s in c]
        if not states:
            raise ModelError("a sector needs at least one cycle of at least one state")
        periods = np.array([len(c) for c in cycles], dtype=np.int64)
        starts = np.concatenate(([0], np.cumsum(periods)[:-1])).astype(np.int64)
        return cls(ring, states[0].n_cars, *_site_major(ring, states), starts, periods,
                   second_images=second_images)

    # --- the states ----------------------------------------------------------------------------

    @property
    def density(self) -> Fraction:
        """``ρ = n/N``."""
        return Fraction(self.cars, self.ring.sites)

    @property
    def size(self) -> int:
        """The number of recurrent states ``R`` (columns)."""
        return int(self.occupied.shape[1])

    def state(self, column: int) -> State:
        """The recurrent state in ``column``."""
        return _state_of(self.occupied, self.wait, column)

    def states(self) -> Iterator[State]:
        """Every recurrent state, cycle after cycle, each cycle in orbit order."""
        return (self.state(p) for p in range(self.size))

    def cycles(self) -> Iterator[tuple[State, ...]]:
        """Every cycle as a tuple of states in orbit order."""
        for start, period in zip(self.cycle_starts.tolist(), self.periods.tolist(), strict=True):
            yield tuple(self.state(p) for p in range(start, start + period))

    @property
    def explored(self) -> Explored:
        """The whole state space; an error for a sector built from given cycles."""
        if self.exploration is None:
            raise StateSpaceNeeded("this claim needs the whole state space, not just given cycles")
        return self.exploration

    def attractors(self) -> tuple[Attractor, ...]:
        """The attractor table of the whole state space (period, ``⟨V⟩``, basin, representative)."""
        return self.explored.attractors()

    @cached_property
    def mean_speeds(self) -> tuple[Fraction, ...]:
        """``⟨V⟩`` of each cycle, exactly (computed from :attr:`speed`)."""
        sums = np.add.reduceat(self.speed.sum(axis=0), self.cycle_starts).tolist()
        n = max(self.cars, 1)  # no cars: every speed is 0
        return tuple(Fraction(int(s), n * int(p)) for s, p in zip(sums, self.periods.tolist(), strict=True))

    # --- the arrays ----------------------------------------------------------------------------

    @cached_property
    def cycle_of(self) -> IntArray:
        """Per column, the index of its cycle."""
        return _frozen(np.repeat(np.arange(self.periods.size), self.periods))

    @cached_property
    def successor(self) -> IntArray:
        """Per column, the column of its image under ``T``."""
        starts, periods = self.cycle_starts[self.cycle_of], self.periods[self.cycle_of]
        return _frozen(starts + (np.arange(self.cycle_of.size) - starts + 1) % periods)

    @cached_property
    def speed(self) -> IntArray:
        """Per site, the speed of its car in the step from each state (``0`` on empty sites)."""
        return _frozen(batch_speeds(self.ring, self.occupied, self.wait).astype(np.int64))  # type: ignore[arg-type]

    @cached_property
    def caps(self) -> IntArray:
        """Per site, ``min(V_max, b)``: the speed the road allows."""
        return _frozen(booth_caps(self.ring).astype(np.int64))

    @cached_property
    def waiting(self) -> BoolArray:
        """Per site, whether it holds a car waiting on a booth (wait ``> 0``)."""
        return _frozen(self.occupied & (self.wait > 0))

    @cached_property
    def blocked(self) -> BoolArray:
        """Per site, whether its car may move but goes slower than ``min(V_max, b)``."""
        return _frozen(self.occupied & ~self.waiting & (self.speed < self.caps[:, None]))

    @cached_property
    def blocker(self) -> IntArray:
        """Per site of each state, the site of that car's blocker (the walk of the module docstring)."""
        occ, n = self.occupied, self.ring.sites
        ahead = np.broadcast_to(((np.arange(n) + 1) % n)[:, None], occ.shape)
        next_car = ahead.copy()  # first car strictly ahead: x+1 if occupied, else carried back
        for _ in range(2):
            for x in range(n - 1, -1, -1):
                a = (x + 1) % n
                next_car[x] = np.where(occ[a], a, next_car[a])
        blocker = ahead.copy()  # on a full ring without waiting cars: the car directly ahead
        for _ in range(2):
            for x in range(n - 1, -1, -1):
                a = (x + 1) % n
                inner = np.where(self.waiting[a], a, blocker[a])
                blocker[x] = np.where(occ[a], inner, next_car[x])
        return _frozen(blocker.astype(np.int64))

    @cached_property
    def cluster_on_booth(self) -> BoolArray:
        """Per site of each state, whether the car's cluster holds a booth site."""
        occ, n, booth = self.occupied, self.ring.sites, booth_mask(self.ring)
        behind = np.broadcast_to(booth[:, None], occ.shape).copy()
        for _ in range(2):  # booth seen from the cluster's tail up to here
            for x in range(n):
                behind[x] = booth[x] | (occ[(x - 1) % n] & behind[(x - 1) % n])
        out = behind.copy()
        for _ in range(2):  # carried back from the cluster's head
            for x in range(n - 1, -1, -1):
                out[x] = np.where(occ[(x + 1) % n], out[(x + 1) % n], behind[x])
        return _frozen(out & occ)

    @cached_property
    def departures(self) -> BoolArray:
        """``(K, R)``: whether each booth's car leaves it in the step from each state."""
        booths = list(self.ring.booths)
        return _frozen(self.occupied[booths] & (self.speed[booths] > 0))

    # --- reporting -----------------------------------------------------------------------------

    def witness(self, where: int | State, note: str, start: State | None = None) -> Witness:
        """A :class:`~recurrence.records.Witness` for the state in a column, or for a given state.

        ``start`` is where its space-time diagram begins (default: the state itself).
        """
        if isinstance(where, State):
            state = where
        elif isinstance(where, int | np.integer) and not isinstance(where, bool) and 0 <= where < self.size:
            state = self.state(int(where))
        else:
            raise ModelError(f"a witness needs a State or a column 0..{self.size - 1}, got {where!r}")
        return Witness(self.ring, self.cars, state, note, start)
