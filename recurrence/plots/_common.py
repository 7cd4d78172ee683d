"""matplotlib helpers shared by the figures: new figures, fonts, legend handles, exact numbers in TeX."""

from __future__ import annotations

from fractions import Fraction
from typing import Any

from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.legend_handler import HandlerTuple
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from recurrence.errors import ModelError
from recurrence.model import Ring
from recurrence.plots.layout import LegendEntry
from recurrence.plots.style import Style

__all__ = [
    "AUTO",
    "CIRCLE_AREA",
    "DIAMOND_AREA",
    "KIND_MARKER",
    "figure_of",
    "fitted",
    "frac_tex",
    "integer_locator",
    "legend",
    "params_tex",
    "ring_tex",
    "set_fonts",
    "speed_tex",
    "text_width",
    "title_of",
    "wrap",
]

AUTO = "auto"
"""The ``title`` that asks a figure for its own title (``None`` asks for none)."""

KIND_MARKER: dict[str, str] = {"attractor": "o", "orbit": "^", "ensemble": "D"}
DIAMOND_AREA, CIRCLE_AREA = 3.0, 6.0
"""Areas of the ensemble diamond and of the red circle of a disagreeing point, relative to a dot's."""


def figure_of(ax: Axes) -> Figure:
    fig = ax.get_figure(root=True)
    if not isinstance(fig, Figure):  # pragma: no cover - an Axes always has a figure
        raise ModelError("the Axes has no figure")
    return fig


def text_width(fig: Figure, text: str, size: float) -> float:
    """The width in points of ``text`` at font size ``size`` (mathtext included), measured by the Agg renderer."""
    from matplotlib.backends.backend_agg import RendererAgg
    from matplotlib.text import Text

    renderer = RendererAgg(1, 1, fig.dpi)  # type: ignore[no-untyped-call]
    return float(Text(0, 0, text, fontsize=size, figure=fig).get_window_extent(renderer).width) * 72 / fig.dpi


def wrap(fig: Figure, text: str, size: float, available: float) -> str:
    """``text`` broken into lines no wider than ``available`` points at font size ``size`` (its own line
    breaks kept)."""
    from recurrence.plots.layout import text_words, wrap_words

    space = text_width(fig, "a a", size) - 2 * text_width(fig, "a", size)
    lines = []
    for paragraph in text.split("\n"):
        words = text_words(paragraph)
        i = 0
        for n in wrap_words([text_width(fig, w, size) for w in words], space, available):
            lines.append(" ".join(words[i:i + n]))
            i += n
    return "\n".join(lines)


def fitted(fig: Figure, text: str, size: float, style: Style, *, share: float = 1.0) -> str:
    """``text`` wrapped to ``share`` of the figure's width when it is printed (on screen as it is)."""
    if style.width is None:
        return text
    return wrap(fig, text, size, share * fig.get_size_inches()[0] * 72 - 12)


def title_of(title: str | None, default: str) -> str | None:
    """The title to draw: the figure's own for :data:`AUTO`, none for ``None``, else the given one."""
    return default if title == AUTO else title


def set_fonts(ax: Axes, style: Style) -> None:
    """Axis labels at ``style.font``, tick labels at ``style.small``."""
    ax.xaxis.label.set_fontsize(style.font)
    ax.yaxis.label.set_fontsize(style.font)
    ax.tick_params(labelsize=style.small)


def integer_locator() -> Any:
    from matplotlib.ticker import MaxNLocator

    return MaxNLocator(integer=True, nbins="auto")


def frac_tex(value: Fraction) -> str:
    return str(value.numerator) if value.denominator == 1 else f"{value.numerator}/{value.denominator}"


def speed_tex(value: Fraction | None) -> str:
    return "-" if value is None else frac_tex(value)


def params_tex(vmax: int, t_wait: int, d: Fraction) -> str:
    return (rf"$t_{{\rm wait}} = {t_wait}$, $d_{{\rm booth}} = {frac_tex(d)}$, "
            rf"$V_{{\max}} = {vmax}$")


def ring_tex(ring: Ring, *, tex: bool = True) -> str:
    """A ring's parameters for a title: per-booth waits in the order of its booth sites, and a rule other
    than the paper's by name.

    >>> ring_tex(Ring(12, (6, 0), 2, (1, 2), rule="fi"), tex=False)
    'N = 12, booths at [0, 6], V_max = 2, t_wait = [2, 1], rule fi'
    """
    waits = ring.t_wait if ring.equal_waits else list(ring.waits)
    rule = "" if ring.rule == "tollbooth" else f", rule {ring.rule}"
    if not tex:
        return f"N = {ring.sites}, booths at {list(ring.booths)}, V_max = {ring.vmax}, t_wait = {waits}{rule}"
    return (rf"$N = {ring.sites}$, booths at {list(ring.booths)}, $V_{{\max}} = {ring.vmax}$, "
            rf"$t_{{\rm wait}} = {waits}${rule}")


def _handle(entry: LegendEntry, style: Style) -> Any:
    """A legend handle drawn as the scatter markers of :mod:`recurrence.plots.diagram` (the same areas)."""
    dot = style.marker ** 0.5
    if entry.kind == "curve":
        return Line2D([], [], color=entry.colour, lw=style.line)
    if entry.kind == "ring":
        return Patch(facecolor=entry.colour, edgecolor=entry.colour)
    if entry.kind == "disagree":
        return Line2D([], [], marker="o", ls="none", ms=dot * CIRCLE_AREA ** 0.5, mfc="none", mec=entry.colour,
                      mew=1.4)
    diamond = Line2D([], [], marker="D", ls="none", ms=dot * DIAMOND_AREA ** 0.5, mfc="none",
                     mec=entry.colour, mew=1.0)
    points = {"attractor": Line2D([], [], marker="o", ls="none", ms=dot, color=entry.colour),
              "ensemble": diamond,
              "orbit": Line2D([], [], marker="^", ls="none", ms=dot, color=entry.colour)}
    if entry.kind == "coincide":
        return (diamond, points["attractor"])
    return points[entry.kind]


def legend(target: Figure | Axes, entries: list[LegendEntry], style: Style, *, title: str | None = None,
           **kwargs: Any) -> Any:
    """A legend of ``entries`` on a figure or an Axes: each handle drawn as the points it names."""
    handles = [_handle(e, style) for e in entries]
    return target.legend(handles, [e.label for e in entries], handler_map={tuple: HandlerTuple(ndivide=1)},
                         fontsize=style.small, title=title, title_fontsize=style.small, **kwargs)
