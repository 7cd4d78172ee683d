"""Tests of recurrence.cli.options and its values: each shared option is declared with one type, and one bad
value gets the same words in every command that takes it."""

from __future__ import annotations

import argparse
from collections.abc import Iterator

import pytest

from recurrence.cli import build_parser
from recurrence.cli.measures import memory
from recurrence.cli.values import SEED, STEPS, T_WAIT
from tests.cli_runs import refusal

RING = ["--sites", "6", "--booths", "2", "--vmax", "2", "--t-wait", "1"]
COMMANDS = {  # a run of each command that is quick when its options are accepted
    "orbit": ["orbit", *RING, "--state", "[0]01[0]01"],
    "theorem": ["theorem", "--vmax", "2", "--t-wait", "1", "--booth-density", "1/3"],
    "states": ["states", *RING, "--cars", "2", "--quiet"],
    "pattern": ["pattern", *RING, "--pattern", "11", "--quiet"],
    "ensemble": ["ensemble", *RING, "--cars", "2", "--samples", "2", "--quiet"],
    "scan": ["scan", "--sites", "6", "--booths", "2", "--vmax", "2", "--t-wait", "1", "--quiet"],
    "verify": ["verify", "--quick", "--quiet", "--store", "s.db"],
    "verify --sampled": ["verify", "--sampled", "--quiet", "--store", "s.db"],
    "conjecture": ["conjecture", "--spacing", "3", "--vmax", "2", "--t-wait", "1", "--max-sites", "6", "--quiet"],
    "prove": ["prove", "--pattern", "11", "--steps", "1", "--spacing", "2", "--vmax", "2", "--t-wait", "1"],
    "plot diagram": ["plot", "diagram", "--vmax", "2", "--t-wait", "1", "--booth-density", "1/3", "-o", "d.png"],
    "plot fig1": ["plot", "fig1", "-o", "f.png"],
    "plot cascade": ["plot", "cascade", *RING, "-o", "c.png"],
}


def _with(argv: list[str], option: str, value: str) -> list[str]:
    if option in argv:
        i = argv.index(option)
        return [*argv[:i + 1], value, *argv[i + 2:]]
    return [*argv, option, value]


def _cases(option: str, value: str, words: str, commands: list[str]) -> list[object]:
    return [pytest.param(_with(COMMANDS[c], option, value), words, id=f"{c} {option} {value}") for c in commands]


SAME_WORDS = [
    *_cases("--vmax", "0", "vmax must be at least 1, got 0",
            ["orbit", "theorem", "states", "scan", "verify", "verify --sampled", "conjecture", "plot diagram"]),
    *_cases("--t-wait", "-1", "t_wait must be at least 0, got -1",
            ["orbit", "theorem", "states", "scan", "verify", "verify --sampled", "conjecture", "prove",
             "plot diagram", "plot cascade"]),
    *_cases("--seed", str(2**64), "seed must be at most 18446744073709551615",
            ["ensemble", "verify --sampled", "conjecture", "plot fig1"]),
    *_cases("--seed", "-1", "seed must be at least 0, got -1",
            ["ensemble", "verify --sampled", "conjecture", "plot fig1"]),
    *_cases("--max-steps", "0", "max steps must be at least 1, got 0", ["orbit", "ensemble", "verify --sampled"]),
    *_cases("--max-memory", "0", "the size must be above 0",
            ["orbit", "states", "pattern", "ensemble", "scan", "verify", "verify --sampled", "conjecture",
             "plot diagram", "plot cascade"]),
    *_cases("--jobs", "0", "--jobs must be at least 1", ["states", "verify", "verify --sampled"]),
]


@pytest.mark.parametrize(("argv", "words"), SAME_WORDS)
def test_one_bad_value_gets_the_same_words_in_every_command(
    argv: list[str], words: str, capsys: pytest.CaptureFixture[str], tmp_path: object,
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.chdir(tmp_path)  # type: ignore[arg-type]
    assert words in refusal(capsys, argv)


def _actions(parser: argparse.ArgumentParser, path: str = "recurrence") -> Iterator[tuple[str, argparse.Action]]:
    """Every option of every subcommand, with the subcommand's name."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _actions(sub, f"{path} {name}")
        elif action.option_strings:
            yield path, action


@pytest.mark.parametrize(("option", "kind"), [("--t-wait", T_WAIT), ("--seed", SEED), ("--max-steps", STEPS),
                                              ("--max-memory", memory)])
def test_a_shared_option_has_one_type_in_every_command(option: str, kind: object) -> None:
    found = {path: action.type for path, action in _actions(build_parser()) if option in action.option_strings}
    assert len(found) >= 3
    assert {path: kind for path in found} == found


def test_t_wait_is_one_wait_per_booth_on_a_ring_one_wait_in_theorem_and_an_axis_in_a_grid() -> None:
    parser = build_parser()
    assert parser.parse_args(["scan", "--sites", "6", "--booths", "2", "--vmax", "2", "--t-wait", "2,0-1"]).t_wait \
        == (0, 1, 2)
    assert parser.parse_args(_with(COMMANDS["orbit"], "--t-wait", "2,0")).t_wait == (2, 0)
    assert parser.parse_args(COMMANDS["theorem"]).t_wait == 1
