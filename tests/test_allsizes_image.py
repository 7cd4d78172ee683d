"""Patterns in T^k(S) for every ring size, against stepping every state of every small ring."""

from __future__ import annotations

import functools
import itertools
import random
import zlib

import pytest

from recurrence.allsizes.image import check_patterns, image_occurrences, prove_image
from recurrence.allsizes.lifted import Family
from recurrence.errors import ModelError, ResourceError
from recurrence.exploration import Explored, explore
from recurrence.model import EMPTY, Ring, State
from recurrence.patterns import check_pattern, parse_pattern
from recurrence.rules import step

TOKENS = ["0", "1", "*", "~0", "~1", "[0]", "[1]", "[1:1]", "[1:+]", "[*]", "[1:*]"]


def families(spacings: tuple[int | None, ...] = (1, 2, 3, 4, None)) -> list[Family]:
    return [Family(s, v, t, rule) for s in spacings for v in (1, 2, 3) for t in (0, 1, 2)
            for rule in ("tollbooth", "fi") if not (s is None and t > 0)]


@functools.lru_cache(maxsize=64)
def images(family: Family, blocks: int, steps: int) -> frozenset[State]:
    """T^k(S_N) by the reference step, over every car count."""
    ring = family.ring(blocks)
    per_site = [(EMPTY, *family.cells(x % family.period)) for x in range(ring.sites)]
    current = {State(tuple(c)) for c in itertools.product(*per_site)}
    for _ in range(steps):
        current = {step(ring, x).state for x in current}
    return frozenset(current)


def naive_occurs(family: Family, patterns: list[str], steps: int, blocks: int) -> bool:
    ring = family.ring(blocks)
    pats = [parse_pattern(p) for p in patterns]
    return any(p.matches(ring, y, a) for y in images(family, blocks, steps) for p in pats for a in range(ring.sites))


@functools.lru_cache(maxsize=256)
def _exploration(ring: Ring, cars: int) -> Explored:
    return explore(ring, cars)


def engine_occurs(family: Family, patterns: list[str], steps: int, blocks: int) -> bool:
    """The same question by the exhaustive engine: a pattern is in T^k(S(N, n)) iff some state matches
    and it is absent from no T^j(S) with j <= k."""
    ring = family.ring(blocks)
    for cars in range(ring.sites + 1):
        for p in patterns:
            r = check_pattern(_exploration(ring, cars), p)
            if r.matching and (r.absent_from is None or r.absent_from > steps):
                return True
    return False


def random_patterns(family: Family, rng: random.Random, count: int) -> list[list[str]]:
    out: list[list[str]] = []
    while len(out) < count:
        text = "".join(rng.choice(TOKENS) for _ in range(rng.randint(1, 4)))
        try:
            check_patterns(family, [text])
        except ModelError:
            continue
        out.append([text])
    return out


