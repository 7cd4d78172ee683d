"""The certificate file format (strict, round trip) and the brute-force check with the reference step."""

from __future__ import annotations

import json
import os
from fractions import Fraction
from pathlib import Path
from typing import Any

import pytest

from recurrence.allsizes.certificate import (
    Certificate,
    Density,
    brute_force_check,
    key_text,
    parse_density,
    parse_key,
    read_certificate,
)
from recurrence.errors import CertificateError
from recurrence.model import EMPTY

# Rule 184 (rule fi, V_max = 1, no booths): the number of windows 1100 falls by at least one a step while
# there is one (the front car of the 11 always leaves into the 00), so it certifies that 1100 is never recurrent.
RULE184 = Certificate(None, 1, 0, "fi", ("1100",), None, 4, Fraction(0), (((0, (0, 0, EMPTY, EMPTY)), Fraction(1)),))
BOOTHS = Certificate(3, 2, 1, "tollbooth", ("[1]01", "11"), Density("<=", Fraction(1, 2)), 2, Fraction(3, 7),
                     (((0, (1, EMPTY)), Fraction(-5, 2)), ((2, (0, 0)), Fraction(1, 3))), count="runs")


@pytest.mark.parametrize("cert", [RULE184, BOOTHS])
def test_round_trip(cert: Certificate, tmp_path: Path) -> None:
    path = tmp_path / "c.json"
    path.write_text(cert.to_json())
    assert read_certificate(path) == cert
    assert Certificate.from_dict(json.loads(cert.to_json())) == cert


def test_key_spelling() -> None:
    assert BOOTHS.to_dict()["phi"] == {"0|[1:1]0": "-5/2", "2|1[1]": "1/3"}
    for key, _ in BOOTHS.phi:
        assert parse_key(3, 1, 2, key_text(3, key)) == key


def _tampered(change: str) -> str:
    d = BOOTHS.to_dict()
    exec(change, {"d": d})
    return json.dumps(d)


@pytest.mark.parametrize(("change", "words"), [
    ("d.pop('mu')", "missing: ['mu']"),
    ("d['extra'] = 1", "unexpected: ['extra']"),
    ("d['format'] = 'recurrence-certificate/2'", "format must be"),
    ("d['mu'] = '0.5'", "mu must be a fraction string"),
    ("d['mu'] = 0.5", "mu must be a fraction string"),
    ("d['mu'] = '1/0'", "mu must be a fraction string"),
    ("d['mu'] = '-1/2'", "must be >= 0"),
    ("d['mu'] = '1' + '0' * 30", "mu must be a fraction string"),
    ("d['window'] = 0", "window must be an integer"),
    ("d['window'] = '2'", "window must be an integer"),
    ("d['vmax'] = True", "vmax must be an integer"),
    ("d['spacing'] = 0", "spacing must be an integer"),
    ("d['rule'] = 'nagel'", "rule 'nagel'"),
    ("d['count'] = 'some'", "count must be"),
    ("d['density'] = '<=3/2'", "0 < p/q <= 1"),
    ("d['density'] = '=1/2'", "density '=1/2'"),
    ("d['density'] = '>=0'", "0 < p/q <= 1"),
    ("d['patterns'] = []", "non-empty list"),
    ("d['patterns'] = ['1x']", "cannot read the pattern"),
    ("d['phi'] = []", "phi must be an object"),
    ("d['phi']['3|00'] = '1'", "phase 0..2"),
    ("d['phi']['0|00'] = '1'", "site 1 is a booth"),
    ("d['phi']['1|[0]0'] = '1'", "site 1 is not a booth"),
    ("d['phi']['0|[1:2]0'] = '1'", "wait 2 is larger than t_wait = 1"),
    ("d['phi']['1|00[0]'] = '1'", "exactly 2 site tokens"),
    ("d['phi']['1|0'] = '1'", "exactly 2 site tokens"),
    ("d['phi']['1|0x'] = '1'", "cannot read the site token"),
    ("d['phi']['1|00'] = '0'", "is 0: list only the non-zero terms"),
    ("d['phi']['1|00'] = 'one'", "must be a fraction string"),
])
def test_tampered_files_are_one_line_errors(change: str, words: str) -> None:
    with pytest.raises(CertificateError) as info:
        Certificate.from_json(_tampered(change))
    message = str(info.value)
    assert words in message and "\n" not in message


@pytest.mark.parametrize("text", [RULE184.to_json()[:-20], "", "[]", '{"format": 1, "format": 1}', "nul"])
def test_truncated_or_not_an_object(text: str) -> None:
    with pytest.raises(CertificateError, match=r"JSON|object|twice"):
        Certificate.from_json(text)


def test_unreadable_file(tmp_path: Path) -> None:
    with pytest.raises(CertificateError, match="cannot read the certificate"):
        read_certificate(tmp_path / "missing.json")


@pytest.mark.parametrize(("text", "op", "rho"), [("<=1/2", "<=", Fraction(1, 2)), (" >= 1 ", ">=", Fraction(1))])
def test_density(text: str, op: str, rho: Fraction) -> None:
    assert parse_density(text) == Density(op, rho)  # type: ignore[arg-type]


def test_brute_force_accepts_the_rule184_certificate() -> None:
    r = brute_force_check(RULE184)
    assert r.valid and r.rings == 12 and r.states == sum(2**n for n in range(1, 13))


def test_brute_force_catches_half_the_potential() -> None:
    """Half of the rule 184 potential falls by only 1/2 where 1100 occurs: the first failing state is shown."""
    half = Certificate(None, 1, 0, "fi", ("1100",), None, 4, Fraction(0),
                       (((0, (0, 0, EMPTY, EMPTY)), Fraction(1, 2)),))
    r = brute_force_check(half)
    assert not r.valid and r.failure is not None
    assert r.failure.ring.sites == 4 and r.failure.note.startswith("Phi = 1/2, Phi(T x) = 0")


def test_brute_force_runs_need_the_density_to_exclude_everywhere() -> None:
    """Counting runs, a state of admitted density with the pattern at every site is itself a failure."""
    cert = Certificate(None, 1, 0, "fi", ("1",), Density(">=", Fraction(1, 2)), 1, Fraction(0), (), count="runs")
    r = brute_force_check(cert, 4)
    assert r.failure is not None and r.failure.state is not None and r.failure.state.n_cars == 1
    assert "at every site" in r.failure.note


def test_brute_force_refuses_too_many_states() -> None:
    big = Certificate(1, 2, 3, "tollbooth", ("11",), None, 1, Fraction(0), ())
    with pytest.raises(CertificateError, match="would step through"):
        brute_force_check(big, 12)


@pytest.mark.parametrize(("make", "words"), [
    (lambda p: p.write_text('{"format": "recurrence-certificate/1", "window": ' + "9" * 5000 + "}"),
     "a number too long to read"),
    (lambda p: os.mkfifo(p), "it is not a regular file"),
])
def test_a_certificate_file_that_cannot_be_read_sanely_is_one_line(tmp_path: Path, make: Any, words: str) -> None:
    from recurrence.allsizes.certificate import read_certificate
    from recurrence.errors import CertificateError

    path = tmp_path / "c.json"
    make(path)
    with pytest.raises(CertificateError, match=words):
        read_certificate(path)
