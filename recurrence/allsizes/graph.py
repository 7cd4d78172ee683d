"""The de Bruijn graph of lifted windows: its closed walks of length ``K · period`` are the lifted rings.

A node is a window of lifted sites with the phase of its first site; an edge is one site longer: the two
nodes it overlaps.  Every site of a closed walk is the first site of exactly one edge, where it is checked
(:func:`~recurrence.allsizes.lifted.consistent`), so the closed walks of length ``n`` are exactly the
``n``-periodic lifted sequences consistent at every site (the phase makes ``n`` a multiple of the
period, ``n = K · period`` for the ring of ``K`` blocks).

The same construction stacks ``layers`` lifted windows, the configurations ``x_0, …, x_k`` of an orbit
(:mod:`recurrence.allsizes.image`): layer ``i`` covers the sites from ``i · V_max`` on to the window's end
(a staircase), so that the cells of each layer above the first are
:func:`~recurrence.allsizes.lifted.image_cell` of the layer below, inside the window.  Windows are built
site by site from the left, each new site checked at once (its cells, the consistency of every layer's
site whose ``V_max`` sites ahead are now known, and whether the sites still waiting for theirs can be
completed), never by enumerating the whole alphabet power.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from functools import cached_property, lru_cache
from typing import TYPE_CHECKING, Any

from recurrence.allsizes.lifted import Family, Symbol, consistent, image_cell, symbols
from recurrence.allsizes.proof import GraphSize
from recurrence.errors import ResourceError
from recurrence.model import EMPTY

if TYPE_CHECKING:
    import networkx as nx

__all__ = ["MAX_NODES", "LiftedGraph", "Node", "build_graph", "completable", "de_bruijn"]

MAX_NODES = 400_000
"""The most nodes a graph is built with by default."""

Layers = tuple[tuple[Symbol, ...], ...]
Node = tuple[int, Layers]
"""``(phase of the first site of layer 0, the layers' windows)``."""


def completable(family: Family, phase: int, window: tuple[Symbol, ...]) -> bool:
    """Whether a window of fewer than ``V_max + 1`` sites can still be completed to a consistent one.

    >>> f = Family(None, 3, 0)
    >>> completable(f, 0, ((0, 1), (-1, 0))), completable(f, 0, ((0, 1), (-1, 0), (-1, 0)))
    (True, False)
    """
    cell, d = window[0]
    if cell == EMPTY or cell > 0:
        return d == 0
    seen = len(window) - 1
    if any(c != EMPTY for c, _ in window[1:]):
        pad = window + ((EMPTY, 0),) * (family.vmax + 1 - len(window))
        return consistent(family, phase, pad)
    if seen == 0:
        return True
    return d >= min(family.cap(phase), seen)  # a leader whose gap is at least what is seen


@dataclass(frozen=True)
class LiftedGraph:
    """A graph of stacked lifted windows and its adjacency.

    Attributes
    ----------
    family : Family
    layers : int
        Stacked lifted configurations (1: the plain de Bruijn graph).
    top_width : int
        Sites of the top layer's window (layer ``i`` has ``top_width + (layers - 1 - i) · V_max``).
    nodes : tuple of Node
        Sorted; a node's index is its position.
    succ : tuple of tuple of int
        The successors of each node.
    """

    family: Family
    layers: int
    top_width: int
    nodes: tuple[Node, ...]
    succ: tuple[tuple[int, ...], ...]

    @property
    def size(self) -> GraphSize:
        """Its nodes and edges.

        >>> g = de_bruijn(Family(None, 1, 0))
        >>> g.size, g.phase(0), g.first(2), g.succ[2]
        (GraphSize(nodes=3, edges=6), 0, (0, 1), (0, 2))
        >>> sorted(g.to_networkx().edges)[:3], g.adjacency().toarray().tolist()
        ([(0, 0), (0, 1), (0, 2)], [[1, 1, 1], [0, 1, 0], [1, 0, 1]])
        """
        return GraphSize(len(self.nodes), sum(map(len, self.succ)))

    @cached_property
    def index(self) -> dict[Node, int]:
        """Each node's index."""
        return {node: i for i, node in enumerate(self.nodes)}

    def phase(self, i: int) -> int:
        """The phase of node ``i``'s first site (of layer 0)."""
        return self.nodes[i][0]

    def first(self, i: int, layer: int = 0) -> Symbol:
        """The first lifted site of a layer of node ``i``."""
        return self.nodes[i][1][layer][0]

    def to_networkx(self) -> nx.DiGraph:
        """The graph as a ``networkx.DiGraph`` on node indices (for tests and inspection)."""
        import networkx as nx

        g = nx.DiGraph()
        g.add_nodes_from(range(len(self.nodes)))
        g.add_edges_from((u, v) for u, vs in enumerate(self.succ) for v in vs)
        return g

    def adjacency(self, nodes: list[int] | None = None) -> Any:
        """The adjacency matrix (``scipy.sparse`` CSR of int64), optionally of the subgraph on ``nodes``."""
        import numpy as np
        from scipy import sparse  # type: ignore[import-untyped]

        keep = list(range(len(self.nodes))) if nodes is None else nodes
        where = {u: i for i, u in enumerate(keep)}
        rows, cols = [], []
        for u in keep:
            for v in self.succ[u]:
                if v in where:
                    rows.append(where[u])
                    cols.append(where[v])
        data = np.ones(len(rows), dtype=np.int64)
        return sparse.csr_matrix((data, (rows, cols)), shape=(len(keep), len(keep)), dtype=np.int64)


def _widths(family: Family, layers: int, top_width: int) -> list[int]:
    return [top_width + (layers - 1 - i) * family.vmax for i in range(layers)]


def _extend(family: Family, layers: Layers, offset: int, phase: int) -> Iterator[Layers]:
    """Every way to append the site of phase ``phase`` to a (partial) staircase.

    ``offset`` is that site's position from the staircase's first site: layer ``i`` takes a symbol only
    from position ``i · V_max`` on.  Each new site is checked at once.
    """
    vmax = family.vmax

    def go(i: int, acc: tuple[tuple[Symbol, ...], ...]) -> Iterator[Layers]:
        if i == len(layers):
            yield acc
            return
        if offset < i * vmax:
            yield from go(i + 1, (*acc, layers[i]))
            return
        below = acc[i - 1][-(vmax + 1):] if i else None
        row = layers[i]
        for s in _options(family, phase, below):
            tail = (*row[-vmax:], s)
            if _checked(family, (phase - len(tail) + 1) % family.period, tail, len(row) >= vmax):
                yield from go(i + 1, (*acc, (*row, s)))

    yield from go(0, ())


@lru_cache(maxsize=1 << 16)
def _options(family: Family, phase: int, below: tuple[Symbol, ...] | None) -> tuple[Symbol, ...]:
    """The symbols a new site may take: any, on layer 0; those of the cell the layer below makes."""
    if below is None:
        return symbols(family, phase)
    cell = image_cell(family, phase, below)
    return tuple(s for s in symbols(family, phase) if s[0] == cell)


@lru_cache(maxsize=1 << 20)
def _checked(family: Family, phase0: int, tail: tuple[Symbol, ...], full: bool) -> bool:
    """The checks a row's newest site makes possible, on the row's last ``V_max + 1`` sites (``full``:
    the row has that many; ``phase0``: of ``tail``'s first site): the consistency of the site ``V_max``
    behind the newest, the completability of the sites after it."""
    period = family.period
    if full and not consistent(family, phase0, tail):
        return False
    first = 1 if full else 0
    return all(completable(family, (phase0 + j) % period, tail[j:]) for j in range(first, len(tail)))


def build_graph(family: Family, layers: int = 1, top_width: int | None = None, *,
                max_nodes: int = MAX_NODES) -> LiftedGraph:
    """The graph of staircases of ``layers`` lifted windows (see the module's description).

    Raises
    ------
    ResourceError
        As soon as the windows being built number more than ``max_nodes`` (the message gives the count
        and how far the building got).

    Examples
    --------
    >>> g = build_graph(Family(None, 1, 0))
    >>> g.size, [w for _, (w,) in g.nodes]
    (GraphSize(nodes=3, edges=6), [((-1, 0),), ((0, 0),), ((0, 1),)])
    """
    top = max(family.vmax, top_width or 0)
    widths = _widths(family, layers, top)
    period = family.period
    level: set[tuple[int, Layers]] = {(r, ((),) * layers) for r in range(period)}
    for offset in range(widths[0]):
        nxt = {(r, grown) for r, stair in level
               for grown in _extend(family, stair, offset, (r + offset) % period)}
        if len(nxt) > max_nodes:
            raise ResourceError(f"the graph needs more than {len(nxt):,} windows ({offset + 1} of its "
                                f"{widths[0]} sites built), above the limit of {max_nodes:,} nodes")
        level = nxt
    nodes = tuple(sorted(level))
    index = {node: i for i, node in enumerate(nodes)}
    succ = []
    for r, stair in nodes:
        out = set()
        for grown in _extend(family, stair, widths[0], (r + widths[0]) % period):
            out.add(index[((r + 1) % period, tuple(row[1:] for row in grown))])
        succ.append(tuple(sorted(out)))
    return LiftedGraph(family, layers, top, nodes, tuple(succ))


def de_bruijn(family: Family, *, max_nodes: int = MAX_NODES) -> LiftedGraph:
    """The de Bruijn graph of lifted windows of ``V_max`` sites: its closed walks of length ``K · period``
    are the lifted configurations (true and, on a full ring, spurious) of the ring of ``K`` blocks.

    >>> de_bruijn(Family(2, 2, 1)).size
    GraphSize(nodes=20, edges=50)
    """
    return build_graph(family, 1, family.vmax, max_nodes=max_nodes)
