"""Tests of recurrence.exploration.quotient: every answer of the engine on rotation classes equals the whole space's."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from recurrence.claims import CLAIMS
from recurrence.errors import ModelError
from recurrence.exploration import Exploration, QuotientExploration, Sector, estimate_memory, explore, explore_quotient
from recurrence.indexing import state_space_size
from recurrence.model import Ring
from recurrence.patterns import check_pattern
from recurrence.rules import RULES
from recurrence.symmetry import Rotations, class_count
from tests.small_rings import ring_id, small_rings

NON_UNIFORM = [Ring(12, booths, vmax, t_wait) for booths in [(0, 3, 6, 9), (0, 1, 6, 7)]
               for vmax in (1, 2, 3) for t_wait in (0, 1, 2)]
PER_BOOTH = [Ring(12, (0, 1, 6, 7), 2, (1, 2, 1, 2)), Ring(12, (0, 3, 6, 9), 2, (0, 2, 0, 2)),
             Ring(12, (0, 1, 6, 7), 2, (1, 2, 1, 2), rule="fi"), Ring(12, (0, 6), 3, (2, 2), rule="fi"),
             Ring(10, (), 3, 0), Ring(10, (), 3, 0, rule="fi")]
PATTERNS = ["[1]01", "11", "[1:+]0", "~1[0]", "0~0", "[1:*]1"]


def _pair(ring: Ring, cars: int) -> tuple[Exploration, QuotientExploration]:
    full, quotient = explore(ring, cars, symmetry=False), explore(ring, cars)
    assert isinstance(full, Exploration) and isinstance(quotient, QuotientExploration)
    return full, quotient


def _assert_same(full: Exploration, q: QuotientExploration, every_state: bool) -> None:
    """Every field of the summary and the attractor table; the cycles; per state, when asked, the height,
    attractor, transient and every image of the cascade."""
    assert q.summary() == full.summary()
    assert q.attractors() == full.attractors()
    assert np.array_equal(q.recurrent_indices(), full.recurrent_indices())
    assert np.array_equal(q.cycle_starts, full.cycle_starts) and q.periods == full.periods
    assert q.classes == class_count(q.ring, q.cars) and int(q.sizes.sum()) == full.graph.size
    if every_state:
        ids = np.arange(full.graph.size, dtype=np.int64)
        assert np.array_equal(q.heights(ids), full.heights(ids))
        assert np.array_equal(q.attractor_of(ids), full.attractor_of(ids))
        assert np.array_equal(q.transients(ids), full.transients(ids))
        for k in (1, 2, len(full.graph.image_sizes)):
            assert np.array_equal(q.in_image(k), full.in_image(k))


def _symmetric(ring: Ring) -> bool:
    return Rotations.of(ring) is not None


@pytest.mark.parametrize("ring", [r for r in small_rings(8) if _symmetric(r)], ids=ring_id)
def test_quotient_equals_full_on_every_state_of_small_rings(ring: Ring) -> None:
    for cars in range(ring.sites + 1):
        full, q = _pair(ring, cars)
        _assert_same(full, q, every_state=full.graph.size <= 5000)


@pytest.mark.parametrize("ring", NON_UNIFORM, ids=ring_id)
def test_quotient_equals_full_on_non_uniform_symmetric_rings(ring: Ring) -> None:
    for cars in range(ring.sites + 1):
        full, q = _pair(ring, cars)
        _assert_same(full, q, every_state=cars in (3, 6, 9))


@pytest.mark.parametrize("ring", PER_BOOTH, ids=ring_id)
def test_quotient_equals_full_on_per_booth_waits_other_rules_and_no_booths(ring: Ring) -> None:
    assert _symmetric(ring)
    for cars in range(ring.sites + 1):
        full, q = _pair(ring, cars)
        _assert_same(full, q, every_state=cars in (3, 5, 6))


def test_booths_with_different_waits_are_not_rotations_of_each_other() -> None:
    ring = Ring(12, (0, 1, 6, 7), 2, (1, 2, 2, 1))  # rotating by 6 sites would swap the waits of 0 and 6
    assert not _symmetric(ring) and isinstance(explore(ring, 4), Exploration)


@st.composite
def symmetric_rings(draw: st.DrawFn) -> tuple[Ring, int]:
    r, m = draw(st.integers(1, 6)), draw(st.integers(2, 5))
    block = draw(st.sets(st.integers(0, r - 1)))
    waits = {b: draw(st.integers(0, 3)) for b in sorted(block)}  # one wait per booth of a block
    booths = tuple(b + k * r for k in range(m) for b in sorted(block))
    rule = draw(st.sampled_from(sorted(RULES)))
    ring = Ring(r * m, booths, draw(st.integers(1, 5)), tuple(waits[b % r] for b in booths) or 0, rule)
    return ring, draw(st.integers(0, ring.sites))


@settings(max_examples=40, deadline=None)
@given(symmetric_rings())
def test_hypothesis_quotient_equals_full(case: tuple[Ring, int]) -> None:
    ring, cars = case
    if state_space_size(ring, cars) > 30_000:
        return
    full, q = _pair(ring, cars)
    _assert_same(full, q, every_state=True)


@pytest.mark.parametrize("ring", [Ring.uniform(8, 2, 3, 1), Ring.uniform(6, 6, 2, 2), Ring(12, (0, 3, 6, 9), 2, 1),
                                  Ring(12, (0, 1, 6, 7), 3, 2)], ids=ring_id)
def test_patterns_sectors_and_claims_answer_as_the_whole_space(ring: Ring) -> None:
    for cars in range(1, ring.sites + 1):
        full, q = _pair(ring, cars)
        for text in PATTERNS:
            assert check_pattern(q, text) == check_pattern(full, text)
        a, b = Sector.from_exploration(full), Sector.from_exploration(q)
        for name in ("occupied", "wait", "cycle_starts", "periods", "speed", "blocker", "successor"):
            assert np.array_equal(getattr(a, name), getattr(b, name)), name
        assert a.attractors() == b.attractors()
        for c in CLAIMS.values():
            if c.level == "sector" and c.applies(ring, cars):
                assert c.check(a) == c.check(b), c.name


def test_a_ring_without_symmetry_is_explored_whole() -> None:
    ring = Ring(12, (0, 5), 2, 1)
    assert isinstance(explore(ring, 4), Exploration)
    assert estimate_memory(ring, 4) == estimate_memory(ring, 4, symmetry=False)
    with pytest.raises(ModelError, match="no rotation symmetry"):
        explore_quotient(ring, 4)


def test_jobs_give_the_same_quotient() -> None:
    ring = Ring.uniform(20, 2, vmax=3, t_wait=1)
    one, two = explore(ring, 6), explore(ring, 6, jobs=2)
    assert isinstance(one, QuotientExploration) and isinstance(two, QuotientExploration)
    assert one.summary() == two.summary()
    assert np.array_equal(one.class_successor, two.class_successor) and np.array_equal(one.rotation, two.rotation)
