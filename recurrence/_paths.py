"""Output paths: a file that could not be written is refused before any work, not after it.

:func:`check_output` is called by every command that writes a file (``verify --store`` and
``--report``, ``scan --csv``, ``plot -o``) and by :class:`~recurrence.store.ResultStore`, before
anything is computed: the name must be a non-empty ``str`` or path whose every component the
file system accepts (``NAME_MAX``, ``PATH_MAX``), its directory must exist and be writable, and
the file, if it exists, must be a writable regular file, not a symbolic link; an output is never
Python code (by its ending, or a file of the package itself) nor an existing results store.
:func:`check_name` is the length check alone,
for files only read.
"""

from __future__ import annotations

import os
from pathlib import Path

from recurrence.errors import ModelError, ModelTypeError
from recurrence.validate import show

__all__ = ["check_name", "check_output"]

_NAME_MAX = 255
"""``NAME_MAX`` when the file system does not say (Linux, macOS and Windows all use 255)."""

_PATH_MAX = 4096
"""``PATH_MAX`` when the file system does not say (Linux)."""


def check_name(path: object, what: str, verb: str = "use") -> Path:
    """``path`` as a :class:`~pathlib.Path` if it is a non-empty name the file system accepts;
    the message of a refusal reads ``cannot <verb> <what> <path>: ...`` (``what`` may be empty).

    >>> check_name("results.sqlite", "the results store")
    PosixPath('results.sqlite')
    >>> check_name("x" * 300, "--report")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    recurrence.errors.ModelError: cannot use --report 'xxxxxxxxxxxxxxxxxxxx'... (300 characters): a part of a file name
    has at most 255 characters, this one 300
    >>> check_name(5, "store")
    Traceback (most recent call last):
    ...
    recurrence.errors.ModelTypeError: store must be a file name (a str or a path), got 5
    """
    name = what or "the output"
    if not isinstance(path, str | os.PathLike):
        raise ModelTypeError(f"{name} must be a file name (a str or a path), got {show(path)}")
    text = os.fspath(path)
    if not isinstance(text, str):
        raise ModelTypeError(f"{name} must be a file name (a str or a path), got {show(path)}")
    if not text.strip() or "\0" in text:
        raise ModelError(f"{name} needs a file name, got {text!r}")
    name_max, path_max = _limits(text)
    longest = max((len(os.fsencode(part)) for part in Path(text).parts), default=0)
    if longest > name_max:
        raise ModelError(f"cannot {verb} {_name(what, _short(text))}: a part of a file name has at most {name_max} "
                         f"characters, this one {longest}")
    if len(os.fsencode(os.path.abspath(text))) >= path_max:
        raise ModelError(f"cannot {verb} {_name(what, _short(text))}: a file name has fewer than {path_max} characters")
    return Path(text)


def check_output(path: object, what: str, verb: str = "write") -> Path:
    """``path`` as a :class:`~pathlib.Path` if a file can be written there (see the module docstring).

    >>> import tempfile, os
    >>> d = tempfile.mkdtemp()
    >>> check_output(os.path.join(d, "out.csv"), "--csv").name
    'out.csv'
    >>> check_output(os.path.join(d, "missing", "out.csv"), "--csv")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    recurrence.errors.ModelError: cannot write --csv .../missing/out.csv: its directory does not exist
    """
    target = check_name(path, what, verb)
    parent = target.parent
    if not parent.is_dir():
        state = f"{parent} is not a directory" if parent.exists() else "does not exist"
        raise ModelError(f"cannot {verb} {_name(what, str(target))}: its directory {state}")
    if target.is_dir():
        raise ModelError(f"cannot {verb} {_name(what, str(target))}: it is a directory")
    problem = _not_ours(target)
    if problem is not None:
        raise ModelError(f"cannot {verb} {_name(what, str(target))}: {problem}")
    if target.exists() and not os.access(target, os.W_OK):
        raise ModelError(f"cannot {verb} {_name(what, str(target))}: permission denied")
    if not target.exists() and not os.access(parent, os.W_OK | os.X_OK):
        raise ModelError(f"cannot {verb} {_name(what, str(target))}: its directory {parent} is not writable")
    return target


_CODE = (".py", ".pyc", ".pyi", ".pyw")
"""The endings of Python code: an output never overwrites code, nor creates a file that looks like it."""

_SQLITE = b"SQLite format 3\0"
"""The first bytes of an SQLite database (a results store)."""


def _not_ours(target: Path) -> str | None:
    """Why an output may not be written at ``target`` (a phrase), or ``None``: it is a symbolic link (which
    would be followed), not a regular file (a fifo would block), Python code, a file of the installed
    package, or a results store."""
    if target.is_symlink():
        return "it is a symbolic link (give the file it points to, or another name)"
    if target.exists() and not target.is_file():
        return "it is not a regular file"
    if target.suffix.lower() in _CODE:
        return "an output is never written over or as Python code"
    package = Path(__file__).resolve().parent
    if package == target.resolve().parent or package in target.resolve().parents:
        return f"it is inside the installed package {package}"
    if target.exists():
        try:
            with open(target, "rb") as f:
                head = f.read(len(_SQLITE))
        except OSError:
            head = b""
        if head == _SQLITE:
            return "it is a results store (an SQLite database)"
    return None


def _name(what: str, path: str) -> str:
    """``what`` and ``path``, or ``path`` alone when ``what`` is empty."""
    return f"{what} {path}" if what else path


def _short(text: str) -> str:
    """``text`` quoted, cut to 24 characters and its length when longer."""
    return repr(text) if len(text) <= 24 else f"{text[:20]!r}... ({len(text)} characters)"


def _limits(text: str) -> tuple[int, int]:
    """``NAME_MAX`` and ``PATH_MAX`` of the nearest existing directory of ``text``."""
    here = Path(os.path.abspath(text)).parent
    while not _is_dir(here) and here != here.parent:
        here = here.parent
    try:
        return os.pathconf(here, "PC_NAME_MAX"), os.pathconf(here, "PC_PATH_MAX")
    except (OSError, ValueError, AttributeError):  # pragma: no cover - no pathconf
        return _NAME_MAX, _PATH_MAX


def _is_dir(path: Path) -> bool:
    """Whether ``path`` is a directory; ``False`` for a name the file system refuses (too long)."""
    try:
        return path.is_dir()
    except OSError:
        return False
