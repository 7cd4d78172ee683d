"""The paper's claims as checkable predicates on a ring's recurrent states (MODEL.md).

Each claim is a :class:`Claim`: the paper's sentence, how it was made precise,
when it applies (the ring's case and the density's regime), and a check that
returns ``None`` when the claim holds on the ring and a :class:`Witness`
otherwise.  Sector claims look at one ``S(N, n)`` through a :class:`Sector`;
ring claims (the formula's continuity) at the ring's parameters only.

Terms (MODEL.md): a car that may move is *blocked* when ``v < min(V_max, b)``;
its *blocker* is the first waiting car met walking forward through its own
cluster, else the first car ahead of the cluster's leader.  On a full ring
there is no leader: the walk then goes once round the ring, and a ring with no
waiting car gives the car directly ahead (this case is not covered by
MODEL.md; the whole ring is then one cluster, standing on every booth).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction
from functools import cached_property
from itertools import combinations
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from recurrence.batch import batch_speeds, booth_caps, booth_mask
from recurrence.model import EMPTY, ModelError, Ring, State
from recurrence.patterns import LEMMA2_KEY_STEP, check_pattern
from recurrence.statespace import Exploration, explore
from recurrence.theorem import critical_densities, mean_speed, regime, regimes, transition_limits

__all__ = ["CLAIMS", "CLAIM_NAMES", "Claim", "Sector", "Witness", "claim"]

BoolArray = npt.NDArray[np.bool_]


@dataclass(frozen=True)
class Witness:
    """A counterexample: the ring, the car count, the state, and what goes wrong in it.

    ``start`` is where a space-time diagram should begin (the state itself, or
    a state some steps before it for claims about ``T^k(S)``).
    """

    ring: Ring
    cars: int | None
    state: State | None
    note: str
    start: State | None = None


@dataclass(frozen=True)
class Claim:
    """One claim of the paper, made checkable."""

    name: str
    quote: str
    precise: str
    level: Literal["sector", "ring"]
    applies: Callable[[Ring, int], bool]
    check: Callable[[Any], Witness | None]


# --- the recurrent states of one sector, as site-major arrays --------------------------------


@dataclass(frozen=True, eq=False)
class Sector:
    """Recurrent states of one ``S(N, n)``, laid out for vectorized predicates.

    Columns are the recurrent states cycle after cycle (each in orbit order):
    ``occupied`` and ``wait`` are site-major ``(N, R)`` arrays, cycle ``i``
    starts at column ``cycle_starts[i]`` and has ``periods[i]`` states, and
    ``successor[p]`` is the column of ``T`` of column ``p``.  Built from a whole
    exploration (:meth:`from_exploration`) or from given cycles
    (:meth:`from_cycles`, for hand-made examples).
    """

    ring: Ring
    cars: int
    occupied: BoolArray
    wait: npt.NDArray[np.int8]
    cycle_starts: npt.NDArray[np.int64]
    periods: npt.NDArray[np.int64]
    exploration: Exploration | None = None

    @classmethod
    def from_exploration(cls, e: Exploration) -> Sector:
        g = e.graph
        occ, wait = e.index.unrank_batch(g.cycle_states)
        return cls(e.ring, e.cars, occ, wait, np.asarray(g.cycle_starts, dtype=np.int64),
                   np.asarray(g.periods, dtype=np.int64), e)

    @classmethod
    def from_cycles(cls, ring: Ring, cycles: list[list[State]]) -> Sector:
        """A sector holding just the given cycles (each a list of states in orbit order).

        >>> from recurrence.model import parse_state
        >>> ring = Ring.uniform(5, 1, vmax=2, t_wait=1)
        >>> sec = Sector.from_cycles(ring, [[parse_state(ring, "[1]0101"), parse_state(ring, "[1:1]1010")]])
        >>> sec.blocked[:, 0].tolist()
        [True, False, True, False, False]
        """
        states = [s for c in cycles for s in c]
        occ = np.array([[c != EMPTY for c in s.cells] for s in states], dtype=np.bool_).T
        wait = np.array([[max(c, 0) for c in s.cells] for s in states], dtype=np.int8).T
        periods = np.array([len(c) for c in cycles], dtype=np.int64)
        starts = np.concatenate(([0], np.cumsum(periods)[:-1])).astype(np.int64)
        return cls(ring, states[0].n_cars, occ.reshape(ring.sites, -1), wait.reshape(ring.sites, -1),
                   starts, periods)

    @property
    def density(self) -> Fraction:
        return Fraction(self.cars, self.ring.sites)

    @property
    def explored(self) -> Exploration:
        if self.exploration is None:
            raise ModelError("this claim needs the whole state space, not just given cycles")
        return self.exploration

    @cached_property
    def cycle_of(self) -> npt.NDArray[np.int64]:
        return np.repeat(np.arange(self.periods.size), self.periods)

    @cached_property
    def successor(self) -> npt.NDArray[np.int64]:
        starts, periods = self.cycle_starts[self.cycle_of], self.periods[self.cycle_of]
        return starts + (np.arange(self.cycle_of.size) - starts + 1) % periods

    @property
    def arrays(self) -> tuple[BoolArray, npt.NDArray[np.int8]]:
        return self.occupied, self.wait

    @cached_property
    def speed(self) -> npt.NDArray[np.int64]:
        return batch_speeds(self.ring, *self.arrays).astype(np.int64)

    @cached_property
    def waiting(self) -> BoolArray:
        occ, wait = self.arrays
        return occ & (wait > 0)

    @cached_property
    def blocked(self) -> BoolArray:
        occ, _ = self.arrays
        return occ & ~self.waiting & (self.speed < booth_caps(self.ring)[:, None])

    @cached_property
    def blocker(self) -> npt.NDArray[np.int64]:
        """Per site of each state, the site of that car's blocker (MODEL.md's walk)."""
        occ, _ = self.arrays
        n = self.ring.sites
        ahead = np.broadcast_to(((np.arange(n) + 1) % n)[:, None], occ.shape)
        next_car = ahead.copy()  # first car strictly ahead: x+1 if occupied, else carried back
        for _ in range(2):
            for x in range(n - 1, -1, -1):
                a = (x + 1) % n
                next_car[x] = np.where(occ[a], a, next_car[a])
        blocker = ahead.copy()  # on a full ring without waiting cars: the car directly ahead
        for _ in range(2):
            for x in range(n - 1, -1, -1):
                a = (x + 1) % n
                inner = np.where(self.waiting[a], a, blocker[a])
                blocker[x] = np.where(occ[a], inner, next_car[x])
        return blocker

    @cached_property
    def cluster_on_booth(self) -> BoolArray:
        """Per site of each state, whether the car's cluster holds a booth site."""
        occ, _ = self.arrays
        n, booth = self.ring.sites, booth_mask(self.ring)
        behind = np.broadcast_to(booth[:, None], occ.shape).copy()
        for _ in range(2):  # booth seen from the cluster's tail up to here
            for x in range(n):
                behind[x] = booth[x] | (occ[(x - 1) % n] & behind[(x - 1) % n])
        out = behind.copy()
        for _ in range(2):  # carried back from the cluster's head
            for x in range(n - 1, -1, -1):
                out[x] = np.where(occ[(x + 1) % n], out[(x + 1) % n], behind[x])
        return out & occ

    @cached_property
    def departures(self) -> BoolArray:
        """``(K, R)``: whether each booth's car leaves it in the step from each state."""
        occ, _ = self.arrays
        booths = list(self.ring.booths)
        return occ[booths] & (self.speed[booths] > 0)

    def state(self, column: int) -> State:
        """The state in ``column``."""
        occ, wait = self.arrays
        return State(tuple(int(wait[x, column]) if occ[x, column] else EMPTY for x in range(self.ring.sites)))

    def witness(self, column: int, note: str) -> Witness:
        state = self.state(column)
        return Witness(self.ring, self.cars, state, note, state)


