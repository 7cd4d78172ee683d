"""Tests of recurrence._workers: no worker process outlives the command that forked it."""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import pytest

from recurrence._workers import chunk_pool, end_workers, ring_pool

pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").exists()
                                or "fork" not in multiprocessing.get_all_start_methods(), reason="needs /proc and fork")

SLOW_CLAIM = """
import time
from recurrence import Claim

def _check(sector):
    time.sleep(30)  # a case that takes long without loading the machine
    return None

slow = Claim("slow", "every case is slow", "each check sleeps", applies=lambda ring, cars: cars == 1,
             check=_check)
"""

RUNS = {
    "exhaustive": ["--max-sites", "4", "--vmax", "1", "--t-wait", "0"],
    "sampled": ["--sampled", "--sites", "10,20", "--spacing", "5", "--vmax", "1", "--t-wait", "0",
                "--samples", "1", "--density", "1/10"],
}

WAIT = 120.0
"""Seconds a test waits, at most, for processes to appear or to go (generous: the machine may be loaded)."""


def _stat(pid: int) -> tuple[int, str, int] | None:
    """(parent pid, state, start time) of a process, ``None`` when there is none."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = text.rsplit(")", 1)[1].split()
    return int(fields[1]), fields[0], int(fields[19])


def _children(parent: int) -> dict[int, int]:
    """Live children of ``parent``: pid -> start time."""
    out = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            st = _stat(int(entry.name))
            if st is not None and st[0] == parent and st[1] != "Z":
                out[int(entry.name)] = st[2]
    return out


def _alive(processes: dict[int, int]) -> list[int]:
    """Those of ``processes`` (pid -> start time) still running (a zombie is not running)."""
    out = []
    for pid, start in processes.items():
        st = _stat(pid)
        if st is not None and st[2] == start and st[1] != "Z":
            out.append(pid)
    return out


def _poll(until: Callable[[], bool], seconds: float = WAIT) -> bool:
    """Whether ``until()`` became true within ``seconds`` (looked at five times a second)."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if until():
            return True
        time.sleep(0.2)
    return until()


Run = Callable[[str], tuple["subprocess.Popen[bytes]", dict[int, int]]]


@pytest.fixture
def verify_run(tmp_path: Path) -> Iterator[Run]:
    """Start ``python -m recurrence verify --jobs 2`` on slow cases; give (process, its workers)."""
    started: list[subprocess.Popen[bytes]] = []

    def start(kind: str) -> tuple[subprocess.Popen[bytes], dict[int, int]]:
        claims = tmp_path / "slow.py"
        claims.write_text(SLOW_CLAIM)
        argv = [sys.executable, "-m", "recurrence", "verify", "--quiet", "--jobs", "2", "--claims-from",
                str(claims), "--store", str(tmp_path / "s.sqlite"), *RUNS[kind]]
        env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])}
        proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env,
                                start_new_session=True)
        started.append(proc)
        assert _poll(lambda: len(_children(proc.pid)) >= 2), "the sweep should have forked two workers"
        return proc, _children(proc.pid)

    yield start
    for proc in started:  # whatever the test found, leave nothing running
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        if proc.stderr is not None:
            proc.stderr.close()


@pytest.mark.parametrize("kind", sorted(RUNS))
@pytest.mark.parametrize("how", [signal.SIGKILL, signal.SIGTERM])
def test_workers_die_with_the_command(verify_run: Run, kind: str, how: signal.Signals) -> None:
    proc, workers = verify_run(kind)
    os.kill(proc.pid, how)
    proc.wait(timeout=WAIT)
    assert _poll(lambda: not _alive(workers)), f"workers {_alive(workers)} outlived the command"
    if how == signal.SIGTERM:  # ended cleanly: one line, its own exit code
        assert proc.stderr is not None
        err = proc.stderr.read().decode()
        assert proc.returncode == 128 + signal.SIGTERM and len(err.strip().splitlines()) == 1, err
        assert err.startswith("recurrence verify: terminated; ") and "the same command resumes" in err, err


def _worker_pids(pool: ProcessPoolExecutor) -> dict[int, int]:
    pids: list[int] = list(pool._processes)
    out = {}
    for pid in pids:
        st = _stat(pid)
        assert st is not None
        out[pid] = st[2]
    return out


def test_end_workers_stops_a_pool_in_flight() -> None:
    pool = ring_pool(2)
    future = pool.submit(time.sleep, 60)
    assert _poll(lambda: future.running())
    workers = _worker_pids(pool)
    end_workers(pool)
    assert not _alive(workers)


def test_a_chunk_pool_worker_ignores_ctrl_c_and_dies_with_its_parent() -> None:
    with chunk_pool(1) as pool:
        assert pool.apply(signal.getsignal, (signal.SIGINT,)) == signal.SIG_IGN
        assert pool.apply(os.getppid) == os.getpid()


ORPHANING = """
import sys, time
import recurrence._workers as workers
if sys.argv[1] == "watch only":
    workers._kernel_death_signal = lambda: None  # as where the kernel has no parent-death signal
pool = workers.ring_pool(2)
futures = [pool.submit(time.sleep, 60) for _ in range(2)]
while not all(f.running() for f in futures):
    time.sleep(0.05)
print(" ".join(map(str, pool._processes)), flush=True)
time.sleep(120)
"""


@pytest.mark.parametrize("how", ["watch only", "kernel and watch"])
def test_an_orphaned_worker_ends_by_either_guard(how: str) -> None:
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])}
    proc = subprocess.Popen([sys.executable, "-c", ORPHANING, how], stdout=subprocess.PIPE, text=True, env=env,
                            start_new_session=True)
    try:
        assert proc.stdout is not None
        pids = [int(p) for p in proc.stdout.readline().split()]
        workers = {pid: st[2] for pid in pids if (st := _stat(pid)) is not None}
        assert len(workers) == 2
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=WAIT)
        assert _poll(lambda: not _alive(workers)), f"workers {_alive(workers)} outlived their parent"
    finally:
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        if proc.stdout is not None:
            proc.stdout.close()
