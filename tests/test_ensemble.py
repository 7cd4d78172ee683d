"""Tests of recurrence.ensemble: the batched step and orbits against the reference, ensembles, CLI."""

from __future__ import annotations

import itertools
import json
import random
from collections import Counter
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from recurrence import _ensemble_engine as engine
from recurrence import ensemble as ens
from recurrence import rules
from recurrence.cli import main
from recurrence.ensemble import (
    EnsembleResult,
    Spread,
    batch_orbits,
    ensemble_memory,
    ensemble_states,
    finite_size_scan,
    format_ensemble,
    parse_states,
    random_ensemble,
    states_ensemble,
    step_states,
)
from recurrence.errors import MemoryLimitError, ModelError, StepLimitError
from recurrence.model import EMPTY, Ring, State, format_state, parse_state
from recurrence.orbits import analyze_orbit
from recurrence.rules import step
from tests.strategies import ring_states, rings


def _random_state(rnd: random.Random, ring: Ring, cars: int) -> State:
    cells = [EMPTY] * ring.sites
    for x in rnd.sample(range(ring.sites), cars):
        cells[x] = rnd.randint(0, ring.t_wait) if x in ring.booth_set else 0
    return State(tuple(cells))


# Rings for the agreement tests: all three cases of Theorem 1, t_wait 0-3, V_max 1-4, uniform and
# irregular booths, no booth, one site; each with car counts from empty to full.
RINGS = [
    Ring.uniform(10, 1, vmax=3, t_wait=0),     # case (a)
    Ring.uniform(30, 3, vmax=3, t_wait=2),     # case (b): L = 10 = 1 mod 3
    Ring.uniform(40, 4, vmax=4, t_wait=2),     # case (c)
    Ring.uniform(24, 2, vmax=1, t_wait=3),     # case (b), V_max = 1
    Ring.uniform(36, 3, vmax=2, t_wait=1),     # case (c)
    Ring(23, (0, 3, 4, 15), vmax=4, t_wait=3),  # irregular booths, adjacent ones
    Ring(17, (), vmax=2, t_wait=1),            # no booth
    Ring(1, (0,), vmax=1, t_wait=1),
    Ring(7, (3,), vmax=10, t_wait=2),          # V_max larger than the ring
    Ring.uniform(120, 6, vmax=4, t_wait=2),    # medium
    Ring(97, (5, 11, 40, 41, 80), vmax=3, t_wait=1),
]


def _batch(ring: Ring, seed: int, per_count: int = 3) -> list[State]:
    rnd = random.Random(seed)
    counts = sorted({0, 1, 2, ring.sites // 4, ring.sites // 2, ring.sites - 2, ring.sites - 1,
                     ring.sites} & set(range(ring.sites + 1)))
    return [_random_state(rnd, ring, n) for n in counts for _ in range(per_count)]


# --- the batched step -----------------------------------------------------------------------------


@pytest.mark.parametrize("ring", RINGS, ids=lambda r: f"N{r.sites}-B{len(r.booths)}-V{r.vmax}-t{r.t_wait}")
def test_batch_step_equals_reference(ring: Ring) -> None:
    states = _batch(ring, seed=ring.sites, per_count=4)
    assert step_states(ring, states) == tuple(step(ring, s) for s in states)


@st.composite
def ring_batches(draw: st.DrawFn) -> tuple[Ring, list[State]]:
    ring = draw(rings(max_sites=16))
    seed = draw(st.integers(0, 2**32 - 1))
    cars = draw(st.integers(0, ring.sites))
    rnd = random.Random(seed)
    return ring, [_random_state(rnd, ring, cars) for _ in range(draw(st.integers(1, 6)))]


@settings(max_examples=150, deadline=None)
@given(ring_batches())
def test_batch_step_property(batch: tuple[Ring, list[State]]) -> None:
    ring, states = batch
    assert step_states(ring, states) == tuple(step(ring, s) for s in states)