def _first_column(mask: BoolArray) -> int | None:
    """The first state (column) where a per-site or per-state mask has a True."""
    per_state = mask.any(axis=0) if mask.ndim == 2 else mask
    hits = np.flatnonzero(per_state)
    return int(hits[0]) if hits.size else None


def _first_site(mask: BoolArray, column: int) -> int:
    return int(np.flatnonzero(mask[:, column])[0])


# --- when a claim applies ----------------------------------------------------------------------


def _piece(ring: Ring, cars: int) -> tuple[str, int, int]:
    """``(case, piece index, number of pieces below ρ = 1)`` of a uniform ring's density."""
    d = ring.booth_density
    r = regime(Fraction(cars, ring.sites), ring.vmax, ring.t_wait, d)
    return r.case, r.index, len(regimes(ring.vmax, ring.t_wait, d)) - 1


def _theorem_applies(ring: Ring, cars: int) -> bool:
    return ring.is_uniform and cars >= 1


def _applies_prop1(ring: Ring, cars: int) -> bool:
    return _theorem_applies(ring, cars) and _piece(ring, cars)[1] == 1


def _applies_lemma2(ring: Ring, cars: int) -> bool:
    return _theorem_applies(ring, cars) and ring.t_wait > 0 and ring.vmax > 1


