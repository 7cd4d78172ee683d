"""What an exploration of ``S(N, n)`` tells a reader: the attractor table and the basin-field summary.

:class:`Attractor` is one cycle of ``T`` with its period, exact ``⟨V⟩`` and
flux, basin size and representative; :class:`StateSpace` is the summary of the
whole sector (image cascade, Garden-of-Eden and recurrent counts, the attractor
table, the exact ensemble ``⟨V⟩``), in the spirit of DDLab's basin-field table.
Both engines build them with :func:`attractor_table` and
:func:`state_space_summary`, so that their answers are the same records.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np
import numpy.typing as npt

from recurrence.exploration.steps import most_moves
from recurrence.graph import GraphAnalysis
from recurrence.indexing import StateIndex
from recurrence.model import EMPTY, Ring, State
from recurrence.records import record_dict

__all__ = ["Attractor", "StateSpace", "attractor_table", "state_space_summary"]


@dataclass(frozen=True)
class Attractor:
    """One cycle of ``T`` on ``S(N, n)``.

    Attributes
    ----------
    period : int
        ``λ``.
    mean_speed, flux : Fraction
        ``⟨V⟩`` and ``J = ρ⟨V⟩`` on the cycle (docs/model.md, "Orbits, averages").
    basin_size : int
        The number of states of ``S(N, n)`` whose orbit ends on this cycle.
    state : State
        A representative: the cycle's state of smallest index.
    """

    period: int
    mean_speed: Fraction | None
    flux: Fraction
    basin_size: int
    state: State


@dataclass(frozen=True)
class StateSpace:
    """The summary of ``T`` on ``S(N, n)``, in the spirit of DDLab's basin-field table."""

    ring: Ring
    cars: int
    size: int
    image_sizes: tuple[int, ...]
    garden_of_eden: int
    recurrent: int
    attractors: tuple[Attractor, ...]
    max_transient: int
    transient_histogram: dict[int, int]
    in_degree_histogram: dict[int, int]
    ensemble_mean_speed: Fraction | None
    rotation_of: tuple[int, ...] = ()

    @property
    def density(self) -> Fraction:
        return Fraction(self.cars, self.ring.sites)

    def to_dict(self, *, exact: bool = False) -> dict[str, Any]:
        """Every attribute and ``density``, exact values as ``Fraction`` (:func:`recurrence.records.record_dict`).

        ``exact=True`` gives the JSON-ready form, :meth:`to_json`.
        """
        return record_dict(self, "density", exact=exact)

    def to_json(self) -> str:
        """:meth:`to_dict` with ``exact=True`` as JSON text: ``"p/q"`` strings, states in text notation, string keys.

        >>> from recurrence.exploration import analyze_state_space
        >>> space = analyze_state_space(Ring.uniform(6, 1, vmax=2, t_wait=1), 2)
        >>> d = json.loads(space.to_json())
        >>> d["ring"], d["size"], d["density"], d["attractors"][0]["state"]
        ({'sites': 6, 'booth_sites': [0], 'vmax': 2, 't_wait': 1, 'rule': 'tollbooth'}, 20, '1/3', '[0]01001')
        """
        return json.dumps(self.to_dict(exact=True))

    def attractor_classes(self) -> tuple[tuple[Attractor, int], ...]:
        """The attractors up to the ring's rotations: each class's first attractor and how many
        attractors are its rotations (``rotation_of[i]`` is the first attractor of attractor ``i``'s class;
        see :func:`recurrence.symmetry.cycle_classes`).

        >>> from recurrence.exploration import analyze_state_space
        >>> ss = analyze_state_space(Ring.uniform(6, 2, vmax=2, t_wait=1), 4)
        >>> len(ss.attractors), [(a.period, a.basin_size, k) for a, k in ss.attractor_classes()]
        (3, [(2, 13, 2), (2, 15, 1)])
        """
        of = self.rotation_of or tuple(range(len(self.attractors)))
        counts: dict[int, int] = {}
        for first in of:
            counts[first] = counts.get(first, 0) + 1
        return tuple((self.attractors[i], k) for i, k in counts.items())


