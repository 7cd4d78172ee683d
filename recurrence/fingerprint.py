"""Fingerprints of the code that computes a claim's verdict, so a stored result is never stale.

A claim's fingerprint hashes

- the *engine*: the package version and the source files of every module of the
  package that the sweep may import (:func:`engine_modules`): the import closure
  of :data:`ROOTS`, found by reading the package's source (:func:`import_closure`),
  so that code moved into any module the sweep reaches is covered without a list
  kept by hand;
- the claim itself: the bytecode, constants, defaults and closures of its
  ``applies`` and ``check``, and, transitively, of every function, class and
  value they reach by name outside the engine and outside installed libraries
  (a user's claims file and its helpers);
- for a claim of a claims file, the digest of the modules beside the file
  (:attr:`recurrence.claimfiles.Snapshot.digest`): whatever a check imports from
  there, at load time, inside a function or through ``getattr``.

Editing the package's computing code changes every fingerprint; editing one
claim of a claims file changes only that claim's; editing a module beside a
claims file changes the fingerprints of that file's claims.  Comments and
docstrings of a claim's code do not count.

Examples
--------
>>> from recurrence.claims import claim
>>> len(claim_fingerprint(claim("prop1")))
32
>>> claim_fingerprint(claim("prop1")) != claim_fingerprint(claim("lemma2"))
True
"""

from __future__ import annotations

import ast
import functools
import hashlib
import importlib
import importlib.metadata
import re
import sys
import sysconfig
import types
from collections.abc import Iterable, Iterator
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

from recurrence.claimfiles import portable_name, snapshot_of

if TYPE_CHECKING:
    from recurrence.claims import Claim

__all__ = [
    "ROOTS",
    "SAMPLED_ROOTS",
    "WALKED",
    "claim_fingerprint",
    "closure_digest",
    "code_digest",
    "engine_digest",
    "engine_modules",
    "import_closure",
    "modules_digest",
    "sampled_modules",
]

_ADDRESS = re.compile(r" at 0x[0-9a-fA-F]+")


@cache
def engine_digest() -> str:
    """SHA-256 of the package version and the source files of :func:`engine_modules`."""
    from recurrence import __version__

    h = hashlib.sha256(f"recurrence {__version__}; python {sys.version_info[:2]}".encode())
    h.update(closure_digest(ROOTS).encode())
    return h.hexdigest()


# --- the modules a result depends on: the import closure, found in the package's source ----------

ROOTS = ("recurrence.sweep",)
"""The exhaustive sweep, whose import closure inside the package every fingerprint covers."""

WALKED = ("recurrence.claims",)
"""The modules of the closure covered claim by claim instead of by their source: the registry of the
built-in claims, each of which is fingerprinted by the code its ``applies`` and ``check`` reach (the walk of
:func:`code_digest`), so that editing one built-in claim recomputes that claim alone.  Its other code (the
:class:`~recurrence.claims.Claim` record, name lookup, loading files) decides which claims run, not what
their outcomes are.  The modules it imports stay in the closure, so their source is covered."""

SAMPLED_ROOTS = ("recurrence.sampled",)
"""The sampled sweep, whose import closure keys a sampled result besides (:mod:`recurrence.sampled`)."""


def _package_dir() -> Path:
    return Path(__file__).resolve().parent


@cache
def engine_modules() -> tuple[str, ...]:
    """The modules whose source every fingerprint covers, sorted: the import closure of :data:`ROOTS`
    (:func:`import_closure`) but :data:`WALKED`.

    >>> {"recurrence.model", "recurrence.rules", "recurrence.statespace", "recurrence.sweep"} <= set(engine_modules())
    True
    """
    return tuple(m for m in import_closure(ROOTS) if m not in WALKED)


@cache
def sampled_modules() -> tuple[str, ...]:
    """Every module of the package that the sampled sweep may import, sorted (the closure of :data:`SAMPLED_ROOTS`).

    >>> set(engine_modules()) < set(sampled_modules())
    True
    """
    return tuple(m for m in import_closure(SAMPLED_ROOTS) if m not in WALKED)


def import_closure(roots: Iterable[str], package_dir: Path | None = None) -> tuple[str, ...]:
    """The modules of the package that ``roots`` import, directly or not, the roots and every parent
    package included, found in the source (nothing is imported).

    Every ``import`` statement counts wherever it is (at module level or inside a function, which runs
    when called) except under ``if TYPE_CHECKING:`` (it never runs, so the code it names computes
    nothing); ``from P import X`` is the module ``P.X`` when there is one, else the module that
    ``P``'s lazy ``_EXPORTS`` table names for ``X`` (else ``P`` alone).

    >>> import_closure(["recurrence.theorem"])
    ('recurrence', 'recurrence.errors', 'recurrence.model', 'recurrence.theorem', 'recurrence.validate')
    """
    base = _package_dir() if package_dir is None else package_dir
    files = _package_files(base)
    todo, seen = list(roots), set[str]()
    while todo:
        name = todo.pop()
        if name in seen or name not in files:
            continue
        seen.add(name)
        parts = name.split(".")
        todo += [".".join(parts[:i]) for i in range(1, len(parts))]
        todo += _imports_of(name, files)
    return tuple(sorted(seen))


def _package_files(base: Path) -> dict[str, Path]:
    """Every module of the package (named as imported) and its source file."""
    top = base.name
    out = {}
    for path in sorted(base.rglob("*.py")):
        rel = path.relative_to(base).with_suffix("").parts
        if "__pycache__" in rel:
            continue
        parts = (top, *rel[:-1]) if rel[-1] == "__init__" else (top, *rel)
        out[".".join(parts)] = path
    return out