def _applies_lemma3(ring: Ring, cars: int) -> bool:
    return _theorem_applies(ring, cars) and ring.t_wait == 0 and ring.vmax > 1


def _applies_prop2(ring: Ring, cars: int) -> bool:
    return _theorem_applies(ring, cars) and _piece(ring, cars)[:2] in (("c", 2), ("c", 3))


def _applies_prop3(ring: Ring, cars: int) -> bool:
    if not _applies_lemma3(ring, cars):
        return False
    rho_a = critical_densities(ring.vmax, ring.t_wait, ring.booth_density)["rho_a"]
    return rho_a <= Fraction(cars, ring.sites) < Fraction(1, 2)


def _applies_prop4(ring: Ring, cars: int) -> bool:
    if not _theorem_applies(ring, cars) or ring.t_wait == 0:
        return False
    _, index, below_jam = _piece(ring, cars)
    return index == below_jam  # b2 (ρ_b < ρ < 1) or c4 (ρ_c3 < ρ < 1)


def _applies_arrangement(ring: Ring, cars: int) -> bool:
    if not _theorem_applies(ring, cars) or len(ring.booths) < 2 or len(ring.booths) == ring.sites:
        return False
    _, index, below_jam = _piece(ring, cars)
    return index == below_jam


# --- the checks --------------------------------------------------------------------------------


def _expected(sec: Sector) -> Fraction:
    r = sec.ring
    return mean_speed(sec.density, r.vmax, r.t_wait, r.booth_density)


def _check_theorem1(sec: Sector) -> Witness | None:
    want = _expected(sec)
    for i, a in enumerate(sec.explored.attractors()):
        if a.mean_speed != want:
            return Witness(sec.ring, sec.cars, a.state, f"attractor {i} (period {a.period}, basin "
                           f"{a.basin_size}) has <V> = {a.mean_speed}; Theorem 1 gives {want}", a.state)
    return None


def _check_theorem1_ensemble(sec: Sector) -> Witness | None:
    want, summary = _expected(sec), sec.explored.summary()
    if summary.ensemble_mean_speed == want:
        return None
    odd = next(a for a in summary.attractors if a.mean_speed != want)
    return Witness(sec.ring, sec.cars, odd.state,
                   f"ensemble <V> = {summary.ensemble_mean_speed} over all {summary.size} states; "
                   f"Theorem 1 gives {want}; this attractor has <V> = {odd.mean_speed}", odd.state)


def _check_continuity(ring: Ring) -> Witness | None:
    for name, at, left, right in transition_limits(ring.vmax, ring.t_wait, ring.booth_density):
        if at < 1 and left != right:
            return Witness(ring, None, None, f"at {name} = {at}: <V> -> {left} from below, {right} from above")
    return None


def _alternatives(ring: Ring, limit: int = 3) -> list[tuple[int, ...]]:
    """Non-uniform booth sets of the same count (with a booth at 0), most clustered first."""
    out = []
    for rest in combinations(range(1, ring.sites), len(ring.booths) - 1):
        booths = (0, *rest)
        if not Ring(ring.sites, booths, ring.vmax, ring.t_wait).is_uniform:
            out.append(booths)
        if len(out) == limit:
            break
    return out


def _check_arrangement(sec: Sector) -> Witness | None:
    want, r = _expected(sec), sec.ring
    for booths in _alternatives(r):
        other = Ring(r.sites, booths, r.vmax, r.t_wait)
        for a in explore(other, sec.cars).attractors():
            if a.mean_speed != want:
                return Witness(other, sec.cars, a.state, f"booths at {list(booths)}: an attractor has "
                               f"<V> = {a.mean_speed}; uniform booths give {want}", a.state)
    return None


def _check_prop1(sec: Sector) -> Witness | None:
    col = _first_column(sec.blocked)
    if col is None:
        return None
    x = _first_site(sec.blocked, col)
    cap = int(booth_caps(sec.ring)[x])
    return sec.witness(col, f"the car at site {x} is blocked: v = {sec.speed[x, col]} < min(V_max, b) = {cap}")


