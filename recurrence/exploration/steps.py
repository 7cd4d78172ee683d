"""The batched step in chunks: the chunk size, the type of a step's total moves, and the map over chunks.

Both engines apply ``T`` to a sector chunk by chunk (:data:`CHUNK` states or
classes at a time) with :func:`~recurrence.batch.batch_step`, in this process or
in forked workers (:func:`map_chunks`), and keep each state's total moves in the
smallest unsigned type that holds them (:func:`moves_dtype`).
"""

from __future__ import annotations

import multiprocessing as mp
from collections.abc import Callable, Iterator
from typing import Any, TypeVar

import numpy as np

from recurrence._workers import chunk_pool
from recurrence.model import Ring

__all__ = ["CHUNK", "map_chunks", "most_moves", "moves_dtype"]

CHUNK = 1 << 17
"""States (or rotation classes) per batched-step chunk."""

R = TypeVar("R")


def most_moves(ring: Ring, cars: int) -> int:
    """The largest total movement of one step of ``S(N, n)``: every car at its fastest.

    >>> most_moves(Ring.uniform(12, 2, 3, 2), 6)
    18
    """
    return cars * min(ring.vmax, max(ring.sites - 1, 0))


def moves_dtype(ring: Ring, cars: int) -> type[np.unsignedinteger[Any]]:
    """The unsigned type holding the total moves of one step of ``S(N, n)``.

    >>> moves_dtype(Ring.uniform(12, 2, 3, 2), 6)
    <class 'numpy.uint8'>
    """
    most = most_moves(ring, cars)
    return next(t for t in (np.uint8, np.uint16, np.uint32, np.uint64) if most <= np.iinfo(t).max)


def map_chunks(work: Callable[[int], R], starts: range, jobs: int) -> Iterator[R]:
    """``work(start)`` for every chunk start, in any order: in this process, or in ``jobs`` forked workers
    when there are at least four chunks and the platform can fork.

    ``work`` is a function of its module, and what it reads is set in its module before the call, so
    that forked workers inherit it instead of receiving it.

    >>> sorted(map_chunks(abs, range(-2, 1), 1))
    [0, 1, 2]
    """
    if jobs <= 1 or len(starts) < 4 or "fork" not in mp.get_all_start_methods():
        yield from map(work, starts)
        return
    with chunk_pool(jobs) as pool:
        yield from pool.imap_unordered(work, starts)
