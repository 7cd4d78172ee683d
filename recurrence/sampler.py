"""The one exact random sampler: seeded states of ``S(N, n)``, for ensembles, sampled checks and figures.

Every random state of ``recurrence`` comes from here: the ensembles of
:mod:`recurrence.ensemble` (``recurrence ensemble --seed``), the sampled claim
checks of :mod:`recurrence.verify`, and the sampled points of the figures
(:mod:`recurrence.points`, Fig. 1).  The same ring, car count, number of samples,
seed and weighting give the same states everywhere.

The draw is exact.  With the ``"state"`` weighting every state of ``S(N, n)``
is equally likely (docs/model.md, "Orbits, averages"): the number ``m`` of cars
on booths is drawn with the integer weight ``C(B, m) C(N − B, n − m) (t_wait + 1)^m``
by an exactly uniform integer (rejection on random bytes, never a float), then
the booth and plain sites uniformly, then each booth car's wait uniformly.  When
booths have their own waits, the set of booths holding cars is drawn with the
weight ``C(N − B, n − m)`` times the product of their ``t_b + 1``, again by exact
integers.  With ``"placement"`` the ``n`` sites are drawn uniformly, then the waits.

The generator is numpy's ``default_rng(seed)``; states come out car-major (one
row per sample: the sorted car sites and their waits), the layout of the batched
engine, or as :class:`~recurrence.model.State`.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from collections.abc import Callable
from itertools import accumulate
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from recurrence.errors import ModelError, ResourceError
from recurrence.indexing import draw_booth_cars, state_space_log2
from recurrence.model import EMPTY, Ring, State, check_ring
from recurrence.rules import geometry
from recurrence.validate import check_int

__all__ = ["WEIGHTINGS", "Weighting", "generator", "random_arrays", "random_state", "random_states"]

Weighting = Literal["state", "placement"]
"""How random states are drawn: ``"state"`` weighs every state of ``S(N, n)`` equally (a placement with
``m`` booth cars counts ``(t_wait + 1)^m`` times); ``"placement"`` draws the ``n`` sites uniformly and then
each booth car's wait uniformly."""

WEIGHTINGS: tuple[Weighting, ...] = ("state", "placement")

IntArray = npt.NDArray[np.signedinteger[Any]]

_CUMULATIVE_BITS = 4096
"""Below this bit length of ``|S(N, n)|`` the booth-car count is drawn from the cumulative weights."""


def generator(seed: int | np.random.Generator) -> np.random.Generator:
    """The generator of a seed (a non-negative integer), or the generator itself.

    Examples
    --------
    >>> int(generator(3).integers(10)) == int(generator(3).integers(10))
    True
    >>> generator(-1)
    Traceback (most recent call last):
    ...
    recurrence.errors.ModelError: seed must be at least 0, got -1
    """
    if isinstance(seed, np.random.Generator):
        return seed
    if not isinstance(seed, int) or isinstance(seed, bool):
        raise ModelError(f"the seed must be an integer or a numpy Generator, got {type(seed).__name__} "
                         f"(one sampler draws every random state: give its seed)")
    check_int("seed", seed, minimum=0)
    return np.random.default_rng(seed)


def random_arrays(
    ring: Ring, cars: int, samples: int, seed: int | np.random.Generator = 0, *,
    weighting: Weighting = "state", dtype: Any = np.int64,
) -> tuple[IntArray, IntArray]:
    """``samples`` random states as car-major arrays ``(pos, wait)``, each of shape ``(samples, cars)``.

    Row ``r`` holds the sorted car sites of state ``r`` and the cars' waits
    (``0`` off the booths).  The arguments are checked by the callers
    (:func:`random_states` checks them all).

    Examples
    --------
    >>> ring = Ring.uniform(12, 2, vmax=3, t_wait=2)
    >>> pos, wait = random_arrays(ring, 5, 2, seed=7)
    >>> pos.tolist(), wait.tolist()
    ([[0, 6, 7, 9, 11], [1, 5, 6, 8, 10]], [[0, 0, 0, 0, 0], [0, 0, 1, 0, 0]])
    """
    rng = generator(seed)
    is_booth = np.zeros(ring.sites, dtype=bool)
    is_booth[list(ring.booths)] = True
    booths, others = np.flatnonzero(is_booth), np.flatnonzero(~is_booth)
    draw_booths = _booth_sampler(ring, cars, booths) if weighting == "state" else None
    limit = None if ring.equal_waits else geometry(ring).limit  # each booth car's wait up to its own booth's
    pos = np.empty((samples, cars), dtype=dtype)
    wait = np.zeros((samples, cars), dtype=dtype)
    for r in range(samples):
        if draw_booths is None:
            sites = rng.choice(ring.sites, size=cars, replace=False)
        else:
            chosen = draw_booths(rng)
            sites = np.concatenate([chosen, rng.choice(others, size=cars - chosen.size, replace=False)])
        pos[r] = np.sort(sites)
        on_booth = is_booth[pos[r]]
        if limit is None:
            wait[r, on_booth] = rng.integers(0, ring.t_wait + 1, size=int(on_booth.sum()))
        else:
            wait[r, on_booth] = rng.integers(0, limit[pos[r][on_booth]] + 1)
    return pos, wait


