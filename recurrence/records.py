"""Typed result records of the claim checker, and their one JSON codec.

A :class:`Witness` is a counterexample a user can replay by hand; an
:class:`Outcome` is one claim on one case (a ring and a car count); a
:class:`RingResult` is one claim on every car count of one ring, keyed by the
fingerprint of the code that computed it (:mod:`recurrence.verify.fingerprint`).
Every record has ``to_dict()`` and ``from_dict()`` (a dict ready for JSON) and
``to_json()`` and ``from_json()`` (its JSON text); a ring is always spelled
``{"sites", "booth_sites", "vmax", "t_wait", "rule"}`` (:func:`ring_to_dict`):
``"t_wait"`` is one integer when every booth has the same wait and a list of one
per booth otherwise (``0`` for a ring without booths, which has no waits).  A ring
written before rules were named (no ``"rule"``) is read as the paper's rule.
:func:`record_dict` is the one encoder of the analysis results
(:class:`~recurrence.exploration.StateSpace`, :class:`~recurrence.orbits.Orbit`,
:class:`~recurrence.patterns.PatternResult`, :class:`~recurrence.ensemble.EnsembleResult`):
their ``to_dict()`` and ``to_json()`` call it.
"""

from __future__ import annotations

import dataclasses
import inspect
import json
import operator
from collections.abc import Mapping
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any, Literal, cast

from recurrence.errors import RecordError
from recurrence.model import Ring, State, format_state, parse_state

__all__ = ["Outcome", "RecordError", "RingResult", "Witness", "record_dict", "ring_from_dict", "ring_to_dict"]

Status = Literal["ok", "failed", "skipped"]
STATUSES: tuple[Status, ...] = ("ok", "failed", "skipped")


def ring_to_dict(ring: Ring) -> dict[str, Any]:
    """The one JSON spelling of a ring.

    >>> ring_to_dict(Ring.uniform(12, 2, vmax=3, t_wait=2))
    {'sites': 12, 'booth_sites': [0, 6], 'vmax': 3, 't_wait': 2, 'rule': 'tollbooth'}
    >>> ring_to_dict(Ring(12, (0, 6), vmax=3, t_wait=(1, 2), rule="fi"))["t_wait"]
    [1, 2]
    """
    waits: int | list[int] = ring.t_wait if ring.equal_waits else list(ring.waits)
    return {"sites": ring.sites, "booth_sites": list(ring.booths), "vmax": ring.vmax, "t_wait": waits,
            "rule": ring.rule}


def ring_from_dict(data: object) -> Ring:
    """The inverse of :func:`ring_to_dict`.

    >>> ring_from_dict({"sites": 10, "booth_sites": [7], "vmax": 2, "t_wait": 0}).rule
    'tollbooth'
    >>> ring_from_dict({"sites": 6, "booth_sites": [0, 3], "vmax": 2, "t_wait": [1, 0], "rule": "fi"}).waits
    (1, 0)
    >>> ring_from_dict({"sites": 10})
    Traceback (most recent call last):
    ...
    recurrence.errors.RecordError: a ring record needs 'sites', 'booth_sites', 'vmax' and 't_wait'
    """
    d = _mapping(data, "a ring record")
    try:
        booths = d["booth_sites"]
        if not isinstance(booths, list):
            raise RecordError("a ring record's 'booth_sites' must be a list")
        waits = d["t_wait"]
        if isinstance(waits, list):
            waits = tuple(waits)
        return Ring(d["sites"], tuple(booths), d["vmax"], waits, d.get("rule", "tollbooth"))
    except KeyError:
        raise RecordError("a ring record needs 'sites', 'booth_sites', 'vmax' and 't_wait'") from None


