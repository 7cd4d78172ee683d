"""Claims files and the modules beside them: each file loaded with a snapshot of its own folder.

A claims file (:func:`recurrence.claims.load_claims`) may import the Python
modules and packages that sit beside it, when it is loaded or inside a check
(``def check(sector): from helpers import LIMIT``), with no ``PYTHONPATH``.
Each load takes a :class:`Snapshot` of every Python source that an import from
the file's folder can reach (``name.py``, packages and plain folders of
identifier names, recursively) and runs the file and each such module, the first
time it is imported, from that snapshot under a name of its own
(``recurrence_claims_<digits>.helpers``).  So

- two claims files in different folders that each ``import helpers`` each get
  their own ``helpers``;
- loading a file again after a module beside it was edited runs the edited
  module (nothing is served from an earlier load);
- nothing is added to ``sys.path``, and no plain module name to ``sys.modules``.

A module is imported by the file's own ``import`` statements, wherever they
are (the file and its modules get an ``__import__`` that looks in the
snapshot first, then everywhere else as usual).  The snapshot's
:attr:`~Snapshot.digest` covers the whole source of every module of the folder
that the claims file reaches (:attr:`~Snapshot.reachable`): those it names in
an ``import`` statement anywhere, at module level or inside a function, or in
``__import__("name")`` / ``importlib.import_module("name")`` with a literal
name, and those that these reach in turn, parent packages included.  So a
helper imported inside a check, or a function of it looked up by
``getattr(helpers, "name")``, is covered; and since the code that runs is read
from the snapshot, it is exactly the code the digest covers
(:mod:`recurrence.verify.fingerprint` joins it to the fingerprint of each claim of the
file).  A module of the folder that would be imported by a name computed at run
time (outside :attr:`~Snapshot.reachable`) is refused with an ``ImportError``
rather than run unfingerprinted.  Editing a module a claims file reaches
therefore recomputes every claim of that file, and an unrelated file beside it
none; editing the claims file recomputes only the claims whose code changed.
Comments and layout of the modules do not count (their syntax trees are
hashed).  What a check reads from other files at run time is not covered.

Examples
--------
>>> import tempfile, pathlib
>>> folder = pathlib.Path(tempfile.mkdtemp())
>>> _ = (folder / "helpers.py").write_text("LIMIT = 3\\n")
>>> _ = (folder / "mine.py").write_text("import helpers\\n")
>>> _ = (folder / "unrelated.py").write_text("X = 1\\n")
>>> snap = Snapshot(folder / "mine.py")
>>> sorted(snap.modules), snap.own, sorted(snap.reachable)
(['helpers', 'mine', 'unrelated'], 'mine', ['helpers', 'mine'])
>>> module = snap.load()
>>> module.helpers.LIMIT, module.helpers.__name__ == snap.name + ".helpers"
(3, True)
"""

from __future__ import annotations

import ast
import builtins
import hashlib
import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import itertools
import keyword
import os
import sys
import types
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from recurrence.errors import ClaimFileError

__all__ = ["MAX_BYTES", "MAX_FILES", "PREFIX", "ClaimFileError", "Snapshot", "portable_name", "snapshot_files",
           "snapshot_of"]

PREFIX = "recurrence_claims_"
"""How the module names of every snapshot begin."""

MAX_FILES = 2000
"""The most Python files a claims file's folder may hold (within reach of an import)."""

MAX_BYTES = 64 * 2**20
"""The most bytes of Python source a claims file's folder may hold (within reach of an import)."""

_SKIPPED = frozenset({"__pycache__", "recurrence"})
"""Names never taken from the folder: bytecode caches, and this package (its classes identify claims)."""

_count = itertools.count()
_SNAPSHOTS: dict[str, Snapshot] = {}
"""Every snapshot loaded in this process, by module name (their modules stay for pickling by reference)."""