def random_states(
    ring: Ring, cars: int, samples: int, seed: int | np.random.Generator = 0, *, weighting: Weighting = "state",
) -> tuple[State, ...]:
    """``samples`` random states of ``S(N, n)``, reproducible from ``seed``.

    Parameters
    ----------
    ring : Ring
    cars : int
        ``0 <= n <= N``.
    samples : int
        How many states, at least 1.
    seed : int or numpy.random.Generator
        The seed of numpy's ``default_rng``, or a generator to continue.
    weighting : {"state", "placement"}
        ``"state"``: uniform over ``S(N, n)``; ``"placement"``: uniform sites, then uniform waits.

    Returns
    -------
    tuple of State

    Raises
    ------
    ModelError
        If an argument is out of range.

    Examples
    --------
    >>> from recurrence.model import format_state
    >>> ring = Ring.uniform(12, 2, vmax=3, t_wait=2)
    >>> [format_state(ring, s) for s in random_states(ring, 5, 2, seed=7)]
    ['[1]00000[1]10101', '[0]10001[1:1]01010']
    """
    check(ring, cars, samples, weighting)
    pos, wait = random_arrays(ring, cars, samples, seed, weighting=weighting)
    return tuple(_state(ring.sites, p, w) for p, w in zip(pos.tolist(), wait.tolist(), strict=True))


def random_state(ring: Ring, cars: int, seed: int | np.random.Generator = 0) -> State:
    """One state drawn uniformly from ``S(N, n)``: the first of :func:`random_states` of ``seed``.

    Parameters
    ----------
    ring : Ring
    cars : int
        ``0 <= n <= N``.
    seed : int or numpy.random.Generator
        A seed, or a generator whose stream successive calls continue.

    Returns
    -------
    State

    Examples
    --------
    >>> ring = Ring.uniform(12, 2, vmax=3, t_wait=2)
    >>> random_state(ring, 5, 7) == random_states(ring, 5, 2, seed=7)[0]
    True
    >>> rng = generator(7)
    >>> [random_state(ring, 5, rng), random_state(ring, 5, rng)] == list(random_states(ring, 5, 2, seed=7))
    True
    """
    return random_states(ring, cars, 1, seed)[0]


def check(ring: Ring, cars: int, samples: int, weighting: str) -> None:
    """Refuse, in one line each, a ring, car count, number of samples or weighting out of range.

    >>> check(Ring.uniform(10, 1, vmax=2, t_wait=0), 11, 1, "state")
    Traceback (most recent call last):
    ...
    recurrence.errors.ModelError: cars must be between 0 and the 10 sites, got 11
    """
    check_ring(ring)
    for name, value in (("cars", cars), ("samples", samples)):
        if isinstance(value, bool) or not isinstance(value, int):
            raise ModelError(f"{name} must be an integer, got {value!r}")
    if not 0 <= cars <= ring.sites:
        raise ModelError(f"cars must be between 0 and the {ring.sites} sites, got {cars}")
    if samples < 1:
        raise ModelError(f"samples must be at least 1, got {samples}")
    if weighting not in WEIGHTINGS:
        raise ModelError(f"unknown weighting {weighting!r} (use state or placement)")


def _state(sites: int, pos: list[int], wait: list[int]) -> State:
    cells = [EMPTY] * sites
    for x, w in zip(pos, wait, strict=True):
        cells[x] = w
    return State(tuple(cells))


def _booth_car_weights(ring: Ring, cars: int) -> tuple[int, list[int]]:
    """``(lo, w)``: ``w[k]`` is the number of states of ``S(N, n)`` with ``lo + k`` booth cars,
    ``C(B, m) C(N - B, n - m) (t_wait + 1)^m``, by the exact ratio of consecutive terms."""
    b, free, t1 = len(ring.booths), ring.sites - len(ring.booths), ring.t_wait + 1
    lo, hi = max(0, cars - free), min(b, cars)  # m booth cars and cars - m others must fit
    w = math.comb(b, lo) * math.comb(free, cars - lo) * t1**lo
    weights = [w]
    for m in range(lo, hi):  # w(m+1)/w(m), exactly: each w(m) is an integer
        w = w * (b - m) * (cars - m) * t1 // ((m + 1) * (free - cars + m + 1))
        weights.append(w)
    return lo, weights