@pytest.mark.parametrize("density", [0.05, 0.3, 0.6, 0.95])
def test_both_green_wave_routes_equal_reference(density: float) -> None:
    """The pointer-jumping and the segmented-scan routes each agree with model.step."""
    ring = Ring(200, (0, 7, 8, 50, 120, 121, 122, 199), vmax=4, t_wait=3)
    rnd = random.Random(7)
    states = [_random_state(rnd, ring, int(density * ring.sites)) for _ in range(12)]
    tab, batch = engine.Tables.of(ring), engine.encode(ring, states)
    gap = np.diff(batch.pos, axis=1, append=batch.pos[:, :1] + ring.sites) - 1
    follower = gap == 0
    own = np.minimum(np.take(tab.cap, batch.pos), gap + follower * tab.vmax).astype(batch.pos.dtype)
    own *= batch.wait == 0
    expected = np.array([step(ring, s).speeds for s in states])
    assert (rules._pointer_jump(own.copy(), follower) == expected).all()
    assert (rules._segmented_scan(own.copy(), follower, tab.vmax, own.shape[1]) == expected).all()


def test_wide_dtype_on_rings_of_16384_sites_or_more() -> None:
    """Rings too large for int16 run in int32 and still agree with the reference."""
    ring = Ring(16_400, (0, 3, 4, 9000, 16_399), vmax=4, t_wait=2)
    assert engine.cell_dtype(ring) is np.int32 and engine.cell_dtype(Ring(16_383, (), 1, 0)) is np.int16
    states = [*ensemble_states(ring, 2000, 2, seed=1), State.from_cars(16_400, range(16_000, 16_400))]
    assert step_states(ring, states) == tuple(step(ring, s) for s in states)


def test_clusters_across_the_end_of_the_array() -> None:
    """A cluster that wraps from the last car to car 0, with a booth and a waiting car in it."""
    ring = Ring(12, (1, 6), vmax=3, t_wait=2)
    states = [parse_state(ring, t) for t in
              ["1[1]0000[0]00011", "1[1:1]0000[0]00111", "0[1]1110[0]01111", "1[1]1111[1:2]11101"]]
    assert step_states(ring, states) == tuple(step(ring, s) for s in states)


# --- batched orbits agree with single-state orbits -------------------------------------------------


@pytest.mark.parametrize("ring", RINGS, ids=lambda r: f"N{r.sites}-B{len(r.booths)}-V{r.vmax}-t{r.t_wait}")
def test_batch_orbits_equal_analyze_orbit(ring: Ring) -> None:
    states = _batch(ring, seed=ring.sites + 1)
    rows = batch_orbits(ring, states)
    for s, row in zip(states, rows, strict=True):
        orbit = analyze_orbit(ring, s)
        assert row.closed and row.initial == s
        assert (row.transient, row.period, row.mean_speed) == \
            (orbit.transient, orbit.period, orbit.mean_speed), format_state(ring, s)
        assert row.cycle_moves == sum(orbit.cycle_moves)


@settings(max_examples=100, deadline=None)
@given(ring_states(max_sites=14))
def test_batch_orbits_property(ring_state: tuple[Ring, State]) -> None:
    ring, s = ring_state
    row, orbit = batch_orbits(ring, [s])[0], analyze_orbit(ring, s)
    assert (row.transient, row.period, row.mean_speed) == \
        (orbit.transient, orbit.period, orbit.mean_speed)


@settings(max_examples=60, deadline=None)
@given(ring_batches())
def test_batch_orbits_property_on_batches(batch: tuple[Ring, list[State]]) -> None:
    ring, states = batch
    for s, row in zip(states, batch_orbits(ring, states), strict=True):
        orbit = analyze_orbit(ring, s)
        assert (row.transient, row.period, row.mean_speed) == \
            (orbit.transient, orbit.period, orbit.mean_speed)


