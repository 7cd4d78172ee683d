"""Claims about the model as checkable predicates, the paper's claims among them.

A :class:`Claim` carries the paper's sentence, how it was made precise, when it
applies (a predicate on the ring and the car count) and a check: given the
recurrent states of one sector (a :class:`~recurrence.exploration.Sector`), it
returns ``None`` when the claim holds there and a
:class:`~recurrence.records.Witness` otherwise.  The paper's claims
(:data:`CLAIMS`) are instances of the same class as a user's, and a user's
claims file is read by :func:`load_claims`.

A claim's hypothesis excludes the cases where its statement is degenerate: a
claim about three consecutive cars does not apply to fewer than three cars,
and a local pattern of ``w`` sites applies only to rings of more than ``w``
sites, so that its window neither wraps onto itself nor closes up with the car
behind.  The headline witnesses are then the smallest meaningful ones.

Examples
--------
A claim written as a plain loop over the recurrent states:

>>> from recurrence import Ring
>>> def no_jam(sector):
...     for s in sector.states():
...         if all(s.occupied(x) for x in range(sector.ring.sites)):
...             return sector.witness(s, "every site holds a car")
...     return None
>>> full = Claim("no_jam", "a ring is never jammed", "no recurrent state has every site occupied",
...              applies=lambda ring, cars: True, check=no_jam)
>>> from recurrence.exploration import Sector, explore
>>> ring = Ring.uniform(4, 1, vmax=2, t_wait=0)
>>> full.check(Sector.from_exploration(explore(ring, 3))) is None
True
>>> full.check(Sector.from_exploration(explore(ring, 4))).note
'every site holds a car'
"""

from __future__ import annotations

import os
import re
import sys
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from fractions import Fraction
from itertools import combinations
from pathlib import Path
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from recurrence.batch import booth_mask
from recurrence.claimfiles import Snapshot, snapshot_files
from recurrence.density import parse_density
from recurrence.errors import ClaimError, ClaimFileError, ModelError, ModelTypeError
from recurrence.exploration import Sector, explore
from recurrence.model import Ring
from recurrence.patterns import LEMMA2_KEY_STEP, check_pattern, parse_pattern
from recurrence.records import Witness
from recurrence.rules import RULES
from recurrence.theorem import critical_densities, mean_speed, regime, regimes, transition_limits
from recurrence.validate import show

__all__ = ["CLAIMS", "CLAIM_NAMES", "Claim", "ClaimError", "PatternForm", "claim", "load_claims", "loaded_sources",
           "resolve_claims"]

BoolArray = npt.NDArray[np.bool_]
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


@dataclass(frozen=True)
class PatternForm:
    """One piece of a claim stated as patterns, for the proofs over every ring size (:mod:`recurrence.allsizes`).

    ``steps=None``: no recurrent state of a sector with the ``density`` restriction (``"<=p/q"``,
    ``">=p/q"`` or ``None``) shows one of ``patterns``; ``steps=k``: no state of ``T^k(S)`` does.  A claim's
    forms together must say exactly what its check says, sector by sector (the test suite compares them on
    every sector of small rings).

    >>> PatternForm(("11",), "<=1/2").describe()
    '11 never in a recurrent state with rho <=1/2'
    >>> PatternForm(("1x",))
    Traceback (most recent call last):
    ...
    recurrence.errors.ClaimError: pattern form: cannot read the pattern at character 2: 'x'
    """

    patterns: tuple[str, ...]
    density: str | None = None
    steps: int | None = None

    def __post_init__(self) -> None:
        given: object = self.patterns
        if isinstance(given, str) or not isinstance(given, tuple) or not given:
            raise ClaimError("pattern form: patterns must be a non-empty tuple of pattern strings")
        try:
            for p in self.patterns:
                parse_pattern(p)
            if self.density is not None:
                parse_density(self.density)
        except ModelError as exc:
            raise ClaimError(f"pattern form: {exc}") from None
        if self.steps is not None and (isinstance(self.steps, bool) or not isinstance(self.steps, int)
                                       or self.steps < 1):
            raise ClaimError(f"pattern form: steps must be an integer >= 1 or None, got {self.steps!r}")

    def admits(self, cars: int, sites: int) -> bool:
        """Whether a sector of ``cars`` on ``sites`` is one this form speaks of."""
        return self.density is None or parse_density(self.density).admits(cars, sites)

    def describe(self) -> str:
        """The form in words."""
        where = "a recurrent state" if self.steps is None else f"T^{self.steps}(S)"
        rho = "" if self.density is None else f" with rho {self.density}"
        return f"{', '.join(self.patterns)} never in {where}{rho}"


