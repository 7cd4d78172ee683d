"""The conjecture on families of rings: Theorem 1 and Fukui–Ishibashi recovered blind, data that resists, the
held-out checks, the known formula read off piece by piece."""

from __future__ import annotations

import json
from fractions import Fraction as F

import pytest

import recurrence
from recurrence.conjecture.core import build_branch, conjecture
from recurrence.conjecture.data import DataPoint, Family, check_work, family_points, work
from recurrence.conjecture.fit import Mobius
from recurrence.conjecture.heldout import judge, probe_densities
from recurrence.conjecture.known import known_pieces
from recurrence.errors import MemoryLimitError, ModelError
from recurrence.exploration import explore
from recurrence.model import Ring


def pieces(c: recurrence.Conjecture, branch: int = 0) -> list[tuple[str, str]]:
    return [(p.interval_text(), p.function.text()) for p in c.branches[branch].pieces]


# (L, V_max, t_wait, largest ring): one family of each case of Theorem 1, each piece holding four densities
THEOREM_GRID = [(3, 2, 1, 12), (2, 1, 1, 12), (3, 3, 0, 18), (3, 3, 1, 18), (2, 2, 0, 12)]


@pytest.mark.parametrize(("spacing", "vmax", "t_wait", "sites"), THEOREM_GRID)
def test_theorem_1_recovered_blind(spacing: int, vmax: int, t_wait: int, sites: int) -> None:
    c = conjecture(spacing=spacing, vmax=vmax, t_wait=t_wait, max_sites=sites, held_out=False)
    (b,) = c.branches
    assert b.branch == "single" and b.found and b.exceptions == ()
    assert b.comparison.source == "Theorem 1" and b.comparison.verdict == "recovered exactly", b.comparison
    from recurrence.theorem import critical_densities

    inner = [p.upper for p in b.pieces[:-2]]  # the breakpoints below the jam
    assert set(inner) <= set(critical_densities(vmax, t_wait, F(1, spacing)).values()) | {F(1, 2)}


def test_theorem_1_case_c_pieces_written_out() -> None:
    c = conjecture(spacing=3, vmax=3, t_wait=1, max_sites=18, held_out=False)
    # C = 1, rho_c1 = 2/9, rho_c2 = 1/3, rho_c3 = 1/2 (docs/model.md), worked out by hand
    assert pieces(c) == [("(0, 2/9]", "3/2"), ("(2/9, 1/3]", "1/(3ρ)"), ("(1/3, 1/2]", "1"),
                         ("(1/2, 1)", "1/(2ρ)"), ("rho = 1", "0")]


@pytest.mark.parametrize("vmax", [1, 2, 3, 4])
def test_fi_without_booths_gives_fukui_ishibashi(vmax: int) -> None:
    c = conjecture(spacing=0, vmax=vmax, rule="fi", max_sites=12, held_out=False)
    knee = f"1/{vmax + 1}"
    assert pieces(c) == [(f"(0, {knee}]", str(vmax)), (f"({knee}, 1]", "(1 - ρ)/ρ")]
    assert c.branches[0].comparison.verdict == "recovered exactly"
    assert c.branches[0].comparison.source == "Fukui–Ishibashi"


def test_a_wrong_known_formula_would_be_told_apart() -> None:
    # the paper's rule without booths has no known formula here: said so, not compared with anything
    c = conjecture(spacing=0, vmax=2, max_sites=8, held_out=False)
    assert c.branches[0].comparison.verdict == "no known formula"
    assert c.branches[0].comparison.reason == "Theorem 1 needs booths"


def test_data_resisting_the_fit_is_reported_not_forced() -> None:
    # values 1/p of the primes: no four on one Möbius function
    primes = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31]
    data = [DataPoint(12, k, (F(1, p),), F(1, p), 1) for k, p in enumerate(primes, 1)]
    data.append(DataPoint(12, 12, (F(0),), F(0), 1))
    b = build_branch(Family(spacing=3, vmax=2, waits=(1,), rule="fi"), "single", data)
    assert not b.found
    assert len(b.exceptions) == len(primes) and all(e.kind == "exception" for e in b.exceptions)
    assert b.comparison.verdict == "no known formula"


def test_multistable_sectors_are_fitted_on_two_branches() -> None:
    low = [DataPoint(20, k, (F(1), F(2)) if k <= 10 else (F(10, k),), F(1), 2) for k in range(1, 20)]
    fam = Family(spacing=0, vmax=2, rule="fi")
    lowest, highest = build_branch(fam, "lowest", low), build_branch(fam, "highest", low)
    assert [(p.interval_text(), p.function.text()) for p in lowest.pieces] == [("(0, 1/2]", "1"),
                                                                              ("(1/2, 1)", "1/(2ρ)")]
    assert [p.function.text() for p in highest.pieces] == ["2", "1/(2ρ)"]
    assert [str(b) for b in highest.breakpoints] == ["(1/2, 11/20)"]  # 2 and 1/(2ρ) meet at 1/4, not between