def record_dict(record: Any, *properties: str, exact: bool = False) -> dict[str, Any]:
    """A result record as a dict keyed by its attribute names, with the ring's parameters always included.

    The keys are the record's dataclass fields, then ``properties`` (derived
    attributes such as ``mean_speed``).  A :class:`~recurrence.model.Ring` is
    spelled as :func:`ring_to_dict`; a :class:`~recurrence.model.State` in text
    notation on the record's ring; nested records (attractors, rows) become
    dicts the same way; tuples become lists.  With ``exact=False`` the values
    stay Python (``Fraction``, int keys); with ``exact=True`` the dict is
    JSON-ready: every ``Fraction`` is a ``"p/q"`` string, every key a string,
    and a value with its own ``to_dict()`` is encoded by it.  Each field has
    one type whatever its value.

    Parameters
    ----------
    record : dataclass instance
        A record with a ``ring`` attribute (the ring of its states).
    *properties : str
        Further attribute names to include, in order.
    exact : bool
        Encode for JSON.

    Returns
    -------
    dict

    Examples
    --------
    >>> from recurrence.orbits import analyze_orbit
    >>> ring = Ring(10, (7,), vmax=2, t_wait=0)
    >>> orbit = analyze_orbit(ring, parse_state(ring, "1100101[1]00"))
    >>> d = record_dict(orbit, "mean_speed", exact=True)
    >>> d["ring"], d["initial"], d["mean_speed"]
    ({'sites': 10, 'booth_sites': [7], 'vmax': 2, 't_wait': 0, 'rule': 'tollbooth'}, '1100101[1]00', '1')
    >>> record_dict(orbit, "mean_speed")["mean_speed"]
    Fraction(1, 1)
    """
    ring = record.ring
    names = [f.name for f in dataclasses.fields(record)] + list(properties)
    return {name: _encode(getattr(record, name), ring, exact) for name in names}


def _encode(value: Any, ring: Ring, exact: bool) -> Any:
    """One value of :func:`record_dict`."""
    if value is None or isinstance(value, bool | str):
        return value
    if isinstance(value, Ring):
        return ring_to_dict(value)
    if isinstance(value, State):
        return format_state(ring, value)
    if isinstance(value, Fraction):
        return str(value) if exact else value
    if isinstance(value, int) or hasattr(value, "__index__"):
        return operator.index(value)
    to_dict = getattr(value, "to_dict", None)
    if exact and callable(to_dict):
        return to_dict(exact=True) if "exact" in inspect.signature(to_dict).parameters else to_dict()
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: _encode(getattr(value, f.name), ring, exact) for f in dataclasses.fields(value)}
    if isinstance(value, Mapping):
        return {(str(k) if exact else k): _encode(v, ring, exact) for k, v in value.items()}
    if isinstance(value, tuple | list):
        return [_encode(v, ring, exact) for v in value]
    raise RecordError(f"cannot encode a value of type {type(value).__name__}")


def _mapping(data: object, what: str) -> Mapping[str, Any]:
    if not isinstance(data, Mapping):
        raise RecordError(f"{what} must be a JSON object, got {type(data).__name__}")
    return cast(Mapping[str, Any], data)


def _loads(text: object, what: str) -> object:
    """The value of JSON text, else a one-line :class:`RecordError` naming ``what``."""
    if not isinstance(text, str | bytes):
        raise RecordError(f"{what} must be JSON text, got {type(text).__name__}")
    try:
        return json.loads(text)
    except (ValueError, RecursionError) as exc:
        raise RecordError(f"{what} is not valid JSON: {exc}") from None


def _count(value: object, what: str) -> int:
    """An integer count (numpy integers accepted), else a one-line error."""
    if isinstance(value, bool):
        raise RecordError(f"{what} must be an integer, got {value!r}")
    try:
        return operator.index(value)  # type: ignore[arg-type]
    except TypeError:
        raise RecordError(f"{what} must be an integer, got {value!r}") from None


def _state(ring: Ring, text: object, what: str) -> State | None:
    if text is None:
        return None
    if not isinstance(text, str):
        raise RecordError(f"{what} must be a state in text notation or null")
    return parse_state(ring, text)


