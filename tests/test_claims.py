"""Tests of recurrence.claims: hand-made states, and the vectorized predicates against naive ones."""

from __future__ import annotations

import pathlib
from fractions import Fraction

import pytest

from recurrence.batch import booth_caps
from recurrence.claims import CLAIMS, Claim, claim
from recurrence.errors import ClaimError, ModelError
from recurrence.exploration import Sector, explore
from recurrence.indexing import StateIndex
from recurrence.model import Ring, State, parse_state
from recurrence.orbits import analyze_orbit
from recurrence.patterns import parse_pattern
from recurrence.records import Witness
from recurrence.rules import step
from recurrence.theorem import mean_speed, regime

# --- naive, state-by-state versions of the terms of docs/model.md ------------------------------


def _waiting(ring: Ring, s: State, x: int) -> bool:
    return x in ring.booth_set and s.cells[x] > 0


def naive_blocked(ring: Ring, s: State) -> list[int]:
    speeds = step(ring, s).speeds
    caps = booth_caps(ring)
    return [x for x, v in zip(s.cars, speeds, strict=True) if not _waiting(ring, s, x) and v < caps[x]]


def naive_blocker(ring: Ring, s: State, x: int) -> int:
    n, y = ring.sites, (x + 1) % ring.sites
    for _ in range(n):  # through the car's own cluster
        if not s.occupied(y):
            break
        if _waiting(ring, s, y):
            return y
        y = (y + 1) % n
    else:
        return (x + 1) % n  # a full ring without waiting cars
    while not s.occupied(y):
        y = (y + 1) % n
    return y


def naive_cluster_on_booth(ring: Ring, s: State, y: int) -> bool:
    run, x = {y}, y
    while s.occupied(x - 1) and len(run) < ring.sites:
        x = (x - 1) % ring.sites
        run.add(x)
    x = y
    while s.occupied(x + 1) and len(run) < ring.sites:
        x = (x + 1) % ring.sites
        run.add(x)
    return bool(run & ring.booth_set)


def _departs(ring: Ring, s: State) -> dict[int, int]:
    moved = {x for x, v in zip(s.cars, step(ring, s).speeds, strict=True) if v > 0}
    return {b: int(b in moved) for b in ring.booths}


def naive_holds(name: str, ring: Ring, cars: int) -> bool:
    """Whether a claim holds on S(N, n), by orbits of every state and plain loops."""
    index = StateIndex(ring, cars)
    states = [index.unrank(i) for i in range(index.size)]
    orbits = [analyze_orbit(ring, s) for s in states]
    cycles = {o.cycle[0]: o for o in orbits}
    cycles = {frozenset(o.cycle): o for o in cycles.values()}
    recurrent = [s for c in cycles for s in c]
    rho, d = Fraction(cars, ring.sites), ring.booth_density
    want = mean_speed(rho, ring.vmax, ring.t_wait, d)
    nxt = {s: step(ring, s).state for s in recurrent}
    if name == "theorem1":
        return all(o.mean_speed == want for o in cycles.values())
    if name == "theorem1_ensemble":
        return sum((o.mean_speed for o in orbits), Fraction(0)) / len(orbits) == want  # type: ignore[misc]
    if name == "prop1":
        return not any(naive_blocked(ring, s) for s in recurrent)
    if name == "lemma2":
        return all(naive_cluster_on_booth(ring, s, naive_blocker(ring, s, x))
                   for s in recurrent for x in naive_blocked(ring, s))
    if name == "lemma2_key_step":
        pat = parse_pattern("[1]01")
        twice = {step(ring, step(ring, s).state).state for s in states}
        return not any(pat.matches(ring, s, x) for s in twice for x in range(ring.sites))
    if name == "lemma3":
        ok = True
        if rho <= Fraction(1, 2):
            ok &= not any(s.occupied(x) and s.occupied(x + 1) for s in recurrent for x in range(ring.sites))
        if rho >= Fraction(1, 2):
            ok &= not any(not s.occupied(x) and not s.occupied(x + 1)
                          for s in recurrent for x in range(ring.sites))
        return ok
    if name == "prop2":
        second = regime(rho, ring.vmax, ring.t_wait, d).index == 2
        for s in recurrent:
            speed = dict(zip(s.cars, step(ring, s).speeds, strict=True))
            later = dict(zip(nxt[s].cars, step(ring, nxt[s]).speeds, strict=True))
            for x in naive_blocked(ring, s):
                b = naive_blocker(ring, s, x)
                moves = speed[b] > 0 or (not second and speed[b] == 0 and later[b] > 0)
                if b not in ring.booth_set or not moves:
                    return False
        return True
    if name == "prop3":
        return all(_departs(ring, s)[b] + _departs(ring, nxt[s])[b] == 1 for s in recurrent for b in ring.booths)
    if name == "prop4_queue":
        return all(any(s.occupied(b) and s.occupied(b - 1) and s.occupied(b - 2) for b in ring.booths)
                   for s in recurrent)
    if name == "prop4_flux":
        return all(sum(_departs(ring, s)[b] for s in c) * (ring.t_wait + 1) == len(c)
                   for c in cycles for b in ring.booths)
    raise AssertionError(name)


