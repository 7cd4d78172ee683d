"""The rules ``T``: each variant of the model defined once, with its fast kernels beside it.

A :class:`Rule` is a name, a *reference* speed rule in plain Python (the
definition, docs/model.md "One step of T" and "The fi rule"), and optionally
two fast kernels that every engine uses and that the tests hold equal to the
reference on every state of every small ring:

- the *site-major* kernel: every site's speed for ``M`` states stored as
  ``(N, M)`` arrays (:mod:`recurrence.batch`, the state-space engine);
- the *car-major* kernel: every car's speed for ``R`` rows of ``n`` cars
  (:mod:`recurrence.ensemble`, the large-ring engine).

What a step does after the speeds are known is shared by every rule
(:func:`reference_move`): cars move together, a car that moved onto booth ``b``
gets that booth's wait ``t_b``, a car that stayed on a booth counts down.

:data:`RULES` holds the rules by name; :data:`DEFAULT_RULE` (``"tollbooth"``) is
the paper's.  A rule without a kernel still runs everywhere: the engines fall
back to its reference speeds, state by state, and refuse up front a batch too
large for that (:func:`check_reference_batch`).

:func:`step` is the reference step ``T`` (docs/model.md, "One step of T"): the
rule's reference speeds, then :func:`reference_move`.  Every faster path in the
package (the batched numpy step, the state-space engine, the large ring engine)
is tested for equality against it, so it is kept plain and obviously right
rather than fast.

:func:`geometry` is the one per-ring table of what every engine needs of the
booths: per site the cap ``min(V_max, b)``, whether it is a booth, and the wait a
car gets on arriving there; :func:`wait_dtype` and :func:`speed_dtype` are the
integer types the array engines store waits and speeds in.

Examples
--------
>>> sorted(RULES)
['fi', 'tollbooth']
>>> from recurrence.model import Ring, parse_state
>>> ring = Ring(10, (7,), vmax=2, t_wait=0)
>>> s = parse_state(ring, "1100101[1]00")
>>> RULES["tollbooth"].speeds(ring, s, s.cars), RULES["fi"].speeds(ring, s, s.cars)
((2, 2, 1, 1, 2), (0, 2, 1, 0, 2))
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING, Any

from recurrence.errors import ModelError, ResourceError
from recurrence.model import EMPTY, RULE_NAMES, Ring, State, StepResult, check_state

if TYPE_CHECKING:  # numpy is loaded by the first kernel or table, not by importing the rules
    import numpy as np
    import numpy.typing as npt

    IntArray = npt.NDArray[np.signedinteger[Any]]
    BoolArray = npt.NDArray[np.bool_]

__all__ = [
    "DEFAULT_RULE",
    "REFERENCE_CELLS",
    "RULES",
    "WAIT_LIMIT",
    "Geometry",
    "Rule",
    "check_reference_batch",
    "fi_speeds",
    "gaps",
    "geometry",
    "narrowest_int",
    "reference_move",
    "rule_of",
    "speed_dtype",
    "step",
    "tollbooth_speeds",
    "wait_dtype",
]

DEFAULT_RULE = "tollbooth"
"""The paper's rule: Fukui–Ishibashi speeds, the green wave, tollbooths."""

WAIT_LIMIT = 2**62
"""Largest ``t_wait`` (and ``V_max``, ``N``) the array engines store: ``int64`` with room for ``+ 1``."""

REFERENCE_CELLS = 2_000_000
"""The most cells (states times sites) an engine steps with a rule's reference speeds in one batch."""

ReferenceSpeeds = Callable[[Ring, State, Sequence[int]], tuple[int, ...]]
"""``(ring, state, cars) -> speeds``: the speed of each car of ``cars`` (its sites, increasing)."""

SiteKernel = Callable[["Geometry", "BoolArray", "IntArray"], "IntArray"]
"""``(geometry, occupied, wait) -> speed``, all site-major ``(N, M)``; ``0`` on empty sites."""

CarKernel = Callable[["IntArray", "IntArray", "BoolArray", int], "IntArray"]
"""``(cap, gap, ready, vmax) -> speed``, all car-major ``(R, n)`` with ``0 < n < N``: each car's
``min(V_max, b)``, its gap, whether it may move (not waiting on a booth)."""