def test_model_worked_example() -> None:
    ring = Ring.uniform(12, 2, vmax=3, t_wait=2)
    row = batch_orbits(ring, [parse_state(ring, "[0]01110[1:1]00101")])[0]
    assert (row.transient, row.period, row.cycle_moves, row.mean_speed) == (2, 3, 12, Fraction(2, 3))


def test_rows_closing_at_very_different_times() -> None:
    """One batch mixing a fixed point, short and long transients and periods."""
    ring = Ring.uniform(400, 40, vmax=4, t_wait=2)
    rnd = random.Random(3)
    states = [_random_state(rnd, ring, n) for n in (64,) * 6] + \
        [_random_state(rnd, ring, 64) for _ in range(2)]
    states[0] = State.from_cars(400, range(0, 256, 4))  # evenly spaced: a short transient
    rows = batch_orbits(ring, states)
    for s, row in zip(states, rows, strict=True):
        orbit = analyze_orbit(ring, s)
        assert (row.transient, row.period, row.mean_speed) == \
            (orbit.transient, orbit.period, orbit.mean_speed)
    assert len({r.transient for r in rows}) > 3


def test_mixed_car_counts_keep_input_order() -> None:
    ring = Ring.uniform(20, 2, vmax=2, t_wait=1)
    rnd = random.Random(5)
    states = [_random_state(rnd, ring, n) for n in (3, 10, 3, 0, 20, 10)]
    rows = batch_orbits(ring, states)
    assert [r.index for r in rows] == list(range(6))
    assert [r.initial for r in rows] == states
    assert [r.cars for r in rows] == [3, 10, 3, 0, 20, 10]
    assert rows[3].mean_speed is None and rows[4].mean_speed == 0


# --- open rows --------------------------------------------------------------------------------------


def test_open_rows_are_reported_never_averaged() -> None:
    ring = Ring.uniform(200, 20, vmax=4, t_wait=2)
    res = random_ensemble(ring, 50, 6, seed=2, max_steps=5)
    assert (res.samples, res.closed, res.open) == (6, 0, 6)
    assert res.speeds == {} and res.mean_speed is None and res.transient is None
    assert all(r.transient is None and r.period is None and r.steps == 5 for r in res.open_rows)
    data = res.summary_dict(witnesses=2)
    assert data["open"] == 6 and data["mean_speed"] is None and len(data["open_rows"]) == 2
    assert parse_state(ring, data["open_rows"][0]["state"]) == res.rows[0].initial


def test_some_rows_open_some_closed() -> None:
    ring = Ring.uniform(40, 4, vmax=4, t_wait=2)
    states = [State.from_cars(40, range(0, 40, 5)), *ensemble_states(ring, 8, 5, seed=4)]
    full = batch_orbits(ring, states)
    mu, lam = full[0].transient, full[0].period
    assert mu is not None and lam is not None
    bound = mu + 2 * lam + 1  # enough for Brent on the first row
    res = states_ensemble(ring, states, max_steps=bound)
    assert 1 <= res.closed < res.samples
    for r, f in zip(res.rows, full, strict=True):
        assert r.period in (None, f.period) and r.transient in (None, f.transient)
    closed = [v for r in res.closed_rows if (v := r.mean_speed) is not None]
    assert res.mean_speed == sum(closed, Fraction()) / res.closed


# --- ensembles ----------------------------------------------------------------------------------------


def test_random_states_reproducible_and_valid() -> None:
    ring = Ring.uniform(60, 6, vmax=3, t_wait=3)
    a = ensemble_states(ring, 20, 10, seed=11)
    assert a == ensemble_states(ring, 20, 10, seed=11) != ensemble_states(ring, 20, 10, seed=12)
    for s in a + ensemble_states(ring, 20, 10, seed=11, weighting="placement"):
        assert s.n_cars == 20 and parse_state(ring, format_state(ring, s)) == s


@pytest.mark.parametrize(("weighting", "booth_share"), [("state", Fraction(1, 2)),
                                                        ("placement", Fraction(1, 3))])
