"""The sampled grid: large uniform rings, a few car counts per piece of Theorem 1, seeded random states.

A :class:`SampledGrid` names the rings of a sampled sweep (``N`` sites with
``N/L`` booths for each spacing ``L`` that divides ``N``), the car counts of
each ring, how many random states each case starts from and with which seed,
and the step budget of an orbit.  Its :meth:`~SampledGrid.key` joins a digest of
those parameters to a digest of the sampling code, and
:func:`sampled_fingerprint` joins that key to a claim's fingerprint: the key a
sampled result is stored under.

Examples
--------
>>> grid = SampledGrid(sites=(20,), spacing=(5,), vmax=(2,), t_wait=(1,), samples=8)
>>> [(r.sites, len(r.booths)) for r in grid.rings()], grid.mode
([(20, 4)], 'sampled')
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any, ClassVar, Literal

import numpy as np

from recurrence.claims import Claim
from recurrence.errors import ModelError, ModelTypeError
from recurrence.model import Ring
from recurrence.theorem import regime, regimes
from recurrence.validate import check_fraction, show
from recurrence.verify.fingerprint import claim_fingerprint, code_key

__all__ = ["SampledGrid", "sampled_fingerprint"]


def _ints(value: Iterable[int], what: str, least: int) -> tuple[int, ...]:
    out = tuple(value)
    if not out or any(isinstance(v, bool) or not isinstance(v, int) or v < least for v in out):
        raise ModelError(f"every {what} of the sampled grid must be an integer >= {least}, got {list(out)}")
    return out


@dataclass(frozen=True)
class SampledGrid:
    """The rings and car counts of a sampled sweep, and how they are sampled.

    The rings are uniform, of ``N`` sites in ``sites`` with ``N/L`` booths for
    each spacing ``L`` in ``spacing`` that divides ``N``, for every ``V_max``
    and ``t_wait`` given.  The car counts of a ring are, per piece of Theorem 1,
    the lowest, middle and highest inside the piece, or ``ρN`` for each
    density of ``densities``.  Each case (ring, ``n``) gets ``samples`` random
    states of its own seed, derived from ``seed`` and the case
    (:meth:`case_seed`); an orbit not closed within ``max_steps`` steps is not
    examined.

    Examples
    --------
    >>> grid = SampledGrid(sites=(100,), spacing=(3, 5), vmax=(2,), t_wait=(1,))
    >>> [(r.sites, len(r.booths)) for r in grid.rings()]
    [(100, 20)]
    >>> grid.cars(grid.rings()[0])
    (1, 20, 40, 41, 70, 99, 100)
    >>> SampledGrid(sites=(100,), spacing=(5,), densities=(Fraction(1, 3),))
    Traceback (most recent call last):
    ...
    recurrence.errors.ModelError: density 1/3 gives 100/3 cars on 100 sites, not a whole number
    """

    sites: tuple[int, ...] = (100, 1000)
    spacing: tuple[int, ...] = (3, 5, 10)
    vmax: tuple[int, ...] = (1, 2, 3, 4)
    t_wait: tuple[int, ...] = (0, 1, 2, 3)
    samples: int = 32
    seed: int = 0
    densities: tuple[Fraction, ...] | None = None
    max_steps: int | None = 10**6
    rule: str = "tollbooth"
    _rings: tuple[Ring, ...] = field(default=(), init=False, repr=False, compare=False)

    mode: ClassVar[Literal["exhaustive", "sampled"]] = "sampled"
    """How the grid is verified: on the attractors reached from random states."""

    def __post_init__(self) -> None:
        for what, least in (("sites", 1), ("spacing", 1), ("vmax", 1), ("t_wait", 0)):
            object.__setattr__(self, what, _ints(getattr(self, what), what, least))
        _ints([self.samples], "samples", 1)
        _ints([self.seed], "seed", 0)
        if self.max_steps is not None:
            _ints([self.max_steps], "max_steps", 1)
        rings = tuple(Ring.uniform(n, n // s, v, t, self.rule) for n in sorted(set(self.sites))
                      for s in sorted(set(self.spacing)) if n % s == 0 for v in self.vmax for t in self.t_wait)
        if not rings:
            raise ModelError(f"no ring size of {list(self.sites)} is a multiple of a spacing of {list(self.spacing)}")
        object.__setattr__(self, "_rings", rings)
        if self.densities is not None:
            given: object = self.densities
            if isinstance(given, str | bytes) or not isinstance(given, Iterable):
                raise ModelTypeError(f"densities must be a sequence of Fraction, got {show(given)}")
            object.__setattr__(self, "densities", tuple(check_fraction("density", d) for d in given))
            self._check_densities()

    def _check_densities(self) -> None:
        assert self.densities is not None
        if not self.densities:
            raise ModelError("the list of densities is empty")
        for d in self.densities:
            if not 0 < d <= 1:
                raise ModelError(f"a density must be in (0, 1], got {d}")
            for n in sorted(set(self.sites)):
                if (d * n).denominator != 1:
                    raise ModelError(f"density {d} gives {d * n} cars on {n} sites, not a whole number")

    def rings(self) -> list[Ring]:
        """The grid's rings, smallest first."""
        return list(self._rings)

    def cars(self, ring: Ring) -> tuple[int, ...]:
        """The car counts sampled on ``ring``, increasing."""
        if self.densities is not None:
            return tuple(sorted({int(d * ring.sites) for d in self.densities}))
        out: set[int] = set()
        n, d = ring.sites, ring.booth_density
        for r in regimes(ring.vmax, ring.t_wait, d):
            lo = int(r.lower * n) + 1 if r.lower < r.upper else int(r.upper * n)
            hi = (-int(-r.upper * n) - 1) if r.upper_open else int(r.upper * n)
            inside = [c for c in (lo, (lo + hi) // 2, hi) if 1 <= c <= n
                      and regime(Fraction(c, n), ring.vmax, ring.t_wait, d).name == r.name]
            out.update(inside)
        return tuple(sorted(out))

    def case_seed(self, ring: Ring, cars: int) -> int:
        """The seed of one case, derived from :attr:`seed` and the case (reproducible, distinct per case).

        >>> g = SampledGrid(sites=(20,), spacing=(5,))
        >>> g.case_seed(g.rings()[0], 4) == g.case_seed(g.rings()[0], 4) != g.case_seed(g.rings()[0], 5)
        True
        """
        words = [self.seed, ring.sites, len(ring.booths), ring.vmax, ring.t_wait, cars]
        return int(np.random.SeedSequence(words).generate_state(1, np.uint64)[0] >> np.uint64(1))

    def parameters(self) -> dict[str, Any]:
        """What, besides the ring, decides a sampled result: seed, samples, densities, max steps."""
        return {"samples": self.samples, "seed": self.seed, "weighting": "state", "max_steps": self.max_steps,
                "densities": "3 per piece of Theorem 1" if self.densities is None
                else [str(d) for d in self.densities]}

    def key(self) -> str:
        """32 hex digits: 16 of the sampling parameters, then 16 of the sampling code's source (every module
        of the package the sampled sweep may import, :func:`recurrence.verify.fingerprint.sampled_modules`), so that
        a result of other sampling code can be told apart from one of other parameters.

        >>> len(SampledGrid().key()), SampledGrid().key()[16:] == SampledGrid(seed=1).key()[16:] == code_key()
        (32, True)
        """
        return hashlib.sha256(json.dumps(self.parameters(), sort_keys=True).encode()).hexdigest()[:16] + code_key()

    def as_json(self) -> dict[str, Any]:
        """The grid as the JSON of ``verify --sampled --json`` gives it.

        >>> SampledGrid(sites=(20,), spacing=(5,)).as_json()["sites"]
        [20]
        """
        return {"sites": sorted(set(self.sites)), "spacing": sorted(set(self.spacing)), "booths": "N/L uniform",
                "vmax": list(self.vmax), "t_wait": list(self.t_wait), **self.parameters(),
                **({} if self.rule == "tollbooth" else {"rule": self.rule})}

    def describe(self) -> list[str]:
        """The lines the verdict table opens with."""
        dens = ("the lowest, middle and highest n inside each piece of Theorem 1" if self.densities is None
                else "rho = " + ", ".join(str(d) for d in self.densities))
        return [f"sampled grid: N {sorted(set(self.sites))}, spacing L {sorted(set(self.spacing))} (K = N/L), "
                f"V_max {list(self.vmax)}, t_wait {list(self.t_wait)}"
                + ("" if self.rule == "tollbooth" else f", rule {self.rule}") + f"; {len(self._rings)} rings",
                f"per ring: {dens}; {self.samples} random states of S(N, n) per case (seed {self.seed}), "
                f"max steps {self.max_steps if self.max_steps is not None else 'none'}"]



def sampled_fingerprint(c: Claim, grid: SampledGrid) -> str:
    """The key a sampled result of ``c`` is stored under: its fingerprint and the grid's :meth:`~SampledGrid.key`.

    >>> from recurrence.claims import claim
    >>> sampled_fingerprint(claim("prop1"), SampledGrid()).startswith(claim_fingerprint(claim("prop1")) + "-")
    True
    """
    return f"{claim_fingerprint(c)}-{grid.key()}"