@dataclass(frozen=True)
class Witness:
    """A counterexample: the ring, the car count, the state, and what goes wrong in it.

    Attributes
    ----------
    ring : Ring
    cars : int or None
        ``None`` for a claim about the ring's parameters only.
    state : State or None
        The state in which the claim fails (``None`` for a ring claim).
    note : str
        What goes wrong, in words a user can check by hand.
    start : State or None
        Where a space-time diagram should begin: the state itself, or a state
        some steps before it for claims about ``T^k(S)``.

    Examples
    --------
    >>> ring = Ring.uniform(5, 1, vmax=2, t_wait=1)
    >>> w = Witness(ring, 3, parse_state(ring, "[1]0101"), "the car at 0 is blocked")
    >>> Witness.from_dict(w.to_dict()) == w == Witness.from_json(w.to_json())
    True
    >>> w.to_dict()["state"]
    '[1]0101'
    >>> w
    Witness(N=5, booths=(0,), V_max=2, t_wait=1, rule='tollbooth', n=3, state='[1]0101', note='the car at 0 is blocked')
    """

    ring: Ring
    cars: int | None
    state: State | None
    note: str
    start: State | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.ring, Ring):
            raise RecordError(f"a witness's ring must be a Ring, got {type(self.ring).__name__}")
        if self.cars is not None:
            object.__setattr__(self, "cars", _count(self.cars, "a witness's cars"))
        if not isinstance(self.note, str):
            raise RecordError(f"a witness's note must be a string, got {type(self.note).__name__}")
        for what in ("state", "start"):
            value = getattr(self, what)
            if value is not None:
                if not isinstance(value, State):
                    raise RecordError(f"a witness's {what} must be a State, got {type(value).__name__}")
                format_state(self.ring, value)  # the ring's checks: its sites and the waits on its booths
        if self.state is not None and self.cars != self.state.n_cars:
            raise RecordError(f"a witness of {self.cars} cars holds a state of {self.state.n_cars}")
        if self.start is None and self.state is not None:
            object.__setattr__(self, "start", self.state)

    @property
    def size(self) -> tuple[int, int, int, int, int]:
        """The order of "smallest": fewest sites, then cars, then booths, ``V_max``, ``t_wait``."""
        r = self.ring
        return (r.sites, self.cars or 0, len(r.booths), r.vmax, r.t_wait)

    def __repr__(self) -> str:
        """The ring's parameters and the states in the text notation of docs/model.md."""
        r = self.ring
        waits = r.t_wait if r.equal_waits else r.waits
        shown = (("state", self.state), ("start", self.start if self.start != self.state else None))
        states = "".join(f", {what}={format_state(r, s)!r}" for what, s in shown if s is not None)
        return (f"Witness(N={r.sites}, booths={r.booths}, V_max={r.vmax}, t_wait={waits}, rule={r.rule!r}, "
                f"n={self.cars}{states}, note={self.note!r})")

    def to_dict(self) -> dict[str, Any]:
        """``{"ring", "cars", "state", "start", "note"}`` with states in text notation."""
        return {
            "ring": ring_to_dict(self.ring),
            "cars": self.cars,
            "state": None if self.state is None else format_state(self.ring, self.state),
            "start": None if self.start is None else format_state(self.ring, self.start),
            "note": self.note,
        }

    def to_json(self) -> str:
        """:meth:`to_dict` as JSON text."""
        return json.dumps(self.to_dict())

    @classmethod
    def from_json(cls, text: str) -> Witness:
        """The inverse of :meth:`to_json`."""
        return cls.from_dict(_loads(text, "a witness record"))

    @classmethod
    def from_dict(cls, data: object) -> Witness:
        """The inverse of :meth:`to_dict`."""
        d = _mapping(data, "a witness record")
        ring = ring_from_dict(d.get("ring"))
        cars = d.get("cars")
        if isinstance(cars, float):
            raise RecordError("a witness's cars must be an integer or null")
        return cls(ring, cars, _state(ring, d.get("state"), "a witness's 'state'"), d.get("note"),  # type: ignore[arg-type]
                   _state(ring, d.get("start"), "a witness's 'start'"))