def test_weightings(weighting: str, booth_share: Fraction) -> None:
    """One car on a 3-site ring with one booth and t_wait = 1: S has 4 states, 2 on the booth."""
    ring = Ring(3, (0,), vmax=1, t_wait=1)
    draws = Counter(ensemble_states(ring, 1, 6000, seed=0, weighting=weighting))  # type: ignore[arg-type]
    on_booth = sum(c for s, c in draws.items() if s.cells[0] != EMPTY)
    assert len(draws) == 4 and abs(Fraction(on_booth, 6000) - booth_share) < Fraction(3, 100)
    assert abs(draws[State((1, -1, -1))] - draws[State((0, -1, -1))]) < 300  # waits uniform


@pytest.mark.parametrize("weighting", ["state", "placement"])
@pytest.mark.parametrize("ring", RINGS, ids=lambda r: f"N{r.sites}-B{len(r.booths)}")
def test_random_states_every_car_count(ring: Ring, weighting: str) -> None:
    """Fewer cars than booths, more cars than free sites, empty and full rings."""
    for cars in range(ring.sites + 1):
        for s in ensemble_states(ring, cars, 2, seed=cars, weighting=weighting):  # type: ignore[arg-type]
            assert s.n_cars == cars and parse_state(ring, format_state(ring, s)) == s


def test_state_weighting_is_uniform_on_a_small_state_space() -> None:
    """Two cars, three sites of which two are booths, t_wait = 2: |S| = 3*3 + 2*3 = 15 states."""
    ring = Ring(3, (0, 1), vmax=1, t_wait=2)
    draws = Counter(ensemble_states(ring, 2, 15_000, seed=3))
    assert len(draws) == 15 and max(draws.values()) - min(draws.values()) < 200


def test_ensemble_result_statistics() -> None:
    ring = Ring(20, (0, 3), vmax=3, t_wait=1)
    res = random_ensemble(ring, 6, 12, seed=0)
    speeds = [v for r in res.rows if (v := r.mean_speed) is not None]
    assert len(speeds) == 12 and res.mean_speed is not None
    assert res.speeds == dict(sorted(Counter(speeds).items()))
    assert res.mean_speed == sum(speeds, Fraction()) / 12
    assert res.speed_variance == sum(((v - res.mean_speed) ** 2 for v in speeds), Fraction()) / 12
    assert res.speed_range == (min(speeds), max(speeds))
    assert res.theorem is None and res.mismatches == () and res.regime is None
    assert res.transient == Spread.of(t for r in res.rows if (t := r.transient) is not None)


def test_spread() -> None:
    assert Spread.of([5]) == Spread(5, Fraction(5), 5, Fraction(5))
    assert Spread.of([4, 1, 2]).to_dict() == {"min": "1", "median": "2", "max": "4", "mean": "7/3"}
    assert json.loads(Spread.of([4, 1, 2]).to_json()) == Spread.of([4, 1, 2]).to_dict()
    with pytest.raises(ModelError):
        Spread.of([])


def test_states_ensemble_and_parse_states() -> None:
    ring = Ring(10, (7,), vmax=2, t_wait=0)
    states = parse_states(ring, "# the paper's example\n1100101[1]00\n\n0011010[1]01\n")
    res = states_ensemble(ring, states)
    assert res.speeds == {Fraction(1): 2} and res.theorem == 1 and res.seed is None
    with pytest.raises(ModelError, match="different numbers of cars: \\[4, 5\\]"):
        states_ensemble(ring, [*states, parse_state(ring, "1100100[1]00")])
    with pytest.raises(ModelError, match="empty"):
        states_ensemble(ring, [])
    with pytest.raises(ModelError, match="line 1: "):
        parse_states(ring, "1100101100")