def _cases() -> list[tuple[str, Ring, int]]:
    out = []
    for sites in range(2, 8):
        for k in (k for k in range(1, sites + 1) if sites % k == 0):
            for vmax in (1, 2, 3):
                for t_wait in (0, 1, 2):
                    ring = Ring.uniform(sites, k, vmax, t_wait)
                    for cars in range(1, sites + 1):
                        if StateIndex(ring, cars).size > 400:
                            continue
                        for name, c in CLAIMS.items():
                            if c.level == "sector" and name != "arrangement" and c.applies(ring, cars):
                                out.append((name, ring, cars))
    return out


CASES = _cases()


@pytest.mark.parametrize("name", sorted({c[0] for c in CASES}))
def test_vectorized_claims_equal_naive(name: str) -> None:
    cases = [c for c in CASES if c[0] == name][::3]
    assert len(cases) >= 5
    verdicts = set()
    for _, ring, cars in cases:
        fast = CLAIMS[name].check(Sector.from_exploration(explore(ring, cars))) is None
        assert fast == naive_holds(name, ring, cars), (name, ring, cars)
        verdicts.add(fast)
    if name in ("lemma2", "lemma2_key_step", "lemma3", "prop4_queue"):
        assert verdicts == {True, False}  # both outcomes are exercised


# --- hand-made states ----------------------------------------------------------------------------

FIVE = Ring.uniform(5, 1, vmax=2, t_wait=1)


def _sector(ring: Ring, *cycles: list[str]) -> Sector:
    return Sector.from_cycles(ring, [[parse_state(ring, s) for s in c] for c in cycles])


def test_lemma2_fails_on_a_lone_car_blocking_a_booth_car() -> None:
    # [1]0101 -> [1:1]1010 -> [1]0101: the ready car at 0 has v = 1 < 2 because of the car at 2,
    # whose cluster {2} holds no booth
    sec = _sector(FIVE, ["[1]0101", "[1:1]1010"])
    w = CLAIMS["lemma2"].check(sec)
    assert w is not None and "blocker at site 2" in w.note
    assert CLAIMS["prop1"].check(sec) is not None


def test_lemma2_holds_when_the_blocker_waits_on_a_booth() -> None:
    ring = Ring(6, (2,), vmax=2, t_wait=1)
    sec = _sector(ring, ["01[1:1]000"])
    assert sec.blocked[:, 0].tolist() == [False, True, False, False, False, False]
    assert sec.blocker[1, 0] == 2 and CLAIMS["lemma2"].check(sec) is None


@pytest.mark.parametrize(("ring", "state", "holds"), [
    (Ring.uniform(10, 1, 2, 0), "[1]000010000", True),
    (FIVE, "[1]0101", False),
])
def test_prop1(ring: Ring, state: str, holds: bool) -> None:
    assert (CLAIMS["prop1"].check(_sector(ring, [state])) is None) == holds


@pytest.mark.parametrize(("state", "holds"), [("[1]1100", False), ("[1]1010", True)])
def test_lemma3_dense(state: str, holds: bool) -> None:
    ring = Ring.uniform(5, 1, vmax=2, t_wait=0)
    assert (CLAIMS["lemma3"].check(_sector(ring, [state])) is None) == holds


def test_lemma3_fails_when_every_site_is_a_booth() -> None:
    ring = Ring.uniform(4, 4, vmax=2, t_wait=0)
    orbit = analyze_orbit(ring, parse_state(ring, "[0][0][1][1]"))
    assert orbit.transient == 0  # recurrent: a cluster of two circulates
    w = CLAIMS["lemma3"].check(Sector.from_cycles(ring, [list(orbit.cycle)]))
    assert w is not None and "form a cluster" in w.note


@pytest.mark.parametrize(("state", "holds"), [("[1]01", False)])
def test_prop4_queue_small(state: str, holds: bool) -> None:
    ring = Ring.uniform(3, 1, vmax=1, t_wait=2)
    assert (CLAIMS["prop4_queue"].check(_sector(ring, [state])) is None) == holds


