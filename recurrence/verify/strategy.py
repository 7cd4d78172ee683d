"""The strategies of a sweep, behind one interface: what the grid's type asks of the sweep.

A :class:`Strategy` says how a grid's results are keyed in the store, which car
counts a result has outcomes for, what is refused before anything is computed
and how one ring is checked, and what verdict a claim's results make.
:func:`strategy_of` picks it from the grid's type:
:class:`~recurrence.verify.exhaustive.Exhaustive` for a
:class:`~recurrence.verify.grid.Grid`, :class:`~recurrence.verify.sampled.Sampled`
for a :class:`~recurrence.verify.sampled_grid.SampledGrid`.

Examples
--------
>>> type(strategy_of(Grid(max_sites=2))).__name__
'Exhaustive'
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

from recurrence.claims import Claim
from recurrence.costs import time_limit
from recurrence.errors import ModelError, ModelTypeError
from recurrence.model import Ring
from recurrence.records import RingResult
from recurrence.validate import check_bool, show
from recurrence.verify.executors import RingCheck
from recurrence.verify.exhaustive import Exhaustive
from recurrence.verify.grid import Grid
from recurrence.verify.sampled import Sampled
from recurrence.verify.sampled_grid import SampledGrid
from recurrence.verify.verdicts import Verdict

__all__ = ["Strategy", "strategy_of"]


class Strategy(Protocol):
    """How one kind of grid is verified: :class:`~recurrence.verify.exhaustive.Exhaustive` or
    :class:`~recurrence.verify.sampled.Sampled`."""

    @property
    def grid(self) -> Grid | SampledGrid:
        """The grid verified."""

    @property
    def max_states(self) -> int:
        """The sector limit the results are stored under."""

    @property
    def rederive(self) -> bool:
        """Whether the smallest stored failures are derived again when read (results of whole sectors)."""

    @property
    def what(self) -> str:
        """What the progress bar counts (``"states"``, ``"sampled states"``)."""

    def weigh(self, ring: Ring) -> int:
        """How many of :attr:`what` checking ``ring`` takes: the ring's share of the progress bar."""

    def keys(self, claims: Sequence[Claim]) -> dict[str, str]:
        """The key each claim's results are stored under."""

    def cases(self, c: Claim, ring: Ring) -> tuple[int | None, ...]:
        """The car counts a result of ``c`` on ``ring`` has outcomes for, in order (``None``: the ring)."""

    def plan(self, todo: list[tuple[Ring, list[Claim]]], run: str, *, jobs: int, progress: bool | None) -> RingCheck:
        """Refuse up front what would not fit; else the check of one ring."""

    def verdict(self, c: Claim, results: Sequence[RingResult], missing: int, fingerprint: str) -> Verdict:
        """The claim's verdict from its results over the grid."""


def strategy_of(grid: object, *, symmetry: bool = True, max_time: int | None = None,
                max_memory: int | None = None) -> Strategy:
    """The strategy the grid's type picks; ``symmetry`` and ``max_time`` are the exhaustive sweep's alone.

    >>> strategy_of(Grid(max_sites=2)).rederive, strategy_of(SampledGrid(sites=(20,), spacing=(5,))).rederive
    (True, False)
    >>> strategy_of(SampledGrid(sites=(20,), spacing=(5,)), max_time=10)
    Traceback (most recent call last):
    ...
    recurrence.errors.ModelError: max_time is for the exhaustive sweep (a Grid): a sampled sweep is bounded by
    its max_steps
    """
    check_bool("symmetry", symmetry)
    time_limit(max_time)
    if isinstance(grid, Grid):
        return Exhaustive(grid, symmetry, max_time, max_memory)
    if isinstance(grid, SampledGrid):
        if max_time is not None:
            raise ModelError("max_time is for the exhaustive sweep (a Grid): a sampled sweep is bounded by its "
                             "max_steps")
        if not symmetry:
            raise ModelError("symmetry=False is for the exhaustive sweep (a Grid): a sampled sweep explores no "
                             "state space")
        return Sampled(grid, max_memory)
    raise ModelTypeError(f"grid must be a Grid or a SampledGrid, got {show(grid)}")
