"""Every fast engine at every integer-type boundary of its parameters, against the reference step.

The waits, speeds, moves, heights and indices of the array engines are stored in the narrowest
integer type that holds them; these tests put ``t_wait``, ``V_max`` and ``N`` just below, on and
just above each boundary (int8, int16, uint16, int32, ...) on rings tiny enough for
:func:`recurrence.rules.step` and :func:`recurrence.orbits.analyze_orbit` to be cheap, and compare.
Where even the reference is too slow (``t_wait = 10^6``) the expected values come from a closed
form derived by hand: a lone car on a ring of ``N`` sites with one booth travels
``ceil(N / min(V_max, N - 1))`` steps from the booth back to it and then stands ``t_wait`` more
steps, so its period is ``λ = ceil(N / min(V_max, N - 1)) + t_wait`` and ``⟨V⟩ = N / λ``.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

from recurrence import ensemble as ens
from recurrence.batch import batch_step
from recurrence.errors import ModelError
from recurrence.exploration import analyze_state_space, explore
from recurrence.graph import RECURRENT
from recurrence.indexing import StateIndex
from recurrence.model import EMPTY, MAX_VMAX, Ring, State, format_state, parse_state
from recurrence.orbits import analyze_orbit
from recurrence.patterns import check_pattern, parse_pattern
from recurrence.rules import speed_dtype, step, wait_dtype

SMALL_WAITS = [126, 127, 128, 254, 255, 256]
"""t_wait at the int8 and uint8 boundaries."""

WIDE_WAITS = [32767, 32768, 65535, 65536]
"""t_wait at the int16 and uint16 boundaries: reference orbits of about 10^5 steps (marked slow)."""

WAITS = SMALL_WAITS + WIDE_WAITS

SLOW = pytest.mark.slow

HUGE_WAITS = [2**31 - 1, 2**31, 2**32, 2**62]
"""t_wait at the int32 and uint32 boundaries and the engines' limit: single steps only."""


