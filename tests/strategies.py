"""Hypothesis strategies shared by the tests: rings and states of small rings."""

from __future__ import annotations

from hypothesis import strategies as st

from recurrence.model import EMPTY, Ring, State


@st.composite
def rings(draw: st.DrawFn, max_sites: int = 14, uniform: bool | None = None) -> Ring:
    """Small rings: uniform booth placements, or any booth set (possibly empty)."""
    vmax = draw(st.integers(1, 5))
    t_wait = draw(st.integers(0, 3))
    use_uniform = draw(st.booleans()) if uniform is None else uniform
    if use_uniform:
        spacing = draw(st.integers(1, max_sites))
        count = draw(st.integers(1, max(1, max_sites // spacing)))
        return Ring.uniform(spacing * count, count, vmax, t_wait)
    sites = draw(st.integers(1, max_sites))
    booths = draw(st.sets(st.integers(0, sites - 1), max_size=sites))
    return Ring(sites, tuple(booths), vmax, t_wait)


@st.composite
def ring_states(
    draw: st.DrawFn, max_sites: int = 14, uniform: bool | None = None
) -> tuple[Ring, State]:
    """A ring and any valid state of it."""
    ring = draw(rings(max_sites, uniform))
    cells = []
    for x in range(ring.sites):
        if not draw(st.booleans()):
            cells.append(EMPTY)
        elif x in ring.booth_set:
            cells.append(draw(st.integers(0, ring.t_wait)))
        else:
            cells.append(0)
    return ring, State(tuple(cells))
