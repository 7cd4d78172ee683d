"""Each command's ``--json`` has exactly the keys docs/json.md documents for it."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from tests.cli_runs import EXAMPLE, run_json

DOC = Path(__file__).resolve().parent.parent / "docs" / "json.md"
SMALL = ["--max-sites", "5", "--vmax", "2", "--t-wait", "1", "--quiet", "--jobs", "1"]
RUNS = {  # each documented command, run small: (argv, exit code); "{tmp}" is the test's folder
    "orbit": (["orbit", *EXAMPLE, "--state", "[0]01110[1:1]00101", "--diagram"], 0),
    "theorem": (["theorem", "--vmax", "3", "--t-wait", "2", "--booth-density", "1/6", "--density", "1/2"], 0),
    "states": (["states", *EXAMPLE, "--cars", "4", "--quiet"], 0),
    "pattern": (["pattern", *EXAMPLE, "--cars", "4", "--pattern", "[1]01", "--quiet"], 0),
    "ensemble": (["ensemble", *EXAMPLE, "--cars", "4", "--samples", "2", "--quiet"], 0),
    "ensemble --scan": (["ensemble", *EXAMPLE, "--cars", "4", "--samples", "2", "--scan", "12", "--quiet"], 0),
    "scan": (["scan", "--sites", "6", "--booths", "2", "--vmax", "2", "--t-wait", "1", "--quiet"], 0),
    "verify": (["verify", *SMALL, "--claims", "lemma2", "--store", "{tmp}/s.db"], 1),
    "verify --sampled": (["verify", "--sampled", "--sites", "20", "--spacing", "5", "--vmax", "2", "--t-wait", "1",
                          "--samples", "2", "--claims", "lemma2", "--quiet", "--jobs", "1", "--store", "{tmp}/t.db"],
                         1),
    "verify --prune": (["verify", "--prune", "--store", "{tmp}/p.db"], 0),
    "verify --all-sizes": (["verify", "--all-sizes", "--claims", "lemma3", "--spacing", "1", "--vmax", "2",
                            "--t-wait", "0", "--max-sites", "4"], 1),
    "prove --steps": (["prove", "--pattern", "[1]01", "--steps", "2", "--spacing", "2", "--vmax", "2",
                       "--t-wait", "1"], 0),
    "prove --recurrent": (["prove", "--recurrent", "--spacing", "2", "--vmax", "2", "--t-wait", "1", "--pattern",
                           "[1]10", "--certificate", "{tmp}/c.json"], 0),
    "prove --check-certificate": (["prove", "--check-certificate", "{tmp}/c.json"], 0),
    "conjecture": (["conjecture", "--booths", "0", "--vmax", "1", "--rule", "fi", "--max-sites", "6",
                    "--no-held-out", "--quiet"], 0),
}


def documented() -> dict[str, dict[str, bool]]:
    """Each ``## `recurrence ... --json``` section of docs/json.md → the keys of its table, each with
    whether it is always there (not marked *only*)."""
    sections: dict[str, dict[str, bool]] = {}
    command = None
    for line in DOC.read_text(encoding="utf-8").splitlines():
        head = re.fullmatch(r"## `recurrence (.+) --json`", line)
        if head:
            command = head.group(1)
            sections[command] = {}
        key = re.match(r"\| `(\w+)` \| (\*only\*)?", line)
        if key and command is not None:
            sections[command][key.group(1)] = key.group(2) is None
    return sections


def test_every_command_with_json_is_documented() -> None:
    assert set(documented()) == set(RUNS)


@pytest.mark.parametrize("command", list(RUNS))
def test_the_json_has_the_documented_keys(command: str, capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    if command == "verify --prune":
        run_json(capsys, [a.replace("{tmp}", str(tmp_path)) for a in RUNS["verify"][0]] + ["--json"], 1)
        (tmp_path / "s.db").rename(tmp_path / "p.db")
    if command == "prove --check-certificate":
        run_json(capsys, [a.replace("{tmp}", str(tmp_path)) for a in RUNS["prove --recurrent"][0]] + ["--json"])
    argv, code = RUNS[command]
    data = run_json(capsys, [a.replace("{tmp}", str(tmp_path)) for a in argv] + ["--json"], code)
    item = data[0] if isinstance(data, list) else data
    keys = documented()[command]
    assert {k for k, always in keys.items() if always} <= set(item) <= set(keys)
