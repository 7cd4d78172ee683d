"""The lifted local rule against the reference step, on every state of every small ring of every family."""

from __future__ import annotations

import itertools
from collections.abc import Iterator

import pytest

from recurrence.allsizes.lifted import (
    CHECK_WIDTH,
    IMAGE_REACH,
    Family,
    Symbol,
    consistent,
    image_cell,
    is_true_lift_walk,
    lift,
    symbols,
)
from recurrence.model import EMPTY, Ring, State
from recurrence.rules import step

SPACINGS = (1, 2, 3, 4, None)


def families() -> Iterator[Family]:
    """Spacing 1–4 and none, V_max 1–3, t_wait 0–2 (one wait without booths), both rules."""
    for spacing, vmax, t_wait, rule in itertools.product(SPACINGS, (1, 2, 3), (0, 1, 2), ("tollbooth", "fi")):
        if spacing is None and t_wait > 0:
            continue
        yield Family(spacing, vmax, t_wait, rule)


def states(family: Family, ring: Ring, *, rotations: bool = True) -> Iterator[State]:
    """Every state of every car count; with ``rotations=False`` one per class of rotations by whole blocks
    (which map the ring onto itself, so the lift, the checks and the step commute with them)."""
    per_site = [(EMPTY, *family.cells(x % family.period)) for x in range(ring.sites)]
    shifts = range(family.period, ring.sites, family.period)
    for cells in itertools.product(*per_site):
        if rotations or all(cells <= cells[s:] + cells[:s] for s in shifts):
            yield State(tuple(cells))


def window(walk: tuple[Symbol, ...], start: int, width: int) -> list[Symbol]:
    return [walk[(start + i) % len(walk)] for i in range(width)]


def consistent_lifts(family: Family, cells: tuple[int, ...]) -> list[tuple[Symbol, ...]]:
    """Every symbol sequence over ``cells`` consistent at every site: backtracking over the relation,
    each site's check made as soon as its whole window is chosen."""
    n, width = len(cells), CHECK_WIDTH(family)
    options = [[s for s in symbols(family, x % family.period) if s[0] == c] for x, c in enumerate(cells)]
    order = [0, *range(n - 1, 0, -1)]
    chosen: list[Symbol | None] = [None] * n
    found: list[tuple[Symbol, ...]] = []
    reads = [{(x + i) % n for i in range(width)} for x in range(n)]

    def go(depth: int, checked: frozenset[int]) -> None:
        ready = {x for x in range(n) if x not in checked and all(chosen[y] is not None for y in reads[x])}
        for x in ready:
            w = [chosen[(x + i) % n] for i in range(width)]
            if not consistent(family, x % family.period, w):  # type: ignore[arg-type]
                return
        checked = checked | ready
        if depth == n:
            found.append(tuple(chosen))  # type: ignore[arg-type]
            return
        x = order[depth]
        for s in options[x]:
            chosen[x] = s
            go(depth + 1, checked)
        chosen[x] = None

    go(0, frozenset())
    return found


def cases(max_sites: int) -> Iterator[tuple[Family, int]]:
    for family in families():
        for blocks in range(1, max_sites // family.period + 1):
            yield family, blocks


def case_id(case: tuple[Family, int]) -> str:
    f, k = case
    return f"L{f.spacing}-V{f.vmax}-t{f.t_wait}-{f.rule}-K{k}"


FAST = list(cases(5))
SLOW = [c for c in cases(10) if c not in FAST]


def check_ring(family: Family, blocks: int, *, rotations: bool = True) -> int:
    ring = family.ring(blocks)
    vmax, n = family.vmax, ring.sites
    checked = 0
    for x in states(family, ring, rotations=rotations):
        walk = lift(ring, x)
        assert all(consistent(family, j % family.period, window(walk, j, CHECK_WIDTH(family))) for j in range(n))
        assert is_true_lift_walk(walk)
        true_lifts = [w for w in consistent_lifts(family, x.cells) if is_true_lift_walk(w)]
        assert true_lifts == [walk]
        y = step(ring, x).state
        image = [image_cell(family, j % family.period, window(walk, j - IMAGE_REACH(family), vmax + 1))
                 for j in range(n)]
        assert tuple(image) == y.cells, (x, y)
        checked += 1
    return checked


@pytest.mark.parametrize("case", FAST, ids=case_id)
def test_lift_is_the_unique_consistent_true_lift_and_reproduces_step(case: tuple[Family, int]) -> None:
    assert check_ring(*case) > 0


@pytest.mark.slow
@pytest.mark.parametrize("case", SLOW, ids=case_id)
def test_lift_on_rings_up_to_ten_sites(case: tuple[Family, int]) -> None:
    assert check_ring(*case, rotations=False) > 0


@pytest.mark.parametrize("family", [Family(s, v, 0) for s in (1, 2, None) for v in (1, 2)], ids=str)
def test_the_full_ring_spurious_lifts_are_the_constant_speeds(family: Family) -> None:
    """On a full ring of rule tollbooth without waiting cars, every constant d up to the least cap is
    consistent; only d = 0 is a true lift."""
    ring = family.ring(3)
    cells = (0,) * ring.sites
    lifts = consistent_lifts(family, cells)
    least = min(family.cap(x % family.period) for x in range(ring.sites))
    assert sorted(lifts) == sorted(tuple((0, d) for _ in cells) for d in range(least + 1))
    assert [w for w in lifts if is_true_lift_walk(w)] == [lift(ring, State(cells))]


def test_symbols_cover_every_lifted_site() -> None:
    f = Family(3, 2, 2)
    assert symbols(f, 0) == ((EMPTY, 0), (0, 0), (0, 1), (0, 2), (1, 0), (2, 0))
    assert symbols(f, 2) == ((EMPTY, 0), (0, 0), (0, 1))  # cap 1 in front of a booth


def test_family_rings_are_the_uniform_rings() -> None:
    assert Family(3, 2, 1).ring(4) == Ring.uniform(12, 4, 2, 1)
    assert Family(None, 2, 1, "fi").ring(5) == Ring(5, (), 2, 1, "fi")
    assert Family.from_dict(Family(None, 1, 0).to_dict()) == Family(None, 1, 0)
