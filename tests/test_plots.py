"""Tests of recurrence.plots and ``recurrence plot``: the artists each figure must show, exactly placed."""

from __future__ import annotations

import subprocess
import sys
from fractions import Fraction
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.axes._base import _AxesBase
from matplotlib.collections import PathCollection
from matplotlib.colors import to_hex
from matplotlib.figure import Figure

import recurrence
from recurrence import plots
from recurrence.cli import main
from recurrence.errors import ModelError
from recurrence.exploration import analyze_state_space
from recurrence.model import Ring, State, parse_state
from recurrence.orbits import analyze_orbit
from recurrence.plots import RingPoint
from recurrence.plots._common import AUTO
from recurrence.plots.style import speed_colour
from recurrence.rules import step
from recurrence.theorem import mean_speed

F = Fraction
D = F(1, 10)


def _gid(artist: Artist) -> str:
    return artist.get_gid() or ""


def _gids(ax: _AxesBase) -> set[str]:
    return {_gid(a) for a in ax.get_children() if _gid(a)}


def _collection(ax: Axes, gid: str) -> PathCollection:
    found = [c for c in ax.collections if _gid(c) == gid]
    assert len(found) == 1, (gid, [_gid(c) for c in ax.collections])
    assert isinstance(found[0], PathCollection)
    return found[0]


def _offsets(ax: Axes, gid: str) -> list[tuple[float, float]]:
    return [(float(x), float(y)) for x, y in np.asarray(_collection(ax, gid).get_offsets())]


def _texts(ax: Axes) -> list[str]:
    return [t.get_text() for t in ax.texts]


# --- fundamental diagram -------------------------------------------------------------------------


def test_fundamental_diagram_flags_a_disagreeing_point_and_not_an_agreeing_one() -> None:
    ring = Ring.uniform(20, 2, vmax=4, t_wait=2)
    good = RingPoint(ring, 3, mean_speed(F(3, 20), 4, 2, D), "attractor")
    bad = RingPoint(ring, 5, F(7, 5), "orbit")  # Theorem 1 says 4/3 at ρ = 1/4
    fig = plots.fundamental_diagram(4, 2, D, [good, bad], resolution=100)
    assert isinstance(fig, Figure)
    speed_ax, flux_ax = fig.axes
    assert _offsets(speed_ax, "disagreeing") == [(0.25, 1.4)]
    assert _offsets(flux_ax, "disagreeing") == [(0.25, 0.25 * 1.4)]
    assert _offsets(speed_ax, "points:attractor:20") == [(0.15, float(F(5, 3)))]
    (legend,) = fig.legends
    assert legend.get_title().get_text() == "1 of 2 exact ring points differ from Theorem 1 (circled)"


def test_fundamental_diagram_without_disagreement_has_no_flag() -> None:
    ring = Ring.uniform(10, 1, vmax=3, t_wait=0)
    points = plots.ring_points(ring, [1, 2, 5, 8])
    fig = plots.fundamental_diagram(3, 0, D, points, quantity="speed", resolution=100)
    (ax,) = fig.axes
    assert "disagreeing" not in _gids(ax)
    assert {"points:attractor:10", "points:ensemble:10", "theorem-curve"} <= _gids(ax)
    (legend,) = fig.legends
    n = len(points)
    assert legend.get_title().get_text() == f"all {n} exact ring points equal Theorem 1"


@pytest.mark.parametrize(
    ("vmax", "t_wait", "names"),
    [(3, 0, ["1/2", "rho_a"]), (3, 2, ["rho_b"]), (4, 2, ["rho_c1", "rho_c2", "rho_c3"])],
)
def test_critical_densities_are_marked_and_named(vmax: int, t_wait: int, names: list[str]) -> None:
    fig = plots.fundamental_diagram(vmax, t_wait, D, quantity="speed", resolution=50)
    (ax,) = fig.axes
    lines = {_gid(ln): np.asarray(ln.get_xdata())[0] for ln in ax.lines
             if _gid(ln).startswith("critical")}
    assert sorted(lines) == sorted(f"critical:{n}" for n in names)
    labels = [t for t in ax.texts if _gid(t).startswith("critical-label")]
    assert len(labels) == len(names)
    if vmax == 4:
        assert lines["critical:rho_c2"] == 0.15
        assert r"$\rho_{c2}$ = 3/20" in _texts(ax)


def test_critical_labels_do_not_overlap() -> None:
    fig = plots.fundamental_diagram(4, 2, D, quantity="speed", resolution=50)
    (ax,) = fig.axes
    fig.canvas.draw()
    boxes = [t.get_window_extent() for t in ax.texts if _gid(t).startswith("critical-label")]
    assert len(boxes) == 3
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:]:
            assert not a.overlaps(b)


def test_fundamental_diagram_curve_is_theorem_one() -> None:
    fig = plots.fundamental_diagram(3, 2, D, quantity="flux", resolution=20)
    (curve,) = [ln for ln in fig.axes[0].lines if _gid(ln) == "theorem-curve"]
    for x, y in zip(np.asarray(curve.get_xdata()), np.asarray(curve.get_ydata()), strict=True):
        rho = F(x).limit_denominator(1000)
        assert y == pytest.approx(float(rho * mean_speed(rho, 3, 2, D)))


def test_fundamental_diagram_draws_into_a_given_axes() -> None:
    fig = Figure()
    ax = fig.add_subplot()
    assert plots.fundamental_diagram(3, 0, D, quantity="flux", ax=ax, resolution=20) is fig
    assert "flux" in ax.get_ylabel()
    with pytest.raises(ModelError, match="quantity='speed' or 'flux'"):
        plots.fundamental_diagram(3, 0, D, quantity="both", ax=ax)


