"""The memory budget of an exploration: what a sector needs, and the refusal of a run that would not fit.

:func:`estimate_memory` is the peak an exploration of ``S(N, n)`` needs, on the
whole space or on rotation classes; :func:`largest_sector` finds the largest of
a run's sectors, refusing any too large to index; :func:`check_sectors` refuses,
before anything is built, a run whose largest sector exceeds the limit
(:func:`recurrence._resources.memory_limit`: given, or 80% of what is available).
:func:`recurrence.exploration.explore` checks its sector here once, on the way in;
the engines behind it do not check again.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from recurrence._resources import memory_limit
from recurrence.errors import MemoryLimitError
from recurrence.exploration.steps import CHUNK, moves_dtype
from recurrence.indexing import (
    SIZE_BITS_LIMIT,
    format_bytes,
    format_count,
    format_log2,
    state_space_log2,
    state_space_size,
    table_entries,
)
from recurrence.model import Ring
from recurrence.symmetry import Rotations, class_count

__all__ = ["check_sectors", "estimate_memory", "largest_sector"]


def estimate_memory(ring: Ring, cars: int, *, symmetry: bool = True) -> int:
    """Peak bytes :func:`~recurrence.exploration.explore` needs for ``S(N, n)`` (an upper estimate, an exact int).

    Per state: the successor, in-degree, peeling order and attractor (4 bytes
    each, 8 from ``2^31`` states on), the moves (1–8), a temporary count 8, the
    height and the transient length (4 each).  Plus the chunk buffers of the
    batched step (about 24 bytes per site of each state of a chunk) and the
    index's table of ``(N + 1)(n + 1)`` exact ints.  With ``symmetry`` on a ring
    mapped to itself by a rotation, per rotation class instead (their exact number,
    :func:`~recurrence.symmetry.class_count`), at the peak of the graph analysis: the
    successor, in-degree, peeling order (4 or 8 each), a temporary count 8 and two
    masks, each class's size, rotation and moves; the word of each class (8) is
    dropped during the analysis and rebuilt after it (beyond a chunk of classes; below it, the
    chunk buffers cover it).

    Raises
    ------
    ModelError
        If ``|S|`` is too large to count (:func:`~recurrence.indexing.state_space_size`).

    >>> ring = Ring.uniform(28, 2, vmax=3, t_wait=1)
    >>> estimate_memory(ring, 14, symmetry=False) // 2**20, estimate_memory(ring, 14) // 2**20
    (2976, 1391)
    """
    size = state_space_size(ring, cars)
    table = table_entries(ring, cars) * (8 + 8 + 32 + 4 * (size.bit_length() // 30))
    group = Rotations.of(ring) if symmetry else None
    if group is not None:
        classes = class_count(ring, cars)
        index_bytes = 4 if classes < 2**31 else 8
        small = 1 if group.blocks < 2**8 else 4
        per_class = 4 * index_bytes + 8 + 2 + 2 * small + moves_dtype(ring, cars)().itemsize
        chunk = min(classes, CHUNK) * ring.sites * 24
        return classes * per_class + chunk + table + 64 * 2**20
    index_bytes = 4 if size < 2**31 else 8
    per_state = 4 * index_bytes + moves_dtype(ring, cars)().itemsize + 8 + 4 + 4
    chunk = min(size, CHUNK) * ring.sites * 24
    return size * per_state + chunk + table + 64 * 2**20


def check_sectors(
    ring: Ring, cars_list: Iterable[int], max_memory: int | None = None, *, symmetry: bool = True
) -> None:
    """Refuse, before anything is built, a run over the sectors ``S(N, n)``, ``n`` in ``cars_list``,
    whose largest sector would not fit in memory.

    Sectors run one after the other, so the run's peak is its largest sector's
    :func:`estimate_memory`.  Sectors too large to index (``2^62`` states or
    more) are refused whatever the limit, from a logarithmic estimate when they
    are too large to count.

    Parameters
    ----------
    ring : Ring
    cars_list : iterable of int
        The car counts of the run.
    max_memory : int, optional
        The limit in bytes; default 80% of the memory available now.
    symmetry : bool
        Estimate the run on rotation classes where the ring allows it (as
        :func:`~recurrence.exploration.explore` does).

    Raises
    ------
    MemoryLimitError
        Naming the largest sector, its size and its estimate, and the limit.

    Examples
    --------
    >>> ring = Ring.uniform(24, 2, vmax=3, t_wait=1)
    >>> check_sectors(ring, [1, 2, 3], max_memory=2**30)
    >>> check_sectors(ring, range(1, 25), max_memory=300 * 2**20, symmetry=False)
    Traceback (most recent call last):
    ...
    recurrence.errors.MemoryLimitError: the largest sector S(24, 12) has 6,054,958 states and needs
    about 0.32 GiB of memory; the limit is 0.29 GiB (raise it with --max-memory)
    >>> check_sectors(ring, range(1, 25), max_memory=300 * 2**20)  # the quotient fits, the whole space not
    """
    cases = [(ring, cars) for cars in cars_list]
    worst = largest_sector(cases, symmetry=symmetry)
    if worst is None:  # nothing to run, nothing to refuse
        return
    limit = memory_limit(max_memory)
    if worst[0] > limit:
        need, _, cars = worst
        raise MemoryLimitError(
            f"{_sector_name(ring, cars, cases)} has {format_count(state_space_size(ring, cars))} states "
            f"and needs about {format_bytes(need)} of memory; the limit is {format_bytes(limit)} "
            f"(raise it with --max-memory)")


def largest_sector(
    cases: Sequence[tuple[Ring, int]], *, symmetry: bool = True
) -> tuple[int, Ring, int] | None:
    """``(bytes, ring, cars)`` of the sector with the largest :func:`estimate_memory` among ``cases``
    (``None`` for no case), after refusing any sector too large to index (``2^62`` states or more).

    >>> need, ring, cars = largest_sector([(Ring.uniform(12, 2, 3, 2), n) for n in (2, 6, 10)])
    >>> cars, need == estimate_memory(ring, 6)
    (6, True)
    """
    worst: tuple[int, Ring, int] | None = None
    for ring, cars in cases:
        bits = state_space_log2(ring, cars)
        if bits > SIZE_BITS_LIMIT:
            raise MemoryLimitError(f"{_sector_name(ring, cars, cases)} has {format_log2(bits)} states, more "
                                   f"than the 2^62 the state-space engine can index")
        size = state_space_size(ring, cars)
        if size >= 2**62:
            raise MemoryLimitError(f"{_sector_name(ring, cars, cases)} has {format_count(size)} states, more "
                                   f"than the 2^62 the state-space engine can index")
        need = estimate_memory(ring, cars, symmetry=symmetry)
        if worst is None or need > worst[0]:
            worst = (need, ring, cars)
    return worst


def _sector_name(ring: Ring, cars: int, cases: Sequence[tuple[Ring, int]]) -> str:
    name = f"S({ring.sites}, {cars})"
    return name if len(cases) == 1 else f"the largest sector {name}"
