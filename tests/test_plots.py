"""Tests of recurrence.plots and ``recurrence plot``: the artists each figure must show, exactly placed."""

from __future__ import annotations

import random
import subprocess
import sys
from collections import Counter
from fractions import Fraction
from pathlib import Path

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.axes._base import _AxesBase
from matplotlib.collections import PathCollection
from matplotlib.figure import Figure

import recurrence
from recurrence import plots
from recurrence.cli import main
from recurrence.model import ModelError, Ring, State, parse_state, step
from recurrence.orbits import analyze_orbit
from recurrence.plots import RingPoint
from recurrence.statespace import analyze_state_space, state_space_size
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


# --- ring points ---------------------------------------------------------------------------------


def test_ring_point_compares_exactly_with_theorem() -> None:
    ring = Ring.uniform(10, 1, vmax=3, t_wait=0)
    exact = mean_speed(F(4, 10), 3, 0, D)
    assert RingPoint(ring, 4, exact, "attractor").agrees is True
    off_by_tiny = exact + F(1, 10**12)
    assert RingPoint(ring, 4, off_by_tiny, "attractor").agrees is False
    assert RingPoint(Ring(15, (0, 4), 3, 0), 4, F(1), "orbit").theorem is None  # d = 2/15
    nonuniform = RingPoint(Ring(20, (0, 3), 3, 0), 4, F(1), "orbit")
    assert nonuniform.theorem == mean_speed(F(1, 5), 3, 0, D)  # the uniform formula at d = 1/10


def test_state_space_points_cover_every_attractor_and_the_ensemble() -> None:
    ring = Ring.uniform(12, 2, vmax=3, t_wait=2)
    space = analyze_state_space(ring, 6)
    points = plots.state_space_points(space)
    attractors = [p for p in points if p.kind == "attractor"]
    assert {p.mean_speed for p in attractors} == {a.mean_speed for a in space.attractors}
    assert sum(p.weight for p in attractors) == space.size
    (ensemble,) = [p for p in points if p.kind == "ensemble"]
    assert ensemble.mean_speed == space.ensemble_mean_speed == F(2, 3)


def test_random_state_is_uniform_over_the_state_space() -> None:
    ring = Ring(4, (0,), vmax=1, t_wait=2)
    size = state_space_size(ring, 2)  # 3 placements with the booth car x 3 waits + 3 without
    assert size == 12
    rng = random.Random(5)
    counts = Counter(plots.random_state(ring, 2, rng) for _ in range(3000))
    assert len(counts) == size
    assert all(170 <= c <= 330 for c in counts.values()), counts  # 250 expected each


def test_random_state_rejects_too_many_cars() -> None:
    with pytest.raises(ModelError, match="cannot place 5 cars"):
        plots.random_state(Ring(4, (0,), 1, 0), 5, random.Random(0))


def test_orbit_points_weigh_repeated_attractors() -> None:
    ring = Ring.uniform(12, 2, vmax=3, t_wait=2)
    orbit = analyze_orbit(ring, parse_state(ring, "[0]01110[1:1]00101"))
    (point,) = plots.orbit_points([orbit, orbit, orbit])
    assert (point.cars, point.mean_speed, point.kind, point.weight) == (6, F(2, 3), "orbit", 3)


def test_ring_points_exhaustive_or_sampled_by_size() -> None:
    ring = Ring.uniform(10, 1, vmax=4, t_wait=2)
    exhaustive = plots.ring_points(ring, [3])
    assert {p.kind for p in exhaustive} == {"attractor", "ensemble"}
    sampled = plots.ring_points(ring, [3], max_states=10, samples=2)
    assert {p.kind for p in sampled} == {"orbit"}
    assert all(p.agrees for p in exhaustive + sampled)


def test_uniform_ring_needs_a_multiple_of_the_spacing() -> None:
    assert plots.uniform_ring(30, D, 3, 2).booths == (0, 10, 20)
    with pytest.raises(ModelError, match="multiple of 10"):
        plots.uniform_ring(25, D, 3, 2)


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
    with pytest.raises(ModelError, match="cannot be drawn over the curve"):
        plots.fundamental_diagram(3, 0, D, [point], resolution=20)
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
    assert labels[0] == "Theorem 1" and "N = 10: every attractor" in labels
    (inset,) = fig.axes[2].child_axes  # panel (c) magnifies its three transitions
    assert _gid(inset) == "zoom"
    assert list(inset.get_xticks()) == [0.125, 0.15, 0.2]
    assert {"theorem-curve", "points:attractor:10", "zoom-critical:rho_c2"} <= _gids(inset)
    assert not fig.axes[0].child_axes and not fig.axes[1].child_axes
    for ax in fig.axes:
        (note,) = [t for t in ax.texts if _gid(t) == "agreement-note"]
        assert note.get_text() == "all 40 exact ring points equal Theorem 1"  # 10 + 10 + 20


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
    assert np.asarray(cars.get_array()).tolist() == expected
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