def _booth_sampler(
    ring: Ring, cars: int, booths: npt.NDArray[np.int64]
) -> Callable[[np.random.Generator], npt.NDArray[np.int64]]:
    """The booths holding cars in a uniform state of ``S(N, n)``: ``m`` of them drawn by its exact
    weight, then ``m`` booths uniformly (one wait for every booth), or the set by its exact weight
    (:func:`_booth_set_sampler`, per-booth waits)."""
    if not ring.equal_waits:
        draw_set = _booth_set_sampler(ring, cars)
        return lambda rng: np.array(draw_set(rng), dtype=np.int64)
    draw_m = _booth_car_sampler(ring, cars)
    return lambda rng: rng.choice(booths, size=draw_m(rng), replace=False)


SUBSET_TABLE = 200_000
"""The most exact integers :func:`_booth_set_sampler` tabulates (booths times booth cars, per-booth waits)."""


def _booth_set_sampler(ring: Ring, cars: int) -> Callable[[np.random.Generator], list[int]]:
    """Exact sampler of the booths that hold a car in a uniform state of ``S(N, n)`` when booths have
    their own waits: a set ``B'`` of ``m`` booths has weight ``C(N − K, n − m)`` times the product of
    ``t_b + 1`` over ``B'`` (its cars' waits).

    The count ``m`` is drawn from ``e_m(t + 1) C(N − K, n − m)``, then each booth in turn joins with
    probability ``(t_b + 1) e_{j−1}(rest) / e_j(this and rest)``, ``j`` the booths still to choose: the
    elementary symmetric sums ``e_j`` of the suffixes of the booth list, exact integers, and exactly
    uniform integer draws.

    Raises
    ------
    ResourceError
        If the table of sums would exceed :data:`SUBSET_TABLE` integers.
    """
    booths = list(ring.booths)
    w = [ring.wait_at(b) + 1 for b in booths]
    k, free = len(w), ring.sites - len(w)
    lo, hi = max(0, cars - free), min(k, cars)
    if (k + 1) * (hi + 1) > SUBSET_TABLE:
        raise ResourceError(f"random states weighted by state with per-booth waits need a table of "
                            f"{(k + 1) * (hi + 1):,} exact integers, above {SUBSET_TABLE:,}: "
                            "use --weighting placement (weighting=\"placement\")")
    suffix = [[1] + [0] * hi]  # suffix[k - i][j] = e_j(w[i:])
    for wi in reversed(w):
        nxt = suffix[-1]
        suffix.append([1] + [nxt[j] + wi * nxt[j - 1] for j in range(1, hi + 1)])
    suffix.reverse()
    cumulative = list(accumulate(suffix[0][m] * math.comb(free, cars - m) for m in range(lo, hi + 1)))

    def draw(rng: np.random.Generator) -> list[int]:
        j = lo + bisect_right(cumulative, _below(rng, cumulative[-1]))
        chosen = []
        for i in range(k):
            if j == 0:
                break
            if _below(rng, suffix[i][j]) < w[i] * suffix[i + 1][j - 1]:
                chosen.append(booths[i])
                j -= 1
        return chosen

    return draw


def _booth_car_sampler(ring: Ring, cars: int) -> Callable[[np.random.Generator], int]:
    """Exact sampler of the number ``m`` of booth cars of a uniform state of ``S(N, n)``:
    integer weights and an exactly uniform integer draw (rejection on random bytes).

    Small spaces draw from the cumulative weights; large ones (whose weights
    would be integers of millions of bits) by :func:`~recurrence.indexing.draw_booth_cars`.
    """
    if not ring.equal_waits:
        raise ModelError("random states weighted by state need one t_wait for every booth; with "
                         "per-booth waits: use --weighting placement (weighting=\"placement\")")
    if state_space_log2(ring, cars) > _CUMULATIVE_BITS:
        return lambda rng: draw_booth_cars(ring, cars, lambda q: _below(rng, q))
    lo, weights = _booth_car_weights(ring, cars)
    cumulative = list(accumulate(weights))
    total = cumulative[-1]

    def draw(rng: np.random.Generator) -> int:
        return lo + bisect_right(cumulative, _below(rng, total))

    return draw


def _below(rng: np.random.Generator, q: int) -> int:
    """A uniform integer in ``0 … q − 1``, exactly: rejection on random bytes."""
    nbytes = (q.bit_length() + 7) // 8
    excess = 8 * nbytes - q.bit_length()
    while True:
        r = int.from_bytes(rng.bytes(nbytes), "big") >> excess
        if r < q:
            return r
