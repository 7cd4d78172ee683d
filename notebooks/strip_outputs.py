"""Strip outputs and execution counts from notebooks so that their diffs stay readable.

Usage: ``python notebooks/strip_outputs.py [--check] [NOTEBOOK ...]`` (default: every
``notebooks/*.ipynb``).  With ``--check`` nothing is written and the exit code is 1
if a notebook still carries outputs; the pre-commit hook in ``.pre-commit-config.yaml``
runs the stripping form, and ``tests/test_notebooks.py`` checks the committed files.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import nbformat

HERE = Path(__file__).resolve().parent


def strip(nb: Any) -> bool:
    """Remove outputs, execution counts and volatile metadata in place; whether anything changed."""
    changed = False
    for cell in nb.cells:
        if cell.cell_type == "code" and (cell.get("outputs") or
                                         cell.get("execution_count") is not None):
            cell["outputs"], cell["execution_count"] = [], None
            changed = True
        for key in ("execution", "collapsed", "scrolled"):
            if key in cell.get("metadata", {}):
                del cell["metadata"][key]
                changed = True
    for key in ("widgets", "varInspector"):
        if key in nb.metadata:
            del nb.metadata[key]
            changed = True
    return changed


def main(argv: list[str]) -> int:
    check = "--check" in argv
    paths = [Path(a) for a in argv if a != "--check"] or sorted(HERE.glob("*.ipynb"))
    dirty = []
    for path in paths:
        nb = nbformat.read(path, as_version=4)  # type: ignore[no-untyped-call]
        if strip(nb):
            dirty.append(path)
            if not check:
                nbformat.write(nb, path)  # type: ignore[no-untyped-call]
    for path in dirty:
        print(f"{'has outputs' if check else 'stripped'}: {path}")
    return 1 if check and dirty else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