@dataclass(frozen=True)
class Claim:
    """A claim made checkable.

    Parameters
    ----------
    name : str
        An identifier (letters, digits, ``_``), unique among the claims of a run.
    quote : str
        The sentence of the paper (or of whoever made the claim).
    precise : str
        How it was made precise: what exactly is checked.
    applies : callable ``(ring, cars) -> bool``
        Whether the claim speaks of this ring and car count (its hypothesis).
    check : callable ``(sector) -> Witness | None``
        ``None`` when the claim holds on the sector's recurrent states, else a
        witness (:meth:`recurrence.exploration.Sector.witness`).  With
        ``level="ring"`` it is given the :class:`~recurrence.model.Ring` instead,
        and is asked once per ring (``applies(ring, 0)``).
    level : {"sector", "ring"}
    hypothesis : str
        The hypothesis in words, shown when no case of a grid meets it.
    source : str
        Where the claim was defined (``"built-in"`` or a file).
    rules : tuple of str
        The rules ``T`` it speaks of (names of :data:`recurrence.rules.RULES`; the paper's,
        ``("tollbooth",)``, by default).  On a ring of another rule it applies to no case, and a
        grid of such rings leaves it ``unchecked``.
    patterns : tuple of PatternForm
        The claim stated as patterns, when it has such a form (empty otherwise): what the proofs for
        every ring size (``recurrence prove``) decide.

    Examples
    --------
    >>> c = Claim("dense", "...", "...", applies=lambda ring, cars: 2 * cars > ring.sites,
    ...           check=lambda sector: None, hypothesis="rho > 1/2")
    >>> c.applies(Ring.uniform(4, 1, 2, 0), 3), c.level
    (True, 'sector')
    >>> Claim("two words", "", "", applies=c.applies, check=c.check)
    Traceback (most recent call last):
    ...
    recurrence.errors.ClaimError: a claim's name must be an identifier (letters, digits, _), got 'two words'
    """

    name: str
    quote: str
    precise: str
    applies: Callable[[Ring, int], bool]
    check: Callable[[Any], Witness | None]
    level: Literal["sector", "ring"] = field(default="sector", kw_only=True)
    hypothesis: str = field(default="", kw_only=True)
    source: str = field(default="built-in", kw_only=True)
    rules: tuple[str, ...] = field(default=("tollbooth",), kw_only=True)
    patterns: tuple[PatternForm, ...] = field(default=(), kw_only=True)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not _NAME.match(self.name):
            raise ClaimError(f"a claim's name must be an identifier (letters, digits, _), got {self.name!r}")
        for what in ("quote", "precise", "hypothesis", "source"):
            if not isinstance(getattr(self, what), str):
                raise ClaimError(f"claim {self.name}: {what} must be a string")
        if not callable(self.applies) or not callable(self.check):
            raise ClaimError(f"claim {self.name}: applies and check must be callables")
        if self.level not in ("sector", "ring"):
            raise ClaimError(f"claim {self.name}: level must be 'sector' or 'ring', got {self.level!r}")
        rules: object = self.rules
        if isinstance(rules, str) or not isinstance(rules, tuple | list) or not rules \
                or any(r not in RULES for r in rules):
            raise ClaimError(f"claim {self.name}: rules must be a non-empty tuple of rule names "
                             f"({', '.join(sorted(RULES))}), got {rules!r}")
        object.__setattr__(self, "rules", tuple(rules))
        forms: object = self.patterns
        if not isinstance(forms, tuple | list) or not all(isinstance(f, PatternForm) for f in forms):
            raise ClaimError(f"claim {self.name}: patterns must be a tuple of PatternForm")
        object.__setattr__(self, "patterns", tuple(forms))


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
    return ring.is_uniform and ring.equal_waits and cars >= 1


def _applies_prop1(ring: Ring, cars: int) -> bool:
    return _theorem_applies(ring, cars) and _piece(ring, cars)[1] == 1


def _applies_lemma2(ring: Ring, cars: int) -> bool:
    return _theorem_applies(ring, cars) and ring.t_wait > 0 and ring.vmax > 1


def _applies_lemma3(ring: Ring, cars: int) -> bool:
    return _theorem_applies(ring, cars) and ring.t_wait == 0 and ring.vmax > 1


def _applies_key_step(ring: Ring, cars: int) -> bool:
    """Lemma 2's hypothesis, on rings where the pattern's window and the site behind it are distinct."""
    return _applies_lemma2(ring, cars) and ring.sites > len(parse_pattern(LEMMA2_KEY_STEP).sites)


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