def check_family(family: Family, steps: int, patterns: list[list[str]], most_sites: int, *,
                 engine: bool = False) -> None:
    occurs = engine_occurs if engine else naive_occurs
    for pats in patterns:
        try:
            answer = image_occurrences(family, pats, steps, max_nodes=200_000)
        except ResourceError:
            pytest.skip("graph above the test's limit")
        for blocks in range(1, most_sites // family.period + 1):
            assert (blocks in answer.occurs_for) == occurs(family, pats, steps, blocks), (pats, blocks)
        if answer.witness is not None:
            w = answer.witness
            assert w.ring.sites == answer.occurs_for.smallest() * family.period  # type: ignore[operator]
            assert w.state is not None
            y = w.state
            for _ in range(steps):
                y = step(w.ring, y).state
            assert any(parse_pattern(p).matches(w.ring, y, a) for p in pats for a in range(w.ring.sites))
        else:
            assert answer.occurs_for.is_empty()


GRID = [(f, k) for f in families() for k in (1, 2, 3)]
FAST = [(Family(None, 1, 0), 1), (Family(None, 2, 0, "fi"), 2), (Family(1, 1, 1), 2), (Family(2, 2, 1), 1),
        (Family(2, 1, 2, "fi"), 3), (Family(3, 2, 0), 1), (Family(4, 1, 1), 2), (Family(2, 2, 2, "fi"), 1),
        (Family(None, 3, 0), 1), (Family(3, 1, 2), 2)]


def grid_id(case: tuple[Family, int]) -> str:
    f, k = case
    return f"L{f.spacing}-V{f.vmax}-t{f.t_wait}-{f.rule}-k{k}"


@pytest.mark.parametrize("case", FAST, ids=grid_id)
def test_occurrences_equal_stepping_every_state(case: tuple[Family, int]) -> None:
    family, steps = case
    rng = random.Random(zlib.crc32(grid_id(case).encode()))  # the same patterns in every process
    check_family(family, steps, random_patterns(family, rng, 3), 6)


@pytest.mark.slow
@pytest.mark.parametrize("case", GRID, ids=grid_id)
def test_occurrences_equal_the_exhaustive_engine_whole_grid(case: tuple[Family, int]) -> None:
    family, steps = case
    rng = random.Random(7)
    check_family(family, steps, random_patterns(family, rng, 8), 12, engine=True)


def test_tollbooth_vmax1_without_booths_shifts_every_configuration() -> None:
    """Every car moves one site when V_max = 1 without booths (the green wave): T is a rotation, so every
    pattern occurs in every image, never proved."""
    family = Family(None, 1, 0)
    for pats in (["1100"], ["0"], ["101"], ["1"]):
        for k in (1, 2, 3):
            p = prove_image(family, pats, k)
            assert p.status == "occurs"
            width = len(pats[0])
            for blocks in range(1, 12):
                assert (blocks in p.occurs_for) == naive_occurs(family, pats, 0, blocks)
            assert all(blocks in p.occurs_for for blocks in range(width, 40))


def test_the_full_ring_is_decided_on_its_own() -> None:
    """``11`` in T^k on the rings of one site: only the full ring has it; ``[1:1]`` survives one step on a
    full ring of t_wait 2 and none of t_wait 1."""
    a = image_occurrences(Family(None, 1, 0, "fi"), ["11"], 1)
    assert 1 in a.full and 1 not in a.partial and 1 in a.occurs_for
    full = image_occurrences(Family(1, 1, 2), ["[1:1][1:1]"], 1)
    assert full.full.describe() == "every K ≥ 1"
    assert image_occurrences(Family(1, 1, 1), ["[1:1][1:1]"], 1).full.is_empty()
    for blocks in (1, 2, 3):
        assert naive_occurs(Family(1, 1, 2), ["[1:1][1:1]"], 1, blocks)
        assert (blocks in image_occurrences(Family(1, 1, 1), ["[1:1][1:1]"], 1).occurs_for) == naive_occurs(
            Family(1, 1, 1), ["[1:1][1:1]"], 1, blocks)


@pytest.mark.parametrize("patterns, message", [
    (["[1]1"], "no booths"), (["x"], "cannot read"), (["[1:3]"], "t_wait"), ([], "at least one pattern"),
])
def test_bad_patterns(patterns: list[str], message: str) -> None:
    family = Family(None, 2, 0) if message == "no booths" else Family(2, 2, 1)
    with pytest.raises(ModelError, match=message):
        prove_image(family, patterns, 1)


def test_bad_steps() -> None:
    with pytest.raises(ModelError, match="steps must be at least 1"):
        prove_image(Family(2, 2, 1), ["1"], 0)


def test_the_package_root_exports_prove_image_without_scipy() -> None:
    import subprocess
    import sys

    script = ("import sys, recurrence; f = recurrence.prove_image; fam = recurrence.Family(2, 1, 0); "
              "sys.exit('scipy' in sys.modules or 'sympy' in sys.modules)")
    assert subprocess.run([sys.executable, "-c", script]).returncode == 0


LEMMA2 = [Family(s, v, t) for s in (1, 2, 3, 4) for v in (2, 3) for t in (1, 2)]


@pytest.mark.parametrize("family", [Family(2, 2, 1), Family(1, 2, 1)], ids=str)
def test_lemma2_key_step_against_every_state(family: Family) -> None:
    """The paper's key step of Lemma 2 says ``[1]01`` is not in T²(S); it occurs, for every ring size
    the sweep can check, exactly where the graph says."""
    answer = image_occurrences(family, ["[1]01"], 2)
    for blocks in range(1, 8 // family.period + 1):
        assert (blocks in answer.occurs_for) == naive_occurs(family, ["[1]01"], 2, blocks)
    assert 2 in answer.occurs_for if family.spacing == 2 else 4 in answer.occurs_for  # N = 4, as the sweep found


@pytest.mark.slow
@pytest.mark.parametrize("family", LEMMA2, ids=lambda f: f"L{f.spacing}-V{f.vmax}-t{f.t_wait}")
def test_lemma2_key_step_against_the_engine(family: Family) -> None:
    try:
        answer = image_occurrences(family, ["[1]01"], 2)
    except ResourceError:
        pytest.skip("graph above the default limit")
    for blocks in range(1, 12 // family.period + 1):
        assert (blocks in answer.occurs_for) == engine_occurs(family, ["[1]01"], 2, blocks)
