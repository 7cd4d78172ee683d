"""Tests of recurrence.points: exact ring points against the analyses they come from, without matplotlib."""

from __future__ import annotations

import json
import subprocess
import sys
from collections import Counter
from fractions import Fraction

import pytest

from recurrence import points as pts
from recurrence.cli import main
from recurrence.errors import MemoryLimitError, ModelError
from recurrence.exploration import analyze_state_space
from recurrence.model import Ring, parse_state
from recurrence.orbits import analyze_orbit
from recurrence.points import RingPoint
from recurrence.sampler import random_states
from recurrence.theorem import mean_speed

F = Fraction
D = F(1, 10)


def test_points_need_no_plotting_library() -> None:
    code = "import sys, recurrence.points, recurrence.plots.layout; sys.exit('matplotlib' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0


def test_ring_point_compares_exactly_with_theorem() -> None:
    ring = Ring.uniform(10, 1, vmax=3, t_wait=0)
    exact = mean_speed(F(4, 10), 3, 0, D)
    assert RingPoint(ring, 4, exact, "attractor").agrees is True
    off_by_tiny = exact + F(1, 10**12)
    assert RingPoint(ring, 4, off_by_tiny, "attractor").agrees is False
    assert RingPoint(Ring(15, (0, 4), 3, 0), 4, F(1), "orbit").theorem is None  # d = 2/15
    nonuniform = RingPoint(Ring(20, (0, 3), 3, 0), 4, F(1), "orbit")
    assert nonuniform.theorem == mean_speed(F(1, 5), 3, 0, D)  # the uniform formula at d = 1/10


def test_state_space_points_cover_every_attractor_and_the_ensemble() -> None:
    ring = Ring.uniform(12, 2, vmax=3, t_wait=2)
    space = analyze_state_space(ring, 6)
    points = pts.state_space_points(space)
    attractors = [p for p in points if p.kind == "attractor"]
    assert {p.mean_speed for p in attractors} == {a.mean_speed for a in space.attractors}
    assert sum(p.weight for p in attractors) == space.size
    (ensemble,) = [p for p in points if p.kind == "ensemble"]
    assert ensemble.mean_speed == space.ensemble_mean_speed == F(2, 3)


def test_orbit_points_weigh_repeated_attractors() -> None:
    ring = Ring.uniform(12, 2, vmax=3, t_wait=2)
    orbit = analyze_orbit(ring, parse_state(ring, "[0]01110[1:1]00101"))
    (point,) = pts.orbit_points([orbit, orbit, orbit])
    assert (point.cars, point.mean_speed, point.kind, point.weight) == (6, F(2, 3), "orbit", 3)


def test_ring_points_exhaustive_or_sampled_by_size() -> None:
    ring = Ring.uniform(10, 1, vmax=4, t_wait=2)
    exhaustive = pts.ring_points(ring, [3])
    assert {p.kind for p in exhaustive} == {"attractor", "ensemble"}
    sampled = pts.ring_points(ring, [3], max_states=10, samples=2)
    assert {p.kind for p in sampled} == {"orbit"}
    assert all(p.agrees for p in exhaustive + sampled)


def test_uniform_ring_needs_a_multiple_of_the_spacing() -> None:
    assert pts.uniform_ring(30, D, 3, 2).booths == (0, 10, 20)
    with pytest.raises(ModelError, match="multiple of 10"):
        pts.uniform_ring(25, D, 3, 2)


def test_ensemble_points_skip_nothing_closed() -> None:
    from recurrence.ensemble import states_ensemble

    ring = Ring.uniform(12, 2, vmax=3, t_wait=2)
    states = [parse_state(ring, "[0]01110[1:1]00101"), parse_state(ring, "[1]11111[0]00000")]
    (point,) = pts.ensemble_points([states_ensemble(ring, states)])
    assert (point.mean_speed, point.weight, point.kind) == (F(2, 3), 2, "orbit")


@pytest.mark.parametrize(
    ("args", "message"),
    [((4, F(1), "curve"), "unknown point kind 'curve'"),
     ((0, F(1), "orbit"), "a point needs 1 to 10 cars, got 0"),
     ((4, 1.25, "orbit"), "mean_speed must be an exact Fraction, got 1.25")],
)
def test_ring_point_rejects_what_cannot_be_drawn_exactly(args: tuple[object, ...], message: str) -> None:
    with pytest.raises(ModelError, match=message):
        RingPoint(Ring.uniform(10, 1, vmax=3, t_wait=0), *args)  # type: ignore[arg-type]


