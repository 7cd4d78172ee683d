"""recurrence: exact recurrent-state analysis of the Chau–Xu–Liu tollbooth traffic model.

The public API, re-exported lazily from the modules that define it (importing
``recurrence`` loads none of them, nor numpy, sympy or matplotlib, until a name is used):

- :mod:`recurrence.model`: :class:`Ring`, :class:`State`, the text notation and the reference step ``T``;
- :mod:`recurrence.rules`: each rule ``T`` (the paper's and ``fi``), its reference speeds and fast kernels;
- :mod:`recurrence.predictions`: what a known result (Theorem 1, Fukui–Ishibashi) predicts for a ring;
- :mod:`recurrence.orbits`: Floyd and Brent cycle detection, exact orbits, space-time diagrams;
- :mod:`recurrence.theorem`: Theorem 1 of the paper, exactly and symbolically;
- :mod:`recurrence.claims`, :mod:`recurrence.exploration.sector`, :mod:`recurrence.verify`: claims as predicates on
  recurrent states, checked over grids of rings with verdicts and witnesses (:func:`verify`);
- :mod:`recurrence.verify`: the same claims on the attractors reached from random states of large rings
  (:func:`verify_sampled`);
- :mod:`recurrence.ensemble`: batched exact orbits of many states of large rings, finite-size scans;
- :mod:`recurrence.conjecture`: the piecewise formula of ``⟨V⟩(ρ)`` of a family of rings found blind from
  exact data (:func:`conjecture`), and checked on rings the fit never saw.
- :mod:`recurrence.allsizes`: questions decided for every ring size of a family at once (:func:`prove_image`;
  :func:`prove_recurrent`: certificates that a pattern never occurs in a recurrent state).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.2.0"

_EXPORTS: dict[str, str] = {
    **dict.fromkeys(["EMPTY", "Ring", "State", "StepResult", "format_state", "parse_state", "step"],
                    "recurrence.model"),
    **dict.fromkeys(["RULES", "Rule"], "recurrence.rules"),
    **dict.fromkeys(["Prediction", "predict"], "recurrence.predictions"),
    **dict.fromkeys(["Orbit", "analyze_orbit", "brent", "floyd", "spacetime_diagram"], "recurrence.orbits"),
    **dict.fromkeys(["check_continuity", "critical_densities", "mean_speed", "regime", "regimes",
                     "ring_theorem_speed", "symbolic_mean_speed", "theorem_case"], "recurrence.theorem"),
    **dict.fromkeys(["Claim", "CLAIMS", "PatternForm", "load_claims"], "recurrence.claims"),
    **dict.fromkeys(["Outcome", "RingResult", "Witness"], "recurrence.records"),
    "Sector": "recurrence.exploration.sector",
    "Family": "recurrence.allsizes.lifted",
    "Proof": "recurrence.allsizes.proof",
    "prove_image": "recurrence.allsizes.image",
    **dict.fromkeys(["Grid", "Verdict", "Verdicts", "verify"], "recurrence.verify"),
    "ResultStore": "recurrence.store",
    **dict.fromkeys(["Scan", "ScanRow", "scan"], "recurrence.tables"),
    **dict.fromkeys(["SampledGrid", "verify_sampled"], "recurrence.verify"),
    **dict.fromkeys(["verdicts_markdown", "verdicts_table"], "recurrence.verify.report"),
    **dict.fromkeys(["Conjecture", "conjecture"], "recurrence.conjecture"),
    **dict.fromkeys(["EnsembleResult", "RowOrbit", "batch_orbits", "batch_step", "finite_size_scan",
                     "random_ensemble", "random_states", "states_ensemble"], "recurrence.ensemble"),
    "prove_recurrent": "recurrence.allsizes.recurrent",
    **dict.fromkeys(["ClaimError", "ModelError", "RecurrenceError"], "recurrence.errors"),
}

__all__ = [
    "CLAIMS",
    "EMPTY",
    "RULES",
    "Claim",
    "ClaimError",
    "Conjecture",
    "EnsembleResult",
    "Family",
    "Grid",
    "ModelError",
    "Orbit",
    "Outcome",
    "PatternForm",
    "Prediction",
    "Proof",
    "RecurrenceError",
    "ResultStore",
    "Ring",
    "RingResult",
    "RowOrbit",
    "Rule",
    "SampledGrid",
    "Scan",
    "ScanRow",
    "Sector",
    "State",
    "StepResult",
    "Verdict",
    "Verdicts",
    "Witness",
    "analyze_orbit",
    "batch_orbits",
    "batch_step",
    "brent",
    "check_continuity",
    "conjecture",
    "critical_densities",
    "finite_size_scan",
    "floyd",
    "format_state",
    "load_claims",
    "mean_speed",
    "parse_state",
    "predict",
    "prove_image",
    "prove_recurrent",
    "random_ensemble",
    "random_states",
    "regime",
    "regimes",
    "ring_theorem_speed",
    "scan",
    "spacetime_diagram",
    "states_ensemble",
    "step",
    "symbolic_mean_speed",
    "theorem_case",
    "verdicts_markdown",
    "verdicts_table",
    "verify",
    "verify_sampled",
]


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'recurrence' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value  # later lookups skip this function
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *_EXPORTS])


if TYPE_CHECKING:
    from recurrence.allsizes.image import prove_image
    from recurrence.allsizes.lifted import Family
    from recurrence.allsizes.proof import Proof
    from recurrence.allsizes.recurrent import prove_recurrent
    from recurrence.claims import CLAIMS, Claim, PatternForm, load_claims
    from recurrence.conjecture import Conjecture, conjecture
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
    from recurrence.errors import ClaimError, ModelError, RecurrenceError
    from recurrence.exploration import Sector
    from recurrence.model import EMPTY, Ring, State, StepResult, format_state, parse_state, step
    from recurrence.orbits import Orbit, analyze_orbit, brent, floyd, spacetime_diagram
    from recurrence.predictions import Prediction, predict
    from recurrence.records import Outcome, RingResult, Witness
    from recurrence.rules import RULES, Rule
    from recurrence.store import ResultStore
    from recurrence.tables import Scan, ScanRow, scan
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
    from recurrence.verify import Grid, SampledGrid, Verdict, Verdicts, verify, verify_sampled
    from recurrence.verify.report import verdicts_markdown, verdicts_table
