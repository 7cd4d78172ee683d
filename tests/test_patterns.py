"""Tests of recurrence.patterns: the syntax, vectorized matching, and survival under T."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from recurrence.cli import main
from recurrence.errors import ModelError
from recurrence.exploration import explore
from recurrence.graph import RECURRENT
from recurrence.indexing import StateIndex
from recurrence.model import Ring
from recurrence.orbits import analyze_orbit
from recurrence.patterns import check_pattern, match_states, parse_pattern
from recurrence.rules import step
from tests.strategies import rings

TOKENS = ["0", "1", "*", "~0", "~1", "~*", "[0]", "[1]", "[1:1]", "[1:2]", "[1:+]", "[1:*]", "[*]"]


@given(rings(max_sites=8), st.lists(st.sampled_from(TOKENS), min_size=1, max_size=4), st.data())
def test_vectorized_match_equals_plain(ring: Ring, tokens: list[str], data: st.DataObject) -> None:
    pattern = parse_pattern("".join(tokens))
    cars = data.draw(st.integers(0, ring.sites))
    index = StateIndex(ring, cars)
    ids = np.unique(np.linspace(0, index.size - 1, 200).astype(np.int64))
    fast = match_states(ring, pattern, *index.unrank_batch(ids))
    for j, i in enumerate(ids.tolist()):
        s = index.unrank(i)
        assert bool(fast[j]) == any(pattern.matches(ring, s, x) for x in range(ring.sites))


def _naive_absent_from(ring: Ring, cars: int, text: str) -> int | None:
    """Iterate the image T^k(S) as a set of states until the pattern is gone or the set is stable."""
    pattern = parse_pattern(text)
    index = StateIndex(ring, cars)
    current = {index.unrank(i) for i in range(index.size)}
    k = 0
    while True:
        if not any(pattern.matches(ring, s, x) for s in current for x in range(ring.sites)):
            return k
        image = {step(ring, s).state for s in current}
        if image == current:
            return None
        current, k = image, k + 1


@pytest.mark.parametrize("symmetry", [True, False])
@pytest.mark.parametrize("text", ["[1]01", "11", "[1:+]0", "~1[0]"])
@pytest.mark.parametrize("ring", [Ring.uniform(6, 1, 2, 1), Ring.uniform(8, 2, 3, 2), Ring(7, (1, 2), 2, 1)])
def test_absent_from_equals_iterated_images(ring: Ring, text: str, symmetry: bool) -> None:
    for cars in range(1, ring.sites + 1):
        e = explore(ring, cars, symmetry=symmetry)
        r = check_pattern(e, text)
        assert r.absent_from == _naive_absent_from(ring, cars, text)
        if r.witness is not None:  # the witness orbit shows the pattern after `height` steps
            pattern = parse_pattern(text)
            assert any(pattern.matches(ring, r.witness, x) for x in range(ring.sites))
            s = r.start
            assert s is not None
            for _ in range(r.height or 0):
                s = step(ring, s).state
            assert s == r.witness
            if r.height is None:
                assert analyze_orbit(ring, r.witness).transient == 0
            else:
                assert e.heights(np.array([e.index.rank(r.start)]))[0] == 0  # a Garden-of-Eden state


def test_recurrent_pattern_witness_is_recurrent() -> None:
    ring = Ring.uniform(5, 1, vmax=2, t_wait=1)
    r = check_pattern(explore(ring, 3), "[1]01")
    assert r.absent_from is None and r.witness is not None
    assert analyze_orbit(ring, r.witness).transient == 0
    assert int(np.iinfo(np.uint32).max) == RECURRENT


@pytest.mark.parametrize(("text", "message"), [("", "the pattern is empty"), ("2", "cannot read the pattern"),
                                                ("[2]", "cannot read the pattern")])
def test_bad_patterns(text: str, message: str) -> None:
    with pytest.raises(ModelError, match=message):
        parse_pattern(text)


def test_pattern_cli(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["pattern", "--sites", "5", "--booths", "1", "--vmax", "2", "--t-wait", "1", "--pattern", "[1]01",
            "--json", "--quiet"]
    assert main(argv) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["pattern"] == "[1]01" and [r["cars"] for r in data["results"]] == [1, 2, 3, 4, 5]
    three = data["results"][2]
    assert three["survives"] is True and three["absent_from"] is None and three["height"] is None
    assert main([*argv[:-2], "--cars", "3", "--diagram"]) == 0
    assert "<- cycle" in capsys.readouterr().out
    assert main([*argv[:9], "--pattern", "[3]"]) == 2
    assert "cannot read the pattern" in capsys.readouterr().err



@pytest.mark.parametrize(("options", "need"), [(["--max-memory", "250M", "--no-symmetry"], "0.32"),
                                               (["--max-memory", "200M"], "0.21")])
def test_pattern_cli_refuses_the_whole_run_up_front(capsys: pytest.CaptureFixture[str],
                                                     monkeypatch: pytest.MonkeyPatch, options: list[str],
                                                     need: str) -> None:
    """The largest sector is refused before any sector is explored, on the whole space or on rotation classes."""
    import recurrence.exploration as statespace  # the command imports its engine when it runs

    explored: list[int] = []
    monkeypatch.setattr(statespace, "explore", lambda ring, n, **kw: explored.append(n))
    argv = ["pattern", "--sites", "24", "--booths", "2", "--vmax", "3", "--t-wait", "1", "--pattern", "[1]01",
            *options]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert explored == [] and len(err.splitlines()) == 1
    assert f"the largest sector S(24, 12) has 6,054,958 states and needs about {need} GiB" in err


def test_pattern_cli_shows_the_sectors_finished_before_an_error(capsys: pytest.CaptureFixture[str],
                                                                monkeypatch: pytest.MonkeyPatch) -> None:
    import recurrence.exploration as statespace  # the command imports its engine when it runs

    def failing(ring: Ring, n: int, **kw: object) -> object:
        if n == 3:
            raise ModelError("stopped at n = 3")
        return explore(ring, n)

    monkeypatch.setattr(statespace, "explore", failing)
    argv = ["pattern", "--sites", "6", "--booths", "1", "--vmax", "2", "--t-wait", "1", "--pattern", "[1]01"]
    assert main(argv) == 2
    out, err = capsys.readouterr()
    assert "n =   1" in out and "n =   2: 1 states match, absent from T^1(S)" in out and "n =   3" not in out
    assert "stopped at n = 3" in err
    assert main([*argv, "--json"]) == 2
    data = json.loads(capsys.readouterr().out)
    assert [r["cars"] for r in data["results"]] == [1, 2] and data["stopped"] == "stopped at n = 3"
