"""Tests of recurrence.verify and ``recurrence verify --sampled``: sampled cycles equal the reference orbits,
sampled verdicts never contradict the exhaustive ones, witnesses replay, the store, the command line."""

from __future__ import annotations

import json
import sqlite3
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from recurrence.claims import CLAIMS, Claim, _key_step_sites, load_claims
from recurrence.cli import main
from recurrence.ensemble import ensemble_states
from recurrence.errors import ClaimError, MemoryLimitError, ModelError
from recurrence.exploration import SecondImages, Sector, StateSpaceNeeded, explore
from recurrence.model import Ring, State, format_state, parse_state
from recurrence.orbits import analyze_orbit
from recurrence.patterns import LEMMA2_KEY_STEP, match_states, parse_pattern
from recurrence.records import Witness, ring_from_dict
from recurrence.rules import step
from recurrence.verify import SampledGrid, check_ring, check_ring_sampled, verify_sampled
from recurrence.verify.sampling import sampled_sectors

SECTOR_CLAIMS = [n for n, c in CLAIMS.items() if c.level == "sector" and n not in ("theorem1_ensemble", "arrangement")]
"""The built-in claims a sampled run can decide (the other two need the whole state space)."""

SMALL = [Ring.uniform(n, k, v, t) for n, k in ((5, 1), (6, 2), (6, 3), (8, 2), (8, 4), (9, 3), (10, 2), (10, 5))
         for v in (2, 3) for t in (0, 1, 2)]


def _reference_cycles(ring: Ring, states: list[State]) -> set[frozenset[State]]:
    return {frozenset(analyze_orbit(ring, s).cycle) for s in states}


# --- the sampled cycles against the reference path -----------------------------------------------


@given(st.sampled_from([*SMALL, Ring(7, (0, 1), 2, 1), Ring(9, (2,), 3, 2)]), st.data())
def test_sampled_cycles_are_the_reference_cycles(ring: Ring, data: st.DataObject) -> None:
    cars = data.draw(st.integers(0, ring.sites))
    samples, seed = data.draw(st.integers(1, 12)), data.draw(st.integers(0, 2**32))
    x0 = list(ensemble_states(ring, cars, samples, seed=seed))
    sectors = list(sampled_sectors(ring, cars, samples, seed=seed, chunk_bytes=ring.sites * 96 * 3))
    cycles = [c for sec in sectors for c in sec.cycles()]
    assert {frozenset(c) for c in cycles} == _reference_cycles(ring, x0)
    assert len(cycles) == len({frozenset(c) for c in cycles})  # distinct attractors, each once
    for c in cycles:  # in orbit order
        assert all(step(ring, c[i]).state == c[(i + 1) % len(c)] for i in range(len(c)))
    images = sectors[0].second_images
    assert images is not None and images.size == samples
    for i, s in enumerate(x0):
        assert images.start(i) == s and images.state(i) == step(ring, step(ring, s).state).state
    assert all(sec.second_images is not None and sec.second_images.size == 0 for sec in sectors[1:])


def test_chunks_hold_whole_cycles_within_the_budget() -> None:
    ring = Ring.uniform(40, 4, vmax=3, t_wait=1)
    budget = 40 * 96 * 25  # 25 states a chunk
    sectors = list(sampled_sectors(ring, 14, 24, seed=3, chunk_bytes=budget))
    assert len(sectors) > 1
    for sec in sectors:
        assert sec.size <= 25 or sec.periods.size == 1
        assert sec.size == int(sec.periods.sum())


def test_a_cycle_too_large_for_memory_is_refused_before_it_is_made() -> None:
    ring = Ring.uniform(40, 8, vmax=3, t_wait=0)  # dense: every car in one slow wave, cycles of 40 states
    engine = 30 * 4 * 224 + 40 * 4 * 24  # the batch of orbits fits (recurrence.ensemble.ensemble_memory) ...
    periods = [int(p) for sec in sampled_sectors(ring, 30, 4, seed=3) for p in sec.periods]
    assert 40 * 96 * max(periods) > engine  # ... and the longest cycle's arrays do not
    with pytest.raises(MemoryLimitError, match="for its claims' arrays"):
        list(sampled_sectors(ring, 30, 4, seed=3, max_memory=max(engine, 40 * 96 * max(periods) - 1)))


