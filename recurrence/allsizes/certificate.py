"""Certificates that a pattern never occurs in a recurrent state, and their brute-force check.

A certificate is a potential ``Φ(x) = Σ_i φ(phase_i, x_i … x_{i+m−1})`` over the plain cells of a ring
of a family (``K`` blocks of ``L`` sites with a booth on each block's first site, or no booths), a
density restriction ``ρ ≤ ρ*`` or ``ρ ≥ ρ*`` (or none) and a multiplier ``μ ≥ 0``.  It claims, on every
ring of the family and every state ``x`` of ``n`` cars on ``N`` sites,

- ``ΔΦ(x) = Φ(T x) − Φ(x) ≤ μ (n − ρ* N)`` (``μ (ρ* N − n)`` for ``ρ ≥ ρ*``; ``0`` without one), and
- ``ΔΦ(x) ≤ that − 1`` when one of the patterns occurs in ``x`` — with ``count = "runs"``, when one
  occurs at some site but not at every site; and then no state of a sector meeting the restriction
  has a pattern at every site.

``T`` conserves ``n``, so on a sector that meets the restriction ``ΔΦ ≤ 0`` everywhere and ``≤ −1``
where a pattern occurs: around a cycle of ``T`` the ``ΔΦ`` add up to ``0``, so each is ``0`` and no
recurrent state of the sector contains a pattern.

Why runs: with ``count = "all"`` the search asks ``ΔΦ ≤ −(number of occurrences)``, which no bounded
local potential can give where occurrences take quadratically long to die out (a cluster of ``k``
cars under rule 184 holds ``k − 1`` occurrences of ``11`` for about ``k`` steps); counting only the
first occurrence of each run of consecutive ones is enough, and a pattern at every site is a
periodic state that the density restriction must exclude.  The file format is documented in
``docs/certificates.md``; :func:`brute_force_check` checks the two inequalities with nothing but the
reference step :func:`recurrence.rules.step`, state by state, on every small ring.
"""

from __future__ import annotations

import json
import re
from collections.abc import Iterator
from dataclasses import dataclass, field
from fractions import Fraction
from itertools import product
from pathlib import Path
from typing import Any, Literal

from recurrence.density import Density, parse_density, parse_ratio
from recurrence.errors import CertificateError, ModelError
from recurrence.model import EMPTY, Ring, State
from recurrence.patterns import Pattern, parse_pattern
from recurrence.records import Witness
from recurrence.rules import RULES, step
from recurrence.validate import show

__all__ = [
    "FORMAT",
    "MAX_BRUTE_STATES",
    "MAX_CERTIFICATE_BYTES",
    "BruteForceCheck",
    "Certificate",
    "CertificateError",
    "Count",
    "Density",
    "brute_force_check",
    "key_text",
    "parse_density",
    "parse_key",
    "potential",
    "read_certificate",
]

FORMAT = "recurrence-certificate/1"
"""The value of the ``"format"`` key of every certificate file."""

MAX_BRUTE_STATES = 5_000_000
"""The most states :func:`brute_force_check` steps through; more is refused up front."""

MAX_WINDOW_DIGITS = 6
_SITE = re.compile(r"0|1|\[0\]|\[1\]|\[1:([1-9][0-9]{0,17})\]")
_KEYS = ("format", "spacing", "vmax", "t_wait", "rule", "patterns", "density", "window", "count", "mu", "phi")
_COUNTS = ("all", "runs")

Count = Literal["all", "runs"]
"""What a certificate counts: every occurrence of a pattern, or each run of consecutive occurrences once."""

Key = tuple[int, tuple[int, ...]]
"""A window of the potential: the phase of its first site and the cells of its ``m`` sites."""


def _period(spacing: int | None) -> int:
    return 1 if spacing is None else spacing


def _is_booth(spacing: int | None, phase: int) -> bool:
    return spacing is not None and phase % spacing == 0