def _blocker_note(sec: Sector, bad: BoolArray, col: int, why: str) -> Witness:
    x = _first_site(bad, col)
    b = int(sec.blocker[x, col])
    return sec.witness(col, f"the car at site {x} is blocked (v = {sec.speed[x, col]}); "
                            f"its blocker at site {b} {why}")


def _check_lemma2(sec: Sector) -> Witness | None:
    on_booth = np.take_along_axis(sec.cluster_on_booth, sec.blocker, axis=0)
    bad = sec.blocked & ~on_booth
    col = _first_column(bad)
    return None if col is None else _blocker_note(sec, bad, col, "is in a cluster on no booth site")


def _check_lemma2_key_step(sec: Sector) -> Witness | None:
    r = check_pattern(sec.explored, LEMMA2_KEY_STEP)
    if r.absent_from is not None and r.absent_from <= 2:
        return None
    where = "a recurrent state" if r.height is None else f"T^{r.height}(S)"
    return Witness(sec.ring, sec.cars, r.witness, f"pattern {LEMMA2_KEY_STEP} occurs in {where}", r.start)


def _check_lemma3(sec: Sector) -> Witness | None:
    occ, _ = sec.arrays
    ahead = np.roll(occ, -1, axis=0)
    if sec.density <= Fraction(1, 2):
        col = _first_column(occ & ahead)
        if col is not None:
            x = _first_site(occ & ahead, col)
            return sec.witness(col, f"rho <= 1/2 but sites {x} and {(x + 1) % sec.ring.sites} form a cluster")
    if sec.density >= Fraction(1, 2):
        col = _first_column(~occ & ~ahead)
        if col is not None:
            x = _first_site(~occ & ~ahead, col)
            return sec.witness(col, f"rho >= 1/2 but sites {x} and {(x + 1) % sec.ring.sites} are both empty")
    return None


def _check_prop2(sec: Sector) -> Witness | None:
    blocker = sec.blocker
    on_booth = booth_mask(sec.ring)[blocker]
    now = np.take_along_axis(sec.speed, blocker, axis=0) > 0
    later = np.take_along_axis(sec.speed[:, sec.successor], blocker, axis=0) > 0
    second = _piece(sec.ring, sec.cars)[1] == 2
    ok = on_booth & (now if second else now | later)
    bad = sec.blocked & ~ok
    col = _first_column(bad)
    if col is None:
        return None
    why = ("is not a booth car leaving its booth in this step" if second
           else "is not a booth car leaving its booth in this step or the next")
    return _blocker_note(sec, bad, col, why)


def _check_prop3(sec: Sector) -> Witness | None:
    dep = sec.departures.astype(np.int64)
    pairs = dep + dep[:, sec.successor]
    col = _first_column(pairs != 1)
    if col is None:
        return None
    k = _first_site(pairs != 1, col)
    return sec.witness(col, f"the booth at site {sec.ring.booths[k]} lets {pairs[k, col]} cars "
                            "through in the two steps from this state")


def _check_prop4_queue(sec: Sector) -> Witness | None:
    occ, _ = sec.arrays
    n = sec.ring.sites
    queue = np.zeros(occ.shape[1], dtype=np.bool_)
    for b in sec.ring.booths:
        queue |= occ[b] & occ[(b - 1) % n] & occ[(b - 2) % n]
    col = _first_column(~queue)
    return None if col is None else sec.witness(col, "no three consecutive cars end on a booth site")


def _check_prop4_flux(sec: Sector) -> Witness | None:
    through = np.add.reduceat(sec.departures.astype(np.int64), sec.cycle_starts, axis=1)
    periods = sec.periods
    bad = through * (sec.ring.t_wait + 1) != periods[None, :]
    cyc = _first_column(bad)
    if cyc is None:
        return None
    k = _first_site(bad, cyc)
    return sec.witness(int(sec.cycle_starts[cyc]), f"the booth at site {sec.ring.booths[k]} lets "
                       f"{through[k, cyc]} cars through in a period of {periods[cyc]} steps; the claim "
                       f"needs {Fraction(int(periods[cyc]), sec.ring.t_wait + 1)}")


# --- the registry ------------------------------------------------------------------------------


def _claim(name: str, quote: str, precise: str, applies: Callable[[Ring, int], bool],
           check: Callable[[Any], Witness | None], level: Literal["sector", "ring"] = "sector") -> Claim:
    return Claim(name, quote, precise, level, applies, check)