@dataclass(frozen=True)
class _Module:
    """One module of a snapshot: its file, its source (``None`` for a folder without ``__init__.py``) and
    whether it is a package."""

    path: Path
    source: bytes | None
    package: bool


class Snapshot:
    """The claims file at ``path`` and every Python module its folder offers to an import, read once.

    Attributes
    ----------
    name : str
        The module name the snapshot's modules live under (unique in the process).
    modules : dict of str to _Module
        By dotted name relative to the folder (``"helpers"``, ``"pkg.rules"``).
    own : str
        The claims file's own module name in :attr:`modules`.
    reachable : frozenset of str
        The modules the claims file reaches by the imports it spells out (see the module docstring).
    digest : str
        SHA-256 of the reachable modules but the claims file itself: names, kinds and syntax trees.

    Raises
    ------
    ClaimFileError
        If the folder holds more than :data:`MAX_FILES` files or :data:`MAX_BYTES` bytes of Python within
        reach, or a file of it cannot be read.
    """

    def __init__(self, path: str | os.PathLike[str], source: bytes | None = None) -> None:
        self.file = Path(path).resolve()
        self.root = self.file.parent
        self.modules = _read_folder(self.root)
        self.own = self._own(source)
        self.name = f"{PREFIX}{hashlib.sha256(str(self.file).encode()).hexdigest()[:12]}_{next(_count)}"
        self.tops = frozenset(m for m in self.modules if "." not in m and m not in sys.builtin_module_names)
        self.reachable = _reachable(self.modules, self.own)
        self.digest = _digest({k: self.modules[k] for k in self.reachable if k != self.own})
        self.builtins = {**vars(builtins), "__import__": self._import}

    def _own(self, source: bytes | None) -> str:
        """The claims file's module name: its stem when an import of that name finds it, else ``__claims__``."""
        stem = self.file.stem
        found = self.modules.get(stem)
        if found is not None and found.path == self.file:
            if source is not None and source != found.source:  # the file changed since it was read
                raise ClaimFileError(f"the claims file {self.file} changed while it was read; run again")
            return stem
        if source is None:
            source = self.file.read_bytes()
        self.modules["__claims__"] = _Module(self.file, source, False)
        return "__claims__"

    def load(self) -> types.ModuleType:
        """Run the claims file (and what it imports) from the snapshot; its module.

        On any error every module of the snapshot is forgotten again and the error is raised.
        """
        root = types.ModuleType(self.name, f"The claims file {self.file} and the modules beside it.")
        root.__path__ = []
        sys.modules[self.name] = root
        _SNAPSHOTS[self.name] = self
        _install_finder()
        try:
            return importlib.import_module(f"{self.name}.{self.own}")
        except BaseException:
            self.forget()
            raise

    def forget(self) -> None:
        """Remove the snapshot's modules from ``sys.modules``."""
        _SNAPSHOTS.pop(self.name, None)
        for name in [n for n in sys.modules if n == self.name or n.startswith(self.name + ".")]:
            del sys.modules[name]

    def _import(self, name: str, globals: dict[str, Any] | None = None, locals: Any = None,
                fromlist: Sequence[str] | None = (), level: int = 0) -> types.ModuleType:
        """``__import__`` of the snapshot's code: a module of the folder first, anything else as usual."""
        top = name.partition(".")[0]
        if level == 0 and top in self.tops:
            module = builtins.__import__(f"{self.name}.{name}", globals, locals, fromlist, 0)
            return module if fromlist else sys.modules[f"{self.name}.{top}"]
        return builtins.__import__(name, globals, locals, fromlist, level)


def snapshot_of(module_name: str | None) -> Snapshot | None:
    """The snapshot a module of a claims file's folder belongs to, or ``None``.

    >>> snapshot_of("recurrence.claims") is None
    True
    """
    if not module_name or not module_name.startswith(PREFIX):
        return None
    return _SNAPSHOTS.get(module_name.partition(".")[0])


