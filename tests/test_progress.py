"""Tests of recurrence._progress: bars of weighted work with stored work counted, integer counts, the work in
progress named; and the bar of every long command, forced on, ends at its total on standard error only."""

from __future__ import annotations

import io
import json
import os
import re
import sys
import threading
from pathlib import Path

import pytest

from recurrence._progress import Progress, sector_note, shown
from recurrence.cli import main
from recurrence.errors import ModelError, ModelTypeError
from recurrence.model import Ring
from recurrence.verify import Grid, sweep, verify
from recurrence.verify.exhaustive import Exhaustive


class Clock:
    """A clock that moves only when told to."""

    def __init__(self) -> None:
        self.now = 1000.0

    def __call__(self) -> float:
        return self.now


class Terminal(io.StringIO):
    """A captured stream that says it is a terminal."""

    def isatty(self) -> bool:
        return True


def _bar(total: int | None, done: int = 0) -> tuple[Progress, Clock, io.StringIO]:
    clock, stream = Clock(), io.StringIO()
    return Progress(total, "states", True, done=done, stream=stream, clock=clock), clock, stream


def test_stored_work_is_done_from_the_start_and_left_out_of_the_rate() -> None:
    bar, clock, _ = _bar(560, done=558)
    assert bar.line.startswith("states:  99%|") and " 558/560 [00:00<?" in bar.line
    clock.now += 10
    bar.advance(1)  # one unit in 10 s: the one left takes 10 s more, whatever was stored
    assert " 559/560 [00:10<00:10" in bar.line and bar.done == 559
    bar.close()


def test_the_time_left_follows_the_weights() -> None:
    bar, clock, _ = _bar(1000)
    clock.now += 30
    bar.advance(100)  # a small sector first
    assert "[00:30<04:30" in bar.line
    clock.now += 270
    bar.advance(900)  # then a large one at the same rate of states: the estimate was right
    assert " 1,000/1,000 [05:00<00:00" in bar.line
    bar.close()


def test_counts_are_integers_with_thousands_separated() -> None:
    bar, clock, stream = _bar(6_000_000)
    for _ in range(5):
        clock.now += 1
        bar.advance(1_000_000)
    assert " 5,000,000/6,000,000 " in bar.line and "83%" in bar.line
    bar.close()
    drawn = stream.getvalue()
    assert "." not in re.sub(r"\[.*?\]", "", drawn)  # no 5.00/6.00 anywhere


def test_the_percentage_is_rounded_down() -> None:
    bar, _, _ = _bar(1000, done=999)
    assert bar.line.startswith("states:  99%|")
    bar.close()


def test_a_run_of_unknown_length_counts_without_a_time_left() -> None:
    bar, clock, _ = _bar(None)
    clock.now += 5
    bar.advance(12_345)
    assert bar.line == "states: 12,345 [00:05]"
    bar.close()


def test_the_note_names_the_work_in_progress_and_is_drawn_with_the_count() -> None:
    bar, clock, _ = _bar(100)
    bar.note("N = 12, booths [0, 6], V_max = 3, t_wait = 2, n = 5: 100 states")
    clock.now += 1
    bar.advance(40)
    assert bar.line.endswith("40/100 [00:01<00:01, N = 12, booths [0, 6], V_max = 3, t_wait = 2, n = 5: 100 states]")
    bar.note("")
    assert bar.line.endswith("[00:01<00:01]")
    bar.close()


def test_a_closed_bar_leaves_its_last_line() -> None:
    bar, clock, stream = _bar(10, done=3)
    clock.now += 7
    bar.advance(7)
    bar.close()
    assert stream.getvalue().endswith("10/10 [00:07<00:00]\n")


def test_a_bar_not_enabled_draws_nothing_and_still_counts() -> None:
    stream = Terminal()
    with Progress(10, "states", False, done=2, stream=stream) as bar:
        bar.note("anything")
        bar.advance(8)
    assert (bar.done, bar.line, stream.getvalue()) == (10, "", "")


@pytest.mark.parametrize(("enabled", "stream", "drawn"), [
    (None, Terminal(), True), (None, io.StringIO(), False), (True, io.StringIO(), True), (False, Terminal(), False)])
def test_a_bar_is_drawn_when_forced_or_on_a_terminal(enabled: bool | None, stream: io.StringIO, drawn: bool) -> None:
    assert shown(enabled, stream) is drawn
    with Progress(3, "rings", enabled, stream=stream, clock=Clock()) as bar:
        bar.advance(3)
    assert ("3/3" in stream.getvalue()) is drawn


