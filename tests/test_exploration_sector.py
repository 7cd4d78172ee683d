"""Tests of recurrence.exploration.sector: the recurrent states as objects and arrays, read-only, against orbits."""

from __future__ import annotations

from fractions import Fraction
from typing import Any

import numpy as np
import pytest

from recurrence.errors import ModelError
from recurrence.exploration import Sector, explore
from recurrence.indexing import StateIndex
from recurrence.model import Ring, parse_state
from recurrence.orbits import analyze_orbit
from recurrence.rules import step
from tests.small_rings import per_booth_rings, ring_id, small_rings

RINGS = [Ring.uniform(6, 2, vmax=2, t_wait=1), Ring.uniform(5, 1, vmax=3, t_wait=0), Ring(6, (0, 1), 2, 2)]


@pytest.mark.parametrize("ring", RINGS, ids=str)
@pytest.mark.parametrize("cars", [1, 3, 5])
def test_states_and_cycles_equal_the_cycles_of_every_orbit(ring: Ring, cars: int) -> None:
    index = StateIndex(ring, cars)
    cycles = {frozenset(analyze_orbit(ring, index.unrank(i)).cycle) for i in range(index.size)}
    sec = Sector.from_exploration(explore(ring, cars))
    assert {frozenset(c) for c in sec.cycles()} == cycles
    assert sorted(sec.states(), key=str) == sorted((s for c in cycles for s in c), key=str)
    for cycle in sec.cycles():  # each in orbit order
        assert all(step(ring, a).state == b for a, b in zip(cycle, cycle[1:] + cycle[:1], strict=True))
    states = list(sec.states())
    assert all(states[int(sec.successor[p])] == step(ring, s).state for p, s in enumerate(states))
    speeds = [sum(step(ring, s).speeds) for s in states]
    assert sec.speed.sum(axis=0).tolist() == speeds
    want = {frozenset(c): analyze_orbit(ring, next(iter(c))).mean_speed for c in cycles}
    assert [want[frozenset(c)] for c in sec.cycles()] == list(sec.mean_speeds)


def test_arrays_are_read_only() -> None:
    sec = Sector.from_exploration(explore(RINGS[0], 3))
    for name in ("occupied", "wait", "speed", "blocked", "blocker", "cluster_on_booth", "departures", "successor"):
        with pytest.raises(ValueError, match="read-only"):
            getattr(sec, name)[..., 0] = 0


def test_witness_from_a_column_or_a_state() -> None:
    ring = Ring.uniform(5, 1, vmax=2, t_wait=1)
    a, b = parse_state(ring, "[1]0101"), parse_state(ring, "[1:1]1010")
    sec = Sector.from_cycles(ring, [[a, b]])
    assert sec.witness(1, "x").state == b and sec.witness(a, "y").start == a
    assert sec.density == Fraction(3, 5) and sec.size == 2
    with pytest.raises(ModelError, match=r"a witness needs a State or a column 0\.\.1"):
        sec.witness(2, "z")
    with pytest.raises(ModelError, match="whole state space"):
        sec.attractors()


def test_from_cycles_refuses_nothing() -> None:
    with pytest.raises(ModelError, match="at least one cycle"):
        Sector.from_cycles(RINGS[0], [])


def test_blocked_equals_speed_below_cap() -> None:
    sec = Sector.from_exploration(explore(RINGS[0], 4))
    free = sec.occupied & ~sec.waiting
    assert np.array_equal(sec.blocked, free & (sec.speed < sec.caps[:, None]))


@pytest.mark.parametrize("symmetry", [False, True])
def test_the_exploration_behind_a_sector_is_read_only(symmetry: bool) -> None:
    e: Any = explore(RINGS[0], 3, symmetry=symmetry)
    sec = Sector.from_exploration(e)
    prefix = "class_" if symmetry else ""
    successor, moves, graph = (getattr(e, prefix + name) for name in ("successor", "moves", "graph"))
    for array in (successor, moves, graph.height, graph.attractor, graph.cycle_states, sec.wait,
                  e.index._int64_table):
        with pytest.raises(ValueError, match="read-only"):
            array[0] = 0


def test_whole_space_arrays_are_not_offered_on_rotation_classes() -> None:
    """On rotation classes the per-class arrays have their own names: code indexing by state fails loudly."""
    sec = Sector.from_exploration(explore(RINGS[0], 3))
    for name in ("successor", "moves", "graph"):
        with pytest.raises(AttributeError):
            getattr(sec.explored, name)


def _blocker_by_walks(occupied: np.ndarray[Any, Any], waiting: np.ndarray[Any, Any]) -> list[list[int]]:
    """The blocker of every site of every column by walking the ring site by site (the naive twin)."""
    n, out = occupied.shape[0], []
    for col in range(occupied.shape[1]):
        occ, wait = occupied[:, col].tolist(), waiting[:, col].tolist()
        row = []
        for x in range(n):
            a, hit = (x + 1) % n, None
            for _ in range(n):  # forward over the cars ahead: a waiting car, or the first car past a gap
                if not occ[a]:
                    hit = next(((a + d) % n for d in range(n) if occ[(a + d) % n]), 1 % n)
                    break
                if wait[a]:
                    hit = a
                    break
                a = (a + 1) % n
            row.append(1 % n if hit is None else hit)
        out.append(row)
    return out


@pytest.mark.parametrize("ring", [*list(small_rings(7))[::7], *list(per_booth_rings(7))[::4]], ids=ring_id)
def test_blocker_equals_a_walk_on_every_state(ring: Ring) -> None:
    for cars in range(ring.sites + 1):
        index = StateIndex(ring, cars)
        occ, wait = index.unrank_batch(np.arange(index.size))
        sec = Sector(ring, cars, occ, wait, np.array([0]), np.array([index.size]))
        assert sec.blocker.T.tolist() == _blocker_by_walks(occ, sec.waiting)


def _cluster_on_booth_by_walks(ring: Ring, occupied: np.ndarray[Any, Any]) -> list[list[bool]]:
    """Per site of every column: a car whose run of consecutive cars holds a booth (the naive twin)."""
    n, out = ring.sites, []
    for col in range(occupied.shape[1]):
        occ = occupied[:, col].tolist()
        row = []
        for x in range(n):
            cluster = {x}
            for way in (1, -1):
                y = (x + way) % n
                while occ[x] and occ[y] and y not in cluster:
                    cluster.add(y)
                    y = (y + way) % n
            row.append(bool(occ[x]) and any(y in ring.booth_set for y in cluster))
        out.append(row)
    return out


@pytest.mark.parametrize("ring", [*list(small_rings(7))[3::7], *list(per_booth_rings(7))[1::4]], ids=ring_id)
def test_cluster_on_booth_equals_a_walk_on_every_state(ring: Ring) -> None:
    for cars in range(ring.sites + 1):
        index = StateIndex(ring, cars)
        occ, wait = index.unrank_batch(np.arange(index.size))
        sec = Sector(ring, cars, occ, wait, np.array([0]), np.array([index.size]))
        assert sec.cluster_on_booth.T.tolist() == _cluster_on_booth_by_walks(ring, occ)
