"""The tollbooth ring: parameters, states and their text notation.

This module is the definition of the model's objects (``docs/model.md``); the
rules ``T`` that act on them, the reference step :func:`recurrence.rules.step`
among them, live one layer up in :mod:`recurrence.rules`.

A state is stored site by site: ``cells[x]`` is :data:`EMPTY` (``-1``) for an
empty site and otherwise the car's wait ``c`` (``0`` for a car off a booth and
for a ready booth car).
"""

from __future__ import annotations

import re
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction
from functools import cached_property

from recurrence.errors import ModelError, ModelTypeError
from recurrence.validate import check_int, check_text, show

__all__ = [
    "EMPTY",
    "MAX_SITES",
    "MAX_T_WAIT",
    "MAX_VMAX",
    "RULE_NAMES",
    "ModelError",
    "ModelTypeError",
    "Ring",
    "State",
    "StepResult",
    "check_ring",
    "check_rule",
    "check_state",
    "format_state",
    "parse_state",
]

EMPTY = -1
"""Cell value of an empty site."""


MAX_SITES = 1_000_000
"""The largest ring accepted: a million sites."""

MAX_VMAX = MAX_SITES
"""The largest ``V_max`` accepted (a car never moves more than ``N - 1`` sites, so more changes nothing)."""

MAX_T_WAIT = 2**62
"""The largest ``t_wait`` accepted: every wait fits the 64-bit integers of the array engines, which pick
the narrowest type that holds ``0 … t_wait`` (``recurrence.rules.wait_dtype``)."""

RULE_NAMES: tuple[str, ...] = ("fi", "tollbooth")
"""The rules a ring may carry; :data:`recurrence.rules.RULES` defines each of them (and no other)."""