def _applies_prop4_queue(ring: Ring, cars: int) -> bool:
    """Prop. 4's hypothesis, with at least the three cars its queue is made of."""
    return cars >= 3 and _applies_prop4(ring, cars)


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
    for i, speed in enumerate(sec.mean_speeds):
        if speed != want:
            period = int(sec.periods[i])
            what = (f"attractor {i} (period {period}, basin {sec.attractors()[i].basin_size})"
                    if sec.exploration is not None else f"the attractor of this state (period {period})")
            return sec.witness(int(sec.cycle_starts[i]), f"{what} has <V> = {speed}; Theorem 1 gives {want}")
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
    sec.explored  # noqa: B018 - it explores whole state spaces of other booth sets: asked only where ours is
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
    cap = int(sec.caps[x])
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


def _key_step_sites(ring: Ring, occupied: BoolArray, wait: npt.NDArray[Any]) -> BoolArray:
    """Per site ``x`` of each state (site-major), whether pattern ``[1]01`` is anchored at ``x``:
    a ready car on booth ``x``, site ``x+1`` empty, a car on ``x+2``."""
    booth = booth_mask(ring)[:, None]
    hit: BoolArray = (booth & occupied & (wait == 0) & ~np.roll(occupied, -1, axis=0)
                      & np.roll(occupied, -2, axis=0))
    return hit


def _key_step_note(ring: Ring, x: int, where: str) -> str:
    n = ring.sites
    return (f"pattern {LEMMA2_KEY_STEP} occurs in {where}: the ready car on booth site {x} has site "
            f"{(x + 1) % n} empty and the car at site {(x + 2) % n} two sites in front")


def _check_key_step_known(sec: Sector) -> Witness | None:
    """The key step on the states known to lie in ``T²(S)``: the recurrent ones, then the second images."""
    hit = _key_step_sites(sec.ring, sec.occupied, sec.wait)
    col = _first_column(hit)
    if col is not None:
        return sec.witness(col, _key_step_note(sec.ring, _first_site(hit, col), "a recurrent state"))
    images = sec.second_images
    assert images is not None
    hit = _key_step_sites(sec.ring, images.occupied, images.wait)
    col = _first_column(hit)
    if col is None:
        return None
    note = _key_step_note(sec.ring, _first_site(hit, col), "T^2(S), as the second image of the start state")
    return sec.witness(images.state(col), note, images.start(col))


def _check_lemma2_key_step(sec: Sector) -> Witness | None:
    if sec.exploration is None and sec.second_images is not None:
        return _check_key_step_known(sec)
    r = check_pattern(sec.explored, LEMMA2_KEY_STEP)
    if r.absent_from is not None and r.absent_from <= 2:
        return None
    where = "a recurrent state" if r.height is None else f"T^{r.height}(S)"
    return Witness(sec.ring, sec.cars, r.witness, f"pattern {LEMMA2_KEY_STEP} occurs in {where}", r.start)


def _check_lemma3(sec: Sector) -> Witness | None:
    occ = sec.occupied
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
    occ = sec.occupied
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


