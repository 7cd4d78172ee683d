"""Tests of recurrence.model: the ring, the text notation, and the reference step T it is read with."""

from __future__ import annotations

import dataclasses
import itertools
import json
import re
import sqlite3
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from recurrence.errors import ModelError, ModelTypeError
from recurrence.model import EMPTY, MAX_SITES, Ring, State, format_state, parse_state
from recurrence.records import Outcome, RingResult, Witness, ring_to_dict
from recurrence.rules import step
from recurrence.store import ResultStore, ring_key
from tests.strategies import ring_states, rings

PAPER = Ring(10, (7,), vmax=2, t_wait=0)
TWO_BOOTHS = Ring.uniform(12, 2, vmax=3, t_wait=2)
TWO_BOOTHS_ORBIT = [
    "[0]01110[1:1]00101",
    "[1:2]00111[1]00010",
    "[1:1]00011[1:2]00101",
    "[1]00011[1:1]00011",
    "[1:2]00111[1]00001",
    "[1:1]00011[1:2]00101",
]


def test_paper_example() -> None:
    r = step(PAPER, parse_state(PAPER, "1100101[1]00"))
    assert format_state(PAPER, r.state) == "0011010[1]01"


def test_two_booth_example_step_by_step() -> None:
    moves = []
    for before, after in itertools.pairwise(TWO_BOOTHS_ORBIT):
        r = step(TWO_BOOTHS, parse_state(TWO_BOOTHS, before))
        assert format_state(TWO_BOOTHS, r.state) == after
        moves.append(r.moves)
    assert moves == [5, 7, 1, 5, 6]


@pytest.mark.parametrize(
    ("sites", "count", "booths"), [(10, 1, (0,)), (12, 3, (0, 4, 8)), (7, 7, tuple(range(7)))]
)
def test_uniform_placement(sites: int, count: int, booths: tuple[int, ...]) -> None:
    ring = Ring.uniform(sites, count, 2, 1)
    assert ring.booths == booths
    assert ring.is_uniform and ring.spacing == sites // count


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: Ring.uniform(10, 3, 2, 0), "booth count 3 does not divide the 10 sites"),
        (lambda: Ring(10, (3, 10), 2, 0), "booth site 10 is out of range 0..9"),
        (lambda: Ring(10, (-1,), 2, 0), "booth site -1 is out of range"),
        (lambda: Ring(10, (3, 3), 2, 0), "booth site 3 is given more than once"),
        (lambda: Ring(10, (3,), 0, 0), "vmax must be at least 1"),
        (lambda: Ring(10, (3,), 1, -1), "t_wait must be at least 0"),
        (lambda: Ring(0, (), 1, 0), "sites must be at least 1"),
    ],
)
def test_bad_rings(make: object, message: str) -> None:
    with pytest.raises(ModelError, match=re.escape(message)):
        make()  # type: ignore[operator]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("1100101[1]0", "the state has 9 sites but the ring has 10"),
        ("1100101[1]001", "the state has 11 sites but the ring has 10"),
        ("1100101100", "site 7 is a booth and must be written in brackets"),
        ("[1]100101[1]00", "site 0 is not a booth but is written in brackets"),
        ("1100101[1:1]00", "site 7: wait 1 is larger than t_wait = 0"),
        ("1100101[0:1]00", "site 7 is empty but carries a wait"),
        ("11001x1[1]00", "cannot read the state at character 6"),
    ],
)
def test_bad_states(text: str, message: str) -> None:
    with pytest.raises(ModelError, match=re.escape(message)):
        parse_state(PAPER, text)


@given(ring_states())
def test_text_notation_round_trips(rs: tuple[Ring, State]) -> None:
    ring, state = rs
    assert parse_state(ring, format_state(ring, state)) == state
    assert parse_state(ring, format_state(ring, state, align=True)) == state


def _independent_speeds(ring: Ring, state: State) -> list[int]:
    """Speeds by a second formulation: a car's speed is the minimum of the caps from it
    forward to its cluster's leader (cap = 0 when waiting, else min(V_max, b), the
    leader's cap also bounded by its gap)."""
    n, occ = ring.sites, [c != EMPTY for c in state.cells]
    if all(occ):
        return [0] * state.n_cars

    def cap(x: int) -> int:
        if x in ring.booth_set and state.cells[x] > 0:
            return 0
        b = next((k for k in range(1, n + 1) if (x + k) % n in ring.booth_set), n + ring.vmax)
        gap = next(k for k in range(n) if occ[(x + k + 1) % n]) if sum(occ) > 1 else n - 1
        return min(ring.vmax, b) if gap == 0 else min(ring.vmax, b, gap)

    speeds = []
    for x in state.cars:
        run = [x]
        while occ[(run[-1] + 1) % n]:
            run.append((run[-1] + 1) % n)
        speeds.append(min(cap(y) for y in run))
    return speeds


