"""Fingerprints of the code that computes a claim's verdict, so a stored result is never stale.

A claim's fingerprint hashes

- the *engine*: the package version and the source files of the modules that
  define the rule ``T`` and the state-space engine (:data:`ENGINE_MODULES`);
- the claim itself: the bytecode, constants, defaults and closures of its
  ``applies`` and ``check``, and, transitively, of every function, class and
  value they reach by name outside the engine and outside installed libraries
  (the helpers of :mod:`recurrence.claims`, or of a user's claims file).

Editing the rule changes every fingerprint; editing one claim, or a helper
only it uses, changes only that claim's.  Comments and docstrings do not count.

Examples
--------
>>> from recurrence.claims import claim
>>> len(claim_fingerprint(claim("prop1")))
32
>>> claim_fingerprint(claim("prop1")) != claim_fingerprint(claim("lemma2"))
True
"""

from __future__ import annotations

import functools
import hashlib
import importlib
import importlib.metadata
import re
import sys
import sysconfig
import types
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from recurrence.claims import Claim

__all__ = ["ENGINE_MODULES", "claim_fingerprint", "code_digest", "engine_digest"]

ENGINE_MODULES = (
    "recurrence.model", "recurrence.rules", "recurrence.indexing", "recurrence.batch", "recurrence.graph",
    "recurrence.statespace", "recurrence.symmetry", "recurrence.quotient", "recurrence.patterns",
    "recurrence.theorem", "recurrence.predictions", "recurrence.sector", "recurrence.records", "recurrence.sweep",
)
"""The modules whose source every fingerprint covers: the rule, the engine, the sector view, the records and
the sweep that turns checks into outcomes."""

_ADDRESS = re.compile(r" at 0x[0-9a-fA-F]+")


@cache
def engine_digest() -> str:
    """SHA-256 of the package version and the engine modules' source files."""
    from recurrence import __version__

    h = hashlib.sha256(f"recurrence {__version__}; python {sys.version_info[:2]}".encode())
    for name in ENGINE_MODULES:
        module = importlib.import_module(name)
        h.update(name.encode())
        h.update(Path(module.__file__ or "").read_bytes())
    return h.hexdigest()


def claim_fingerprint(claim: Claim) -> str:
    """The fingerprint under which a claim's results are stored: 32 hex digits."""
    h = hashlib.sha256(engine_digest().encode())
    h.update(f"{claim.name}|{claim.level}".encode())
    if claim.rules != ("tollbooth",):  # the paper's rule alone keeps the fingerprints claims had before rules
        h.update(("|rules=" + ",".join(claim.rules)).encode())
    h.update(code_digest(claim.applies).encode())
    h.update(code_digest(claim.check).encode())
    return h.hexdigest()[:32]


def code_digest(obj: object) -> str:
    """SHA-256 of a callable's code and of everything it reaches by name (see the module docstring).

    >>> code_digest(lambda ring, cars: cars > 1) == code_digest(lambda ring, cars: cars > 1)
    True
    >>> code_digest(lambda ring, cars: cars > 1) == code_digest(lambda ring, cars: cars > 2)
    False
    """
    h = hashlib.sha256()
    _Digest(h).value(obj)
    return h.hexdigest()


@cache
def _library_dirs() -> tuple[str, ...]:
    paths = sysconfig.get_paths()
    dirs = {paths[k] for k in ("stdlib", "platstdlib", "purelib", "platlib") if k in paths}
    return tuple(str(Path(d).resolve()) for d in dirs)


@cache
def _distributions() -> frozenset[str]:
    """Top-level names of every installed distribution but this package (numpy wherever it lives)."""
    return frozenset(importlib.metadata.packages_distributions()) - {"recurrence"}


def _in_scope(module_name: str | None) -> bool:
    """Whether code of this module is hashed: the package's non-engine modules and user code."""
    if not module_name or module_name in ENGINE_MODULES:
        return False
    if module_name == "recurrence" or module_name.startswith("recurrence."):
        return True
    if module_name.split(".")[0] in _distributions() or module_name in sys.builtin_module_names:
        return False
    module = sys.modules.get(module_name)
    path = getattr(module, "__file__", None)
    if path is None:
        return module_name == "__main__" or module is None
    return not str(Path(path).resolve()).startswith(_library_dirs())


