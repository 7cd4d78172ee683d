"""Local patterns over a window of sites, and how long they survive under ``T``.

A pattern is a sequence of site tokens, read like the state notation and
anchored at every site of the ring (indices modulo ``N``):

=========  =================================================================
token      matches a site that …
=========  =================================================================
``0``      is empty (booth or not)
``1``      holds a car (any wait, booth or not)
``*``      anything
``~0``     is empty and not a booth (likewise ``~1``, ``~*``)
``[0]``    is an empty booth
``[1]``    is a booth with a ready car (wait 0)
``[1:c]``  is a booth with a car of wait ``c``
``[1:+]``  is a booth with a waiting car (wait ``>= 1``)
``[1:*]``  is a booth with any car
``[*]``    is a booth
=========  =================================================================

Lemma 2's key step is the pattern ``[1]01``: a ready car on a booth, the next
site empty, the one after occupied.  Since a state is in ``T^k(S)`` iff its
height is at least ``k`` (:mod:`recurrence.graph`), the smallest ``k`` with
the pattern absent from ``T^k(S)`` is one more than the largest height of a
matching state, and the pattern survives into the recurrent states iff a
recurrent state matches.

On a ring mapped to itself by a rotation, a pattern occurs in a state iff it
occurs in each rotation of it (the window is anchored at every site and the
rotation keeps the booths), so :func:`check_pattern` checks an exploration's
representatives only (:meth:`~recurrence.exploration.explored.Explored.representatives`:
every state, or each rotation class's smallest), counting each with the number
of states it stands for; its witness and start state are those of the whole
space whichever engine explored it.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from recurrence.batch import WaitArray, booth_mask
from recurrence.errors import ModelError, ModelTypeError
from recurrence.exploration import Explored
from recurrence.graph import RECURRENT
from recurrence.model import MAX_T_WAIT, Ring, State, check_ring
from recurrence.records import record_dict
from recurrence.validate import check_text, show

__all__ = ["Pattern", "PatternResult", "SiteTest", "check_pattern", "match_states", "parse_pattern"]

LEMMA2_KEY_STEP = "[1]01"
"""The configuration whose inverse image under ``T²`` the proof of Lemma 2 says is empty."""


@dataclass(frozen=True)
class SiteTest:
    """What one window position requires: occupancy, booth-ness and wait (``None``: any)."""

    occupied: bool | None
    booth: bool | None
    wait: int | None = None
    waiting: bool | None = None


@dataclass(frozen=True)
class Pattern:
    """A parsed pattern: one :class:`SiteTest` per window position."""

    text: str
    sites: tuple[SiteTest, ...]

    def matches(self, ring: Ring, state: State, at: int) -> bool:
        """Whether the window anchored at site ``at`` matches (plain reference version).

        >>> from recurrence.model import parse_state
        >>> ring = Ring.uniform(6, 1, vmax=2, t_wait=1)
        >>> parse_pattern("[1]01").matches(ring, parse_state(ring, "[1]01000"), 0)
        True
        """
        for j, test in enumerate(self.sites):
            x = (at + j) % ring.sites
            c = state.cells[x]
            if test.booth is not None and (x in ring.booth_set) != test.booth:
                return False
            if test.occupied is not None and (c >= 0) != test.occupied:
                return False
            if test.wait is not None and c != test.wait:
                return False
            if test.waiting is not None and (c > 0) != test.waiting:
                return False
        return True


_TOKEN = re.compile(r"\s*(?:(~?)([01*])|\[(?:(0)|(\*)|1(?::([0-9]+|\+|\*))?)\])")


def parse_pattern(text: str, ring: Ring | None = None) -> Pattern:
    """Parse the pattern syntax of this module.

    Parameters
    ----------
    ring : Ring, optional
        The ring the pattern is meant for: a wait it can never have is refused.

    Raises
    ------
    ModelError
        For an unknown token, an empty pattern, or a wait larger than ``t_wait``
        of ``ring`` (larger than :data:`~recurrence.model.MAX_T_WAIT` without one).

    Examples
    --------
    >>> parse_pattern("[1]01").sites[0]
    SiteTest(occupied=True, booth=True, wait=0, waiting=None)
    >>> parse_pattern("1x")
    Traceback (most recent call last):
    ...
    recurrence.errors.ModelError: cannot read the pattern at character 2: 'x'
    >>> parse_pattern("[1:3]", Ring.uniform(4, 1, vmax=2, t_wait=2))
    Traceback (most recent call last):
    ...
    recurrence.errors.ModelError: pattern '[1:3]' asks for wait 3 at position 1, but t_wait = 2: it can never match
    """
    tests, pos, body = [], 0, check_text("pattern", text).strip()
    while pos < len(body):
        m = _TOKEN.match(body, pos)
        if m is None:
            raise ModelError(f"cannot read the pattern at character {pos + 1}: {body[pos:pos + 6]!r}")
        tests.append(_site_test(m))
        pos = m.end()
    if not tests:
        raise ModelError("the pattern is empty")
    pattern = Pattern(body, tuple(tests))
    if ring is not None:
        _check_waits(pattern, check_ring(ring))
    return pattern


def _check_waits(pattern: Pattern, ring: Ring) -> None:
    """Refuse a pattern asking for a wait larger than the ring's ``t_wait`` (it could never match)."""
    for j, test in enumerate(pattern.sites):
        least = test.wait if test.wait is not None else int(bool(test.waiting))
        if least > ring.t_wait:
            asked = f"wait {least}" if test.wait is not None else "a waiting car"
            raise ModelError(f"pattern {pattern.text!r} asks for {asked} at position {j + 1}, "
                             f"but t_wait = {ring.t_wait}: it can never match")


