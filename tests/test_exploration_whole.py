"""Tests of recurrence.exploration.whole: the attractor table against single-state orbits, networkx export."""

from __future__ import annotations

import json
from collections import Counter
from fractions import Fraction

import networkx as nx
import pytest

from recurrence.cli import main
from recurrence.exploration import analyze_state_space, explore, state_graph
from recurrence.indexing import StateIndex
from recurrence.model import Ring, format_state, parse_state
from recurrence.orbits import analyze_orbit
from tests.small_rings import ring_id, small_rings


def _naive_table(ring: Ring, cars: int) -> tuple[Counter[tuple[int, Fraction | None, int]], Fraction | None]:
    """Attractors (period, ⟨V⟩, basin size) and the ensemble ⟨V⟩ from one orbit per state."""
    index = StateIndex(ring, cars)
    basins: dict[frozenset[object], list[object]] = {}
    speeds = []
    for i in range(index.size):
        orbit = analyze_orbit(ring, index.unrank(i))
        basins.setdefault(frozenset(orbit.cycle), []).append(orbit)
        speeds.append(orbit.mean_speed)
    table = Counter((len(c), members[0].mean_speed, len(members))  # type: ignore[attr-defined]
                    for c, members in basins.items())
    ensemble = sum(speeds, Fraction(0)) / index.size if cars else None  # type: ignore[arg-type]
    return table, ensemble


@pytest.mark.parametrize("ring", list(small_rings(6))[1::4], ids=ring_id)
def test_attractor_table_equals_single_state_orbits(ring: Ring) -> None:
    for cars in range(ring.sites + 1):
        ss = analyze_state_space(ring, cars)
        table, ensemble = _naive_table(ring, cars)
        assert Counter((a.period, a.mean_speed, a.basin_size) for a in ss.attractors) == table
        assert ss.ensemble_mean_speed == ensemble
        assert ss.recurrent == sum(a.period for a in ss.attractors) == ss.image_sizes[-1]
        assert ss.garden_of_eden == ss.in_degree_histogram.get(0, 0)
        for a in ss.attractors:  # the representative lies on a cycle of that period
            orbit = analyze_orbit(ring, a.state)
            assert (orbit.transient, orbit.period, orbit.mean_speed) == (0, a.period, a.mean_speed)


def test_cycles_are_in_orbit_order() -> None:
    ring = Ring.uniform(12, 2, vmax=3, t_wait=2)
    e = explore(ring, 6, symmetry=False)
    for i in range(e.graph.cycle_count):
        cyc = e.graph.cycle(i).tolist()
        assert [int(e.successor[s]) for s in cyc] == cyc[1:] + cyc[:1]


def test_worked_example_space() -> None:
    ring = Ring.uniform(12, 2, vmax=3, t_wait=2)
    ss = analyze_state_space(ring, 6)
    cycle = analyze_orbit(ring, parse_state(ring, "[0]01110[1:1]00101")).cycle
    reps = {format_state(ring, a.state) for a in ss.attractors}
    assert any(format_state(ring, s) in reps for s in cycle)
    assert {a.mean_speed for a in ss.attractors} == {Fraction(2, 3)}


@pytest.mark.parametrize("ring", [Ring.uniform(6, 2, 2, 1), Ring(5, (1, 2), 3, 0), Ring(4, (), 2, 0)],
                         ids=ring_id)
def test_state_graph_matches_networkx_algorithms(ring: Ring) -> None:
    for cars in range(ring.sites + 1):
        g = state_graph(ring, cars)
        ss = analyze_state_space(ring, cars)
        assert g.number_of_nodes() == ss.size and g.number_of_edges() <= ss.size
        recurrent = {v for v, d in g.nodes(data=True) if d["recurrent"]}
        assert recurrent == set().union(*nx.attracting_components(g))
        assert sorted(len(c) for c in nx.weakly_connected_components(g)) == \
            sorted(a.basin_size for a in ss.attractors)
        assert sum(1 for _, d in g.nodes(data=True) if d["garden_of_eden"]) == ss.garden_of_eden
        assert all(g.out_degree(v) == 1 for v in g)  # a functional graph
        assert set(state_graph(ring, cars, "recurrent")) == recurrent
        basin = state_graph(ring, cars, 0)
        assert basin.number_of_nodes() == ss.attractors[0].basin_size




@pytest.mark.parametrize(
    ("extra", "message"),
    [(["--cars", "13"], "cannot place 13 cars on 12 sites"),
     (["--cars", "6", "--max-memory", "lots"], "expected a size like 3G"),
     (["--cars", "6", "--max-memory", "1K"], "needs about")],
)
def test_states_cli_errors(capsys: pytest.CaptureFixture[str], extra: list[str], message: str) -> None:
    argv = ["states", "--sites", "12", "--booths", "2", "--vmax", "3", "--t-wait", "2", *extra]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


def test_parallel_successor_table_equals_serial(monkeypatch: pytest.MonkeyPatch) -> None:
    import recurrence.exploration.whole as whole

    monkeypatch.setattr(whole, "CHUNK", 997)  # many uneven chunks, so the pool is used
    ring = Ring.uniform(12, 3, vmax=2, t_wait=2)
    serial = whole.successor_table(ring, 6)
    parallel = whole.successor_table(ring, 6, jobs=2)
    assert (serial[0] == parallel[0]).all() and (serial[1] == parallel[1]).all()
    assert serial[0].size > 6 * 997


def test_attractor_moves_and_periods_exact_beyond_int16(capsys: pytest.CaptureFixture[str]) -> None:
    """The defect's example: int8 waits gave <V> = 2 with exit 0; the reference gives 3/257."""
    argv = ["states", "--sites", "3", "--booths", "1", "--vmax", "2", "--t-wait", "255", "--cars", "1",
            "--json", "--quiet"]
    assert main(argv) == 0
    data = json.loads(capsys.readouterr().out)
    assert [(a["period"], a["mean_speed"]) for a in data["attractors"]] == [(257, "3/257")]
    assert data["ensemble_mean_speed"] == "3/257"


@pytest.mark.parametrize(("kwargs", "kind", "message"), [
    ({"jobs": 10**6}, ValueError, "jobs must be at most"),
    ({"symmetry": "no"}, TypeError, "symmetry must be True or False, got 'no'"),
    ({"max_memory": "3G"}, TypeError, "max_memory must be an integer"),
])
def test_explore_refuses_bad_arguments_before_forking(
    kwargs: dict[str, object], kind: type[Exception], message: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    import multiprocessing as mp

    from recurrence.errors import ModelError
    from recurrence.exploration import explore

    monkeypatch.setattr(mp, "get_context", lambda *a: pytest.fail("a worker pool was started"))
    with pytest.raises(kind, match=message) as info:
        explore(Ring.uniform(12, 2, 3, 2), 6, **kwargs)  # type: ignore[arg-type]
    assert isinstance(info.value, ModelError)