@dataclass(frozen=True, init=False)
class Ring:
    """A single-lane ring with tollbooth sites.

    Parameters
    ----------
    sites : int
        Number of sites ``1 <= N <= MAX_SITES``; cars move toward increasing index modulo ``N``.
    booths : tuple of int
        The booth sites, distinct, each in ``0 … N-1`` (stored sorted).
    vmax : int
        ``1 <= V_max <= MAX_VMAX``, the largest number of sites a car moves in one timestep.
    t_wait : int or sequence of int
        The timesteps a car that arrived on a booth must stay, ``0 … MAX_T_WAIT``: one for every
        booth, or one per booth in the order ``booths`` is given.  Waits that are all equal are the
        same ring as that one integer; a ring without booths has no waits, whatever ``t_wait`` says.
    rule : str
        The rule ``T`` (a name of :data:`recurrence.rules.RULES`); ``"tollbooth"``, the paper's, by default.

    Attributes
    ----------
    waits : tuple of int
        Each booth's wait, in the order of :attr:`booths`: the one form a ring keeps its waits in
        (:attr:`t_wait` is derived from it).

    Raises
    ------
    ModelError
        If any parameter is out of range; :class:`ModelTypeError` if one is not an integer.

    Examples
    --------
    >>> ring = Ring(10, (7,), vmax=2, t_wait=0)
    >>> ring.booths, ring.is_uniform
    ((7,), True)
    >>> Ring.uniform(12, 2, vmax=3, t_wait=2).booths
    (0, 6)
    >>> Ring(12, (6, 0), 3, (1, 2)).waits, Ring(12, (6, 0), 3, (2, 2)) == Ring.uniform(12, 2, 3, 2)
    ((2, 1), True)
    >>> Ring(10, (), 1, 3) == Ring(10, (), 1, 0), Ring(10, (), 1, 3).t_wait
    (True, 0)
    >>> Ring(12, (6, 0), 3, (1, 2))
    Ring(sites=12, booths=(0, 6), vmax=3, t_wait=(2, 1), rule='tollbooth')
    """

    sites: int
    booths: tuple[int, ...]
    vmax: int
    waits: tuple[int, ...]
    rule: str

    def __init__(self, sites: int, booths: Iterable[int], vmax: int, t_wait: int | Sequence[int],
                 rule: str = "tollbooth") -> None:
        check_int("sites", sites, minimum=1, maximum=MAX_SITES)
        check_int("vmax", vmax, minimum=1, maximum=MAX_VMAX)
        given: object = booths
        if isinstance(given, str | bytes | Mapping) or not isinstance(given, Iterable):
            raise ModelTypeError(f"booths must be a sequence of site indices, got {show(given)}"
                                 + (" (a mapping: give the sites as booths and their waits as t_wait)"
                                    if isinstance(given, Mapping) else ""))
        listed = tuple(given)
        for b in listed:
            if isinstance(b, bool) or not isinstance(b, int):
                raise ModelTypeError(f"booth site {show(b)} is not an integer")
            if not 0 <= b < sites:
                raise ModelError(f"booth site {b} is out of range 0..{sites - 1}")
        if len(set(listed)) != len(listed):
            repeated = min(b for b, k in Counter(listed).items() if k > 1)
            raise ModelError(f"booth site {repeated} is given more than once")
        waits = _waits(t_wait, len(listed))
        order = sorted(range(len(listed)), key=listed.__getitem__)
        for name, value in (("sites", sites), ("booths", tuple(listed[i] for i in order)), ("vmax", vmax),
                            ("waits", tuple(waits[i] for i in order)), ("rule", check_rule(rule))):
            object.__setattr__(self, name, value)

    def __repr__(self) -> str:
        waits = self.t_wait if self.equal_waits else self.waits
        return (f"Ring(sites={self.sites}, booths={self.booths}, vmax={self.vmax}, t_wait={waits}, "
                f"rule={self.rule!r})")

    @cached_property
    def t_wait(self) -> int:
        """The largest wait of any booth (every booth's, when they are equal; ``0`` without booths).

        >>> Ring(6, (0, 3), 1, (1, 4)).t_wait, Ring(6, (), 1, 4).t_wait
        (4, 0)
        """
        return max(self.waits, default=0)

    @classmethod
    def uniform(cls, sites: int, booth_count: int, vmax: int, t_wait: int | Sequence[int],
                rule: str = "tollbooth") -> Ring:
        """The paper's placement: ``K`` booths at sites ``k·L``, ``L = N/K`` (none when ``K = 0``).

        Raises
        ------
        ModelError
            If ``K < 0`` or ``K`` does not divide ``N``.

        Examples
        --------
        >>> Ring.uniform(10, 5, vmax=1, t_wait=0).booths
        (0, 2, 4, 6, 8)
        >>> Ring.uniform(10, 3, vmax=1, t_wait=0)
        Traceback (most recent call last):
        ...
        recurrence.errors.ModelError: booth count 3 does not divide the 10 sites
        >>> Ring.uniform(10, 0, vmax=1, t_wait=0).booths
        ()
        """
        check_int("sites", sites, minimum=1, maximum=MAX_SITES)
        check_int("booth count", booth_count, minimum=0)
        if booth_count == 0:
            return cls(sites, (), vmax, t_wait, rule)
        if sites % booth_count:
            raise ModelError(f"booth count {booth_count} does not divide the {sites} sites")
        spacing = sites // booth_count
        return cls(sites, tuple(range(0, sites, spacing)), vmax, t_wait, rule)

    @cached_property
    def equal_waits(self) -> bool:
        """Whether every booth has the same wait (so :attr:`t_wait` is each booth's).

        >>> Ring(6, (0, 3), 1, (1, 1)).equal_waits, Ring(6, (0, 3), 1, (0, 1)).equal_waits
        (True, False)
        """
        return len(set(self.waits)) <= 1

    def wait_at(self, x: int) -> int:
        """The wait a car gets on arriving at site ``x``: its booth's, ``0`` off booths.

        >>> [Ring(6, (0, 3), 1, (4, 5)).wait_at(x) for x in (0, 1, 3)]
        [4, 0, 5]
        """
        return self._wait_of.get(x % self.sites, 0)

    @cached_property
    def _wait_of(self) -> dict[int, int]:
        return dict(zip(self.booths, self.waits, strict=True))

    @cached_property
    def booth_set(self) -> frozenset[int]:
        """The booth sites as a set (computed once per ring)."""
        return frozenset(self.booths)

    @property
    def is_uniform(self) -> bool:
        """Whether the booths are evenly spaced: the paper's placement ``k·N/K`` up to a rotation.

        A rotation changes nothing physical, so Theorem 1 applies to every
        evenly spaced ring (the paper's one-booth example has its booth at 7).

        >>> Ring(12, (0, 6), 3, 2).is_uniform, Ring(12, (1, 7), 3, 2).is_uniform
        (True, True)
        >>> Ring(12, (0, 5), 3, 2).is_uniform
        False
        """
        k = len(self.booths)
        if k == 0 or self.sites % k:
            return False
        first, spacing = self.booths[0], self.sites // k
        return self.booths == tuple(range(first, self.sites, spacing))

    @property
    def spacing(self) -> int | None:
        """``L = N/K`` for a uniform ring, else ``None``."""
        return self.sites // len(self.booths) if self.is_uniform else None

    @property
    def booth_density(self) -> Fraction:
        """``d_booth = K/N`` as a ``Fraction``.

        >>> Ring.uniform(12, 2, 3, 2).booth_density
        Fraction(1, 6)
        """
        return Fraction(len(self.booths), self.sites)

    def booth_distance(self, x: int) -> int | None:
        """Distance ``b`` to the nearest booth strictly ahead of site ``x`` (``None``: no booth).

        >>> Ring(10, (7,), 2, 0).booth_distance(7)
        10
        """
        return self._booth_distances[x % self.sites]

    @cached_property
    def _booth_distances(self) -> tuple[int | None, ...]:
        """``booth_distance`` of every site: the smallest ``k >= 1`` with ``x + k`` a booth.

        One pass backwards around the ring from a booth: ``x`` is at distance 1 when
        ``x + 1`` is a booth, else one more than ``x + 1``.
        """
        if not self.booths:
            return (None,) * self.sites
        dist: list[int | None] = [None] * self.sites
        d, start = 0, self.booths[0]
        for k in range(1, self.sites + 1):
            x = (start - k) % self.sites
            d = 1 if (x + 1) % self.sites in self.booth_set else d + 1
            dist[x] = d
        return tuple(dist)