def test_fundamental_diagram_rejects_points_of_other_parameters() -> None:
    point = RingPoint(Ring.uniform(10, 1, vmax=2, t_wait=0), 2, F(1), "orbit")
    with pytest.raises(ModelError, match="cannot be drawn in the diagram of V_max = 3"):
        plots.fundamental_diagram(3, 0, D, [point], resolution=20)
    fi = RingPoint(Ring.uniform(10, 1, vmax=3, t_wait=0, rule="fi"), 2, F(1), "orbit")
    with pytest.raises(ModelError, match=r"rule fi cannot be drawn in the diagram of .* rule tollbooth"):
        plots.fundamental_diagram(3, 0, D, [fi], resolution=20)
    with pytest.raises(ModelError, match="unknown rule 'nagel'"):
        plots.fundamental_diagram(3, 0, D, rule="nagel")
    with pytest.raises(ModelError, match="booth density must be 1/L"):
        plots.fundamental_diagram(3, 0, F(3, 10))


def test_figure1_has_the_three_cases_with_ring_points() -> None:
    fig = plots.figure1(sites=(10,), sample_sites=(20,), samples=1, resolution=100)
    assert len(fig.axes) == 3
    titles = [ax.get_title(loc="left") for ax in fig.axes]
    assert [t[:3] for t in titles] == ["(a)", "(b)", "(c)"]
    assert r"$t_{\rm wait} = 2$" in titles[2] and r"$V_{\max} = 4$" in titles[2]
    for ax in fig.axes:
        assert {"points:attractor:10", "points:ensemble:10", "points:orbit:20"} <= _gids(ax)
        assert "disagreeing" not in _gids(ax)  # Theorem 1 holds on these rings
        assert len(_offsets(ax, "points:ensemble:10")) == 10
    (legend,) = fig.legends
    labels = [t.get_text() for t in legend.get_texts()]
    assert labels == ["Theorem 1", r"limit $\rho \to 1$", r"jam at $\rho = 1$", "attractor (exhaustive)",
                      "mean over $S(N, n)$", "attractor = mean", "random-state attractor", "$N = 10$", "$N = 20$"]
    (inset,) = fig.axes[2].child_axes  # panel (c) magnifies its three transitions
    assert _gid(inset) == "zoom"
    assert list(inset.get_xticks()) == [0.125, 0.15, 0.2]
    assert {"theorem-curve", "points:attractor:10", "zoom-critical:rho_c2"} <= _gids(inset)
    assert not fig.axes[0].child_axes and not fig.axes[1].child_axes
    assert legend.get_title().get_text() == ("exact ring points equal to Theorem 1: (a) 40 of 40, (b) 40 of 40, "
                                             "(c) 40 of 40")  # 10 attractors + 10 means + 20 sampled each


# --- space-time, cascade, basins -----------------------------------------------------------------


def test_spacetime_marks_cars_booths_and_cycle_start() -> None:
    ring = Ring.uniform(12, 2, vmax=3, t_wait=2)
    orbit = analyze_orbit(ring, parse_state(ring, "[0]01110[1:1]00101"))
    fig = plots.spacetime(orbit, periods=2)
    ax = fig.axes[0]
    cars = _collection(ax, "cars")
    rows = orbit.transient + 2 * orbit.period
    assert len(_offsets(ax, "cars")) == 6 * rows
    s, expected = orbit.initial, list[int]()
    for _ in range(rows):
        expected.extend(step(ring, s).speeds)
        s = step(ring, s).state
    bar = fig.axes[1]
    assert bar.get_gid() == "speed-bar"
    used = [int(t.get_text()) for t in bar.get_xticklabels()]
    assert used == sorted(set(expected)) == [0, 1, 3]  # no swatch for speed 2, which no car moves
    assert [used[int(i)] for i in np.asarray(cars.get_array())] == expected
    assert [to_hex(cars.get_cmap()(i)) for i in range(len(used))] == [speed_colour(v, 3) for v in used]
    assert {"booth:0", "booth:6", "cycle-start"} <= _gids(ax)
    (cycle,) = [ln for ln in ax.lines if _gid(ln) == "cycle-start"]
    assert np.asarray(cycle.get_ydata())[0] == orbit.transient - 0.5
    waits = [t for t in ax.texts if _gid(t) == "wait"]
    assert waits and {t.get_text() for t in waits} <= {"1", "2"}


def test_spacetime_rejects_zero_periods() -> None:
    ring = Ring(10, (7,), vmax=2, t_wait=0)
    orbit = analyze_orbit(ring, parse_state(ring, "1100101[1]00"))
    with pytest.raises(ModelError, match="periods must be at least 1"):
        plots.spacetime(orbit, periods=0)
    with pytest.raises(ModelError, match="8 timesteps × 10 sites, more than 50 cells"):
        plots.spacetime(orbit, max_cells=50)


def test_image_cascade_one_line_per_car_count() -> None:
    ring = Ring.uniform(8, 2, vmax=2, t_wait=1)
    spaces = [analyze_state_space(ring, n) for n in (2, 4, 6)]
    fig = plots.image_cascade(spaces)
    ax = fig.axes[0]
    assert ax.get_yscale() == "log"
    for space in spaces:
        (line,) = [ln for ln in ax.lines if _gid(ln) == f"cascade:8:{space.cars}"]
        assert list(np.asarray(line.get_ydata())) == list(space.image_sizes)
        assert np.asarray(line.get_ydata())[-1] == space.recurrent
    with pytest.raises(ModelError, match="at least one state space"):
        plots.image_cascade([])


