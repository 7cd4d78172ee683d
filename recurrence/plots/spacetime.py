"""Space-time diagrams: cars as squares coloured by speed, time downwards, booth columns shaded.

References
----------
The worked examples of docs/model.md; the queues behind booths of the paper's Lemma 2 and Prop. 4.
"""

from __future__ import annotations

import numpy as np
from matplotlib.axes import Axes
from matplotlib.colors import BoundaryNorm, ListedColormap
from matplotlib.figure import Figure

from recurrence.errors import ModelError
from recurrence.orbits import Orbit
from recurrence.plots._common import (
    AUTO,
    figure_of,
    fitted,
    integer_locator,
    ring_tex,
    set_fonts,
    speed_tex,
    title_of,
)
from recurrence.plots.style import BOOTH_SHADE, MIN_FONT_PT, speed_colour, style_for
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
    speed it moves in the step from that row to the next, on a sequential scale
    that gives every speed the same colour whatever ``V_max``
    (:func:`recurrence.plots.style.speed_colour`).  Booth columns are
    shaded grey and marked "booth" on top, a car that must still wait ``c > 0``
    carries the number ``c`` (when the squares are large enough to read), and a
    dashed line marks the first cycle state ``t = μ``.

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
    own = ax is None
    style = style_for(width)
    if ax is None:
        cell = min(0.3, 11.0 / ring.sites, 13.0 / rows)  # inches per site and per timestep
        if width is not None:
            cell = min(cell, (width - 1.4) / ring.sites)
        margins = 2.0 if width is None else 1.3 + (0.45 if title is not None else 0.0)  # axes, bar, title
        fig = Figure(figsize=(width or max(5.5, cell * ring.sites + 2.6), cell * rows + margins),
                     layout="constrained")
        ax = fig.add_subplot()
    else:
        fig = figure_of(ax)
    cmap = ListedColormap([speed_colour(v) for v in range(ring.vmax + 1)])
    norm = BoundaryNorm(np.arange(-0.5, ring.vmax + 1.5), cmap.N)
    for b in ring.booths:
        ax.axvspan(b - 0.5, b + 0.5, color=BOOTH_SHADE, zorder=0, gid=f"booth:{b}")
    xs = [x for t, st in enumerate(states) for x in st.cars]
    ts = [t for t, st in enumerate(states) for _ in st.cars]
    vs = [speeds[t][x] for t, st in enumerate(states) for x in st.cars]
    if own:
        cell_pt = cell * 72
    else:
        pos = ax.get_position()
        cell_pt = min(pos.width * fig.get_size_inches()[0] * 72 / ring.sites,
                      pos.height * fig.get_size_inches()[1] * 72 / rows)
    marks = ax.scatter(xs, ts, c=vs, cmap=cmap, norm=norm, marker="s",
                       s=max(4.0, (0.72 * cell_pt) ** 2), edgecolors="0.2", linewidths=0.4,
                       zorder=3, gid="cars")
    wait_pt = min(style.small, 0.6 * cell_pt)
    if show_waits is None:  # printed, only when the digits are at least 7 pt
        show_waits = ring.sites <= 40 and rows <= 60 and (width is None or wait_pt >= MIN_FONT_PT)
    if show_waits:
        for t, st in enumerate(states):
            for x in st.cars:
                if st.cells[x] > 0:
                    ax.text(x, t, str(st.cells[x]), ha="center", va="center", fontsize=max(5.0, wait_pt),
                            color="white", zorder=4, gid="wait")
    ax.axhline(orbit.transient - 0.5, color="#d62728", ls="--", lw=1.2, zorder=2, gid="cycle-start")
    ax.text(1.01, orbit.transient - 0.5, f"cycle\nstarts\n$t = \\mu = {orbit.transient}$",
            transform=ax.get_yaxis_transform(), va="center", ha="left", fontsize=style.small,
            color="#d62728", clip_on=False)
    ax.set_xlim(-0.5, ring.sites - 0.5)
    ax.set_ylim(rows - 0.5, -0.5)
    if own:
        ax.set_aspect("equal")
    ax.set_xlabel("site $x$ (cars move to the right)")
    ax.set_ylabel("time $t$ (timesteps)")
    ax.xaxis.set_major_locator(integer_locator())
    ax.yaxis.set_major_locator(integer_locator())
    set_fonts(ax, style)
    top = ax.secondary_xaxis("top")
    top.set_xticks(list(ring.booths), labels=["booth"] * len(ring.booths), fontsize=style.small)
    speed = orbit.mean_speed
    text = title_of(title,
                    rf"{ring_tex(ring)}, $n = {orbit.cars}$: "
                    rf"$\mu = {orbit.transient}$, $\lambda = {orbit.period}$, "
                    rf"$\langle V\rangle = {speed_tex(speed)}$")
    if text:
        ax.set_title(fitted(fig, text, style.font, style, share=0.8), fontsize=style.font)
    bar = fig.colorbar(marks, ax=ax, ticks=range(ring.vmax + 1), orientation="horizontal",
                       location="bottom", shrink=0.5 if width is None else 0.8, aspect=40, pad=0.01)
    bar.set_label("car colour: speed $v$ in the step to the next row (sites per timestep)",
                  fontsize=style.small)
    bar.ax.tick_params(labelsize=style.small)
    return fig
