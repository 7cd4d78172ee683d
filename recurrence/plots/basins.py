"""State graphs of tiny rings drawn basin by basin: each attractor's cycle, its transient trees, the Garden of Eden.

References
----------
The recurrent states of the paper's Lemmas 2 and 3; Garden-of-Eden states are ``S \\ T(S)``; docs/model.md.
"""

from __future__ import annotations

import math
from typing import Any

from matplotlib.axes import Axes
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure

from recurrence.errors import ModelError
from recurrence.indexing import format_log2, state_space_log2
from recurrence.model import Ring
from recurrence.plots._common import (
    AUTO,
    figure_of,
    fitted,
    ring_params_tex,
    ring_tex,
    speed_tex,
    text_width,
    title_of,
    wrap,
)
from recurrence.plots.layout import legend_columns, radial_layout, shelf_pack
from recurrence.plots.style import Style, style_for

__all__ = ["basins"]

_RECURRENT_COLOUR = "#e6550d"
_TRANSIENT_COLOUR = "#6baed6"


def basins(
    ring: Ring,
    cars: int,
    *,
    part: str | int = "all",
    ax: Axes | None = None,
    labels: bool | None = None,
    max_states: int = 3000,
    width: float | None = None,
    title: str | None = AUTO,
) -> Figure:
    """The state graph of a tiny ring drawn basin by basin: each attractor's cycle and its trees.

    Every state is a node with an arrow to its image ``T(s)``.  Each basin is
    drawn as a sunburst: the attractor's cycle on an inner circle (orange,
    ringed), the transient trees radiating outward with depth = steps to the
    cycle (blue), and the Garden-of-Eden states, which have no preimage, as
    white squares (the trees' leaves).

    Parameters
    ----------
    ring : Ring
        A tiny ring.
    cars : int
        Number of cars.
    part : "all", "recurrent" or int
        Draw every state, only the recurrent ones, or only the basin of that attractor index.
    ax : Axes, optional
        Draw into this Axes.
    labels : bool, optional
        Write each state's text notation beside it (default: at most 30 states, and only when no two
        labels overlap at the figure's size).
    max_states : int
        Refuse larger graphs, which are no longer readable.
    width : float, optional
        The print width in inches, fonts of at least 7 pt (default: sized by the graph).
    title : str or None
        The title: the ring and the graph's counts by default, none for ``None``.

    Returns
    -------
    Figure

    Raises
    ------
    ModelError
        If the graph has more than ``max_states`` states.

    Examples
    --------
    >>> fig = basins(Ring.uniform(5, 1, vmax=2, t_wait=1), 2)
    >>> fig.axes[0].get_title().startswith("State graph")
    True

    References
    ----------
    The recurrent states of the paper's Lemmas 2 and 3; Garden-of-Eden states are ``S \\ T(S)``.
    """
    from recurrence.exploration import analyze_state_space, state_graph
    from recurrence.indexing import state_space_exceeds

    if state_space_exceeds(ring, cars, max_states):
        raise ModelError(f"the state space has {format_log2(state_space_log2(ring, cars))} states, too "
                         f"many to draw (at most {max_states}); use a smaller ring or fewer cars")
    space = analyze_state_space(ring, cars, progress=False)
    graph = state_graph(ring, cars, part=part)
    by_attractor: dict[int, list[str]] = {}
    for v, data in graph.nodes(data=True):
        by_attractor.setdefault(int(data["attractor"]), []).append(v)
    successor = {u: v for u, v in graph.edges()}
    recurrent = {v for v, data in graph.nodes(data=True) if data["recurrent"]}
    order = sorted(by_attractor)
    layouts = [radial_layout(successor, recurrent, sorted(by_attractor[i])) for i in order]
    centre_of, extent_x, extent_y = shelf_pack([r for _, r in layouts])
    pos: dict[str, tuple[float, float]] = {}
    centres: dict[str, tuple[float, float]] = {}
    captions: list[tuple[float, float, str]] = []
    for index, (layout, _), (cx, cy) in zip(order, layouts, centre_of, strict=True):
        for v, (px, py) in layout.items():
            pos[v] = (px + cx, py + cy)
            centres[v] = (cx, cy)
        a = space.attractors[index]
        captions.append((cx, cy + min(py for _, py in layout.values()) - 0.45,
                         f"attractor {index}: " + rf"$\lambda = {a.period}$, "
                         rf"$\langle V\rangle = {speed_tex(a.mean_speed)}$"
                         f"\nbasin: {a.basin_size} states"))
    left, right, top, bottom = _bounds(pos, captions)
    extent_x, extent_y = right - left, top - bottom
    style = style_for(width)
    own = ax is None
    beside = _legend_beside(width, extent_x, extent_y)
    if ax is None:
        scale = min(0.6, 14.0 / max(extent_x, 1.0), 11.0 / max(extent_y, 1.0))
        if width is not None:  # the graph as wide as the figure leaves beside the legend, at most as tall
            scale = min((width - 0.6 - (_LEGEND_WIDTH if beside else 0.0)) / max(extent_x, 1.0),
                        1.1 * width / max(extent_y, 1.0))
        fig = Figure(figsize=(width or max(6.5, extent_x * scale + 0.6), extent_y * scale + 2.0),
                     layout="constrained")
        ax = fig.add_subplot()
    else:
        fig = figure_of(ax)
    _draw_edges(ax, [(pos[u], pos[v], bool(graph.nodes[u]["recurrent"])) for u, v in graph.edges() if u != v])
    _draw_nodes(ax, graph, pos)
    auto_labels = labels is None
    if labels is None:
        labels = graph.number_of_nodes() <= 30
    if labels:
        _draw_labels(ax, pos, centres, 6.5 if width is None else style.small)
    for cx, cy, text in captions:
        ax.text(cx, cy, text, ha="center", va="top", fontsize=style.small, gid="caption")
    if not own:  # on a figure of its own, _fit_height gives the graph its equal aspect
        ax.set_aspect("equal")
    ax.set_axis_off()
    ax.set_xlim(left, right)
    ax.set_ylim(bottom, top)
    what = {"all": "every state", "recurrent": "recurrent states"}.get(str(part),
                                                                        f"basin of attractor {part}")
    count = len(space.attractors)
    counts = (rf"$|S| = {space.size}$, Garden of Eden {space.garden_of_eden}, recurrent {space.recurrent}, "
              f"{count} attractor{'' if count == 1 else 's'}; arrows " + r"$s \to T(s)$")
    _legend(fig, ax, style, None if title == AUTO else f"{ring_params_tex(ring)}, $n = {cars}$\n{counts}",
            own=own, beside=beside)
    heading = title_of(title, f"State graph ({what}): {ring_tex(ring)}, $n = {cars}$\n{counts}")
    if heading:
        ax.set_title(fitted(fig, heading, style.font, style, share=0.85), fontsize=style.font)
    if own:
        _fit_height(fig, ax)
    if auto_labels and labels and _drop_overlapping_labels(fig, ax):
        left, right, top, bottom = _bounds(pos, captions, labels=False)
        ax.set_xlim(left, right)
        ax.set_ylim(bottom, top)
        if own:
            _fit_height(fig, ax)
    return fig


