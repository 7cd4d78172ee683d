"""Tests of recurrence.fingerprint: what changes a claim's fingerprint, and what does not."""

from __future__ import annotations

import subprocess
import sys
import types
from fractions import Fraction
from pathlib import Path

import pytest

from recurrence.claims import CLAIMS, Claim, load_claims
from recurrence.fingerprint import claim_fingerprint, code_digest, engine_digest


def _claim(check: object, applies: object = None) -> Claim:
    return Claim("c", "q", "p", applies or (lambda ring, cars: True), check)  # type: ignore[arg-type]


def test_fingerprints_are_stable_across_processes() -> None:
    script = ("from recurrence.claims import CLAIMS; from recurrence.fingerprint import claim_fingerprint; "
              "print(' '.join(claim_fingerprint(c) for c in CLAIMS.values()))")
    outs = {subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True,
                           env={"PYTHONHASHSEED": seed, "PATH": ""}).stdout for seed in ("1", "2")}
    assert outs == {" ".join(claim_fingerprint(c) for c in CLAIMS.values()) + "\n"}


def test_every_built_in_claim_has_its_own_fingerprint() -> None:
    assert len({claim_fingerprint(c) for c in CLAIMS.values()}) == len(CLAIMS)


def test_the_engine_enters_every_fingerprint(monkeypatch: pytest.MonkeyPatch) -> None:
    before = {n: claim_fingerprint(c) for n, c in CLAIMS.items()}
    monkeypatch.setattr("recurrence.fingerprint.engine_digest", lambda: "another rule")
    assert all(claim_fingerprint(c) != before[n] for n, c in CLAIMS.items())
    assert len(engine_digest()) == 64


def _helper(x: int) -> int:
    return x + 1


def _uses_helper(sector: object) -> None:
    _helper(1)
    return None


def test_a_helper_reached_by_name_enters_the_digest(monkeypatch: pytest.MonkeyPatch) -> None:
    before = code_digest(_uses_helper)
    monkeypatch.setitem(globals(), "_helper", lambda x: x + 2)
    assert code_digest(_uses_helper) != before


LIMIT = Fraction(1, 2)


def _uses_constant(sector: object) -> bool:
    return LIMIT > 0


def test_a_constant_reached_by_name_enters_the_digest(monkeypatch: pytest.MonkeyPatch) -> None:
    before = code_digest(_uses_constant)
    monkeypatch.setitem(globals(), "LIMIT", Fraction(1, 3))
    assert code_digest(_uses_constant) != before


def test_closures_and_defaults_enter_the_digest() -> None:
    def make(k: int) -> types.FunctionType:
        return lambda sector, j=0: k + j  # type: ignore[return-value]

    assert code_digest(make(1)) != code_digest(make(2))
    assert code_digest(make(1)) == code_digest(make(1))


def test_comments_docstrings_and_line_numbers_do_not(tmp_path: Path) -> None:
    body = ('from recurrence import Claim\n\ndef _check(sector):\n    """Doc."""\n    return None\n\n'
            'c = Claim("c", "q", "p", lambda ring, cars: True, _check)\n')
    (tmp_path / "a.py").write_text(body)
    (tmp_path / "b.py").write_text("\n\n# a comment\n" + body.replace('"""Doc."""', '"""Other words."""'))
    (tmp_path / "c.py").write_text(body.replace("return None", "return None if sector else None"))
    a, b, c = (claim_fingerprint(load_claims(tmp_path / f"{x}.py")[0]) for x in "abc")
    assert a == b != c


def test_library_functions_count_by_name_only() -> None:
    import math

    assert code_digest(_claim(math.sqrt).check) == code_digest(math.sqrt)
    assert code_digest(math.sqrt) != code_digest(math.floor)
