"""Tests of recurrence.plots.style: print widths, fonts, ring and speed colours, without matplotlib."""

from __future__ import annotations

import itertools

import pytest

from recurrence.errors import ModelError
from recurrence.model import Ring
from recurrence.plots import style


@pytest.mark.parametrize(("text", "inches"), [("7in", 7.0), ("3.4in", 3.4), ("17.78cm", 7.0), ("86.36mm", 3.4),
                                              ("504pt", 7.0), ("one-column", 3.4), ("two-column", 7.0)])
def test_figure_width(text: str, inches: float) -> None:
    assert style.figure_width(text) == pytest.approx(inches)


@pytest.mark.parametrize(("text", "message"), [("7", "needs a unit"), ("seven in", "needs a unit"),
                                               ("-3in", "needs a unit"), ("1in", "between 2 and 30 inches"),
                                               ("1e3in", "needs a unit")])
def test_bad_widths_are_refused(text: str, message: str) -> None:
    with pytest.raises(ModelError, match=message):
        style.figure_width(text)


@pytest.mark.parametrize("width", [None, 2.0, 3.4, 7.0, 12.0, 30.0])
def test_print_fonts_are_at_least_7_points(width: float | None) -> None:
    s = style.style_for(width)
    assert min(s.font, s.small, s.title) >= style.MIN_FONT_PT


def test_a_ring_size_has_one_colour_whatever_else_is_drawn() -> None:
    colours = {style.ring_colour(Ring.uniform(20, k, vmax=v, t_wait=w))
               for k in (1, 2, 4) for v in (1, 3) for w in (0, 2)}
    assert len(colours) == 1
    sizes = [10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 200, 11, 12, 13]
    assert len({style.ring_colour(Ring.uniform(n, 1, 3, 0)) for n in sizes}) == len(sizes)
    assert style.DISAGREE_COLOUR not in {style.ring_colour(Ring.uniform(n, 1, 3, 0)) for n in sizes}
    assert style.ring_colour(Ring(20, (0, 5), 3, 0)) != style.ring_colour(Ring.uniform(20, 2, 3, 0))


def _luminance(colour: str) -> float:
    def channel(c: float) -> float:
        return c / 12.92 if c <= 0.03928 else ((c + 0.055) / 1.055) ** 2.4

    r, g, b = (int(colour[i:i + 2], 16) / 255 for i in (1, 3, 5))
    return 0.2126 * channel(r) + 0.7152 * channel(g) + 0.0722 * channel(b)


def _contrast(a: str, b: str) -> float:
    la, lb = sorted((_luminance(a), _luminance(b)), reverse=True)
    return (la + 0.05) / (lb + 0.05)


def _lightness(colour: str) -> float:
    """CIELAB ``L*``: what a greyscale print keeps of a colour."""
    y = _luminance(colour)
    return 116 * y ** (1 / 3) - 16 if y > 216 / 24389 else 24389 / 27 * y


@pytest.mark.parametrize("vmax", [0, 1, 2, 3, 4])
def test_few_speeds_have_categorical_colours_told_apart_in_greyscale(vmax: int) -> None:
    colours = [style.speed_colour(v, vmax) for v in range(vmax + 1)]
    assert colours == list(style.SPEED_COLOURS[:vmax + 1])  # the same whatever V_max
    lightness = [_lightness(c) for c in colours]
    assert all(b - a >= 12 for a, b in itertools.pairwise(lightness))  # dark (stopped) to light (fast)
    assert all(_contrast(c, style.BOOTH_SHADE) >= 1.4 for c in colours)


def test_many_speeds_are_sequential_and_stand_out_from_the_booth_shade() -> None:
    colours = [style.speed_colour(v, 60) for v in range(60)]
    assert len(set(colours[:13])) == 13  # one colour per speed up to V_max = 12
    assert len(set(colours[:13]) & {style.speed_colour(v, 60) for v in range(13, 60)}) <= 1
    lum = [_luminance(c) for c in colours]
    assert lum[:13] == sorted(lum[:13])  # dark (stopped) to light (fast)
    assert all(b > a - 1e-3 for a, b in itertools.pairwise(lum))  # beyond, up to 8-bit rounding
    assert all(_contrast(c, style.BOOTH_SHADE) >= 1.4 for c in colours)
    assert colours[:6] == [style.speed_colour(v, 5) for v in range(6)]


@pytest.mark.parametrize(("speed", "vmax", "message"), [
    (-1, 3, "speed is a non-negative integer"), (1, -1, "V_max is a non-negative integer"),
    (4, 3, "at most V_max = 3"), (True, 3, "non-negative integer"),
])
def test_speed_colour_refuses_what_is_not_a_speed(speed: int, vmax: int, message: str) -> None:
    with pytest.raises(ModelError, match=message):
        style.speed_colour(speed, vmax)