class Watched(Terminal):
    """A terminal that tells when the bar has been drawn ``times`` times."""

    def __init__(self, times: int) -> None:
        super().__init__()
        self.times, self.drawn = times, threading.Event()

    def write(self, text: str) -> int:
        written = super().write(text)
        if self.getvalue().count("\r") >= self.times:
            self.drawn.set()
        return written


def test_a_bar_whose_count_does_not_move_is_redrawn_until_closed() -> None:
    stream = Watched(times=4)
    bar = Progress(5, "states", None, stream=stream, tick=0.001)
    assert stream.drawn.wait(60)  # drawn again and again with no advance: its clock is not frozen
    bar.advance(5)
    bar.close()  # the redrawing thread is stopped and joined
    assert " 5/5 [" in _final_bar(stream.getvalue())
    assert not [t for t in threading.enumerate() if t.name == "progress of states"]


@pytest.mark.parametrize(("bad", "error"), [(1.5, ModelTypeError), (True, ModelTypeError), (-1, ModelError)])
def test_counts_must_be_integers_of_at_least_zero(bad: object, error: type[Exception]) -> None:
    with Progress(10, "states", False) as bar, pytest.raises(error, match="count"):
        bar.advance(bad)  # type: ignore[arg-type]
    with pytest.raises(error, match="done"):
        Progress(10, "states", False, done=bad)  # type: ignore[arg-type]


@pytest.mark.parametrize(("ring", "cars", "states", "text"), [
    (Ring(12, (0, 6), 3, 2), 5, 1234, "N = 12, booths [0, 6], V_max = 3, t_wait = 2, n = 5: 1,234 states"),
    (Ring(12, (0, 6), 3, (1, 2)), None, None, "N = 12, booths [0, 6], V_max = 3, t_wait = [1, 2]"),
    (Ring(8, (), 2, 0, rule="fi"), 3, None, "N = 8, booths [], V_max = 2, rule fi, n = 3"),
    (Ring.uniform(12, 6, 3, (0, 1, 2, 0, 1, 2)), None, None, "N = 12, 6 booths, V_max = 3, t_wait = 0–2"),
])
def test_the_note_of_a_ring(ring: Ring, cars: int | None, states: int | None, text: str) -> None:
    assert sector_note(ring, cars, states) == text


# --- the bars of the sweeps and the commands ----------------------------------------------------------------


def _final_bar(err: str) -> str:
    """The last line drawn on standard error (a bar redraws its line after a carriage return)."""
    lines = [part.rstrip() for line in err.split("\n") for part in line.split("\r")[-1:] if part.strip()]
    return lines[-1]


def _ends_at_its_total(line: str, what: str) -> int:
    m = re.fullmatch(rf"{what}: 100%\|.*\| ([\d,]+)/([\d,]+) \[.*\]", line)
    assert m is not None and m[1] == m[2], line
    return int(m[1].replace(",", ""))


def test_a_resumed_sweep_starts_at_the_states_it_finds_stored(tmp_path: Path) -> None:
    small, large = Grid(max_sites=4, vmax=(2,), t_wait=(1,)), Grid(max_sites=5, vmax=(2,), t_wait=(1,))
    weight = {r: Exhaustive(large).weigh(r) for r in large.rings()}
    store = tmp_path / "s.db"
    verify(small, ["lemma3"], store=store)
    stream = Terminal()
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(sys, "stderr", stream)
        verify(large, ["lemma3"], store=store, progress=True)
    first = stream.getvalue().split("\r")[1]
    stored, total = sum(weight[r] for r in small.rings()), sum(weight.values())
    assert f" {stored:,}/{total:,} [" in first and stored > 0
    assert _ends_at_its_total(_final_bar(stream.getvalue()), "states or classes") == total


COMMANDS = {
    "verify": (["verify", "--max-sites", "5", "--vmax", "2", "--t-wait", "1", "--jobs", "2", "--store", "{store}"],
               "states or classes"),
    "verify-sampled": (["verify", "--sampled", "--sites", "40", "--spacing", "10", "--vmax", "2", "--t-wait", "1",
                        "--samples", "2", "--jobs", "1", "--store", "{store}"], "sampled states"),
    "scan": (["scan", "--sites", "6,7", "--booths", "1", "--vmax", "2", "--t-wait", "1"], "states"),
    "pattern": (["pattern", "--sites", "9", "--booths", "3", "--vmax", "2", "--t-wait", "1", "--pattern", "[1]01"],
                "states"),
    "ensemble": (["ensemble", "--sites", "30", "--booths", "3", "--vmax", "3", "--t-wait", "2", "--cars", "9",
                  "--samples", "5"], "orbits"),
    "states": (["states", "--sites", "10", "--booths", "2", "--vmax", "2", "--t-wait", "1", "--cars", "5",
                "--no-symmetry"], "basins"),
    "states-on-classes": (["states", "--sites", "10", "--booths", "2", "--vmax", "2", "--t-wait", "1", "--cars",
                           "5"], "basins"),
}