@pytest.mark.parametrize("ring", SMALL[::3], ids=str)
def test_sector_arrays_of_sampled_cycles_equal_the_exhaustive_ones(ring: Ring) -> None:
    """The per-state predicates (speed, blocked, blocker, cluster on a booth, departures, successor) of a
    sampled sector equal the exhaustive sector's on the same states."""
    for cars in range(1, ring.sites):
        full = Sector.from_exploration(explore(ring, cars))
        column = {s: p for p, s in enumerate(full.states())}
        for sec in sampled_sectors(ring, cars, 16, seed=cars):
            at = np.array([column[s] for s in sec.states()])
            for name in ("occupied", "speed", "blocked", "blocker", "cluster_on_booth", "departures", "waiting"):
                assert np.array_equal(getattr(sec, name), getattr(full, name)[:, at]), name
            assert np.array_equal(at[sec.successor], full.successor[at])
            assert sec.mean_speeds == tuple(full.mean_speeds[int(full.cycle_of[at[s]])] for s in sec.cycle_starts)


@pytest.mark.parametrize("name", SECTOR_CLAIMS)
def test_claims_on_sampled_sectors_equal_the_claims_on_the_same_cycles_by_reference(name: str) -> None:
    """A claim on an engine-built sector gives the same witness as on the sector built by the reference
    step from the same cycles and second images (State objects, Sector.from_cycles)."""
    c, seen = CLAIMS[name], 0
    for ring in SMALL[::2]:
        for cars in range(1, ring.sites + 1):
            if not c.applies(ring, cars):
                continue
            x0 = list(ensemble_states(ring, cars, 6, seed=cars))
            for sec in sampled_sectors(ring, cars, 6, seed=cars):
                images = sec.second_images
                assert images is not None
                starts = [images.start(i) for i in range(images.size)]
                reference = Sector.from_cycles(ring, [list(cyc) for cyc in sec.cycles()],
                                               SecondImages.of(ring, starts))
                assert starts in ([], x0)
                assert c.check(sec) == c.check(reference)
                seen += 1
    assert seen > 0


def test_key_step_sites_equal_the_pattern_matcher() -> None:
    pattern = parse_pattern(LEMMA2_KEY_STEP)
    for ring in SMALL:
        for cars in range(ring.sites + 1):
            e = explore(ring, cars)
            occ, wait = e.index.unrank_batch(np.arange(e.index.size, dtype=np.int64))
            hit = _key_step_sites(ring, occ, wait)
            assert np.array_equal(hit.any(axis=0), match_states(ring, pattern, occ, wait))
            for p in np.flatnonzero(hit.any(axis=0))[:3].tolist():
                x = int(np.flatnonzero(hit[:, p])[0])
                assert pattern.matches(ring, e.state(p), x)


def test_claims_needing_the_state_space_say_so() -> None:
    ring = Ring.uniform(10, 1, vmax=2, t_wait=1)
    sec = next(sampled_sectors(ring, 9, 4))
    for name in ("theorem1_ensemble", "arrangement"):
        with pytest.raises(StateSpaceNeeded):
            CLAIMS[name].check(sec)


# --- sampled verdicts against the exhaustive ones ------------------------------------------------