@dataclass(frozen=True)
class Rule:
    """One variant of the rule ``T``.

    Attributes
    ----------
    name : str
        The name used by ``Ring(..., rule=name)``, the JSON and ``--rule``.
    speeds : callable
        The reference speed rule ``(ring, state, cars) -> speeds``; the definition.
    summary : str
        One line saying what the rule does.
    site_major, car_major : callable or None
        The fast kernels (``None``: the engines run :attr:`speeds` instead).
    """

    name: str
    speeds: ReferenceSpeeds
    summary: str
    site_major: SiteKernel | None = None
    car_major: CarKernel | None = None


def rule_of(ring: Ring) -> Rule:
    """The :class:`Rule` a ring runs.

    >>> rule_of(Ring(4, (), 1, 0, rule="fi")).summary
    'Fukui–Ishibashi speeds without the green wave: a car directly behind another stays'
    """
    return RULES[ring.rule]


# --- the reference ---------------------------------------------------------------------------


def gaps(ring: Ring, cars: Sequence[int]) -> list[int]:
    """Each car's gap: empty sites up to the next car (``N - 1`` for a car alone).

    >>> gaps(Ring(10, (), 1, 0), [0, 1, 4])
    [0, 2, 5]
    """
    n, sites = len(cars), ring.sites
    return [(cars[(i + 1) % n] - cars[i] - 1) % sites if n > 1 else sites - 1 for i in range(n)]


def _limit(ring: Ring, x: int) -> int:
    """``min(V_max, b)`` at site ``x``."""
    b = ring.booth_distance(x)
    return ring.vmax if b is None else min(ring.vmax, b)


def _waiting(ring: Ring, state: State, x: int) -> bool:
    return x in ring.booth_set and state.cells[x] > 0


def tollbooth_speeds(ring: Ring, state: State, cars: Sequence[int]) -> tuple[int, ...]:
    """The paper's speeds (docs/model.md, "One step of T", rules 1–3), settled from each leader backwards.

    >>> ring = Ring(10, (), vmax=2, t_wait=0)
    >>> tollbooth_speeds(ring, State((0, 0, -1, -1, 0, -1, -1, -1, -1, -1)), [0, 1, 4])
    (2, 2, 2)
    """
    n = len(cars)
    if n == 0:
        return ()
    if n == ring.sites:
        return (0,) * n
    gap = gaps(ring, cars)
    leader = next(i for i in range(n) if gap[i] >= 1)
    speed = [0] * n
    for k in range(n):  # from a leader backwards around the ring
        i = (leader - k) % n
        x = cars[i]
        if _waiting(ring, state, x):
            speed[i] = 0
        elif gap[i] >= 1:
            speed[i] = min(_limit(ring, x), gap[i])
        else:
            speed[i] = min(speed[(i + 1) % n], _limit(ring, x))
    return tuple(speed)


def fi_speeds(ring: Ring, state: State, cars: Sequence[int]) -> tuple[int, ...]:
    """Fukui–Ishibashi speeds with booths, no green wave (docs/model.md, "The fi rule").

    A booth car that waits stays; every other car moves ``min(V_max, g, b)``, so a
    car with a car directly ahead (``g = 0``) stays.

    >>> ring = Ring(10, (), vmax=2, t_wait=0, rule="fi")
    >>> fi_speeds(ring, State((0, 0, -1, -1, 0, -1, -1, -1, -1, -1)), [0, 1, 4])
    (0, 2, 2)
    """
    return tuple(0 if _waiting(ring, state, x) else min(_limit(ring, x), g)
                 for x, g in zip(cars, gaps(ring, cars), strict=True))


def reference_move(ring: Ring, state: State, cars: Sequence[int], speeds: Sequence[int]) -> State:
    """Rule 4, shared by every rule: move every car; set or count down the waits on booths.

    A car that moved onto booth ``b`` gets its wait ``t_b``; a car that stayed on a
    booth gets ``max(c - 1, 0)``; cars off booths carry no wait.

    >>> ring = Ring(4, (2,), vmax=2, t_wait=3)
    >>> reference_move(ring, State((0, -1, -1, -1)), [0], [2]).cells
    (-1, -1, 3, -1)
    """
    cells = [EMPTY] * ring.sites
    for x, v in zip(cars, speeds, strict=True):
        y = (x + v) % ring.sites
        if y not in ring.booth_set:
            cells[y] = 0
        elif v > 0:
            cells[y] = ring.wait_at(y)
        else:
            cells[y] = max(state.cells[x] - 1, 0)
    return State(tuple(cells))