@pytest.mark.parametrize("command", list(COMMANDS))
def test_each_command_forced_on_ends_its_bar_at_the_total_and_keeps_stdout(
        command: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    argv, what = COMMANDS[command]
    args = [a.replace("{store}", str(tmp_path / "s.db")) for a in argv]
    assert main([*args, "--quiet", "--json"]) in (0, 1)
    quiet = capsys.readouterr()
    (tmp_path / "s.db").unlink(missing_ok=True)
    stream = Terminal()
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(sys, "stderr", stream)
        assert main([*args, "--json"]) in (0, 1)
    shown_out = capsys.readouterr()
    assert quiet.err == "" and shown_out.err == ""  # the bar went to the terminal only
    assert _drop_run(json.loads(shown_out.out)) == _drop_run(json.loads(quiet.out))
    assert _ends_at_its_total(_final_bar(stream.getvalue()), what) > 0


def _drop_run(data: object) -> object:
    """The output without what differs from one run to the next (its run id and timings)."""
    if isinstance(data, dict):
        return {k: _drop_run(v) for k, v in data.items() if k not in {"run", "seconds", "elapsed"}}
    if isinstance(data, list):
        return [_drop_run(v) for v in data]
    return data


@pytest.mark.skipif(not hasattr(os, "openpty"), reason="needs a pseudo-terminal")
def test_a_terminal_that_reports_no_size_still_gets_the_bar() -> None:
    master, slave = os.openpty()  # a new pseudo-terminal reports 0 columns and 0 rows
    with os.fdopen(slave, "w", encoding="utf-8") as stream:
        with Progress(3, "states", None, stream=stream, clock=Clock()) as bar:
            bar.advance(3)
        stream.flush()
        data = b""
        while not data.endswith(b"\n"):  # the terminal passes what was written on in its own time
            data += os.read(master, 65536)
    os.close(master)
    drawn = data.decode()
    assert "states: 100%|" in drawn and " 3/3 [00:00<" in drawn


def test_a_bar_set_aside_is_cleared_and_drawn_again_after_the_row(capsys: pytest.CaptureFixture[str]) -> None:
    bar, clock, stream = _bar(10)
    clock.now += 1
    bar.advance(4)
    before = stream.getvalue()
    with bar.aside():
        print("  n =   1: 3 states match")
    cleared, drawn = [part for part in stream.getvalue()[len(before):].split("\r") if part]
    assert cleared.strip() == "" and drawn.startswith("states:  40%|") and " 4/10 [" in drawn
    assert capsys.readouterr().out == "  n =   1: 3 states match\n"
    bar.close()


def test_a_sweep_names_each_ring_while_it_runs(monkeypatch: pytest.MonkeyPatch) -> None:
    notes: list[str] = []

    class Noted(Progress):
        def note(self, text: str) -> None:
            notes.append(text)
            super().note(text)

    monkeypatch.setattr(sweep, "Progress", Noted)
    grid = Grid(max_sites=3, vmax=(2,), t_wait=(1,))
    verify(grid, ["lemma3"], jobs=1)
    named = [f"{sector_note(r)}: {Exhaustive(grid).weigh(r):,} states or classes" for r in grid.rings()]
    assert notes == [*named, ""]  # the last ring: S(3, 1), S(3, 2), S(3, 3) hold 2 + 4 + 4 rotation classes
    assert named[-1] == "N = 3, booths [0, 1, 2], V_max = 2, t_wait = 1: 10 states or classes"


@pytest.mark.parametrize(("done", "stopped", "left"), [(10, False, True), (4, True, True), (4, False, False)])
def test_the_last_line_is_left_when_the_work_is_done_or_stopped(done: int, stopped: bool, left: bool) -> None:
    bar, _, stream = _bar(10)
    bar.advance(done)
    bar.close(stopped=stopped)  # short of its total and not stopped: a bound not reached (an orbit that closed)
    last = stream.getvalue().split("\r")[-1]
    assert (f" {done}/10 [" in last and last.endswith("]\n")) is left
    assert left or last.strip() == ""


def test_a_bar_stopped_by_an_error_leaves_how_far_it_came() -> None:
    stream = io.StringIO()
    with pytest.raises(KeyboardInterrupt), Progress(10, "states", True, stream=stream, clock=Clock()) as bar:
        bar.advance(3)
        raise KeyboardInterrupt
    assert stream.getvalue().endswith(" 3/10 [00:00<?]\n")
