"""Tests of recurrence.claimfiles: a claims file and the modules beside it, each load a snapshot of its own,
every module it reaches in its fingerprint, and verdicts that follow every edit."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

from recurrence.claims import load_claims
from recurrence.cli import main
from recurrence.errors import ClaimError
from recurrence.verify import Grid, verify
from recurrence.verify.fingerprint import claim_fingerprint

GRID = Grid(max_sites=4, vmax=(1,), t_wait=(0,))
"""Rings of up to 4 sites, every car count 1..N."""

CASES = sum(r.sites for r in GRID.rings())
ABOVE_TWO = sum(max(0, r.sites - 2) for r in GRID.rings())
"""The (ring, car count) cases of the grid, and those with more than 2 cars (where LIMIT = 2 fails)."""


def _claims_file(name: str, check_body: str, header: str = "") -> str:
    """A claims file with one claim ``name`` (every case) whose check is ``check_body``; it fails where
    ``sector.cars > LIMIT``, LIMIT found by the body."""
    return (f"from recurrence import Claim\n{header}\n\ndef _check(sector):\n{check_body}"
            "    if sector.cars > LIMIT:\n"
            "        return sector.witness(next(iter(sector.states())), f'n = {sector.cars} > {LIMIT}')\n"
            "    return None\n\n"
            f"{name} = Claim('{name}', 'q', 'p', lambda ring, cars: True, _check)\n")


INSIDE = "    from helpers3 import LIMIT\n"
"""The check imports its helper inside the function, at check time."""


def _folder(tmp_path: Path, name: str, limit: int, helper: str = "helpers3") -> Path:
    folder = tmp_path / name
    folder.mkdir(exist_ok=True)
    (folder / f"{helper}.py").write_text(f"LIMIT = {limit}\n")
    return folder


def _verdict(path: Path, store: object = None) -> tuple[str, int]:
    v = verify(GRID, load_claims(path), store=store)  # type: ignore[arg-type]
    (only,) = v.values()
    return only.status, only.total.failed


def test_a_helper_imported_inside_the_check_needs_no_pythonpath(tmp_path: Path) -> None:
    folder = _folder(tmp_path, "inside", 10)
    (folder / "cl.py").write_text(_claims_file("inside", INSIDE))
    assert str(folder) not in sys.path
    assert _verdict(folder / "cl.py") == ("held", 0)


def test_a_helper_imported_inside_the_check_is_fingerprinted(tmp_path: Path) -> None:
    folder = _folder(tmp_path, "inside", 10)
    (folder / "cl.py").write_text(_claims_file("inside", INSIDE))
    store = tmp_path / "s.sqlite"
    first = claim_fingerprint(load_claims(folder / "cl.py")[0])
    assert _verdict(folder / "cl.py", store) == ("held", 0)
    (folder / "helpers3.py").write_text("LIMIT = 2\n")
    assert claim_fingerprint(load_claims(folder / "cl.py")[0]) != first
    assert _verdict(folder / "cl.py", store) == ("failed", ABOVE_TWO) == _verdict(folder / "cl.py")


def test_a_helper_reached_by_getattr_with_a_literal_is_fingerprinted(tmp_path: Path) -> None:
    folder = tmp_path / "ga"
    folder.mkdir()
    (folder / "helpers.py").write_text("def cars_ok(n):\n    return n <= 10\n")
    body = ("    ok = getattr(helpers, 'cars_ok')\n    if not ok(sector.cars):\n"
            "        return sector.witness(next(iter(sector.states())), 'too many')\n    return None\n")
    (folder / "cl.py").write_text("import helpers\nfrom recurrence import Claim\n\ndef _check(sector):\n" + body
                                  + "\nga = Claim('ga', 'q', 'p', lambda ring, cars: True, _check)\n")
    store = tmp_path / "s.sqlite"
    assert _verdict(folder / "cl.py", store) == ("held", 0)
    (folder / "helpers.py").write_text("def cars_ok(n):\n    return n <= 2\n")
    assert _verdict(folder / "cl.py", store) == ("failed", ABOVE_TWO)


@pytest.mark.parametrize("store", [":memory:", "file"])
def test_loading_again_in_one_process_sees_an_edited_helper(tmp_path: Path, store: str) -> None:
    folder = _folder(tmp_path, "same", 10, helper="h4")
    (folder / "cl4.py").write_text(_claims_file("c4", "", header="from h4 import LIMIT"))
    where = tmp_path / "s4.sqlite" if store == "file" else ":memory:"
    assert _verdict(folder / "cl4.py", where) == ("held", 0)
    (folder / "h4.py").write_text("LIMIT = 2\n")
    assert _verdict(folder / "cl4.py", where) == ("failed", ABOVE_TWO)


def test_two_claims_files_each_get_their_own_helpers(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    a, b = _folder(tmp_path, "a", 10, helper="helpers"), _folder(tmp_path, "b", 2, helper="helpers")
    (a / "ca.py").write_text(_claims_file("claim_a", "", header="from helpers import LIMIT"))
    (b / "cb.py").write_text(_claims_file("claim_b", "", header="from helpers import LIMIT"))
    argv = ["verify", "--quiet", "--jobs", "1", "--max-sites", "4", "--vmax", "1", "--t-wait", "0", "--json"]
    both = [*argv, "--store", str(tmp_path / "ab.sqlite"), "--claims-from", str(a / "ca.py"),
            "--claims-from", str(b / "cb.py")]
    assert main(both) == 1
    data = json.loads(capsys.readouterr().out)["claims"]
    assert main([*argv, "--store", str(tmp_path / "b.sqlite"), "--claims-from", str(b / "cb.py")]) == 1
    alone = json.loads(capsys.readouterr().out)["claims"]["claim_b"]
    assert (data["claim_a"]["status"], data["claim_b"]["status"], data["claim_b"]["failed"]) == ("held", "failed",
                                                                                                  ABOVE_TWO)
    assert data["claim_b"]["failed"] == alone["failed"] and data["claim_b"]["checked"] == alone["checked"] == CASES


def test_loading_leaves_sys_path_and_plain_module_names_alone(tmp_path: Path) -> None:
    folder = _folder(tmp_path, "clean", 10, helper="helpers_clean")
    (folder / "cl.py").write_text(_claims_file("clean", "", header="from helpers_clean import LIMIT"))
    path, modules = list(sys.path), set(sys.modules)
    load_claims(folder / "cl.py")
    assert sys.path == path and "helpers_clean" not in sys.modules and "cl" not in sys.modules
    assert all(n.startswith("recurrence_claims_") for n in set(sys.modules) - modules)


def test_a_file_that_fails_to_load_leaves_nothing_behind(tmp_path: Path) -> None:
    folder = _folder(tmp_path, "broken", 10, helper="helpers_broken")
    (folder / "cl.py").write_text("import helpers_broken\nraise ValueError('no')\n")
    modules = set(sys.modules)
    with pytest.raises(ClaimError, match="running it raised ValueError: no"):
        load_claims(folder / "cl.py")
    assert set(sys.modules) == modules


def test_an_unrelated_file_beside_the_claims_does_not_enter_the_fingerprint(tmp_path: Path) -> None:
    folder = _folder(tmp_path, "un", 10)
    (folder / "cl.py").write_text(_claims_file("un", INSIDE))
    (folder / "notes.py").write_text("X = 1\n")
    first = claim_fingerprint(load_claims(folder / "cl.py")[0])
    (folder / "notes.py").write_text("X = 2\n")
    (folder / "helpers3.py").write_text("# a comment\nLIMIT = 10  # and another\n")
    assert claim_fingerprint(load_claims(folder / "cl.py")[0]) == first


def test_a_package_beside_the_claims_file_and_its_relative_imports(tmp_path: Path) -> None:
    pkg = tmp_path / "pk" / "limits"
    pkg.mkdir(parents=True)
    (pkg / "__init__.py").write_text("from .values import LIMIT\n")
    (pkg / "values.py").write_text("LIMIT = 10\n")
    path = tmp_path / "pk" / "cl.py"
    path.write_text(_claims_file("pk", "    from limits import LIMIT\n"))
    store = tmp_path / "s.sqlite"
    assert _verdict(path, store) == ("held", 0)
    (pkg / "values.py").write_text("LIMIT = 2\n")
    assert _verdict(path, store) == ("failed", ABOVE_TWO)
    from recurrence.claimfiles import Snapshot

    snap = Snapshot(path)
    assert {"limits", "limits.values"} <= snap.reachable


def test_a_module_imported_by_a_computed_name_is_refused_not_run_unfingerprinted(tmp_path: Path) -> None:
    folder = _folder(tmp_path, "computed", 10, helper="hidden")
    body = "    LIMIT = __import__('hid' + 'den').LIMIT\n"
    (folder / "cl.py").write_text(_claims_file("computed", body))
    store = tmp_path / "s.sqlite"
    with pytest.raises(ClaimError, match="does not spell out"):
        verify(GRID, load_claims(folder / "cl.py"), store=store)
    assert not store.exists()  # nothing was stored: the store is made at its first result