@pytest.mark.parametrize(("call", "message"), [
    (lambda r: ensemble_states(r, 21, 2), "cars must be between 0 and the 20 sites"),
    (lambda r: ensemble_states(r, 5, 0), "samples must be at least 1"),
    (lambda r: ensemble_states(r, 5, 2, weighting="x"), "unknown weighting"),  # type: ignore[arg-type]
    (lambda r: random_ensemble(r, 5, 2, max_steps=0), "max_steps must be a positive integer"),
    (lambda r: batch_orbits(r, [State((0,) * 3)]), "state 0: the state has 3 sites"),
])
def test_bad_input(call: object, message: str) -> None:
    ring = Ring.uniform(20, 2, vmax=2, t_wait=1)
    with pytest.raises(ModelError, match=message):
        call(ring)  # type: ignore[operator]


def test_a_batch_too_large_for_memory_is_refused_up_front() -> None:
    ring = Ring.uniform(20, 2, vmax=2, t_wait=1)
    for call in (lambda: random_ensemble(ring, 5, 10**6, max_memory=2**20),
                 lambda: ensemble_states(ring, 5, 10**6, max_memory=2**20)):
        with pytest.raises(MemoryLimitError, match="GiB of memory; the limit is"):
            call()


def test_bad_waits_are_named() -> None:
    ring = Ring(5, (2,), vmax=2, t_wait=1)
    with pytest.raises(ModelError, match="state 1: site 2: wait 2 is not allowed \\(at most 1 there\\)"):
        batch_orbits(ring, [State((0, -1, 1, -1, -1)), State((0, -1, 2, -1, -1))])
    with pytest.raises(ModelError, match="state 0: site 0: wait 1 is not allowed \\(at most 0"):
        step_states(ring, [State((1, -1, -1, -1, -1))])
    with pytest.raises(ModelError, match="state 0 is not a State"):
        step_states(ring, ["0[0]000"])  # type: ignore[list-item]


def test_the_progress_bar_counts_rows_and_notes_the_ring_and_phase(monkeypatch: pytest.MonkeyPatch) -> None:
    seen: list[object] = []

    class Recorder:
        def __init__(self, total: int | None, what: str, enabled: bool | None = None) -> None:
            seen.append((what, enabled))

        def __enter__(self) -> Recorder:
            return self

        def __exit__(self, *exc: object) -> None:
            seen.append("closed")

        def advance(self, count: int) -> None:
            seen.append(count)

        def note(self, text: str) -> None:
            seen.append(text)

    monkeypatch.setattr(ens, "Progress", Recorder)
    ring = Ring.uniform(12, 2, vmax=3, t_wait=2)
    rows = batch_orbits(ring, [parse_state(ring, "[0]01110[1:1]00101")], progress=True)
    assert rows[0].period == 3 and seen[0] == ("orbits", True) and seen[-1] == "closed"
    assert [x for x in seen if isinstance(x, int) and x] == [1]  # the one row, done once its period is found
    notes = [x for x in seen if isinstance(x, str) and x != "closed"]
    ring_note = "N = 12, booths [0, 6], V_max = 3, t_wait = 2, n = 6"
    assert notes[0] == f"{ring_note}; period: 1 rows running"  # the one row, until its period is found
    assert all(a != b for a, b in itertools.pairwise(notes))  # a note only when it changes


def test_memory_estimate_grows_with_the_batch() -> None:
    assert ensemble_memory(10, 100) < ensemble_memory(20, 100) < ensemble_memory(20, 200)


# --- Theorem 1 on larger rings ------------------------------------------------------------------------

REGIMES = [  # (V_max, t_wait, density): every piece of Theorem 1 below rho = 1, d_booth = 1/10
    (3, 0, Fraction(1, 10)), (3, 0, Fraction(3, 10)), (3, 0, Fraction(7, 10)),
    (3, 2, Fraction(1, 10)), (3, 2, Fraction(3, 10)),
    (4, 2, Fraction(1, 10)), (4, 2, Fraction(7, 50)), (4, 2, Fraction(4, 25)), (4, 2, Fraction(3, 10)),
]


