"""Tests of recurrence.cli.verify: the modes of verify and the options each takes."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from recurrence.cli import main
from recurrence.cli.verify import MODES
from tests.cli_runs import refusal


def test_verify_on_another_rule_leaves_the_paper_claims_unchecked(
    capsys: pytest.CaptureFixture[str], tmp_path: object
) -> None:
    argv = ["verify", "--max-sites", "4", "--rule", "fi", "--claims", "theorem1,prop1", "--json", "--quiet",
            "--store", f"{tmp_path}/s.db", "--jobs", "1"]
    assert main(argv) == 1
    data = json.loads(capsys.readouterr().out)
    for name in ("theorem1", "prop1"):
        verdict = data["claims"][name]
        assert verdict["status"] == "unchecked"
        assert verdict["reason"] == "it speaks of rule tollbooth; the grid's rings run rule fi"


GIVEN = {  # each option of MODES, given with a value its type accepts
    "max_sites": ["--max-sites", "4"], "min_sites": ["--min-sites", "2"], "max_states": ["--max-states", "100"],
    "quick": ["--quick"], "no_symmetry": ["--no-symmetry"], "max_time": ["--max-time", "1h"],
    "vmax": ["--vmax", "2"], "t_wait": ["--t-wait", "1"], "rule": ["--rule", "fi"], "jobs": ["--jobs", "1"],
    "scheduler": ["--scheduler", "tcp://localhost:1"], "store": ["--store", "other.db"],
    "from_store": ["--from-store"], "report": ["--report", "r.md"], "max_memory": ["--max-memory", "1G"],
    "json": ["--json"], "sites": ["--sites", "20"], "samples": ["--samples", "2"], "seed": ["--seed", "1"],
    "density": ["--density", "1/2"], "max_steps": ["--max-steps", "10"], "spacing": ["--spacing", "5"],
}
FLAGS = {"the exhaustive sweep": [], "--sampled": ["--sampled"], "--all-sizes": ["--all-sizes"],
         "--prune": ["--prune", "--store", "s.db"]}
REFUSED = [pytest.param(dest, mode, id=f"{mode} {GIVEN[dest][0]}")
           for dest, modes in MODES.items() for mode in FLAGS if mode not in modes and dest != "store"]


def test_every_option_of_the_modes_table_is_tried() -> None:
    assert set(GIVEN) == set(MODES)


@pytest.mark.parametrize(("dest", "mode"), REFUSED)
def test_an_option_is_refused_in_every_mode_it_does_not_apply_to(
    dest: str, mode: str, capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.db").touch()
    err = refusal(capsys, ["verify", *FLAGS[mode], *GIVEN[dest]])
    option = GIVEN[dest][0]
    assert err.endswith(f"error: {option} does not apply to {mode}; it is for " + _words(MODES[dest]))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.db"]


def _words(modes: tuple[str, ...]) -> str:
    return modes[0] if len(modes) == 1 else f"{', '.join(modes[:-1])} and {modes[-1]}"


def test_a_store_is_refused_with_all_sizes(capsys: pytest.CaptureFixture[str]) -> None:
    err = refusal(capsys, ["verify", "--all-sizes", "--store", "s.db"])
    assert "--store does not apply to --all-sizes" in err


@pytest.mark.parametrize("pair", [["--sampled", "--all-sizes"], ["--prune", "--list-claims"],
                                  ["--all-sizes", "--prune"]])
def test_two_modes_are_refused(pair: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    assert "not allowed with argument" in refusal(capsys, ["verify", *pair])


def test_list_claims_names_the_claims_whatever_else_is_given(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["verify", "--list-claims", "--sampled", "--seed", "3", "--claims", "lemma3"]) == 2  # two modes
    capsys.readouterr()
    assert main(["verify", "--list-claims", "--seed", "3", "--claims", "lemma3"]) == 0
    assert capsys.readouterr().out.startswith("lemma3  (built-in)")


def test_verify_all_sizes(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["verify", "--all-sizes", "--claims", "lemma3", "--spacing", "1", "--vmax", "2", "--t-wait", "0",
            "--max-sites", "4"]
    assert main(argv) == 1
    out = capsys.readouterr().out.splitlines()
    assert out[1].split() == ["lemma3", "1", "2", "0", "fails:", "N", "=", "4,", "n", "=", "2,", "[0][0][1][1]",
                              "(rho", "<=", "1/2", "but", "sites", "2", "and", "3", "form", "a", "cluster)"]