def step(ring: Ring, state: State) -> StepResult:
    """The reference implementation of one timestep ``T`` of the ring's rule (docs/model.md, "One step of T").

    Every speed is computed from the state at time ``t`` (parallel update) by the
    rule's reference speeds (:mod:`recurrence.rules`); for the paper's rule:

    1. a car on a booth with wait ``c > 0`` does not move;
    2. otherwise a cluster leader (gap ``g >= 1``) moves ``min(V_max, g, b)``;
    3. otherwise a car moves ``min(v_j, b)``, ``v_j`` the speed of the car ahead
       (green wave), where ``b`` is the distance to the nearest booth ahead;
    4. (every rule) a car that moved onto booth ``b`` gets its wait ``t_b``; a car
       that stayed on a booth gets ``max(c - 1, 0)``.

    Examples
    --------
    The paper's example (``N = 10``, booth at 7, ``V_max = 2``, ``t_wait = 0``):

    >>> from recurrence.model import format_state, parse_state
    >>> ring = Ring(10, (7,), vmax=2, t_wait=0)
    >>> r = step(ring, parse_state(ring, "1100101[1]00"))
    >>> format_state(ring, r.state), r.speeds
    ('0011010[1]01', (2, 2, 1, 1, 2))
    """
    check_state(ring, state)
    cars = state.cars
    speeds = rule_of(ring).speeds(ring, state, cars)
    return StepResult(reference_move(ring, state, cars, speeds), speeds)


# --- the per-ring geometry -------------------------------------------------------------------


@dataclass(frozen=True)
class Geometry:
    """What every engine needs of one ring's booths, computed once per ring (:func:`geometry`).

    Attributes
    ----------
    caps : ndarray of int64, shape (N,)
        ``min(V_max, N, b(x))``: no car at ``x`` moves further.
    booth : ndarray of bool, shape (N,)
        Whether each site is a booth.
    arrive : ndarray of int64, shape (2N,)
        The wait a car gets on moving onto site ``y mod N`` (``t_b`` on booth ``b``, else ``0``);
        indexed by ``x + v < 2N``.
    vmax : int
        ``min(V_max, N)``.
    """

    ring: Ring
    caps: npt.NDArray[np.int64]
    booth: BoolArray
    arrive: npt.NDArray[np.int64]
    vmax: int

    @property
    def limit(self) -> npt.NDArray[np.int64]:
        """The largest wait a car may carry on each site (``t_b`` on booths, ``0`` elsewhere)."""
        return self.arrive[: self.ring.sites]


@lru_cache(maxsize=32)
def geometry(ring: Ring) -> Geometry:
    """The :class:`Geometry` of ``ring`` (cached).

    >>> g = geometry(Ring(6, (1, 3), vmax=2, t_wait=(4, 5)))
    >>> g.caps.tolist(), g.booth.tolist(), g.limit.tolist()
    ([1, 2, 1, 2, 2, 2], [False, True, False, True, False, False], [0, 4, 0, 5, 0, 0])
    """
    import numpy as np

    sites, vmax = ring.sites, min(ring.vmax, ring.sites)
    caps = np.full(sites, vmax, dtype=np.int64)
    booth = np.zeros(sites, dtype=np.bool_)
    arrive = np.zeros(2 * sites, dtype=np.int64)
    if ring.booths:
        booths = np.asarray(ring.booths, dtype=np.int64)
        x = np.arange(sites, dtype=np.int64)
        ahead = np.concatenate([booths, booths[:1] + sites])  # first booth > x, else the first + N
        caps = np.minimum(caps, ahead[np.searchsorted(booths, x, side="right")] - x)
        booth[booths] = True
        waits = np.asarray(ring.waits, dtype=np.int64)
        arrive[booths], arrive[booths + sites] = waits, waits
    for a in (caps, booth, arrive):
        a.setflags(write=False)
    return Geometry(ring, caps, booth, arrive, vmax)


