"""The image cascade ``|T^k(S(N, n))|`` against ``k``: how the images of the state space shrink to the recurrent states.

References
----------
The recurrent states of the paper's Lemmas 2 and 3 are ``∩_k T^k(S)``; docs/model.md.
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction
from typing import TYPE_CHECKING

from matplotlib.axes import Axes
from matplotlib.figure import Figure

from recurrence.errors import ModelError
from recurrence.plots._common import (
    AUTO,
    figure_of,
    fitted,
    frac_tex,
    integer_locator,
    ring_tex,
    set_fonts,
    text_width,
    title_of,
)
from recurrence.plots.layout import legend_columns
from recurrence.plots.style import style_for

if TYPE_CHECKING:
    from recurrence.exploration import StateSpace

__all__ = ["image_cascade"]


def image_cascade(spaces: Sequence[StateSpace], *, ax: Axes | None = None, width: float | None = None,
                  title: str | None = AUTO) -> Figure:
    """The image cascade ``|T^k(S(N, n))|`` against ``k`` on a log scale, one line per car count.

    Each line starts at ``|S(N, n)|`` (``k = 0``) and ends where the images stop
    shrinking, at the number of recurrent states (marked with a star).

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
    from matplotlib import colormaps

    ordered = sorted(spaces, key=lambda s: (s.ring.sites, s.cars))
    cmap = colormaps["viridis"]
    for i, space in enumerate(ordered):
        ks = list(range(len(space.image_sizes)))
        label = (rf"$n = {space.cars}$ ($\rho = {frac_tex(Fraction(space.cars, space.ring.sites))}$):"
                 f" {space.size} states, {space.recurrent} recurrent")
        if len({s.ring for s in spaces}) > 1:
            label = f"N = {space.ring.sites}, " + label
        # Colour runs with the density (viridis, dark = sparse), so that many lines stay apart.
        colour = cmap(0.9 * i / max(1, len(ordered) - 1))
        (line,) = ax.plot(ks, space.image_sizes, marker="o", ms=3.5, lw=1.3, label=label,
                          color=colour, gid=f"cascade:{space.ring.sites}:{space.cars}")
        ax.plot([ks[-1]], [space.image_sizes[-1]], marker="*", ms=10, color=line.get_color(),
                ls="none", zorder=4)
    ax.set_yscale("log")
    _plain_log_labels(ax, [v for sp in spaces for v in sp.image_sizes])
    ax.set_xlabel(r"$k$ (applications of $T$)")
    ax.set_ylabel(r"$|T^k(S(N, n))|$ (states)")
    ax.xaxis.set_major_locator(integer_locator())
    ring = spaces[0].ring
    text = title_of(title, f"Image cascade: {ring_tex(ring)}"
                           "\n(star: recurrent states, where the images stop shrinking)")
    if text:
        ax.set_title(fitted(fig, text, style.font, style, share=0.8), fontsize=style.font)
    ax.grid(True, which="major", alpha=0.3)
    set_fonts(ax, style)
    if own:
        _legend_below(fig, ax, style.small)
    else:
        ax.legend(fontsize=style.small, loc="upper right")
    return fig


def _legend_below(fig: Figure, ax: Axes, size: float) -> None:
    """The legend under the axes, in as many columns as fit, the figure made taller by its rows
    (inside the axes it hid the lines it names on a one-column figure)."""
    handles, names = ax.get_legend_handles_labels()
    ncol = legend_columns([text_width(fig, n, size) for n in names], fig.get_size_inches()[0] * 72 - 8,
                          handle=2.8 * size, spacing=2 * size)
    rows = -(-len(names) // ncol)
    w, h = fig.get_size_inches()
    fig.set_size_inches(w, h + rows * 1.4 * size / 72)
    fig.legend(handles, names, loc="outside lower center", ncol=ncol, fontsize=size, frameon=False)


def _plain_log_labels(ax: Axes, values: Sequence[int]) -> None:
    """Plain integer tick labels on a log axis (minor ones too when it spans little)."""
    from matplotlib.ticker import FuncFormatter, NullFormatter

    plain = FuncFormatter(lambda v, _pos: f"{v:,.0f}")
    ax.yaxis.set_major_formatter(plain)
    narrow = max(values) <= 30 * min(values)
    ax.yaxis.set_minor_formatter(plain if narrow else NullFormatter())
