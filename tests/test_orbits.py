"""Tests of recurrence.orbits: cycle detection and exact cycle averages."""

from __future__ import annotations

import random
from collections.abc import Callable
from fractions import Fraction

import pytest
from hypothesis import given
from hypothesis import strategies as st

from recurrence.errors import MemoryLimitError, ModelError, StepLimitError
from recurrence.model import Ring, State, parse_state
from recurrence.orbits import (
    analyze_orbit,
    brent,
    default_orbit_steps,
    floyd,
    period_lower_bound,
    reference_setup_cost,
    spacetime_diagram,
)
from recurrence.rules import step
from tests.strategies import ring_states


def _walk(x0: object, f: Callable[[object], object]) -> tuple[int, int]:
    """The plain method: remember when each state was first seen."""
    seen: dict[object, int] = {}
    x, t = x0, 0
    while x not in seen:
        seen[x] = t
        x, t = f(x), t + 1
    return seen[x], t - seen[x]


@given(st.lists(st.integers(0, 39), min_size=1, max_size=40), st.data())
def test_floyd_brent_walk_agree_on_random_maps(table: list[int], data: st.DataObject) -> None:
    m = len(table)
    f = lambda x: table[x] % m  # noqa: E731 - a tiny random function on 0..m-1
    x0 = data.draw(st.integers(0, m - 1))
    assert floyd(x0, f) == brent(x0, f) == _walk(x0, f)


@given(ring_states(max_sites=12))
def test_floyd_brent_walk_agree_on_ring_orbits(rs: tuple[Ring, State]) -> None:
    ring, state = rs
    f = lambda s: step(ring, s).state  # noqa: E731
    mu, lam = brent(state, f)
    assert floyd(state, f) == (mu, lam) == _walk(state, f)
    orbit = analyze_orbit(ring, state, "floyd")
    assert (orbit.transient, orbit.period) == (mu, lam)
    first = orbit.cycle[0]
    x = first
    for k in range(lam):
        assert x == orbit.cycle[k]
        x = f(x)
    assert x == first  # λ steps return to the cycle state


def test_two_booth_example_cycle() -> None:
    ring = Ring.uniform(12, 2, vmax=3, t_wait=2)
    orbit = analyze_orbit(ring, parse_state(ring, "[0]01110[1:1]00101"))
    assert (orbit.transient, orbit.period) == (2, 3)
    assert orbit.cycle_moves == (1, 5, 6)
    assert orbit.mean_speed == Fraction(2, 3)
    assert orbit.flux == Fraction(1, 3)
    assert orbit.booth_throughput == {0: Fraction(1, 3), 6: Fraction(1, 3)}


def test_paper_example_cycle() -> None:
    ring = Ring(10, (7,), vmax=2, t_wait=0)
    orbit = analyze_orbit(ring, parse_state(ring, "1100101[1]00"))
    assert (orbit.transient, orbit.period, orbit.mean_speed) == (6, 2, Fraction(1))
    assert orbit.booth_throughput == {7: Fraction(1, 2)}


@given(ring_states(max_sites=12))
def test_cycle_averages_are_consistent(rs: tuple[Ring, State]) -> None:
    ring, state = rs
    orbit = analyze_orbit(ring, state)
    assert orbit.flux == orbit.density * (orbit.mean_speed or 0)
    if orbit.cars:
        assert orbit.mean_speed is not None and 0 <= orbit.mean_speed <= ring.vmax
    # a car leaving a booth needs t_wait + 1 steps there: at most one car per t_wait + 1 steps
    assert all(v <= Fraction(1, ring.t_wait + 1) for v in orbit.booth_throughput.values())


def test_diagram_lines_parse_back() -> None:
    ring = Ring.uniform(12, 2, vmax=3, t_wait=2)
    orbit = analyze_orbit(ring, parse_state(ring, "[0]01110[1:1]00101"))
    lines = spacetime_diagram(orbit, extra_periods=1).splitlines()
    assert len(lines) == 1 + orbit.transient + 2 * orbit.period
    start, end = lines[0].index("state"), lines[0].index("moves") - 2
    rows = [parse_state(ring, line[start:end]) for line in lines[1:]]
    assert rows == orbit.states() + list(orbit.cycle)
    assert lines[1 + orbit.transient].endswith("<- cycle")


def test_unknown_method() -> None:
    ring = Ring.uniform(4, 1, 1, 0)
    with pytest.raises(ModelError, match="unknown cycle-detection method"):
        analyze_orbit(ring, parse_state(ring, "[1]000"), "tortoise")  # type: ignore[arg-type]


def test_random_orbits_are_reproducible() -> None:
    rng = random.Random(7)
    ring = Ring.uniform(15, 3, 2, 1)
    cars = sorted(rng.sample(range(15), 6))
    state = State.from_cars(15, cars)
    assert analyze_orbit(ring, state) == analyze_orbit(ring, state)


@given(st.lists(st.integers(0, 40), min_size=1, max_size=40), st.data())
def test_step_limit_bounds_are_proven(table: list[int], data: st.DataObject) -> None:
    """When the limit stops Brent or Floyd, the bound it reports is at most the true μ + λ."""
    n = len(table)
    f = lambda x: table[x] % n  # noqa: E731
    x0 = data.draw(st.integers(0, n - 1))
    mu, lam = _walk(x0, f)
    limit = data.draw(st.integers(1, 3 * (mu + lam) + 6))
    for method in (brent, floyd):
        try:
            assert method(x0, f, max_steps=limit) == (mu, lam)
        except StepLimitError as exc:
            rounds = 3 if method is floyd else 1  # Floyd steps in rounds of three applications of f
            assert exc.steps <= max(limit, rounds) and 1 <= exc.at_least <= mu + lam


