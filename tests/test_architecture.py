"""The layer contract of ``pyproject.toml`` (``[tool.importlinter]``, docs/architecture.md), enforced.

The package's imports are checked with import-linter: every import counts, at module level, inside a
function or under ``TYPE_CHECKING``.  A copy of the package with one planted upward import or cycle
shows that the contracts catch what they are meant to.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

LINT = ("import sys; from importlinter.cli import lint_imports; "
        "sys.exit(lint_imports(config_filename='pyproject.toml', limit_to_contracts=tuple(sys.argv[1:]), "
        "no_cache=True, no_logo=True))")


def _lint(root: Path, *contracts: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", LINT, *contracts], cwd=root, capture_output=True, text=True,
                          env={"PYTHONPATH": str(root), "PATH": "", "HOME": str(root)})


def test_the_package_keeps_its_contracts() -> None:
    done = _lint(ROOT)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "2 kept, 0 broken" in done.stdout


@pytest.mark.parametrize(("module", "planted", "contract"), [
    ("model", "from recurrence import claims", "layers"),  # the model reaching up to the claims
    ("validate", "import recurrence.model", "layers"),  # the bottom layer reaching up to the model
    ("rules", "import recurrence.batch", "acyclic"),  # batch imports rules: a cycle within one layer
    ("records", "import recurrence.store", "layers"),
])
def test_a_planted_import_breaks_the_contract(tmp_path: Path, module: str, planted: str, contract: str) -> None:
    shutil.copytree(ROOT / "recurrence", tmp_path / "recurrence", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(ROOT / "pyproject.toml", tmp_path)
    assert _lint(tmp_path, contract).returncode == 0
    source = tmp_path / "recurrence" / f"{module}.py"
    source.write_text(source.read_text() + f"\n{planted}  # noqa\n")
    done = _lint(tmp_path, contract)
    assert done.returncode == 1 and "BROKEN" in done.stdout, done.stdout + done.stderr
    assert f".{module} -> " in done.stdout or f"recurrence.{module} -> " in done.stdout


def test_no_private_name_is_imported_from_another_module() -> None:
    """A name with a leading underscore is its module's own: another module imports only public names (the
    underscore modules themselves, such as ``recurrence._progress``, are the package's own and are imported
    for their public names)."""
    import ast

    found = []
    for path in sorted((ROOT / "recurrence").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and (node.level or (node.module or "").startswith("recurrence")):
                found += [f"{path.relative_to(ROOT)}: {a.name} from {node.module}" for a in node.names
                          if a.name.startswith("_") and not a.name.startswith("__")
                          and f"{node.module}.{a.name}" not in _MODULES]
    assert not found, found


_MODULES = {".".join(p.relative_to(ROOT).with_suffix("").parts) for p in (ROOT / "recurrence").rglob("*.py")}
"""Every module of the package by its dotted name (``from recurrence import _ensemble_engine`` imports a module)."""
