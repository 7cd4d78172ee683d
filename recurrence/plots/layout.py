"""Layout algorithms of the figures, as pure functions: label rows, legend entries, basin layouts.

Nothing here imports matplotlib; the drawing modules of :mod:`recurrence.plots`
measure what they need (text widths in data units) and hand it in.

- :func:`label_rows` stacks labels into the fewest rows in which none overlap;
- :func:`legend_entries` lists what a fundamental diagram shows, each entry
  looking like what is drawn (shape = kind of point, colour = ring), in reading order;
- :func:`radial_layout` places one basin of attraction as a sunburst, and
  :func:`shelf_pack` places several basins in rows.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

from recurrence.model import Ring
from recurrence.plots.style import DISAGREE_COLOUR, ring_colour
from recurrence.points import RingPoint, disagreeing

__all__ = [
    "CURVE_COLOUR",
    "CURVE_ENTRIES",
    "LegendEntry",
    "agreement_note",
    "coinciding",
    "label_rows",
    "legend_columns",
    "legend_entries",
    "radial_layout",
    "ring_label",
    "ring_order",
    "shelf_pack",
    "text_words",
    "wrap_words",
]

NEUTRAL = "0.35"
"""The grey of the kind entries of a legend: their shape is what they show, the rings have the colours."""


def label_rows(starts: Sequence[float], widths: Sequence[float], gap: float = 0.0) -> list[int]:
    """The row of each label ``[start, start + width]``: the fewest rows, no two labels of a row within ``gap``.

    Labels are taken by increasing start; each goes into the first row whose
    last label ends more than ``gap`` before it (first fit on intervals sorted by
    start uses the fewest rows: as many as labels overlap at one point).

    Examples
    --------
    >>> label_rows([0.125, 0.15, 0.2], [0.2, 0.2, 0.2])
    [0, 1, 2]
    >>> label_rows([0.2, 0.5], [0.2, 0.2])
    [0, 0]
    """
    order = sorted(range(len(starts)), key=lambda i: starts[i])
    ends: list[float] = []
    rows = [0] * len(starts)
    for i in order:
        row = next((r for r, end in enumerate(ends) if end + gap < starts[i]), len(ends))
        if row == len(ends):
            ends.append(starts[i] + widths[i])
        else:
            ends[row] = starts[i] + widths[i]
        rows[i] = row
    return rows


@dataclass(frozen=True)
class LegendEntry:
    """One legend entry, described without matplotlib.

    Attributes
    ----------
    label : str
    kind : str
        ``"curve"`` (a line), ``"limit"`` (the curve's open circle at ``ρ = 1``),
        ``"jam"`` (its filled circle), ``"attractor"``, ``"ensemble"``,
        ``"coincide"`` (a dot inside a diamond), ``"orbit"``, ``"disagree"`` (a red
        ring) or ``"ring"`` (a colour swatch).
    colour : str
        The colour drawn.
    """

    label: str
    kind: str
    colour: str


_KIND_LABELS: dict[str, str] = {
    "attractor": "attractor (exhaustive)",
    "ensemble": r"mean over $S(N, n)$",
    "coincide": "attractor = mean",
    "orbit": "random-state attractor",
}
CURVE_ENTRIES: tuple[tuple[str, str], ...] = (
    ("curve", "Theorem 1"),
    ("limit", r"limit $\rho \to 1$"),
    ("jam", r"jam at $\rho = 1$"),
)
"""The curve's entries: the line, the open circle of its limit from below at ``ρ = 1``, the filled one of the
jam (every car stopped)."""
CURVE_COLOUR = "0.15"


def ring_label(ring: Ring, *, tex: bool = False) -> str:
    """The name of a ring: its size, and its booths unless evenly spaced from site 0 (in mathtext for a
    legend with ``tex``).

    >>> ring_label(Ring.uniform(20, 2, vmax=3, t_wait=2)), ring_label(Ring(20, (0, 5), vmax=3, t_wait=2))
    ('N = 20', 'N = 20, booths at [0, 5]')
    >>> ring_label(Ring.uniform(20, 2, vmax=3, t_wait=2), tex=True)
    '$N = 20$'
    """
    size = f"$N = {ring.sites}$" if tex else f"N = {ring.sites}"
    if ring.booths and ring.sites % len(ring.booths) == 0 and \
            ring.booths == tuple(range(0, ring.sites, ring.sites // len(ring.booths))):
        return size
    return f"{size}, booths at {list(ring.booths)}"


def ring_order(rings: Iterable[Ring]) -> list[Ring]:
    """Rings by size, the evenly spaced ring of a size before the others.

    >>> [ring_label(r) for r in ring_order([Ring(20, (0, 5), 3, 2), Ring.uniform(20, 2, 3, 2),
    ...                                      Ring.uniform(10, 1, 3, 2)])]
    ['N = 10', 'N = 20', 'N = 20, booths at [0, 5]']
    """
    return sorted(set(rings), key=lambda r: (r.sites, ring_label(r) != f"N = {r.sites}", r.booths))


def coinciding(points: Iterable[RingPoint]) -> list[RingPoint]:
    """The attractor points drawn exactly on their ring's ensemble mean (a dot inside the diamond).

    >>> from fractions import Fraction as F
    >>> ring = Ring.uniform(10, 1, vmax=3, t_wait=0)
    >>> pts = [RingPoint(ring, 4, F(5, 4), "attractor"), RingPoint(ring, 4, F(5, 4), "ensemble"),
    ...        RingPoint(ring, 6, F(1), "attractor"), RingPoint(ring, 6, F(9, 10), "ensemble")]
    >>> [(p.cars, p.mean_speed) for p in coinciding(pts)]
    [(4, Fraction(5, 4))]
    """
    pts = list(points)
    means = {(p.ring, p.cars, p.mean_speed) for p in pts if p.kind == "ensemble"}
    return [p for p in pts if p.kind == "attractor" and (p.ring, p.cars, p.mean_speed) in means]


def legend_entries(points: Sequence[RingPoint], *, curve: bool = True) -> list[LegendEntry]:
    r"""What a fundamental diagram of ``points`` shows, one entry each, in reading order.

    First the curve and its two circles at ``ρ = 1`` (the limit from below,
    open; the jam, filled), then one grey entry per kind of point drawn (a dot
    inside a diamond when an attractor equals its ring's ensemble mean), then
    the red ring of disagreeing points if any, then one colour swatch per ring.

    Examples
    --------
    >>> from fractions import Fraction as F
    >>> ring = Ring.uniform(10, 1, vmax=3, t_wait=0)
    >>> pts = [RingPoint(ring, 4, F(5, 4), "attractor"), RingPoint(ring, 4, F(5, 4), "ensemble")]
    >>> [(e.kind, e.label) for e in legend_entries(pts)]  # doctest: +NORMALIZE_WHITESPACE
    [('curve', 'Theorem 1'), ('limit', 'limit $\\rho \\to 1$'), ('jam', 'jam at $\\rho = 1$'),
     ('attractor', 'attractor (exhaustive)'), ('ensemble', 'mean over $S(N, n)$'),
     ('coincide', 'attractor = mean'), ('ring', '$N = 10$')]
    """
    kinds: set[str] = {p.kind for p in points}
    if coinciding(points):
        kinds.add("coincide")
    entries = [LegendEntry(text, kind, CURVE_COLOUR) for kind, text in CURVE_ENTRIES] if curve else []
    entries += [LegendEntry(text, kind, NEUTRAL) for kind, text in _KIND_LABELS.items() if kind in kinds]
    if disagreeing(points):
        entries.append(LegendEntry("differs from Theorem 1", "disagree", DISAGREE_COLOUR))
    swatches = [LegendEntry(ring_label(r, tex=True), "ring", ring_colour(r))
                for r in ring_order(p.ring for p in points)]
    return entries + list(dict.fromkeys(swatches))  # rings of other V_max or t_wait share a size's swatch


def legend_columns(widths: Sequence[float], available: float, *, handle: float, spacing: float) -> int:
    """The most columns in which a legend of labels this wide fits ``available`` points (at least one).

    The entries fill the columns top to bottom, as matplotlib lays them out:
    ``ceil(n / ncol)`` rows; a column is as wide as its widest label plus ``handle``
    (the handle and its gap), and columns are ``spacing`` apart.

    Examples
    --------
    >>> legend_columns([60, 60, 60, 60], 300, handle=20, spacing=10)  # three columns would leave one empty
    2
    >>> legend_columns([60, 60, 60, 60], 100, handle=20, spacing=10)
    1
    """
    n = len(widths)
    for ncol in range(n, 1, -1):
        rows = -(-n // ncol)
        if -(-n // rows) < ncol:  # fewer columns hold these rows: matplotlib would leave one empty
            continue
        columns = [widths[c * rows:(c + 1) * rows] for c in range(ncol)]
        total = sum(max(col) + handle for col in columns if col) + spacing * (ncol - 1)
        if total <= available:
            return ncol
    return 1


def text_words(text: str) -> list[str]:
    """The words of ``text`` between which a line may break: spaces inside ``$…$`` (mathtext) do not count.

    >>> text_words(r"$d = 1/10$ in every panel")
    ['$d = 1/10$', 'in', 'every', 'panel']
    """
    words: list[str] = []
    for token in text.split(" "):
        if words and words[-1].count("$") % 2:
            words[-1] += " " + token
        else:
            words.append(token)
    return words


def wrap_words(widths: Sequence[float], space: float, available: float) -> list[int]:
    """How many words go on each line, greedily, so that no line is wider than ``available`` (a word
    wider than that has a line of its own).

    >>> wrap_words([30, 30, 30, 30], 5, 70)
    [2, 2]
    >>> wrap_words([100, 10], 5, 70)
    [1, 1]
    """
    lines: list[int] = []
    width = 0.0
    for w in widths:
        if lines and width + space + w <= available:
            lines[-1] += 1
            width += space + w
        else:
            lines.append(1)
            width = w
    return lines


def agreement_note(panels: Mapping[str, Sequence[RingPoint]]) -> str | None:
    """How many exact points of each panel equal Theorem 1, in words (``None`` without points that have a
    Theorem 1 value: another rule, per-booth waits).

    >>> from fractions import Fraction as F
    >>> ring = Ring.uniform(10, 1, vmax=3, t_wait=0)
    >>> good, bad = RingPoint(ring, 4, F(5, 4), "attractor"), RingPoint(ring, 4, F(1), "orbit")
    >>> agreement_note({"": [good, good]})
    'all 2 exact ring points equal Theorem 1'
    >>> agreement_note({"(a)": [good], "(b)": [good, bad]})
    'exact ring points equal to Theorem 1: (a) 1 of 1, (b) 1 of 2 (the others circled)'
    >>> agreement_note({"": [RingPoint(Ring.uniform(10, 1, vmax=3, t_wait=0, rule="fi"), 4, F(1), "orbit")]}) is None
    True
    """
    checked = {name: [p for p in pts if p.theorem is not None] for name, pts in panels.items()}
    counts = {name: (len(pts) - len(disagreeing(pts)), len(pts)) for name, pts in checked.items() if pts}
    if not counts:
        return None
    if len(counts) == 1 and "" in counts:
        good, total = counts[""]
        if good == total:
            return f"all {total} exact ring points equal Theorem 1"
        return f"{total - good} of {total} exact ring points differ from Theorem 1 (circled)"
    text = ", ".join(f"{name} {good} of {total}" for name, (good, total) in counts.items())
    circled = " (the others circled)" if any(g < t for g, t in counts.values()) else ""
    return f"exact ring points equal to Theorem 1: {text}{circled}"


def radial_layout(
    successor: Mapping[str, str], recurrent: Iterable[str], nodes: Sequence[str]
) -> tuple[dict[str, tuple[float, float]], float]:
    """A sunburst layout of one basin: the cycle on an inner circle, the trees radiating outward.

    Each node gets an angular sector proportional to the leaves under it; depth
    ``k`` (steps to the cycle) sits at radius ``r0 + k``.

    Parameters
    ----------
    successor : mapping
        Every node's image ``T(s)``.
    recurrent : iterable of str
        The recurrent nodes (those on the basin's cycle among ``nodes``).
    nodes : sequence of str
        The nodes of one basin.

    Returns
    -------
    positions : dict
        Node → ``(x, y)``.
    radius : float
        The outer radius.

    Examples
    --------
    >>> pos, r = radial_layout({"a": "b", "b": "a", "c": "a", "d": "c"}, {"a", "b"}, ["a", "b", "c", "d"])
    >>> r, sorted(pos)
    (2.8, ['a', 'b', 'c', 'd'])
    >>> round(math.dist(pos["a"], (0, 0)), 6), round(math.dist(pos["d"], (0, 0)), 6)
    (0.8, 2.8)
    """
    node_set, cyclic = set(nodes), set(recurrent) & set(nodes)
    preimages: dict[str, list[str]] = {v: [] for v in nodes}
    for u in nodes:
        if u not in cyclic and successor[u] in preimages:
            preimages[successor[u]].append(u)
    cycle = [min(cyclic)]
    while (nxt := successor[cycle[-1]]) != cycle[0]:
        cycle.append(nxt)

    def children(v: str) -> list[str]:
        return sorted(u for u in preimages[v] if u in node_set)

    leaves: dict[str, int] = {}
    for c in cycle:
        stack, order = [c], []
        while stack:
            u = stack.pop()
            order.append(u)
            stack.extend(children(u))
        for u in reversed(order):
            kids = children(u)
            leaves[u] = sum(leaves[k] for k in kids) if kids else 1
    r0 = 0.0 if len(cycle) == 1 else max(0.8, len(cycle) / (2 * math.pi) * 0.9)
    weights = [sum(leaves[k] for k in children(c)) or 1 for c in cycle]
    total = sum(weights)
    pos: dict[str, tuple[float, float]] = {}
    depth_max, start = 0, math.pi / 2
    for c, w in zip(cycle, weights, strict=True):
        span = 2 * math.pi * w / total
        pos[c] = (r0 * math.cos(start + span / 2), r0 * math.sin(start + span / 2))
        stack2: list[tuple[str, float, float, int]] = [(c, start, span, 0)]
        while stack2:
            v, lo, width, depth = stack2.pop()
            depth_max = max(depth_max, depth)
            kids = children(v)
            n_leaves = sum(leaves[k] for k in kids)
            a = lo
            for k in kids:
                kw = width * leaves[k] / n_leaves
                ang, rad = a + kw / 2, r0 + depth + 1
                pos[k] = (rad * math.cos(ang), rad * math.sin(ang))
                stack2.append((k, a, kw, depth + 1))
                a += kw
        start += span
    return pos, r0 + depth_max


def shelf_pack(radii: Sequence[float], gap: float = 1.4) -> tuple[list[tuple[float, float]], float, float]:
    """Centres for discs of the given radii, left to right in rows of about equal total width.

    Returns the centres, the total width and the total height (the rows go downward from ``y = 0``,
    each with ``1.6`` units below its discs for a caption).

    Examples
    --------
    >>> centres, width, height = shelf_pack([1.0, 1.0])
    >>> centres, width, height
    ([(1.0, -1.0), (4.4, -1.0)], 5.4, 3.6)
    """
    radii = [max(r, 0.6) for r in radii]
    widths = [2 * r + gap for r in radii]
    row_limit = max(max(widths, default=0.0), 1.8 * math.sqrt(sum(w * w for w in widths)))
    centres: list[tuple[float, float]] = []
    x, y_top, row_height, extent_x = 0.0, 0.0, 0.0, 0.0
    for r, w in zip(radii, widths, strict=True):
        if x > 0 and x + w > row_limit:
            x, y_top, row_height = 0.0, y_top - row_height, 0.0
        centres.append((x + r, y_top - r))
        x += w
        extent_x = max(extent_x, x - gap)
        row_height = max(row_height, 2 * r + 1.6)
    return centres, extent_x, -(y_top - row_height)