def _waits(t_wait: object, booths: int) -> tuple[int, ...]:
    """One checked wait per booth from one integer or a sequence of one per booth.

    >>> _waits(2, 3), _waits([1, 0], 2)
    ((2, 2, 2), (1, 0))
    >>> _waits([1], 2)
    Traceback (most recent call last):
    ...
    recurrence.errors.ModelError: t_wait gives 1 waits for 2 booths (give one, or one per booth)
    """
    if isinstance(t_wait, str | bytes) or not isinstance(t_wait, int | Sequence):
        raise ModelTypeError(f"t_wait must be an integer or one integer per booth, got {show(t_wait)}")
    if not isinstance(t_wait, Sequence):
        return (check_int("t_wait", t_wait, minimum=0, maximum=MAX_T_WAIT),) * booths
    if len(t_wait) != booths:
        raise ModelError(f"t_wait gives {len(t_wait)} waits for {booths} booths (give one, or one per booth)")
    return tuple(check_int("t_wait", w, minimum=0, maximum=MAX_T_WAIT) for w in t_wait)


def check_rule(rule: object) -> str:
    """``rule`` if it names a rule of :data:`recurrence.rules.RULES`.

    >>> check_rule("nagel")
    Traceback (most recent call last):
    ...
    recurrence.errors.ModelError: unknown rule 'nagel' (known: fi, tollbooth)
    """
    if not isinstance(rule, str) or rule not in RULE_NAMES:
        raise ModelError(f"unknown rule {show(rule)} (known: {', '.join(sorted(RULE_NAMES))})")
    return rule


def check_ring(ring: object, name: str = "ring") -> Ring:
    """``ring`` if it is a :class:`Ring`.

    >>> check_ring("12")
    Traceback (most recent call last):
    ...
    recurrence.errors.ModelTypeError: ring must be a Ring, got '12'
    """
    if not isinstance(ring, Ring):
        raise ModelTypeError(f"{name} must be a Ring, got {show(ring)}")
    return ring


_WAIT_DIGITS = len(str(MAX_T_WAIT))
"""The most significant digits a wait may have: those of :data:`MAX_T_WAIT` (a longer run is refused unread)."""


def _decimal(digits: str) -> int | None:
    """The value of a run of ASCII digits; ``None`` when it has more significant digits than
    :data:`MAX_T_WAIT`, the largest count the model allows (a value of as many digits is read; the
    caller compares it with its bound).

    >>> _decimal("007"), _decimal("9" * 40), _decimal(str(MAX_T_WAIT)) == MAX_T_WAIT
    (7, None, True)
    """
    significant = digits.lstrip("0") or "0"
    return int(significant) if len(significant) <= _WAIT_DIGITS else None


