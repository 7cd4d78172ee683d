"""Tests of recurrence.batch: the batched step equals the reference step on every small state."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from recurrence.batch import batch_step
from recurrence.indexing import StateIndex
from recurrence.model import EMPTY, Ring, State
from recurrence.rules import step
from tests.small_rings import ring_id, small_rings
from tests.strategies import ring_states

RINGS = list(small_rings(7))


def _cells(occ: np.ndarray, wait: np.ndarray, j: int) -> State:
    return State(tuple(int(wait[x, j]) if occ[x, j] else EMPTY for x in range(occ.shape[0])))


@pytest.mark.parametrize("ring", RINGS, ids=ring_id)
def test_batched_step_equals_reference_on_every_state(ring: Ring) -> None:
    """Every state of every S(N, n) of the ring, every car count from empty to full."""
    for cars in range(ring.sites + 1):
        index = StateIndex(ring, cars)
        occ, wait = index.unrank_batch(np.arange(index.size, dtype=np.int64))
        new_occ, new_wait, moves = batch_step(ring, occ, wait)
        for j in range(index.size):
            r = step(ring, _cells(occ, wait, j))
            assert _cells(new_occ, new_wait, j) == r.state
            assert int(moves[j]) == r.moves


@given(st.lists(ring_states(max_sites=16), min_size=1, max_size=1), st.integers(1, 20), st.data())
def test_batched_step_on_random_batches(
    first: list[tuple[Ring, State]], m: int, data: st.DataObject
) -> None:
    ring, _ = first[0]
    states = [data.draw(ring_states_of(ring)) for _ in range(m)]
    occ = np.array([[c != EMPTY for c in s.cells] for s in states]).T.reshape(ring.sites, m)
    wait = np.array([[max(c, 0) for c in s.cells] for s in states], dtype=np.int8).T.reshape(ring.sites, m)
    new_occ, new_wait, moves = batch_step(ring, occ, wait)
    for j, s in enumerate(states):
        r = step(ring, s)
        assert _cells(new_occ, new_wait, j) == r.state and int(moves[j]) == r.moves


def ring_states_of(ring: Ring) -> st.SearchStrategy[State]:
    def cell(x: int) -> st.SearchStrategy[int]:
        top = ring.t_wait if x in ring.booth_set else 0
        return st.one_of(st.just(EMPTY), st.integers(0, top))
    return st.tuples(*(cell(x) for x in range(ring.sites))).map(State)


@pytest.mark.slow
@pytest.mark.parametrize("ring", [r for r in small_rings(9) if r.sites >= 8], ids=ring_id)
def test_batched_step_equals_reference_on_larger_rings(ring: Ring) -> None:
    test_batched_step_equals_reference_on_every_state(ring)