def key_text(spacing: int | None, key: Key) -> str:
    """The ``"r|tokens"`` spelling of a window of the potential.

    >>> key_text(3, (1, (-1, -1, 1)))
    '1|00[1:1]'
    """
    r, cells = key
    tokens = []
    for j, c in enumerate(cells):
        if _is_booth(spacing, r + j):
            tokens.append("[0]" if c == EMPTY else ("[1]" if c == 0 else f"[1:{c}]"))
        else:
            tokens.append("0" if c == EMPTY else "1")
    return f"{r}|{''.join(tokens)}"


def parse_key(spacing: int | None, t_wait: int, window: int, text: str) -> Key:
    """Read ``"r|tokens"``: ``r`` in ``0 … L−1`` and exactly ``window`` tokens, bracketed on booths alone.

    >>> parse_key(3, 1, 3, "1|00[1:1]")
    (1, (-1, -1, 1))
    >>> parse_key(3, 1, 3, "0|000")
    Traceback (most recent call last):
    ...
    recurrence.errors.CertificateError: phi key '0|000': site 1 is a booth and must be bracketed
    """
    head, sep, body = text.partition("|")
    if not sep or re.fullmatch(r"0|[1-9][0-9]{0,5}", head) is None or int(head) >= _period(spacing):
        raise CertificateError(f"phi key {show(text)} must start with a phase 0..{_period(spacing) - 1} and '|'")
    r, pos = int(head), 0
    cells: list[int] = []
    while pos < len(body) and len(cells) <= window:
        m = _SITE.match(body, pos)
        if m is None:
            raise CertificateError(f"phi key {show(text)}: cannot read the site token at {body[pos:pos + 6]!r}")
        token, booth = m.group(0), _is_booth(spacing, r + len(cells))
        if token.startswith("[") != booth:
            what = "is a booth and must be bracketed" if booth else "is not a booth and must not be bracketed"
            raise CertificateError(f"phi key {show(text)}: site {len(cells) + 1} {what}")
        wait = int(m.group(1)) if m.group(1) else 0
        if wait > t_wait:
            raise CertificateError(f"phi key {show(text)}: wait {wait} is larger than t_wait = {t_wait}")
        cells.append(EMPTY if token in ("0", "[0]") else wait)
        pos = m.end()
    if len(cells) != window or pos != len(body):
        raise CertificateError(f"phi key {show(text)} must have exactly {window} site tokens")
    return r, tuple(cells)