def check_reference_batch(ring: Ring, states: int, kernel: str) -> None:
    """Refuse up front a batch too large to step with the reference speeds of a rule without ``kernel``.

    >>> check_reference_batch(Ring(10, (), 1, 0), 10**6, "site-major")  # the paper's rule has kernels
    >>> check_reference_batch(Ring(1000, (), 1, 0, rule="fi"), 10**4, "site-major")
    """
    rule = rule_of(ring)
    if getattr(rule, kernel.replace("-", "_")) is None and states * ring.sites > REFERENCE_CELLS:
        raise ResourceError(f"rule {rule.name!r} has no {kernel} kernel: its reference step on {states:,} states of "
                            f"{ring.sites} sites is above the {REFERENCE_CELLS:,} cells it is run on")


# --- the integer types of the array engines --------------------------------------------------


def narrowest_int(largest: int, what: str) -> type[np.signedinteger[Any]]:
    """The narrowest signed numpy integer type holding ``-1 … largest``.

    Raises
    ------
    ModelError
        If ``largest`` exceeds :data:`WAIT_LIMIT`, naming ``what``.

    Examples
    --------
    >>> [narrowest_int(v, "x").__name__ for v in (127, 128, 32768, 2**31)]
    ['int8', 'int16', 'int32', 'int64']
    >>> narrowest_int(2**70, "t_wait")
    Traceback (most recent call last):
    ...
    recurrence.errors.ModelError: t_wait = 1180591620717411303424 is above the array engines' limit 2^62
    """
    import numpy as np

    if largest > WAIT_LIMIT:
        raise ModelError(f"{what} = {largest} is above the array engines' limit 2^62")
    return next(t for t in (np.int8, np.int16, np.int32, np.int64) if largest <= np.iinfo(t).max)


def wait_dtype(ring: Ring) -> type[np.signedinteger[Any]]:
    """The integer type of the waits of ``ring``'s states in the array engines: holds ``0 … t_wait``.

    Every array of waits handed to :func:`recurrence.batch.batch_step` or built from a
    :class:`~recurrence.indexing.StateIndex` uses it.

    Raises
    ------
    ModelError
        If ``t_wait`` exceeds :data:`WAIT_LIMIT`.

    Examples
    --------
    >>> [wait_dtype(Ring(3, (0,), 2, w)).__name__ for w in (127, 128, 32767, 32768, 2**31)]
    ['int8', 'int16', 'int16', 'int32', 'int64']
    """
    return narrowest_int(ring.t_wait, "t_wait")


def speed_dtype(ring: Ring) -> type[np.signedinteger[Any]]:
    """The integer type of car speeds: holds ``0 … min(V_max, N)`` (no car moves ``N`` sites or more).

    Examples
    --------
    >>> [speed_dtype(Ring(n, (), v, 0)).__name__ for n, v in ((5, 10**6), (200, 127), (200, 128))]
    ['int8', 'int8', 'int16']
    """
    return narrowest_int(min(ring.vmax, ring.sites), "min(V_max, N)")


# --- the kernels -----------------------------------------------------------------------------


def _room(occupied: BoolArray, vmax: int, dtype: Any) -> IntArray:
    """Empty sites directly ahead of each site, capped at ``vmax`` (``0`` when ``x + 1`` holds a car)."""
    import numpy as np

    room = np.full(occupied.shape, vmax, dtype=dtype)
    for k in range(min(vmax, occupied.shape[0]), 0, -1):
        room[np.roll(occupied, -k, axis=0)] = k - 1
    return room


def _tollbooth_site_major(geo: Geometry, occupied: BoolArray, wait: IntArray) -> IntArray:
    """The paper's speeds site-major: each car's own bound, then the green wave from each leader backwards."""
    import numpy as np

    n, dtype = geo.ring.sites, _speed_dtype(geo)
    caps = geo.caps.astype(dtype)[:, None]
    follower = np.roll(occupied, -1, axis=0)
    own = np.where(follower, caps, np.minimum(_room(occupied, geo.vmax, dtype), caps))
    own[(wait > 0) & occupied] = 0
    own[~occupied] = 0
    speed = own.copy()
    for _ in range(2):  # two passes settle every cluster, including one across site N-1 -> 0
        for x in range(n - 1, -1, -1):
            ahead = (x + 1) % n
            speed[x] = np.where(follower[x], np.minimum(own[x], speed[ahead]), own[x])
    speed[~occupied] = 0
    speed[:, occupied.all(axis=0)] = 0  # a full ring has no leader and does not move
    return speed


