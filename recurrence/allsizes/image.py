"""Whether patterns occur in ``T^k(S)`` on the ring of ``K`` blocks, decided for every ``K`` at once.

The *k-step image graph* stacks the lifted windows of ``x_0, x_1, …, x_k`` (:func:`build_graph` with
``k + 1`` layers): each layer's cells are the :func:`~recurrence.allsizes.lifted.image_cell` of the layer
below and each layer is checked by :func:`~recurrence.allsizes.lifted.consistent`.  A closed walk of
length ``n = K · period`` is an orbit segment ``x_0 → … → x_k`` of the ring of ``K`` blocks, exactly,
provided every layer is the true lift.  When ``x_0`` has an empty site so does every layer (cars are
conserved), and a lift with an empty site is the true one; so the rings with ``n < N`` cars showing a
pattern in ``T^k`` are the lengths of the closed walks through a node whose top layer reads the pattern
and a node whose first site of ``x_0`` is empty (:func:`~recurrence.allsizes.lengths.walk_lengths`).

The full ring (``n = N``) is its own exact case: nobody moves, so ``T^k`` of the full states are the
full states whose booth waits are at most ``max(t_wait − k, 0)``; a small graph of windows of those
decides it.  (The stacked graph keeps the exact correspondence between walks of length ``n`` and rings
of ``n`` sites; a determinised projection would not: its periodic points of period ``n`` may need walks
of a multiple of ``n``.)
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Literal

from recurrence.allsizes.graph import MAX_NODES, LiftedGraph, build_graph
from recurrence.allsizes.lengths import shortest_walk, walk_lengths
from recurrence.allsizes.lifted import Family
from recurrence.allsizes.proof import BlockSet, GraphSize, Progression, Proof
from recurrence.errors import ModelError
from recurrence.model import EMPTY, Ring, State, format_state
from recurrence.patterns import Pattern, SiteTest, parse_pattern
from recurrence.records import Witness
from recurrence.rules import step
from recurrence.validate import check_int

__all__ = ["MAX_STEPS", "ImageAnswer", "check_patterns", "image_graph", "image_occurrences", "in_blocks",
           "marked_nodes", "nonfull_nodes", "prove_image"]

MAX_STEPS = 16
"""The most steps ``k`` asked for (the graph grows with every step)."""


def check_patterns(family: Family, patterns: Sequence[str]) -> tuple[Pattern, ...]:
    """Parse the patterns and refuse one that can never match a ring of the family.

    Raises
    ------
    ModelError
        For a pattern that is not valid notation, a wait above ``t_wait``, a booth token without booths,
        or booth tokens not a whole number of blocks apart.

    Examples
    --------
    >>> [p.text for p in check_patterns(Family(2, 2, 1), ["[1]01", "0[0]"])]
    ['[1]01', '0[0]']
    >>> check_patterns(Family(2, 2, 1), ["[1][1]"])
    Traceback (most recent call last):
    ...
    recurrence.errors.ModelError: pattern '[1][1]': booth tokens 1 and 2 are not whole blocks apart (spacing 2)
    """
    if isinstance(patterns, str) or not patterns:
        raise ModelError("give at least one pattern (a sequence of pattern texts)")
    out = []
    for text in patterns:
        pat = parse_pattern(text, Ring(1, (0,), family.vmax, family.t_wait))
        booths = [j for j, t in enumerate(pat.sites) if t.booth]
        if booths and family.spacing is None:
            raise ModelError(f"pattern {pat.text!r} has a booth token but the rings have no booths")
        for j in booths[1:]:
            if (j - booths[0]) % family.period:
                raise ModelError(f"pattern {pat.text!r}: booth tokens {booths[0] + 1} and {j + 1} are not whole "
                                 f"blocks apart (spacing {family.period})")
        out.append(pat)
    return tuple(out)


def _site_ok(test: SiteTest, booth: bool, cell: int) -> bool:
    """One site test of :meth:`recurrence.patterns.Pattern.matches` on a cell."""
    if test.booth is not None and booth != test.booth:
        return False
    if test.occupied is not None and (cell != EMPTY) != test.occupied:
        return False
    if test.wait is not None and cell != test.wait:
        return False
    return test.waiting is None or (cell > 0) == test.waiting


def _reads(family: Family, phase: int, cells: Sequence[int], patterns: Sequence[Pattern]) -> bool:
    """Whether some pattern matches the cells from their first site (of ``phase``) on."""
    return any(all(_site_ok(t, family.is_booth((phase + j) % family.period), cells[j]) for j, t in enumerate(p.sites))
               for p in patterns)


@dataclass(frozen=True)
class ImageAnswer:
    """The rings of the family whose ``T^k(S)`` shows a pattern, with the pieces of the answer.

    Attributes
    ----------
    occurs_for : BlockSet
        Every ``K`` (blocks) whose ring shows a pattern in ``T^k(S)``.
    partial : BlockSet
        Those with a state of fewer cars than sites.
    full : BlockSet
        Those whose full ring shows a pattern.
    witness : Witness or None
        The smallest ring, a state ``x`` of it whose ``T^k(x)`` shows a pattern.
    graph : GraphSize
        The k-step image graph.
    threshold : int or None
        In sites: every length of the right period above it is in :attr:`partial`.
    """

    occurs_for: BlockSet
    partial: BlockSet
    full: BlockSet
    witness: Witness | None
    graph: GraphSize
    threshold: int | None


def in_blocks(lengths: BlockSet, period: int) -> BlockSet:
    """A set of walk lengths (multiples of ``period``) as the numbers of blocks.

    >>> from recurrence.allsizes.proof import Progression
    >>> in_blocks(BlockSet.of([2], [Progression(6, 4, 2)]), 2).describe()
    'K ∈ {K ≥ 1 : K ≡ 1 mod 2}'
    """
    finite = [n // period for n in lengths.finite]
    progs = []
    for p in lengths.progressions:
        assert p.modulus % period == 0 and p.residue % period == 0
        modulus = p.modulus // period
        progs.append(Progression(-(-p.start // period), modulus, (p.residue // period) % modulus))
    return BlockSet.of(finite, progs)


def marked_nodes(g: LiftedGraph, patterns: Sequence[Pattern]) -> list[int]:
    """The nodes whose top layer reads a pattern from its first site on.

    >>> f = Family(None, 1, 0)
    >>> g = image_graph(f, 1, check_patterns(f, ["11"]))
    >>> len(g.nodes), len(marked_nodes(g, check_patterns(f, ["11"]))), len(nonfull_nodes(g))
    (20, 10, 10)
    """
    top = (g.layers - 1) * g.family.vmax
    return [i for i, (r, rows) in enumerate(g.nodes)
            if _reads(g.family, (r + top) % g.family.period, [c for c, _ in rows[-1]], patterns)]


def nonfull_nodes(g: LiftedGraph) -> list[int]:
    """The nodes whose first site of ``x_0`` is empty: a closed walk through one is a ring with an empty
    site, whose every layer is then the true lift."""
    return [i for i in range(len(g.nodes)) if g.first(i)[0] == EMPTY]


def image_graph(family: Family, steps: int, patterns: Sequence[Pattern], *, max_nodes: int = MAX_NODES) -> LiftedGraph:
    """The k-step image graph, its top layer wide enough to read every pattern (see :func:`marked_nodes`)."""
    return build_graph(family, steps + 1, max(len(p.sites) for p in patterns), max_nodes=max_nodes)


def image_occurrences(family: Family, patterns: Sequence[str], steps: int, *,
                      max_nodes: int = MAX_NODES) -> ImageAnswer:
    """For which ``K`` the ring of ``K`` blocks has a state ``x`` with a pattern in ``T^k(x)``.

    Raises
    ------
    ModelError
        For bad patterns (:func:`check_patterns`) or ``steps`` out of ``1 … MAX_STEPS``;
        :class:`~recurrence.errors.ResourceError` up front for a graph above ``max_nodes``.

    Examples
    --------
    >>> a = image_occurrences(Family(None, 1, 0), ["11"], 1)
    >>> a.occurs_for.describe(), a.partial.describe(), a.full.describe()
    ('every K ≥ 1', 'K ∈ {K ≥ 3}', 'every K ≥ 1')
    """
    check_int("steps", steps, minimum=1, maximum=MAX_STEPS)
    pats = check_patterns(family, patterns)
    g = image_graph(family, steps, pats, max_nodes=max_nodes)
    required = nonfull_nodes(g)
    found = walk_lengths(g.succ, marked_nodes(g, pats), required)
    partial = in_blocks(found.lengths, family.period)
    full, full_state = _full_rings(family, pats, steps)
    occurs = BlockSet.of([*partial.finite, *full.finite], [*partial.progressions, *full.progressions])
    witness = None
    k_partial, k_full = partial.smallest(), full.smallest()
    if k_partial is not None and (k_full is None or k_partial <= k_full):
        assert found.start is not None
        walk = shortest_walk(g.succ, found.start, k_partial * family.period, required)
        cells = [EMPTY] * len(walk)
        for t, i in enumerate(walk):
            cells[(g.phase(walk[0]) + t) % len(walk)] = g.first(i)[0]
        witness = _witness(family, pats, steps, k_partial, State(tuple(cells)))
    elif k_full is not None:
        witness = _witness(family, pats, steps, k_full, full_state(k_full))
    return ImageAnswer(occurs, partial, full, witness, g.size, found.threshold)


def _full_rings(family: Family, pats: Sequence[Pattern], steps: int) -> tuple[BlockSet, Callable[[int], State]]:
    """The ``K`` whose full ring shows a pattern in ``T^k``, and a full preimage state for a ``K``.

    ``T^k`` of the full states are the full states with booth waits ``0 … max(t_wait − k, 0)``: a graph
    of windows (as wide as the longest pattern) of those cells, a node marked where a pattern reads.
    """
    left, period = max(family.t_wait - steps, 0), family.period
    width = max(len(p.sites) for p in pats)
    alphabet = [tuple(range(left + 1)) if family.is_booth(r) else (0,) for r in range(period)]
    nodes = [(r, w) for r in range(period)
             for w in itertools.product(*(alphabet[(r + j) % period] for j in range(width)))]
    index = {node: i for i, node in enumerate(nodes)}
    succ = [[index[((r + 1) % period, (*w[1:], c))] for c in alphabet[(r + width) % period]] for r, w in nodes]
    marked = [i for i, (r, w) in enumerate(nodes) if _reads(family, r, w, pats)]
    found = walk_lengths(succ, marked)
    blocks = in_blocks(found.lengths, period)

    def preimage(k: int) -> State:
        assert found.start is not None
        walk = shortest_walk(succ, found.start, k * period) if k * period >= 1 else []
        cells = [0] * (k * period)
        r0 = nodes[walk[0]][0]
        for t, i in enumerate(walk):
            c = nodes[i][1][0]
            cells[(r0 + t) % len(cells)] = c + steps if c > 0 else 0
        return State(tuple(cells))

    return blocks, preimage


def _witness(family: Family, pats: Sequence[Pattern], steps: int, blocks: int, x: State) -> Witness:
    """The witness record of ``x`` on the ring of ``blocks`` blocks, replayed with the reference step."""
    ring = family.ring(blocks)
    y = x
    for _ in range(steps):
        y = step(ring, y).state
    where = [(p.text, a) for p in pats for a in range(ring.sites) if p.matches(ring, y, a)]
    if not where:
        raise AssertionError(f"the witness {format_state(ring, x)} does not replay: T^{steps} gives "
                             f"{format_state(ring, y)}")
    text, at = where[0]
    note = f"T^{steps}(x) = {format_state(ring, y)} shows {text} at site {at}"
    return Witness(ring, x.n_cars, x, note, x)


def prove_image(family: Family, patterns: Sequence[str], steps: int, *, max_nodes: int = MAX_NODES) -> Proof:
    """Decide for every ring size ``K`` whether a pattern occurs in ``T^k(S)``.

    Status ``"proved"`` when no ring of the family shows a pattern in ``T^k(S)``, else ``"occurs"`` with
    :attr:`~recurrence.allsizes.proof.Proof.occurs_for` and the smallest witness.

    Examples
    --------
    Rule 184 (rule ``fi``, ``V_max = 1``, no booths) has no ``1100`` in ``T(S)``; the paper's rule moves
    every car one site there, so every pattern survives:

    >>> prove_image(Family(None, 1, 0, "fi"), ["1100"], 1).summary()
    'proved for every K ≥ 1'
    >>> p = prove_image(Family(None, 1, 0), ["1100"], 2)
    >>> p.summary(), p.witness.note
    ('occurs for K ∈ {K ≥ 4}', 'T^2(x) = 0011 shows 1100 at site 2')
    """
    begun = time.perf_counter()
    answer = image_occurrences(family, patterns, steps, max_nodes=max_nodes)
    seconds = time.perf_counter() - begun
    texts = tuple(p.text for p in check_patterns(family, patterns))
    status: Literal["proved", "occurs"] = "occurs" if not answer.occurs_for.is_empty() else "proved"
    what = " or ".join(texts)
    reason = (f"no ring of the family shows {what} in T^{steps}(S)" if status == "proved" else
              f"{what} in T^{steps}(S) for {answer.occurs_for.describe()}")
    return Proof("image", family, texts, steps, None, status, answer.occurs_for, answer.witness, answer.graph,
                 reason, seconds=seconds)
