"""Tests of recurrence.statespace: the attractor table against single-state orbits, networkx export."""

from __future__ import annotations

import json
from collections import Counter
from fractions import Fraction

import networkx as nx
import pytest

from recurrence.cli import main
from recurrence.errors import MemoryLimitError
from recurrence.indexing import StateIndex, state_space_size
from recurrence.model import Ring, format_state, parse_state
from recurrence.orbits import analyze_orbit
from recurrence.statespace import analyze_state_space, check_sectors, estimate_memory, explore, state_graph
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


@pytest.mark.parametrize(("symmetry", "gib"), [(False, "2"), (True, "1")])
def test_memory_refused_up_front(symmetry: bool, gib: str) -> None:
    ring = Ring.uniform(28, 2, vmax=3, t_wait=1)
    assert (estimate_memory(ring, 14, symmetry=symmetry) > 2 * 10**9) == (not symmetry)
    with pytest.raises(MemoryLimitError, match=rf"S\(28, 14\) has 89,890,900 states and needs about {gib}.\d\d GiB"):
        analyze_state_space(ring, 14, max_memory=2**30, symmetry=symmetry)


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
    import recurrence.statespace as statespace

    monkeypatch.setattr(statespace, "CHUNK", 997)  # many uneven chunks, so the pool is used
    ring = Ring.uniform(12, 3, vmax=2, t_wait=2)
    serial = statespace.successor_table(ring, 6)
    parallel = statespace.successor_table(ring, 6, jobs=2)
    assert (serial[0] == parallel[0]).all() and (serial[1] == parallel[1]).all()
    assert serial[0].size > 6 * 997


@pytest.mark.parametrize(("sites", "booths", "t_wait", "cars", "message"), [
    (2000, 1, 1, 1000, r"S\(2000, 1000\) has 3\.07×10\^600 states, more than the 2\^62"),
    (10**6, 1, 1, 5 * 10**5, r"S\(1000000, 500000\) has about .*×10\^301027 states, more than the 2\^62"),
    (10000, 1, 1, 5000, r"S\(10000, 5000\) has 2\.38×10\^3008 states, more than the 2\^62"),
    (100_000, 1, 1, 99_999, r"S\(100000, 99999\) has 199,999 states and needs about 7\d\d\.\d\d GiB"),
    (3, 1, 2**62 - 1, 1, r"S\(3, 1\) has 4\.61×10\^18 states, more than the 2\^62"),
])
def test_huge_state_spaces_refused_before_any_table(sites: int, booths: int, t_wait: int, cars: int,
                                                    message: str) -> None:
    """Sizes and estimates in exact integers (no float overflow), and no index table is built:
    a table for S(100000, 99999) alone would hold 10^10 integers."""
    ring = Ring.uniform(sites, booths, vmax=2, t_wait=t_wait)
    for run in (explore, analyze_state_space, state_graph):
        with pytest.raises(MemoryLimitError, match=message if run is not state_graph else "states"):
            run(ring, cars, **({} if run is state_graph else {"max_memory": 2**34}))


def test_check_sectors_names_the_largest_sector() -> None:
    ring = Ring.uniform(24, 2, vmax=3, t_wait=1)
    sizes = {n: state_space_size(ring, n) for n in range(1, 25)}
    largest = max(sizes, key=lambda n: estimate_memory(ring, n))
    assert largest == 12 and sizes[12] == max(sizes.values())
    with pytest.raises(MemoryLimitError, match=r"^the largest sector S\(24, 12\) has 6,054,958 states"):
        check_sectors(ring, range(1, 25), max_memory=estimate_memory(ring, 12) - 1)
    check_sectors(ring, range(1, 25), max_memory=estimate_memory(ring, 12))
    check_sectors(ring, [], max_memory=0)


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
    from recurrence.statespace import explore

    monkeypatch.setattr(mp, "get_context", lambda *a: pytest.fail("a worker pool was started"))
    with pytest.raises(kind, match=message) as info:
        explore(Ring.uniform(12, 2, 3, 2), 6, **kwargs)  # type: ignore[arg-type]
    assert isinstance(info.value, ModelError)