def _lone_car_period(ring: Ring) -> int:
    return -(-ring.sites // min(ring.vmax, ring.sites - 1)) + ring.t_wait


def _columns(states: list[State]) -> tuple[np.ndarray, np.ndarray]:
    occ = np.array([[c != EMPTY for c in s.cells] for s in states], dtype=np.bool_).T
    wait = np.array([[max(c, 0) for c in s.cells] for s in states], dtype=np.int64).T
    return occ, wait


def _state(occ: np.ndarray, wait: np.ndarray, j: int) -> State:
    return State(tuple(int(wait[x, j]) if occ[x, j] else EMPTY for x in range(occ.shape[0])))


def _boundary_states(ring: Ring) -> list[State]:
    """States whose booth cars carry the extreme waits 0, 1, t_wait - 1 and t_wait."""
    out = []
    for top in sorted({0, 1, max(ring.t_wait - 1, 0), ring.t_wait}):
        for others in ((1,), (1, 2), (2, 3), ()):
            cells = [EMPTY] * ring.sites
            cells[0] = top
            for x in others:
                cells[x % ring.sites] = 0 if x % ring.sites not in ring.booth_set else top
            out.append(State(tuple(cells)))
    return out


@pytest.mark.parametrize("t_wait", WAITS + HUGE_WAITS)
@pytest.mark.parametrize(("sites", "booths"), [(3, (0,)), (5, (0, 2)), (6, (0, 1, 3))])
def test_batch_step_at_wait_boundaries(t_wait: int, sites: int, booths: tuple[int, ...]) -> None:
    ring = Ring(sites, booths, vmax=2, t_wait=t_wait)
    states = _boundary_states(ring)
    occ, wait = _columns(states)
    new_occ, new_wait, moves = batch_step(ring, occ, wait.astype(wait_dtype(ring)))
    assert new_wait.dtype == wait_dtype(ring)
    for j, s in enumerate(states):
        r = step(ring, s)
        assert _state(new_occ, new_wait, j) == r.state
        assert int(moves[j]) == r.moves


@pytest.mark.parametrize(("sites", "vmax"), [(5, 126), (5, 127), (5, 128), (5, MAX_VMAX),
                                              (126, 200), (127, 127), (128, 128), (129, 1000)])
def test_batch_step_at_speed_boundaries(sites: int, vmax: int) -> None:
    """Speeds up to min(V_max, N - 1): int8 below 128, wider above; V_max up to the largest accepted."""
    rng = np.random.default_rng(sites)
    for booths in ((), (0,), (0, sites // 2)):
        ring = Ring(sites, booths, vmax, t_wait=1)
        states = []
        for cars in (1, 2, sites // 2, sites - 1):
            for _ in range(3):
                sites_taken = sorted(rng.choice(sites, size=cars, replace=False).tolist())
                waits = {x: int(rng.integers(0, 2)) for x in sites_taken if x in ring.booth_set}
                states.append(State.from_cars(sites, sites_taken, waits))
        occ, wait = _columns(states)
        new_occ, new_wait, moves = batch_step(ring, occ, wait.astype(wait_dtype(ring)))
        for j, s in enumerate(states):
            r = step(ring, s)
            assert _state(new_occ, new_wait, j) == r.state and int(moves[j]) == r.moves


def test_dtypes_widen_at_the_boundaries() -> None:
    names = [wait_dtype(Ring(3, (0,), 2, w)).__name__ for w in (127, 128, 32767, 32768, 2**31 - 1, 2**31)]
    assert names == ["int8", "int16", "int16", "int32", "int32", "int64"]
    assert speed_dtype(Ring(127, (), 200, 0)).__name__ == "int8"
    assert speed_dtype(Ring(128, (), 200, 0)).__name__ == "int16"
    with pytest.raises(ModelError, match="t_wait"):
        wait_dtype(Ring(3, (0,), 2, 2**62 + 1))


@pytest.mark.parametrize("t_wait", [*SMALL_WAITS, *(pytest.param(w, marks=SLOW) for w in WIDE_WAITS)])
def test_state_space_periods_and_speeds_at_wait_boundaries(t_wait: int) -> None:
    """One car on 3 sites: one attractor; its period and speed equal the reference orbit's."""
    ring = Ring.uniform(3, 1, vmax=2, t_wait=t_wait)
    ss = analyze_state_space(ring, 1)
    orbit = analyze_orbit(ring, parse_state(ring, "[1]00"))
    assert [(a.period, a.mean_speed) for a in ss.attractors] == [(orbit.period, orbit.mean_speed)]
    assert orbit.period == _lone_car_period(ring)
    assert ss.ensemble_mean_speed == Fraction(3, _lone_car_period(ring))
    assert ss.size == t_wait + 3


@pytest.mark.parametrize(("t_wait", "sites", "vmax"), [
    *((w, n, v) for w in WIDE_WAITS for n, v in ((3, 2), (4, 3), (5, MAX_VMAX))), (10**6, 4, 3)])
def test_state_space_lone_car_closed_form(t_wait: int, sites: int, vmax: int) -> None:
    """Where the reference orbit is long: the closed form of the module docstring (checked against
    the reference on the small waits above)."""
    ring = Ring.uniform(sites, 1, vmax=vmax, t_wait=t_wait)
    ss = analyze_state_space(ring, 1)
    period = _lone_car_period(ring)
    assert [(a.period, a.mean_speed) for a in ss.attractors] == [(period, Fraction(sites, period))]


@pytest.mark.parametrize("t_wait", [126, 127, 128, 255, 256])
def test_state_space_every_orbit_against_reference(t_wait: int) -> None:
    """Two cars on a two-booth ring: every state's attractor against its reference orbit."""
    ring = Ring(4, (0, 2), vmax=3, t_wait=t_wait)
    e = explore(ring, 2)
    attractors = e.attractors()
    rng = np.random.default_rng(t_wait)
    for i in rng.choice(e.index.size, size=25, replace=False).tolist():
        orbit = analyze_orbit(ring, e.state(i))
        a = attractors[int(e.attractor_of(np.array([i]))[0])]
        assert (a.period, a.mean_speed) == (orbit.period, orbit.mean_speed)


def test_transients_longer_than_uint16() -> None:
    """A full ring of 2 sites stands still while its booth car counts down: a transient of t_wait."""
    t_wait = 65536
    ring = Ring(2, (0,), vmax=1, t_wait=t_wait)
    e = explore(ring, 2)
    assert e.summary().max_transient == t_wait and len(e.periods) == 1
    assert int(e.heights(np.array([e.index.rank(State((0, 0)))]))[0]) == RECURRENT
    assert int(e.heights(np.array([e.index.rank(State((1, 0)))]))[0]) == t_wait - 1
    r = check_pattern(e, "[1:+]")  # a waiting car: last seen at wait 1, t_wait - 1 steps in
    assert (r.absent_from, r.height, r.witness, r.start) == (t_wait, t_wait - 1, State((1, 0)),
                                                              State((t_wait, 0)))


@pytest.mark.parametrize("t_wait", [*SMALL_WAITS, pytest.param(32767, marks=SLOW), pytest.param(32768, marks=SLOW)])
def test_pattern_checker_at_wait_boundaries(t_wait: int) -> None:
    """A pattern naming the largest wait matches exactly the cycle state the reference reaches."""
    ring = Ring.uniform(3, 1, vmax=2, t_wait=t_wait)
    e = explore(ring, 1)
    for text in (f"[1:{t_wait}]", f"[1:{t_wait - 1}]", "[1:+]"):
        r = check_pattern(e, text)
        pattern = parse_pattern(text)
        orbit = analyze_orbit(ring, parse_state(ring, "[1]00"))
        on_cycle = [s for s in orbit.cycle if pattern.matches(ring, s, 0)]
        assert r.absent_from is None and r.witness in on_cycle
        every = [e.state(i) for i in range(e.index.size)]
        assert r.matching == sum(pattern.matches(ring, s, 0) for s in every)
    with pytest.raises(ModelError, match="it can never match"):  # a wait the ring cannot have
        check_pattern(e, f"[1:{t_wait + 1}]")


@pytest.mark.parametrize("t_wait", [*SMALL_WAITS, pytest.param(32767, marks=SLOW), pytest.param(32768, marks=SLOW)])
def test_ensemble_engine_orbits_at_wait_boundaries(t_wait: int) -> None:
    """The car-major engine (int16 waits up to 32767, int32 above) against the reference orbit."""
    ring = Ring(5, (0, 3), vmax=2, t_wait=t_wait)
    states = [parse_state(ring, text) for text in
              (f"[1:{t_wait}]00[0]0", "[1]10[0]0", f"[1]10[1:{t_wait - 1}]0", "[0]11[1]1")]
    for state, row in zip(states, ens.batch_orbits(ring, states), strict=True):
        orbit = analyze_orbit(ring, state)
        assert (row.transient, row.period, row.mean_speed) == (orbit.transient, orbit.period,
                                                               orbit.mean_speed)


@pytest.mark.parametrize("t_wait", WAITS + HUGE_WAITS)
def test_ensemble_engine_step_at_wait_boundaries(t_wait: int) -> None:
    ring = Ring(6, (0, 1, 3), vmax=2, t_wait=t_wait)
    states = _boundary_states(ring)
    for s, r in zip(states, ens.step_states(ring, states), strict=True):
        assert r == step(ring, s)


@pytest.mark.parametrize("t_wait", [32767, 32768])
def test_ensemble_engine_full_ring_at_int16_boundary(t_wait: int) -> None:
    """A full ring counts its booth car down for t_wait steps: int16 waits up to 32767, int32 above."""
    ring = Ring(2, (0,), vmax=1, t_wait=t_wait)
    state = State((t_wait, 0))
    row = ens.batch_orbits(ring, [state])[0]
    assert (row.transient, row.period, row.mean_speed) == (t_wait, 1, 0)
    assert ens.step_states(ring, [state])[0] == step(ring, state)


@pytest.mark.slow
@pytest.mark.parametrize("t_wait", [65535, 65536])
def test_ensemble_engine_lone_car_at_uint16_boundary(t_wait: int) -> None:
    ring = Ring.uniform(3, 1, vmax=2, t_wait=t_wait)
    row = ens.batch_orbits(ring, [parse_state(ring, "[1]00")])[0]
    assert (row.period, row.mean_speed) == (_lone_car_period(ring), Fraction(3, _lone_car_period(ring)))


def test_index_waits_round_trip_at_wait_boundaries() -> None:
    for t_wait in (127, 128, 255, 256, 32768, 65536):
        ring = Ring(4, (0,), vmax=2, t_wait=t_wait)  # 3 (t_wait + 2) states with 2 cars
        index = StateIndex(ring, 2)
        ids = np.arange(index.size, dtype=np.int64)
        occ, wait = index.unrank_batch(ids)
        assert wait.dtype == wait_dtype(ring) and int(wait.max()) == t_wait
        assert (index.rank_batch(occ, wait) == ids).all()
        for i in (0, index.size // 2, index.size - 1):
            assert _state(occ, wait, i) == index.unrank(i)
            format_state(ring, index.unrank(i))
