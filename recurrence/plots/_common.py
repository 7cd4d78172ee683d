"""matplotlib helpers shared by the figures: new figures, fonts, legend handles, exact numbers in TeX."""

from __future__ import annotations

from fractions import Fraction
from typing import Any

from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.legend_handler import HandlerBase, HandlerTuple
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Rectangle
from matplotlib.text import Text

from recurrence.errors import ModelError
from recurrence.model import Ring
from recurrence.plots.layout import LegendEntry
from recurrence.plots.style import Style
from recurrence.rules import DEFAULT_RULE

__all__ = [
    "AUTO",
    "CIRCLE_AREA",
    "DIAMOND_AREA",
    "KIND_MARKER",
    "DigitHandle",
    "DigitHandler",
    "diagram_params_tex",
    "figure_of",
    "fitted",
    "frac_tex",
    "integer_locator",
    "legend",
    "params_tex",
    "ring_params_tex",
    "ring_tex",
    "rule_words",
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


def rule_words(rule: str) -> str:
    """A rule by name, the paper's said so.

    >>> rule_words("tollbooth"), rule_words("fi")
    ("the paper's rule", 'rule fi')
    """
    return "the paper's rule" if rule == DEFAULT_RULE else f"rule {rule}"


def diagram_params_tex(vmax: int, t_wait: int, d: Fraction, rule: str = DEFAULT_RULE) -> str:
    r"""Every parameter of a fundamental diagram, for a figure without a title: the booth spacing in words.

    >>> diagram_params_tex(3, 2, Fraction(1, 10))
    "$V_{\\max} = 3$, $t_{\\rm wait} = 2$, $d_{\\rm booth} = 1/10$ (a booth every 10 sites), the paper's rule"
    """
    spacing = f" (a booth every {d.denominator} sites)" if d.numerator == 1 else ""
    return (rf"$V_{{\max}} = {vmax}$, $t_{{\rm wait}} = {t_wait}$, $d_{{\rm booth}} = {frac_tex(d)}${spacing}, "
            + rule_words(rule))


def ring_params_tex(ring: Ring) -> str:
    r"""A ring's parameters for a figure without a title: as :func:`ring_tex`, the rule always named.

    >>> ring_params_tex(Ring.uniform(12, 2, 3, 2))
    "$N = 12$, booths at [0, 6], $V_{\\max} = 3$, $t_{\\rm wait} = 2$, the paper's rule"
    """
    return ring_tex(ring).removesuffix(f", rule {ring.rule}") + ", " + rule_words(ring.rule)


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
    if entry.kind in ("limit", "jam"):
        return Line2D([], [], marker="o", ls="none", ms=dot, mec=entry.colour,
                      mfc="white" if entry.kind == "limit" else entry.colour)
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


class DigitHandle:
    """A legend handle: a square of ``colour`` carrying ``digit``, as a waiting car of a space-time diagram."""

    def __init__(self, colour: str, digit: str, text_colour: str = "white") -> None:
        self.colour, self.digit, self.text_colour = colour, digit, text_colour


class DigitHandler(HandlerBase):
    """Draws a :class:`DigitHandle`: the square and its digit, at the legend's font size."""

    def create_artists(self, legend: Any, orig_handle: Any, xdescent: float, ydescent: float, width: float,
                       height: float, fontsize: float, trans: Any) -> list[Any]:
        side = min(width, height * 1.3)
        x0, y0 = (width - side) / 2 - xdescent, (height - side) / 2 - ydescent
        square = Rectangle((x0, y0), side, side, facecolor=orig_handle.colour, edgecolor="0.2", lw=0.4,
                           transform=trans)
        digit = Text(x0 + side / 2, y0 + side / 2, orig_handle.digit, ha="center", va="center",
                     fontsize=fontsize, color=orig_handle.text_colour, transform=trans)
        return [square, digit]


def legend(target: Figure | Axes, entries: list[LegendEntry], style: Style, *, title: str | None = None,
           **kwargs: Any) -> Any:
    """A legend of ``entries`` on a figure or an Axes: each handle drawn as the points it names."""
    handles = [_handle(e, style) for e in entries]
    return target.legend(handles, [e.label for e in entries], handler_map={tuple: HandlerTuple(ndivide=1)},
                         fontsize=style.small, title=title, title_fontsize=style.small, **kwargs)