_HIGH = "the high-density piece a3, b2 or c4"
CLAIMS: dict[str, Claim] = {c.name: c for c in [
    Claim("theorem1", "the average car speed <V> is given by [Eqs. (2a)-(2c)]",
          "every attractor of S(N, n) of a uniform ring has <V> equal to the formula at rho = n/N",
          _theorem_applies, _check_theorem1, hypothesis="uniform booths, n >= 1"),
    Claim("theorem1_ensemble", "<V> ... averaged both over time and initial system configurations",
          "the average of <V> over all states of S(N, n), each weighted equally, equals the formula",
          _theorem_applies, _check_theorem1_ensemble, hypothesis="uniform booths, n >= 1"),
    Claim("continuity", "first order phase transitions in <V> occur only at rho = 1. All other "
          "transition points are second order in nature",
          "at each transition density below 1 of the ring's parameters, the formula's pieces on either "
          "side agree exactly (evaluated from the symbolic pieces)",
          lambda ring, cars: ring.is_uniform, _check_continuity, level="ring", hypothesis="uniform booths"),
    Claim("arrangement", "the average car speed at high car density depends only on the car density "
          "and is independent of the detail arrangement of tollbooths",
          "in the high-density piece (a3, b2, c4), every attractor of up to three non-uniform booth sets "
          "with the same booth count has the uniform ring's <V>", _applies_arrangement, _check_arrangement,
          hypothesis=f"{_HIGH}, at least 2 booths and not every site a booth"),
    Claim("prop1", "The speed of cars in a recurrent state is never limited by another car provided "
          "that rho <= rho_a, rho_b and rho_c1 for cases (a), (b) and (c)",
          "for rho in the first piece, no car of any recurrent state is blocked", _applies_prop1,
          _check_prop1, hypothesis="the first piece a1, b1 or c1"),
    Claim("lemma2", "Provided that t_wait > 0 and V_max > 1, a car in a recurrent state can only be "
          "blocked by a car cluster passing through a tollbooth",
          "every blocked car of a recurrent state has a blocker whose cluster holds a booth site",
          _applies_lemma2, _check_lemma2, hypothesis="t_wait > 0 and V_max > 1"),
    Claim("lemma2_key_step", "a car C located at a tollbooth site whose motion in the next timestep is "
          "blocked by a car D located two sites in front ... the inverse image of this configuration "
          "under T^2 is an empty set",
          "on rings of N >= 4 sites (so that x, x+1, x+2 and the site behind x are distinct), no state of "
          "T^2(S) has a ready car on a booth x, site x+1 empty and x+2 occupied (pattern [1]01)",
          _applies_key_step, _check_lemma2_key_step, hypothesis="t_wait > 0, V_max > 1 and N >= 4",
          patterns=(PatternForm((LEMMA2_KEY_STEP,), steps=2),)),
    Claim("lemma3", "Let t_wait = 0 and V_max > 1. Then if rho <= 1/2, all car clusters in a recurrent "
          "state consist of only one car. And if rho >= 1/2, the recurrent state contains no "
          "consecutive empty site",
          "rho <= 1/2: no two adjacent cars in a recurrent state; rho >= 1/2: no two adjacent empty sites",
          _applies_lemma3, _check_lemma3, hypothesis="t_wait = 0 and V_max > 1",
          patterns=(PatternForm(("11",), "<=1/2"), PatternForm(("00",), ">=1/2"))),
    Claim("prop2", "In case (c), whenever rho_c1 < rho <= rho_c2, a car in a recurrent state can only be "
          "blocked by another car right at a tollbooth site when the car occupying that tollbooth site "
          "is moving away [... for rho_c2 < rho <= rho_c3: ... going to move away in the next timestep]",
          "piece c2: every blocked car's blocker is on a booth and leaves it in that step; piece c3: "
          "in that step or the next", _applies_prop2, _check_prop2, hypothesis="pieces c2 and c3"),
    Claim("prop3", "Let t_wait = 0, V_max > 1 and rho_a <= rho < 1/2, then exactly one car passes "
          "through a tollbooth every two timesteps",
          "on every attractor, every booth has exactly one departure in every two consecutive steps",
          _applies_prop3, _check_prop3, hypothesis="t_wait = 0, V_max > 1 and rho_a <= rho < 1/2"),
    Claim("prop4_queue", "we can always find a car cluster in a recurrent state making up of at least "
          "three cars lining up in front of a tollbooth",
          "pieces b2 and c4 with n >= 3 cars: every recurrent state has cars on sites x-2, x-1 and x for "
          "some booth x", _applies_prop4_queue, _check_prop4_queue, hypothesis="pieces b2 and c4, n >= 3"),
    Claim("prop4_flux", "the leading car in this car cluster passes through the tollbooth at a rate of "
          "once every (t_wait + 1) timesteps",
          "pieces b2 and c4: on every attractor, every booth has exactly lambda/(t_wait + 1) departures "
          "per period", _applies_prop4, _check_prop4_flux, hypothesis="pieces b2 and c4"),
]}

CLAIM_NAMES: tuple[str, ...] = tuple(CLAIMS)


def claim(name: str) -> Claim:
    """The built-in claim called ``name``.

    >>> claim("lemma3").applies(Ring.uniform(10, 1, vmax=2, t_wait=0), 5)
    True
    """
    if name not in CLAIMS:
        raise ClaimError(f"unknown claim {name!r}; the claims are {', '.join(CLAIMS)}")
    return CLAIMS[name]


# --- claims from a user's file -----------------------------------------------------------------