@dataclass(frozen=True)
class Certificate:
    """A potential certifying that ``patterns`` never occur in a recurrent state (module docstring).

    Attributes
    ----------
    spacing, vmax, t_wait, rule
        The ring family: rings of ``K`` blocks of ``spacing`` sites, a booth on each block's first site
        (``spacing=None``: no booths, every ``N``), the same ``t_wait`` on every booth.
    patterns : tuple of str
        In the notation of :mod:`recurrence.patterns`.
    density : Density or None
    window : int
        ``m``, the sites each term of ``Φ`` reads.
    mu : Fraction
        The density multiplier ``μ ≥ 0`` (``0`` without a restriction).
    phi : tuple of (Key, Fraction)
        The non-zero terms, sorted by key; every other window weighs ``0``.
    count : {"all", "runs"}
        Whether the ``−1`` is asked wherever a pattern occurs, or only where it occurs but not at every
        site (module docstring).

    Examples
    --------
    >>> c = Certificate(None, 1, 0, "fi", ("1100",), None, 1, Fraction(0), (((0, (0,)), Fraction(1, 2)),))
    >>> Certificate.from_json(c.to_json()) == c
    True
    >>> c.to_dict()["phi"]
    {'0|1': '1/2'}
    """

    spacing: int | None
    vmax: int
    t_wait: int
    rule: str
    patterns: tuple[str, ...]
    density: Density | None
    window: int
    mu: Fraction
    phi: tuple[tuple[Key, Fraction], ...]
    count: Count = "all"
    weights: dict[Key, Fraction] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for key, value in self.phi:
            if value == 0 or len(key[1]) != self.window:
                raise CertificateError(f"phi term {key!r} must be non-zero and read {self.window} sites")
        if self.count not in _COUNTS:
            raise CertificateError(f"count must be 'all' or 'runs', got {show(self.count)}")
        if self.mu < 0 or (self.density is None and self.mu != 0):
            raise CertificateError(f"mu = {self.mu} must be >= 0, and 0 without a density restriction")
        object.__setattr__(self, "phi", tuple(sorted(self.phi)))
        object.__setattr__(self, "weights", dict(self.phi))

    @property
    def period(self) -> int:
        """``L``, or ``1`` without booths."""
        return _period(self.spacing)

    def ring(self, blocks: int) -> Ring:
        """The ring of ``blocks`` blocks of the family."""
        if self.spacing is None:
            return Ring(blocks, (), self.vmax, self.t_wait, self.rule)
        return Ring.uniform(blocks * self.spacing, blocks, self.vmax, self.t_wait, self.rule)

    def parsed_patterns(self) -> tuple[Pattern, ...]:
        """The patterns, parsed."""
        return tuple(parse_pattern(p) for p in self.patterns)

    def to_dict(self) -> dict[str, Any]:
        """The JSON-ready form of the file (every number exact: ``"p/q"`` strings)."""
        return {"format": FORMAT, "spacing": self.spacing, "vmax": self.vmax, "t_wait": self.t_wait,
                "rule": self.rule, "patterns": list(self.patterns),
                "density": None if self.density is None else str(self.density), "window": self.window,
                "count": self.count, "mu": str(self.mu),
                "phi": {key_text(self.spacing, k): str(v) for k, v in self.phi}}

    def to_json(self) -> str:
        """The certificate file's text."""
        return json.dumps(self.to_dict(), indent=1) + "\n"

    @classmethod
    def from_json(cls, text: str) -> Certificate:
        """Read a certificate file's text strictly; :class:`CertificateError` (one line) on any problem."""
        try:
            data = json.loads(text, object_pairs_hook=_unique)
        except (json.JSONDecodeError, RecursionError) as exc:
            raise CertificateError(f"the certificate is not valid JSON ({getattr(exc, 'msg', exc)})") from None
        except ValueError as exc:  # an integer of more digits than Python converts
            raise CertificateError(f"the certificate holds a number too long to read ({exc})") from None
        return cls.from_dict(data)

    @classmethod
    def from_dict(cls, data: object) -> Certificate:
        """The inverse of :meth:`to_dict`, checking every key and value."""
        if not isinstance(data, dict):
            raise CertificateError("the certificate must be a JSON object")
        if set(data) != set(_KEYS):
            missing, extra = sorted(set(_KEYS) - set(data)), sorted(set(data) - set(_KEYS))
            raise CertificateError(f"the certificate's keys are wrong (missing: {missing or 'none'}, "
                                   f"unexpected: {extra or 'none'})")
        if data["format"] != FORMAT:
            raise CertificateError(f"the certificate's format must be {FORMAT!r}, got {show(data['format'])}")
        spacing, vmax, t_wait, window = (_int(data, k, low) for k, low in
                                         (("spacing", 1), ("vmax", 1), ("t_wait", 0), ("window", 1)))
        if vmax is None or t_wait is None or window is None:
            raise CertificateError("the certificate's vmax, t_wait and window must be integers")
        if data["count"] not in _COUNTS:
            raise CertificateError(f"the certificate's count must be 'all' or 'runs', got {show(data['count'])}")
        if data["rule"] not in RULES:
            raise CertificateError(f"the certificate's rule {show(data['rule'])} is not one of {sorted(RULES)}")
        return cls(spacing, vmax, t_wait, data["rule"], _patterns(data["patterns"]),
                   None if data["density"] is None else _density(data["density"]), window,
                   _value(data["mu"], "mu"), _phi(data["phi"], spacing, t_wait, window), count=data["count"])


def _density(text: str) -> Density:
    try:
        return parse_density(text)
    except ModelError as exc:
        raise CertificateError(str(exc)) from None