def attractor_table(
    ring: Ring, cars: int, index: StateIndex, cycle_states: npt.NDArray[np.int64],
    cycle_starts: npt.NDArray[np.int64], periods: Sequence[int], basins: Sequence[int],
    cycle_moves: npt.NDArray[np.integer[Any]],
) -> tuple[Attractor, ...]:
    """The :class:`Attractor` of each cycle, from the recurrent states cycle by cycle and their moves.

    >>> ring = Ring(3, (0,), vmax=1, t_wait=0)
    >>> index = StateIndex(ring, 1)
    >>> a, = attractor_table(ring, 1, index, np.array([0, 1, 2]), np.array([0]), [3], [3], np.ones(3, np.uint8))
    >>> a.period, a.mean_speed, a.flux, a.basin_size
    (3, Fraction(1, 1), Fraction(1, 3), 3)
    """
    sums = _cycle_sums(cycle_moves, cycle_starts, most_moves(ring, cars))
    reps = _states(index, cycle_states[cycle_starts])
    values: dict[tuple[int, int], tuple[Fraction | None, Fraction]] = {}  # rotated cycles repeat them
    out = []
    for total, period, basin, rep in zip(sums, periods, basins, reps, strict=True):
        speed, flux = values.get((total, period)) or values.setdefault(
            (total, period), (Fraction(total, cars * period) if cars else None, Fraction(total, ring.sites * period)))
        out.append(Attractor(period, speed, flux, basin, rep))
    return tuple(out)


def _states(index: StateIndex, ranks: npt.NDArray[np.int64]) -> list[State]:
    """The states of the given indices, unranked together (:meth:`~recurrence.indexing.StateIndex.unrank_batch`).

    >>> index = StateIndex(Ring(4, (0,), vmax=1, t_wait=1), 2)
    >>> _states(index, np.arange(index.size)) == [index.unrank(i) for i in range(index.size)]
    True
    """
    if ranks.size == 0:
        return []
    occupied, wait = index.unrank_batch(np.asarray(ranks, dtype=np.int64))
    rows = np.where(occupied, wait.astype(np.int64), EMPTY).T.tolist()
    return [State(tuple(row)) for row in rows]


def state_space_summary(
    ring: Ring, cars: int, g: GraphAnalysis, attractors: tuple[Attractor, ...], rotation_of: tuple[int, ...],
) -> StateSpace:
    """The :class:`StateSpace` from the counts of ``g``, the attractor table and, per attractor, the first
    attractor that is a rotation of it.

    >>> from recurrence.exploration import explore
    >>> e = explore(Ring.uniform(6, 1, vmax=2, t_wait=1), 2, symmetry=False)
    >>> state_space_summary(e.ring, 2, e.graph, e.attractors(), e.summary().rotation_of) == e.summary()
    True
    """
    ensemble = _ensemble_speed(attractors, g.size) if cars else None
    return StateSpace(ring, cars, g.size, g.image_sizes, g.garden_of_eden, g.recurrent,
                      attractors, g.max_transient, g.transient_histogram, g.in_degree_histogram,
                      ensemble, rotation_of)


def _ensemble_speed(attractors: Sequence[Attractor], size: int) -> Fraction:
    """``sum(basin · ⟨V⟩) / |S|`` exactly: the numerators of the speeds of one denominator are added
    as ints, so that only a few fractions are added (a sector's speeds have few denominators).

    >>> a = [Attractor(2, Fraction(1, 2), Fraction(1, 4), 3, State((0, -1, -1, -1))),
    ...      Attractor(3, Fraction(2, 3), Fraction(1, 3), 1, State((0, -1, -1, -1)))]
    >>> _ensemble_speed(a, 4) == (3 * Fraction(1, 2) + Fraction(2, 3)) / 4
    True
    """
    by_denominator: dict[int, int] = {}
    for a in attractors:
        speed = a.mean_speed or Fraction(0)
        q = speed.denominator
        by_denominator[q] = by_denominator.get(q, 0) + a.basin_size * speed.numerator
    return sum((Fraction(p, q) for q, p in by_denominator.items()), Fraction(0)) / size


def _cycle_sums(cycle_moves: npt.NDArray[np.integer[Any]], starts: npt.NDArray[np.int64], most: int) -> list[int]:
    """Exact total moves of each cycle: in int64 when no sum can reach ``2^63``, else in Python ints."""
    if cycle_moves.size == 0:
        return []
    if most * int(cycle_moves.size) < 2**63:
        return [int(x) for x in np.add.reduceat(cycle_moves.astype(np.int64), starts)]
    per = [int(x) for x in cycle_moves.tolist()]
    ends = [*starts[1:].tolist(), len(per)]
    return [sum(per[a:b]) for a, b in zip(starts.tolist(), ends, strict=True)]