def _fi_site_major(geo: Geometry, occupied: BoolArray, wait: IntArray) -> IntArray:
    """The fi speeds site-major: ``min(cap, room)``, ``0`` for a waiting car and on empty sites."""
    import numpy as np

    dtype = _speed_dtype(geo)
    speed: IntArray = np.minimum(_room(occupied, geo.vmax, dtype), geo.caps.astype(dtype)[:, None])
    speed[(wait > 0) | ~occupied] = 0
    return speed


def _speed_dtype(geo: Geometry) -> Any:
    return speed_dtype(geo.ring)


def _tollbooth_car_major(cap: IntArray, gap: IntArray, ready: BoolArray, vmax: int) -> IntArray:
    """The paper's speeds car-major: suffix minima of the own bounds up to each cluster's leader."""
    import numpy as np

    follower = gap == 0
    own: IntArray = np.minimum(cap, gap + follower * cap.dtype.type(vmax))
    own *= ready
    followers = int(np.count_nonzero(follower))
    if followers == 0:
        return own
    if followers * 5 < follower.size:
        return _pointer_jump(own, follower)
    return _segmented_scan(own, follower, vmax, own.shape[1])


def _fi_car_major(cap: IntArray, gap: IntArray, ready: BoolArray, vmax: int) -> IntArray:
    """The fi speeds car-major: ``min(cap, gap)`` for a car that may move, else ``0``."""
    import numpy as np

    own: IntArray = np.minimum(cap, gap)
    own *= ready
    return own


def _pointer_jump(own: IntArray, follower: BoolArray) -> IntArray:
    """Suffix minima by pointer doubling over the followers only (few followers).

    Invariant: ``val[i] = min(own[i .. ptr[i]-1])``; a follower whose pointer
    reaches its leader is final.  ``ceil(log2(longest cluster))`` rounds.
    """
    import numpy as np

    n = own.shape[1]
    val = own.ravel()  # a copy-free view; ``own`` is ours
    todo = np.flatnonzero(follower.ravel())
    ptr = todo + 1
    ptr[todo % n == n - 1] -= n  # the car ahead of the last car is car 0 of the row
    nxt = np.arange(val.size, dtype=np.int64)
    nxt[todo] = ptr
    is_leader = ~follower.ravel()
    while todo.size:
        ahead = nxt[todo]
        val[todo] = np.minimum(val[todo], val[ahead])
        nxt[todo] = nxt[ahead]
        todo = todo[~is_leader[ahead]]
    return own


def _segmented_scan(own: IntArray, follower: BoolArray, vmax: int, n: int) -> IntArray:
    """Suffix minima by one ``minimum.accumulate`` over the reversed cars (many followers).

    Every cluster is lifted by an offset that decreases cluster by cluster in
    the reversed order, so the running minimum restarts at each leader.  The
    cars behind a row's last leader belong to the cluster of car 0's leader,
    across the end of the array: they take at most car 0's speed.
    """
    import numpy as np

    dtype = np.int32 if (vmax + 1) * (n + 1) < 2**31 else np.int64
    cluster = np.cumsum(~follower[:, ::-1], axis=1, dtype=dtype)
    lift = (n - cluster) * (vmax + 1)
    rev = np.add(own[:, ::-1], lift)
    np.minimum.accumulate(rev, axis=1, out=rev)
    rev -= lift
    speeds = np.ascontiguousarray(rev[:, ::-1], dtype=own.dtype)
    tail = cluster[:, ::-1] == 0
    np.minimum(speeds, speeds[:, :1] + (~tail) * own.dtype.type(vmax + 1), out=speeds)
    return speeds


_DEFINED = {
    rule.name: rule
    for rule in (
        Rule("tollbooth", tollbooth_speeds,
             "the paper's rule: Fukui–Ishibashi speeds, the green wave, no car passes a booth",
             _tollbooth_site_major, _tollbooth_car_major),
        Rule("fi", fi_speeds,
             "Fukui–Ishibashi speeds without the green wave: a car directly behind another stays",
             _fi_site_major, _fi_car_major),
    )
}

RULES: dict[str, Rule] = {name: _DEFINED[name] for name in RULE_NAMES}
"""Every rule by name, one for each of :data:`recurrence.model.RULE_NAMES` (the names ``Ring(..., rule=name)``
accepts; a name without a definition here fails on import)."""
