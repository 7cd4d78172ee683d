"""The look of every figure: print sizes, font sizes, one colour per ring size, one colour per speed.

Pure functions, without matplotlib, so that they are tested on their own and
shared by every figure of :mod:`recurrence.plots`:

- :func:`figure_width` reads a print width (``"7in"``, ``"8.6cm"``, ``"85mm"``,
  ``"504pt"``) or a preset (:data:`PRESETS`: ``one-column`` 3.4 in,
  ``two-column`` 7 in, the column widths of the common physics journals);
- :func:`style_for` gives the font and marker sizes of a figure of that width,
  never below :data:`MIN_FONT_PT` at print size;
- :func:`ring_colour` gives each ring size ``N`` one colour, whatever else is
  drawn beside it (Okabe–Ito colours, safe for colour-blind readers, for the
  usual sizes);
- :func:`speed_colour` gives each speed ``v`` one colour: categorical
  (:data:`SPEED_COLOURS`, hues of increasing lightness, so that they stay apart
  in greyscale) up to ``V_max = 4``, a sequential (viridis) scale for faster
  rings; booth columns are shaded in a neutral grey (:data:`BOOTH_SHADE`) that
  every speed colour stands out from.
"""

from __future__ import annotations

import colorsys
import re
from dataclasses import dataclass
from fractions import Fraction

from recurrence.errors import ModelError
from recurrence.model import Ring

__all__ = [
    "BOOTH_SHADE",
    "DISAGREE_COLOUR",
    "MIN_FONT_PT",
    "PRESETS",
    "SPEED_COLOURS",
    "Style",
    "figure_width",
    "ring_colour",
    "speed_colour",
    "style_for",
]

PRESETS: dict[str, float] = {"one-column": 3.4, "two-column": 7.0}
"""Print widths in inches: one column and the full page width of a two-column journal."""

MIN_FONT_PT = 7.0
"""The smallest font size of any text at print size."""

DISAGREE_COLOUR = "#d62728"
"""The red of points that differ from Theorem 1 (no ring size is given a red)."""

BOOTH_SHADE = "#e4e4e4"
"""The neutral grey of booth columns in space-time diagrams."""

SPEED_COLOURS: tuple[str, ...] = ("#000000", "#004488", "#228833", "#ee7733", "#66ccee")
"""The colours of speeds ``0, 1, …, 4`` on rings with ``V_max <= 4``: black, dark blue, green, orange, sky
blue, each about 14 or more CIELAB lightness units lighter than the one before (told apart in greyscale too)."""

_UNITS: dict[str, Fraction] = {"in": Fraction(1), "cm": Fraction(50, 127), "mm": Fraction(5, 127),
                               "pt": Fraction(1, 72)}
_WIDTH = re.compile(r"\s*([0-9]+(?:\.[0-9]+)?)\s*(in|cm|mm|pt)\s*", re.ASCII)
_MIN_WIDTH, _MAX_WIDTH = 2.0, 30.0

_SIZE_COLOURS: dict[int, str] = {
    10: "#0072B2",  # blue
    20: "#009E73",  # bluish green
    50: "#CC79A7",  # reddish purple
    30: "#E69F00",  # orange
    40: "#56B4E9",  # sky blue
    100: "#8C564B",  # brown
    200: "#7F7F7F",  # grey
}
"""Okabe–Ito colours (and two more) for the ring sizes the figures use most."""

_VIRIDIS = ("#440154", "#472d7b", "#3b528b", "#2c728e", "#21918c", "#28ae80", "#5ec962", "#addc30", "#fde725")
"""viridis at 0, 1/8, …, 1."""


@dataclass(frozen=True)
class Style:
    """Sizes of one figure, in points at print size.

    Attributes
    ----------
    width : float or None
        The print width in inches (``None``: the on-screen default size).
    font : float
        Axis labels, legends, panel titles.
    small : float
        Tick labels, annotations, inset text.
    title : float
        The figure title.
    marker : float
        The area (pt²) of a point marker.
    line : float
        The width of the Theorem 1 curve.
    """

    width: float | None
    font: float
    small: float
    title: float
    marker: float
    line: float


def style_for(width: float | None) -> Style:
    """The sizes of a figure printed ``width`` inches wide (``None``: the on-screen size).

    A journal figure is printed at the size it is drawn, so its fonts are chosen
    in points: 8 pt text and 7 pt ticks up to a page width, never below
    :data:`MIN_FONT_PT`.

    Examples
    --------
    >>> style_for(7.0).font, style_for(7.0).small, style_for(3.4).small >= MIN_FONT_PT
    (8.0, 7.0, True)
    >>> style_for(None).font
    10.0
    """
    if width is None:
        return Style(None, font=10.0, small=8.5, title=12.0, marker=18.0, line=1.6)
    scale = min(1.25, max(1.0, width / 7.0))  # wider prints (posters) get a little more
    return Style(width, font=8.0 * scale, small=MIN_FONT_PT * scale, title=9.0 * scale,
                 marker=9.0 * scale, line=1.1 * scale)


