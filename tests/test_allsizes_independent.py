"""Proofs for every ring size against a simulator written from docs/model.md alone.

Nothing here imports the package's step, rules or pattern matching: the rule is re-implemented on plain
tuples of cells (``-1`` empty, else the car's wait), patterns are matched by a separate reader, and the
expected sets of ring sizes come from stepping every state of every small ring with that simulator.
"""

from __future__ import annotations

import itertools
import re
from fractions import Fraction

import pytest

from recurrence.allsizes.image import prove_image
from recurrence.allsizes.lifted import Family
from recurrence.allsizes.recurrent import prove_recurrent

EMPTY = -1
Cells = tuple[int, ...]


def ring_of(spacing: int | None, blocks: int) -> tuple[int, frozenset[int]]:
    if spacing is None:
        return blocks, frozenset()
    return blocks * spacing, frozenset(range(0, blocks * spacing, spacing))


def plain_step(n: int, booths: frozenset[int], vmax: int, t_wait: int, rule: str, cells: Cells) -> Cells:
    """One step of T as docs/model.md states it: leaders first, followers from each leader backwards."""
    cars = [x for x in range(n) if cells[x] != EMPTY]
    if len(cars) in (0, n):
        return tuple(max(c - 1, 0) if x in booths and c > 0 else c for x, c in enumerate(cells))

    def booth_ahead(x: int) -> int:
        return next((k for k in range(1, n + 1) if (x + k) % n in booths), 10**9)

    def gap(x: int) -> int:
        return next(g for g in range(n) if cells[(x + 1 + g) % n] != EMPTY)

    speed: dict[int, int] = {}

    def v(x: int) -> int:
        if x not in speed:
            if x in booths and cells[x] > 0:
                speed[x] = 0
            elif gap(x) >= 1:
                speed[x] = min(vmax, gap(x), booth_ahead(x))
            else:
                speed[x] = 0 if rule == "fi" else min(v((x + 1) % n), booth_ahead(x))
        return speed[x]

    for x in cars:  # leaders first, so the followers' recursion is short
        if gap(x) >= 1:
            v(x)
    out = [EMPTY] * n
    for x in cars:
        y = (x + v(x)) % n
        assert out[y] == EMPTY
        out[y] = (t_wait if y in booths else 0) if v(x) > 0 else (max(cells[x] - 1, 0) if x in booths else 0)
    return tuple(out)


_TOKEN = re.compile(r"(~?)([01*])|\[(0|\*|1(?::([0-9]+|\+|\*))?)\]")


def read_pattern(text: str) -> list[tuple[bool | None, bool | None, object]]:
    """(occupied, booth, wait) per position; wait None (any), an int, or '+' (waiting)."""
    out: list[tuple[bool | None, bool | None, object]] = []
    for m in _TOKEN.finditer(text):
        if m.group(2) is not None:
            out.append((None if m.group(2) == "*" else m.group(2) == "1", False if m.group(1) else None, None))
        elif m.group(3) == "0":
            out.append((False, True, None))
        elif m.group(3) == "*":
            out.append((None, True, None))
        elif m.group(4) is None:
            out.append((True, True, 0))
        else:
            w = m.group(4)
            out.append((True, True, None if w == "*" else w if w == "+" else int(w)))
    return out


def shows(pattern: str, n: int, booths: frozenset[int], cells: Cells) -> bool:
    """Whether the pattern is anchored at some site (indices round the ring)."""
    tests = read_pattern(pattern)

    def ok(test: tuple[bool | None, bool | None, object], x: int) -> bool:
        occ, booth, wait = test
        c = cells[x]
        return ((booth is None or (x in booths) == booth) and (occ is None or (c != EMPTY) == occ)
                and (wait is None or (c > 0 if wait == "+" else c == wait)))

    return any(all(ok(t, (a + j) % n) for j, t in enumerate(tests)) for a in range(n))


def every_state(n: int, booths: frozenset[int], t_wait: int) -> list[Cells]:
    return list(itertools.product(*[(EMPTY, *range(t_wait + 1)) if x in booths else (EMPTY, 0) for x in range(n)]))


def plain_occurs(family: Family, pattern: str, steps: int, blocks: int) -> bool:
    n, booths = ring_of(family.spacing, blocks)
    states = set(every_state(n, booths, family.t_wait))
    for _ in range(steps):
        states = {plain_step(n, booths, family.vmax, family.t_wait, family.rule, x) for x in states}
    return any(shows(pattern, n, booths, x) for x in states)


IMAGE_CASES = [
    (Family(None, 1, 0, "fi"), "1100", 1, 12),     # rule 184: never in T(S)
    (Family(None, 1, 0, "fi"), "1010", 1, 12),     # {2} ∪ {K >= 4}: on 3 sites the window contradicts itself
    (Family(None, 1, 0, "fi"), "10101010", 1, 12),  # {2, 4, 6} ∪ {K >= 8}
    pytest.param(Family(None, 2, 0), "100100100", 1, 11, marks=pytest.mark.slow),  # {3, 6} ∪ {K >= 9}
    (Family(2, 2, 1), "[1]01", 2, 8),              # Lemma 2's key step: every K
    (Family(1, 2, 2, "fi"), "[1:2][1:2]", 1, 6),   # two arrivals side by side: not without the green wave
]