def test_orbit_refused_up_front_when_the_period_bound_exceeds_the_limit() -> None:
    ring = Ring.uniform(3, 1, vmax=2, t_wait=10**9)
    with pytest.raises(StepLimitError, match=r"period at least t_wait \+ 1 = 1,000,000,001") as info:
        analyze_orbit(ring, parse_state(ring, "[1]00"), max_steps=10**7)
    assert info.value.steps == 0
    ring = Ring.uniform(3, 1, vmax=2, t_wait=300)
    assert period_lower_bound(ring, 1) == 301 <= analyze_orbit(ring, parse_state(ring, "[1]00")).period
    assert analyze_orbit(ring, parse_state(ring, "[1]11"), max_steps=10).period == 1  # full: no bound


@given(ring_states(max_sites=8))
def test_period_lower_bound_holds(rs: tuple[Ring, State]) -> None:
    ring, state = rs
    assert analyze_orbit(ring, state).period >= period_lower_bound(ring, state.n_cars)


def test_orbit_stops_at_the_step_limit_with_what_it_found() -> None:
    ring = Ring(400, (399,), vmax=2, t_wait=1)
    state = parse_state(ring, "1" * 200 + "0" * 199 + "[0]")
    with pytest.raises(StepLimitError, match=r"^no cycle found within the step limit of 50 steps of T; "
                                             r"the transient plus the period is at least 18 ") as info:
        analyze_orbit(ring, state, max_steps=50)
    full = analyze_orbit(ring, state)
    assert info.value.steps == 50 and info.value.at_least <= full.transient + full.period


def test_orbit_memory_limit_reports_mu_and_lambda() -> None:
    ring = Ring.uniform(12, 2, vmax=3, t_wait=2)
    with pytest.raises(MemoryLimitError, match=r"transient mu = 2, period lambda = 3\), but its 3 cycle"):
        analyze_orbit(ring, parse_state(ring, "[0]01110[1:1]00101"), max_memory=100)


def test_orbit_cli_step_limit(capsys: pytest.CaptureFixture[str]) -> None:
    from recurrence.cli import main

    argv = ["orbit", "--sites", "3", "--booths", "1", "--vmax", "2", "--t-wait", "1000000000",
            "--state", "[1]00"]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "step limit of 10,000,000 steps" in err
    assert main([*argv[:-4], "--t-wait", "255", "--state", "[1]00", "--json", "--max-steps", "1000"]) == 0
    assert '"period": 257' in capsys.readouterr().out
    assert default_orbit_steps(Ring(10**5, (), 1, 0)) == 1000


@given(ring_states(max_sites=12))
def test_reference_setup_cost_counts_the_booth_distance_table(rs: tuple[Ring, State]) -> None:
    ring, _ = rs
    expected = sum(ring.booth_distance(x) or ring.sites for x in range(ring.sites))
    assert reference_setup_cost(ring) == expected


def test_orbit_of_a_ring_too_large_for_the_reference_is_refused_up_front() -> None:
    ring = Ring.uniform(100_000, 1, vmax=3, t_wait=2)
    state = State.from_cars(100_000, range(0, 100_000, 2))
    with pytest.raises(StepLimitError, match=r"5,000,050,000 Python iterations\); evolve large rings with"):
        analyze_orbit(ring, state, max_steps=1000)


def test_orbit_cli_prints_a_long_cycle_cut_short_and_says_how_to_see_it_all(
    capsys: pytest.CaptureFixture[str]
) -> None:
    from recurrence.cli import main
    from recurrence.cli.orbit import MAX_CYCLE_TEXT

    argv = ["orbit", "--sites", "3", "--booths", "1", "--vmax", "1", "--t-wait", "4096", "--state", "[1]00",
            "--max-steps", "20000", "--quiet"]
    assert main(argv) == 0
    line = next(x for x in capsys.readouterr().out.splitlines() if x.startswith("cycle: "))
    assert len(line) <= MAX_CYCLE_TEXT + 200
    shown = line.split(" -> ... (")[0].removeprefix("cycle: ").split(" -> ")
    assert line.endswith(f"({4099 - len(shown):,} of the 4,099 cycle states not shown; --json prints every one)")
    assert main([*argv, "--json"]) == 0
    import json

    cycle = json.loads(capsys.readouterr().out)["cycle"]
    assert len(cycle) == 4099 and cycle[:len(shown)] == shown


def test_orbit_cli_prints_a_short_cycle_whole(capsys: pytest.CaptureFixture[str]) -> None:
    from recurrence.cli import main

    assert main(["orbit", "--sites", "12", "--booths", "2", "--vmax", "3", "--t-wait", "2",
                 "--state", "[0]01110[1:1]00101"]) == 0
    line = next(x for x in capsys.readouterr().out.splitlines() if x.startswith("cycle: "))
    assert line.count(" -> ") == 2 and "not shown" not in line


@pytest.mark.parametrize("method", [floyd, brent])
@pytest.mark.parametrize(("max_steps", "kind", "message"), [
    (-1, ValueError, "max_steps must be at least 1, got -1"),
    (0, ValueError, "max_steps must be at least 1, got 0"),
    (2.5, TypeError, "max_steps must be an integer, got 2.5"),
    ("9", TypeError, "max_steps must be an integer"),
])
def test_cycle_detection_refuses_a_bad_step_limit(
    method: Callable[..., tuple[int, int]], max_steps: object, kind: type[Exception], message: str
) -> None:
    with pytest.raises(kind, match=message) as info:
        method(0, lambda x: (x + 1) % 5, max_steps=max_steps)
    assert isinstance(info.value, ModelError)