def test_prop4_queue_holds_with_a_queue() -> None:
    assert CLAIMS["prop4_queue"].check(_sector(FIVE, ["[1]0011"])) is None


def test_prop4_flux_and_prop3_on_cycles() -> None:
    example = Ring.uniform(12, 2, vmax=3, t_wait=2)
    cycle = analyze_orbit(example, parse_state(example, "[0]01110[1:1]00101")).cycle
    assert CLAIMS["prop4_flux"].check(Sector.from_cycles(example, [list(cycle)])) is None
    lone = Ring.uniform(4, 1, vmax=1, t_wait=1)
    orbit = analyze_orbit(lone, parse_state(lone, "[1]000"))
    sec = Sector.from_cycles(lone, [list(orbit.cycle)])
    assert orbit.period == 5 and CLAIMS["prop4_flux"].check(sec) is not None  # 1 car in 5 steps, not 1 in 2
    paper = Ring(10, (7,), vmax=2, t_wait=0)
    cyc = analyze_orbit(paper, parse_state(paper, "1100101[1]00")).cycle
    assert CLAIMS["prop3"].check(Sector.from_cycles(paper, [list(cyc)])) is None
    lone0 = Ring.uniform(4, 1, vmax=1, t_wait=0)
    cyc0 = analyze_orbit(lone0, parse_state(lone0, "[1]000")).cycle
    assert CLAIMS["prop3"].check(Sector.from_cycles(lone0, [list(cyc0)])) is not None


@pytest.mark.parametrize(("state", "holds"), [("001[1]0000", True), ("001[1:1]0000", False)])
def test_prop2_first_piece(state: str, holds: bool) -> None:
    ring = Ring(8, (3,), vmax=2, t_wait=1)  # one booth: uniform up to rotation; case (c)
    sec = _sector(ring, [state])
    assert regime(sec.density, 2, 1, ring.booth_density).name == "c2"
    assert (CLAIMS["prop2"].check(sec) is None) == holds


def test_claims_needing_the_whole_space_refuse_bare_cycles() -> None:
    with pytest.raises(ModelError, match="whole state space"):
        CLAIMS["lemma2_key_step"].check(_sector(FIVE, ["[1]0101"]))


def test_unknown_claim() -> None:
    with pytest.raises(ClaimError, match="unknown claim 'lemma9'"):
        claim("lemma9")


def test_continuity_holds_for_the_figure_parameters() -> None:
    for vmax, t_wait in ((3, 0), (3, 2), (4, 2)):
        assert CLAIMS["continuity"].check(Ring.uniform(10, 1, vmax, t_wait)) is None


def test_arrangement_holds_on_a_small_dense_ring() -> None:
    ring = Ring.uniform(8, 2, vmax=2, t_wait=1)
    assert CLAIMS["arrangement"].applies(ring, 7)
    assert CLAIMS["arrangement"].check(Sector.from_exploration(explore(ring, 7))) is None


# --- the checks can fail: the claims that held everywhere, against a deliberately wrong formula --


def test_theorem_checks_report_a_wrong_formula(monkeypatch: pytest.MonkeyPatch) -> None:
    ring = Ring.uniform(6, 2, vmax=2, t_wait=1)
    sec = Sector.from_exploration(explore(ring, 3))
    assert CLAIMS["theorem1"].check(sec) is None and CLAIMS["theorem1_ensemble"].check(sec) is None
    monkeypatch.setattr("recurrence.claims.mean_speed", lambda *a: Fraction(7, 5))
    for name in ("theorem1", "theorem1_ensemble"):
        w = CLAIMS[name].check(sec)
        assert w is not None and "Theorem 1 gives 7/5" in w.note and w.state is not None
    dense = Ring.uniform(8, 2, vmax=2, t_wait=1)
    w = CLAIMS["arrangement"].check(Sector.from_exploration(explore(dense, 7)))
    assert w is not None and not w.ring.is_uniform and "uniform booths give 7/5" in w.note


def test_continuity_reports_a_jump(monkeypatch: pytest.MonkeyPatch) -> None:
    jump = [("rho_a", Fraction(1, 5), Fraction(5, 2), Fraction(2))]
    monkeypatch.setattr("recurrence.claims.transition_limits", lambda *a: jump)
    w = CLAIMS["continuity"].check(Ring.uniform(10, 1, 3, 0))
    assert w is not None and w.cars is None and "rho_a = 1/5" in w.note


