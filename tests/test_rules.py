"""Tests of recurrence.rules: every rule's kernels equal its reference on every state of every small ring."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from recurrence import _ensemble_engine as engine
from recurrence import model, rules
from recurrence.batch import batch_speeds, batch_step
from recurrence.errors import ModelError, ResourceError
from recurrence.exploration import analyze_state_space
from recurrence.indexing import StateIndex, state_space_size
from recurrence.model import EMPTY, Ring, State, parse_state
from recurrence.rules import RULES, Rule, geometry, step
from tests.small_rings import per_booth_rings, ring_id, small_rings

RULE_NAMES = sorted(RULES)


def test_every_named_rule_is_defined_once() -> None:
    assert tuple(RULES) == model.RULE_NAMES and all(RULES[n].name == n for n in RULES)


def _with_rule(ring: Ring, rule: str) -> Ring:
    return Ring(ring.sites, ring.booths, ring.vmax, ring.waits or ring.t_wait, rule)


RINGS = [_with_rule(r, rule) for rule in RULE_NAMES for r in [*small_rings(7), *per_booth_rings(7)]
         if rule != "tollbooth" or not r.equal_waits]  # the paper's rule with one wait: tests/test_batch.py


def _states(occ: np.ndarray, wait: np.ndarray) -> list[State]:
    cells = np.where(occ, wait.astype(np.int64), EMPTY)
    return [State(tuple(col)) for col in cells.T.tolist()]


def _check_sector(ring: Ring, cars: int) -> None:
    """Both kernels' speeds equal the reference speeds on every state of S(N, n)."""
    index = StateIndex(ring, cars)
    occ, wait = index.unrank_batch(np.arange(index.size, dtype=np.int64))
    states = _states(occ, wait)
    reference = [RULES[ring.rule].speeds(ring, s, s.cars) for s in states]
    site = batch_speeds(ring, occ, wait)
    for j, (s, want) in enumerate(zip(states, reference, strict=True)):
        assert tuple(site[list(s.cars), j].tolist()) == want, (ring, s)
        assert not site[[x for x in range(ring.sites) if s.cells[x] == EMPTY], j].any()
    if 0 < cars < ring.sites:
        tab, batch = engine.Tables.of(ring), engine.encode(ring, states)
        assert engine._speeds(tab, batch.pos, batch.wait).tolist() == [list(v) for v in reference]


@pytest.mark.parametrize("ring", RINGS, ids=lambda r: f"{r.rule}-{ring_id(r)}-w{'.'.join(map(str, r.waits))}")
def test_kernels_equal_the_reference_on_every_state(ring: Ring) -> None:
    for cars in range(ring.sites + 1):
        _check_sector(ring, cars)


@st.composite
def large_ring_states(draw: st.DrawFn) -> tuple[Ring, list[State]]:
    sites = draw(st.integers(20, 300))
    booths = tuple(sorted(draw(st.sets(st.integers(0, sites - 1), max_size=12))))
    waits = tuple(draw(st.integers(0, 4)) for _ in booths)
    ring = Ring(sites, booths, draw(st.integers(1, 6)), waits, draw(st.sampled_from(RULE_NAMES)))
    out = []
    for _ in range(draw(st.integers(1, 4))):
        cars = draw(st.sets(st.integers(0, sites - 1), min_size=1, max_size=sites - 1))
        out.append(State.from_cars(sites, cars, {x: draw(st.integers(0, ring.wait_at(x)))
                                                 for x in cars if x in ring.booth_set}))
    return ring, out


@settings(max_examples=60, deadline=None)
@given(large_ring_states())
def test_kernels_equal_the_reference_on_large_rings(drawn: tuple[Ring, list[State]]) -> None:
    ring, states = drawn
    for s in states:
        want = step(ring, s)
        occ = np.array([c != EMPTY for c in s.cells])[:, None]
        wait = np.array([max(c, 0) for c in s.cells], dtype=np.int64)[:, None]
        new_occ, new_wait, moves = batch_step(ring, occ, wait)
        assert _states(new_occ, new_wait)[0] == want.state and int(moves[0]) == want.moves
        tab, batch = engine.Tables.of(ring), engine.encode(ring, [s])
        nxt, speeds, _ = engine.step(tab, batch)
        assert engine.decode(ring, nxt)[0] == want.state and tuple(speeds[0].tolist()) == want.speeds


# --- the fi rule -----------------------------------------------------------------------------------


@pytest.mark.parametrize("vmax", [1, 2, 3, 4])
@pytest.mark.parametrize("sites", range(1, 11))
def test_fi_without_booths_is_the_fukui_ishibashi_result(sites: int, vmax: int) -> None:
    """Every attractor of every S(N, n) has <V> = min(V_max, (1 - rho)/rho) (the known result)."""
    ring = Ring(sites, (), vmax, 0, rule="fi")
    for cars in range(1, sites + 1):
        rho = Fraction(cars, sites)
        want = min(Fraction(vmax), (1 - rho) / rho)
        assert {a.mean_speed for a in analyze_state_space(ring, cars).attractors} == {want}, cars


