"""Tests of recurrence.verify.fingerprint: what changes a claim's fingerprint, and what does not."""

from __future__ import annotations

import subprocess
import sys
import types
from fractions import Fraction
from pathlib import Path

import pytest

from recurrence.claims import CLAIMS, Claim, load_claims
from recurrence.verify.fingerprint import claim_fingerprint, code_digest, engine_digest


def _claim(check: object, applies: object = None) -> Claim:
    return Claim("c", "q", "p", applies or (lambda ring, cars: True), check)  # type: ignore[arg-type]


def test_fingerprints_are_stable_across_processes() -> None:
    script = ("from recurrence.claims import CLAIMS; from recurrence.verify.fingerprint import claim_fingerprint; "
              "print(' '.join(claim_fingerprint(c) for c in CLAIMS.values()))")
    outs = {subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True,
                           env={"PYTHONHASHSEED": seed, "PATH": ""}).stdout for seed in ("1", "2")}
    assert outs == {" ".join(claim_fingerprint(c) for c in CLAIMS.values()) + "\n"}


def test_every_built_in_claim_has_its_own_fingerprint() -> None:
    assert len({claim_fingerprint(c) for c in CLAIMS.values()}) == len(CLAIMS)


def test_the_engine_enters_every_fingerprint(monkeypatch: pytest.MonkeyPatch) -> None:
    before = {n: claim_fingerprint(c) for n, c in CLAIMS.items()}
    monkeypatch.setattr("recurrence.verify.fingerprint.engine_digest", lambda: "another rule")
    assert all(claim_fingerprint(c) != before[n] for n, c in CLAIMS.items())
    assert len(engine_digest()) == 64


def _helper(x: int) -> int:
    return x + 1


def _uses_helper(sector: object) -> None:
    _helper(1)
    return None


def test_a_helper_reached_by_name_enters_the_digest(monkeypatch: pytest.MonkeyPatch) -> None:
    before = code_digest(_uses_helper)
    monkeypatch.setitem(globals(), "_helper", lambda x: x + 2)
    assert code_digest(_uses_helper) != before


LIMIT = Fraction(1, 2)


def _uses_constant(sector: object) -> bool:
    return LIMIT > 0


def test_a_constant_reached_by_name_enters_the_digest(monkeypatch: pytest.MonkeyPatch) -> None:
    before = code_digest(_uses_constant)
    monkeypatch.setitem(globals(), "LIMIT", Fraction(1, 3))
    assert code_digest(_uses_constant) != before


def test_closures_and_defaults_enter_the_digest() -> None:
    def make(k: int) -> types.FunctionType:
        return lambda sector, j=0: k + j  # type: ignore[return-value]

    assert code_digest(make(1)) != code_digest(make(2))
    assert code_digest(make(1)) == code_digest(make(1))


def test_comments_docstrings_and_line_numbers_do_not(tmp_path: Path) -> None:
    body = ('from recurrence import Claim\n\ndef _check(sector):\n    """Doc."""\n    return None\n\n'
            'c = Claim("c", "q", "p", lambda ring, cars: True, _check)\n')
    (tmp_path / "a.py").write_text(body)
    (tmp_path / "b.py").write_text("\n\n# a comment\n" + body.replace('"""Doc."""', '"""Other words."""'))
    (tmp_path / "c.py").write_text(body.replace("return None", "return None if sector else None"))
    a, b, c = (claim_fingerprint(load_claims(tmp_path / f"{x}.py")[0]) for x in "abc")
    assert a == b != c


def test_library_functions_count_by_name_only() -> None:
    import math

    assert code_digest(_claim(math.sqrt).check) == code_digest(math.sqrt)
    assert code_digest(math.sqrt) != code_digest(math.floor)


HEAD = "import functools\nimport numpy as np\nfrom dataclasses import dataclass\nfrom recurrence import Claim\n"
TAIL = '\nc = Claim("c", "q", "p", lambda ring, cars: True, _check)\n'
EDITS = {
    "a cached helper": ("@functools.cache\ndef f(n):\n    return 2 * n\n\ndef _check(sector):\n    f(1)\n",
                        "2 * n", "3 * n"),
    "a dunder of a user class": ("class K:\n    def __contains__(self, x):\n        return x > 1\n\nK_ = K()\n\n"
                                 "def _check(sector):\n    1 in K_\n", "x > 1", "x > 2"),
    "a callable object": ("class C:\n    def __init__(self, k):\n        self.k = k\n    def __call__(self, s):\n"
                          "        return None\n\n_check = C(3)\n", "C(3)", "C(4)"),
    "a config instance": ("@dataclass(frozen=True)\nclass Cfg:\n    k: int\n\nCFG = Cfg(3)\n\ndef _check(sector):\n"
                          "    CFG.k\n", "Cfg(3)", "Cfg(4)"),
    "a large array": ("T = np.zeros(5000)\nT[4321] = 1\n\ndef _check(sector):\n    T[0]\n",
                      "T[4321] = 1", "T[4321] = 2"),
    "a vectorized helper": ("def g(x):\n    return x + 1\n\nG = np.vectorize(g)\n\ndef _check(sector):\n    G(1)\n",
                            "x + 1", "x + 2"),
    "a function attribute": ("def h():\n    pass\nh.k = 1\n\ndef _check(sector):\n    h.k\n", "h.k = 1", "h.k = 2"),
    "a built-in claim reused": ("from recurrence.claims import claim\nBASE = claim('lemma3')\n\ndef _check(sector):\n"
                                "    return BASE.check(sector)\n", "'lemma3'", "'prop1'"),
}


