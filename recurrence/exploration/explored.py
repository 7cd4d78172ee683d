"""What every exploration of a sector answers: the :class:`Explored` protocol.

An exploration of ``S(N, n)`` is done on the whole space
(:class:`~recurrence.exploration.whole.Exploration`) or, on a ring mapped to
itself by a rotation, on the rotation classes
(:class:`~recurrence.exploration.quotient.QuotientExploration`).  Both answer as
the whole space does, state by (full) index: the recurrent states cycle by
cycle, heights, attractors, transients, the images ``T^k(S)``, the attractor
table and the summary.  Code above the engines reads an exploration only
through this protocol, never by asking which engine made it.

A scan over every state is a scan over the engine's *representatives*
(:meth:`Explored.representatives`): every state once for the whole space, the
smallest state of each rotation class on classes, each weighted by the number
of states it stands for.  That is enough for any question whose answer is the
same on every rotation of a state (a pattern anchored at every site, a height),
and the scan's first representative of greatest height is the whole space's
first state of greatest height.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
import numpy.typing as npt

from recurrence.batch import WaitArray
from recurrence.exploration.summary import Attractor, StateSpace
from recurrence.indexing import StateIndex
from recurrence.model import Ring, State

__all__ = ["Explored", "Representatives"]


@dataclass(frozen=True, eq=False)
class Representatives:
    """A chunk of an exploration's representatives, in increasing order of their states' indices.

    Attributes
    ----------
    keys : ndarray of int64
        What names each representative to :meth:`Explored.representative` (a state's index, or a class).
    occupied, wait : ndarray, shape (N, M)
        The representatives' states, site-major.
    weights : ndarray of int64
        The number of states each stands for (``1``, or its class's size).
    heights : ndarray of uint32
        Each one's height (:data:`~recurrence.graph.RECURRENT` on cycles).
    """

    keys: npt.NDArray[np.int64]
    occupied: npt.NDArray[np.bool_]
    wait: WaitArray
    weights: npt.NDArray[np.int64]
    heights: npt.NDArray[np.uint32]


@runtime_checkable
class Explored(Protocol):
    """``T`` on all of ``S(N, n)``, explored, whichever engine explored it.

    >>> from recurrence.exploration import explore
    >>> from recurrence.model import Ring
    >>> ring = Ring.uniform(6, 2, vmax=2, t_wait=1)
    >>> whole, classes = explore(ring, 4, symmetry=False), explore(ring, 4)
    >>> isinstance(whole, Explored) and isinstance(classes, Explored)
    True
    >>> whole.attractors() == classes.attractors(), whole.summary() == classes.summary()
    (True, True)
    """

    @property
    def ring(self) -> Ring: ...

    @property
    def cars(self) -> int: ...

    @property
    def index(self) -> StateIndex:
        """The ranking of the states of ``S(N, n)``: every answer is by this (full) index."""
        ...

    @property
    def cycle_states(self) -> npt.NDArray[np.int64]:
        """The recurrent states, cycle after cycle, each in orbit order from its smallest state."""
        ...

    @property
    def cycle_starts(self) -> npt.NDArray[np.int64]:
        """Where each cycle begins in :attr:`cycle_states` (cycles numbered by their smallest state)."""
        ...

    @property
    def periods(self) -> tuple[int, ...]:
        """The period of each cycle."""
        ...

    def state(self, i: int) -> State:
        """The state with index ``i``."""
        ...

    def recurrent_indices(self) -> npt.NDArray[np.int64]:
        """Indices of the recurrent states, cycle by cycle."""
        ...

    def heights(self, indices: npt.NDArray[np.int64]) -> npt.NDArray[np.uint32]:
        """The height of each state given by index (:data:`~recurrence.graph.RECURRENT` on cycles)."""
        ...

    def attractor_of(self, indices: npt.NDArray[np.int64]) -> npt.NDArray[np.int64]:
        """The number of the attractor each state given by index ends on."""
        ...

    def transients(self, indices: npt.NDArray[np.int64]) -> npt.NDArray[np.int64]:
        """The number of steps from each state given by index to its cycle."""
        ...

    def in_image(self, k: int) -> npt.NDArray[np.bool_]:
        """Mask over the whole space of ``T^k(S)``."""
        ...

    def attractors(self) -> tuple[Attractor, ...]:
        """The attractor table, cycles numbered by their smallest state."""
        ...

    def summary(self) -> StateSpace:
        """The :class:`~recurrence.exploration.summary.StateSpace` table."""
        ...

    def representatives(self) -> Iterator[Representatives]:
        """The representatives in chunks, in increasing order (see the module docstring)."""
        ...

    def representative(self, key: int) -> State:
        """The state of the representative named ``key``."""
        ...

    def preimage_start(self, key: int, h: int) -> State:
        """The state ``h`` steps before the representative named ``key`` (of height ``h``) that a walk down
        the heights picks: at each step the smallest preimage one height below."""
        ...

    def freeze(self) -> None:
        """Make every array of the exploration read-only (it is then shared by claims that may not change it)."""
        ...