def _unique(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    """A JSON object that names no key twice (a repeated key would silently hide a value)."""
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise CertificateError(f"the certificate names the key {show(key)} twice")
        out[key] = value
    return out


def _int(data: dict[str, Any], key: str, low: int) -> int | None:
    value = data[key]
    if value is None and key == "spacing":
        return None
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value < 10**MAX_WINDOW_DIGITS:
        raise CertificateError(f"the certificate's {key} must be an integer from {low} to 999999, got {show(value)}")
    return value


def _value(text: object, what: str) -> Fraction:
    value = parse_ratio(text)
    if value is None:
        raise CertificateError(f"the certificate's {what} must be a fraction string \"p/q\", got {show(text)}")
    return value


def _patterns(value: object) -> tuple[str, ...]:
    if not isinstance(value, list) or not value or not all(isinstance(p, str) for p in value):
        raise CertificateError("the certificate's patterns must be a non-empty list of strings")
    for p in value:
        try:
            parse_pattern(p)
        except ModelError as exc:
            raise CertificateError(f"the certificate's pattern {show(p)}: {exc}") from None
    return tuple(value)


def _phi(value: object, spacing: int | None, t_wait: int, window: int) -> tuple[tuple[Key, Fraction], ...]:
    if not isinstance(value, dict):
        raise CertificateError("the certificate's phi must be an object from \"r|tokens\" to \"p/q\"")
    out: dict[Key, Fraction] = {}
    for text, v in value.items():
        key = parse_key(spacing, t_wait, window, text)
        weight = _value(v, f"phi[{text!r}]")
        if weight == 0:
            raise CertificateError(f"phi[{text!r}] is 0: list only the non-zero terms")
        out[key] = weight
    return tuple(out.items())


MAX_CERTIFICATE_BYTES = 64 * 2**20
"""The largest certificate file read (a window graph's every key, written out, is far below it)."""


def read_certificate(path: str | Path) -> Certificate:
    """Read a certificate file; one-line :class:`CertificateError` if it cannot be read or is malformed.

    >>> import os, tempfile
    >>> p = os.path.join(tempfile.mkdtemp(), "c.json")
    >>> _ = open(p, "w").write('{"format": "recurrence-certificate/1"')
    >>> read_certificate(p)
    Traceback (most recent call last):
    ...
    recurrence.errors.CertificateError: the certificate is not valid JSON (Expecting ',' delimiter)
    """
    try:
        file = Path(path)
        if not file.is_file():
            raise CertificateError(f"cannot read the certificate {path}: it is not a regular file")
        with open(file, "rb") as f:
            data = f.read(MAX_CERTIFICATE_BYTES + 1)
        if len(data) > MAX_CERTIFICATE_BYTES:
            raise CertificateError(f"cannot read the certificate {path}: it is larger than "
                                   f"{MAX_CERTIFICATE_BYTES:,} bytes")
        text = data.decode("utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise CertificateError(f"cannot read the certificate {path}: {getattr(exc, 'strerror', None) or exc}") from None
    return Certificate.from_json(text)


# --- the brute-force check: nothing but the reference step --------------------------------------


def potential(cert: Certificate, ring: Ring, state: State) -> Fraction:
    """``Φ(x)``: the sum over every site ``i`` of ``φ(i mod L, x_i … x_{i+m−1})`` (indices modulo ``N``).

    >>> c = Certificate(None, 1, 0, "fi", ("11",), None, 2, Fraction(0), (((0, (0, 0)), Fraction(1)),))
    >>> ring = c.ring(4)
    >>> potential(c, ring, State((0, 0, 0, -1)))
    Fraction(2, 1)
    """
    n, m, p, w = ring.sites, cert.window, cert.period, cert.weights
    cells = state.cells
    return sum((w.get((i % p, tuple(cells[(i + j) % n] for j in range(m))), Fraction(0)) for i in range(n)),
               Fraction(0))


@dataclass(frozen=True)
class BruteForceCheck:
    """What :func:`brute_force_check` found: rings and states checked, and the first failure if any."""

    rings: int
    states: int
    failure: Witness | None

    @property
    def valid(self) -> bool:
        """Whether every state checked met both inequalities (and at least one state was checked)."""
        return self.failure is None and self.states > 0

    def to_dict(self) -> dict[str, Any]:
        """Counts and the failure's witness record."""
        return {"rings": self.rings, "states": self.states,
                "failure": None if self.failure is None else self.failure.to_dict()}

    def to_json(self) -> str:
        """:meth:`to_dict` as JSON text."""
        return json.dumps(self.to_dict())


def _states(ring: Ring) -> Iterator[State]:
    """Every state of the ring: each site empty or a car, each booth car with every wait."""
    choices = [(EMPTY, *range(ring.wait_at(x) + 1)) if x in ring.booth_set else (EMPTY, 0)
               for x in range(ring.sites)]
    for cells in product(*choices):
        yield State(cells)


def _state_count(ring: Ring) -> int:
    count = 1
    for x in range(ring.sites):
        count *= ring.wait_at(x) + 2 if x in ring.booth_set else 2
    return count


def brute_force_check(cert: Certificate, max_sites: int = 12) -> BruteForceCheck:
    """Check the certificate's inequalities on every state of every ring of its family with ``N ≤ max_sites``.

    Independent of any graph and any linear program: ``Φ`` is summed site by site and ``T`` is
    :func:`recurrence.rules.step`.  The bound is ``μ (n − ρ* N)`` (``μ (ρ* N − n)`` for ``>=``, ``0``
    without a density), less ``1`` where a pattern occurs (:meth:`recurrence.patterns.Pattern.matches`).

    Raises
    ------
    CertificateError
        Up front, if the rings have more than :data:`MAX_BRUTE_STATES` states in all.

    Examples
    --------
    Under rule 184 (rule ``fi``, ``V_max = 1``, no booths) counting the windows ``10`` (the clusters) is
    no certificate for ``1100``: on ``0011`` the one cluster splits in two.

    >>> from recurrence.model import format_state
    >>> c = Certificate(None, 1, 0, "fi", ("1100",), None, 2, Fraction(0), (((0, (0, -1)), Fraction(1)),))
    >>> r = brute_force_check(c, 4)
    >>> r.valid, format_state(r.failure.ring, r.failure.state), r.failure.note
    (False, '0011', 'Phi = 1, Phi(T x) = 2: Delta Phi = 1 > -1 (the bound, pattern 1100 occurs)')
    """
    rings = [cert.ring(k) for k in range(1, max_sites // cert.period + 1)]
    total = sum(_state_count(r) for r in rings)
    if total > MAX_BRUTE_STATES:
        raise CertificateError(f"the brute-force check would step through {total:,} states "
                               f"(more than {MAX_BRUTE_STATES:,}); give fewer sites")
    patterns, states = cert.parsed_patterns(), 0
    for ring in rings:
        for x in _states(ring):
            states += 1
            failure = check_state(cert, patterns, ring, x)
            if failure is not None:
                return BruteForceCheck(len(rings), states, failure)
    return BruteForceCheck(len(rings), states, None)


def check_state(cert: Certificate, patterns: tuple[Pattern, ...], ring: Ring, x: State) -> Witness | None:
    n, sites = x.n_cars, ring.sites
    admitted = cert.density is None or cert.density.admits(n, sites)
    bound = Fraction(0) if cert.density is None else cert.mu * cert.density.slack(n, sites)
    hit, everywhere = None, None
    for p in patterns:
        at = [p.matches(ring, x, i) for i in range(sites)]
        if all(at) and everywhere is None:
            everywhere = p
        if any(at) and hit is None and (cert.count == "all" or not all(at)):
            hit = p
    if everywhere is not None and admitted and cert.count == "runs":
        return Witness(ring, n, x, f"pattern {everywhere.text} occurs at every site of a state of the "
                                   "density the certificate speaks of")
    if hit is not None:
        bound -= 1
    before, after = potential(cert, ring, x), potential(cert, ring, step(ring, x).state)
    if after - before <= bound:
        return None
    why = f"pattern {hit.text} occurs" if hit is not None else "no pattern counts"
    return Witness(ring, n, x, f"Phi = {before}, Phi(T x) = {after}: Delta Phi = {after - before} > {bound} "
                               f"(the bound, {why})")