@given(ring_states())
def test_step_invariants(rs: tuple[Ring, State]) -> None:
    ring, state = rs
    r = step(ring, state)
    cars, n, new = state.cars, ring.sites, r.state
    assert list(r.speeds) == _independent_speeds(ring, state)
    assert new.n_cars == state.n_cars  # conserved, hence no two cars on one site
    landing = sorted((x + v) % n for x, v in zip(cars, r.speeds, strict=True))
    assert tuple(landing) == new.cars  # no collision: every car lands on its own site
    for i, (x, v) in enumerate(zip(cars, r.speeds, strict=True)):
        assert 0 <= v <= ring.vmax
        gap = (cars[(i + 1) % len(cars)] - x - 1) % n if len(cars) > 1 else n - 1
        assert v <= gap + (r.speeds[(i + 1) % len(cars)] if len(cars) > 1 else 0)  # no overtaking
        assert not any((x + k) % n in ring.booth_set for k in range(1, v))  # no booth passed
        if x in ring.booth_set and state.cells[x] > 0:
            assert v == 0 and new.cells[x] == state.cells[x] - 1  # a waiting car stays
    for x, c in enumerate(new.cells):
        assert c == EMPTY or 0 <= c <= (ring.t_wait if x in ring.booth_set else 0)


@given(rings(), st.data())
def test_arrival_gets_full_wait(ring: Ring, data: st.DataObject) -> None:
    if not ring.booths:
        return
    b = data.draw(st.sampled_from(ring.booths))
    behind = (b - 1) % ring.sites
    if behind == b or behind in ring.booth_set:
        return
    r = step(ring, State.from_cars(ring.sites, [behind]))
    assert r.state.cells[b] == ring.t_wait and r.speeds == (1,)


def test_full_ring_does_not_move() -> None:
    ring = Ring.uniform(4, 2, 2, 1)
    r = step(ring, parse_state(ring, "[1:1]1[1]1"))
    assert r.speeds == (0, 0, 0, 0)
    assert format_state(ring, r.state) == "[1]1[1]1"


@given(rings())
def test_booth_distance_is_the_nearest_booth_strictly_ahead(ring: Ring) -> None:
    for x in range(ring.sites):
        ahead = [k for k in range(1, ring.sites + 1) if (x + k) % ring.sites in ring.booth_set]
        assert ring.booth_distance(x) == (ahead[0] if ahead else None)


def test_booth_distances_of_a_large_ring_without_booths_are_none() -> None:
    ring = Ring(MAX_SITES, (), vmax=1, t_wait=0)
    assert ring.booth_distance(0) is None and ring.booth_distance(MAX_SITES - 1) is None


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("1100101[1:١]00", "cannot read the state at character 8"),  # an Arabic-Indic digit one
        ("1100101[1:٠]00", "cannot read the state at character 8"),
        (f"1100101[1:{'9' * 5000}]00", "is larger than t_wait = 0"),
    ],
)
def test_waits_are_ascii_digits(text: str, message: str) -> None:
    with pytest.raises(ModelError, match=re.escape(message)):
        parse_state(PAPER, text)


def test_type_errors_are_model_errors() -> None:
    with pytest.raises(ModelTypeError) as info:
        Ring(10, (7,), vmax=2.0, t_wait=0)  # type: ignore[arg-type]
    assert isinstance(info.value, TypeError) and isinstance(info.value, ModelError)
    assert str(info.value) == "vmax must be an integer, got 2.0"


@pytest.mark.parametrize("booths", [{0: 1}, {0: 1, 3: 2}, {}])
def test_a_mapping_is_not_taken_for_the_booth_sites(booths: dict[int, int]) -> None:
    with pytest.raises(ModelTypeError, match=r"booths must be a sequence of site indices, got .*a mapping"):
        Ring(6, booths, 2, 1)


@st.composite
def _big_wait_states(draw: st.DrawFn) -> tuple[Ring, State]:
    """A ring whose waits reach up to MAX_T_WAIT, and any state of it."""
    from recurrence.model import MAX_T_WAIT

    sites = draw(st.integers(1, 8))
    booths = tuple(sorted(draw(st.sets(st.integers(0, sites - 1), min_size=1, max_size=sites))))
    big = st.one_of(st.integers(0, MAX_T_WAIT), st.integers(MAX_T_WAIT - 10, MAX_T_WAIT),
                    st.sampled_from([10**18 - 1, 10**18, MAX_T_WAIT]))
    waits = tuple(draw(big) for _ in booths)
    ring = Ring(sites, booths, draw(st.integers(1, 3)), waits)
    cells = [EMPTY if not draw(st.booleans()) else
             (draw(st.integers(0, ring.wait_at(x))) if x in ring.booth_set else 0) for x in range(sites)]
    return ring, State(tuple(cells))