def test_basins_marks_cycles_trees_and_garden_of_eden() -> None:
    ring = Ring.uniform(6, 1, vmax=2, t_wait=1)
    space = analyze_state_space(ring, 3)
    fig = plots.basins(ring, 3)
    ax = fig.axes[0]
    recurrent = len(_offsets(ax, "nodes:recurrent"))
    garden = len(_offsets(ax, "nodes:garden"))
    transient = len(_offsets(ax, "nodes:transient"))
    assert (recurrent, garden) == (space.recurrent, space.garden_of_eden)
    assert recurrent + garden + transient == space.size
    captions = [t for t in _texts(ax) if t.startswith("attractor ")]
    assert len(captions) == len(space.attractors)


def test_basins_of_one_attractor_and_size_limit() -> None:
    ring = Ring.uniform(6, 1, vmax=2, t_wait=1)
    space = analyze_state_space(ring, 2)
    fig = plots.basins(ring, 2, part=0, labels=True)
    nodes = sum(len(_offsets(fig.axes[0], f"nodes:{k}")) for k in ("recurrent", "garden", "transient")
                if f"nodes:{k}" in _gids(fig.axes[0]))
    assert nodes == space.attractors[0].basin_size
    with pytest.raises(ModelError, match="too many to draw"):
        plots.basins(Ring.uniform(12, 2, vmax=3, t_wait=2), 6)


# --- CLI -----------------------------------------------------------------------------------------

MAGIC = {"png": b"\x89PNG\r\n\x1a\n", "pdf": b"%PDF-", "svg": b"<?xml"}
RING = ["--sites", "12", "--booths", "2", "--vmax", "3", "--t-wait", "2"]


