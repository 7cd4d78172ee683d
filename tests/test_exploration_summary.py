"""Tests of recurrence.exploration.summary: the attractor table and the ensemble speed against naive ones."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

from recurrence.exploration import explore
from recurrence.model import Ring
from recurrence.rules import step
from tests.naive_space import naive_space
from tests.small_rings import per_booth_rings, ring_id, small_rings

RINGS = [*list(small_rings(6))[2::9], *list(per_booth_rings(6))[::5],
         *(Ring(r.sites, r.booths, r.vmax, r.waits or 0, rule="fi") for r in list(small_rings(6))[5::17])]


def _naive_attractors(ring: Ring, cars: int) -> tuple[list[tuple[object, int, Fraction | None]], Fraction | None]:
    """Per cycle in order of its smallest state: the state, its basin and ``⟨V⟩`` (moves summed by ``step``)."""
    space = naive_space(ring, cars)
    out = []
    for i, cycle in enumerate(space.cycles):
        moves = sum(step(ring, space.index.unrank(s)).moves for s in cycle)
        speed = Fraction(moves, cars * len(cycle)) if cars else None
        out.append((space.index.unrank(min(cycle)), space.attractor.count(i), speed))
    total = sum((b * (v or 0) for _, b, v in out), Fraction(0))
    return out, total / space.index.size if cars else None


@pytest.mark.parametrize("symmetry", [True, False])
@pytest.mark.parametrize("ring", RINGS, ids=ring_id)
def test_attractor_table_and_ensemble_equal_the_naive_ones(ring: Ring, symmetry: bool) -> None:
    for cars in range(ring.sites + 1):
        ss = explore(ring, cars, symmetry=symmetry).summary()
        table, ensemble = _naive_attractors(ring, cars)
        assert [(a.state, a.basin_size, a.mean_speed) for a in ss.attractors] == table
        assert ss.ensemble_mean_speed == ensemble


def test_representatives_are_unranked_together_as_one_by_one() -> None:
    e = explore(Ring(7, (0, 3), 3, (2, 1)), 4, symmetry=False)
    reps = e.cycle_states[e.cycle_starts]
    assert [a.state for a in e.attractors()] == [e.index.unrank(int(i)) for i in reps]
    assert np.unique(reps).size == reps.size