def portable_name(module_name: str) -> str:
    """A module's name without the part that differs from load to load (``<claims>.helpers``).

    >>> portable_name("recurrence_claims_0123456789ab_7.helpers"), portable_name("numpy")
    ('<claims>.helpers', 'numpy')
    """
    if not module_name.startswith(PREFIX):
        return module_name
    rest = module_name.partition(".")[2]
    return "<claims>" + (f".{rest}" if rest else "")


# --- reading a folder ----------------------------------------------------------------------------


def _read_folder(root: Path) -> dict[str, _Module]:
    """Every module an import from ``root`` can reach, as Python finds them (a package before a module of
    the same name, a module before a plain folder)."""
    out: dict[str, _Module] = {}
    budget = [MAX_FILES, MAX_BYTES]
    _read_into(root, "", out, budget, {root.resolve()})
    return out


def _read_into(folder: Path, prefix: str, out: dict[str, _Module], budget: list[int], seen: set[Path]) -> None:
    try:
        entries = sorted(os.scandir(folder), key=lambda e: e.name)
    except OSError as exc:
        raise ClaimFileError(f"cannot read the folder {folder}: {exc.strerror or exc}") from None
    for entry in entries:
        stem, suffix = os.path.splitext(entry.name)
        if suffix == ".py" and _is_name(stem) and stem != "__init__" and _is_file(entry):
            out.setdefault(prefix + stem, _Module(Path(entry.path), _read(Path(entry.path), budget), False))
    for entry in entries:
        if not _is_name(entry.name) or not _is_dir(entry):
            continue
        real = Path(entry.path).resolve()
        if real in seen:
            continue
        init = Path(entry.path) / "__init__.py"
        name = prefix + entry.name
        if init.is_file():
            out[name] = _Module(init, _read(init, budget), True)
        elif name not in out:
            out[name] = _Module(Path(entry.path), None, True)
        else:
            continue  # a module of that name comes first; the folder is not reachable
        _read_into(Path(entry.path), name + ".", out, budget, seen | {real})


def _is_name(text: str) -> bool:
    return text.isidentifier() and not keyword.iskeyword(text) and text not in _SKIPPED


def _is_file(entry: os.DirEntry[str]) -> bool:
    try:
        return entry.is_file()
    except OSError:
        return False


def _is_dir(entry: os.DirEntry[str]) -> bool:
    try:
        return entry.is_dir()
    except OSError:
        return False


def _read(path: Path, budget: list[int]) -> bytes:
    budget[0] -= 1
    if budget[0] < 0:
        raise ClaimFileError(f"the folder of the claims file holds more than {MAX_FILES} Python files an import "
                             "could reach; put the claims file and its modules in a folder of their own")
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise ClaimFileError(f"cannot read {path}: {exc.strerror or exc}") from None
    budget[1] -= len(data)
    if budget[1] < 0:
        raise ClaimFileError(f"the folder of the claims file holds more than {MAX_BYTES // 2**20} MiB of Python an "
                             "import could reach; put the claims file and its modules in a folder of their own")
    return data


def _reachable(modules: dict[str, _Module], start: str) -> frozenset[str]:
    """The modules ``start`` reaches by the imports it spells out, and those they reach, parents included."""
    todo, seen = [start], set[str]()
    while todo:
        name = todo.pop()
        if name in seen or name not in modules:
            continue
        seen.add(name)
        todo += _parents(name)
        m = modules[name]
        try:
            tree = ast.parse(m.source or b"")
        except (SyntaxError, ValueError):  # it raises when it runs
            continue
        package = name if m.package else name.rpartition(".")[0]
        for node in ast.walk(tree):
            for target in _named_imports(node, package):
                todo += [*_parents(target), target]
    return frozenset(seen)


def _parents(name: str) -> list[str]:
    parts = name.split(".")
    return [".".join(parts[:i]) for i in range(1, len(parts))]


