"""Small rings enumerated exhaustively by the equality tests: every booth case, t_wait 0–3, V_max 1–4."""

from __future__ import annotations

from collections.abc import Iterator

from recurrence.model import Ring


def small_rings(max_sites: int = 8) -> Iterator[Ring]:
    """Uniform rings (every divisor booth count), a ring without booths and two irregular
    booth sets per size, for V_max 1–4 and t_wait 0–3."""
    for sites in range(1, max_sites + 1):
        layouts = {(), *(tuple(range(0, sites, sites // k)) for k in range(1, sites + 1) if sites % k == 0)}
        if sites >= 3:
            layouts |= {(0, 1), (1, sites - 1)}
        for booths in sorted(layouts):
            for vmax in range(1, 5):
                for t_wait in range(4):
                    yield Ring(sites, booths, vmax, t_wait)


def ring_id(ring: Ring) -> str:
    return f"N{ring.sites}-B{'.'.join(map(str, ring.booths)) or 'none'}-V{ring.vmax}-t{ring.t_wait}"


def per_booth_rings(max_sites: int = 7) -> Iterator[Ring]:
    """Rings of two or more booths (uniform and irregular) whose booths have different waits, V_max 1–3."""
    for sites in range(3, max_sites + 1):
        layouts = {(0, 1), (1, sites - 1), *(tuple(range(0, sites, sites // k)) for k in range(2, sites + 1)
                                              if sites % k == 0)}
        for booths in sorted(layouts):
            for waits in (tuple(i % 3 for i in range(len(booths))), tuple(2 - i % 2 for i in range(len(booths)))):
                for vmax in range(1, 4):
                    yield Ring(sites, booths, vmax, waits)
