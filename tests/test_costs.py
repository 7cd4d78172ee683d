"""Up-front time estimates: their arithmetic, the limit, the refusal and the printed estimate (no timing)."""

from __future__ import annotations

import io
import itertools
from fractions import Fraction
from pathlib import Path

import pytest

from recurrence import costs
from recurrence.cli import main
from recurrence.errors import ModelError, TimeLimitError
from recurrence.model import EMPTY, Ring, State
from recurrence.symmetry import Rotations
from recurrence.tables import scan
from recurrence.verify import Grid, verify


def _brute_states(ring: Ring, cars: int) -> list[State]:
    """Every state of ``S(N, n)``, listed cell by cell (independent of the indexing module)."""
    out = []
    for sites in itertools.combinations(range(ring.sites), cars):
        choices = [range(ring.wait_at(x) + 1) if x in ring.booth_set else (0,) for x in sites]
        for waits in itertools.product(*choices):
            cells = [EMPTY] * ring.sites
            for x, w in zip(sites, waits, strict=True):
                cells[x] = w
            out.append(State(tuple(cells)))
    return out


def _brute_classes(ring: Ring, cars: int) -> int:
    """The rotation classes of ``S(N, n)`` under the rotations mapping the ring to itself, by listing them."""
    shifts = [k for k in range(1, ring.sites + 1) if Ring(ring.sites, [(b + k) % ring.sites for b in ring.booths],
                                                           ring.vmax, ring.t_wait) == ring]
    seen = set()
    for s in _brute_states(ring, cars):
        seen.add(min(s.cells[-k:] + s.cells[:-k] for k in shifts))
    return len(seen)


SMALL_RINGS = [Ring.uniform(6, 2, 2, 1), Ring.uniform(8, 4, 3, 2), Ring(7, (0, 3), 2, (1, 2)), Ring(6, (), 2, 0)]


@pytest.mark.parametrize("ring", SMALL_RINGS, ids=str)
def test_the_exploration_estimate_is_the_work_over_the_stated_speed(ring: Ring) -> None:
    cases = [(ring, n) for n in range(1, ring.sites + 1)]
    whole = sum(len(_brute_states(ring, n)) for _, n in cases)
    assert costs.explore_estimate(cases, symmetry=False).seconds == Fraction(whole, costs.STATES_PER_SECOND)
    if Rotations.of(ring) is None:
        assert costs.explore_estimate(cases).seconds == Fraction(whole, costs.STATES_PER_SECOND)
    else:
        classes = sum(_brute_classes(ring, n) for _, n in cases)
        assert costs.explore_estimate(cases).seconds == Fraction(classes, costs.CLASSES_PER_SECOND)


def test_the_verify_estimate_shares_the_rings_among_the_processes_but_not_below_the_largest() -> None:
    a, b = Ring.uniform(6, 2, 2, 1), Ring.uniform(8, 1, 2, 1)
    cases = [(a, n) for n in range(1, 7)] + [(b, n) for n in range(1, 9)]

    def alone(ring: Ring) -> Fraction:
        units = sum(_brute_classes(ring, n) if Rotations.of(ring) else len(_brute_states(ring, n))
                    for n in range(1, ring.sites + 1))
        return ring.sites * costs.SECONDS_PER_CASE + Fraction(units, costs.VERIFY_UNITS_PER_SECOND)

    assert costs.verify_estimate(cases, jobs=1).seconds == alone(a) + alone(b)
    assert costs.verify_estimate(cases, jobs=2).seconds == max((alone(a) + alone(b)) / 2, alone(a), alone(b))
    assert costs.verify_estimate(cases, jobs=8).seconds == costs.verify_estimate(cases, jobs=2).seconds


