"""The paper's Fig. 1 reproduced: ``⟨V⟩`` against ``ρ`` in the three cases of Theorem 1, with exact ring points.

References
----------
Fig. 1 and Theorem 1 of Chau, Xu and Liu; docs/model.md.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace
from fractions import Fraction

from matplotlib.axes import Axes
from matplotlib.figure import Figure

from recurrence._progress import Progress
from recurrence.plots._common import AUTO, fitted, frac_tex, params_tex, rule_words, title_of
from recurrence.plots.diagram import (
    Panel,
    draw_curve,
    draw_points,
    finish,
    fit_legend,
    panel,
    tex_name,
    transition_names,
)
from recurrence.plots.layout import agreement_note, legend_entries
from recurrence.plots.style import DISAGREE_COLOUR, Style, style_for
from recurrence.points import RingPoint, diagram_tasks, disagreeing, run_tasks
from recurrence.rules import DEFAULT_RULE
from recurrence.theorem import mean_speed

__all__ = ["FIG1_PARAMETERS", "figure1"]

FIG1_PARAMETERS: tuple[tuple[int, Fraction, int], ...] = (
    (0, Fraction(1, 10), 3),
    (2, Fraction(1, 10), 3),
    (2, Fraction(1, 10), 4),
)
"""``(t_wait, d_booth, V_max)`` of the three panels of the paper's Fig. 1, cases (a), (b), (c)."""

_STACKED_BELOW = 5.0
"""Figures narrower than this many inches stack the three panels (one journal column)."""


def figure1(
    *,
    sites: Sequence[int] = (10, 20),
    sample_sites: Sequence[int] = (50,),
    samples: int = 3,
    seed: int = 0,
    max_states: int = 1_000_000,
    resolution: int = 1000,
    zoom: bool = True,
    width: float | None = None,
    title: str | None = AUTO,
    progress: bool | None = False,
) -> Figure:
    """The paper's Fig. 1 reproduced: ``⟨V⟩`` against ``ρ`` in its three cases, with exact ring points.

    Panels (a), (b), (c) use ``(t_wait, d_booth, V_max) = (0, 1/10, 3)``,
    ``(2, 1/10, 3)`` and ``(2, 1/10, 4)`` (:data:`FIG1_PARAMETERS`).  Over each
    curve: for every ring size in ``sites`` (uniform rings, ``N/10`` booths) and
    every car count, every attractor's exact ``⟨V⟩`` and the ensemble mean
    (:func:`recurrence.points.ring_points`); for every size in ``sample_sites``,
    the attractors reached from ``samples`` random states per car count
    (:func:`recurrence.points.sampled_points`: the states of
    ``recurrence ensemble --seed``).  Points that differ from the curve are circled
    in red; the legend says how many points of each panel equal Theorem 1.

    Parameters
    ----------
    sites, sample_sites : sequence of int
        Ring sizes (multiples of 10) for exhaustive and sampled points.
    samples, seed, max_states : int
        Passed to :func:`recurrence.points.diagram_points`.
    resolution : int
        The density grid of the curves.
    zoom : bool
        Add an inset to panel (c) magnifying its three close transitions
        ``ρ_c1 < ρ_c2 < ρ_c3``, where the paper's case (c) differs from (b).
    width : float, optional
        The print width in inches (:func:`recurrence.plots.style.figure_width`):
        below 5 in (one journal column) the panels are stacked; fonts are at least
        7 pt at that size.  Default: a wide on-screen figure.
    title : str or None
        The figure's title: its own by default, none for ``None``.
    progress : bool or None
        A progress bar over the states analysed in all three panels (``None``: only on a terminal).

    Returns
    -------
    Figure
        Three Axes, one per case (panel (c)'s inset is its child), and one legend below them.

    Examples
    --------
    >>> fig = figure1(sites=(), sample_sites=(), resolution=50)
    >>> [ax.get_title(loc="left")[:3] for ax in fig.axes]
    ['(a)', '(b)', '(c)']

    References
    ----------
    Fig. 1 and Theorem 1 of the paper (module references).
    """
    work = [diagram_tasks(vmax, t_wait, d, sites=sites, sample_sites=sample_sites, samples=samples,
                          max_states=max_states)  # the whole run is checked before any ring is computed
            for t_wait, d, vmax in FIG1_PARAMETERS]
    style = style_for(width)
    fig, axes = _layout(width)
    panels: dict[str, list[RingPoint]] = {}
    drawn = []
    with Progress(sum(t.weight for tasks in work for t in tasks), "states", progress) as bar:
        found = [run_tasks(tasks, samples=samples, seed=seed, bar=bar) for tasks in work]
    for ax, (t_wait, d, vmax), letter, points in zip(axes, FIG1_PARAMETERS, "abc", found, strict=True):
        panels[f"({letter})"] = points
        # With the zoom, panel (c)'s close transitions are named on the inset's axis instead.
        drawn.append(panel(ax, vmax, t_wait, d, points, "speed", resolution, style,
                           labels=not (zoom and letter == "c")))
        ax.set_title(f"({letter}) " + _panel_tex(vmax, t_wait, d, style), loc="left", fontsize=style.font)
        if zoom and letter == "c":
            drawn[-1] = _zoom_transitions(drawn[-1], vmax, t_wait, d, points, resolution, style)
    every = [p for pts in panels.values() for p in pts]
    note = agreement_note(panels)
    if style.width is not None or title != AUTO:  # printed, the panel titles leave out what all three share
        d = FIG1_PARAMETERS[0][1]
        note = (rf"$d_{{\rm booth}} = {frac_tex(d)}$ (a booth every {d.denominator} sites) and "
                f"{rule_words(DEFAULT_RULE)} in every panel; {note}")
    box = fit_legend(fig, legend_entries(every), style, title=note)
    if disagreeing(every):
        box.get_title().set_color(DISAGREE_COLOUR)
    text = title_of(title, r"Fig. 1 of Chau, Xu and Liu reproduced: $\langle V\rangle$ against $\rho$ in the "
                           "three cases of Theorem 1, with exact points from finite uniform rings")
    if text:
        fig.suptitle(fitted(fig, text, style.title, style), fontsize=style.title)
    finish(fig, drawn)
    return fig