@pytest.mark.parametrize("case", sorted(EDITS))
def test_an_edit_changes_the_fingerprint(tmp_path: Path, case: str) -> None:
    body, old, new = EDITS[case]
    (tmp_path / "a.py").write_text(HEAD + body + TAIL)
    (tmp_path / "b.py").write_text(HEAD + body.replace(old, new) + TAIL)
    (tmp_path / "c.py").write_text(HEAD + body + TAIL)
    a, b, c = (claim_fingerprint(load_claims(tmp_path / f"{x}.py")[0]) for x in "abc")
    assert a != b and a == c


def test_a_submodule_helper_enters_the_digest(tmp_path: Path) -> None:
    pkg = tmp_path / "mypkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "rules.py").write_text("def ok(x):\n    return x > 1\n")
    (tmp_path / "claims.py").write_text(HEAD + "import mypkg.rules\n\ndef _check(sector):\n    mypkg.rules.ok(1)\n"
                                        + TAIL)
    before = claim_fingerprint(load_claims(tmp_path / "claims.py")[0])
    (pkg / "rules.py").write_text("def ok(x):\n    return x > 2\n")  # the helper edited between two loads
    assert claim_fingerprint(load_claims(tmp_path / "claims.py")[0]) != before


STABLE = HEAD + ('@dataclass(frozen=True)\nclass Cfg:\n    names: frozenset\n\nCFG = Cfg(frozenset({"alpha", "beta", '
                 '"gamma", "delta"}))\nPLAIN = object.__new__(Cfg)\n\ndef _check(sector):\n    CFG.names\n') + TAIL


def test_a_user_claim_is_stable_across_processes_and_places(tmp_path: Path) -> None:
    (tmp_path / "one").mkdir()
    (tmp_path / "two").mkdir()
    for d in ("one", "two"):
        (tmp_path / d / "x.py").write_text(STABLE)
    script = ("import sys; from recurrence.claims import load_claims; from recurrence.verify.fingerprint import "
              "claim_fingerprint; print(claim_fingerprint(load_claims(sys.argv[1])[0]))")
    outs = {subprocess.run([sys.executable, "-c", script, str(tmp_path / d / "x.py")], capture_output=True,
                           text=True, check=True, env={"PYTHONHASHSEED": seed, "PATH": ""}).stdout
            for seed in ("1", "2", "3") for d in ("one", "two")}
    assert len(outs) == 1


# --- the modules every fingerprint covers: computed, not listed ----------------------------------------

from recurrence.verify.closure import (  # noqa: E402
    ROOTS,
    SAMPLED_ROOTS,
    WALKED,
    closure_digest,
    engine_modules,
    import_closure,
    sampled_modules,
)

PACKAGE = Path(__file__).resolve().parents[1] / "recurrence"

RUN_PATH = {
    "exhaustive": "from recurrence.verify import Grid, verify\n"
                  "verify(Grid(max_sites=5, vmax=(1, 2), t_wait=(0, 1)), jobs=1)\n",
    "sampled": "from recurrence.verify import SampledGrid, verify_sampled\n"
               "verify_sampled(SampledGrid(sites=(20,), spacing=(5,), vmax=(2,), t_wait=(0, 1), samples=2), jobs=1)\n",
}
"""Each path run on a small grid, every built-in claim."""


def test_the_closure_is_the_import_graph_of_grimp() -> None:
    grimp = pytest.importorskip("grimp")
    graph = grimp.build_graph("recurrence", exclude_type_checking_imports=True, cache_dir=None)
    for roots, ours in ((ROOTS, engine_modules()), (SAMPLED_ROOTS, sampled_modules())):
        theirs, todo = set[str](), list(roots)
        while todo:  # importing a submodule runs its package's __init__ first, and what that imports
            module = todo.pop()
            if module in theirs:
                continue
            theirs.add(module)
            todo += [*graph.find_upstream_modules(module), *(module.rsplit(".", i)[0]
                                                              for i in range(1, module.count(".")))]
        assert set(ours) | set(WALKED) == theirs