@pytest.mark.parametrize("ring", SMALL, ids=str)
def test_a_sampled_refutation_is_always_an_exhaustive_failure(ring: Ring) -> None:
    grid = SampledGrid(sites=(ring.sites,), spacing=(ring.sites // len(ring.booths),), vmax=(ring.vmax,),
                       t_wait=(ring.t_wait,), samples=8, densities=tuple(Fraction(n, ring.sites)
                                                                          for n in range(1, ring.sites + 1)))
    sampled = {r.claim: {o.cars: o for o in r.outcomes} for r in check_ring_sampled(ring, SECTOR_CLAIMS, grid)}
    exhaustive = {r.claim: {o.cars: o for o in r.outcomes} for r in check_ring(ring, SECTOR_CLAIMS)}
    for name in SECTOR_CLAIMS:
        assert sampled[name].keys() == exhaustive[name].keys()
        for cars, o in sampled[name].items():
            assert o.status in ("ok", "failed") and o.attractors and o.states
            if o.status == "failed":
                assert exhaustive[name][cars].status == "failed", (name, cars)


def test_enough_samples_find_the_known_small_ring_failure_of_lemma2() -> None:
    grid = SampledGrid(sites=(5,), spacing=(5,), vmax=(2,), t_wait=(1,), samples=64,
                       densities=(Fraction(3, 5),))
    v = verify_sampled(grid, ["lemma2", "prop1"])
    assert v["lemma2"].status == "refuted" and v.exit_code == 1
    w = v["lemma2"].witness
    assert w is not None and (w.ring, w.cars) == (Ring(5, (0,), 2, 1), 3)
    assert "blocked" in w.note and "blocker" in w.note
    assert v["prop1"].status == "unchecked"  # n = 3 is not in the first piece
    assert (v["prop1"].reason or "").startswith("no case of the grid meets its hypothesis")


def _replays(name: str, w: Witness) -> bool:
    """Whether the witness, read back from its text, fails its claim by the reference path."""
    assert w.state is not None and w.start is not None
    state = parse_state(w.ring, w.to_dict()["state"])
    start = parse_state(w.ring, w.to_dict()["start"])
    if start == state:
        orbit = analyze_orbit(w.ring, state)
        assert orbit.transient == 0  # on a cycle
        images = SecondImages.of(w.ring, [])
    else:  # a second image of a sampled state: T^2(start) = state
        assert step(w.ring, step(w.ring, start).state).state == state
        orbit = analyze_orbit(w.ring, start)
        images = SecondImages.of(w.ring, [start])
    return CLAIMS[name].check(Sector.from_cycles(w.ring, [list(orbit.cycle)], images)) is not None


def test_witnesses_replay_by_the_reference_path() -> None:
    grid = SampledGrid(sites=(20, 30), spacing=(5, 10), vmax=(2, 3), t_wait=(0, 1, 2), samples=8)
    v = verify_sampled(grid, SECTOR_CLAIMS)
    refuted = [n for n in SECTOR_CLAIMS if v[n].status == "refuted"]
    assert {"lemma2", "lemma2_key_step", "prop4_queue"} <= set(refuted)
    for name in refuted:
        for t in v[name].groups.values():
            if t.witness is not None:
                assert _replays(name, t.witness), name


def test_witnesses_replay_on_rings_of_a_hundred_sites() -> None:
    grid = SampledGrid(sites=(100,), spacing=(5, 10), vmax=(2, 4), t_wait=(1, 2), samples=8)
    v = verify_sampled(grid, SECTOR_CLAIMS, jobs=2)
    assert v["lemma2_key_step"].status == "refuted"
    for name in SECTOR_CLAIMS:
        if v[name].status == "refuted":
            assert v[name].witness is not None and v[name].witness.ring.sites == 100
            assert _replays(name, v[name].witness)


# --- the grid, the store, the verdicts -----------------------------------------------------------


def test_default_car_counts_are_inside_each_piece() -> None:
    from recurrence.theorem import regime, regimes

    grid = SampledGrid(sites=(120,), spacing=(3, 5, 10))
    for ring in grid.rings():
        cars = grid.cars(ring)
        names = [regime(Fraction(n, 120), ring.vmax, ring.t_wait, ring.booth_density).name for n in cars]
        inside: dict[str, list[int]] = {}
        for n in range(1, 121):
            inside.setdefault(regime(Fraction(n, 120), ring.vmax, ring.t_wait, ring.booth_density).name, []).append(n)
        assert set(names) == set(inside) and all(names.count(p) <= 3 for p in inside)
        assert set(inside) <= {r.name for r in regimes(ring.vmax, ring.t_wait, ring.booth_density)}
        for ns in inside.values():
            assert min(ns) in cars and max(ns) in cars and (min(ns) + max(ns)) // 2 in cars


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"sites": (7,), "spacing": (5,)}, "no ring size of [7] is a multiple of a spacing of [5]"),
    ({"samples": 0}, "samples of the sampled grid must be an integer >= 1"),
    ({"sites": (10,), "spacing": (5,), "densities": (Fraction(1, 4),)}, "gives 5/2 cars on 10 sites"),
    ({"sites": (10,), "spacing": (5,), "densities": (Fraction(0),)}, "a density must be in (0, 1]"),
    ({"vmax": (0,)}, "every vmax of the sampled grid must be an integer >= 1"),
])
def test_bad_grids(kwargs: dict[str, object], message: str) -> None:
    with pytest.raises(ModelError) as info:
        SampledGrid(**kwargs)  # type: ignore[arg-type]
    assert message in str(info.value)


