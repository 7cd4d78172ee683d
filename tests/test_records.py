"""Tests of recurrence.records: JSON round trips and refusal of records of the wrong shape."""

from __future__ import annotations

import json
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st

from recurrence.errors import RecordError
from recurrence.model import Ring, State
from recurrence.records import Outcome, RingResult, Witness, ring_from_dict, ring_to_dict
from tests.strategies import ring_states


@given(ring_states())
def test_witness_round_trip(case: tuple[Ring, State]) -> None:
    ring, state = case
    w = Witness(ring, state.n_cars, state, "a note", state)
    assert Witness.from_dict(json.loads(json.dumps(w.to_dict()))) == w
    assert ring_from_dict(ring_to_dict(ring)) == ring


@given(ring_states(), st.sampled_from(["ok", "failed", "skipped"]))
def test_ring_result_round_trip(case: tuple[Ring, State], status: str) -> None:
    ring, state = case
    w = Witness(ring, state.n_cars, state, "n") if status == "failed" else None
    r = RingResult("claim", "fp", ring, 99, (Outcome(state.n_cars, status, w), Outcome(None, "ok")), "run")  # type: ignore[arg-type]
    assert RingResult.from_dict(json.loads(json.dumps(r.to_dict()))) == r


RING = {"sites": 4, "booth_sites": [0], "vmax": 2, "t_wait": 1}


@pytest.mark.parametrize(("data", "message"), [
    ([], "must be a JSON object"),
    ({**RING, "booth_sites": 0}, "must be a list"),
    ({"sites": 4}, "needs 'sites'"),
    ({"ring": RING, "cars": "3", "note": ""}, "cars must be an integer"),
    ({"ring": RING, "cars": 1.0, "note": ""}, "cars must be an integer"),
    ({"ring": RING, "cars": 1, "note": 5}, "note must be a string"),
    ({"ring": RING, "cars": 2, "note": "", "state": "[1]000"}, "a witness of 2 cars holds a state of 1"),
    ({"ring": RING, "cars": 1, "note": "", "state": "[1]00"}, "3 sites but the ring has 4"),
    ({"ring": RING, "cars": 1, "note": "", "state": 12}, "state in text notation"),
])
def test_bad_records_are_refused(data: Any, message: str) -> None:
    parse = ring_from_dict if "ring" not in data and data != [] else Witness.from_dict
    with pytest.raises(ValueError, match=message):
        parse(data)


def test_outcome_needs_a_witness_exactly_when_failed() -> None:
    with pytest.raises(RecordError, match="exactly when it failed"):
        Outcome(1, "failed")
    with pytest.raises(RecordError, match="status must be one of"):
        Outcome(1, "held")  # type: ignore[arg-type]


def test_a_witness_made_by_hand_is_checked() -> None:
    import numpy as np

    ring = Ring.uniform(4, 1, 2, 1)
    with pytest.raises(RecordError, match="holds a state of 1"):
        Witness(ring, 2, State((0, -1, -1, -1)), "n")
    with pytest.raises(ValueError, match="4 sites but the ring has 2"):
        Witness(Ring.uniform(2, 1, 2, 1), 1, State((0, -1, -1, -1)), "n")
    assert Witness(ring, np.int64(1), State((0, -1, -1, -1)), "n").to_dict()["cars"] == 1


def test_a_ring_spells_its_rule_and_per_booth_waits() -> None:
    ring = Ring(12, (6, 0), 3, (1, 2), rule="fi")
    data = ring_to_dict(ring)
    assert data == {"sites": 12, "booth_sites": [0, 6], "vmax": 3, "t_wait": [2, 1], "rule": "fi"}
    assert ring_from_dict(data) == ring
    assert ring_to_dict(Ring(12, (0, 6), 3, (2, 2)))["t_wait"] == 2  # equal waits: one integer


def test_a_ring_written_before_rules_is_the_paper_rule() -> None:
    assert ring_from_dict({"sites": 12, "booth_sites": [0, 6], "vmax": 3, "t_wait": 2}) == Ring.uniform(12, 2, 3, 2)


# --- record_dict: the to_dict()/to_json() of the analysis results --------------------------------


def _results(ring: Ring) -> dict[str, list[Any]]:
    """Every kind of analysis result on every car count of ``ring``."""
    from recurrence.ensemble import random_ensemble
    from recurrence.exploration import analyze_state_space, explore
    from recurrence.orbits import analyze_orbit
    from recurrence.patterns import check_pattern

    counts = range(1, ring.sites + 1)
    spaces = [analyze_state_space(ring, n) for n in counts]
    return {
        "space": spaces,
        "orbit": [analyze_orbit(ring, a.state) for s in spaces for a in s.attractors],
        "pattern": [check_pattern(explore(ring, n), p) for n in counts for p in ("[1]01", "11", "[0]0")],
        "ensemble": [random_ensemble(ring, n, 3, seed=n) for n in counts],
    }


RESULTS_RING = Ring.uniform(6, 2, vmax=2, t_wait=1)


@pytest.mark.parametrize("kind", ["space", "orbit", "pattern", "ensemble"])
def test_result_dicts_are_keyed_by_attribute_and_one_type_per_field(kind: str) -> None:
    import dataclasses
    from fractions import Fraction

    from recurrence._exact import parse_fraction
    from recurrence.model import parse_state

    results = _results(RESULTS_RING)[kind]
    types: dict[str, set[type]] = {}
    for r in results:
        d, j = r.to_dict(), r.to_dict(exact=True)
        assert json.loads(r.to_json()) == j  # the JSON text of the exact dict
        fields = [f.name for f in dataclasses.fields(r)]
        assert list(d)[:len(fields)] == fields and list(j) == list(d)  # the attribute names, in order
        assert d["ring"] == j["ring"] == ring_to_dict(r.ring)
        assert json.loads(json.dumps(j)) == j  # JSON-ready as it is
        for key, value in d.items():
            attr = getattr(r, key)
            if isinstance(attr, Fraction):
                assert value == attr and parse_fraction(j[key]) == attr
            elif isinstance(attr, State):
                assert parse_state(r.ring, j[key]) == attr == parse_state(r.ring, value)
            if j[key] is not None:
                types.setdefault(key, set()).add(type(j[key]))
    assert all(len(t) == 1 for t in types.values()), types


def test_nested_records_keep_their_exact_values() -> None:
    from fractions import Fraction

    from recurrence.exploration import analyze_state_space

    space = analyze_state_space(RESULTS_RING, 3)
    d, j = space.to_dict(), space.to_dict(exact=True)
    for a, da, ja in zip(space.attractors, d["attractors"], j["attractors"], strict=True):
        assert da == {"period": a.period, "mean_speed": a.mean_speed, "flux": a.flux,
                      "basin_size": a.basin_size, "state": ja["state"]}
        assert ja["flux"] == str(a.flux) and isinstance(a.flux, Fraction)
    assert d["transient_histogram"] == space.transient_histogram
    assert j["transient_histogram"] == {str(k): v for k, v in space.transient_histogram.items()}
    assert d["density"] == Fraction(1, 2) and j["density"] == "1/2"


def test_an_unknown_value_type_is_refused() -> None:
    from dataclasses import dataclass

    from recurrence.records import record_dict

    @dataclass(frozen=True)
    class Odd:
        ring: Ring
        value: object

    with pytest.raises(RecordError, match="cannot encode a value of type float"):
        record_dict(Odd(RESULTS_RING, 0.5))
