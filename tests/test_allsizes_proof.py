"""Sets of ring sizes: the canonical form against plain membership, and the proof record's JSON."""

from __future__ import annotations

import json

from hypothesis import given
from hypothesis import strategies as st

from recurrence.allsizes.lifted import Family
from recurrence.allsizes.proof import BlockSet, GraphSize, Progression, Proof

progressions = st.builds(lambda start, mod, r: Progression(start, mod, r % mod),
                         st.integers(1, 12), st.integers(1, 6), st.integers(0, 5))


@given(st.lists(st.integers(1, 30), max_size=6), st.lists(progressions, max_size=3))
def test_canonical_form_keeps_every_member(finite: list[int], progs: list[Progression]) -> None:
    s = BlockSet.of(finite, progs)
    for k in range(1, 120):
        assert (k in s) == (k in finite or any(k in p for p in progs))
    assert s.smallest() == next((k for k in range(1, 120) if k in s), None)
    assert BlockSet.from_dict(s.to_dict()) == s
    assert all(k < p.start for k in s.finite for p in s.progressions)


@given(st.lists(st.integers(1, 30), max_size=6), st.lists(progressions, max_size=3),
       st.lists(progressions, max_size=3))
def test_equal_sets_have_one_form(finite: list[int], a: list[Progression], b: list[Progression]) -> None:
    """Two descriptions of the same set (the second written out to its common threshold) are equal."""
    s = BlockSet.of(finite, a + b)
    top = max([p.start for p in a + b] + [1]) + 60
    written = [k for k in range(1, top) if k in s]
    tail = [Progression(top, p.modulus, p.residue) for p in a + b]
    assert BlockSet.of(written, tail) == s


def test_describe() -> None:
    assert BlockSet.of([], [Progression(1, 1, 0)]).describe() == "every K ≥ 1"
    assert BlockSet.of([1, 2, 4], []).describe() == "K ∈ {1, 2, 4}"
    assert BlockSet.of([2], [Progression(6, 3, 0)]).describe() == "K ∈ {2} ∪ {K ≥ 6 : K ≡ 0 mod 3}"
    assert BlockSet.of([], []).is_empty() and BlockSet.of([], []).smallest() is None


def test_proof_json_keys() -> None:
    p = Proof("image", Family(None, 1, 0), ("11",), 1, None, "occurs", BlockSet.of([], [Progression(2, 1, 0)]),
              None, GraphSize(3, 4), "")
    d = json.loads(p.to_json())
    assert {"status", "occurs_for", "witness", "graph", "certificate"} <= set(d)
    assert d["occurs_for"] == {"finite": [], "progressions": [{"from": 2, "mod": 1, "residue": 0}]}
    assert p.summary() == "occurs for K ∈ {K ≥ 2}"