def _site_test(m: re.Match[str]) -> SiteTest:
    tilde, plain, empty_booth, any_booth, wait = m.groups()
    if plain is not None:
        occupied = None if plain == "*" else plain == "1"
        return SiteTest(occupied, False if tilde else None)
    if empty_booth is not None:
        return SiteTest(False, True)
    if any_booth is not None:
        return SiteTest(None, True)
    if wait is None:
        return SiteTest(True, True, wait=0)
    if wait == "+":
        return SiteTest(True, True, waiting=True)
    if wait == "*":
        return SiteTest(True, True)
    significant = wait.lstrip("0") or "0"  # read only as many digits as the largest wait has
    c = int(significant) if len(significant) <= len(str(MAX_T_WAIT)) else None
    if c is None or c > MAX_T_WAIT:
        raise ModelError(f"pattern wait {wait[:20]} is larger than any t_wait (at most {MAX_T_WAIT})")
    return SiteTest(True, True, wait=c)


def match_states(
    ring: Ring, pattern: Pattern, occupied: npt.NDArray[np.bool_], wait: WaitArray
) -> npt.NDArray[np.bool_]:
    """Per state of a site-major batch, whether the pattern occurs anywhere on the ring.

    >>> ring = Ring.uniform(6, 1, vmax=2, t_wait=1)
    >>> occ = np.array([[True, True], [False, False], [True, False], [False, True],
    ...                 [False, False], [False, False]])
    >>> match_states(ring, parse_pattern("[1]01"), occ, np.zeros((6, 2), dtype=np.int8)).tolist()
    [True, False]
    """
    booth = booth_mask(ring)
    found = np.zeros(occupied.shape[1], dtype=np.bool_)
    for at in range(ring.sites):
        ok = np.ones(occupied.shape[1], dtype=np.bool_)
        for j, test in enumerate(pattern.sites):
            x = (at + j) % ring.sites
            if test.booth is not None and booth[x] != test.booth:
                ok[:] = False
                break
            if test.occupied is not None:
                ok &= occupied[x] == test.occupied
            if test.wait is not None:
                ok &= wait[x] == test.wait
            if test.waiting is not None:
                ok &= (wait[x] > 0) == test.waiting
        found |= ok
    return found


