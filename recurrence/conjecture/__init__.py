"""Conjectures from exact data: the piecewise formula of ``⟨V⟩(ρ)`` of a family of rings, found blind.

- :mod:`recurrence.conjecture.fit`: the exact piecewise fit of Möbius pieces ``(a + bρ)/(c + dρ)``
  (pure, independent of the model);
- :mod:`recurrence.conjecture.data`: the family of rings and the exact points of its sectors;
- :mod:`recurrence.conjecture.known`: the known formula (Theorem 1, Fukui–Ishibashi) and the comparison;
- :mod:`recurrence.conjecture.heldout`: the checks on rings the fit never saw;
- :mod:`recurrence.conjecture.record`: the typed record, its JSON, text, sympy and LaTeX forms;
- :mod:`recurrence.conjecture.core`: :func:`conjecture`, which runs it all;
- :mod:`recurrence.cli.conjecture`: the ``recurrence conjecture`` command.

The package itself is callable, ``recurrence.conjecture(...)`` being :func:`conjecture` whether the root
re-exported the function or Python bound the subpackage there.
"""

from __future__ import annotations

import importlib
import sys
import types
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from recurrence.conjecture.core import conjecture
    from recurrence.conjecture.record import Conjecture

__all__ = ["Conjecture", "conjecture"]

_EXPORTS = {"conjecture": "recurrence.conjecture.core", "Conjecture": "recurrence.conjecture.record"}


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'recurrence.conjecture' has no attribute {name!r}")
    return getattr(importlib.import_module(module), name)


class _CallableModule(types.ModuleType):
    """This package, callable as :func:`conjecture` (its engines imported at the first call)."""

    def __call__(self, *args: Any, **kwargs: Any) -> Conjecture:
        from recurrence.conjecture.core import conjecture

        return conjecture(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
