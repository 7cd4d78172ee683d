"""Tests of recurrence.sampler: the one exact sampler of random states, against enumeration and its users."""

from __future__ import annotations

import itertools
import math
import random
from collections import Counter
from fractions import Fraction

import numpy as np
import pytest

from recurrence import sampler
from recurrence.ensemble import random_ensemble
from recurrence.errors import ModelError, ResourceError
from recurrence.indexing import draw_booth_cars
from recurrence.model import EMPTY, Ring, State

RINGS = [
    Ring.uniform(10, 1, vmax=3, t_wait=0),
    Ring.uniform(30, 3, vmax=3, t_wait=2),
    Ring.uniform(24, 2, vmax=1, t_wait=3),
    Ring(23, (0, 3, 4, 15), vmax=4, t_wait=3),
    Ring(6, (0, 1, 2, 3, 4, 5), vmax=1, t_wait=1),
    Ring(9, (), vmax=1, t_wait=0),
]


def _every_state(ring: Ring, cars: int) -> set[State]:
    """S(N, n) by brute force over every cell tuple (the naive twin of the sampler's support)."""
    values = [range(-1, ring.wait_at(x) + 1) if x in ring.booth_set else (EMPTY, 0) for x in range(ring.sites)]
    return {State(c) for c in itertools.product(*values) if sum(v != EMPTY for v in c) == cars}


@pytest.mark.parametrize(("ring", "cars"), [(Ring(4, (0,), vmax=1, t_wait=2), 2), (Ring(5, (0, 2), 2, 1), 3),
                                            (Ring(3, (0, 1), vmax=1, t_wait=2), 2),
                                            (Ring(5, (2, 0), 2, (1, 3)), 3), (Ring(4, (0, 1, 2), 1, (0, 2, 1)), 2),
                                            (Ring(4, (0, 1, 2, 3), 1, (3, 0, 1, 0)), 3)])
def test_state_weighting_is_uniform_over_the_enumerated_state_space(ring: Ring, cars: int) -> None:
    space = _every_state(ring, cars)
    draws = 400 * len(space)
    counts = Counter(sampler.random_states(ring, cars, draws, seed=1))
    assert set(counts) == space
    p = 1 / len(space)
    for c in counts.values():
        assert abs(c - draws * p) <= 5 * math.sqrt(draws * p * (1 - p))


def test_placement_weighting_is_uniform_over_the_placements() -> None:
    ring = Ring(4, (0,), vmax=1, t_wait=2)
    counts = Counter(tuple(x for x, v in enumerate(s.cells) if v != EMPTY)
                     for s in sampler.random_states(ring, 2, 6000, seed=2, weighting="placement"))
    assert set(counts) == set(itertools.combinations(range(4), 2))
    assert max(counts.values()) - min(counts.values()) < 250  # 1000 expected each


@pytest.mark.parametrize("ring", RINGS, ids=lambda r: f"N{r.sites}-B{len(r.booths)}")
def test_arrays_and_states_are_one_draw(ring: Ring) -> None:
    for cars in range(0, ring.sites + 1, 3):
        pos, wait = sampler.random_arrays(ring, cars, 4, seed=cars)
        states = sampler.random_states(ring, cars, 4, seed=cars)
        for p, w, s in zip(pos.tolist(), wait.tolist(), states, strict=True):
            assert p == sorted(p) and s.cars == tuple(p)
            assert [s.cells[x] for x in p] == w and s.n_cars == cars


def test_ensembles_and_single_states_draw_from_the_one_sampler() -> None:
    ring = Ring.uniform(30, 3, vmax=3, t_wait=2)
    states = sampler.random_states(ring, 9, 5, seed=4)
    assert tuple(r.initial for r in random_ensemble(ring, 9, 5, seed=4).rows) == states
    assert sampler.random_state(ring, 9, 4) == states[0]
    rng = sampler.generator(4)
    assert tuple(sampler.random_state(ring, 9, rng) for _ in range(5)) == states