@dataclass(frozen=True)
class State:
    """An immutable, hashable ring state.

    ``cells[x]`` is :data:`EMPTY` for an empty site, else the wait of the car
    there (``0`` off booths).  A state does not know its ring; use
    :func:`parse_state` to build a checked one from text.

    Raises
    ------
    ModelTypeError
        If ``cells`` is not a tuple of ints.
    ModelError
        If a cell is below :data:`EMPTY`.

    Examples
    --------
    >>> s = State((1, -1, 0))
    >>> s.cars, s.n_cars
    ((0, 2), 2)
    >>> s
    State('[1:1]01')
    """

    cells: tuple[int, ...]

    def __repr__(self) -> str:
        """The text notation of docs/model.md as far as a state knows it: ``0`` empty, ``1`` a car, ``[1:c]``
        a car waiting ``c > 0`` on a booth (the ring's other booth sites are written in brackets by
        :func:`format_state`, which knows them)."""
        text = "".join("0" if c == EMPTY else "1" if c == 0 else f"[1:{c}]" for c in self.cells)
        return f"State({text!r})"

    def __post_init__(self) -> None:
        cells: object = self.cells
        if not isinstance(cells, tuple):
            raise ModelTypeError(f"cells must be a tuple of ints, got {show(cells)}")
        if not all(type(c) is int for c in cells):
            raise ModelTypeError(f"cells must hold ints, got {show(next(c for c in cells if type(c) is not int))}")
        if cells and min(cells) < EMPTY:
            raise ModelError(f"a cell is {EMPTY} (empty) or a wait >= 0, got {min(cells)}")

    @classmethod
    def from_cars(
        cls, sites: int, cars: Iterable[int], waits: Mapping[int, int] | None = None
    ) -> State:
        """A state from car sites and the waits of booth cars.

        Raises
        ------
        ModelError
            For a site outside ``0 … sites-1``, a car given twice, a wait below 0 or a
            wait on a site without a car (:class:`ModelTypeError` for a wrong type).

        Examples
        --------
        >>> State.from_cars(4, [0, 2], {2: 1}).cells
        (0, -1, 1, -1)
        >>> State.from_cars(4, [0, 0])
        Traceback (most recent call last):
        ...
        recurrence.errors.ModelError: car site 0 is given more than once
        """
        check_int("sites", sites, minimum=1, maximum=MAX_SITES)
        if isinstance(cars, str | bytes) or not isinstance(cars, Iterable):
            raise ModelTypeError(f"cars must be an iterable of site indices, got {show(cars)}")
        if waits is not None and not isinstance(waits, Mapping):
            raise ModelTypeError(f"waits must be a mapping from site to wait, got {show(waits)}")
        cells = [EMPTY] * sites
        for x in cars:
            if cells[check_int("car site", x, minimum=0, maximum=sites - 1)] != EMPTY:
                raise ModelError(f"car site {x} is given more than once")
            cells[x] = 0
        for x, c in (waits or {}).items():
            if cells[check_int("wait site", x, minimum=0, maximum=sites - 1)] == EMPTY:
                raise ModelError(f"waits gives site {x} a wait but cars puts no car there")
            cells[x] = check_int(f"the wait at site {x}", c, minimum=0)
        return cls(tuple(cells))

    @property
    def cars(self) -> tuple[int, ...]:
        """Sites holding a car, in increasing order."""
        return tuple(x for x, c in enumerate(self.cells) if c != EMPTY)

    @property
    def n_cars(self) -> int:
        """Number of cars."""
        return sum(c != EMPTY for c in self.cells)

    def occupied(self, x: int) -> bool:
        """Whether site ``x`` (taken modulo ``N``) holds a car."""
        return self.cells[x % len(self.cells)] != EMPTY


_TOKEN = re.compile(r"\s*(?:(0|1)|\[(0|1)(?::([0-9]+))?\])")


def parse_state(ring: Ring, text: str) -> State:
    """Parse the text notation of docs/model.md into a checked :class:`State`.

    One token per site: ``0`` empty, ``1`` car; on booth sites ``[0]``,
    ``[1]`` (ready car) or ``[1:c]`` (wait ``0 < c <= t_wait``).  Whitespace
    between tokens is ignored, so aligned diagrams parse back.

    Raises
    ------
    ModelError
        For an unknown token, a wrong number of sites, brackets off the booth
        sites (or a booth site without brackets), a wait larger than
        ``t_wait`` or a wait on an empty site; :class:`ModelTypeError` when
        ``ring`` is not a :class:`Ring` or ``text`` not a ``str``.

    Examples
    --------
    >>> ring = Ring(10, (7,), vmax=2, t_wait=0)
    >>> parse_state(ring, "1100101[1]00").cars
    (0, 1, 4, 6, 7)
    >>> parse_state(ring, "1100101100")
    Traceback (most recent call last):
    ...
    recurrence.errors.ModelError: site 7 is a booth and must be written in brackets ([0], [1] or [1:c])
    """
    check_ring(ring)
    cells: list[int] = []
    pos, text = 0, check_text("text", text).strip()
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None:
            raise ModelError(f"cannot read the state at character {pos + 1}: {text[pos:pos + 8]!r}")
        cells.append(_token_cell(ring, len(cells), m))
        pos = m.end()
    if len(cells) != ring.sites:
        raise ModelError(f"the state has {len(cells)} sites but the ring has {ring.sites}")
    return State(tuple(cells))


