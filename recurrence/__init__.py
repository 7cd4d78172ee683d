"""recurrence: exact recurrent-state analysis of the Chau–Xu–Liu tollbooth traffic model.

The public API, re-exported lazily from the modules that define it (importing
``recurrence`` loads none of them, nor numpy, sympy or matplotlib, until a name is used):

- :mod:`recurrence.model`: :class:`Ring`, :class:`State` and the text notation;
- :mod:`recurrence.rules`: each rule ``T`` (the paper's and ``fi``), its reference speeds and fast kernels,
  and the reference step :func:`step`;
- :mod:`recurrence.predictions`: what a known result (Theorem 1, Fukui–Ishibashi) predicts for a ring;
- :mod:`recurrence.orbits`: Floyd and Brent cycle detection, exact orbits, space-time diagrams;
- :mod:`recurrence.theorem`: Theorem 1 of the paper, exactly and symbolically;
- :mod:`recurrence.claims`, :mod:`recurrence.exploration.sector`, :mod:`recurrence.verify`: claims as predicates on
  recurrent states, checked over grids of rings with verdicts and witnesses (:func:`verify`);
- :mod:`recurrence.verify`: the same claims on the attractors reached from random states of large rings
  (:func:`verify_sampled`);
- :mod:`recurrence.ensemble`: batched exact orbits of many states of large rings, finite-size scans;
  :mod:`recurrence.sampler`: the one sampler of random states (:func:`random_states`);
- :mod:`recurrence.conjecture`: the piecewise formula of ``⟨V⟩(ρ)`` of a family of rings found blind from
  exact data (:func:`conjecture`), and checked on rings the fit never saw.
- :mod:`recurrence.allsizes`: questions decided for every ring size of a family at once (:func:`prove_image`;
  :func:`prove_recurrent`: certificates that a pattern never occurs in a recurrent state).

The table :data:`_EXPORTS` (name -> defining module) is the one list of the re-exports: the lazy loader
(:func:`lazy_loader.attach`) is built from it, and :func:`recurrence.verify.closure.import_closure` reads it
from this source.
"""

from __future__ import annotations

import sys
from typing import Any

import lazy_loader

__version__ = "0.2.0"

_EXPORTS: dict[str, str] = {
    **dict.fromkeys(["EMPTY", "Ring", "State", "StepResult", "format_state", "parse_state"], "recurrence.model"),
    **dict.fromkeys(["RULES", "Rule", "step"], "recurrence.rules"),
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
    **dict.fromkeys(["Grid", "Verdict", "Verdicts"], "recurrence.verify"),
    # a function named as its package is read from its own module, so that the loader never puts the
    # function where the package belongs (``import recurrence.verify.report`` keeps working)
    "verify": "recurrence.verify.sweep",
    "ResultStore": "recurrence.store",
    **dict.fromkeys(["Scan", "ScanRow", "scan"], "recurrence.tables"),
    **dict.fromkeys(["SampledGrid", "verify_sampled"], "recurrence.verify"),
    **dict.fromkeys(["verdicts_markdown", "verdicts_table"], "recurrence.verify.report"),
    "Conjecture": "recurrence.conjecture",
    "conjecture": "recurrence.conjecture.core",
    **dict.fromkeys(["EnsembleResult", "RowOrbit", "batch_orbits", "finite_size_scan", "random_ensemble",
                     "states_ensemble", "step_states"], "recurrence.ensemble"),
    "random_states": "recurrence.sampler",
    "prove_recurrent": "recurrence.allsizes.recurrent",
    **dict.fromkeys(["ClaimError", "ModelError", "RecurrenceError"], "recurrence.errors"),
}

_SUBMODULE_ATTRS: dict[str, list[str]] = {
    module.removeprefix(f"{__name__}."): [name for name, where in _EXPORTS.items() if where == module]
    for module in dict.fromkeys(_EXPORTS.values())
}
""":data:`_EXPORTS` grouped by submodule, the form :func:`lazy_loader.attach` takes."""

_lazy_getattr, __dir__, __all__ = lazy_loader.attach(__name__, submod_attrs=_SUBMODULE_ATTRS)


def __getattr__(name: str) -> Any:
    if name not in _EXPORTS:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = _lazy_getattr(name)
    package = sys.modules.get(f"{__name__}.{name}")
    if package is not None:  # a function named as its package (verify, conjecture): the package, callable as
        globals()[name] = package  # the function, keeps the name, so that its modules stay importable
    return value
