"""Results checked against the case they belong to, so that a crafted or damaged store is not believed.

A :class:`~recurrence.records.RingResult` read back from a results store is
believed only when it is one the sweep could have written for its ring:

- its JSON text is at most :func:`record_limit` characters (checked before it
  is decoded: a ring of ``N`` sites has at most ``N`` outcomes, each of a
  bounded size);
- its outcomes are one per car count, each in ``1 … N`` (or a single outcome of
  no car count, for a claim about the ring), their counts not negative;
- each witness (:func:`witness_problem`) has the outcome's car count, a note of at
  most :data:`MAX_NOTE` characters, and lies on the record's ring: the same ring,
  or the same ring with its booths elsewhere (the booth-arrangement claim's
  witnesses), the same number of sites, booths, waits, ``V_max`` and rule;
- on rings of at most :data:`REPLAY_SITES` sites, each witness is replayed with
  the reference step: one with an earlier ``start`` must be reached from it, and
  a witness of a built-in claim (:func:`recurrent_witnesses`) whose diagram starts
  at the state itself must be recurrent (its orbit returns to it).  A claim of a
  user's may be about ``T^k(S)`` and name any state of ``S(N, n)``: whether that
  state is in ``T^k(S)`` is not decided here.  The replay is bounded by
  :data:`REPLAY_STEPS` steps: a longer orbit is not replayed.  On larger rings
  (the sampled sweep's) only the checks above are made; the witness's state there
  is on the record's ring, with the outcome's car count, and the table prints its
  replay command.

The sweeps apply :func:`witness_problem` to every witness a claim returns, so a
witness that could not be read back is a broken claim at once, not a damaged
store later.  Every record that fails is refused with one line naming the
claim, the ring and what is wrong; nothing of that store is shown.
"""

from __future__ import annotations

from collections.abc import Iterable

from recurrence.claims import CLAIMS, Claim
from recurrence.errors import StepLimitError
from recurrence.model import Ring, format_state
from recurrence.orbits import analyze_orbit
from recurrence.records import RingResult, Witness
from recurrence.rules import step

__all__ = ["MAX_NOTE", "REPLAY_SITES", "REPLAY_STEPS", "record_limit", "recurrent_witnesses", "result_problem",
           "witness_problem"]

MAX_NOTE = 2000
"""The most characters of a witness's note (and of a skipped outcome's reason)."""

REPLAY_SITES = 40
"""Witnesses on rings of at most this many sites are replayed (those whose diagram the table draws)."""

REPLAY_STEPS = 100_000
"""The most steps of ``T`` a witness's replay takes."""


def record_limit(ring: Ring) -> int:
    """The most characters the JSON text of one result on ``ring`` can have.

    Each of at most ``N`` outcomes holds at most a witness: a ring (booths and
    waits), two states and a note whose characters JSON may spell in up to 12.

    >>> record_limit(Ring.uniform(7, 1, 2, 1)) < 300_000 < record_limit(Ring.uniform(1000, 100, 2, 1))
    True
    """
    wait = len(str(max(ring.waits, default=0)))
    ring_chars = 256 + len(ring.booths) * (len(str(ring.sites)) + wait + 4)
    state_chars = 16 + ring.sites * (wait + 4)
    outcome = 512 + 12 * MAX_NOTE + ring_chars + 2 * state_chars
    return 4096 + ring_chars + (ring.sites + 1) * outcome


def recurrent_witnesses(claims: Iterable[Claim]) -> frozenset[str]:
    """The names of those ``claims`` that are built-in claims: each of their witnesses is a recurrent state,
    or a state reached from its ``start`` (the key step of Lemma 2).

    >>> from recurrence.claims import CLAIMS, Claim
    >>> mine = Claim("mine", "q", "p", applies=lambda ring, cars: True, check=lambda sector: None)
    >>> sorted(recurrent_witnesses([CLAIMS["prop1"], mine]))
    ['prop1']
    """
    return frozenset(c.name for c in claims if CLAIMS.get(c.name) is c)