def test_finite_size_exception_is_named_as_such() -> None:
    fam = Family(spacing=0, vmax=2, rule="fi")
    data = [DataPoint(n, k, (v := (F(2) if F(k, n) <= F(1, 3) else (1 - F(k, n)) / F(k, n)),), v, 1)
            for n in (6, 12) for k in range(1, n + 1)]
    data[1] = DataPoint(6, 2, (F(7, 4),), F(7, 4), 1)  # rho = 1/3 on the small ring off the formula
    b = build_branch(fam, "single", data)
    (e,) = b.exceptions
    assert (e.sites, e.cars, e.kind, e.formula) == (6, 2, "finite-size", F(2))


def test_data_points_are_those_of_the_engine() -> None:
    fam = Family(spacing=2, vmax=2, waits=(1,), rule="fi")
    pts = family_points(fam, 6)
    assert [(p.sites, p.cars) for p in pts] == [(n, k) for n in (2, 4, 6) for k in range(1, n + 1)]
    for p in pts:
        summary = explore(fam.ring(p.sites), p.cars, symmetry=False).summary()
        assert p.speeds == tuple(sorted({a.mean_speed for a in summary.attractors}))
        assert p.ensemble == summary.ensemble_mean_speed


def test_alternating_waits_family() -> None:
    fam = Family(spacing=2, vmax=2, waits=(1, 2))
    assert fam.sizes(12) == (4, 8, 12)
    assert fam.ring(8) == Ring(8, (0, 2, 4, 6), 2, (1, 2, 1, 2))
    assert known_pieces(fam) is None


@pytest.mark.parametrize(("kwargs", "words"), [
    ({"spacing": 0, "vmax": 2, "waits": (1, 2)}, "no per-booth waits"),
    ({"spacing": 3, "vmax": 2}, "needs a t_wait"),
    ({"spacing": -1, "vmax": 2, "waits": (1,)}, "spacing must be"),
    ({"spacing": 3, "vmax": 0, "waits": (1,)}, "vmax must be"),
    ({"spacing": 3, "vmax": 2, "waits": (1,), "rule": "nope"}, "rule"),
])
def test_families_not_well_defined(kwargs: dict[str, object], words: str) -> None:
    with pytest.raises(ModelError, match=words):
        Family(**kwargs)  # type: ignore[arg-type]


def test_a_run_beyond_memory_is_refused_with_the_estimate() -> None:
    fam = Family(spacing=3, vmax=2, waits=(1,))
    with pytest.raises(MemoryLimitError, match=r"needs about .* of memory; the limit is"):
        check_work(fam, fam.sizes(24), 2**20)
    # one booth on 3 sites, no rotation: the states themselves, 2 + 2 for n = 1, 2 * 2 + 1 for n = 2, 2 for n = 3
    assert work(fam, (3,)) == 11


def test_held_out_verdicts() -> None:
    assert judge("single", (F(1),), F(1), exhaustive=True) == "agrees"
    assert judge("single", (F(1), F(2)), F(1), exhaustive=False) == "refutes"
    assert judge("lowest", (F(1, 2), F(1)), F(1, 2), exhaustive=False) == "agrees"
    assert judge("lowest", (F(1, 3),), F(1, 2), exhaustive=False) == "refutes"
    assert judge("highest", (F(1, 2),), F(1), exhaustive=False) == "not reached"
    assert judge("highest", (F(1, 2),), F(1), exhaustive=True) == "refutes"
    counts = probe_densities([(F(0), F(1, 4)), (F(1, 4), F(1, 2)), (F(1, 2), F(1))], 40)
    assert counts == (5, 9, 11, 15, 19, 21, 30)


def test_held_out_checks_confirm_theorem_1_on_larger_rings() -> None:
    c = conjecture(spacing=3, vmax=2, t_wait=1, max_sites=9, large_sites=60, samples=2)
    (b,) = c.branches
    assert c.held_out_sizes == (12,) and c.large_sites == 60
    assert all(ch.verdict == "agrees" for ch in b.checks), [ch for ch in b.checks if ch.verdict != "agrees"]
    assert [p.held_out for p in b.pieces] == ["confirmed on 2 rings", "confirmed on 2 rings", "confirmed on 1 ring"]
    assert {ch.cars for ch in b.checks if ch.source == "sampled"} == {15, 29, 31, 45}


def test_a_refuted_piece_names_ring_cars_and_value() -> None:
    from recurrence.conjecture.core import _with_checks
    from recurrence.conjecture.heldout import Check

    fam = Family(spacing=0, vmax=2, rule="fi")
    data = [DataPoint(12, k, (v := min(F(2), (1 - F(k, 12)) / F(k, 12)),), v, 1) for k in range(1, 13)]
    b = build_branch(fam, "single", data)
    bad = Check("single", "sampled", 999, 700, (F(1, 3),), F(299, 700), 1, "refutes", 4)
    good = Check("single", "exhaustive", 13, 2, (F(2),), F(2), 0, "agrees")
    checked = _with_checks(b, [bad, good], data)
    assert checked.pieces[0].held_out == "confirmed on 1 ring"
    assert checked.pieces[1].held_out.startswith("refuted: N = 999, n = 700 (sampled) has <V> 1/3, the formula 299/700")