@pytest.mark.parametrize(("family", "pattern", "steps", "sites"), IMAGE_CASES)
def test_image_sets_equal_the_plain_simulator(family: Family, pattern: str, steps: int, sites: int) -> None:
    proof = prove_image(family, [pattern], steps)
    for blocks in range(1, sites // family.period + 1):
        assert (blocks in proof.occurs_for) == plain_occurs(family, pattern, steps, blocks), blocks
    if proof.witness is not None:
        ring, x = proof.witness.ring, proof.witness.state
        assert x is not None
        n, booths = ring.sites, frozenset(ring.booths)
        y = tuple(x.cells)
        for _ in range(steps):
            y = plain_step(n, booths, family.vmax, family.t_wait, family.rule, y)
        assert shows(pattern, n, booths, y)


def recurrent_states(family: Family, blocks: int) -> tuple[int, frozenset[int], set[Cells]]:
    """Every state on a cycle, by following every state until its path closes."""
    n, booths = ring_of(family.spacing, blocks)
    states = every_state(n, booths, family.t_wait)
    nxt = {x: plain_step(n, booths, family.vmax, family.t_wait, family.rule, x) for x in states}
    owner: dict[Cells, Cells] = {}
    cycles: set[Cells] = set()
    for s in states:
        x = s
        while x not in owner:
            owner[x] = s
            x = nxt[x]
        if owner[x] == s:
            y = x
            while y not in cycles:
                cycles.add(y)
                y = nxt[y]
    return n, booths, cycles


def potential(phi: dict[str, Fraction], spacing: int | None, window: int, n: int, booths: frozenset[int],
              cells: Cells) -> Fraction:
    def token(x: int) -> str:
        c = cells[x]
        if x in booths:
            return "[0]" if c == EMPTY else "[1]" if c == 0 else f"[1:{c}]"
        return "0" if c == EMPTY else "1"

    period = spacing or 1
    return sum((phi.get(f"{i % period}|" + "".join(token((i + j) % n) for j in range(window)), Fraction(0))
                for i in range(n)), Fraction(0))


CERT_CASES = [(Family(None, 1, 0, "fi"), "1100", 10), (Family(2, 2, 1), "[1]10", 8), (Family(3, 2, 0), "10[0]", 9),
              pytest.param(Family(None, 1, 0, "fi"), "1100", 14, marks=pytest.mark.slow),
              pytest.param(Family(2, 2, 1), "[1]10", 12, marks=pytest.mark.slow)]


@pytest.mark.parametrize(("family", "pattern", "sites"), CERT_CASES)
def test_certificates_hold_on_the_plain_simulator(family: Family, pattern: str, sites: int) -> None:
    """Each certificate found: Delta Phi <= 0 on every state, <= -1 where the pattern occurs (no density
    restriction, and the pattern is never at every site), and no recurrent state shows the pattern."""
    proof = prove_recurrent(family, [pattern])
    assert proof.status == "proved" and proof.certificate is not None
    data = proof.certificate.to_dict()
    phi = {k: Fraction(v) for k, v in data["phi"].items()}
    for blocks in range(1, sites // family.period + 1):
        n, booths, cycles = recurrent_states(family, blocks)
        for x in every_state(n, booths, family.t_wait):
            y = plain_step(n, booths, family.vmax, family.t_wait, family.rule, x)
            delta = (potential(phi, family.spacing, data["window"], n, booths, y)
                     - potential(phi, family.spacing, data["window"], n, booths, x))
            assert delta <= (-1 if shows(pattern, n, booths, x) else 0), x
        assert not any(shows(pattern, n, booths, x) for x in cycles)


def test_the_plain_simulator_replays_the_worked_examples() -> None:
    """docs/model.md's two worked examples, so that the simulator above is itself checked."""
    booths = frozenset({7})
    x = (0, 0, EMPTY, EMPTY, 0, EMPTY, 0, 0, EMPTY, EMPTY)
    assert plain_step(10, booths, 2, 0, "tollbooth", x) == (EMPTY, EMPTY, 0, 0, EMPTY, 0, EMPTY, 0, EMPTY, 0)
    booths = frozenset({0, 6})
    y: Cells = (EMPTY, EMPTY, 0, 0, 0, EMPTY, 1, EMPTY, EMPTY, 0, EMPTY, 0)
    seen = []
    for _ in range(5):
        y = plain_step(12, booths, 3, 2, "tollbooth", y)
        seen.append(y)
    assert seen[4] == seen[1] and seen[1] != seen[2] != seen[3]
    assert seen[0] == (2, EMPTY, EMPTY, 0, 0, 0, 0, EMPTY, EMPTY, EMPTY, 0, EMPTY)