def _imports_of(name: str, files: dict[str, Path]) -> list[str]:
    path = files[name]
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = []
    for node in _statements(path.read_bytes(), str(path)):
        if isinstance(node, ast.Import):
            out += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, *([base] if base else [])])
            out.append(base)
            for a in node.names:
                out.append(_from_name(base, a.name, files))
    return [m for m in out if m in files]


def _from_name(base: str, name: str, files: dict[str, Path]) -> str:
    """What ``from base import name`` loads: the submodule, or the module a lazy ``_EXPORTS`` names."""
    if f"{base}.{name}" in files:
        return f"{base}.{name}"
    return _lazy_exports(files[base].read_bytes(), str(files[base])).get(name, base) if base in files else base


@cache
def _statements(source: bytes, filename: str) -> tuple[ast.Import | ast.ImportFrom, ...]:
    """The import statements of a source that run (see :func:`import_closure`), parsed once per content."""
    return tuple(n for n in _run_nodes(ast.parse(source, filename)) if isinstance(n, ast.Import | ast.ImportFrom))


@cache
def _lazy_exports(source: bytes, init: str) -> dict[str, str]:
    """A package's ``_EXPORTS`` table (name -> module), read from its source; empty without one."""
    for node in ast.parse(source).body:
        target: ast.expr
        value: ast.expr | None
        if isinstance(node, ast.AnnAssign):
            target, value = node.target, node.value
        elif isinstance(node, ast.Assign) and len(node.targets) == 1:
            target, value = node.targets[0], node.value
        else:
            continue
        if isinstance(target, ast.Name) and target.id == "_EXPORTS" and value is not None:
            # the package's own table: a dict display of strings and dict.fromkeys, evaluated with nothing else
            table = eval(compile(ast.Expression(value), str(init), "eval"), {"__builtins__": {}, "dict": dict})
            return {str(k): str(v) for k, v in table.items()}
    return {}


def _run_nodes(tree: ast.AST) -> Iterator[ast.AST]:
    """Every statement, nested ones included (in functions, classes, branches, handlers, cases), but not
    those under ``if TYPE_CHECKING:`` (its ``else`` runs and is kept).  An import is a statement, so
    expressions need not be entered."""
    stack = [tree]
    while stack:
        node = stack.pop()
        yield node
        if isinstance(node, ast.If) and _is_type_checking(node.test):
            stack += node.orelse
            continue
        for name in ("body", "orelse", "finalbody", "handlers", "cases"):
            block = getattr(node, name, None)
            if isinstance(block, list):
                stack += [n for n in block if isinstance(n, ast.stmt | ast.excepthandler | ast.match_case)]


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def closure_digest(roots: Iterable[str], package_dir: Path | None = None) -> str:
    """SHA-256 of the source files of the import closure of ``roots`` (in the package at ``package_dir``,
    by default this one).

    >>> closure_digest(ROOTS) == modules_digest(engine_modules())
    True
    """
    return modules_digest([m for m in import_closure(roots, package_dir) if m not in WALKED], package_dir)


def modules_digest(names: Iterable[str], package_dir: Path | None = None) -> str:
    """SHA-256 of the source files of these package modules, by name."""
    files = _package_files(_package_dir() if package_dir is None else package_dir)
    h = hashlib.sha256()
    for name in sorted(names):
        h.update(name.encode() + b"\x00")
        h.update(files[name].read_bytes())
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
    if not module_name or module_name in engine_modules():
        return False
    if module_name == "recurrence" or module_name.startswith("recurrence.") or snapshot_of(module_name):
        return True
    if module_name.split(".")[0] in _distributions() or module_name in sys.builtin_module_names:
        return False
    module = sys.modules.get(module_name)
    path = getattr(module, "__file__", None)
    if path is None:
        return module_name == "__main__" or module is None
    return not str(Path(path).resolve()).startswith(_library_dirs())


def _made_elsewhere(fn: types.FunctionType) -> bool:
    """Whether a function of an engine module was not compiled from that module's file (made by ``exec``, or
    in a doctest), so that the source digest does not cover it."""
    if fn.__module__ not in engine_modules():
        return False
    module = sys.modules.get(fn.__module__)
    path = getattr(module, "__file__", None)
    return path is None or Path(fn.__code__.co_filename).resolve() != Path(path).resolve()


class _Digest:
    """One transitive walk; ``seen`` stops cycles and repeats."""

    def __init__(self, h: Any) -> None:
        self.h, self.seen, self.alive = h, set[int](), list[object]()  # alive: no id is reused mid-walk
        self.folders = set[str]()  # the claims files' snapshots whose code the walk entered

    def folder(self, module_name: str | None) -> None:
        """Hash, once, the modules beside the claims file that ``module_name`` belongs to (if any)."""
        snap = snapshot_of(module_name)
        if snap is not None and snap.name not in self.folders:
            self.folders.add(snap.name)
            self.put("modules beside the claims file", snap.digest)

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
            self.put("module", portable_name(obj.__name__))
            self.folder(obj.__name__)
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
        if not _in_scope(fn.__module__) and not _made_elsewhere(fn):  # a library or engine function: its name
            self.put("function", fn.__module__, fn.__qualname__)
            return
        self.put("function", fn.__qualname__)  # not the module: a claims file may move
        self.folder(fn.__module__)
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
            self.put("module", portable_name(obj.__name__))
            self.folder(obj.__name__)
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
        self.folder(cls.__module__)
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