def _panel_tex(vmax: int, t_wait: int, d: Fraction, style: Style) -> str:
    if style.width is None:
        return params_tex(vmax, t_wait, d)
    return rf"$t_{{\rm wait}} = {t_wait}$, $V_{{\max}} = {vmax}$"


def _layout(width: float | None) -> tuple[Figure, list[Axes]]:
    """Three panels side by side, or stacked in one column when the figure is narrow."""
    if width is None:
        fig = Figure(figsize=(15, 5.4), layout="constrained")
        return fig, list(fig.subplots(1, 3))
    if width < _STACKED_BELOW:
        fig = Figure(figsize=(width, 3 * width * 0.62 + 0.9), layout="constrained")
        return fig, list(fig.subplots(3, 1))
    fig = Figure(figsize=(width, width / 3 * 0.9 + 0.75), layout="constrained")
    return fig, list(fig.subplots(1, 3))


def _zoom_transitions(drawn: Panel, vmax: int, t_wait: int, d: Fraction, points: Sequence[RingPoint],
                      resolution: int, style: Style) -> Panel:
    """An inset (upper right, above the curve's low tail) magnifying the named transitions; the panel
    keeps the data to its right below the inset's tick labels."""
    ax = drawn.ax
    names = transition_names(vmax, t_wait, d)
    lo, hi = float(names[0][1]), float(names[-1][1])
    margin = max(0.25 * (hi - lo), 0.02)
    # Upper right, above the curve's low tail (⟨V⟩ < 0.8 there), its tick labels too.
    printed = style.width is not None
    box = (0.4, 0.52, 0.58, 0.45) if printed else (0.5, 0.45, 0.47, 0.4)
    inset = ax.inset_axes(box)
    inset.set_gid("zoom")
    draw_curve(inset, vmax, t_wait, d, "speed", max(resolution, 4000), style)
    draw_points(inset, points, "speed", (vmax, t_wait, d, DEFAULT_RULE), style)
    for name, rho in names:
        inset.axvline(float(rho), color="0.45", ls=":", lw=1.0, zorder=1, gid=f"zoom-critical:{name}")
    speeds = [mean_speed(Fraction(k, 1000), vmax, t_wait, d)
              for k in range(math.floor((lo - margin) * 1000), math.ceil((hi + margin) * 1000) + 1)
              if k > 0]
    y0, y1 = float(min(speeds)), float(max(speeds))
    pad = 0.15 * (y1 - y0)
    inset.set_xlim(lo - margin, hi + margin)
    inset.set_ylim(y0 - pad, y1 + pad)
    inset.set_xticks([float(r) for _, r in names],
                     labels=[f"{tex_name(n)}\n{frac_tex(r)}" for n, r in names], fontsize=style.small)
    inset.tick_params(axis="y", labelsize=style.small, labelleft=not printed)  # printed: the main axis has them
    if not printed:  # on screen there is room to say what the inset is
        inset.set_title("zoom on the transitions", fontsize=style.small)
    ax.indicate_inset_zoom(inset, edgecolor="0.5")
    tail = float(max(mean_speed(Fraction(k, 100), vmax, t_wait, d) for k in range(math.floor(box[0] * 102), 101)))
    return replace(drawn, below=(tail, box[1], 2.6 * style.small + 4))