@pytest.mark.parametrize(("vmax", "t_wait", "density"), REGIMES)
def test_theorem_on_rings_of_hundreds(vmax: int, t_wait: int, density: Fraction) -> None:
    res = random_ensemble(Ring.uniform(300, 30, vmax, t_wait), int(density * 300), 4, seed=1)
    assert res.closed == 4 and res.speeds == {res.theorem: 4}, format_ensemble(res)


@pytest.mark.slow
@pytest.mark.parametrize(("vmax", "t_wait", "density"), REGIMES)
def test_theorem_on_rings_of_thousands(vmax: int, t_wait: int, density: Fraction) -> None:
    res = random_ensemble(Ring.uniform(4000, 400, vmax, t_wait), int(density * 4000), 8, seed=2)
    assert res.closed == 8 and res.speeds == {res.theorem: 8}, format_ensemble(res, witnesses=1)


def test_finite_size_scan() -> None:
    scan = finite_size_scan([100, 200], spacing=10, vmax=3, t_wait=2, density=Fraction(3, 10),
                            samples=3, seed=5)
    assert [(r.ring.sites, r.cars, r.ring.booths[:2]) for r in scan] == [(100, 30, (0, 10)),
                                                                         (200, 60, (0, 10))]
    assert all(isinstance(r, EnsembleResult) and r.speeds == {Fraction(10, 9): 3} for r in scan)
    assert scan == finite_size_scan([100, 200], spacing=10, vmax=3, t_wait=2,
                                    density=Fraction(3, 10), samples=3, seed=5)
    with pytest.raises(ModelError, match="not a multiple of the booth spacing 10"):
        finite_size_scan([105], spacing=10, vmax=3, t_wait=2, density=Fraction(3, 10), samples=1)
    with pytest.raises(ModelError, match="gives 10/3 cars"):
        finite_size_scan([10], spacing=10, vmax=3, t_wait=2, density=Fraction(1, 3), samples=1)


# --- the command line ---------------------------------------------------------------------------------

BASE = ["ensemble", "--sites", "100", "--booths", "10", "--vmax", "4", "--t-wait", "2", "--quiet"]


def _json(capsys: pytest.CaptureFixture[str], argv: list[str]) -> dict[str, object]:
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)  # type: ignore[no-any-return]


def test_cli_json_contract(capsys: pytest.CaptureFixture[str]) -> None:
    data = _json(capsys, [*BASE, "--density", "4/25", "--samples", "5", "--seed", "3", "--json"])
    for key in ("samples", "closed", "open", "speeds", "mean_speed", "theorem", "transient", "period"):
        assert key in data
    assert (data["samples"], data["closed"], data["open"]) == (5, 5, 0)
    assert data["speeds"] == {"5/3": 5} and data["mean_speed"] == data["theorem"] == "5/3"
    for key in ("transient", "period"):
        spread = data[key]
        assert isinstance(spread, dict) and set(spread) == {"min", "median", "max", "mean"}
        assert all(isinstance(v, str) for v in spread.values())  # one type: every value exact "p/q"
    again = _json(capsys, [*BASE, "--cars", "16", "--samples", "5", "--seed", "3", "--json"])
    assert again == data


def test_cli_text_and_open_rows(capsys: pytest.CaptureFixture[str]) -> None:
    assert main([*BASE, "--cars", "25", "--samples", "3", "--max-steps", "4", "--witnesses", "1"]) == 0
    out = capsys.readouterr().out
    assert "orbits: 0 closed, 3 open (max steps: 4)" in out
    assert "open rows: 3; the first 1:" in out and "row 0 (open after 4 steps): " in out


def test_cli_states_file(capsys: pytest.CaptureFixture[str], tmp_path: object) -> None:
    path = tmp_path / "states.txt"  # type: ignore[operator]
    path.write_text("1100101[1]00\n0011010[1]01\n")
    argv = ["ensemble", "--sites", "10", "--booth-sites", "7", "--vmax", "2", "--t-wait", "0",
            "--states-file", str(path), "--json"]
    data = _json(capsys, argv)
    assert (data["samples"], data["speeds"], data["theorem"]) == (2, {"1": 2}, "1")