CLAIMS: dict[str, Claim] = {c.name: c for c in [
    _claim("theorem1", "the average car speed <V> is given by [Eqs. (2a)-(2c)]",
           "every attractor of S(N, n) of a uniform ring has <V> equal to the formula at rho = n/N",
           _theorem_applies, _check_theorem1),
    _claim("theorem1_ensemble", "<V> ... averaged both over time and initial system configurations",
           "the average of <V> over all states of S(N, n), each weighted equally, equals the formula",
           _theorem_applies, _check_theorem1_ensemble),
    _claim("continuity", "first order phase transitions in <V> occur only at rho = 1. All other "
           "transition points are second order in nature",
           "at each transition density below 1 of the ring's parameters, the formula's pieces on either "
           "side agree exactly (evaluated from the symbolic pieces)",
           lambda ring, cars: ring.is_uniform, _check_continuity, level="ring"),
    _claim("arrangement", "the average car speed at high car density depends only on the car density "
           "and is independent of the detail arrangement of tollbooths",
           "in the high-density piece (a3, b2, c4), every attractor of up to three non-uniform booth sets "
           "with the same booth count has the uniform ring's <V>", _applies_arrangement, _check_arrangement),
    _claim("prop1", "The speed of cars in a recurrent state is never limited by another car provided "
           "that rho <= rho_a, rho_b and rho_c1 for cases (a), (b) and (c)",
           "for rho in the first piece, no car of any recurrent state is blocked", _applies_prop1,
           _check_prop1),
    _claim("lemma2", "Provided that t_wait > 0 and V_max > 1, a car in a recurrent state can only be "
           "blocked by a car cluster passing through a tollbooth",
           "every blocked car of a recurrent state has a blocker whose cluster holds a booth site",
           _applies_lemma2, _check_lemma2),
    _claim("lemma2_key_step", "a car C located at a tollbooth site whose motion in the next timestep is "
           "blocked by a car D located two sites in front ... the inverse image of this configuration "
           "under T^2 is an empty set",
           "no state of T^2(S) has a ready car on a booth x, site x+1 empty and x+2 occupied (pattern [1]01)",
           _applies_lemma2, _check_lemma2_key_step),
    _claim("lemma3", "Let t_wait = 0 and V_max > 1. Then if rho <= 1/2, all car clusters in a recurrent "
           "state consist of only one car. And if rho >= 1/2, the recurrent state contains no "
           "consecutive empty site",
           "rho <= 1/2: no two adjacent cars in a recurrent state; rho >= 1/2: no two adjacent empty sites",
           _applies_lemma3, _check_lemma3),
    _claim("prop2", "In case (c), whenever rho_c1 < rho <= rho_c2, a car in a recurrent state can only be "
           "blocked by another car right at a tollbooth site when the car occupying that tollbooth site "
           "is moving away [... for rho_c2 < rho <= rho_c3: ... going to move away in the next timestep]",
           "piece c2: every blocked car's blocker is on a booth and leaves it in that step; piece c3: "
           "in that step or the next", _applies_prop2, _check_prop2),
    _claim("prop3", "Let t_wait = 0, V_max > 1 and rho_a <= rho < 1/2, then exactly one car passes "
           "through a tollbooth every two timesteps",
           "on every attractor, every booth has exactly one departure in every two consecutive steps",
           _applies_prop3, _check_prop3),
    _claim("prop4_queue", "we can always find a car cluster in a recurrent state making up of at least "
           "three cars lining up in front of a tollbooth",
           "pieces b2 and c4: every recurrent state has cars on sites x-2, x-1 and x for some booth x",
           _applies_prop4, _check_prop4_queue),
    _claim("prop4_flux", "the leading car in this car cluster passes through the tollbooth at a rate of "
           "once every (t_wait + 1) timesteps",
           "pieces b2 and c4: on every attractor, every booth has exactly lambda/(t_wait + 1) departures "
           "per period", _applies_prop4, _check_prop4_flux),
]}

CLAIM_NAMES: tuple[str, ...] = tuple(CLAIMS)


def claim(name: str) -> Claim:
    """The claim called ``name``.

    >>> claim("lemma3").applies(Ring.uniform(10, 1, vmax=2, t_wait=0), 5)
    True
    """
    if name not in CLAIMS:
        raise ModelError(f"unknown claim {name!r}; the claims are {', '.join(CLAIMS)}")
    return CLAIMS[name]