@pytest.mark.parametrize("path", sorted(RUN_PATH))
def test_every_module_a_path_imports_is_covered(path: str, tmp_path: Path) -> None:
    script = RUN_PATH[path] + ("import sys; print(' '.join(sorted(m for m in sys.modules "
                              "if m.split('.')[0] == 'recurrence')))")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True,
                          cwd=tmp_path, env={"PYTHONPATH": str(PACKAGE.parent), "PATH": ""})
    imported = set(done.stdout.split())
    covered = set(engine_modules() if path == "exhaustive" else sampled_modules()) | set(WALKED)
    assert {"recurrence.verify.sweep", "recurrence.orbits"} <= imported
    assert imported <= covered, f"imported but not fingerprinted: {sorted(imported - covered)}"


def _copy_package(tmp_path: Path, name: str) -> Path:
    import shutil

    target = tmp_path / name / "recurrence"
    shutil.copytree(PACKAGE, target, ignore=shutil.ignore_patterns("__pycache__"))
    return target


@pytest.mark.parametrize("module", sampled_modules())
def test_editing_any_covered_module_changes_the_fingerprint(tmp_path: Path, module: str) -> None:
    """Any edit of a module whose source is covered changes the digests (the claims registry, walked claim
    by claim, is :func:`test_editing_a_built_in_claim_changes_its_fingerprint_alone`)."""
    plain, edited = _copy_package(tmp_path, "plain"), _copy_package(tmp_path, "edited")
    rel = Path(*module.split(".")[1:])
    source = edited / (rel / "__init__.py" if (PACKAGE / rel).is_dir() else rel.with_suffix(".py"))
    source.write_text(source.read_text() + "\n_EDITED = 1\n")
    assert closure_digest(SAMPLED_ROOTS, edited) != closure_digest(SAMPLED_ROOTS, plain)
    if module in engine_modules():
        assert closure_digest(ROOTS, edited) != closure_digest(ROOTS, plain)
    assert closure_digest(ROOTS, plain) == closure_digest(ROOTS, PACKAGE)  # a copy is keyed as the original


@pytest.mark.parametrize("module", ["orbits", "_exact"])
def test_an_edit_reaches_the_stored_keys(tmp_path: Path, module: str) -> None:
    """The measured cases: an appended statement in ``orbits.py`` or ``_exact.py`` changes the keys that
    results are stored under (the exhaustive ones too when the exhaustive sweep's closure holds the module)."""
    script = ("from recurrence.claims import claim; from recurrence.verify.fingerprint import claim_fingerprint; "
              "from recurrence.verify import SampledGrid, sampled_fingerprint; c = claim('prop1'); "
              "print(claim_fingerprint(c), sampled_fingerprint(c, SampledGrid()))")
    keys = []
    for name, edit in (("plain", False), ("edited", True)):
        copy = _copy_package(tmp_path, name)
        if edit:
            (copy / f"{module}.py").write_text((copy / f"{module}.py").read_text() + "\n_EDITED = 1\n")
        keys.append(subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True,
                                   cwd=tmp_path, env={"PYTHONPATH": str(copy.parent), "PATH": ""}).stdout.split())
    (exhaustive, sampled), (exhaustive2, sampled2) = keys
    assert sampled != sampled2
    assert (exhaustive != exhaustive2) == (f"recurrence.{module}" in engine_modules())


def test_imports_under_type_checking_do_not_count_and_imports_in_functions_do(tmp_path: Path) -> None:
    pkg = tmp_path / "toy"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from toy import b\n"
                              "else:\n    from toy import d\n\ndef f():\n    from toy.c import x\n")
    for name in "bcd":
        (pkg / f"{name}.py").write_text("x = 1\n")
    assert import_closure(["toy.a"], pkg) == ("toy", "toy.a", "toy.c", "toy.d")


def test_editing_a_built_in_claim_changes_its_fingerprint_alone(tmp_path: Path) -> None:
    assert WALKED == ("recurrence.claims",)
    script = ("from recurrence.claims import CLAIMS; from recurrence.verify.fingerprint import claim_fingerprint; "
              "print(' '.join(claim_fingerprint(c) for c in CLAIMS.values()))")
    outs = []
    for name, edit in (("plain", None), ("edited", ("    col = _first_column(sec.blocked)\n",
                                                    "    col = _first_column(sec.blocked & sec.blocked)\n"))):
        copy = _copy_package(tmp_path, name)
        if edit:
            text = (copy / "claims.py").read_text()
            assert text.count(edit[0]) == 1  # the first line of prop1's check
            (copy / "claims.py").write_text(text.replace(*edit) + "\n_EDITED = 1\n")
        outs.append(subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True,
                                   cwd=tmp_path, env={"PYTHONPATH": str(copy.parent), "PATH": ""}).stdout.split())
    from recurrence.claims import CLAIMS

    changed = {n for n, a, b in zip(CLAIMS, *outs, strict=True) if a != b}
    assert changed == {"prop1"}
