"""Tests of recurrence.indexing: the bijection S(N, n) <-> 0 … |S|-1."""

from __future__ import annotations

import itertools
import math
import random

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from recurrence.errors import ModelError, ResourceError
from recurrence.indexing import (
    StateIndex,
    format_count,
    state_space_exceeds,
    state_space_log2,
    state_space_size,
)
from recurrence.model import EMPTY, Ring, State
from tests.strategies import rings


def _brute_force(ring: Ring, cars: int) -> list[State]:
    """Every state of S(N, n), listed directly from the definition."""
    out = []
    for placement in itertools.combinations(range(ring.sites), cars):
        on_booth = [x for x in placement if x in ring.booth_set]
        for waits in itertools.product(range(ring.t_wait + 1), repeat=len(on_booth)):
            out.append(State.from_cars(ring.sites, placement, dict(zip(on_booth, waits, strict=True))))
    return out


@given(rings(max_sites=9), st.data())
def test_bijection_against_brute_force(ring: Ring, data: st.DataObject) -> None:
    cars = data.draw(st.integers(0, ring.sites))
    index = StateIndex(ring, cars)
    states = _brute_force(ring, cars)
    assert index.size == len(states) == state_space_size(ring, cars)
    ranks = sorted(index.rank(s) for s in states)
    assert ranks == list(range(index.size))
    assert all(index.unrank(index.rank(s)) == s for s in states)


@given(rings(max_sites=10), st.data())
def test_vectorized_equals_scalar(ring: Ring, data: st.DataObject) -> None:
    cars = data.draw(st.integers(0, ring.sites))
    index = StateIndex(ring, cars)
    ids = np.unique(np.linspace(0, index.size - 1, 400).astype(np.int64))
    occ, wait = index.unrank_batch(ids)
    for j, i in enumerate(ids.tolist()):
        cells = tuple(int(wait[x, j]) if occ[x, j] else EMPTY for x in range(ring.sites))
        assert State(cells) == index.unrank(i)
    assert (index.rank_batch(occ, wait) == ids).all()


@pytest.mark.parametrize(("booths", "t_wait"), [(1, 3), (4, 2), (40, 3), (8, 1)])
def test_exact_at_forty_sites(booths: int, t_wait: int) -> None:
    ring = Ring.uniform(40, booths, vmax=3, t_wait=t_wait)
    rng = random.Random(booths)
    index = StateIndex(ring, 20)
    for _ in range(200):
        cars = rng.sample(range(40), 20)
        waits = {x: rng.randint(0, t_wait) for x in cars if x in ring.booth_set}
        s = State.from_cars(40, cars, waits)
        r = index.rank(s)
        assert 0 <= r < index.size and index.unrank(r) == s
    if index.size < 2**63:
        ids = np.array([0, index.size // 3, index.size - 1], dtype=np.int64)
        assert (index.rank_batch(*index.unrank_batch(ids)) == ids).all()
    else:
        with pytest.raises(ResourceError, match="too large for 64-bit indices"):
            index.unrank_batch(np.array([0], dtype=np.int64))


def test_ladder_sizes() -> None:
    """The sizes of the benchmark ladder of benchmarks/bench_statespace.py (2 booths, t_wait = 1, half filled)."""
    assert [state_space_size(Ring.uniform(n, 2, 3, 1), n // 2) for n in (20, 24, 28)] == \
        [413_270, 6_054_958, 89_890_900]


@pytest.mark.parametrize("cars", [-1, 5])
def test_bad_car_count(cars: int) -> None:
    with pytest.raises(ModelError, match=f"cannot place {cars} cars on 4 sites"):
        StateIndex(Ring.uniform(4, 1, 1, 0), cars)


def test_bad_index_and_state() -> None:
    index = StateIndex(Ring.uniform(4, 1, 1, 0), 1)
    with pytest.raises(ModelError, match=r"index 4 is outside 0..3"):
        index.unrank(4)
    with pytest.raises(ModelError, match=r"not in S\(4, 1\)"):
        index.rank(State((0, 0, EMPTY, EMPTY)))


@given(rings(max_sites=10), st.data())
def test_closed_form_size_equals_the_table(ring: Ring, data: st.DataObject) -> None:
    """The closed form against the completion table and the brute-force listing."""
    cars = data.draw(st.integers(0, ring.sites))
    size = state_space_size(ring, cars)
    assert size == StateIndex(ring, cars).size
    if size < 5000:
        assert size == len(_brute_force(ring, cars))
    assert not state_space_exceeds(ring, cars, size) and state_space_exceeds(ring, cars, size - 1)
    if size > 1:  # the estimate bounds the size from above, within log2(K + 1) bits
        log2 = state_space_log2(ring, cars)
        assert math.log2(size) - 1e-9 <= log2 <= math.log2(size) + math.log2(len(ring.booths) + 1) + 1e-9


@pytest.mark.parametrize(("sites", "booths", "t_wait", "cars"), [
    (10**6, 1, 0, 2), (10**6, 10**3, 5, 3), (2000, 1, 1, 1000), (50, 50, 10**6, 7), (10**4, 10, 2, 9990)])
def test_closed_form_on_large_rings(sites: int, booths: int, t_wait: int, cars: int) -> None:
    """The sum over booth cars, term by term from math.comb, and the estimate beside it."""
    ring = Ring.uniform(sites, booths, vmax=2, t_wait=t_wait)
    free = sites - booths
    expected = sum(math.comb(booths, j) * (t_wait + 1) ** j * math.comb(free, cars - j)
                   for j in range(max(0, cars - free), min(booths, cars) + 1))
    assert state_space_size(ring, cars) == expected
    assert abs(state_space_log2(ring, cars) - math.log2(expected)) <= math.log2(booths + 1) + 1e-6


def test_sizes_too_large_to_count_are_refused_in_one_line() -> None:
    ring = Ring.uniform(10**6, 1, vmax=2, t_wait=1)
    message = r"^S\(1000000, 500000\) has about .*×10\^301027 states, too many to count exactly \(at most 2\^65536\)$"
    with pytest.raises(ResourceError, match=message):
        state_space_size(ring, 500_000)
    assert state_space_exceeds(ring, 500_000, 10**100)
    with pytest.raises(ResourceError, match="needs a table of 500,001,500,001 exact integers"):
        StateIndex(ring, 500_000)


def test_format_count_is_exact_for_any_size() -> None:
    assert format_count(999_999_999_999_999) == "999,999,999,999,999"
    assert format_count(10**16) == "1.00×10^16"
    assert format_count(2**100000) == "9.99×10^30102"  # 2^100000 = 9.990020930...×10^30102
    assert format_count(10**5000 - 1) == "9.99×10^4999"