@dataclass(frozen=True)
class PatternResult:
    """How long a pattern survives on ``S(N, n)``.

    Attributes
    ----------
    matching : int
        States of ``S(N, n)`` in which the pattern occurs.
    absent_from : int or None
        The smallest ``k`` with the pattern absent from ``T^k(S)``; ``None``
        when it survives into the recurrent states.
    witness : State or None
        A matching state of greatest height (recurrent if the pattern survives).
    start : State or None
        A state ``h`` steps before the witness (``h`` its height), so the
        orbit of ``start`` shows the pattern at step ``h``.
    height : int or None
        The witness's height (``None`` when recurrent).
    ring : Ring
        The ring searched.
    cars : int
        Its number of cars ``n``.
    """

    pattern: str
    matching: int
    absent_from: int | None
    witness: State | None
    start: State | None
    height: int | None
    ring: Ring
    cars: int

    def to_dict(self, *, exact: bool = False) -> dict[str, Any]:
        """Every attribute, the witness states in text notation (:func:`recurrence.records.record_dict`).

        ``exact=True`` gives the JSON-ready form, :meth:`to_json`.
        """
        return record_dict(self, exact=exact)

    def to_json(self) -> str:
        """:meth:`to_dict` with ``exact=True`` as JSON text (the same values: a pattern result holds no fraction).

        >>> from recurrence.exploration import explore
        >>> d = json.loads(check_pattern(explore(Ring.uniform(6, 1, vmax=2, t_wait=1), 2), "[1]01").to_json())
        >>> d["pattern"], d["absent_from"], d["witness"], d["ring"], d["cars"]
        ('[1]01', 1, '[1]01000', {'sites': 6, 'booth_sites': [0], 'vmax': 2, 't_wait': 1, 'rule': 'tollbooth'}, 2)
        """
        return json.dumps(self.to_dict(exact=True))


def check_pattern(exploration: Explored, pattern: Pattern | str) -> PatternResult:
    """The smallest ``k`` with ``pattern`` absent from ``T^k(S)``, with a witness orbit.

    Raises
    ------
    ModelError
        If the pattern asks for a wait larger than the ring's ``t_wait`` (:class:`ModelTypeError`
        for arguments of the wrong type).

    Examples
    --------
    >>> from recurrence.exploration import explore
    >>> r = check_pattern(explore(Ring.uniform(6, 1, vmax=2, t_wait=1), 2), "[1]01")
    >>> r.absent_from, r.matching, r.height  # one state matches, and it has no preimage
    (1, 1, 0)
    """
    if not isinstance(exploration, Explored):
        raise ModelTypeError("exploration must be an Exploration of a sector (an Explored, from "
                             f"recurrence.exploration.explore), got {show(exploration)}")
    if not isinstance(pattern, Pattern | str):
        raise ModelTypeError(f"pattern must be a Pattern or a str, got {show(pattern)}")
    pat = parse_pattern(pattern) if isinstance(pattern, str) else pattern
    ring, cars = exploration.ring, exploration.cars
    _check_waits(pat, ring)
    best, best_h, matching = -1, -1, 0
    for part in exploration.representatives():
        hit = match_states(ring, pat, part.occupied, part.wait)
        matching += int(part.weights[hit].sum(dtype=np.int64))
        if hit.any():
            h = part.heights[hit].astype(np.int64)
            j = int(np.argmax(h))
            if int(h[j]) > best_h:
                best, best_h = int(part.keys[hit][j]), int(h[j])
    if best < 0:
        return PatternResult(pat.text, 0, 0, None, None, None, ring, cars)
    w = exploration.representative(best)
    if best_h == RECURRENT:
        return PatternResult(pat.text, matching, None, w, w, None, ring, cars)
    return PatternResult(pat.text, matching, best_h + 1, w, exploration.preimage_start(best, best_h), best_h,
                         ring, cars)
