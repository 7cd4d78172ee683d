"""The rule as a local rule on lifted configurations: every car carries its displacement.

A family of rings (:class:`Family`) is one ring per ``K >= 1``: ``K`` blocks of ``spacing`` sites with a
booth on each block's first site (the paper's uniform placement), or, without booths, ``K`` sites.  A
site's *phase* is its index modulo the family's :attr:`~Family.period`.

Give every site a *lifted symbol* ``(cell, d)``: its cell as in :attr:`recurrence.model.State.cells` and
the displacement ``d`` of its car in this step (``0`` on an empty site).  The speeds of docs/model.md,
"One step of T", then become one local check of ``V_max + 1`` sites (:func:`consistent`): a waiting car
has ``d = 0``; a leader (gap ``g >= 1``) has ``d = min(b, g)`` with ``b`` the site's :meth:`Family.cap`;
a car directly behind another has ``d = min(d_ahead, b)`` under rule ``tollbooth`` and ``d = 0`` under
rule ``fi``.  The next state is local too (:func:`image_cell`): a car arrives at ``j`` from ``j - v``
when that car has ``d = v``.

On a ring with an empty site the lifted symbols consistent at every site are exactly the true lift
(:func:`lift`, from the rule's reference speeds).  On a full ring rule ``tollbooth``'s follower equation
is cyclic and also accepts "every car has the same ``d >= 1``"; those spurious lifts are exactly the
all-occupied sequences without a symbol of ``d = 0``, and :func:`is_true_lift_walk` excludes them.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from recurrence.errors import ModelError
from recurrence.model import EMPTY, Ring, State, check_rule, check_state
from recurrence.validate import check_int

__all__ = [
    "CHECK_WIDTH",
    "IMAGE_REACH",
    "Family",
    "Symbol",
    "consistent",
    "image_cell",
    "is_true_lift_walk",
    "lift",
    "symbols",
]

Symbol = tuple[int, int]
"""``(cell, d)``: the cell as in ``State.cells`` (:data:`~recurrence.model.EMPTY` or the car's wait) and
the car's displacement this step, ``0 … V_max`` (an empty site is ``(EMPTY, 0)``)."""

MAX_FAMILY = 64
"""The largest ``spacing``, ``V_max`` and ``t_wait`` of a family (its graphs grow with all three)."""


@dataclass(frozen=True)
class Family:
    """A family of rings, one per ``K >= 1``: ``K`` blocks of ``spacing`` sites, a booth on each block's
    first site (phase 0); ``spacing=None`` means no booths, one site per block (``N = K``).

    Raises
    ------
    ModelError
        For a parameter out of range or an unknown rule.

    Examples
    --------
    >>> f = Family(3, vmax=2, t_wait=1)
    >>> f.ring(2).booths, [f.cap(r) for r in range(3)], f.cells(0), f.cells(1)
    ((0, 3), [2, 2, 1], (0, 1), (0,))
    >>> Family(None, 2, 0).ring(5).booths, Family(None, 2, 0).period
    ((), 1)
    """

    spacing: int | None
    vmax: int
    t_wait: int
    rule: str = "tollbooth"

    def __post_init__(self) -> None:
        if self.spacing is not None:
            check_int("spacing", self.spacing, minimum=1, maximum=MAX_FAMILY)
        check_int("vmax", self.vmax, minimum=1, maximum=MAX_FAMILY)
        check_int("t_wait", self.t_wait, minimum=0, maximum=MAX_FAMILY)
        check_rule(self.rule)

    @property
    def period(self) -> int:
        """Sites per block: ``spacing``, or 1 without booths."""
        return 1 if self.spacing is None else self.spacing

    def ring(self, blocks: int) -> Ring:
        """The ring of ``blocks`` blocks (``N = blocks · period``)."""
        check_int("blocks", blocks, minimum=1)
        if self.spacing is None:
            return Ring(blocks, (), self.vmax, self.t_wait, self.rule)
        return Ring.uniform(blocks * self.spacing, blocks, self.vmax, self.t_wait, self.rule)

    def is_booth(self, phase: int) -> bool:
        """Whether a site of this phase is a booth."""
        return self.spacing is not None and phase % self.spacing == 0

    def cap(self, phase: int) -> int:
        """``min(V_max, b)``: ``b`` the distance to the next booth strictly ahead (none: ``V_max``)."""
        if self.spacing is None:
            return self.vmax
        return min(self.vmax, self.spacing - phase % self.spacing)

    def cells(self, phase: int) -> tuple[int, ...]:
        """The cell values a car takes on a site of this phase: its waits ``0 … t_wait`` on a booth, else 0."""
        return tuple(range(self.t_wait + 1)) if self.is_booth(phase) else (0,)

    def to_dict(self) -> dict[str, Any]:
        """``{"spacing", "vmax", "t_wait", "rule"}`` (``spacing`` null without booths)."""
        return {"spacing": self.spacing, "vmax": self.vmax, "t_wait": self.t_wait, "rule": self.rule}

    @classmethod
    def from_dict(cls, d: Any) -> Family:
        """The inverse of :meth:`to_dict`.

        >>> Family.from_dict(Family(2, 3, 1, "fi").to_dict())
        Family(spacing=2, vmax=3, t_wait=1, rule='fi')
        """
        if not isinstance(d, dict) or not {"spacing", "vmax", "t_wait"} <= set(d):
            raise ModelError("a family record needs 'spacing', 'vmax' and 't_wait'")
        return cls(d["spacing"], d["vmax"], d["t_wait"], d.get("rule", "tollbooth"))

    def describe(self) -> str:
        """The family in words.

        >>> Family(4, 2, 1).describe()
        'booths every 4 sites, V_max = 2, t_wait = 1'
        """
        where = "no booths" if self.spacing is None else f"booths every {self.spacing} sites"
        rule = "" if self.rule == "tollbooth" else f", rule {self.rule}"
        wait = "" if self.spacing is None else f", t_wait = {self.t_wait}"
        return f"{where}, V_max = {self.vmax}{wait}{rule}"


def symbols(family: Family, phase: int) -> tuple[Symbol, ...]:
    """Every lifted symbol a site of this phase can carry (before any check of its neighbours).

    >>> symbols(Family(2, 2, 1), 0)
    ((-1, 0), (0, 0), (0, 1), (0, 2), (1, 0))
    """
    out: list[Symbol] = [(EMPTY, 0)]
    for c in family.cells(phase):
        out.extend((c, d) for d in range(1 if c > 0 else family.cap(phase) + 1))
    return tuple(out)


def CHECK_WIDTH(family: Family) -> int:
    """Sites :func:`consistent` reads: a car's site and the ``V_max`` ahead.

    >>> CHECK_WIDTH(Family(None, 3, 0))
    4
    """
    return family.vmax + 1


def IMAGE_REACH(family: Family) -> int:
    """How far back :func:`image_cell` reads: ``(T x)_j`` depends on lifted ``x_{j - V_max} … x_j``.

    >>> IMAGE_REACH(Family(None, 3, 0))
    3
    """
    return family.vmax


def consistent(family: Family, phase: int, window: Sequence[Symbol]) -> bool:
    """Whether the first site's displacement obeys the rule given the ``V_max`` sites ahead.

    ``window`` holds :func:`CHECK_WIDTH` lifted sites, the first of phase ``phase``.

    Examples
    --------
    >>> f = Family(None, 2, 0)
    >>> consistent(f, 0, [(0, 1), (-1, 0), (0, 2)]), consistent(f, 0, [(0, 2), (-1, 0), (0, 2)])
    (True, False)
    >>> consistent(f, 0, [(0, 2), (0, 2), (-1, 0)]), consistent(Family(None, 2, 0, "fi"), 0, [(0, 2), (0, 2), (-1, 0)])
    (True, False)
    """
    cell, d = window[0]
    if cell == EMPTY:
        return d == 0
    cap = family.cap(phase)
    if cell not in family.cells(phase) or not 0 <= d <= cap:
        return False
    if cell > 0:  # a waiting booth car
        return d == 0
    gap = 0
    while gap < family.vmax and window[gap + 1][0] == EMPTY:
        gap += 1
    if gap >= 1:
        return d == min(cap, gap)
    if family.rule == "fi":
        return d == 0
    return d == min(window[1][1], cap)


def image_cell(family: Family, phase: int, window: Sequence[Symbol]) -> int:
    """The cell of ``T(x)`` at site ``j`` from the lifted ``x`` at ``j - V_max … j`` (``phase``: of ``j``).

    A car arrives from ``j - v`` iff that car has ``d = v``; it gets ``t_wait`` on a booth.  A car at
    ``j`` with ``d = 0`` stays, its wait counted down.

    Examples
    --------
    >>> f = Family(2, 2, 1)
    >>> image_cell(f, 0, [(0, 2), (-1, 0), (-1, 0)]), image_cell(f, 0, [(-1, 0), (-1, 0), (1, 0)])
    (1, 0)
    >>> image_cell(f, 1, [(-1, 0), (0, 2), (0, 1)])
    -1
    """
    vmax = family.vmax
    booth = family.is_booth(phase)
    for v in range(1, vmax + 1):
        cell, d = window[vmax - v]
        if cell != EMPTY and d == v:
            return family.t_wait if booth else 0
    cell, d = window[vmax]
    if cell != EMPTY and d == 0:
        return max(cell - 1, 0)
    return EMPTY


def lift(ring: Ring, state: State) -> tuple[Symbol, ...]:
    """The true lift of ``state``: each site's cell with its car's speed from the rule's reference.

    >>> from recurrence.model import parse_state
    >>> ring = Ring(10, (7,), vmax=2, t_wait=0)
    >>> lift(ring, parse_state(ring, "1100101[1]00"))[:3]
    ((0, 2), (0, 2), (-1, 0))
    """
    from recurrence.rules import rule_of

    check_state(ring, state)
    cars = state.cars
    speed = dict(zip(cars, rule_of(ring).speeds(ring, state, cars), strict=True))
    return tuple((c, speed.get(x, 0)) for x, c in enumerate(state.cells))


def is_true_lift_walk(walk: Sequence[Symbol]) -> bool:
    """Whether a lifted sequence all round a ring, consistent at every site, is a true lift.

    It is unless every site holds a car and no car has ``d = 0`` (the full ring's spurious lifts).

    >>> is_true_lift_walk([(0, 1), (0, 1)]), is_true_lift_walk([(0, 1), (0, 0)]), is_true_lift_walk([(0, 1), (-1, 0)])
    (False, True, True)
    """
    return any(cell == EMPTY or d == 0 for cell, d in walk)
