"""The fundamental diagram: Theorem 1's ``⟨V⟩(ρ)`` and ``J(ρ)`` with exact finite-ring points over it.

Every number drawn is computed exactly first (``Fraction``) and converted to
``float`` only when it is handed to matplotlib.  A point is coloured by its
ring (:func:`recurrence.plots.style.ring_colour`, one colour per ``N`` in every
figure) and shaped by its kind; a point whose exact ``⟨V⟩`` differs from
Theorem 1 is circled in red.

References
----------
Theorem 1 and Fig. 1 of Chau, Xu and Liu; docs/model.md.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Literal

from matplotlib.axes import Axes
from matplotlib.figure import Figure

from recurrence.errors import ModelError
from recurrence.model import Ring, check_rule
from recurrence.plots._common import (
    AUTO,
    CIRCLE_AREA,
    DIAMOND_AREA,
    KIND_MARKER,
    diagram_params_tex,
    figure_of,
    fitted,
    frac_tex,
    legend,
    params_tex,
    rule_words,
    set_fonts,
    text_width,
    title_of,
    wrap,
)
from recurrence.plots.layout import (
    CURVE_COLOUR,
    LegendEntry,
    agreement_note,
    label_rows,
    legend_columns,
    legend_entries,
    ring_label,
    ring_order,
)
from recurrence.plots.style import DISAGREE_COLOUR, Style, ring_colour, style_for
from recurrence.points import RingPoint, disagreeing
from recurrence.rules import DEFAULT_RULE
from recurrence.theorem import critical_densities, mean_speed, regimes, theorem_case

__all__ = ["fundamental_diagram"]

Quantity = Literal["speed", "flux", "both"]


def fundamental_diagram(
    vmax: int,
    t_wait: int,
    booth_density: Fraction,
    points: Sequence[RingPoint] = (),
    *,
    quantity: Quantity = "both",
    rule: str = DEFAULT_RULE,
    ax: Axes | None = None,
    resolution: int = 1000,
    width: float | None = None,
    title: str | None = AUTO,
) -> Figure:
    """Theorem 1's ``⟨V⟩(ρ)`` and ``J(ρ)`` with exact finite-ring points over it.

    The curve is the exact formula (Theorem 1, Eqs. (2a)–(2c)) evaluated at the
    densities ``k/resolution`` and at every transition; the paper's critical
    densities (and ``ρ = 1/2`` in case (a)) are dotted verticals labelled with
    their names and exact values; the open circle at ``ρ = 1`` is the limit
    from below, the filled one the jam value ``0``.  Points are coloured by ring
    (one colour per ``N``), shaped by kind (dot: an attractor of an exhaustive
    analysis; triangle: the attractor of a random state; hollow diamond: the
    ensemble mean, with a dot inside where an attractor equals it), and circled
    in red when they differ from the curve exactly.  The legend shows each of
    these as drawn; without the figure's own title, its heading names every
    parameter (``V_max``, ``t_wait``, ``d_booth``, the rule).  For a rule without
    a Theorem 1 formula (any but the paper's) only the points are drawn.

    Parameters
    ----------
    vmax, t_wait : int
        ``V_max`` and ``t_wait``.
    booth_density : Fraction
        ``d_booth = 1/L``.
    points : sequence of RingPoint
        Exact ring points (:mod:`recurrence.points`); their rings must have these
        ``V_max``, ``t_wait`` and ``d_booth``.
    quantity : {"both", "speed", "flux"}
        ``⟨V⟩``, ``J = ρ⟨V⟩``, or both side by side.
    rule : str
        The rule of the points' rings (:data:`recurrence.rules.RULES`); only the
        paper's, the default, has Theorem 1's curve.
    ax : Axes, optional
        Draw into this Axes (``quantity`` must then be ``"speed"`` or ``"flux"``).
    resolution : int
        The density grid of the curve.
    width : float, optional
        The print width in inches (:func:`recurrence.plots.style.figure_width`), with
        fonts of at least 7 pt at that size; default an on-screen size.
    title : str or None
        The figure's title: its own by default, none for ``None``.

    Returns
    -------
    Figure

    Raises
    ------
    ModelError
        For parameters outside Theorem 1, or a point from a ring with other parameters.

    Examples
    --------
    >>> from fractions import Fraction as F
    >>> fig = fundamental_diagram(3, 0, F(1, 10), resolution=50)
    >>> len(fig.axes)
    2
    >>> sorted(ln.get_gid() for ln in fig.axes[0].lines if ln.get_gid().startswith("critical"))
    ['critical:1/2', 'critical:rho_a']
    >>> fig = fundamental_diagram(3, 0, F(1, 10), rule="fi", quantity="speed")
    >>> [ln.get_gid() for ln in fig.axes[0].lines]  # no formula: no curve
    []

    References
    ----------
    Theorem 1 and Fig. 1 of the paper (module references).
    """
    d = Fraction(booth_density)
    case = theorem_case(vmax, t_wait, d)  # validates
    formula = check_rule(rule) == DEFAULT_RULE
    if quantity not in ("speed", "flux", "both"):
        raise ModelError(f"unknown quantity {quantity!r} (use speed, flux or both)")
    quantities = ["speed", "flux"] if quantity == "both" else [quantity]
    style = style_for(width)
    if ax is not None:
        if quantity == "both":
            raise ModelError("give quantity='speed' or 'flux' when drawing into one Axes")
        fig, axes = figure_of(ax), [ax]
    else:
        fig = _new_figure(len(quantities), width)
        axes = list(fig.subplots(1, len(quantities), squeeze=False)[0])
    drawn = [panel(a, vmax, t_wait, d, points, q, resolution, style, rule=rule)
             for a, q in zip(axes, quantities, strict=True)]
    entries = legend_entries(points, curve=formula)
    note = (agreement_note({"": points}) if formula else
            f"{rule_words(rule)} has no Theorem 1 formula: exact points only")
    if title != AUTO:  # the figure's own title names the parameters; without it, the legend does
        note = diagram_params_tex(vmax, t_wait, d, rule) + ("" if note is None else "\n" + note)
    if ax is None:  # one legend for the figure, below the panels, so it hides nothing
        box = fit_legend(fig, entries, style, title=note)
    else:
        box = legend(ax, entries, style, title=note, loc="best", framealpha=0.9)
    if disagreeing(points):
        box.get_title().set_color(DISAGREE_COLOUR)
    own = (f"Theorem 1, case ({case}): " + params_tex(vmax, t_wait, d) if formula else
           f"Exact ring points, {rule_words(rule)}: " + params_tex(vmax, t_wait, d))
    text = title_of(title, own)
    if ax is None and text:
        fig.suptitle(fitted(fig, text, style.title, style), fontsize=style.title)
    finish(fig, drawn, layout=ax is None)
    return fig


def _new_figure(panels: int, width: float | None) -> Figure:
    if width is None:
        return Figure(figsize=(5.6 * panels, 5.2), layout="constrained")
    panel_width = width / panels
    return Figure(figsize=(width, panel_width * 0.8 + 1.1), layout="constrained")


def fit_legend(fig: Figure, entries: list[LegendEntry], style: Style, *, title: str | None) -> Any:
    """The figure's legend below its panels, in as many columns as fit the figure's width."""
    widths = _entry_widths(fig, entries, style)
    available = fig.get_size_inches()[0] * 72 - 8
    ncol = legend_columns(widths, available, handle=(1.6 + 0.8) * style.small, spacing=1.2 * style.small)
    if title is not None:
        title = wrap(fig, title, style.small, available)
    return legend(fig, entries, style, title=title, loc="outside lower center", ncol=ncol, frameon=False,
                  columnspacing=1.2, handlelength=1.6)


def _entry_widths(fig: Figure, entries: list[LegendEntry], style: Style) -> list[float]:
    """The width in points of each entry's label at the legend's font size."""
    return [text_width(fig, e.label, style.small) for e in entries]


# --- one panel ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class Panel:
    """A drawn panel whose transition labels and height wait for the figure's final layout (:func:`finish`)."""

    ax: Axes
    names: tuple[tuple[str, Fraction], ...]
    top: float
    style: Style
    labels: bool
    below: tuple[float, float, float] | None = None
    """``(value, fraction, points)``: keep ``value`` lower than ``points`` below the Axes fraction ``fraction``
    (room for an inset and its tick labels above the data to its right)."""


def panel(ax: Axes, vmax: int, t_wait: int, d: Fraction, points: Sequence[RingPoint], quantity: str,
          resolution: int, style: Style, *, labels: bool = True, rule: str = DEFAULT_RULE) -> Panel:
    """The curve, the transitions and the points of one quantity in ``ax``; :func:`finish` labels them.

    For a rule without a formula (any but the paper's), the points alone."""
    formula = rule == DEFAULT_RULE
    top = draw_curve(ax, vmax, t_wait, d, quantity, resolution, style) if formula else 0.0
    values = [float(value(p.density, p.mean_speed, quantity)) for p in points]
    names = tuple(transition_names(vmax, t_wait, d)) if formula else ()
    for name, rho in names:
        ax.axvline(float(rho), color="0.45", ls=":", lw=1.0, zorder=1, gid=f"critical:{name}")
    draw_points(ax, points, quantity, (vmax, t_wait, d, rule), style)
    ax.set_xlim(0, 1.02)
    top = max([top, *values]) or 1.0
    ax.set_ylim(0, top * 1.3)  # provisional: finish() makes room for the labels
    ax.set_xlabel(r"density $\rho = n/N$")
    ax.set_ylabel(_ylabel(quantity, style))
    set_fonts(ax, style)
    return Panel(ax, names, top, style, labels)


def finish(fig: Figure, panels: Sequence[Panel], *, layout: bool = True) -> None:
    """Lay the figure out, then label each panel's transitions in rows that do not overlap and give it the
    headroom they need, measured in points on the final Axes.

    With ``layout=False`` (an Axes of the caller's figure) the Axes' current size is used.
    """
    engine = fig.get_layout_engine()
    if layout and engine is not None:
        engine.execute(fig)
    for p in panels:
        pos = p.ax.get_position()
        width_pt = pos.width * fig.get_size_inches()[0] * 72
        height_pt = pos.height * fig.get_size_inches()[1] * 72
        step, pad = 1.5 * p.style.small, 2.0
        names = p.names if p.labels else ()
        texts = [critical_text(name, rho) for name, rho in names]
        starts = [float(rho) / 1.02 * width_pt + pad for _, rho in names]
        rows = label_rows(starts, [text_width(fig, t, p.style.small) + 2 * pad for t in texts], gap=pad)
        used = step * (max(rows) + 1) + 2 * pad if rows else 0.0
        top = p.top * 1.04 / max(0.3, 1 - used / max(height_pt, 1.0))
        if p.below is not None:
            v, fraction, room = p.below
            top = max(top, v / max(0.1, fraction - room / max(height_pt, 1.0)))
        p.ax.set_ylim(0, top)
        for (name, rho), text, row in zip(names, texts, rows, strict=True):
            p.ax.annotate(text, (float(rho), 1.0), xycoords=("data", "axes fraction"),
                          xytext=(pad, -pad - step * row), textcoords="offset points", fontsize=p.style.small,
                          va="top", ha="left", color="0.2", gid=f"critical-label:{name}", zorder=4,
                          bbox={"boxstyle": "square,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.85})


def curve_densities(vmax: int, t_wait: int, d: Fraction, resolution: int) -> list[Fraction]:
    """Exact densities at which to evaluate the curve: a grid plus every transition."""
    grid = {Fraction(k, resolution) for k in range(1, resolution)}
    for r in regimes(vmax, t_wait, d):
        if 0 < r.upper < 1:
            grid.add(r.upper)
    return sorted(grid)


def value(rho: Fraction, speed: Fraction, quantity: str) -> Fraction:
    return speed if quantity == "speed" else rho * speed


def transition_names(vmax: int, t_wait: int, d: Fraction) -> list[tuple[str, Fraction]]:
    """Named transitions below ``ρ = 1``: the paper's critical densities (and ``1/2`` in case (a))."""
    names = list(critical_densities(vmax, t_wait, d).items())
    if theorem_case(vmax, t_wait, d) == "a":
        names.append(("1/2", Fraction(1, 2)))
    return sorted(names, key=lambda item: item[1])


def tex_name(name: str) -> str:
    if name == "1/2":
        return r"$\rho = 1/2$"
    return rf"$\rho_{{{name.removeprefix('rho_')}}}$"


def critical_text(name: str, rho: Fraction) -> str:
    return f"{tex_name(name)} = {frac_tex(rho)}" if name != "1/2" else tex_name(name)


def _ylabel(quantity: str, style: Style) -> str:
    short = style.width is not None and style.width < 8
    if quantity == "speed":
        return r"mean speed $\langle V\rangle$" + ("" if short else " (sites per timestep)")
    return r"flux $J = \rho\langle V\rangle$" + ("" if short else " (cars per timestep)")


def draw_curve(ax: Axes, vmax: int, t_wait: int, d: Fraction, quantity: str, resolution: int,
               style: Style) -> float:
    """Draw Theorem 1 on ``ax``; returns the largest value drawn."""
    rhos = curve_densities(vmax, t_wait, d, resolution)
    values = [value(r, mean_speed(r, vmax, t_wait, d), quantity) for r in rhos]
    ax.plot([float(r) for r in rhos], [float(v) for v in values], color=CURVE_COLOUR, lw=style.line,
            label="Theorem 1", gid="theorem-curve", zorder=2)
    below_jam = regimes(vmax, t_wait, d)[-2]  # the piece just below ρ = 1
    limit = Fraction(1) if below_jam.formula == "1" else Fraction(1, t_wait + 1)
    ms = style.marker ** 0.5
    ax.plot([1.0], [float(limit)], marker="o", mfc="white", mec=CURVE_COLOUR, ls="none", ms=ms, zorder=3,
            gid="theorem-limit")
    ax.plot([1.0], [0.0], marker="o", color=CURVE_COLOUR, ls="none", ms=ms, zorder=3, gid="theorem-jam")
    return float(max(values))


def point_gid(kind: str, ring: Ring) -> str:
    if ring_label(ring) == f"N = {ring.sites}":
        return f"points:{kind}:{ring.sites}"
    return f"points:{kind}:{ring.sites}:" + ",".join(map(str, ring.booths))


def draw_points(ax: Axes, points: Sequence[RingPoint], quantity: str, params: tuple[int, int, Fraction, str],
                style: Style) -> None:
    """The ring points, coloured by ring and shaped by kind, and the red circles of disagreeing ones.

    ``params`` is ``(V_max, t_wait, d_booth, rule)`` of the diagram, which every point's ring must have."""
    vmax, t_wait, d, rule = params
    for p in points:
        r = p.ring
        if (r.vmax, r.t_wait, r.booth_density, r.rule) != (vmax, t_wait, d, rule):
            raise ModelError(
                f"a point from a ring with V_max = {r.vmax}, t_wait = {r.t_wait}, "
                f"d_booth = {r.booth_density}, rule {r.rule} cannot be drawn in the diagram of "
                f"V_max = {vmax}, t_wait = {t_wait}, d_booth = {d}, rule {rule}")
    groups: dict[tuple[str, Ring], list[RingPoint]] = {}
    for p in points:
        groups.setdefault((p.kind, p.ring), []).append(p)
    rings = ring_order(p.ring for p in points)
    order = {"attractor": 0, "orbit": 1, "ensemble": 2}
    # Larger rings first, so the smaller rings' points (a subset of densities) stay visible on top.
    for (kind, ring), group in sorted(groups.items(), key=lambda g: (-rings.index(g[0][1]), order[g[0][0]])):
        xs = [float(p.density) for p in group]
        ys = [float(value(p.density, p.mean_speed, quantity)) for p in group]
        hollow = kind == "ensemble"
        rank, colour = rings.index(ring), ring_colour(ring)
        ax.scatter(xs, ys, marker=KIND_MARKER[kind], s=style.marker * (DIAMOND_AREA if hollow else 1.0),
                   facecolors="none" if hollow else colour, edgecolors=colour,
                   linewidths=1.0, zorder=(5 if hollow else 4) + 0.1 * (len(rings) - rank),
                   gid=point_gid(kind, ring))
    bad = disagreeing(points)
    if bad:
        ax.scatter([float(p.density) for p in bad],
                   [float(value(p.density, p.mean_speed, quantity)) for p in bad],
                   marker="o", s=style.marker * CIRCLE_AREA, facecolors="none", edgecolors=DISAGREE_COLOUR,
                   linewidths=1.4, zorder=6, gid="disagreeing")