Point = tuple[float, float]


def _draw_edges(ax: Axes, edges: list[tuple[Point, Point, bool]]) -> None:
    """Arrows ``s → T(s)`` (``(s, T(s), on a cycle)``), or plain lines when there are too many to draw."""
    if len(edges) > 400:
        ax.add_collection(LineCollection([[a, b] for a, b, _ in edges], colors="0.6", linewidths=0.5, zorder=1))
        return
    for (x0, y0), (x1, y1), on_cycle in edges:
        # Cycle edges bend, so that the two arrows of a 2-cycle do not lie on one line.
        ax.annotate("", xy=(x1, y1), xytext=(x0, y0), zorder=1,
                    arrowprops={"arrowstyle": "-|>", "lw": 1.0 if on_cycle else 0.7,
                                "color": _RECURRENT_COLOUR if on_cycle else "0.55",
                                "shrinkA": 5, "shrinkB": 6, "mutation_scale": 8,
                                "connectionstyle": f"arc3,rad={0.3 if on_cycle else 0}"})


_LOOKS: dict[str, dict[str, Any]] = {
    "recurrent": {"marker": "o", "s": 80, "c": _RECURRENT_COLOUR, "edgecolors": "black",
                  "linewidths": 1.2, "label": "recurrent (on a cycle)"},
    "transient": {"marker": "o", "s": 30, "c": _TRANSIENT_COLOUR, "edgecolors": "0.3",
                  "linewidths": 0.5, "label": "transient, with a preimage"},
    "garden": {"marker": "s", "s": 26, "c": "white", "edgecolors": "black",
               "linewidths": 0.8, "label": "Garden of Eden (no preimage)"},
}
"""How each kind of node is drawn, and its legend entry."""


def _draw_nodes(ax: Axes, graph: Any, pos: dict[str, Point]) -> None:
    """The nodes by kind (recurrent, transient, Garden of Eden), fixed points ringed."""
    kinds: dict[str, list[str]] = {"recurrent": [], "transient": [], "garden": []}
    for v, data in graph.nodes(data=True):
        kind = "recurrent" if data["recurrent"] else "garden" if data["garden_of_eden"] else "transient"
        kinds[kind].append(v)
    for kind, members in kinds.items():
        if members:
            ax.scatter([pos[v][0] for v in members], [pos[v][1] for v in members],
                       zorder=3, gid=f"nodes:{kind}", **_LOOKS[kind])
    loops = [v for v in graph.nodes if graph.has_edge(v, v)]
    if loops:
        ax.scatter([pos[v][0] for v in loops], [pos[v][1] for v in loops], marker="o", s=260,
                   facecolors="none", edgecolors=_RECURRENT_COLOUR, linewidths=1.2, zorder=2,
                   gid="fixed-points", label="fixed point (period 1)")


