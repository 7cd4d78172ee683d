"""Tests of recurrence.symmetry against naive twins: the rotations of a ring, words, representatives."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from recurrence.indexing import StateIndex, state_space_size
from recurrence.model import Ring, State
from recurrence.rules import step
from recurrence.symmetry import Rotations, class_count, cycle_classes, rotate_state, rotation_step
from tests.small_rings import ring_id, small_rings

SYMMETRIC = [Ring(12, (0, 3, 6, 9), 2, 1), Ring(12, (0, 1, 6, 7), 3, 1), Ring(12, (), 2, 0),
             Ring.uniform(9, 3, 3, 2), Ring(10, (1, 6), 2, 3)]
RINGS = [r for r in small_rings(8) if r.vmax == 2 and r.t_wait in (0, 1, 2)
         and sum(state_space_size(r, n) for n in range(r.sites + 1)) < 20_000] + SYMMETRIC


def _naive_step(ring: Ring) -> int:
    """The smallest r > 0 with the booth set invariant, by comparing sets."""
    return next(r for r in range(1, ring.sites + 1)
                if {(b + r) % ring.sites for b in ring.booths} == set(ring.booths))


def _naive_classes(ring: Ring, cars: int) -> dict[int, int]:
    """Smallest rank of each class -> class size, by rotating states site by site with the reference."""
    index, r = StateIndex(ring, cars), _naive_step(ring)
    out: dict[int, int] = {}
    for i in range(index.size):
        s = index.unrank(i)
        orbit = {index.rank(rotate_state(ring, s, j * r)) for j in range(ring.sites // r)}
        out[min(orbit)] = len(orbit)
    return out


@pytest.mark.parametrize("ring", list(small_rings(10)), ids=ring_id)
def test_rotation_step_equals_the_naive_twin(ring: Ring) -> None:
    assert rotation_step(ring) == _naive_step(ring)
    assert ring.sites % rotation_step(ring) == 0


def test_every_uniform_ring_turns_by_its_spacing() -> None:
    for ring in small_rings(12):
        if ring.is_uniform:
            assert rotation_step(ring) == ring.sites // len(ring.booths)


def test_rotate_state_commutes_with_the_rule() -> None:
    for ring in SYMMETRIC:
        index, r = StateIndex(ring, 5), rotation_step(ring)
        for i in range(0, index.size, 97):
            s = index.unrank(i)
            assert step(ring, rotate_state(ring, s, r)).state == rotate_state(ring, step(ring, s).state, r)


@pytest.mark.parametrize("ring", RINGS, ids=ring_id)
def test_words_rotations_and_representatives_equal_the_naive_twins(ring: Ring) -> None:
    group = Rotations.of(ring)
    if group is None:
        assert rotation_step(ring) == ring.sites
        return
    for cars in range(ring.sites + 1):
        index = StateIndex(ring, cars)
        ids = np.arange(index.size, dtype=np.int64)
        occ, wait = index.unrank_batch(ids)
        words = group.words(occ, wait)
        states = [index.unrank(i) for i in ids.tolist()]
        assert words.tolist() == [group.word(s) for s in states]
        assert np.all(np.diff(words.astype(np.int64)) > 0)  # word order is rank order
        assert [group.state(w) for w in words.tolist()] == states
        for back in (group.arrays(words), group._arrays_by_division(words)):
            assert np.array_equal(back[0], occ) and np.array_equal(back[1], wait)
        turned = group.rotate(words, 1)
        assert turned.tolist() == [group.word(rotate_state(ring, s, group.step)) for s in states]
        canon, offset = group.canonical(words)
        assert np.array_equal(group.rotate(words, 0), words)
        for w, c, o in zip(words.tolist(), canon.tolist(), offset.tolist(), strict=True):
            assert group.rotate(np.array([w], dtype=np.uint64), o)[0] == c
        naive = _naive_classes(ring, cars)
        assert canon.tolist() == [group.word(index.unrank(min(
            index.rank(rotate_state(ring, s, j * group.step)) for j in range(group.blocks)))) for s in states]
        parts = list(group.representatives(cars, chunk=7))
        reps = np.concatenate([w for w, _ in parts])
        sizes = np.concatenate([q for _, q in parts])
        assert [index.rank(group.state(w)) for w in reps.tolist()] == sorted(naive)
        assert sizes.tolist() == [naive[k] for k in sorted(naive)] == group.period(reps).tolist()
        assert class_count(ring, cars) == len(naive)
        assert sum(naive.values()) == state_space_size(ring, cars)


def test_no_group_without_symmetry_or_when_words_do_not_fit() -> None:
    assert Rotations.of(Ring(12, (0, 5), 2, 1)) is None
    assert Rotations.of(Ring(7, (0,), 2, 1)) is None
    assert Rotations.of(Ring.uniform(70, 2, 2, 0)) is None  # 2^70 words
    assert Rotations.of(Ring.uniform(60, 2, 2, 0)) is None  # a block of 2^30 values
    assert Rotations.of(Ring.uniform(40, 2, 2, 0)) is not None


def test_cycle_classes_group_rotated_cycles() -> None:
    ring = Ring.uniform(6, 2, vmax=2, t_wait=1)
    index = StateIndex(ring, 4)
    a, b = index.rank(State((0, 0, -1, -1, 0, 0))), index.rank(State((1, 0, 0, 0, -1, -1)))
    turned = index.rank(rotate_state(ring, index.unrank(a), 3))
    assert cycle_classes(ring, index, np.array([a, b, turned]), np.array([0, 1, 2])) == (0, 1, 0)
    one = Ring(6, (0, 1), 2, 1)  # no symmetry: every cycle is its own class
    assert cycle_classes(one, StateIndex(one, 2), np.array([0, 1, 2]), np.array([0, 2])) == (0, 1)


@st.composite
def symmetric_rings(draw: st.DrawFn) -> tuple[Ring, int]:
    """A ring built from a block of r sites repeated m times, and a car count."""
    r, m = draw(st.integers(1, 5)), draw(st.integers(2, 4))
    block = draw(st.sets(st.integers(0, r - 1)))
    booths = tuple(b + k * r for k in range(m) for b in sorted(block))
    ring = Ring(r * m, booths, draw(st.integers(1, 4)), draw(st.integers(0, 2)))
    return ring, draw(st.integers(0, ring.sites))


@settings(max_examples=60, deadline=None)
@given(symmetric_rings())
def test_hypothesis_representatives_are_the_smallest_rotations(case: tuple[Ring, int]) -> None:
    ring, cars = case
    if state_space_size(ring, cars) > 5000:
        return
    group = Rotations.of(ring)
    assert group is not None and ring.sites % group.step == 0
    naive = _naive_classes(ring, cars)
    reps = [w for part, _ in group.representatives(cars, chunk=64) for w in part.tolist()]
    assert [StateIndex(ring, cars).rank(group.state(w)) for w in reps] == sorted(naive)
    assert class_count(ring, cars) == len(naive)
