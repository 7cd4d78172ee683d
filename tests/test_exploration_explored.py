"""Tests of recurrence.exploration.explored: both engines implement the Explored protocol, and every
answer of the protocol is the naive twin's, state by state, on small rings."""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable

import numpy as np
import pytest

from recurrence.exploration import Explored, Sector, explore, explore_quotient, explore_whole
from recurrence.graph import RECURRENT
from recurrence.model import Ring, State
from recurrence.patterns import check_pattern
from recurrence.rules import step
from recurrence.symmetry import Rotations
from tests.naive_space import NaiveSpace, naive_space
from tests.small_rings import ring_id, small_rings

ENGINES: dict[str, Callable[[Ring, int], Explored]] = {"whole": explore_whole, "classes": explore_quotient}
SYMMETRIC = [r for r in small_rings(6) if Rotations.of(r) is not None][::7]  # every V_max, t_wait and size


def _engine_rings() -> list[tuple[str, Ring]]:
    return [(name, ring) for ring in SYMMETRIC for name in ENGINES]


def _check_states(e: Explored, naive: NaiveSpace) -> None:
    """Per state: height, transient, attractor and membership of every image of the cascade."""
    ids = np.arange(naive.index.size, dtype=np.int64)
    assert e.heights(ids).tolist() == [naive.height(s) for s in range(naive.index.size)]
    assert e.transients(ids).tolist() == naive.transient
    assert e.attractor_of(ids).tolist() == naive.attractor
    for k, image in enumerate(naive.images):
        assert np.flatnonzero(e.in_image(k)).tolist() == sorted(image)
    assert [e.state(s) for s in range(naive.index.size)] == [naive.index.unrank(s) for s in range(naive.index.size)]


def _check_cycles(e: Explored, naive: NaiveSpace) -> None:
    """The cycles in order, the attractor table and the summary's counts."""
    assert e.recurrent_indices().tolist() == e.cycle_states.tolist() == [s for c in naive.cycles for s in c]
    assert e.periods == tuple(len(c) for c in naive.cycles)
    assert e.cycle_starts.tolist() == np.cumsum([0, *e.periods[:-1]]).tolist()
    basins = Counter(naive.attractor)
    attractors = e.attractors()
    assert [(a.period, a.basin_size, a.state) for a in attractors] == [
        (len(c), basins[i], naive.index.unrank(c[0])) for i, c in enumerate(naive.cycles)]
    summary = e.summary()
    assert summary.attractors == attractors and summary.size == naive.index.size
    assert summary.image_sizes == tuple(len(image) for image in naive.images)
    assert summary.garden_of_eden == naive.index.size - len(naive.images[1] if len(naive.images) > 1 else
                                                            naive.images[0])


def _check_representatives(e: Explored, naive: NaiveSpace) -> None:
    """Every representative's state and height, the weights summing to the sector, increasing order, and
    the walk back from each to its start state."""
    total, ranks = 0, []
    for part in e.representatives():
        for column, key in enumerate(part.keys.tolist()):
            state = e.representative(key)
            rank = naive.index.rank(state)
            occupied = [c >= 0 for c in state.cells]
            assert part.occupied[:, column].tolist() == occupied
            assert int(part.heights[column]) == naive.height(rank)
            ranks.append(rank)
            h = naive.height(rank)
            if h != RECURRENT:
                start = e.preimage_start(key, h)
                assert naive.index.rank(start) == naive.preimage_chain(rank, h)
        total += int(part.weights.sum())
    assert total == naive.index.size and ranks == sorted(ranks)


@pytest.mark.parametrize(("engine", "ring"), _engine_rings(), ids=lambda x: x if isinstance(x, str) else ring_id(x))
def test_every_answer_is_the_naive_twins(engine: str, ring: Ring) -> None:
    for cars in range(ring.sites + 1):
        e, naive = ENGINES[engine](ring, cars), naive_space(ring, cars)
        assert isinstance(e, Explored) and (e.ring, e.cars) == (ring, cars)
        _check_states(e, naive)
        _check_cycles(e, naive)
        _check_representatives(e, naive)


@pytest.mark.parametrize("ring", [r for r in small_rings(6) if Rotations.of(r) is None][::7], ids=ring_id)
def test_the_whole_space_answers_the_naive_twin_where_no_rotation_helps(ring: Ring) -> None:
    for cars in range(ring.sites + 1):
        e, naive = explore(ring, cars), naive_space(ring, cars)
        _check_states(e, naive)
        _check_cycles(e, naive)
        _check_representatives(e, naive)


@pytest.mark.parametrize("ring", SYMMETRIC, ids=ring_id)
def test_the_same_sector_gives_the_same_answers_through_both_engines(ring: Ring) -> None:
    for cars in range(ring.sites + 1):
        whole, classes = explore(ring, cars, symmetry=False), explore(ring, cars)
        assert type(whole) is not type(classes)
        assert whole.summary() == classes.summary()
        for pattern in ("[1]01", "11", "[1:+]0" if ring.t_wait else "[1]1"):
            assert check_pattern(whole, pattern) == check_pattern(classes, pattern)
        a, b = Sector.from_exploration(whole), Sector.from_exploration(classes)
        assert list(a.cycles()) == list(b.cycles()) and a.mean_speeds == b.mean_speeds


@pytest.mark.parametrize("engine", list(ENGINES))
def test_freeze_makes_the_exploration_read_only(engine: str) -> None:
    e = ENGINES[engine](Ring.uniform(6, 2, vmax=2, t_wait=1), 3)
    e.freeze()
    for array in (e.cycle_states, e.cycle_starts):
        with pytest.raises(ValueError, match="read-only"):
            array[0] = 1


def test_a_preimage_start_leads_to_its_representative_in_h_steps() -> None:
    ring = Ring.uniform(8, 2, vmax=2, t_wait=1)
    for engine in ENGINES.values():
        e = engine(ring, 4)
        part = next(e.representatives())
        deepest = int(np.argmax(np.where(part.heights == RECURRENT, 0, part.heights)))
        key, h = int(part.keys[deepest]), int(part.heights[deepest])
        assert h >= 2
        state: State = e.preimage_start(key, h)
        for _ in range(h):
            state = step(ring, state).state
        assert state == e.representative(key)