def test_the_paper_rule_differs_from_fi_without_booths() -> None:
    """N = 3, two cars, V_max = 1: under fi the follower waits every other step (<V> = 1/2); under the
    green wave the pair moves together every step (<V> = 1)."""
    for rule, want in (("fi", Fraction(1, 2)), ("tollbooth", Fraction(1))):
        ss = analyze_state_space(Ring(3, (), 1, 0, rule=rule), 2)
        assert {a.mean_speed for a in ss.attractors} == {want}


def test_fi_stops_a_car_directly_behind_another() -> None:
    ring = Ring(10, (7,), vmax=2, t_wait=0, rule="fi")
    r = step(ring, parse_state(ring, "1100101[1]00"))
    assert r.speeds == (0, 2, 1, 0, 2)  # car 0 and car 6 have a car directly ahead


# --- per-booth waits ---------------------------------------------------------------------------------


def test_per_booth_waits_set_each_booth_its_own_wait() -> None:
    ring = Ring(6, (3, 0), vmax=2, t_wait=(2, 0))  # booth 3 holds 2 steps, booth 0 none
    assert ring.waits == (0, 2) and ring.t_wait == 2 and not ring.equal_waits
    r = step(ring, parse_state(ring, "[0]01[0]01"))
    assert r.state == parse_state(ring, "[1]00[1:2]00")
    with pytest.raises(ModelError, match="wait 1 is larger than t_wait = 0 of its booth"):
        parse_state(ring, "[1:1]00[0]00")


@pytest.mark.parametrize("ring", list(per_booth_rings(6)), ids=lambda r: f"{ring_id(r)}-w{r.waits}")
def test_per_booth_state_counts_equal_enumeration(ring: Ring) -> None:
    for cars in range(ring.sites + 1):
        brute = 0
        for mask in range(2**ring.sites):
            sites = [x for x in range(ring.sites) if mask >> x & 1]
            if len(sites) == cars:
                brute += int(np.prod([ring.wait_at(x) + 1 for x in sites if x in ring.booth_set]))
        assert state_space_size(ring, cars) == StateIndex(ring, cars).size == brute


@pytest.mark.parametrize("ring", [r for r in small_rings(6) if len(r.booths) >= 2][::5], ids=ring_id)
def test_equal_per_booth_waits_are_the_ring_of_one_wait(ring: Ring) -> None:
    same = Ring(ring.sites, ring.booths, ring.vmax, (ring.t_wait,) * len(ring.booths))
    assert same == ring and hash(same) == hash(ring)
    for cars in range(1, ring.sites + 1):
        assert analyze_state_space(same, cars) == analyze_state_space(ring, cars)


def test_wrong_number_of_waits_is_refused() -> None:
    with pytest.raises(ModelError, match="t_wait gives 3 waits for 2 booths"):
        Ring(6, (0, 3), 1, (1, 2, 3))
    with pytest.raises(ModelError, match="unknown rule 'nagel'"):
        Ring(6, (0, 3), 1, 1, rule="nagel")


# --- the geometry and rules without kernels -----------------------------------------------------------


def test_geometry_from_the_ring_alone() -> None:
    ring = Ring(8, (2, 5), vmax=3, t_wait=(1, 4))
    g = geometry(ring)
    assert g.caps.tolist() == [min(3, ring.booth_distance(x) or 3) for x in range(8)]
    assert g.booth.tolist() == [x in (2, 5) for x in range(8)]
    assert g.arrive.tolist() == [ring.wait_at(y % 8) for y in range(16)]
    assert geometry(ring) is g


def test_a_rule_without_kernels_runs_on_its_reference(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(RULES, "plain", Rule("plain", rules.fi_speeds, "fi without kernels"))
    monkeypatch.setattr(model, "RULE_NAMES", (*model.RULE_NAMES, "plain"))  # a new rule is named in the model
    ring = Ring(9, (0, 4), vmax=3, t_wait=(1, 2), rule="plain")
    fi = Ring(9, (0, 4), vmax=3, t_wait=(1, 2), rule="fi")
    for cars in (1, 4, 8):
        assert analyze_state_space(ring, cars).attractors == analyze_state_space(fi, cars).attractors
    states = [parse_state(ring, "[1]110[1:2]1100")]
    assert engine.step(engine.Tables.of(ring), engine.encode(ring, states))[1].tolist() == \
        [list(step(fi, states[0]).speeds)]
    with pytest.raises(ResourceError, match="rule 'plain' has no site-major kernel"):
        rules.check_reference_batch(ring, rules.REFERENCE_CELLS, "site-major")
