"""Space-time diagrams: cars as squares coloured by speed, time downwards, booth columns shaded.

References
----------
The worked examples of docs/model.md; the queues behind booths of the paper's Lemma 2 and Prop. 4.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.colors import BoundaryNorm, ListedColormap
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from recurrence.errors import ModelError
from recurrence.model import Ring
from recurrence.orbits import Orbit
from recurrence.plots._common import (
    AUTO,
    DigitHandle,
    DigitHandler,
    figure_of,
    fitted,
    integer_locator,
    ring_params_tex,
    ring_tex,
    set_fonts,
    speed_tex,
    text_width,
    title_of,
)
from recurrence.plots.layout import legend_columns
from recurrence.plots.style import BOOTH_SHADE, MIN_FONT_PT, Style, speed_colour, style_for
from recurrence.rules import step

__all__ = ["spacetime"]


def spacetime(
    orbit: Orbit,
    *,
    periods: int = 1,
    ax: Axes | None = None,
    show_waits: bool | None = None,
    max_cells: int = 1_000_000,
    width: float | None = None,
    title: str | None = AUTO,
) -> Figure:
    """A space-time diagram of an orbit: cars as squares coloured by speed, time downwards.

    Row ``t`` shows the state ``T^t(initial)``; each car is coloured by the
    speed it moves in the step from that row to the next
    (:func:`recurrence.plots.style.speed_colour`: categorical colours up to
    ``V_max = 4``), and the colour bar shows the speeds drawn.  Booth columns
    are shaded grey and marked "booth" on top, a car that must still wait
    ``c > 0`` carries the number ``c`` (when the squares are large enough to
    read), and a dashed line marks the first cycle state ``t = μ``; the legend
    explains the shade and the digits, and without the figure's own title its
    heading names the ring, the rule and the orbit.  Printed at ``width``, the
    cells fill the width.

    Parameters
    ----------
    orbit : Orbit
        From :func:`recurrence.orbits.analyze_orbit`.
    periods : int
        How many periods of the cycle to show after the transient (``>= 1``).
    ax : Axes, optional
        Draw into this Axes.
    show_waits : bool, optional
        Write the waits into the squares (default: when at most 40 sites and, printed, at least 7 pt).
    max_cells : int
        Refuse diagrams of more than this many sites × timesteps (they would
        draw for minutes and show nothing readable).
    width : float, optional
        The print width in inches, fonts of at least 7 pt (default: sized by the ring).
    title : str or None
        The title: the ring and the orbit's ``μ``, ``λ``, ``⟨V⟩`` by default, none for ``None``.

    Returns
    -------
    Figure

    Raises
    ------
    ModelError
        If ``periods < 1`` or the diagram has more than ``max_cells`` cells.

    Examples
    --------
    >>> from recurrence.model import parse_state
    >>> from recurrence.orbits import analyze_orbit
    >>> from recurrence.model import Ring
    >>> ring = Ring.uniform(12, 2, vmax=3, t_wait=2)
    >>> orbit = analyze_orbit(ring, parse_state(ring, "[0]01110[1:1]00101"))
    >>> fig = spacetime(orbit, periods=2)
    >>> fig.axes[0].get_ylabel()
    'time $t$ (timesteps)'

    References
    ----------
    The worked examples of the model; the queues behind booths of the paper's Lemma 2 and Prop. 4.
    """
    if periods < 1:
        raise ModelError(f"periods must be at least 1, got {periods}")
    ring = orbit.ring
    rows = orbit.transient + orbit.period * periods
    if rows * ring.sites > max_cells:
        raise ModelError(f"the diagram would have {rows} timesteps × {ring.sites} sites, more than "
                         f"{max_cells:,} cells (transient {orbit.transient}, period {orbit.period}); "
                         f"use fewer periods or a smaller ring")
    states, speeds = [], []
    s = orbit.initial
    for _ in range(rows):
        r = step(ring, s)
        states.append(s)
        speeds.append(dict(zip(s.cars, r.speeds, strict=True)))
        s = r.state
    style = style_for(width)
    own = ax is None
    if ax is None:
        fig, ax, cell_pt = _new_figure(ring.sites, rows, width)
    else:
        fig = figure_of(ax)
        pos = ax.get_position()
        cell_pt = min(pos.width * fig.get_size_inches()[0] * 72 / ring.sites,
                      pos.height * fig.get_size_inches()[1] * 72 / rows)
    for b in ring.booths:
        ax.axvspan(b - 0.5, b + 0.5, color=BOOTH_SHADE, zorder=0, gid=f"booth:{b}")
    xs = [x for t, st in enumerate(states) for x in st.cars]
    ts = [t for t, st in enumerate(states) for _ in st.cars]
    vs = [speeds[t][x] for t, st in enumerate(states) for x in st.cars]
    used = sorted(set(vs))  # the colour bar shows these speeds only
    cmap = ListedColormap([speed_colour(v, ring.vmax) for v in used])
    norm = BoundaryNorm(np.arange(-0.5, len(used) + 0.5), cmap.N)
    marks = ax.scatter(xs, ts, c=[used.index(v) for v in vs], cmap=cmap, norm=norm, marker="s",
                       s=max(4.0, (0.72 * cell_pt) ** 2), edgecolors="0.2", linewidths=0.4,
                       zorder=3, gid="cars")
    wait_pt = min(style.small, 0.6 * cell_pt)
    if show_waits is None:  # printed, only when the digits are at least 7 pt
        show_waits = ring.sites <= 40 and rows <= 60 and (width is None or wait_pt >= MIN_FONT_PT)
    waits = [(x, t, st.cells[x]) for t, st in enumerate(states) for x in st.cars if st.cells[x] > 0]
    if show_waits:
        for x, t, c in waits:
            ax.text(x, t, str(c), ha="center", va="center", fontsize=max(5.0, wait_pt), color="white",
                    zorder=4, gid="wait")
    ax.axhline(orbit.transient - 0.5, color="#d62728", ls="--", lw=1.2, zorder=2, gid="cycle-start")
    ax.text(1.01, orbit.transient - 0.5, f"cycle\nstarts\n$t = \\mu = {orbit.transient}$",
            transform=ax.get_yaxis_transform(), va="center", ha="left", fontsize=style.small,
            color="#d62728", clip_on=False)
    _axes(ax, ring, rows, style, equal=own and width is None)  # printed, _fill_width makes the cells square
    speed = orbit.mean_speed
    orbit_tex = (rf"$n = {orbit.cars}$: $\mu = {orbit.transient}$, $\lambda = {orbit.period}$, "
                 rf"$\langle V\rangle = {speed_tex(speed)}$")
    text = title_of(title, rf"{ring_tex(ring)}, {orbit_tex}")
    if text:
        ax.set_title(fitted(fig, text, style.font, style, share=0.8), fontsize=style.font)
    _colour_bar(fig, ax, marks, used, style, cell_pt * ring.sites / 72 if own else None)
    heading = None if title == AUTO else f"{ring_params_tex(ring)}, {orbit_tex}"
    _legend(fig, ax, ring, bool(show_waits and waits), heading, style, own=own)
    if own and width is not None:
        _fill_width(fig, ax, marks, ring.sites, rows)
    return fig


def _fill_width(fig: Figure, ax: Axes, marks: Any, sites: int, rows: int) -> None:
    """Make the figure as tall as square cells need to fill the width the layout gives the Axes (the room
    beside and below them measured, not guessed), and size the cars to the cells.

    The Axes keep the automatic aspect, so that the layout's margins do not depend on the height; the
    figure starts too tall rather than too short (squeezed, the layout gives up its margins)."""
    w, h = fig.get_size_inches()
    fig.set_size_inches(w, 2 * h + 2)
    for _ in range(4):
        fig.draw_without_rendering()
        box = ax.get_position(original=True)
        w, h = fig.get_size_inches()
        cell = box.width * w / sites
        spare = box.height * h - cell * rows
        if abs(spare) < 0.01:
            break
        fig.set_size_inches(w, max(h - spare, 1.0))
    marks.set_sizes([max(4.0, (0.72 * cell * 72) ** 2)])


def _new_figure(sites: int, rows: int, width: float | None) -> tuple[Figure, Axes, float]:
    """A figure whose square cells fill the width asked (room left for the axis labels and the cycle's
    label on the right), no taller than about a page; returns it, its Axes and the cell size in points."""
    if width is None:
        cell = min(0.3, 11.0 / sites, 13.0 / rows)  # inches per site and per timestep
        size = (max(5.5, cell * sites + 2.6), cell * rows + 2.4)
    else:
        cell = min((width - _SIDES) / sites, max(2.5, 1.25 * width) / rows)
        size = (width, cell * rows + _BELOW)
    fig = Figure(figsize=size, layout="constrained")
    return fig, fig.add_subplot(), cell * 72


_SIDES = 1.3
"""Inches of a printed space-time diagram beside its cells: the time axis on the left, the cycle's label on
the right."""

_BELOW = 1.55
"""Inches of a printed space-time diagram above and below its cells: the booth labels, the site axis, the
colour bar and the legend."""


def _axes(ax: Axes, ring: Ring, rows: int, style: Style, *, equal: bool) -> None:
    ax.set_xlim(-0.5, ring.sites - 0.5)
    ax.set_ylim(rows - 0.5, -0.5)
    if equal:
        ax.set_aspect("equal")
    ax.set_xlabel("site $x$ (cars move to the right)")
    ax.set_ylabel("time $t$ (timesteps)")
    ax.xaxis.set_major_locator(integer_locator())
    ax.yaxis.set_major_locator(integer_locator())
    set_fonts(ax, style)
    top = ax.secondary_xaxis("top")
    top.set_xticks(list(ring.booths), labels=["booth"] * len(ring.booths), fontsize=style.small)


def _colour_bar(fig: Figure, ax: Axes, marks: Any, used: list[int], style: Style, cells: float | None) -> None:
    """A colour bar of the speeds drawn, one swatch each, about 0.4 in a swatch on a figure of its own
    (``cells``: the width in inches of the cells)."""
    shrink = 0.5 if cells is None else min(1.0, 0.4 * max(len(used), 3) / max(cells, 0.1))
    bar = fig.colorbar(marks, ax=ax, ticks=range(len(used)), orientation="horizontal", location="bottom",
                       shrink=shrink, aspect=max(4.0, 8.0 * len(used)), pad=0.01)
    bar.ax.set_xticklabels([str(v) for v in used])
    bar.set_label(fitted(fig, "car colour: speed $v$ in the step to the next row (sites per timestep)",
                         style.small, style), fontsize=style.small)
    bar.ax.tick_params(labelsize=style.small)
    bar.ax.set_gid("speed-bar")


def _legend(fig: Figure, ax: Axes, ring: Ring, digits: bool, heading: str | None, style: Style, *,
            own: bool) -> None:
    """The booth columns and, when drawn, the digits of waiting cars explained; ``heading`` over them."""
    handles: list[Any] = [Patch(facecolor=BOOTH_SHADE, edgecolor="none")]
    labels = ["booth column"]
    if digits:
        handles.append(DigitHandle(speed_colour(0, ring.vmax), "2"))
        labels.append("digit: timesteps the car still waits at its booth")
    if heading is not None:
        heading = fitted(fig, heading, style.small, style)
    ncol = legend_columns([text_width(fig, t, style.small) for t in labels], fig.get_size_inches()[0] * 72 - 8,
                          handle=2.8 * style.small, spacing=2 * style.small)
    options: dict[str, Any] = {"handler_map": {DigitHandle: DigitHandler()}, "fontsize": style.small,
                               "title": heading, "title_fontsize": style.small, "frameon": False,
                               "ncol": ncol}
    if own:
        fig.legend(handles, labels, loc="outside lower center", **options)
    else:
        ax.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.0, 0.0), **options)