def test_cli_scan(capsys: pytest.CaptureFixture[str]) -> None:
    argv = [*BASE, "--density", "3/10", "--samples", "2", "--scan", "100,200"]
    assert main(argv) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].endswith("rho = 3/10; Theorem 1: 10/9") and len(out) == 4
    data = _json(capsys, [*argv, "--json"])
    assert [r["ring"]["sites"] for r in data["scan"]] == [100, 200]  # type: ignore[attr-defined]


@pytest.mark.parametrize(("extra", "message"), [
    (["--cars", "101"], "--cars must be between 0 and the 100 sites, got 101"),
    (["--density", "1/3"], "density 1/3 does not give a whole number of cars on 100 sites"),
    (["--density", "x"], "density must be a fraction"),
    (["--cars", "5", "--samples", "0"], "samples must be at least 1, got 0"),
    (["--cars", "5", "--max-steps", "0"], "max steps must be at least 1, got 0"),
    (["--cars", "5", "--max-memory", "1K"], "GiB of memory; the limit is"),
    (["--states-file", "/nonexistent/x"], "cannot read /nonexistent/x"),
    (["--cars", "5", "--scan", "105"], "not a multiple of the booth spacing 10"),
])
def test_cli_bad_input(capsys: pytest.CaptureFixture[str], extra: list[str], message: str) -> None:
    assert main([*BASE, *extra]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("recurrence ensemble: error: ") and message in err


def test_cli_scan_needs_uniform_booths(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["ensemble", "--sites", "20", "--booth-sites", "0,3", "--vmax", "2", "--t-wait", "1",
            "--cars", "5", "--scan", "20,40"]
    assert main(argv) == 2
    assert "--scan needs uniform booths" in capsys.readouterr().err


def test_cli_bad_states_file(capsys: pytest.CaptureFixture[str], tmp_path: object) -> None:
    path = tmp_path / "bad.txt"  # type: ignore[operator]
    path.write_text("1100101[1]00\n11001\n")
    argv = ["ensemble", "--sites", "10", "--booth-sites", "7", "--vmax", "2", "--t-wait", "0",
            "--states-file", str(path)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{path}, line 2: " in err


def test_random_states_of_very_large_rings_are_cheap() -> None:
    """The cumulative weights of S(10^6, 5·10^5) would be 10^5 integers of 10^6 bits."""
    ring = Ring.uniform(10**6, 10**5, vmax=3, t_wait=1)
    (s,) = ensemble_states(ring, 5 * 10**5, 1, seed=0)
    assert s.n_cars == 5 * 10**5 and 40_000 < sum(s.cells[b] >= 0 for b in ring.booths) < 80_000


def test_default_step_limit_and_its_refusal(capsys: pytest.CaptureFixture[str]) -> None:
    assert ens.default_ensemble_steps(100, 16) == 10**6
    assert ens.default_ensemble_steps(10**5, 16) == ens.WORK_BUDGET // (16 * 10**5)
    argv = ["ensemble", "--sites", "1000000", "--booths", "100000", "--vmax", "3", "--t-wait", "1",
            "--density", "1/2", "--samples", "1000"]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "1000 rows of 500,000 cars take about" in err
    assert "--max-steps" in err


def test_step_limit_below_the_period_bound_is_refused() -> None:
    ring = Ring.uniform(6, 1, vmax=2, t_wait=500)
    with pytest.raises(StepLimitError, match=r"period at least t_wait \+ 1 = 501, more than the step limit of 100"):
        random_ensemble(ring, 2, 2, max_steps=100)
    with pytest.raises(StepLimitError, match="period at least"):
        batch_orbits(ring, ensemble_states(ring, 2, 2), max_steps=100)
    rows = batch_orbits(ring, ensemble_states(ring, 6, 2), max_steps=10**3)  # a full ring: period 1
    assert all(r.period == 1 for r in rows)