@pytest.mark.parametrize("fmt", ["png", "svg", "pdf"])
def test_cli_writes_the_format_of_the_extension(
    fmt: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / f"st.{fmt}"
    argv = ["plot", "spacetime", *RING, "--state", "[0]01110[1:1]00101", "-o", str(out)]
    assert main(argv) == 0
    data = out.read_bytes()
    assert data.startswith(MAGIC[fmt])
    if fmt == "svg":
        assert b"<svg" in data[:2000]
    assert capsys.readouterr().out.strip() == f"wrote {out}"


@pytest.fixture
def drawn(monkeypatch: pytest.MonkeyPatch) -> list[Figure]:
    """The figures the command line saves, in the order it saves them."""
    saved: list[Figure] = []
    original = Figure.savefig

    def spy(self: Figure, *args: object, **kwargs: object) -> None:
        saved.append(self)
        original(self, *args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(Figure, "savefig", spy)
    return saved


def test_cli_fig1_writes_three_panels(tmp_path: Path, drawn: list[Figure]) -> None:
    out = tmp_path / "fig1.png"
    assert main(["plot", "fig1", "--sites", "10", "--sample-sites", "", "-o", str(out)]) == 0
    assert out.read_bytes().startswith(MAGIC["png"])
    (fig,) = drawn
    assert [ax.get_title(loc="left")[:3] for ax in fig.axes] == ["(a)", "(b)", "(c)"]


@pytest.mark.parametrize(
    "argv",
    [
        ["plot", "diagram", "--vmax", "4", "--t-wait", "2", "--booth-density", "1/10",
         "--sites", "10", "--sample-sites", "20", "--samples", "1"],
        ["plot", "cascade", "--sites", "6", "--booths", "1", "--vmax", "2", "--t-wait", "1"],
        ["plot", "basins", "--sites", "6", "--booths", "1", "--vmax", "2", "--t-wait", "1",
         "--cars", "3", "--part", "recurrent"],
        ["plot", "basins", "--sites", "5", "--booths", "1", "--vmax", "2", "--t-wait", "1",
         "--cars", "2", "--part", "0", "--no-labels"],
    ],
)
def test_cli_other_figures(argv: list[str], tmp_path: Path) -> None:
    out = tmp_path / "figure.png"
    assert main([*argv, "-o", str(out)]) == 0
    assert out.read_bytes().startswith(MAGIC["png"])


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["plot", "fig1", "-o", "fig1.jpg"], "end it in .png, .svg or .pdf"),
        (["plot", "fig1", "-o", "fig1"], "end it in .png, .svg or .pdf"),
        (["plot", "diagram", "--vmax", "3", "--t-wait", "0", "--booth-density", "1/10",
          "--sites", "15", "-o", "d.png"], "N must be a multiple of 10"),
        (["plot", "diagram", "--vmax", "3", "--t-wait", "0", "--booth-density", "x",
          "-o", "d.png"], "booth density must be a fraction"),
        (["plot", "spacetime", *RING, "--state", "[1]111", "-o", "s.png"], "the state has 4 sites"),
        (["plot", "spacetime", *RING, "--state", "[0]01110[1:1]00101", "--periods", "0",
          "-o", "s.png"], "periods must be at least 1"),
        (["plot", "basins", *RING, "--cars", "6", "-o", "b.png"], "too many to draw"),
        (["plot", "basins", "--sites", "5", "--booths", "1", "--vmax", "2", "--t-wait", "1",
          "--cars", "2", "--part", "7", "-o", "b.png"], "part must be"),
        (["plot", "fig1", "--samples", "0", "-o", "f.png"], "--samples must be at least 1"),
    ],
)
def test_cli_bad_input_is_one_line_exit_2(
    argv: list[str], message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err
    assert err.startswith("recurrence plot: error:") and err.count("\n") == 1
    assert not any(tmp_path.iterdir())


def test_cli_unwritable_output(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "missing" / "st.png"
    assert main(["plot", "spacetime", *RING, "--state", "[0]01110[1:1]00101", "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"recurrence plot: error: cannot write {out}") and err.count("\n") == 1


def test_cli_unknown_figure_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plot", "movie", "-o", "m.png"]) == 2
    assert "invalid choice" in capsys.readouterr().err


def test_cli_without_matplotlib_names_the_extra(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # makes `import matplotlib` fail
    monkeypatch.delitem(sys.modules, "recurrence.plots")
    monkeypatch.delattr(recurrence, "plots")
    assert main(["plot", "fig1", "-o", "fig1.png"]) == 2
    err = capsys.readouterr().err
    assert err == "recurrence plot: error: plotting needs matplotlib: pip install recurrence[plot]\n"


def test_importing_recurrence_does_not_import_matplotlib() -> None:
    code = ("import sys, recurrence, recurrence.cli, recurrence.exploration; "
            "sys.exit('matplotlib' in sys.modules)")
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0


def test_states_of_the_drawn_graph_parse_back() -> None:
    """Basin labels are text notation: a reader can copy one into `recurrence orbit --state`."""
    from recurrence.exploration import state_graph

    ring = Ring.uniform(5, 1, vmax=2, t_wait=1)
    for label in state_graph(ring, 2).nodes:
        assert isinstance(parse_state(ring, label), State)


def test_non_uniform_ring_points_are_named_and_flagged_at_low_density() -> None:
    """Booths at 0 and 5 of 20 sites: the same d_booth, but free flow is slower than the formula."""
    ring = Ring(20, (0, 5), vmax=3, t_wait=2)
    points = plots.ring_points(ring, [1, 3, 12])
    assert sorted({p.cars for p in plots.disagreeing(points)}) == [1]
    uniform = plots.ring_points(Ring.uniform(20, 2, vmax=3, t_wait=2), [1])
    fig = plots.fundamental_diagram(3, 2, D, points + uniform, quantity="speed", resolution=50)
    (ax,) = fig.axes
    assert {"points:attractor:20:0,5", "points:attractor:20"} <= _gids(ax)
    (legend,) = fig.legends
    labels = [t.get_text() for t in legend.get_texts()]
    assert labels[-2:] == ["$N = 20$", "$N = 20$, booths at [0, 5]"] and "differs from Theorem 1" in labels
    assert legend.get_title().get_text().startswith("2 of 8 exact ring points differ")
    assert _offsets(ax, "disagreeing") == [(0.05, float(F(20, 11)))] * 2  # attractor and ensemble


def test_readme_figure_is_committed() -> None:
    """docs/fig1.png, made by `recurrence plot fig1 -o docs/fig1.png`, is the README's figure."""
    from PIL import Image

    path = Path(__file__).resolve().parent.parent / "docs" / "fig1.png"
    assert path.read_bytes().startswith(MAGIC["png"])
    with Image.open(path) as image:
        assert image.size == (2250, 810)  # 15 x 5.4 inches at the CLI's 150 dpi


def test_cascade_and_diagram_refuse_the_whole_run_up_front(tmp_path: Path,
                                                           capsys: pytest.CaptureFixture[str]) -> None:
    out = str(tmp_path / "x.png")
    argv = ["plot", "cascade", "--sites", "24", "--booths", "2", "--vmax", "3", "--t-wait", "1", "-o", out,
            "--max-memory", "200M"]
    assert main(argv) == 2
    assert "the largest sector S(24, 12) has 6,054,958 states" in capsys.readouterr().err
    argv = ["plot", "diagram", "--vmax", "3", "--t-wait", "1", "--booth-density", "1/10",
            "--sample-sites", "1000000", "-o", out]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "each of 1,000,000 car counts" in err
    assert not (tmp_path / "x.png").exists()




# --- figures ready for a paper: sizes, fonts, legends, colours -------------------------------------

RING_12 = Ring.uniform(12, 2, vmax=3, t_wait=2)


def _builders() -> dict[str, Any]:
    from recurrence.points import ring_points

    points = ring_points(Ring.uniform(10, 1, vmax=4, t_wait=2)) + ring_points(Ring(20, (0, 5), 4, 2), [1, 2])
    orbit = analyze_orbit(RING_12, parse_state(RING_12, "[0]01110[1:1]00101"))
    spaces = [analyze_state_space(Ring.uniform(6, 1, vmax=2, t_wait=1), n) for n in (2, 3)]
    fi = ring_points(Ring.uniform(10, 1, vmax=4, t_wait=2, rule="fi"))
    return {
        "diagram-fi": lambda **kw: plots.fundamental_diagram(4, 2, D, fi, rule="fi", resolution=100, **kw),
        "cascade-2-5": lambda **kw: plots.image_cascade([analyze_state_space(Ring.uniform(10, 1, vmax=2, t_wait=1), n)
                                                         for n in (2, 3, 4, 5)], **kw),
        "basins-two": lambda **kw: plots.basins(Ring.uniform(6, 2, vmax=2, t_wait=1), 2, **kw),
        "fig1": lambda **kw: plots.figure1(sites=(10,), sample_sites=(20,), samples=1, resolution=100, **kw),
        "diagram-speed": lambda **kw: plots.fundamental_diagram(4, 2, D, points, quantity="speed",
                                                                resolution=100, **kw),
        "diagram-both": lambda **kw: plots.fundamental_diagram(4, 2, D, points, resolution=100, **kw),
        "spacetime": lambda **kw: plots.spacetime(orbit, periods=2, **kw),
        "cascade": lambda **kw: plots.image_cascade(spaces, **kw),
        "basins": lambda **kw: plots.basins(Ring.uniform(5, 1, vmax=2, t_wait=1), 2, **kw),
    }


def _drawn_texts(fig: Figure) -> list[Any]:
    """Every text matplotlib actually draws (tick labels outside the view limits are not)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.text import Text

    drawn: list[Text] = []
    original = Text.draw

    def record(self: Text, renderer: Any) -> None:
        if self.get_visible() and self.get_text().strip():
            drawn.append(self)
        original(self, renderer)

    Text.draw = record  # type: ignore[method-assign]
    try:
        FigureCanvasAgg(fig).draw()
    finally:
        Text.draw = original  # type: ignore[method-assign]
    return drawn


def _outside(fig: Figure, artist: Any) -> bool:
    box, page = artist.get_window_extent(), fig.bbox
    return bool(box.x0 < page.x0 - 1 or box.y0 < page.y0 - 1 or box.x1 > page.x1 + 1 or box.y1 > page.y1 + 1)


FIGURES = ["fig1", "diagram-speed", "diagram-both", "diagram-fi", "spacetime", "cascade", "cascade-2-5", "basins",
           "basins-two"]


@pytest.mark.parametrize("title", [AUTO, None])
@pytest.mark.parametrize("width", [None, 3.4, 7.0])
@pytest.mark.parametrize("name", FIGURES)
def test_no_text_or_legend_is_cut_off(name: str, width: float | None, title: str | None) -> None:
    """The legend of `plot diagram --quantity speed` used to run past the figure ("ttractor")."""
    fig = _builders()[name](width=width, title=title)
    texts = _drawn_texts(fig)
    assert texts and not [t.get_text() for t in texts if _outside(fig, t)]
    assert not [lg for lg in fig.legends + [a.get_legend() for a in fig.axes if a.get_legend()] if _outside(fig, lg)]
    if width is not None:
        assert fig.get_size_inches()[0] == pytest.approx(width)
        assert min(t.get_fontsize() for t in texts) >= 7  # at print size: the figure is drawn at its width


@pytest.mark.parametrize("name", ["fig1", "diagram-speed", "spacetime", "cascade", "basins"])
def test_no_title_leaves_the_title_out(name: str) -> None:
    with_title, without = _builders()[name](), _builders()[name](title=None)
    headings = [t.get_text() for t in _drawn_texts(with_title)]
    remaining = {t.get_text() for t in _drawn_texts(without)}
    title = with_title.get_suptitle() or with_title.axes[0].get_title()
    assert title in headings and title not in remaining
    assert not without.get_suptitle()
    if name == "fig1":  # the panel letters stay
        assert [ax.get_title(loc="left")[:3] for ax in without.axes] == ["(a)", "(b)", "(c)"]


def test_fig1_printed_two_columns_wide_is_a_row_of_three_panels_and_one_column_a_stack() -> None:
    wide, narrow = (_builders()["fig1"](width=w) for w in (7.0, 3.4))
    _drawn_texts(wide), _drawn_texts(narrow)
    assert len({round(ax.get_position().y0, 3) for ax in wide.axes[:3]}) == 1
    assert len({round(ax.get_position().x0, 3) for ax in narrow.axes[:3]}) == 1


def test_legend_entries_look_like_what_is_drawn() -> None:
    """A dot inside a diamond in the legend wherever an attractor equals the ensemble mean."""
    from matplotlib.lines import Line2D

    fig = _builders()["diagram-speed"]()
    (legend,) = fig.legends
    handles = dict(zip([t.get_text() for t in legend.get_texts()], legend.legend_handles, strict=True))
    ax = fig.axes[0]
    dot, diamond = _collection(ax, "points:attractor:10"), _collection(ax, "points:ensemble:10")
    assert isinstance(handles["attractor (exhaustive)"], Line2D)
    assert handles["attractor (exhaustive)"].get_marker() == "o"
    assert handles["mean over $S(N, n)$"].get_marker() == "D"  # type: ignore[union-attr]
    assert "attractor = mean" in handles
    both = set(_offsets(ax, "points:attractor:10")) & set(_offsets(ax, "points:ensemble:10"))
    assert both  # there are such points: the entry names what is drawn
    assert dot.get_sizes()[0] * 3 == pytest.approx(diamond.get_sizes()[0])


def test_one_colour_per_ring_size_across_figures() -> None:
    from recurrence.plots.style import ring_colour
    from recurrence.points import ring_points

    ten = Ring.uniform(10, 1, vmax=4, t_wait=2)
    alone = plots.fundamental_diagram(4, 2, D, ring_points(ten, [2]), quantity="speed", resolution=50)
    among = plots.fundamental_diagram(4, 2, D, ring_points(Ring.uniform(30, 3, 4, 2), [6])
                                      + ring_points(ten, [2]), quantity="speed", resolution=50)
    fig1 = _builders()["fig1"]()
    colours = {to_hex(_collection(f.axes[0], "points:attractor:10").get_facecolors()[0]) for f in (alone, among, fig1)}
    assert colours == {ring_colour(ten).lower()}


def _speed_colours(fig: Figure) -> dict[int, str]:
    """Speed → colour of the cars of a space-time diagram, read from its colour bar and colour map."""
    cmap = _collection(fig.axes[0], "cars").get_cmap()
    return {int(t.get_text()): to_hex(cmap(i)) for i, t in enumerate(fig.axes[1].get_xticklabels())}


def test_speed_colours_do_not_change_with_vmax() -> None:
    fast = Ring.uniform(12, 2, vmax=4, t_wait=2)  # categorical colours up to V_max = 4
    small, large = (_speed_colours(plots.spacetime(analyze_orbit(r, parse_state(r, "[0]01110[1:1]00101"))))
                    for r in (RING_12, fast))
    assert small == {v: speed_colour(v, 3) for v in (0, 1, 3)}  # the speeds this orbit uses
    assert large == {v: speed_colour(v, 4) for v in (0, 1, 3, 4)}
    assert {v: large[v] for v in small} == small


def test_cli_width_preset_and_no_title(tmp_path: Path, drawn: list[Figure]) -> None:
    base = ["plot", "spacetime", *RING, "--state", "[0]01110[1:1]00101"]
    for extra, width in ((["--width", "17.78cm"], 7.0), (["--preset", "one-column"], 3.4), ([], None)):
        assert main([*base, *extra, "--no-title", "-o", str(tmp_path / "s.png")]) == 0
        fig = drawn[-1]
        assert width is None or fig.get_size_inches()[0] == pytest.approx(width)
        assert not fig.axes[0].get_title()


@pytest.mark.parametrize(("argv", "message"), [
    (["--width", "7"], "a width needs a unit"),
    (["--width", "1in"], "between 2 and 30 inches"),
    (["--preset", "a4"], "a width needs a unit"),
    (["--width", "7in", "--preset", "one-column"], "not allowed with argument"),
])
def test_cli_bad_width_is_one_line(argv: list[str], message: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plot", "spacetime", *RING, "--state", "[0]01110[1:1]00101", *argv, "-o", "s.png"]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def _title_words(fig: Figure) -> str:
    return " ".join((fig.get_suptitle() or fig.axes[0].get_title()).split())


def test_titles_name_per_booth_waits_and_the_rule() -> None:
    """Booth 0 waits 2 and booth 6 waits 1 (given as sites 6,0 with waits 1,2); the rule is fi."""
    ring = Ring(12, (6, 0), vmax=2, t_wait=(1, 2), rule="fi")
    figures = [plots.spacetime(analyze_orbit(ring, parse_state(ring, "[1:2]00000[1:1]00000"))),
               plots.image_cascade([analyze_state_space(ring, 2)])]
    small = Ring(6, (3, 0), vmax=2, t_wait=(1, 0), rule="fi")
    figures.append(plots.basins(small, 2))
    for fig, waits in zip(figures, ["[2, 1]", "[2, 1]", "[0, 1]"], strict=True):
        title = _title_words(fig)
        assert f"= {waits}" in title and "rule fi" in title, title


@pytest.mark.parametrize("width", [None, 3.4, 7.0])
def test_cascade_legend_hides_no_point(width: float | None) -> None:
    """At one column the legend of nine car counts was drawn over the lines it names."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    ring = Ring(10, (6, 0), vmax=2, t_wait=(1, 2))
    fig = plots.image_cascade([analyze_state_space(ring, n) for n in range(1, 10)], width=width)
    FigureCanvasAgg(fig).draw()
    legends = fig.legends + [a.get_legend() for a in fig.axes if a.get_legend()]
    assert len(legends) == 1
    box = legends[0].get_window_extent()
    ax = fig.axes[0]
    points = np.concatenate([ax.transData.transform(np.asarray(line.get_xydata())) for line in ax.lines])
    assert not [p for p in points if box.x0 <= p[0] <= box.x1 and box.y0 <= p[1] <= box.y1]
    assert not _outside(fig, legends[0])


@pytest.mark.parametrize("width", [None, 3.4, 7.0])
def test_basins_graph_fills_its_axes(width: float | None) -> None:
    """The axes spanned the packed discs, not the drawn tree: a third of the figure stayed empty."""
    fig = plots.basins(Ring(6, (3, 0), vmax=2, t_wait=(1, 0)), 2, width=width)
    ax = fig.axes[0]
    points = np.concatenate([np.asarray(c.get_offsets()) for c in ax.collections])
    low, high = points.min(axis=0), points.max(axis=0)
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    assert x0 <= low[0] and high[0] <= x1 and y0 <= low[1] and high[1] <= y1
    assert (high[1] - low[1]) / (y1 - y0) > 0.7


def _label_boxes(fig: Figure) -> list[Any]:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig).draw()
    return [t.get_window_extent() for t in fig.axes[0].texts if _gid(t) == "state-label"]


@pytest.mark.parametrize("width", [None, 3.4, 7.0])
def test_basins_state_labels_do_not_overlap(width: float | None) -> None:
    """At one column the labels of this graph ran into each other; by default only labels that fit are drawn."""
    ring = Ring(6, (3, 0), vmax=2, t_wait=(1, 0))
    boxes = _label_boxes(plots.basins(ring, 2, width=width))
    assert not [(a, b) for i, a in enumerate(boxes) for b in boxes[i + 1:] if a.overlaps(b)]
    assert len(_label_boxes(plots.basins(ring, 2, width=width, labels=True))) == 20  # asked for: always drawn


# --- figures that stand alone: without a title, every parameter and every marker explained -------------

_SHAPES = ("o", "s", "D", "^", "v", "*", "P", "X")


def _shape(path: Any) -> str:
    """The marker name of a scatter's path."""
    from matplotlib.markers import MarkerStyle

    for name in _SHAPES:
        style = MarkerStyle(name)
        ref = style.get_path().transformed(style.get_transform())
        if ref.vertices.shape == path.vertices.shape and np.allclose(ref.vertices, path.vertices):
            return name
    return "?"


def _fill(rgba: Any) -> str:
    if rgba is None or (not isinstance(rgba, str) and len(rgba) == 4 and rgba[3] == 0):
        return "none"
    if isinstance(rgba, str) and rgba.lower() == "none":
        return "none"
    return "white" if to_hex(rgba) == "#ffffff" else "solid"


def _marker_of(artist: Any) -> tuple[str, str, set[str]] | None:
    """``(shape, fill, colours)`` of a marker artist (a scatter or a line with markers), else ``None``."""
    from matplotlib.lines import Line2D

    if isinstance(artist, PathCollection):
        if not len(artist.get_offsets()) or not artist.get_paths():
            return None
        face, edge = artist.get_facecolors(), artist.get_edgecolors()
        fill = _fill(face[0] if len(face) else None)
        colours = {to_hex(c) for c in (face if fill == "solid" else edge)}
        return _shape(artist.get_paths()[0]), fill, colours
    if isinstance(artist, Line2D) and artist.get_marker() not in (None, "None", "", " ", "none"):
        fill = _fill(artist.get_markerfacecolor())
        colour = artist.get_markerfacecolor() if fill == "solid" else artist.get_markeredgecolor()
        return str(artist.get_marker()), fill, {to_hex(colour)}
    return None


def _drawn_axes(fig: Figure) -> list[Axes]:
    return [a for ax in fig.axes for a in (ax, *ax.child_axes)]


def _legend_problems(fig: Figure) -> list[str]:
    """What the legends of ``fig`` leave unexplained, or show without its being drawn: every marker's shape
    and fill, every marker's colour (colour-mapped markers need a colour bar), every legend handle."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    _drawn_texts(fig)  # draws: colour-mapped markers get their colours
    legends = fig.legends + [ax.get_legend() for ax in _drawn_axes(fig) if ax.get_legend()]
    shown: set[tuple[str, str]] = set()
    colours: set[str] = set()
    lines: set[tuple[str, str]] = set()
    patches: list[str] = []
    for lg in legends:
        assert len(lg.legend_handles) == len(lg.get_texts())
        for h in lg.legend_handles:
            marker = _marker_of(h)
            if marker is not None:
                shown.add(marker[:2])
                colours |= marker[2] | ({to_hex(h.get_markeredgecolor())} if isinstance(h, Line2D) else set())
            elif isinstance(h, Line2D):
                lines.add((to_hex(h.get_color()), str(h.get_linestyle())))
                colours.add(to_hex(h.get_color()))
            elif isinstance(h, Patch):
                patches.append(to_hex(h.get_facecolor()))
                colours.add(to_hex(h.get_facecolor()))
    problems, drawn, drawn_colours = [], set(), set()
    for ax in _drawn_axes(fig):
        for artist in [*ax.collections, *ax.lines]:
            marker = _marker_of(artist)
            if marker is None or not artist.get_visible():
                continue
            drawn_colours |= marker[2]
            if isinstance(artist, PathCollection) and artist.get_array() is not None:
                if artist.colorbar is None:
                    problems.append(f"{_gid(artist)}: colour-mapped without a colour bar")
                continue
            drawn.add(marker[:2])
            if marker[:2] not in shown:
                problems.append(f"{_gid(artist)}: marker {marker[:2]} not in the legend")
            if not marker[2] <= colours:
                problems.append(f"{_gid(artist)}: colours {sorted(marker[2] - colours)} not in the legend")
        drawn_colours |= {to_hex(p.get_facecolor()) for p in ax.patches}
        drawn_lines = {(to_hex(ln.get_color()), str(ln.get_linestyle())) for ln in ax.lines}
        lines -= drawn_lines
    problems += [f"the legend shows marker {m}, which is not drawn" for m in sorted(shown - drawn)]
    problems += [f"the legend shows line {ln}, which is not drawn" for ln in sorted(lines)]
    problems += [f"the legend shows colour {c}, which is not drawn" for c in patches if c not in drawn_colours]
    return problems


_PARAMETERS = (r"V_{\max} = ", r"t_{\rm wait} = ", ("d_{\\rm booth} = ", "booths at"), ("the paper's rule", "rule fi"))


def _text_problems(fig: Figure) -> list[str]:
    """The parameters missing from the drawn text of ``fig``, and plain text where mathtext belongs."""
    import re

    texts = [" ".join(t.get_text().split()) for t in _drawn_texts(fig)]  # wrapped lines joined
    every = " ".join(texts)
    problems = [f"no {p}" for p in _PARAMETERS if not any(q in every for q in ((p,) if isinstance(p, str) else p))]
    for text in texts:
        plain = re.sub(r"\$[^$]*\$", "", text)
        if re.search(r"V_max|t_wait|d_booth|\(s\)|\b[NnV] = |\brho\b", plain):
            problems.append(f"plain text where mathtext belongs: {text!r}")
    return problems


@pytest.mark.parametrize("width", [3.4, 7.0])
@pytest.mark.parametrize("name", FIGURES)
def test_without_a_title_every_figure_explains_itself(name: str, width: float) -> None:
    fig = _builders()[name](width=width, title=None)
    assert not _legend_problems(fig)
    assert not _text_problems(fig)


def test_the_stand_alone_checks_catch_a_broken_figure() -> None:
    """A marker drawn without a legend entry, a legend entry of nothing drawn, a figure without its
    parameters, plain text where mathtext belongs: each is found."""
    fig = _builders()["spacetime"](width=7.0, title=None)
    fig.axes[0].scatter([1.0], [1.0], marker="^", color="#123456", gid="stray")
    assert _legend_problems(fig) == ["stray: marker ('^', 'solid') not in the legend",
                                     "stray: colours ['#123456'] not in the legend"]
    fig = _builders()["cascade"](width=7.0, title=None)
    next(ln for ln in fig.axes[0].lines if _gid(ln) == "cascade:6:2").set_marker("D")  # its legend shows "o"
    assert _legend_problems(fig) == ["cascade:6:2: marker ('D', 'solid') not in the legend",
                                     "the legend shows marker ('o', 'solid'), which is not drawn"]
    fig = _builders()["basins"](width=7.0, title=None)
    fig.legends[0].set_title("")
    fig.axes[0].set_title("V_max = 2, 1 attractor(s)")
    assert _text_problems(fig) == [*(f"no {p}" for p in _PARAMETERS),
                                   "plain text where mathtext belongs: 'V_max = 2, 1 attractor(s)'"]


def test_the_jam_and_the_limit_at_density_one_are_in_the_legend() -> None:
    fig = _builders()["diagram-speed"](title=None)
    (legend,) = fig.legends
    handles = dict(zip([t.get_text() for t in legend.get_texts()], legend.legend_handles, strict=True))
    limit, jam = handles[r"limit $\rho \to 1$"], handles[r"jam at $\rho = 1$"]
    drawn = {_gid(ln): ln for ln in fig.axes[0].lines}
    for handle, gid in ((limit, "theorem-limit"), (jam, "theorem-jam")):
        assert _marker_of(handle) == _marker_of(drawn[gid])
    assert _marker_of(limit) != _marker_of(jam)
    assert legend.get_title().get_text().startswith(r"$V_{\max} = 4$, $t_{\rm wait} = 2$, $d_{\rm booth} = 1/10$ "
                                                    "(a booth every 10 sites), the paper's rule\n")


@pytest.mark.parametrize("width", [None, 3.4])
def test_a_rule_without_a_formula_is_drawn_as_points_only(width: float | None) -> None:
    fig = _builders()["diagram-fi"](width=width, title=None)
    for ax in fig.axes:
        assert not [g for g in _gids(ax) if g.startswith(("theorem", "critical"))]
        assert len(_offsets(ax, "points:ensemble:10")) == 10
    (legend,) = fig.legends
    labels = [t.get_text() for t in legend.get_texts()]
    assert "Theorem 1" not in labels and not [x for x in labels if "rho" in x]
    assert "rule fi has no Theorem 1 formula" in legend.get_title().get_text()
    assert "rule fi" in _title_words(_builders()["diagram-fi"]())


@pytest.mark.parametrize("width", [3.4, 7.0])
def test_spacetime_fills_the_width_with_square_cells(width: float) -> None:
    """At 7 in it was a small square with wide margins under a full-width colour bar."""
    fig = _builders()["spacetime"](width=width, title=None)
    _drawn_texts(fig)
    ax = fig.axes[0]
    w, h = fig.get_size_inches()
    box = ax.get_position()
    assert box.width > (0.7 if width > 5 else 0.6)
    rows = RING_12_ROWS
    assert box.width * w / 12 == pytest.approx(box.height * h / rows, rel=0.02)  # square cells
    bar = fig.axes[1].get_position()
    assert bar.width * w <= 0.55 * 3  # three speeds drawn, about half an inch each, not the full width
    (legend,) = fig.legends
    labels = [t.get_text() for t in legend.get_texts()]
    assert labels == ["booth column", "digit: timesteps the car still waits at its booth"]


RING_12_ROWS = 8
"""The rows of :data:`RING_12`'s orbit from ``[0]01110[1:1]00101`` over two periods (``μ = 2``, ``λ = 3``)."""


def test_cascade_lines_differ_in_colour_marker_and_dashes() -> None:
    """Nine viridis lines for n = 2..5 were nearly one colour."""
    fig = _builders()["cascade-2-5"](width=3.4, title=None)
    lines = [ln for ln in fig.axes[0].lines if _gid(ln).startswith("cascade:")]
    looks = [(ln.get_color(), ln.get_marker(), ln.get_linestyle()) for ln in lines]
    assert len(looks) == 4
    for part in range(3):
        assert len({look[part] for look in looks}) == 4
    from recurrence.plots.cascade import line_look

    assert len({line_look(i) for i in range(28)}) == 28


@pytest.mark.parametrize("width", [3.4, 7.0])
def test_basins_leave_no_empty_band(width: float) -> None:
    """The graph at equal aspect as wide as the layout allows: no band above, below or beside it."""
    fig = _builders()["basins-two"](width=width, title=None)
    _drawn_texts(fig)
    ax = fig.axes[0]
    w, h = fig.get_size_inches()
    box = ax.get_position()
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    assert (box.height * h) / (box.width * w) == pytest.approx((y1 - y0) / (x1 - x0), rel=0.03)
    assert box.width * w > 0.55 * width


def test_one_column_fig1_legend_is_not_a_quarter_of_the_figure() -> None:
    fig = _builders()["fig1"](width=3.4, title=None)
    _drawn_texts(fig)
    (legend,) = fig.legends
    assert legend.get_window_extent().height < 0.2 * fig.bbox.height
    assert len({round(t.get_window_extent().x0) for t in legend.get_texts()}) == 2  # in two columns


def test_cli_diagram_of_another_rule(tmp_path: Path, drawn: list[Figure]) -> None:
    out = tmp_path / "fi.png"
    argv = ["plot", "diagram", "--vmax", "3", "--t-wait", "1", "--booth-density", "1/5", "--rule", "fi",
            "--sites", "5", "--quantity", "speed", "--no-title", "--quiet", "-o", str(out)]
    assert main(argv) == 0 and out.exists()
    (ax,) = drawn[-1].axes
    assert "theorem-curve" not in _gids(ax)
    expected = plots.ring_points(Ring.uniform(5, 1, vmax=3, t_wait=1, rule="fi"))
    assert sorted(_offsets(ax, "points:ensemble:5")) == sorted(
        (float(p.density), float(p.mean_speed)) for p in expected if p.kind == "ensemble")