def test_cli_fig1_writes_three_panels(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    drawn: list[Figure] = []
    original = Figure.savefig

    def spy(self: Figure, *args: object, **kwargs: object) -> None:
        drawn.append(self)
        original(self, *args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(Figure, "savefig", spy)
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
    code = ("import sys, recurrence, recurrence.cli, recurrence.statespace; "
            "sys.exit('matplotlib' in sys.modules)")
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0


def test_states_of_the_drawn_graph_parse_back() -> None:
    """Basin labels are text notation: a reader can copy one into `recurrence orbit --state`."""
    from recurrence.statespace import state_graph

    ring = Ring.uniform(5, 1, vmax=2, t_wait=1)
    for label in state_graph(ring, 2).nodes:
        assert isinstance(parse_state(ring, label), State)


def test_sampled_points_equal_single_state_orbits() -> None:
    """The batched ensemble path gives the speeds that analyze_orbit gives state by state."""
    ring = Ring.uniform(20, 2, vmax=4, t_wait=2)
    points = plots.sampled_points(ring, [1, 3, 7], samples=3, seed=11)
    rng = random.Random(11)
    expected: Counter[tuple[int, Fraction]] = Counter()
    for n in (1, 3, 7):
        for _ in range(3):
            orbit = analyze_orbit(ring, plots.random_state(ring, n, rng))
            assert orbit.mean_speed is not None
            expected[(n, orbit.mean_speed)] += 1
    assert Counter({(p.cars, p.mean_speed): p.weight for p in points}) == expected


def test_ensemble_points_skip_nothing_closed() -> None:
    from recurrence.ensemble import states_ensemble

    ring = Ring.uniform(12, 2, vmax=3, t_wait=2)
    states = [parse_state(ring, "[0]01110[1:1]00101"), parse_state(ring, "[1]11111[0]00000")]
    (point,) = plots.ensemble_points([states_ensemble(ring, states)])
    assert (point.mean_speed, point.weight, point.kind) == (F(2, 3), 2, "orbit")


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
    assert "N = 20, booths at [0, 5]: every attractor" in labels
    assert legend.get_title().get_text().startswith("2 of 8 exact ring points differ")
    assert labels.index("N = 20: every attractor") < labels.index(
        "N = 20, booths at [0, 5]: every attractor")
    assert _offsets(ax, "disagreeing") == [(0.05, float(F(20, 11)))] * 2  # attractor and ensemble


@pytest.mark.parametrize(
    ("args", "message"),
    [((4, F(1), "curve"), "unknown point kind 'curve'"),
     ((0, F(1), "orbit"), "a point needs 1 to 10 cars, got 0"),
     ((4, 1.25, "orbit"), "mean_speed must be an exact Fraction, got 1.25")],
)
def test_ring_point_rejects_what_cannot_be_drawn_exactly(args: tuple[object, ...], message: str) -> None:
    with pytest.raises(ModelError, match=message):
        RingPoint(Ring.uniform(10, 1, vmax=3, t_wait=0), *args)  # type: ignore[arg-type]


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


def test_plan_ring_points_splits_by_the_exact_size() -> None:
    from recurrence.indexing import state_space_size

    ring = Ring.uniform(20, 2, vmax=3, t_wait=1)
    exhaustive, sampled = plots.plan_ring_points(ring, max_states=50_000)
    assert exhaustive == [n for n in range(1, 21) if state_space_size(ring, n) <= 50_000]
    assert sampled == [n for n in range(1, 21) if n not in exhaustive] and sampled
    with pytest.raises(ModelError, match="largest sector"):
        plots.plan_ring_points(ring, max_states=10**6, max_memory=2**20)


def test_random_state_of_a_very_large_ring() -> None:
    """Float weights would overflow here; the exact draw does not."""
    ring = Ring.uniform(10_000, 100, vmax=3, t_wait=1)
    s = plots.random_state(ring, 5000, random.Random(0))
    assert s.n_cars == 5000 and len(s.cells) == 10_000