@dataclass(frozen=True)
class Outcome:
    """One claim on one case: ``"ok"`` (checked, held), ``"failed"`` (with its witness) or ``"skipped"``.

    A sampled case (:mod:`recurrence.verify`) also counts the distinct
    attractors and the states it examined, the sampled orbits that did not
    close within the step budget (``unclosed``, left out of what was examined),
    and says why it was skipped.

    >>> Outcome.from_dict(Outcome(4, "skipped").to_dict())
    Outcome(cars=4, status='skipped', witness=None, attractors=None, states=None, reason=None)
    >>> o = Outcome(4, "ok", attractors=3, states=40)
    >>> Outcome.from_json(o.to_json()).states
    40
    """

    cars: int | None
    status: Status
    witness: Witness | None = None
    attractors: int | None = None
    states: int | None = None
    reason: str | None = None
    unclosed: int | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        if self.status not in STATUSES:
            raise RecordError(f"an outcome's status must be one of {', '.join(STATUSES)}, got {self.status!r}")
        if (self.status == "failed") != (self.witness is not None):
            raise RecordError("an outcome has a witness exactly when it failed")

    def to_dict(self) -> dict[str, Any]:
        """``{"cars", "status", "witness"}`` and those of the sampled counts that are known."""
        out = {"cars": self.cars, "status": self.status,
               "witness": None if self.witness is None else self.witness.to_dict()}
        extra = {"attractors": self.attractors, "states": self.states, "reason": self.reason,
                 "unclosed": self.unclosed}
        return {**out, **{k: v for k, v in extra.items() if v is not None}}

    def to_json(self) -> str:
        """:meth:`to_dict` as JSON text."""
        return json.dumps(self.to_dict())

    @classmethod
    def from_json(cls, text: str) -> Outcome:
        """The inverse of :meth:`to_json`."""
        return cls.from_dict(_loads(text, "an outcome record"))

    @classmethod
    def from_dict(cls, data: object) -> Outcome:
        """The inverse of :meth:`to_dict`."""
        d = _mapping(data, "an outcome record")
        counts = {what: None if d.get(what) is None else _count(d.get(what), f"an outcome's {what}")
                  for what in ("cars", "attractors", "states", "unclosed")}
        reason = d.get("reason")
        if reason is not None and not isinstance(reason, str):
            raise RecordError("an outcome's 'reason' must be a string or null")
        w = d.get("witness")
        return cls(counts["cars"], d.get("status"), None if w is None else Witness.from_dict(w),  # type: ignore[arg-type]
                   counts["attractors"], counts["states"], reason, counts["unclosed"])


@dataclass(frozen=True)
class RingResult:
    """One claim on every car count of one ring, and what computed it.

    Attributes
    ----------
    claim : str
        The claim's name.
    fingerprint : str
        The fingerprint of the code that produced the outcomes
        (:func:`recurrence.verify.fingerprint.claim_fingerprint`).
    ring : Ring
    max_states : int
        Sectors above this many states were skipped.
    outcomes : tuple of Outcome
        One per car count the claim applies to (one with ``cars=None`` for a ring claim).
    run : str
        An identifier of the sweep that computed it.

    Examples
    --------
    >>> r = RingResult("prop1", "f00d", Ring.uniform(4, 1, 2, 0), 100, (Outcome(1, "ok"),), "run")
    >>> RingResult.from_dict(r.to_dict()) == r == RingResult.from_json(r.to_json())
    True
    """

    claim: str
    fingerprint: str
    ring: Ring
    max_states: int
    outcomes: tuple[Outcome, ...]
    run: str = ""

    def to_dict(self) -> dict[str, Any]:
        """``{"claim", "fingerprint", "ring", "max_states", "outcomes", "run"}``."""
        return {"claim": self.claim, "fingerprint": self.fingerprint, "ring": ring_to_dict(self.ring),
                "max_states": self.max_states, "outcomes": [o.to_dict() for o in self.outcomes],
                "run": self.run}

    def to_json(self) -> str:
        """:meth:`to_dict` as JSON text (the record a results store keeps)."""
        return json.dumps(self.to_dict())

    @classmethod
    def from_json(cls, text: str) -> RingResult:
        """The inverse of :meth:`to_json`."""
        return cls.from_dict(_loads(text, "a ring result"))

    @classmethod
    def from_dict(cls, data: object) -> RingResult:
        """The inverse of :meth:`to_dict`."""
        d = _mapping(data, "a ring result")
        claim, fingerprint, run, max_states = d.get("claim"), d.get("fingerprint"), d.get("run", ""), \
            d.get("max_states")
        if not (isinstance(claim, str) and isinstance(fingerprint, str) and isinstance(run, str)):
            raise RecordError("a ring result needs string 'claim', 'fingerprint' and 'run'")
        if isinstance(max_states, bool) or not isinstance(max_states, int):
            raise RecordError("a ring result's 'max_states' must be an integer")
        outcomes = d.get("outcomes")
        if not isinstance(outcomes, list):
            raise RecordError("a ring result's 'outcomes' must be a list")
        return cls(claim, fingerprint, ring_from_dict(d.get("ring")), max_states,
                   tuple(Outcome.from_dict(o) for o in outcomes), run)