TINY = SampledGrid(sites=(20,), spacing=(5, 10), vmax=(2, 3), t_wait=(0, 1), samples=4)


def test_store_resumes_and_keys_by_the_sampling(tmp_path: Path) -> None:
    path = tmp_path / "s.sqlite"
    first = verify_sampled(TINY, store=path).to_dict()
    with sqlite3.connect(path) as db:
        rows = db.execute("SELECT claim, fingerprint, max_states, record FROM claim_results").fetchall()
    assert rows and {r[2] for r in rows} == {0}
    runs = {json.loads(r[3])["run"] for r in rows}
    assert verify_sampled(TINY, store=path).to_dict() == first
    with sqlite3.connect(path) as db:
        assert {json.loads(r[0])["run"] for r in db.execute("SELECT record FROM claim_results")} == runs
    other = SampledGrid(sites=(20,), spacing=(5, 10), vmax=(2, 3), t_wait=(0, 1), samples=4, seed=1)
    more = SampledGrid(sites=(20,), spacing=(5, 10), vmax=(2, 3), t_wait=(0, 1), samples=5)
    assert len({TINY.key(), other.key(), more.key()}) == 3
    verify_sampled(other, store=path)
    with sqlite3.connect(path) as db:
        assert db.execute("SELECT COUNT(*) FROM claim_results").fetchone()[0] == 2 * len(rows)
    assert verify_sampled(TINY, store=path, from_store=True).to_dict() == first


def test_jobs_agree_and_verdicts_are_honest() -> None:
    one, two = verify_sampled(TINY, jobs=1), verify_sampled(TINY, jobs=2)
    assert one.to_dict() == two.to_dict()
    statuses = {v.status for v in one.values()}
    assert statuses <= {"refuted", "no counterexample", "unchecked"} and "held" not in statuses
    for v in one.values():
        if v.status == "no counterexample" and v.claim.level == "sector":
            assert v.attractors > 0 and v.states >= v.attractors
    assert one["theorem1_ensemble"].status == one["arrangement"].status == "unchecked"
    assert "whole state space" in (one["arrangement"].reason or "")


@pytest.mark.slow
def test_dask_agrees_with_processes() -> None:
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        dask = verify_sampled(TINY, ["lemma2", "prop4_flux"], scheduler=cluster.scheduler_address).to_dict()
    assert dask == verify_sampled(TINY, ["lemma2", "prop4_flux"], jobs=2).to_dict()