def test_json_shape_and_exact_strings() -> None:
    c = conjecture(spacing=0, vmax=1, rule="fi", max_sites=8, held_out=False)
    d = json.loads(c.to_json())
    (b,) = d["branches"]
    assert b["branch"] == "single" and set(b) >= {"pieces", "points", "exceptions", "held_out"}
    first = b["pieces"][0]
    assert first["interval"] == ["0", "1/2"] and first["closed"] == [False, True]
    assert (first["a"], first["b"], first["c"], first["d"]) == ("1", "0", "1", "0")
    second = b["pieces"][1]
    assert (second["a"], second["b"], second["c"], second["d"]) == ("1", "-1", "0", "1")
    assert all(isinstance(p["value"], str) for p in b["points"])


def test_piecewise_and_latex_render_the_pieces() -> None:
    from recurrence.conjecture.record import latex, piecewise

    c = conjecture(spacing=3, vmax=2, t_wait=1, max_sites=12, held_out=False)
    pw = piecewise(c.branches[0])
    import sympy

    rho = sympy.Symbol("rho", positive=True)
    assert pw.subs(rho, sympy.Rational(1, 3)) == 1 and pw.subs(rho, sympy.Rational(3, 4)) == sympy.Rational(2, 3)
    assert pw.subs(rho, 1) == 0
    assert "\\frac{1}{2 \\rho}" in latex(c.branches[0])


def test_the_package_is_callable_whichever_import_came_first() -> None:
    import recurrence.conjecture.fit  # binds the subpackage on the root

    assert callable(recurrence.conjecture)
    c = recurrence.conjecture(spacing=0, vmax=1, rule="fi", max_sites=4, held_out=False)
    assert isinstance(c, recurrence.Conjecture)
    assert Mobius.constant(F(1)).text() == "1"


def test_comparison_names_the_piece_and_breakpoint_that_differ() -> None:
    from recurrence.conjecture.known import compare

    fam = Family(spacing=3, vmax=2, waits=(1,))  # Theorem 1 case (b): 1 up to 1/2, then 1/(2ρ), the jam
    one, half, zero = Mobius.constant(F(1)), Mobius.of(F(1), F(0), F(0), F(2)), Mobius.constant(F(0))
    densities = [F(k, 12) for k in range(1, 13)]
    right = [(F(0), F(1, 2), False, True, one), (F(1, 2), F(1), False, False, half), (F(1), F(1), True, True, zero)]
    assert compare(fam, right, densities, 0).verdict == "recovered exactly"
    moved = [(F(0), F(5, 12), False, True, one), (F(5, 12), F(1), False, False, half), right[2]]
    c = compare(fam, moved, densities, 0)
    assert c.verdict == "differs" and c.differences == ("breakpoint 1: 5/12 found, 1/2 known",)
    wrong = [right[0], (F(1, 2), F(1), False, False, Mobius.of(F(1), F(0), F(0), F(3))), right[2]]
    c = compare(fam, wrong, densities, 1)
    assert c.differences == ("piece 2, 1/(3ρ), is no known piece",
                             "the known piece 1/(2ρ) on (1/2, 1] was not found", "1 exception to the pieces")


@pytest.mark.parametrize(("spacing", "vmax", "t_wait"), [(2, 2, 0), (3, 2, 1), (4, 2, 1), (10, 4, 2), (1, 3, 2)])
def test_known_pieces_are_theorem_1_at_every_density(spacing: int, vmax: int, t_wait: int) -> None:
    from recurrence.theorem import mean_speed

    source, known = known_pieces(Family(spacing, vmax, (t_wait,)))  # type: ignore[misc]
    assert source == "Theorem 1"
    for k in range(1, 121):
        rho = F(k, 120)
        piece = next(p for p in known if (rho == 1 if p[0] == p[1] else p[0] < rho <= p[1] and not
                                          (rho == 1 and p[2](F(1)) != 0)))
        assert piece[2](rho) == mean_speed(rho, vmax, t_wait, F(1, spacing))


def test_a_density_no_piece_claims_is_reported_unclaimed() -> None:
    from recurrence.conjecture.heldout import exhaustive_checks

    def gap(rho: F) -> tuple[int, F] | None:
        return None if F(1, 3) < rho < F(2, 3) else (0, F(1))

    checks, _ = exhaustive_checks(Family(spacing=3, vmax=2, waits=(1,)), [6], {"single": gap})
    assert [(c.cars, c.verdict) for c in checks if c.verdict == "unclaimed"] == [(3, "unclaimed")]
    assert all(c.expected is None for c in checks if c.verdict == "unclaimed")