@given(_big_wait_states())
def test_text_notation_round_trips_every_wait_up_to_the_largest(rs: tuple[Ring, State]) -> None:
    ring, state = rs
    assert parse_state(ring, format_state(ring, state)) == state
    assert parse_state(ring, format_state(ring, state, align=True)) == state


def test_the_largest_wait_reads_back_and_one_more_is_refused() -> None:
    from recurrence.model import MAX_T_WAIT

    ring = Ring.uniform(2, 1, vmax=1, t_wait=MAX_T_WAIT)
    assert parse_state(ring, format_state(ring, State((MAX_T_WAIT, 0)))) == State((MAX_T_WAIT, 0))
    with pytest.raises(ModelError, match=f"wait {MAX_T_WAIT + 1} is larger than t_wait = {MAX_T_WAIT}"):
        parse_state(ring, f"[1:{MAX_T_WAIT + 1}]1")
    with pytest.raises(ModelError, match="is larger than t_wait"):
        parse_state(ring, f"[1:{'9' * 40}]1")


# --- one form of the waits: a ring without booths has none -----------------------------------------


@pytest.mark.parametrize("t_wait", [1, 3, (), 2**62])
def test_a_ring_without_booths_ignores_t_wait(t_wait: int | tuple[int, ...]) -> None:
    ring, plain = Ring(10, (), 1, t_wait), Ring(10, (), 1, 0)
    assert ring == plain and hash(ring) == hash(plain) and len({ring, plain}) == 1
    assert (ring.waits, ring.t_wait, ring.equal_waits) == ((), 0, True)
    assert ring_to_dict(ring) == ring_to_dict(plain) and ring_key(ring) == ring_key(plain)
    assert repr(ring) == repr(plain) == "Ring(sites=10, booths=(), vmax=1, t_wait=0, rule='tollbooth')"


@pytest.mark.parametrize(("t_wait", "waits"), [(2, (2, 2)), ((2, 2), (2, 2)), ((1, 3), (1, 3))])
def test_the_waits_are_kept_in_one_form(t_wait: int | tuple[int, ...], waits: tuple[int, ...]) -> None:
    ring = Ring(8, (0, 4), 2, t_wait)
    assert ring.waits == waits and ring.t_wait == max(waits)
    assert ring == Ring(8, (0, 4), 2, waits) and ring_key(ring) == ring_key(Ring(8, (0, 4), 2, waits))
    assert [f.name for f in dataclasses.fields(ring)] == ["sites", "booths", "vmax", "waits", "rule"]  # t_wait derived


def test_a_store_made_before_recomputes_a_ring_without_booths_once(tmp_path: Path) -> None:
    """An earlier store filed a ring without booths under the ``t_wait`` it was given: that row is never
    served (the ring is recomputed once) and never refused; the new row serves every spelling of the ring."""
    path, ring = tmp_path / "r.sqlite", Ring(10, (), 1, 0)
    result = RingResult("prop1", "f", ring, 100, (Outcome(3, "ok"),))
    with ResultStore(path) as store:
        store.put_many([result])
    old = {**result.to_dict(), "ring": {**ring_to_dict(ring), "t_wait": 3}}
    with sqlite3.connect(path) as db:  # as the earlier store wrote it: under t_wait = 3
        db.execute("UPDATE claim_results SET t_wait = 3, record = ?", (json.dumps(old),))
    with ResultStore(path) as store:
        assert store.load({"prop1": "f"}, [Ring(10, (), 1, 3)], 100) == {}
        store.put_many([result])
        for spelling in (Ring(10, (), 1, 3), ring):
            assert store.load({"prop1": "f"}, [spelling], 100) == {("prop1", ring): result}


# --- the text notation in repr ------------------------------------------------------------------------


@pytest.mark.parametrize(("cells", "text"), [((-1, -1, 0, 0), "0011"), ((1, -1, -1, 0, -1, -1, 0, 0), "[1:1]0010011"),
                                             ((12, 0), "[1:12]1"), ((), "")])
def test_a_state_prints_in_the_notation(cells: tuple[int, ...], text: str) -> None:
    assert repr(State(cells)) == f"State({text!r})"


def test_a_witness_prints_its_states_in_the_notation() -> None:
    ring = Ring.uniform(8, 2, vmax=2, t_wait=1)
    w = Witness(ring, 4, parse_state(ring, "[1:1]001[1]010"), "blocked")
    assert repr(w) == ("Witness(N=8, booths=(0, 4), V_max=2, t_wait=1, rule='tollbooth', n=4, "
                       "state='[1:1]001[1]010', note='blocked')")
    start = parse_state(ring, "[0]011[0]110")
    assert "start='[0]011[0]110'" in repr(Witness(ring, 4, w.state, "blocked", start))
