"""Tests of the package root: the lazy re-exports."""

from __future__ import annotations

import subprocess
import sys

import pytest

import recurrence


def test_importing_the_package_loads_no_heavy_module() -> None:
    script = ("import sys, recurrence; heavy = {'numpy', 'sympy', 'matplotlib', 'networkx'} & set(sys.modules); "
              "r = recurrence.Ring.uniform(4, 1, 2, 0); sys.exit(sorted(heavy) or ('sympy' in sys.modules))")
    assert subprocess.run([sys.executable, "-c", script]).returncode == 0


@pytest.mark.parametrize("name", recurrence.__all__)
def test_every_export_resolves_to_its_defining_module(name: str) -> None:
    value = getattr(recurrence, name)
    assert value is not None and name in dir(recurrence)


def test_an_unknown_name_is_an_attribute_error() -> None:
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        recurrence.nope  # noqa: B018 - the lookup is the test


def test_one_version_string() -> None:
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    citation = (root / "CITATION.cff").read_text()
    assert f'\nversion: "{recurrence.__version__}"\n' in citation
    assert 'dynamic = ["version"]' in (root / "pyproject.toml").read_text()


@pytest.mark.parametrize(("name", "module"), [("verify", "executors"), ("conjecture", "fit")])
def test_a_function_named_as_its_package_leaves_the_package_importable(name: str, module: str) -> None:
    script = (f"import importlib, recurrence; from recurrence import {name} as f; "
              f"p = importlib.import_module('recurrence.{name}'); import recurrence.{name}.{module}; "
              f"assert callable(f) and callable(recurrence.{name}) and recurrence.{name} is p, recurrence.{name}")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