def test_exit_code_zero_only_without_counterexamples() -> None:
    assert verify_sampled(TINY, ["theorem1", "prop4_flux", "continuity"]).exit_code == 0
    assert verify_sampled(TINY, ["theorem1", "lemma2"]).exit_code == 1
    assert verify_sampled(TINY, ["theorem1", "arrangement"]).exit_code == 1


def test_memory_refusal_is_up_front(tmp_path: Path) -> None:
    path = tmp_path / "m.sqlite"
    with pytest.raises(MemoryLimitError, match="largest case"):
        verify_sampled(TINY, store=path, max_memory=4096)
    assert not path.exists()  # nothing written, the store's file included


def test_a_user_claim_runs_sampled() -> None:
    mine = load_claims(Path(__file__).parent.parent / "examples" / "no_adjacent_cars.py")
    v = verify_sampled(SampledGrid(sites=(20,), spacing=(1, 5), vmax=(1, 2), t_wait=(0,), samples=4), mine)
    assert v["no_adjacent_cars"].status == "refuted"


def test_a_user_claim_that_raises_is_one_error() -> None:
    def boom(sector: Sector) -> Witness | None:
        raise ValueError("no")

    bad = Claim("boom", "q", "p", applies=lambda ring, cars: True, check=boom)
    with pytest.raises(ClaimError, match=r"claim boom .* check raised ValueError: no"):
        verify_sampled(TINY, [bad])


# --- the command line ----------------------------------------------------------------------------


