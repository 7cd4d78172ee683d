"""Known truths for the certificates, each proof re-checked exactly, by brute force and against the
exhaustive engine, and the exact check tested against the brute force on random potentials."""

from __future__ import annotations

from fractions import Fraction

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from recurrence.allsizes.certificate import Certificate, Density, brute_force_check
from recurrence.allsizes.lifted import Family
from recurrence.allsizes.recurrent import check_certificate, prove_recurrent
from recurrence.allsizes.windows import all_keys
from recurrence.exploration import explore
from recurrence.model import format_state, parse_state
from recurrence.patterns import check_pattern
from recurrence.rules import step

RULE184 = Family(None, 1, 0, "fi")
SHIFT = Family(None, 1, 0, "tollbooth")


def _recurrent_somewhere(family: Family, pattern: str, sites: int = 10) -> tuple[int, int] | None:
    """The first (N, n) of the family with ``pattern`` in a recurrent state, by the exhaustive engine."""
    for blocks in range(1, sites // family.period + 1):
        ring = family.ring(blocks)
        if ring.sites <= len(pattern.replace("[", "").replace("]", "")):
            continue
        for n in range(ring.sites + 1):
            if check_pattern(explore(ring, n), pattern).absent_from is None:
                return ring.sites, n
    return None


@pytest.mark.parametrize(("family", "pattern", "window"), [(RULE184, "1100", 4), (RULE184, "0011", 2)])
def test_rule184_proofs(family: Family, pattern: str, window: int) -> None:
    proof = prove_recurrent(family, [pattern])
    assert proof.status == "proved" and proof.window == window and proof.occurs_for.is_empty()
    cert = proof.certificate
    assert isinstance(cert, Certificate)
    assert check_certificate(Certificate.from_json(cert.to_json())).valid
    assert brute_force_check(cert, 12).valid
    assert _recurrent_somewhere(family, pattern) is None


@pytest.mark.parametrize("pattern", ["11", "1100", "0", "101", "0011"])
def test_a_shift_proves_nothing(pattern: str) -> None:
    """Rule tollbooth, V_max = 1, no booths moves every car one site (a shift): every pattern is recurrent."""
    assert _recurrent_somewhere(SHIFT, pattern) is not None
    proof = prove_recurrent(SHIFT, [pattern], max_window=3)
    assert proof.status == "unknown" and proof.certificate is None and "infeasible" in proof.reason


@pytest.mark.parametrize("spacing", [1, 2, 3, 4])
@pytest.mark.parametrize("vmax", [2, 3])
@pytest.mark.parametrize(("pattern", "density", "other_side"), [("11", "<=1/2", ">"), ("00", ">=1/2", "<")])
def test_lemma3_is_out_of_reach(spacing: int, vmax: int, pattern: str, density: str, other_side: str) -> None:
    """Lemma 3 cannot be certified: mu = 0 is forced, and the pattern recurs on the other side of 1/2
    (pigeonhole: above 1/2 two cars are adjacent, below two empty sites are), so no potential exists."""
    family = Family(spacing, vmax, 0)
    found = _recurrent_somewhere(family, pattern, 8)
    assert found is not None
    sites, n = found
    if spacing > 1:  # with every site a booth the lemma itself fails (next test)
        assert (2 * n > sites) if other_side == ">" else (2 * n < sites)
    proof = prove_recurrent(family, [pattern], density=density, max_window=3 if vmax == 3 else 4)
    assert proof.status == "unknown" and proof.certificate is None


def test_lemma3_fails_with_every_site_a_booth() -> None:
    """The sweep's witness: with a booth on every site, [0][0][1][1] is recurrent at rho = 1/2."""
    ring = Family(1, 2, 0).ring(4)
    assert check_pattern(explore(ring, 2), "11").absent_from is None
    x = y = parse_state(ring, "[0][0][1][1]")
    for _ in range(4):  # every car moves one site a step: back after N = 4 steps
        y = step(ring, y).state
    assert y == x
    assert prove_recurrent(Family(1, 2, 0), ["11"], density="<=1/2").status == "unknown"


@pytest.mark.parametrize(("op", "state"), [("<=", "0000"), (">=", "1111")])
def test_mu_must_be_zero(op: str, state: str) -> None:
    """Any mu > 0 fails on the empty ring (for <=) or the full ring (for >=): fixed points with Delta Phi = 0."""
    cert = Certificate(None, 1, 0, "fi", ("1100",), Density(op, Fraction(1, 2)), 4, Fraction(1, 1000),  # type: ignore[arg-type]
                       (((0, (0, 0, -1, -1)), Fraction(1)),))
    r = brute_force_check(cert, 4)
    assert r.failure is not None and r.failure.state is not None
    assert format_state(r.failure.ring, r.failure.state) == state[:r.failure.ring.sites]
    assert not check_certificate(cert).valid


KEYS = list(all_keys(RULE184, 2))


@settings(max_examples=60, deadline=None)
@given(st.dictionaries(st.sampled_from(KEYS), st.integers(-3, 3).filter(bool), max_size=4),
       st.sampled_from(["0011", "11", "010"]), st.sampled_from(["all", "runs"]))
def test_exact_check_agrees_with_brute_force(phi: dict[tuple[int, tuple[int, ...]], int], pattern: str,
                                             count: str) -> None:
    """Valid exactly implies valid by brute force (soundness); a brute-force failure is an exact failure."""
    cert = Certificate(None, 1, 0, "fi", (pattern,), None, 2, Fraction(0),
                       tuple((k, Fraction(v)) for k, v in phi.items()), count=count)  # type: ignore[arg-type]
    assert check_certificate(cert).valid <= brute_force_check(cert, 8).valid


BOOTH_PROOFS = [
    (Family(2, 2, 1), "[1]10", 3),
    (Family(2, 2, 1), "01[1:+]", 2),
    (Family(2, 3, 1), "[1]10", 3),
    (Family(3, 2, 0), "10[0]", 3),
    (Family(2, 2, 2), "01[1:+]", 3),
]


@pytest.mark.parametrize(("family", "pattern", "window"), BOOTH_PROOFS)
@pytest.mark.parametrize("sites", [8, pytest.param(12, marks=pytest.mark.slow)])
def test_booth_patterns_proved(family: Family, pattern: str, window: int, sites: int) -> None:
    """Patterns with booth tokens never recurrent on any ring of the family: each proof checked exactly,
    by brute force on every ring N <= 12 (N <= 8 in the quick suite) and against the exhaustive engine."""
    proof = prove_recurrent(family, [pattern], max_window=window)
    assert proof.status == "proved" and proof.window == window
    cert = proof.certificate
    assert isinstance(cert, Certificate)
    assert check_certificate(Certificate.from_json(cert.to_json())).valid
    assert brute_force_check(cert, sites).valid
    assert _recurrent_somewhere(family, pattern, sites) is None