@pytest.mark.parametrize(("seed", "message"), [
    (random.Random(0), "the seed must be an integer or a numpy Generator, got Random"),
    (-2, "seed must be at least 0"),
    (1.5, "got float"),
])
def test_a_bad_seed_is_refused(seed: object, message: str) -> None:
    with pytest.raises(ModelError, match=message):
        sampler.random_state(Ring.uniform(10, 1, vmax=2, t_wait=0), 3, seed)  # type: ignore[arg-type]


@pytest.mark.parametrize(("args", "message"), [
    ((11, 1, "state"), "cars must be between 0 and the 10 sites, got 11"),
    ((3, 0, "state"), "samples must be at least 1"),
    ((3, 1, "uniform"), "unknown weighting 'uniform'"),
])
def test_bad_arguments_are_refused(args: tuple[int, int, str], message: str) -> None:
    cars, samples, weighting = args
    with pytest.raises(ModelError, match=message):
        sampler.random_states(Ring.uniform(10, 1, vmax=2, t_wait=0), cars, samples, weighting=weighting)  # type: ignore[arg-type]


def test_a_very_large_ring_is_drawn_exactly() -> None:
    """Float weights would overflow here; the exact draw does not."""
    ring = Ring.uniform(10_000, 100, vmax=3, t_wait=1)
    s = sampler.random_state(ring, 5000, 0)
    assert s.n_cars == 5000 and len(s.cells) == 10_000


@pytest.mark.parametrize("ring", RINGS, ids=lambda r: f"N{r.sites}-B{len(r.booths)}")
def test_booth_car_weights_count_the_state_space(ring: Ring) -> None:
    free, t1 = ring.sites - len(ring.booths), ring.t_wait + 1
    for cars in range(ring.sites + 1):
        lo, weights = sampler._booth_car_weights(ring, cars)
        assert weights == [math.comb(len(ring.booths), m) * math.comb(free, cars - m) * t1**m
                           for m in range(lo, lo + len(weights))]
        assert lo == max(0, cars - free) and lo + len(weights) - 1 == min(len(ring.booths), cars)


@pytest.mark.parametrize(("ring", "cars"), [
    (Ring.uniform(12, 3, vmax=2, t_wait=2), 5), (Ring.uniform(20, 10, vmax=2, t_wait=3), 9),
    (Ring(6, (0,), vmax=1, t_wait=4), 5), (Ring(6, (0, 1, 2, 3, 4, 5), vmax=1, t_wait=1), 3),
    (Ring(9, (), vmax=1, t_wait=0), 4)])
def test_rejection_draw_of_booth_cars_follows_the_exact_weights(ring: Ring, cars: int) -> None:
    """The sampler used on large rings, run on small ones: frequencies within 5 standard deviations
    of the exact weights C(K, m) C(N - K, n - m) (t_wait + 1)^m, and never a count of weight 0."""
    lo, weights = sampler._booth_car_weights(ring, cars)
    total, draws = sum(weights), 6000
    rng = np.random.default_rng(5)
    counts = Counter(draw_booth_cars(ring, cars, lambda q: sampler._below(rng, q)) for _ in range(draws))
    assert set(counts) <= {lo + k for k, w in enumerate(weights) if w}
    for k, w in enumerate(weights):
        p = Fraction(w, total)
        assert abs(counts[lo + k] - draws * p) <= 5 * math.sqrt(draws * p * (1 - p)) + 1


def test_per_booth_waits_beyond_the_exact_table_are_refused(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(sampler, "SUBSET_TABLE", 11)
    ring = Ring(8, (0, 2, 4), 1, (1, 2, 3))  # (3 + 1) booths-table rows times (3 + 1) counts = 16 > 11
    with pytest.raises(ResourceError, match="need a table of 16 exact integers, above 11: use --weighting placement"):
        sampler.random_states(ring, 4, 1)
    assert len(sampler.random_states(ring, 4, 2, weighting="placement")) == 2
