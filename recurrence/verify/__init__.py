"""Claims checked over grids of rings: one :func:`verify`, two strategies, the verdicts and their reports.

Where each part lives:

- :mod:`~recurrence.verify.grid` and :mod:`~recurrence.verify.sampled_grid`: the grids, exhaustive
  (:class:`Grid`, every state of every sector of small rings) and sampled (:class:`SampledGrid`, the
  attractors reached from random states of large rings);
- :mod:`~recurrence.verify.sweep`: :func:`verify`, whose grid's type picks the strategy
  (:mod:`~recurrence.verify.strategy`: :mod:`~recurrence.verify.exhaustive` or
  :mod:`~recurrence.verify.sampled`), and the sweep both run (results read from a store or computed
  and stored);
- :mod:`~recurrence.verify.runner`: a ring's claims run on its cases (:func:`check_ring`);
  :mod:`~recurrence.verify.sampling`: sampled states to sectors of whole attractors;
- :mod:`~recurrence.verify.executors`: rings run here, in forked processes or on Dask;
- :mod:`~recurrence.verify.verdicts`: :class:`Verdict` and :class:`Verdicts`;
- :mod:`~recurrence.verify.closure` and :mod:`~recurrence.verify.fingerprint`: the keys results are stored
  under; :mod:`~recurrence.verify.prune`: rows no current key reads, removed;
- :mod:`~recurrence.verify.report` and :mod:`~recurrence.verify.witness_files`: the tables and the
  Markdown report (a leaf: nothing here imports it).

The package is also callable as :func:`verify` itself: importing ``recurrence.verify`` binds the name
``verify`` of the package root to this package, so ``recurrence.verify(grid)`` and
``from recurrence import verify`` keep calling the function.

Examples
--------
>>> import recurrence.verify
>>> recurrence.verify(Grid(max_sites=3, vmax=(1,), t_wait=(0,)), ["prop1"])
Verdicts(prop1=held)
"""

from __future__ import annotations

import sys
import types
from typing import Any

from recurrence.verify.grid import GROUPS, MAX_STATES, Grid
from recurrence.verify.runner import check_ring
from recurrence.verify.sampled import check_ring_sampled
from recurrence.verify.sampled_grid import SampledGrid, sampled_fingerprint
from recurrence.verify.sweep import verify, verify_sampled
from recurrence.verify.verdicts import EXIT_CODES, Tally, Verdict, Verdicts

__all__ = ["EXIT_CODES", "GROUPS", "MAX_STATES", "Grid", "SampledGrid", "Tally", "Verdict", "Verdicts", "check_ring",
           "check_ring_sampled", "sampled_fingerprint", "verify", "verify_sampled"]


class _CallablePackage(types.ModuleType):
    """This package, callable as :func:`verify` (the package root's name ``verify`` is bound to it)."""

    def __call__(self, *args: Any, **kwargs: Any) -> Verdicts:
        return verify(*args, **kwargs)


sys.modules[__name__].__class__ = _CallablePackage
