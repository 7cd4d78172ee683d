"""recurrence: exact recurrent-state analysis of the Chau–Xu–Liu tollbooth traffic model.

The public API, re-exported from the modules that define it:

- :mod:`recurrence.model`: :class:`Ring`, :class:`State`, the text notation and the reference step ``T``;
- :mod:`recurrence.orbits`: Floyd and Brent cycle detection, exact orbits, space-time diagrams;
- :mod:`recurrence.theorem`: Theorem 1 of the paper, exactly and symbolically;
- :mod:`recurrence.ensemble`: batched exact orbits of many states of large rings, finite-size scans.
"""

from recurrence.ensemble import (
    EnsembleResult,
    RowOrbit,
    batch_orbits,
    batch_step,
    finite_size_scan,
    random_ensemble,
    random_states,
    states_ensemble,
)
from recurrence.model import EMPTY, ModelError, Ring, State, StepResult, format_state, parse_state, step
from recurrence.orbits import Orbit, analyze_orbit, brent, floyd, spacetime_diagram
from recurrence.theorem import (
    check_continuity,
    critical_densities,
    mean_speed,
    regime,
    regimes,
    ring_theorem_speed,
    symbolic_mean_speed,
    theorem_case,
)

__version__ = "0.1.0"

__all__ = [
    "EMPTY",
    "EnsembleResult",
    "ModelError",
    "Orbit",
    "Ring",
    "RowOrbit",
    "State",
    "StepResult",
    "analyze_orbit",
    "batch_orbits",
    "batch_step",
    "brent",
    "check_continuity",
    "critical_densities",
    "finite_size_scan",
    "floyd",
    "format_state",
    "mean_speed",
    "parse_state",
    "random_ensemble",
    "random_states",
    "regime",
    "regimes",
    "ring_theorem_speed",
    "spacetime_diagram",
    "states_ensemble",
    "step",
    "symbolic_mean_speed",
    "theorem_case",
]
