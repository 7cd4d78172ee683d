"""Tests of recurrence.plots.layout: the layout algorithms against naive twins, without matplotlib."""

from __future__ import annotations

import itertools
import math
from fractions import Fraction

import networkx as nx
import pytest
from hypothesis import given
from hypothesis import strategies as st

from recurrence.model import Ring
from recurrence.plots import layout
from recurrence.points import RingPoint

F = Fraction
intervals = st.lists(st.tuples(st.integers(0, 40), st.integers(1, 15)), min_size=0, max_size=7)


def _fewest_rows(starts: list[int], widths: list[int], gap: int) -> int:
    """The fewest rows by trying every assignment (the naive twin of label_rows)."""
    n = len(starts)
    for k in range(1, n + 1):
        for rows in itertools.product(range(k), repeat=n):
            if all(rows[i] != rows[j] or starts[j] > starts[i] + widths[i] + gap or
                   starts[i] > starts[j] + widths[j] + gap for i in range(n) for j in range(i + 1, n)):
                return k
    return 0


@given(intervals, st.integers(0, 3))
def test_label_rows_never_overlap_and_use_the_fewest_rows(labels: list[tuple[int, int]], gap: int) -> None:
    starts, widths = [s for s, _ in labels], [w for _, w in labels]
    rows = layout.label_rows(starts, widths, gap)
    for i, j in itertools.combinations(range(len(labels)), 2):
        if rows[i] == rows[j]:
            a, b = sorted((i, j), key=lambda k: starts[k])
            assert starts[b] > starts[a] + widths[a] + gap
    assert (max(rows) + 1 if rows else 0) == _fewest_rows(starts, widths, gap)


def _legend_width(widths: list[float], ncol: int, handle: float, spacing: float) -> float:
    rows = math.ceil(len(widths) / ncol)
    columns = [widths[c * rows:(c + 1) * rows] for c in range(ncol)]
    return sum(max(c) + handle for c in columns if c) + spacing * (sum(1 for c in columns if c) - 1)


@given(st.lists(st.floats(5, 200), min_size=1, max_size=12), st.floats(50, 600))
def test_legend_columns_is_the_most_that_fit(widths: list[float], available: float) -> None:
    ncol = layout.legend_columns(widths, available, handle=20, spacing=10)
    fits = [k for k in range(1, len(widths) + 1)
            if math.ceil(len(widths) / math.ceil(len(widths) / k)) == k  # no empty column
            and _legend_width(widths, k, 20, 10) <= available]
    assert ncol == max(fits, default=1)


@given(st.lists(st.integers(1, 50), max_size=12), st.integers(1, 5), st.integers(20, 120))
def test_wrap_words_fills_lines_greedily(widths: list[int], space: int, available: int) -> None:
    counts = layout.wrap_words(widths, space, available)
    assert sum(counts) == len(widths) and all(c >= 1 for c in counts)
    i = 0
    for k, c in enumerate(counts):
        line = widths[i:i + c]
        assert c == 1 or sum(line) + space * (c - 1) <= available
        if k + 1 < len(counts):  # the next word would not have fitted
            assert sum(line) + space * c + widths[i + c] > available
        i += c


def test_text_words_keep_mathtext_whole() -> None:
    assert layout.text_words(r"$t_{\rm wait} = 2$, $V_{\max} = 4$ here") == [r"$t_{\rm wait} = 2$,", r"$V_{\max} = 4$",
                                                                            "here"]


@pytest.mark.parametrize(("ring", "cars"), [(Ring.uniform(6, 1, vmax=2, t_wait=1), 3),
                                            (Ring.uniform(5, 1, vmax=2, t_wait=1), 2),
                                            (Ring(7, (0, 3), vmax=2, t_wait=1), 3)])
def test_radial_layout_puts_each_state_at_its_distance_from_the_cycle(ring: Ring, cars: int) -> None:
    from recurrence.exploration import state_graph

    graph = state_graph(ring, cars)
    successor = {u: v for u, v in graph.edges()}
    recurrent = {v for v, d in graph.nodes(data=True) if d["recurrent"]}
    for basin in nx.weakly_connected_components(graph):
        nodes = sorted(basin)
        pos, radius = layout.radial_layout(successor, recurrent, nodes)
        cycle = [v for v in nodes if v in recurrent]
        depth = nx.multi_source_dijkstra_path_length(graph.reverse(), cycle)  # steps to the cycle
        r0 = math.dist(pos[cycle[0]], (0, 0))
        assert set(pos) == set(nodes)
        for v in nodes:
            assert math.dist(pos[v], (0, 0)) == pytest.approx(r0 + depth[v] if v not in recurrent else r0)
        assert radius == pytest.approx(r0 + max(depth.values()))
        assert len({(round(x, 9), round(y, 9)) for x, y in pos.values()}) == len(nodes)


@given(st.lists(st.floats(0, 8), min_size=1, max_size=10))
def test_shelf_pack_keeps_discs_apart(radii: list[float]) -> None:
    centres, width, height = layout.shelf_pack(radii)
    r = [max(x, 0.6) for x in radii]
    for (i, a), (j, b) in itertools.combinations(enumerate(centres), 2):
        assert math.dist(a, b) >= r[i] + r[j] - 1e-9
    for (x, y), ri in zip(centres, r, strict=True):
        assert ri - 1e-9 <= x <= width - ri + 1e-9 and -height <= y - ri and y + ri <= 1e-9


def test_legend_entries_name_each_kind_drawn_once_and_each_ring_size_once() -> None:
    a = Ring.uniform(10, 1, vmax=3, t_wait=0)
    b = Ring.uniform(10, 1, vmax=4, t_wait=2)  # another panel's ring of the same size
    c = Ring(20, (0, 5), vmax=3, t_wait=0)
    pts = [RingPoint(a, 4, F(5, 4), "attractor"), RingPoint(a, 4, F(1), "ensemble"),
           RingPoint(b, 3, F(7, 3), "orbit"), RingPoint(c, 1, F(1), "attractor")]
    entries = layout.legend_entries(pts)
    assert [(e.kind, e.label) for e in entries] == [
        ("curve", "Theorem 1"), ("limit", r"limit $\rho \to 1$"), ("jam", r"jam at $\rho = 1$"),
        ("attractor", "attractor (exhaustive)"), ("ensemble", "mean over $S(N, n)$"),
        ("orbit", "random-state attractor"), ("disagree", "differs from Theorem 1"), ("ring", "$N = 10$"),
        ("ring", "$N = 20$, booths at [0, 5]")]
    assert [e.kind for e in layout.legend_entries(pts, curve=False)][:2] == ["attractor", "ensemble"]
    assert not layout.coinciding(pts)  # no attractor equals its mean: no dot-in-diamond entry


def test_agreement_note_counts_each_panel() -> None:
    ring = Ring.uniform(10, 1, vmax=3, t_wait=0)
    good, bad = RingPoint(ring, 4, F(5, 4), "attractor"), RingPoint(ring, 4, F(1), "orbit")
    assert layout.agreement_note({"": []}) is None
    assert layout.agreement_note({"": [good, bad]}) == "1 of 2 exact ring points differ from Theorem 1 (circled)"
    assert layout.agreement_note({"(a)": [good], "(b)": [good]}) == \
        "exact ring points equal to Theorem 1: (a) 1 of 1, (b) 1 of 1"
