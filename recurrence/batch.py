"""The batched step: ``T`` applied to a whole array of states at once with numpy.

States are laid out site-major (shape ``(N, M)``: one contiguous row per site,
``M`` states), so the Python loop runs over the ``N`` sites and every
operation covers all ``M`` states in one contiguous row (a state-major layout
strides through memory at every site and is several times slower).  The rule
is the one of :func:`recurrence.rules.step`, which this module is tested
against on every state of every small ring.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from recurrence.model import EMPTY, Ring, State
from recurrence.rules import check_reference_batch, geometry, rule_of, speed_dtype, wait_dtype

__all__ = [
    "SiteArrays",
    "WaitArray",
    "batch_speeds",
    "batch_step",
    "booth_caps",
    "booth_mask",
]

WaitArray = npt.NDArray[np.signedinteger[Any]]
"""Waits of a site-major batch, in the dtype :func:`recurrence.rules.wait_dtype` chooses for the ring."""

SiteArrays = tuple[npt.NDArray[np.bool_], WaitArray]
"""A batch of states, site-major: ``occupied`` and ``wait``, each of shape ``(N, M)``."""


def booth_mask(ring: Ring) -> npt.NDArray[np.bool_]:
    """Per site, whether it is a booth (the ring's :func:`~recurrence.rules.geometry`).

    >>> booth_mask(Ring(4, (1, 3), vmax=1, t_wait=0)).tolist()
    [False, True, False, True]
    """
    return geometry(ring).booth


def booth_caps(ring: Ring) -> npt.NDArray[np.int64]:
    """Per site, ``min(V_max, N, b)`` with ``b`` the distance to the nearest booth ahead.

    No car moves ``N`` sites or more, so a larger ``V_max`` is stored as ``N``.

    >>> booth_caps(Ring(6, (3,), vmax=2, t_wait=0)).tolist()
    [2, 2, 1, 2, 2, 2]
    >>> booth_caps(Ring(3, (), vmax=10**6, t_wait=0)).tolist()
    [3, 3, 3]
    """
    return geometry(ring).caps


def batch_step(
    ring: Ring, occupied: npt.NDArray[np.bool_], wait: WaitArray
) -> tuple[npt.NDArray[np.bool_], WaitArray, npt.NDArray[np.int64]]:
    """Apply ``T`` to ``M`` states given site-major; return the new states and each one's moves.

    Parameters
    ----------
    occupied, wait : ndarray, shape (N, M)
        Site ``x`` of state ``j`` holds a car iff ``occupied[x, j]``, whose wait
        is ``wait[x, j]`` (``0`` off booths), of any integer type holding them.

    Returns
    -------
    occupied, wait : ndarray, shape (N, M)
        The successor states; the waits in :func:`~recurrence.rules.wait_dtype` of the ring.
    moves : ndarray of int64, shape (M,)
        Total car movement ``Σ_i v_i`` of each state's step.

    Examples
    --------
    The paper's example ``1100101[1]00 -> 0011010[1]01`` (booth at 7, ``V_max = 2``):

    >>> ring = Ring(10, (7,), vmax=2, t_wait=0)
    >>> occ = np.array([[c == "1"] for c in "1100101100"])
    >>> new, _, moves = batch_step(ring, occ, np.zeros((10, 1), dtype=np.int8))
    >>> "".join("1" if c else "0" for c in new[:, 0]), int(moves[0])
    ('0011010101', 8)
    """
    speed = _speeds(ring, occupied, wait)
    return (*_move(ring, occupied, wait, speed), speed.sum(axis=0, dtype=np.int64))


def batch_speeds(
    ring: Ring, occupied: npt.NDArray[np.bool_], wait: WaitArray
) -> npt.NDArray[np.integer[Any]]:
    """Every site's car speed in the step from each state (``0`` on empty sites), site-major.

    The speeds are settled from each cluster's leader backwards (docs/model.md, "One step of T", rules 1–3).

    >>> ring = Ring(10, (7,), vmax=2, t_wait=0)
    >>> occ = np.array([[c == "1"] for c in "1100101100"])
    >>> batch_speeds(ring, occ, np.zeros((10, 1), dtype=np.int8))[:, 0].tolist()
    [2, 2, 0, 0, 1, 0, 1, 2, 0, 0]
    """
    return _speeds(ring, occupied, wait)


def _speeds(
    ring: Ring, occupied: npt.NDArray[np.bool_], wait: WaitArray
) -> npt.NDArray[np.integer[Any]]:
    """Every site's car speed (0 on empty sites) by the rule's site-major kernel, or its reference."""
    kernel = rule_of(ring).site_major
    if kernel is not None:
        return kernel(geometry(ring), occupied, wait)
    check_reference_batch(ring, occupied.shape[1], "site-major")
    speed = np.zeros(occupied.shape, dtype=speed_dtype(ring))
    for j in range(occupied.shape[1]):
        cells = np.where(occupied[:, j], wait[:, j], EMPTY).tolist()
        state = State(tuple(cells))
        cars = state.cars
        speed[list(cars), j] = rule_of(ring).speeds(ring, state, cars)
    return speed


def _move(
    ring: Ring,
    occupied: npt.NDArray[np.bool_],
    wait: WaitArray,
    speed: npt.NDArray[np.integer[Any]],
) -> SiteArrays:
    """Move every car by its speed; set or count down the waits on booths (rule 4, every rule's)."""
    new_occ = np.zeros_like(occupied)
    arrived = np.zeros_like(occupied)
    for v in range(0, min(ring.vmax, ring.sites) + 1):
        moving = occupied & (speed == v)
        landed = np.roll(moving, v, axis=0)
        new_occ |= landed
        if v > 0:
            arrived |= landed
    dtype = wait_dtype(ring)
    new_wait = np.zeros(wait.shape, dtype=dtype)
    for b, t_b in zip(ring.booths, ring.waits, strict=True):
        stayed = occupied[b] & (speed[b] == 0)
        down = np.maximum(wait[b].astype(dtype, copy=False) - 1, 0)
        new_wait[b] = np.where(arrived[b], dtype(t_b), np.where(stayed, down, 0))
    return new_occ, new_wait
