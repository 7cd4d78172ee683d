"""The graph a certificate is checked on: lifted windows wide enough for every term of ``ΔΦ``.

For a family, a window ``m`` and patterns, an *edge* is a run of ``W = max(m + V_max, |P|, V_max + 1)``
lifted sites (:mod:`recurrence.allsizes.lifted`) starting at a site ``s`` of phase ``r``, consistent at
every site whose check fits inside it; its tail and head are its first and last ``W − 1`` sites.  A
lifted ring of ``N`` sites consistent at every site is a closed walk of ``N`` edges, one starting at each
site, and the edge starting at ``s`` carries

- the term ``φ(T x at i … i+m−1) − φ(x at i … i+m−1)`` of site ``i = s + V_max`` (``(T x)_j`` reads the
  lifted ``x_{j−V_max} … x_j``, all inside the edge),
- the number of patterns anchored at ``s``, and whether ``s`` holds a car.

So on a ring, ``ΔΦ(x) + (pattern occurrences)`` is the sum of the edges' terms around its walk.  Closed
walks that are no true lift (a full ring's spurious lifts under rule ``tollbooth``) are kept: a
certificate must hold on them too, which can only make it harder to find, never unsound.  Edges on no
cycle are trimmed (they lie on no closed walk).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from fractions import Fraction
from itertools import product

import numpy as np
import numpy.typing as npt

from recurrence.allsizes.certificate import Certificate, Density, Key
from recurrence.allsizes.lifted import (
    CHECK_WIDTH,
    IMAGE_REACH,
    Family,
    Symbol,
    consistent,
    image_cell,
    symbols,
)
from recurrence.errors import ResourceError
from recurrence.model import EMPTY
from recurrence.patterns import Pattern, SiteTest, parse_pattern

__all__ = ["MAX_EDGES", "WindowGraph", "all_keys", "build_window_graph", "density_coefficients", "edge_estimate",
           "edge_weights", "window_width"]

MAX_EDGES = 400_000
"""The most edges (before trimming) a window graph is built with; more is refused up front."""

IntArray = npt.NDArray[np.int64]


def window_width(family: Family, window: int, patterns: Sequence[Pattern]) -> int:
    """``W``, the lifted sites of one edge.

    >>> window_width(Family(None, 2, 0), 3, [parse_pattern("1100")])
    5
    """
    return max(window + IMAGE_REACH(family), CHECK_WIDTH(family), *(len(p.sites) + 1 for p in patterns))


def edge_estimate(family: Family, width: int) -> int:
    """An upper bound on the edges: every plain run of ``width`` sites, the last ``V_max`` with any ``d``.

    Every other site's ``d`` is fixed by the sites ahead of it inside the run.

    >>> edge_estimate(Family(None, 1, 0, "fi"), 5)
    48
    """
    p, reach = family.period, IMAGE_REACH(family)
    total = 0
    for r in range(p):
        count = 1
        for j in range(width):
            count *= len(symbols(family, r + j)) if j >= width - reach else len(family.cells(r + j)) + 1
        total += count
    return total


@dataclass(frozen=True)
class WindowGraph:
    """The trimmed graph of edges of width :attr:`width` (module docstring).

    Attributes
    ----------
    nodes : int
    tails, heads : int arrays
        Per edge.
    runs : tuple of tuple of Symbol
        Per edge, its lifted sites; :attr:`phases` the phase of its first site.
    hits : int array
        Per edge, the patterns anchored at its second site ``s + 1``.
    starts : int array
        Per edge, the patterns anchored at ``s + 1`` but not at ``s``: the first site of a run of
        consecutive occurrences.
    matched : tuple of bool arrays
        Per pattern, per edge, whether it is anchored at ``s``.
    occupied : int array
        Per edge, 1 if its first site holds a car.
    new, old : int arrays
        Per edge, the index in :attr:`keys` of the window of ``T x`` and of ``x`` at ``s + V_max``.
    keys : tuple of Key
        Every window of ``m`` plain sites that some edge reads.
    """

    family: Family
    window: int
    patterns: tuple[str, ...]
    width: int
    nodes: int
    tails: IntArray
    heads: IntArray
    runs: tuple[tuple[Symbol, ...], ...]
    phases: IntArray
    hits: IntArray
    starts: IntArray
    matched: tuple[npt.NDArray[np.bool_], ...]
    occupied: IntArray
    new: IntArray
    old: IntArray
    keys: tuple[Key, ...]

    @property
    def edges(self) -> int:
        """Number of edges."""
        return len(self.runs)


def _runs(family: Family, phase: int, width: int) -> Iterator[tuple[Symbol, ...]]:
    """Every run of ``width`` lifted sites from ``phase``, consistent wherever its check fits inside."""
    check = CHECK_WIDTH(family)
    choices = [symbols(family, phase + j) for j in range(width)]

    def grow(run: tuple[Symbol, ...]) -> Iterator[tuple[Symbol, ...]]:
        if len(run) == width:
            yield run
            return
        for sym in choices[len(run)]:
            longer = (*run, sym)
            first = len(longer) - check
            if first < 0 or consistent(family, phase + first, longer[first:first + check]):
                yield from grow(longer)

    yield from grow(())


def _matches(test: SiteTest, cell: int, booth: bool) -> bool:
    return not ((test.booth is not None and booth != test.booth)
                or (test.occupied is not None and (cell != EMPTY) != test.occupied)
                or (test.wait is not None and cell != test.wait)
                or (test.waiting is not None and (cell > 0) != test.waiting))


def _at(family: Family, phase: int, run: Sequence[Symbol], pattern: Pattern, at: int) -> bool:
    return all(_matches(t, run[at + j][0], family.is_booth(phase + at + j)) for j, t in enumerate(pattern.sites))


def build_window_graph(family: Family, window: int, patterns: Sequence[str]) -> WindowGraph:
    """The window graph of a family for a potential of ``window`` sites and the given patterns.

    Raises
    ------
    ResourceError
        Up front, when :func:`edge_estimate` is above :data:`MAX_EDGES`.

    Examples
    --------
    >>> g = build_window_graph(Family(None, 1, 0, "fi"), 1, ["11"])
    >>> g.width, g.nodes, g.edges, g.keys
    (3, 6, 12, ((0, (-1,)), (0, (0,))))
    """
    parsed = [parse_pattern(p) for p in patterns]
    width = window_width(family, window, parsed)
    estimate = edge_estimate(family, width)
    if estimate > MAX_EDGES:
        raise ResourceError(f"window {window} needs up to {estimate:,} edges of {width} lifted sites "
                            f"(more than {MAX_EDGES:,}); give a smaller window")
    p, reach = family.period, IMAGE_REACH(family)
    runs = [(r, run) for r in range(p) for run in _runs(family, r, width)]
    node_of: dict[tuple[int, tuple[Symbol, ...]], int] = {}
    tails = [node_of.setdefault((r, run[:-1]), len(node_of)) for r, run in runs]
    heads = [node_of.setdefault(((r + 1) % p, run[1:]), len(node_of)) for r, run in runs]
    keep = _on_cycles(len(node_of), tails, heads)
    runs = [runs[e] for e in keep]
    return _assemble(family, window, tuple(patterns), parsed, width, runs, reach)


def _on_cycles(nodes: int, tails: list[int], heads: list[int]) -> list[int]:
    """The edges left after repeatedly removing those whose tail has no way in or head no way out."""
    alive = np.ones(len(tails), dtype=bool)
    t, h = np.asarray(tails, dtype=np.int64), np.asarray(heads, dtype=np.int64)
    while True:
        into = np.bincount(h[alive], minlength=nodes)
        out = np.bincount(t[alive], minlength=nodes)
        dead = alive & ((into[t] == 0) | (out[h] == 0))
        if not dead.any():
            return [int(e) for e in np.flatnonzero(alive)]
        alive &= ~dead


def _assemble(family: Family, window: int, patterns: tuple[str, ...], parsed: Sequence[Pattern], width: int,
              runs: list[tuple[int, tuple[Symbol, ...]]], reach: int) -> WindowGraph:
    p = family.period
    node_of: dict[tuple[int, tuple[Symbol, ...]], int] = {}
    key_of: dict[Key, int] = {}
    tails, heads, new, old, hits, starts, occ = [], [], [], [], [], [], []
    matched: list[list[bool]] = [[] for _ in parsed]
    for r, run in runs:
        tails.append(node_of.setdefault((r, run[:-1]), len(node_of)))
        heads.append(node_of.setdefault(((r + 1) % p, run[1:]), len(node_of)))
        i = (r + reach) % p
        image = tuple(image_cell(family, i + j, run[j:j + reach + 1]) for j in range(window))
        plain = tuple(run[reach + j][0] for j in range(window))
        new.append(key_of.setdefault((i, image), len(key_of)))
        old.append(key_of.setdefault((i, plain), len(key_of)))
        here = [_at(family, r, run, pat, 0) for pat in parsed]
        after = [_at(family, r, run, pat, 1) for pat in parsed]
        hits.append(sum(after))
        starts.append(sum(later and not now for now, later in zip(here, after, strict=True)))
        for i, now in enumerate(here):
            matched[i].append(now)
        occ.append(int(run[0][0] != EMPTY))
    keys = tuple(sorted(key_of, key=key_of.__getitem__))
    return WindowGraph(family, window, patterns, width, len(node_of), _ints(tails), _ints(heads),
                       tuple(run for _, run in runs), _ints([r for r, _ in runs]), _ints(hits), _ints(starts),
                       tuple(np.asarray(m, dtype=np.bool_) for m in matched), _ints(occ), _ints(new), _ints(old),
                       keys)


def _ints(values: list[int]) -> IntArray:
    return np.asarray(values, dtype=np.int64)


def density_coefficients(graph: WindowGraph, density: Density | None) -> list[Fraction]:
    """Per edge, the coefficient of ``μ`` in its weight: ``ρ* − occ`` for ``<=``, ``occ − ρ*`` for ``>=``."""
    if density is None:
        return [Fraction(0)] * graph.edges
    sign = 1 if density.op == "<=" else -1
    return [sign * (density.rho - int(o)) for o in graph.occupied]


def edge_weights(graph: WindowGraph, cert: Certificate) -> list[Fraction]:
    """Each edge's exact weight ``φ(new) − φ(old) + hits + μ · (density coefficient)`` under ``cert``
    (``starts`` instead of ``hits`` when the certificate counts runs).

    The closed walk of a ring adds up to ``ΔΦ(x) + (pattern occurrences or runs) − μ (n − ρ* N)``
    (``μ (ρ* N − n)`` for ``>=``), so "no positive cycle" is the certificate's claim on every ring.
    """
    phi = [cert.weights.get(k, Fraction(0)) for k in graph.keys]
    mu = density_coefficients(graph, cert.density)
    count = graph.starts if cert.count == "runs" else graph.hits
    return [phi[int(a)] - phi[int(b)] + int(c) + cert.mu * m
            for a, b, c, m in zip(graph.new, graph.old, count, mu, strict=True)]


def all_keys(family: Family, window: int) -> Iterator[Key]:
    """Every window of ``window`` plain sites of every phase (the keys a certificate may name)."""
    for r in range(family.period):
        for cells in product(*((EMPTY, *family.cells(r + j)) for j in range(window))):
            yield r, cells