class _Digest:
    """One transitive walk; ``seen`` stops cycles and repeats."""

    def __init__(self, h: Any) -> None:
        self.h, self.seen, self.alive = h, set[int](), list[object]()  # alive: no id is reused mid-walk

    def put(self, *parts: object) -> None:
        for p in parts:
            self.h.update(f"{p}\x00".encode())

    def value(self, obj: object) -> None:
        if isinstance(obj, (type(None), bool, int, float, complex, str, bytes)):
            self.put(type(obj).__name__, repr(obj))
            return
        if id(obj) in self.seen:
            self.put("seen", getattr(obj, "__qualname__", type(obj).__name__))
            return
        self.seen.add(id(obj))
        self.alive.append(obj)
        if isinstance(obj, (tuple, list, frozenset, set)):
            self.put(type(obj).__name__, len(obj))
            for item in sorted(obj, key=repr) if isinstance(obj, (set, frozenset)) else obj:
                self.value(item)
        elif isinstance(obj, dict):
            self.put("dict", len(obj))
            for k, v in sorted(obj.items(), key=lambda kv: repr(kv[0])):
                self.value(k)
                self.value(v)
        elif isinstance(obj, types.ModuleType):
            self.put("module", obj.__name__)
        elif isinstance(obj, functools.partial):
            self.put("partial")
            self.value(obj.func)
            self.value(obj.args)
            self.value(obj.keywords)
        elif isinstance(obj, (staticmethod, classmethod)):
            self.value(obj.__func__)
        elif isinstance(obj, property):
            for f in (obj.fget, obj.fset, obj.fdel):
                self.value(f)
        elif isinstance(obj, functools.cached_property):
            self.value(obj.func)
        elif isinstance(obj, types.MethodType):
            self.value(obj.__func__)
            self.value(obj.__self__)
        elif isinstance(obj, types.FunctionType):
            self.function(obj)
        elif callable(obj) and hasattr(obj, "__wrapped__"):  # functools.cache, lru_cache, wraps
            self.put("wrapper", type(obj).__qualname__)
            self.value(obj.__wrapped__)
        elif type(obj).__module__ == "numpy" and hasattr(obj, "tobytes") and hasattr(obj, "dtype"):
            self.put("array", obj.dtype, getattr(obj, "shape", ()))
            self.h.update(obj.tobytes())
        elif isinstance(obj, type):
            self.klass(obj)
        else:
            self.instance(obj)

    def function(self, fn: types.FunctionType) -> None:
        if not _in_scope(fn.__module__):  # a library function: its name stands for it
            self.put("function", fn.__module__, fn.__qualname__)
            return
        self.put("function", fn.__qualname__)  # not the module: a claims file may move
        self.code(fn.__code__, fn.__doc__)
        self.value(fn.__defaults__)
        self.value(fn.__kwdefaults__)
        self.value(dict(vars(fn)))
        for cell in fn.__closure__ or ():
            try:
                self.value(cell.cell_contents)
            except ValueError:  # an empty cell
                self.put("empty cell")
        for name in sorted(_names(fn.__code__)):
            if name in fn.__globals__:
                self.put("global", name)
                self.global_value(fn.__globals__[name], fn.__code__)

    def global_value(self, obj: object, code: types.CodeType) -> None:
        if isinstance(obj, types.ModuleType):
            self.put("module", obj.__name__)
            if _in_scope(obj.__name__):  # a user module used as `helpers.f` or `pkg.rules.f`: follow by name
                for name in sorted(_names(code)):
                    if hasattr(obj, name):
                        self.put("attribute", name)
                        self.global_value(getattr(obj, name), code)
        else:
            self.value(obj)

    def code(self, code: types.CodeType, doc: str | None = None) -> None:
        self.put(code.co_code.hex(), code.co_names, code.co_varnames, code.co_freevars, code.co_argcount,
                 code.co_kwonlyargcount, code.co_flags)
        for const in code.co_consts:
            if isinstance(const, types.CodeType):
                self.code(const)
            elif not (doc is not None and const is doc):
                self.value(const)

    def klass(self, cls: type) -> None:
        if not _in_scope(cls.__module__):
            self.put("class", cls.__module__, cls.__qualname__)
            return
        self.put("class", cls.__qualname__)
        for base in cls.__bases__:
            self.value(base)
        for name, attr in sorted(vars(cls).items()):
            if name not in _CLASS_NOISE:
                self.put("attr", name)
                self.value(attr)

    def instance(self, obj: object) -> None:
        """An object: its class and its state (``vars``, slots) for a user's class or a library class
        without a repr of its own; else its repr (a ``Fraction``, a ``Ring``)."""
        cls = type(obj)
        self.value(cls)
        if _in_scope(cls.__module__) or cls.__repr__ is object.__repr__:
            self.put("state")
            self.value(_state(obj))
        else:
            self.put("instance", _ADDRESS.sub("", repr(obj)))


def _names(code: types.CodeType) -> set[str]:
    """Every name a code object and its nested code objects load."""
    out = set(code.co_names)
    for const in code.co_consts:
        if isinstance(const, types.CodeType):
            out |= _names(const)
    return out


_CLASS_NOISE = frozenset({"__dict__", "__weakref__", "__doc__", "__module__", "__qualname__", "__annotations__",
                          "__dataclass_fields__", "__dataclass_params__", "__match_args__", "__slots__",
                          "__firstlineno__", "__static_attributes__", "__hash__"})
"""Class attributes that are bookkeeping, not behaviour (the dataclass fields reach the hash as methods)."""


def _state(obj: object) -> dict[str, object]:
    """An object's attributes, from ``__dict__`` and ``__slots__``."""
    state: dict[str, object] = {}
    if hasattr(obj, "__dict__"):
        state.update(vars(obj))
    for cls in type(obj).__mro__:
        for name in getattr(cls, "__slots__", ()):
            if isinstance(name, str) and hasattr(obj, name) and name not in ("__dict__", "__weakref__"):
                state[name] = getattr(obj, name)
    return state
