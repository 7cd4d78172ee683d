"""The modules a stored result depends on: the import closure, inside the package, of the code that computes it.

A result is only as trustworthy as the list of modules its fingerprint covers,
so that list is not kept by hand: :func:`import_closure` reads the package's
import statements (nothing is imported) from the roots of each path — the
exhaustive sweep (:data:`ROOTS`) and the sampled sweep (:data:`SAMPLED_ROOTS`) —
and every parent package of a module reached, whose ``__init__`` runs first.
:func:`closure_digest` hashes the source files of a closure; the fingerprints
(:mod:`recurrence.verify.fingerprint`) are built on it.

Examples
--------
>>> "recurrence.orbits" in engine_modules() and "recurrence.verify.report" not in engine_modules()
True
"""

from __future__ import annotations

import ast
import hashlib
from collections.abc import Iterable, Iterator
from functools import cache
from pathlib import Path

__all__ = ["ROOTS", "SAMPLED_ROOTS", "WALKED", "closure_digest", "engine_modules", "import_closure",
           "modules_digest", "package_files", "sampled_modules"]

ROOTS = ("recurrence.verify.exhaustive", "recurrence.verify.sweep")
"""The exhaustive sweep (its strategy and the sweep that runs it), whose import closure inside the package
every fingerprint covers."""

WALKED = ("recurrence.claims",)
"""The modules of the closure covered claim by claim instead of by their source: the registry of the
built-in claims, each of which is fingerprinted by the code its ``applies`` and ``check`` reach (the walk of
:func:`recurrence.verify.fingerprint.code_digest`), so that editing one built-in claim recomputes that claim
alone.  Its other code (the :class:`~recurrence.claims.Claim` record, name lookup, loading files) decides which
claims run, not what their outcomes are.  The modules it imports stay in the closure, so their source is
covered."""

SAMPLED_ROOTS = ("recurrence.verify.sampled", "recurrence.verify.sweep")
"""The sampled sweep (its strategy and the sweep that runs it), whose import closure keys a sampled result
besides (:meth:`recurrence.verify.sampled_grid.SampledGrid.key`)."""


def _package_dir() -> Path:
    return Path(__file__).resolve().parent.parent


@cache
def engine_modules() -> tuple[str, ...]:
    """The modules whose source every fingerprint covers, sorted: the import closure of :data:`ROOTS`
    (:func:`import_closure`) but :data:`WALKED`.

    >>> {"recurrence.model", "recurrence.rules", "recurrence.verify.sweep"} <= set(engine_modules())
    True
    """
    return tuple(m for m in import_closure(ROOTS) if m not in WALKED)


@cache
def sampled_modules() -> tuple[str, ...]:
    """Every module of the package that the sampled sweep may import, sorted (the closure of :data:`SAMPLED_ROOTS`).

    >>> "recurrence.verify.sampling" in sampled_modules()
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
    files = package_files(base)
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




def package_files(base: Path) -> dict[str, Path]:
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
    files = package_files(_package_dir() if package_dir is None else package_dir)
    h = hashlib.sha256()
    for name in sorted(names):
        h.update(name.encode() + b"\x00")
        h.update(files[name].read_bytes())
    return h.hexdigest()