def result_problem(result: RingResult, ring: Ring, *, recurrent: bool = False) -> str | None:
    """What makes ``result`` impossible on ``ring`` (a phrase), or ``None`` when nothing does; with
    ``recurrent``, a witness that starts at its own state must be recurrent.

    >>> from recurrence.records import Outcome
    >>> ring = Ring.uniform(5, 1, 2, 0)
    >>> result_problem(RingResult("c", "f", ring, 10, (Outcome(1, "ok"), Outcome(1, "ok"))), ring)
    'it has two outcomes for n = 1'
    >>> result_problem(RingResult("c", "f", ring, 10, (Outcome(99, "ok"),)), ring)
    'an outcome is for n = 99, not one of 1..5'
    """
    cars = [o.cars for o in result.outcomes]
    if None in cars:
        if len(cars) > 1:
            return "an outcome for the whole ring is among others"
    elif len(set(cars)) < len(cars):
        return f"it has two outcomes for n = {next(n for n in cars if cars.count(n) > 1)}"
    for o in result.outcomes:
        if o.cars is not None and not 1 <= o.cars <= ring.sites:
            return f"an outcome is for n = {o.cars}, not one of 1..{ring.sites}"
        if (o.attractors or 0) < 0 or (o.states or 0) < 0:
            return f"an outcome for n = {o.cars} counts {o.attractors} attractors and {o.states} states"
        if o.reason is not None and len(o.reason) > MAX_NOTE:
            return f"the reason of an outcome for n = {o.cars} is longer than {MAX_NOTE:,} characters"
        problem = None if o.witness is None else witness_problem(o.witness, ring, o.cars, recurrent=recurrent)
        if problem is not None:
            return f"the witness for n = {o.cars} {problem}"
    return None


def witness_problem(w: Witness, ring: Ring, cars: int | None, *, recurrent: bool = False) -> str | None:
    """What makes ``w`` impossible as a witness of the case (``ring``, ``cars``): a phrase that follows
    "the witness", or ``None`` when nothing does.  With ``recurrent`` (a built-in claim's witness), a
    witness that starts at its own state must be recurrent.

    >>> from recurrence.model import parse_state
    >>> ring = Ring.uniform(5, 1, 2, 1)
    >>> witness_problem(Witness(ring, 3, parse_state(ring, "[1]0011"), ""), ring, 3, recurrent=True) is None
    True
    >>> witness_problem(Witness(ring, 3, parse_state(ring, "[0]0111"), ""), ring, 3, recurrent=True)
    'is not recurrent: its orbit does not return to [0]0111'
    >>> witness_problem(Witness(ring, 3, parse_state(ring, "[0]0111"), ""), ring, 3) is None
    True
    >>> witness_problem(Witness(Ring.uniform(10, 1, 2, 1), 3, None, ""), ring, 3)
    'is on N = 10, booths [0], V_max = 2, t_wait = 1, not on the ring of its record'
    """
    if w.cars != cars:
        return f"is for n = {w.cars}"
    if len(w.note) > MAX_NOTE:
        return f"has a note longer than {MAX_NOTE:,} characters"
    r = w.ring
    if r != ring and (r.sites, len(r.booths), sorted(r.waits), r.vmax, r.rule) != \
            (ring.sites, len(ring.booths), sorted(ring.waits), ring.vmax, ring.rule):
        waits = r.t_wait if r.equal_waits else list(r.waits)
        return (f"is on N = {r.sites}, booths {list(r.booths)}, V_max = {r.vmax}, t_wait = {waits}"
                + ("" if r.rule == ring.rule else f", rule {r.rule}") + ", not on the ring of its record")
    if w.state is None or w.start is None or r.sites > REPLAY_SITES or (w.start == w.state and not recurrent):
        return None
    return _replay_problem(w)


def _replay_problem(w: Witness) -> str | None:
    """A recurrent state returns to itself; a state with an earlier start is reached from it."""
    assert w.state is not None and w.start is not None
    try:
        orbit = analyze_orbit(w.ring, w.start, max_steps=REPLAY_STEPS)
    except StepLimitError:
        return None  # too long to replay here
    if w.start == w.state:
        return None if orbit.transient == 0 else \
            f"is not recurrent: its orbit does not return to {format_state(w.ring, w.state)}"
    x = w.start
    for _ in range(orbit.transient + orbit.period):
        x = step(w.ring, x).state
        if x == w.state:
            return None
    return (f"is not on the orbit of its start: {format_state(w.ring, w.state)} does not follow "
            f"{format_state(w.ring, w.start)}")
