"""The image cascade ``|T^k(S(N, n))|`` against ``k``: how the images of the state space shrink to the recurrent states.

References
----------
The recurrent states of the paper's Lemmas 2 and 3 are ``∩_k T^k(S)``; docs/model.md.
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction
from typing import TYPE_CHECKING, Any

from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from recurrence.errors import ModelError
from recurrence.plots._common import (
    AUTO,
    figure_of,
    fitted,
    frac_tex,
    integer_locator,
    ring_params_tex,
    ring_tex,
    set_fonts,
    text_width,
    title_of,
)
from recurrence.plots.layout import legend_columns
from recurrence.plots.style import Style, style_for

if TYPE_CHECKING:
    from recurrence.exploration import StateSpace

__all__ = ["CASCADE_COLOURS", "image_cascade", "line_look"]


def image_cascade(spaces: Sequence[StateSpace], *, ax: Axes | None = None, width: float | None = None,
                  title: str | None = AUTO) -> Figure:
    """The image cascade ``|T^k(S(N, n))|`` against ``k`` on a log scale, one line per car count.

    Each line starts at ``|S(N, n)|`` (``k = 0``) and ends where the images stop
    shrinking, at the number of recurrent states (marked with a star, which the
    legend explains).  Lines differ by colour, marker and dashes
    (:func:`line_look`); without the figure's own title, the legend's heading
    names the ring and its rule.

    Parameters
    ----------
    spaces : sequence of StateSpace
        Results of :func:`recurrence.exploration.analyze_state_space`, usually
        of one ring for several car counts.
    ax : Axes, optional
        Draw into this Axes.
    width : float, optional
        The print width in inches, fonts of at least 7 pt (default: an on-screen size).
    title : str or None
        The title: the ring's by default, none for ``None``.

    Returns
    -------
    Figure

    Examples
    --------
    >>> from recurrence.exploration import analyze_state_space
    >>> from recurrence.model import Ring
    >>> ring = Ring.uniform(6, 1, vmax=2, t_wait=1)
    >>> fig = image_cascade([analyze_state_space(ring, n) for n in (2, 3)])
    >>> fig.axes[0].get_yscale()
    'log'

    References
    ----------
    The recurrent states of the paper's Lemmas 2 and 3 are ``∩_k T^k(S)``.
    """
    if not spaces:
        raise ModelError("give at least one state space")
    style = style_for(width)
    own = ax is None
    if ax is None:
        fig = Figure(figsize=(7, 4.6) if width is None else (width, width * 0.66), layout="constrained")
        ax = fig.add_subplot()
    else:
        fig = figure_of(ax)
    ordered = sorted(spaces, key=lambda s: (s.ring.sites, s.cars))
    for i, space in enumerate(ordered):
        ks = list(range(len(space.image_sizes)))
        label = (rf"$n = {space.cars}$ ($\rho = {frac_tex(Fraction(space.cars, space.ring.sites))}$):"
                 f" {space.size} states, {space.recurrent} recurrent")
        if len({s.ring for s in spaces}) > 1:
            label = rf"$N = {space.ring.sites}$, " + label
        colour, marker, dashes = line_look(i)
        ax.plot(ks, space.image_sizes, marker=marker, ms=3.5, lw=1.3, ls=dashes, label=label, color=colour,
                gid=f"cascade:{space.ring.sites}:{space.cars}")
        ax.plot([ks[-1]], [space.image_sizes[-1]], marker="*", ms=10, color=colour, mec="black", mew=0.5,
                ls="none", zorder=4, gid=f"cascade-end:{space.ring.sites}:{space.cars}")
    ax.set_yscale("log")
    _plain_log_labels(ax, [v for sp in spaces for v in sp.image_sizes])
    ax.set_xlabel(r"$k$ (applications of $T$)")
    ax.set_ylabel(r"$|T^k(S(N, n))|$ (states)")
    ax.xaxis.set_major_locator(integer_locator())
    ring = spaces[0].ring
    heading = None if title == AUTO else (ring_params_tex(ring) if len({s.ring for s in spaces}) == 1 else None)
    text = title_of(title, f"Image cascade: {ring_tex(ring)}"
                           "\n(star: recurrent states, where the images stop shrinking)")
    if text:
        ax.set_title(fitted(fig, text, style.font, style, share=0.8), fontsize=style.font)
    ax.grid(True, which="major", alpha=0.3)
    set_fonts(ax, style)
    handles, names = ax.get_legend_handles_labels()
    handles.append(Line2D([], [], marker="*", ms=10, color="0.5", mec="black", mew=0.5, ls="none"))
    names.append("star: the recurrent states, where the images stop shrinking")
    if own:
        _legend_below(fig, handles, names, style, heading)
    else:
        ax.legend(handles, names, fontsize=style.small, loc="upper right", title=heading,
                  title_fontsize=style.small)
    return fig


CASCADE_COLOURS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000")
"""Okabe–Ito colours (yellow left out: too pale on white), one per line before they repeat."""

_MARKERS = ("o", "s", "^", "D", "v", "P", "X")
_DASHES = ("-", "--", "-.", ":")


def line_look(i: int) -> tuple[str, str, str]:
    """The colour, marker and line style of the ``i``-th line: no two of the first 28 lines alike, the
    first four apart by colour, marker and dashes (in greyscale too).

    >>> [line_look(i) for i in (0, 1, 7)]
    [('#0072B2', 'o', '-'), ('#D55E00', 's', '--'), ('#0072B2', 's', ':')]
    """
    return CASCADE_COLOURS[i % 7], _MARKERS[(i + i // 7) % 7], _DASHES[i % 4]


def _legend_below(fig: Figure, handles: list[Any], names: list[str], style: Style, heading: str | None) -> None:
    """The legend under the axes, in as many columns as fit, the figure made taller by its rows
    (inside the axes it hid the lines it names on a one-column figure)."""
    size = style.small
    ncol = legend_columns([text_width(fig, n, size) for n in names], fig.get_size_inches()[0] * 72 - 8,
                          handle=2.8 * size, spacing=2 * size)
    rows = -(-len(names) // ncol)
    if heading is not None:
        heading = fitted(fig, heading, size, style)
        rows += heading.count("\n") + 1
    w, h = fig.get_size_inches()
    fig.set_size_inches(w, h + rows * 1.4 * size / 72)
    fig.legend(handles, names, loc="outside lower center", ncol=ncol, fontsize=size, frameon=False,
               title=heading, title_fontsize=size, handlelength=2.4)


def _plain_log_labels(ax: Axes, values: Sequence[int]) -> None:
    """Plain integer tick labels on a log axis (minor ones too when it spans little)."""
    from matplotlib.ticker import FuncFormatter, NullFormatter

    plain = FuncFormatter(lambda v, _pos: f"{v:,.0f}")
    ax.yaxis.set_major_formatter(plain)
    narrow = max(values) <= 30 * min(values)
    ax.yaxis.set_minor_formatter(plain if narrow else NullFormatter())