def _draw_labels(ax: Axes, pos: dict[str, Point], centres: dict[str, Point], size: float) -> None:
    """Each state's text notation beside it, pointing away from its basin's centre."""
    for v, (px, py) in pos.items():
        dx, dy = px - centres[v][0], py - centres[v][1]
        norm = math.hypot(dx, dy)
        ux, uy = (dx / norm, dy / norm) if norm > 1e-9 else (0.0, -1.0)
        ha = "left" if ux > 0.35 else "right" if ux < -0.35 else "center"
        va = "bottom" if uy > 0.35 else "top" if uy < -0.35 else "center"
        ax.annotate(v, (px, py), xytext=(6 * ux, 6 * uy), textcoords="offset points", fontsize=size,
                    family="monospace", color="0.2", zorder=4, ha=ha, va=va, gid="state-label")


_LEGEND_WIDTH = 2.0
"""Inches a legend beside the graph takes (its labels at 7 pt and their markers)."""


def _legend_beside(width: float | None, extent_x: float, extent_y: float) -> bool:
    """Whether the legend goes to the right of the graph: on a wide figure of a graph about as tall as wide,
    whose sides would otherwise stay empty."""
    return width is not None and width >= 5.0 and extent_x < 1.6 * extent_y


def _legend(fig: Figure, ax: Axes, style: Style, heading: str | None, *, own: bool, beside: bool) -> None:
    """The legend of the kinds of node drawn, with ``heading`` over it: beside or below the graph."""
    handles, names = ax.get_legend_handles_labels()
    size = style.small
    available = (_LEGEND_WIDTH if beside else fig.get_size_inches()[0]) * 72 - 8
    ncol = 1 if beside else legend_columns([text_width(fig, n, size) for n in names], available,
                                           handle=2.8 * size, spacing=2 * size)
    if heading is not None and style.width is not None:
        heading = wrap(fig, heading, size, available)
    where: dict[str, Any] = ({"loc": "outside right upper" if beside else "outside lower center"} if own else
                             {"loc": "upper center", "bbox_to_anchor": (0.5, 0.0)})
    target: Figure | Axes = fig if own else ax
    target.legend(handles, names, ncol=ncol, fontsize=size, frameon=False, title=heading, title_fontsize=size,
                  alignment="left" if beside else "center", **where)


def _drop_overlapping_labels(fig: Figure, ax: Axes) -> bool:
    """Remove the state labels when any two of them overlap at the figure's size: they could not be read.
    Returns whether they were removed."""
    fig.draw_without_rendering()
    texts = [t for t in ax.texts if t.get_gid() == "state-label"]
    boxes = [t.get_window_extent() for t in texts]
    if any(a.overlaps(b) for i, a in enumerate(boxes) for b in boxes[i + 1:]):
        for t in texts:
            t.remove()
        return True
    return False


def _fit_height(fig: Figure, ax: Axes) -> None:
    """Make the figure as tall as the graph at equal aspect needs to fill the width the layout gives its
    Axes: no empty band above and below it, nor beside it, nor under its captions.

    The Axes keep the automatic aspect, so that the layout's margins do not depend on the height; the
    figure starts too tall rather than too short (squeezed, the layout gives up its margins)."""
    w, h = fig.get_size_inches()
    fig.set_size_inches(w, 2 * h + 2)
    for _ in range(5):
        fig.draw_without_rendering()
        captions = [t.get_window_extent().y0 for t in ax.texts if t.get_gid() == "caption"]
        if captions:
            low = ax.transData.inverted().transform((0.0, min(captions)))[1]
            ax.set_ylim(low - 0.2, ax.get_ylim()[1])
        box = ax.get_position(original=True)
        w, h = fig.get_size_inches()
        (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
        spare = box.height * h - box.width * w * (y1 - y0) / (x1 - x0)
        if abs(spare) < 0.02:
            break
        fig.set_size_inches(w, max(h - spare, 1.0))


def _bounds(pos: dict[str, tuple[float, float]], captions: list[tuple[float, float, str]], *,
            labels: bool = True) -> tuple[float, float, float, float]:
    """``(left, right, top, bottom)`` of what is drawn: the nodes with room for their labels (if any)
    beside them and above, and the two-line captions below (not the packed discs, which trees rarely fill)."""
    xs = [x for x, _ in pos.values()]
    ys = [y for _, y in pos.values()] + [y for _, y, _ in captions]
    side, above = (2.0, 0.8) if labels else (0.9, 0.5)
    return min(xs) - side, max(xs) + side, max(ys) + above, min(ys) - 1.2