def figure_width(text: str) -> float:
    """A print width in inches, from ``"7in"``, ``"8.6cm"``, ``"85mm"``, ``"504pt"`` or a :data:`PRESETS` name.

    Examples
    --------
    >>> figure_width("7in"), figure_width("two-column"), figure_width("8.636cm")
    (7.0, 7.0, 3.4)
    >>> figure_width("7")
    Traceback (most recent call last):
    ...
    recurrence.errors.ModelError: a width needs a unit: 7in, 17.8cm, 178mm or 504pt, or one-column or ...; got '7'
    """
    if text in PRESETS:
        return PRESETS[text]
    m = _WIDTH.fullmatch(text)
    if m is None:
        raise ModelError(f"a width needs a unit: 7in, 17.8cm, 178mm or 504pt, or one-column or two-column; "
                         f"got {text!r}")
    inches = float(Fraction(m.group(1)) * _UNITS[m.group(2)])
    if not _MIN_WIDTH <= inches <= _MAX_WIDTH:
        raise ModelError(f"a figure width must be between {_MIN_WIDTH:g} and {_MAX_WIDTH:g} inches, "
                         f"got {text} = {inches:.3g} in")
    return round(inches, 6)


def ring_colour(ring: Ring) -> str:
    """The colour of a ring's points in every figure: fixed by ``N`` alone for a uniform ring.

    The usual sizes have Okabe–Ito colours; any other ``N`` a hue of its own
    (golden-ratio steps, so nearby sizes differ).  A ring whose booths are not
    evenly spaced gets a darker shade of its size's colour.

    Examples
    --------
    >>> ring_colour(Ring.uniform(10, 1, vmax=3, t_wait=0)), ring_colour(Ring.uniform(10, 2, vmax=4, t_wait=2))
    ('#0072B2', '#0072B2')
    >>> ring_colour(Ring(10, (0, 3), vmax=3, t_wait=0))
    '#003f62'
    """
    colour = _SIZE_COLOURS.get(ring.sites) or _hue(ring.sites)
    return colour if _uniform(ring) else _darker(colour, 0.45)


def speed_colour(speed: int, vmax: int) -> str:
    """The colour of a car moving ``speed`` sites in a step on a ring of ``V_max = vmax``: dark (stopped) to
    light (fast).

    Up to ``V_max = 4`` the categorical :data:`SPEED_COLOURS`, the same whatever
    ``V_max``; on faster rings the level ``0.8 (1 − 0.7^v)`` of the viridis scale:
    increasing, one colour per speed up to ``v = 12`` (beyond, the 8-bit colours
    merge near the top).  Never as pale as :data:`BOOTH_SHADE` or white.

    Examples
    --------
    >>> [speed_colour(v, 3) for v in range(4)]
    ['#000000', '#004488', '#228833', '#ee7733']
    >>> [speed_colour(v, 6) for v in range(3)]
    ['#440154', '#3c4f8a', '#297a8d']
    """
    for name, value in (("speed", speed), ("V_max", vmax)):
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            raise ModelError(f"a {name} is a non-negative integer, got {value!r}")
    if speed > vmax:
        raise ModelError(f"a speed is at most V_max = {vmax}, got {speed}")
    if vmax < len(SPEED_COLOURS):
        return SPEED_COLOURS[speed]
    return _viridis(0.8 * (1 - 0.7**speed))


def _uniform(ring: Ring) -> bool:
    return bool(ring.booths) and ring.booths == tuple(range(0, ring.sites, ring.sites // len(ring.booths))) \
        and ring.sites % len(ring.booths) == 0


def _hue(sites: int) -> str:
    h = (sites * 0.6180339887498949) % 1.0
    return _hex(colorsys.hls_to_rgb(h, 0.42, 0.65))


def _darker(colour: str, amount: float) -> str:
    return _hex(tuple(c * (1 - amount) for c in _rgb(colour)))


def _viridis(level: float) -> str:
    x = min(max(level, 0.0), 1.0) * (len(_VIRIDIS) - 1)
    i = min(int(x), len(_VIRIDIS) - 2)
    a, b = _rgb(_VIRIDIS[i]), _rgb(_VIRIDIS[i + 1])
    t = x - i
    return _hex(tuple(p + (q - p) * t for p, q in zip(a, b, strict=True)))


def _rgb(colour: str) -> tuple[float, float, float]:
    return (int(colour[1:3], 16) / 255, int(colour[3:5], 16) / 255, int(colour[5:7], 16) / 255)


def _hex(rgb: tuple[float, ...]) -> str:
    return "#" + "".join(f"{round(255 * c):02x}" for c in rgb[:3])