@pytest.mark.parametrize(("cars", "holds"), [(2, True), (3, False)])
def test_lemma2_key_step(cars: int, holds: bool) -> None:
    ring = Ring.uniform(5 if cars == 3 else 6, 1, vmax=2, t_wait=1)
    w = CLAIMS["lemma2_key_step"].check(Sector.from_exploration(explore(ring, cars)))
    assert (w is None) == holds
    if w is not None:
        assert w.state is not None and parse_pattern("[1]01").matches(ring, w.state, 0)


def test_a_claim_speaks_of_the_rules_it_declares() -> None:
    from recurrence.verify import Grid, verify

    def alone_moves_freely(sector: Sector) -> Witness | None:
        """One car on a ring without booths moves min(V_max, N - 1) under every rule."""
        if sector.cars == 1 and not sector.ring.booths:
            want = min(sector.ring.vmax, sector.ring.sites - 1)
            if any(v != want for v in sector.mean_speeds):
                return sector.witness(int(sector.cycle_starts[0]), "a lone car is slowed")
        return None

    fi_only = Claim("alone_fi", "q", "p", applies=lambda ring, cars: True, check=alone_moves_freely, rules=("fi",))
    paper = verify(Grid(max_sites=4, vmax=(1, 2), t_wait=(0,)), [fi_only])["alone_fi"]
    fi = verify(Grid(max_sites=4, vmax=(1, 2), t_wait=(0,), rule="fi"), [fi_only])["alone_fi"]
    assert (paper.status, paper.reason) == ("unchecked", "it speaks of rule fi; the grid's rings run rule tollbooth")
    assert fi.status == "held" and fi.total.checked > 0
    assert claim("theorem1").rules == ("tollbooth",)
    with pytest.raises(ClaimError, match="rules must be a non-empty tuple of rule names"):
        Claim("x", "q", "p", applies=fi_only.applies, check=fi_only.check, rules=("nagel",))


@pytest.mark.parametrize("path", [5, None, b"claims.py"])
def test_load_claims_refuses_what_is_not_a_file_name(path: object) -> None:
    from recurrence.claims import load_claims

    with pytest.raises(TypeError, match="path must be the file name of a claims file") as info:
        load_claims(path)  # type: ignore[arg-type]
    assert isinstance(info.value, ModelError)
# --- claims stated as patterns -------------------------------------------------------------------


def _form_holds(claim_: Claim, ring: Ring, cars: int) -> bool:
    """Whether every pattern form of the claim that speaks of this sector holds on it, by the exhaustive engine."""
    from recurrence.patterns import check_pattern

    exploration = explore(ring, cars)
    for form in claim_.patterns:
        if not form.admits(cars, ring.sites):
            continue
        for p in form.patterns:
            absent = check_pattern(exploration, p).absent_from
            if absent is None or (form.steps is not None and absent > form.steps):
                return False
    return True


PATTERN_RINGS = [Ring.uniform(k * spacing, k, vmax, t_wait)
                 for spacing in (1, 2, 3, 4) for k in range(1, 9 // spacing + 1)
                 for vmax in (2, 3) for t_wait in (0, 1)]


@pytest.mark.parametrize("name", [n for n, c in CLAIMS.items() if c.patterns])
def test_pattern_forms_say_what_the_check_says(name: str) -> None:
    """On every sector of every small uniform ring the claim applies to, its pattern forms hold exactly when
    its check finds no witness."""
    c = CLAIMS[name]
    checked = 0
    for ring in PATTERN_RINGS:
        for cars in range(ring.sites + 1):
            if not c.applies(ring, cars):
                continue
            held = c.check(Sector.from_exploration(explore(ring, cars))) is None
            assert held == _form_holds(c, ring, cars), (ring, cars)
            checked += 1
    assert checked > 20


def test_pattern_forms_are_declared() -> None:
    from recurrence.claims import PatternForm

    assert CLAIMS["lemma3"].patterns == (PatternForm(("11",), "<=1/2"), PatternForm(("00",), ">=1/2"))
    assert CLAIMS["lemma2_key_step"].patterns == (PatternForm(("[1]01",), steps=2),)
    with pytest.raises(ClaimError, match="patterns must be a tuple of PatternForm"):
        Claim("mine", "q", "p", applies=lambda ring, cars: True, check=lambda s: None, patterns=("11",))  # type: ignore[arg-type]


def test_a_claims_file_must_be_named_as_python(tmp_path: pathlib.Path) -> None:
    from recurrence.claims import load_claims

    data = tmp_path / "hostname"
    data.write_text("machine\n")  # run as Python it would raise NameError
    with pytest.raises(ClaimError, match=r"a claims file is Python code and its name ends in \.py, got .*hostname"):
        load_claims(data)