def _token_cell(ring: Ring, x: int, m: re.Match[str]) -> int:
    plain, bracket, wait = m.group(1), m.group(2), m.group(3)
    on_booth = x in ring.booth_set
    if plain is not None:
        if on_booth:
            raise ModelError(
                f"site {x} is a booth and must be written in brackets ([0], [1] or [1:c])"
            )
        return EMPTY if plain == "0" else 0
    if not on_booth:
        raise ModelError(f"site {x} is not a booth but is written in brackets")
    if wait is None:
        return EMPTY if bracket == "0" else 0
    c = _decimal(wait)
    if bracket == "0":
        raise ModelError(f"site {x} is empty but carries a wait ({show(m.group(0).strip())[1:-1]})")
    if c == 0:
        raise ModelError(f"site {x}: a ready car is written [1], not [1:0]")
    if c is None or c > ring.wait_at(x):
        own = "" if ring.equal_waits else " of its booth"
        raise ModelError(f"site {x}: wait {c if c is not None else show(wait)} is larger than "
                         f"t_wait = {ring.wait_at(x)}{own}")
    return c


def format_state(ring: Ring, state: State, *, align: bool = False) -> str:
    """The text notation of a state (inverse of :func:`parse_state`).

    Parameters
    ----------
    align : bool
        Pad every booth token to the same width so that the lines of a
        space-time diagram line up (the padding is whitespace, which
        :func:`parse_state` ignores).

    Examples
    --------
    >>> ring = Ring.uniform(12, 2, vmax=3, t_wait=2)
    >>> s = parse_state(ring, "[0]01110[1:1]00101")
    >>> format_state(ring, s)
    '[0]01110[1:1]00101'
    >>> format_state(ring, s, align=True)
    '[0]  01110[1:1]00101'
    """
    check_state(ring, state)
    width = len(f"[1:{ring.t_wait}]") if ring.t_wait > 0 else 3
    out = []
    for x, c in enumerate(state.cells):
        if x in ring.booth_set:
            token = "[0]" if c == EMPTY else ("[1]" if c == 0 else f"[1:{c}]")
            out.append(token.ljust(width) if align else token)
        else:
            out.append("0" if c == EMPTY else "1")
    return "".join(out)


def check_state(ring: object, state: object) -> None:
    """Refuse a ``state`` that is not a :class:`State` of ``ring`` (the one check of a state, for any size).

    >>> check_state(Ring(4, (0,), 1, 1), State((2, -1, -1, -1)))
    Traceback (most recent call last):
    ...
    recurrence.errors.ModelError: site 0: wait 2 is not allowed (at most 1 there)
    """
    ring = check_ring(ring)
    if not isinstance(state, State):
        hint = " (parse text with parse_state)" if isinstance(state, str) else ""
        raise ModelTypeError(f"state must be a State, got {show(state)}{hint}")
    if len(state.cells) != ring.sites:
        raise ModelError(f"the state has {len(state.cells)} sites but the ring has {ring.sites}")
    cells = state.cells  # every cell is at least EMPTY: only a wait can exceed its site's limit
    waits = len(cells) - cells.count(0) - cells.count(EMPTY)
    on_booths = [b for b in ring.booths if cells[b] > 0]
    if waits > len(on_booths) or any(cells[b] > ring.wait_at(b) for b in on_booths):
        x = next(x for x, c in enumerate(cells) if c > ring.wait_at(x))  # the first, in site order
        raise ModelError(f"site {x}: wait {cells[x]} is not allowed (at most {ring.wait_at(x)} there)")


@dataclass(frozen=True)
class StepResult:
    """One application of ``T``.

    Attributes
    ----------
    state : State
        The state at time ``t + 1``.
    speeds : tuple of int
        ``speeds[i]`` is the speed of the car at site ``before.cars[i]``
        during the step (cars in increasing site order at time ``t``).
    """

    state: State
    speeds: tuple[int, ...]

    @property
    def moves(self) -> int:
        """Total car movement ``Σ_i v_i`` of the step."""
        return sum(self.speeds)