def _run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(["verify", "--quiet", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def _sampled(capsys: pytest.CaptureFixture[str], tmp_path: Path, *extra: str) -> tuple[int, str, str]:
    return _run(capsys, "--sampled", "--sites", "20,30", "--spacing", "5,10", "--vmax", "2-3", "--t-wait", "0-1",
                "--samples", "4", "--store", str(tmp_path / "v.sqlite"), *extra)


def test_verify_sampled_json_contract(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code, out, _ = _sampled(capsys, tmp_path, "--json")
    data = json.loads(out)
    assert code == 1 and data["mode"] == "sampled" and list(data["claims"]) == list(CLAIMS)
    assert data["grid"]["samples"] == 4 and data["grid"]["seed"] == 0
    for entry in data["claims"].values():
        assert {"status", "attractors", "states", "checked", "failed", "witness", "groups"} <= set(entry)
        assert entry["status"] in ("refuted", "no counterexample", "unchecked")
    w = data["claims"]["lemma2"]["witness"]
    assert data["claims"]["lemma2"]["status"] == "refuted"
    assert parse_state(ring_from_dict(w["ring"]), w["state"]).n_cars == w["cars"]
    assert data["claims"]["lemma2"]["largest_failing_sites"] in (20, 30)


def test_verify_sampled_table_report_and_exit_zero(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code, out, _ = _sampled(capsys, tmp_path, "--claims", "theorem1,prop4_flux", "--report", str(tmp_path / "r.md"))
    assert code == 0 and "no counterexample" in out and " held" not in out
    assert (tmp_path / "r.md").read_text().startswith("# recurrence verify --sampled")
    code, out, _ = _sampled(capsys, tmp_path, "--claims", "lemma2")
    row = next(line for line in out.splitlines() if line.startswith("lemma2 "))
    assert code == 1 and " refuted " in row and "replay: recurrence orbit" in out


def test_long_witness_states_go_to_a_file_that_orbit_replays(capsys: pytest.CaptureFixture[str],
                                                              tmp_path: Path) -> None:
    store = tmp_path / "big" / "v.sqlite"
    code, out, _ = _run(capsys, "--sampled", "--sites", "120", "--spacing", "10", "--vmax", "4", "--t-wait", "2",
                        "--samples", "4", "--claims", "lemma2_key_step", "--store", str(store))
    assert code == 1 and "written to" in out
    path = next(line.split("written to ")[1] for line in out.splitlines() if "written to" in line)
    assert Path(path).parent == store.parent / "witnesses"
    replay = next(line.split("replay: ")[1] for line in out.splitlines() if "replay: " in line)
    assert main([*replay.split()[1:], "--json"]) == 0
    orbit = json.loads(capsys.readouterr().out)
    assert orbit["transient"] == 0 or "start" in path
    text = "".join(line for line in Path(path).read_text().splitlines() if not line.startswith("#"))
    ring = Ring.uniform(120, 12, 4, 2)
    assert format_state(ring, parse_state(ring, text)) == text


@pytest.mark.parametrize(("extra", "message"), [
    (["--sampled", "--sites", "7", "--spacing", "5"], "no ring size of [7] is a multiple of a spacing of [5]"),
    (["--sampled", "--max-sites", "5"], "--max-sites does not apply to --sampled; it is for the exhaustive sweep"),
    (["--sites", "10"], "--sites does not apply to the exhaustive sweep; it is for --sampled"),
    (["--sampled", "--sites", "10", "--spacing", "5", "--density", "1/4"], "gives 5/2 cars on 10 sites"),
    (["--sampled", "--sites", "10", "--spacing", "5", "--density", "x"], "density"),
    (["--sampled", "--sites", "20", "--spacing", "5", "--samples", "0"], "samples"),
    (["--sampled", "--sites", "20", "--spacing", "5", "--max-memory", "1K"], "the limit is 0.00 GiB"),
])
def test_bad_sampled_input(capsys: pytest.CaptureFixture[str], tmp_path: Path, extra: list[str],
                           message: str) -> None:
    code, out, err = _run(capsys, "--store", str(tmp_path / "b.sqlite"), *extra)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1 and out == ""


def test_orbit_state_file(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    path = tmp_path / "s.txt"
    path.write_text("# a folded state\n1100101\n[1]00\n")
    assert main(["orbit", "--sites", "10", "--booth-sites", "7", "--vmax", "2", "--t-wait", "0",
                 "--state-file", str(path), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["period"] == analyze_orbit(
        Ring(10, (7,), 2, 0), parse_state(Ring(10, (7,), 2, 0), "1100101[1]00")).period
    for bad, message in ((tmp_path / "missing.txt", "cannot read"), (tmp_path / "empty.txt", "holds no state")):
        if "empty" in bad.name:
            bad.write_text("# nothing\n")
        code = main(["orbit", "--sites", "10", "--booth-sites", "7", "--vmax", "2", "--t-wait", "0",
                     "--state-file", str(bad)])
        err = capsys.readouterr().err
        assert code == 2 and message in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize(("densities", "kind", "message"), [
    ((0.5,), TypeError, "density must be a Fraction or an int (exact), got 0.5"),
    (("1/2",), TypeError, "density must be a Fraction or an int (exact), got '1/2'"),
    ("1/2", TypeError, "densities must be a sequence of Fraction"),
])
def test_sampled_grid_refuses_inexact_densities(densities: object, kind: type[Exception], message: str) -> None:
    with pytest.raises(kind) as info:
        SampledGrid(sites=(20,), spacing=(5,), densities=densities)  # type: ignore[arg-type]
    assert isinstance(info.value, ModelError) and message in str(info.value)


@pytest.mark.parametrize(("kwargs", "kind", "message"), [
    ({"grid": "grid"}, TypeError, "grid must be a SampledGrid"),
    ({"jobs": 10**6}, ValueError, "jobs must be at most"),
    ({"jobs": "2"}, TypeError, "jobs must be an integer"),
    ({"max_memory": -1}, ValueError, "max_memory must be at least 1"),
    ({"store": 5}, TypeError, "store must be a ResultStore, a file name or None"),
])
def test_verify_sampled_refuses_bad_arguments_naming_them(
    kwargs: dict[str, object], kind: type[Exception], message: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    import recurrence.verify.executors as sweep

    monkeypatch.setattr(sweep, "ring_pool", lambda *a, **k: pytest.fail("a worker pool was started"))
    args = {"grid": TINY, "store": ":memory:", **kwargs}
    with pytest.raises(kind, match=message) as info:
        verify_sampled(args.pop("grid"), ["prop3"], **args)  # type: ignore[arg-type]
    assert isinstance(info.value, ModelError)


# --- orbits that do not close ------------------------------------------------------------------------


SHORT = SampledGrid(sites=(100,), spacing=(5,), vmax=(2,), t_wait=(1,), samples=4, max_steps=100)
"""A step budget too short for some orbits: some cases lose every sample, one loses some."""


def _brent_bounds(grid: SampledGrid, ring: Ring, cars: int) -> tuple[int, int]:
    """How many of a case's samples certainly, and at most possibly, do not close within the budget:
    from the reference orbits, ``mu + lambda`` steps are needed at least and ``2 max(mu, lambda) + lambda``
    at most (Brent's method)."""
    assert grid.max_steps is not None
    states = ensemble_states(ring, cars, grid.samples, seed=grid.case_seed(ring, cars), weighting="state")
    orbits = [analyze_orbit(ring, s) for s in states]
    surely = sum(o.transient + o.period > grid.max_steps for o in orbits)
    maybe = sum(2 * max(o.transient, o.period) + o.period > grid.max_steps for o in orbits)
    return surely, maybe


def test_orbits_that_do_not_close_are_counted_and_named() -> None:
    v = verify_sampled(SHORT, ["theorem1"])["theorem1"]
    ring = SHORT.rings()[0]
    cases = SHORT.cars(ring)
    assert v.status == "incomplete" and v.total.checked + v.total.skipped == len(cases)
    assert v.total.skipped > 0 and v.total.unclosed > 0
    counted = {n: k for r, n, k in v.unclosed}
    for n in cases:
        surely, maybe = _brent_bounds(SHORT, ring, n)
        assert surely <= counted.get(n, 0) <= maybe
        if counted.get(n):
            assert f"n = {n} ({counted[n]} of {SHORT.samples})" in (v.reason or "")
    assert any(0 < k < SHORT.samples for k in counted.values())  # a case that lost some samples only
    assert sum(counted.values()) == v.total.unclosed
    assert verify_sampled(SHORT, ["theorem1"]).exit_code == 3
    assert verify_sampled(SHORT, ["theorem1", "lemma2"]).exit_code == 1


def test_a_budget_every_orbit_meets_is_complete() -> None:
    v = verify_sampled(SampledGrid(sites=(100,), spacing=(5,), vmax=(2,), t_wait=(1,), samples=4), ["theorem1"])
    assert v["theorem1"].status == "no counterexample" and v["theorem1"].total.unclosed == 0 and v.exit_code == 0


def test_unclosed_orbits_in_text_json_and_store(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    argv = ["--sampled", "--sites", "100", "--spacing", "5", "--vmax", "2", "--t-wait", "1", "--samples", "4",
            "--max-steps", "100", "--claims", "theorem1", "--store", str(tmp_path / "u.sqlite")]
    code, out, _ = _run(capsys, *argv, "--report", str(tmp_path / "r.md"))
    row = next(line for line in out.splitlines() if line.startswith("theorem1 "))
    assert code == 3 and " incomplete" in row and "theorem1 incomplete: no counterexample on" in out
    assert "sampled orbits did not close within 100 steps" in out
    assert "**incomplete**" in (tmp_path / "r.md").read_text()
    code, out, _ = _run(capsys, *argv, "--json", "--from-store")
    entry = json.loads(out)["claims"]["theorem1"]
    assert code == 3 and entry["status"] == "incomplete" and entry["unclosed"] > 0
    assert sum(c["unclosed"] for c in entry["unclosed_cases"]) == entry["unclosed"]
    assert all(c["ring"]["sites"] == 100 and c["cars"] in SHORT.cars(SHORT.rings()[0]) for c in entry["unclosed_cases"])