def test_the_ensemble_and_orbit_estimates_are_upper_bounds_from_the_step_limit() -> None:
    e = costs.ensemble_estimate(rows=4, cars=500_000, steps=2_000)
    assert e.upper and e.seconds == Fraction(4 * 500_000 * 2_000, costs.CAR_STEPS_PER_SECOND)
    ring = Ring(12, (0, 5), 3, 1)
    setup = sum(range(1, 6)) + sum(range(1, 8))  # every site's distance to the next booth: gaps 5 and 7
    assert costs.orbit_estimate(ring, 1000).seconds == Fraction(1000 * 12 + setup, costs.SITE_STEPS_PER_SECOND)


def test_the_limit_refuses_above_and_admits_at_it() -> None:
    e = costs.Estimate(Fraction(costs.DEFAULT_MAX_TIME), "a run", "1 a second")
    assert costs.check_time(e) is e
    later = costs.Estimate(Fraction(costs.DEFAULT_MAX_TIME + 1, 1), "a run", "1 a second")
    with pytest.raises(TimeLimitError, match=r"a run: about 30 min 1 s at 1 a second; the limit is 30 min "
                                                  r"\(raise it with --max-time\)"):
        costs.check_time(later)
    assert costs.check_time(later, max_time=costs.DEFAULT_MAX_TIME + 1) is later


@pytest.mark.parametrize(("value", "kind", "message"), [
    (0, ValueError, "max_time must be at least 1"),
    (-5, ValueError, "max_time must be at least 1"),
    (10**10, ValueError, "max_time must be at most 1000000000"),
    ("1h", TypeError, "max_time must be an integer"),
    (1.5, TypeError, "max_time must be an integer"),
])
def test_a_bad_time_limit_names_the_argument(value: object, kind: type[Exception], message: str) -> None:
    with pytest.raises(kind, match=message) as info:
        costs.time_limit(value)  # type: ignore[arg-type]
    assert isinstance(info.value, ModelError)


def test_a_long_estimate_is_printed_before_the_work_and_a_short_one_not(monkeypatch: pytest.MonkeyPatch) -> None:
    err = io.StringIO()
    monkeypatch.setattr("sys.stderr", err)
    costs.announce(costs.Estimate(Fraction(costs.ANNOUNCE_SECONDS - 1), "short", "1 a second"), True)
    costs.announce(costs.Estimate(Fraction(400), "long", "1 a second"), False)
    assert err.getvalue() == ""
    costs.announce(costs.Estimate(Fraction(400), "long", "1 a second"), True)
    assert err.getvalue() == "estimate: long: about 6 min 40 s at 1 a second\n"


@pytest.mark.parametrize(("seconds", "text"), [
    (Fraction(1, 10**6), "1 s"), (Fraction(59), "59 s"), (Fraction(60), "1 min"), (Fraction(3599), "59 min 59 s"),
    (Fraction(3600), "1 h"), (Fraction(7260), "2 h 1 min"), (Fraction(2 * 86400), "2 days"),
])
def test_durations_are_rounded_up_to_the_second(seconds: Fraction, text: str) -> None:
    assert costs.format_seconds(seconds) == text


def test_verify_of_16_sites_is_refused_up_front_with_its_estimate(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["verify", "--max-sites", "16", "--jobs", "1", "--max-memory", "1024T", "--quiet",
            "--store", str(tmp_path / "s.sqlite")]
    assert main(argv) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1
    assert "cases (" in err and "; the limit is 30 min (raise it with --max-time)" in err


def test_the_api_verify_refuses_above_max_time_before_computing() -> None:
    with pytest.raises(TimeLimitError, match="the limit is 1 s"):
        verify(Grid(min_sites=12, max_sites=12, vmax=(3,), t_wait=(1,)), ["prop1"], max_time=1)


def test_the_default_grid_is_within_the_default_limit() -> None:
    grid = Grid()
    cases = [(r, n) for r in grid.rings() for n in range(1, r.sites + 1)]
    assert costs.verify_estimate(cases, jobs=1).seconds <= costs.DEFAULT_MAX_TIME


def test_the_api_scan_refuses_above_max_time() -> None:
    with pytest.raises(TimeLimitError, match=r"S\(24, 12\) of 6,054,958 states"):
        scan(Ring(24, (0, 7), 3, 1), [12], max_time=1)