def _named_imports(node: ast.AST, package: str) -> list[str]:
    """The module names one node imports: ``import a.b``, ``from .a import b`` (``a`` and ``a.b``), and
    ``__import__`` or ``import_module`` called with a literal name."""
    if isinstance(node, ast.Import):
        return [a.name for a in node.names]
    if isinstance(node, ast.ImportFrom):
        base = node.module or ""
        if node.level:
            anchor = package.split(".")[: max(0, len(package.split(".")) - node.level + 1)] if package else []
            base = ".".join([*anchor, *([base] if base else [])])
        return [base, *(f"{base}.{a.name}" if base else a.name for a in node.names)]
    if isinstance(node, ast.Call) and node.args and isinstance(node.args[0], ast.Constant) \
            and isinstance(node.args[0].value, str):
        func = node.func
        called = func.id if isinstance(func, ast.Name) else func.attr if isinstance(func, ast.Attribute) else ""
        if called in ("__import__", "import_module"):
            return [node.args[0].value]
    return []


def _digest(modules: dict[str, _Module]) -> str:
    """SHA-256 of the modules' names, kinds and syntax trees (raw bytes for a file that does not parse)."""
    h = hashlib.sha256()
    for name in sorted(modules):
        m = modules[name]
        h.update(f"{name}\x00{'package' if m.package else 'module'}\x00".encode())
        if m.source is None:
            h.update(b"folder\x00")
            continue
        try:
            h.update(ast.dump(ast.parse(m.source)).encode())
        except (SyntaxError, ValueError):
            h.update(m.source)
        h.update(b"\x00")
    return h.hexdigest()


# --- importing from a snapshot -------------------------------------------------------------------


class _Finder(importlib.abc.MetaPathFinder):
    """Finds the modules of every loaded snapshot, by name, and nothing else."""

    def find_spec(self, fullname: str, path: Sequence[str] | None = None,
                  target: types.ModuleType | None = None) -> importlib.machinery.ModuleSpec | None:
        snap = snapshot_of(fullname)
        rest = fullname.partition(".")[2]
        if snap is None or not rest or rest not in snap.modules:
            return None
        m = snap.modules[rest]
        spec = importlib.util.spec_from_loader(fullname, _Loader(snap, rest), origin=str(m.path),
                                               is_package=m.package)
        if spec is not None and m.source is not None:
            spec.has_location = True
        return spec


class _Loader(importlib.abc.Loader):
    """Runs one module of a snapshot from the snapshot's source, with the snapshot's ``__import__``."""

    def __init__(self, snap: Snapshot, name: str) -> None:
        self.snap, self.name = snap, name

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> types.ModuleType | None:
        return None

    def exec_module(self, module: types.ModuleType) -> None:
        if self.name not in self.snap.reachable:
            raise ImportError(f"{self.snap.root / self.name.replace('.', os.sep)} beside the claims file "
                              f"{self.snap.file} is imported by a name the file does not spell out; import it "
                              "by name (import, or import_module with a literal) so that the fingerprint covers it")
        m = self.snap.modules[self.name]
        module.__builtins__ = self.snap.builtins  # type: ignore[attr-defined]
        if m.source is None:
            return
        module.__file__ = str(m.path)
        exec(compile(m.source, str(m.path), "exec", dont_inherit=True), module.__dict__)

    def get_source(self, fullname: str) -> str | None:
        """The snapshot's source, for tracebacks."""
        source = self.snap.modules[self.name].source
        return None if source is None else importlib.util.decode_source(source)


_FINDER = _Finder()


def snapshot_files() -> frozenset[Path]:
    """The file of every module that a loaded claims file's snapshot holds (sub-packages included).

    >>> isinstance(snapshot_files(), frozenset)
    True
    """
    return frozenset(m.path.resolve() for s in list(_SNAPSHOTS.values()) for m in s.modules.values())


def _install_finder() -> None:
    if _FINDER not in sys.meta_path:
        sys.meta_path.insert(0, _FINDER)