def load_claims(path: str | Path) -> tuple[Claim, ...]:
    """Every :class:`Claim` defined at module level in a Python file, in definition order.

    The file is run as a module of its own (it may import ``recurrence`` and
    anything installed), with the Python modules and packages beside it
    importable by their plain names, at load time and inside its checks, with no
    ``PYTHONPATH``: each call reads the file and those modules afresh into a
    snapshot of their own (:mod:`recurrence.claimfiles`), so two files that each
    ``import helpers`` get each their own, and a call after an edit sees the edit.
    Each claim's ``source`` is set to the file's path.

    Raises
    ------
    ClaimError
        One line naming the file: it cannot be read, does not compile, raises
        when run, or defines no claim.

    Examples
    --------
    >>> import tempfile, os
    >>> path = os.path.join(tempfile.mkdtemp(), "mine.py")
    >>> _ = open(path, "w").write('''
    ... from recurrence import Claim
    ... never = Claim("never", "q", "p", applies=lambda ring, cars: False, check=lambda sector: None)
    ... ''')
    >>> [c.name for c in load_claims(path)]
    ['never']
    """
    if not isinstance(path, str | os.PathLike):
        raise ModelTypeError(f"path must be the file name of a claims file (a str or a path), got {show(path)}")
    file = Path(path)
    if file.suffix != ".py":
        raise ClaimError(f"a claims file is Python code and its name ends in .py, got {file}")
    try:
        data = file.read_bytes()
        text = data.decode("utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ClaimError(f"cannot read the claims file {file}: {getattr(exc, 'strerror', None) or exc}") from None
    try:
        compile(text, str(file), "exec")
    except SyntaxError as exc:
        raise ClaimError(f"{file}, line {exc.lineno}: syntax error: {exc.msg}") from None
    try:
        snapshot = Snapshot(file, data)
    except ClaimFileError as exc:
        raise ClaimError(f"{file}: {exc}") from None
    try:
        module = snapshot.load()
    except (Exception, SystemExit) as exc:  # the user's code may raise anything, exit included
        raise ClaimError(f"{file}: running it raised {type(exc).__name__}: {exc}") from None
    builtin = {id(c) for c in CLAIMS.values()}
    found = [v for v in vars(module).values() if isinstance(v, Claim) and id(v) not in builtin]
    if not found:
        snapshot.forget()
        raise ClaimError(f"{file} defines no Claim at module level")
    return tuple(_from_file(c, file) for c in found)


def loaded_sources(files: Iterable[str | Path] = ()) -> tuple[Path, ...]:
    """The claims files given, every Python file beside them (a helper a check may import only as it runs,
    perhaps in a worker process) and the source file of every module loaded so far (the helper modules a
    claims file imports among them), symbolic links resolved: the files a run must not overwrite.

    >>> import recurrence.claims as me
    >>> Path(me.__file__).resolve() in loaded_sources()
    True
    """
    out = {Path(f).resolve() for f in files} | snapshot_files()
    for folder in {Path(f).resolve().parent for f in files}:
        out.update(p.resolve() for p in folder.glob("*.py"))
    for module in list(sys.modules.values()):
        path = getattr(module, "__file__", None)
        if isinstance(path, str) and path:
            out.add(Path(path).resolve())
    return tuple(sorted(out))


def _from_file(c: Claim, file: Path) -> Claim:
    if c.source != "built-in":
        return c
    return Claim(c.name, c.quote, c.precise, c.applies, c.check, level=c.level, hypothesis=c.hypothesis,
                 source=str(file), rules=c.rules, patterns=c.patterns)


def resolve_claims(names: Iterable[str] | None = None, extra: Iterable[Claim] = ()) -> tuple[Claim, ...]:
    """The claims of a run: built-in and ``extra`` claims picked by name (default: all ``extra``, or
    every built-in claim when there is none).  ``"all"`` names every built-in claim.

    >>> [c.name for c in resolve_claims(["prop1", "lemma3"])]
    ['prop1', 'lemma3']
    >>> resolve_claims(["prop1", "prop1x"])
    Traceback (most recent call last):
    ...
    recurrence.errors.ClaimError: unknown claim 'prop1x'; the claims are theorem1, ..., prop4_flux
    """
    pool = dict(CLAIMS)
    extra = tuple(extra)
    for c in extra:
        if c.name in pool and pool[c.name] is not c:
            where = "a built-in claim" if c.name in CLAIMS else f"a claim from {pool[c.name].source}"
            raise ClaimError(f"claim {c.name} from {c.source} has the name of {where}")
        pool[c.name] = c
    if names is None:
        return extra or tuple(CLAIMS.values())
    out: dict[str, Claim] = {}
    for n in names:
        n = n.strip()
        if n == "all":
            out.update(CLAIMS)
        elif n in pool:
            out[n] = pool[n]
        else:
            raise ClaimError(f"unknown claim {n!r}; the claims are {', '.join(pool)}")
    if not out:
        raise ClaimError("no claim named")
    return tuple(out.values())
