"""Figures: the paper's Fig. 1, fundamental diagrams, space-time diagrams, image cascades, state graphs.

One module per figure, each building a :class:`~matplotlib.figure.Figure`
directly (never through pyplot, so no global figure state, any backend):

- :mod:`recurrence.plots.fig1`: :func:`figure1`, the paper's Fig. 1 reproduced;
- :mod:`recurrence.plots.diagram`: :func:`fundamental_diagram`;
- :mod:`recurrence.plots.spacetime`: :func:`spacetime`;
- :mod:`recurrence.plots.cascade`: :func:`image_cascade`;
- :mod:`recurrence.plots.basins`: :func:`basins`;
- :mod:`recurrence.plots.style` and :mod:`recurrence.plots.layout`: print sizes, fonts, colours, label
  rows, legend entries and basin layouts, as pure functions without matplotlib.

Every figure takes ``width`` (a print width in inches, e.g. from
:func:`figure_width`, with fonts of at least 7 pt at that size) and ``title``
(``None`` for none).  The exact data drawn comes from :mod:`recurrence.points`
(ring points) and :mod:`recurrence.sampler` (the one sampler of random states),
which need no matplotlib; their names are re-exported here.  The drawing modules
need matplotlib (``pip install recurrence[plot]``); ``import recurrence`` never
imports it, and neither does importing this package until a figure is asked for.

References
----------
H. F. Chau, H. Xu and L.-G. Liu, "Exactly solvable single lane highway traffic model with
tollbooths", Theorem 1 and Fig. 1; docs/model.md.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

_EXPORTS: dict[str, str] = {
    "FIG1_PARAMETERS": "recurrence.plots.fig1",
    "figure1": "recurrence.plots.fig1",
    "fundamental_diagram": "recurrence.plots.diagram",
    "spacetime": "recurrence.plots.spacetime",
    "image_cascade": "recurrence.plots.cascade",
    "basins": "recurrence.plots.basins",
    **dict.fromkeys(["PRESETS", "figure_width"], "recurrence.plots.style"),
    **dict.fromkeys(["RingPoint", "diagram_points", "disagreeing", "ensemble_points", "orbit_points",
                     "plan_ring_points", "ring_points", "sampled_points", "sampled_steps", "state_space_points",
                     "uniform_ring"], "recurrence.points"),
    "random_state": "recurrence.sampler",
}

__all__ = [
    "FIG1_PARAMETERS",
    "PRESETS",
    "RingPoint",
    "basins",
    "diagram_points",
    "disagreeing",
    "ensemble_points",
    "figure1",
    "figure_width",
    "fundamental_diagram",
    "image_cascade",
    "orbit_points",
    "plan_ring_points",
    "random_state",
    "ring_points",
    "sampled_points",
    "sampled_steps",
    "spacetime",
    "state_space_points",
    "uniform_ring",
]


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'recurrence.plots' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *_EXPORTS])


if TYPE_CHECKING:
    from recurrence.plots.basins import basins
    from recurrence.plots.cascade import image_cascade
    from recurrence.plots.diagram import fundamental_diagram
    from recurrence.plots.fig1 import FIG1_PARAMETERS, figure1
    from recurrence.plots.spacetime import spacetime
    from recurrence.plots.style import PRESETS, figure_width
    from recurrence.points import (
        RingPoint,
        diagram_points,
        disagreeing,
        ensemble_points,
        orbit_points,
        plan_ring_points,
        ring_points,
        sampled_points,
        sampled_steps,
        state_space_points,
        uniform_ring,
    )
    from recurrence.sampler import random_state