def test_plan_ring_points_splits_by_the_exact_size() -> None:
    from recurrence.indexing import state_space_size

    ring = Ring.uniform(20, 2, vmax=3, t_wait=1)
    exhaustive, sampled = pts.plan_ring_points(ring, max_states=50_000)
    assert exhaustive == [n for n in range(1, 21) if state_space_size(ring, n) <= 50_000]
    assert sampled == [n for n in range(1, 21) if n not in exhaustive] and sampled
    with pytest.raises(MemoryLimitError, match="largest sector"):
        pts.plan_ring_points(ring, max_states=10**6, max_memory=2**20)


def test_sampled_points_equal_single_state_orbits() -> None:
    """The batched ensemble path gives the speeds that analyze_orbit gives state by state, on the sampler's states."""
    ring = Ring.uniform(20, 2, vmax=4, t_wait=2)
    points = pts.sampled_points(ring, [1, 3, 7], samples=3, seed=11)
    expected: Counter[tuple[int, Fraction]] = Counter()
    for n in (1, 3, 7):
        for state in random_states(ring, n, 3, seed=11):
            orbit = analyze_orbit(ring, state)
            assert orbit.mean_speed is not None
            expected[(n, orbit.mean_speed)] += 1
    assert Counter({(p.cars, p.mean_speed): p.weight for p in points}) == expected


def test_sampled_points_are_those_of_recurrence_ensemble(capsys: pytest.CaptureFixture[str]) -> None:
    """Fig. 1's sampled points of car count n are the attractors of `recurrence ensemble --cars n --seed s`."""
    ring = Ring.uniform(50, 5, vmax=4, t_wait=2)
    for n in (6, 9, 30):
        points = pts.sampled_points(ring, [n], samples=5, seed=7)
        argv = ["ensemble", "--sites", "50", "--booths", "5", "--vmax", "4", "--t-wait", "2", "--cars", str(n),
                "--samples", "5", "--seed", "7", "--quiet", "--json"]
        assert main(argv) == 0
        speeds = json.loads(capsys.readouterr().out)["speeds"]
        assert {str(p.mean_speed): p.weight for p in points} == speeds


def test_diagram_points_are_the_ring_points_of_each_size() -> None:
    points = pts.diagram_points(3, 2, D, sites=[10], sample_sites=[20], samples=2, seed=3)
    exhaustive = pts.ring_points(Ring.uniform(10, 1, vmax=3, t_wait=2), samples=2, seed=3)
    sampled = pts.sampled_points(Ring.uniform(20, 2, vmax=3, t_wait=2), range(1, 21), 2, 3)
    assert points == exhaustive + sampled
    assert sorted({t.ring.sites for t in pts.diagram_tasks(3, 2, D)}) == [10, 20]  # L and 2L by default
    with pytest.raises(ModelError, match="multiple of 10"):
        pts.diagram_points(3, 2, D, sites=[15])


def test_diagram_progress_counts_the_states_analysed(monkeypatch: pytest.MonkeyPatch) -> None:
    from recurrence._progress import Progress
    from recurrence.indexing import state_space_size

    bars: list[Progress] = []

    class Recorded(Progress):
        def __init__(self, total: int | None, what: str, enabled: bool | None = None) -> None:
            super().__init__(total, what, enabled)
            self.total, self.enabled = total, enabled
            bars.append(self)

    monkeypatch.setattr(pts, "Progress", Recorded)

    ring = Ring.uniform(10, 1, vmax=3, t_wait=2)
    tasks = pts.diagram_tasks(3, 2, D, sites=[10], sample_sites=[20], samples=2)
    assert [t.weight for t in tasks[:10]] == [state_space_size(ring, n) for n in range(1, 11)]
    assert all(t.weight == 2 and not t.exhaustive for t in tasks[10:]) and len(tasks) == 30
    pts.diagram_points(3, 2, D, sites=[10], sample_sites=[20], samples=2, progress=False)
    ((bar,),) = [bars]
    assert bar.total == bar.done == sum(t.weight for t in tasks) and bar.enabled is False
