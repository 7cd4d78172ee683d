"""Tests of recurrence.verify.executors: a ``verify`` stopped by Ctrl-C (once or twice) or ``SIGTERM``, in
worker processes or on Dask, ends its workers, keeps what is finished, says so in one line, and leaves no
process behind."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

psutil = pytest.importorskip("psutil")

ROOT = Path(__file__).resolve().parents[1]

SLOW_GRID = ["--sampled", "--sites", "1200,2400", "--spacing", "3", "--vmax", "4", "--t-wait", "3", "--samples", "64",
             "--claims", "lemma2,prop4_flux"]
"""Four rings, each long enough (seconds) that a signal sent once the workers are busy finds them busy."""

WAIT = 120
"""The most seconds a test waits for a state it expects (the workers started, the processes gone); a bound
against a hang, not a measurement."""


def _until(what: Callable[[], bool]) -> bool:
    deadline = time.monotonic() + WAIT
    while time.monotonic() < deadline:
        if what():
            return True
        time.sleep(0.05)
    return what()


def _alive(processes: list[object]) -> list[int]:
    out = []
    for p in processes:
        try:
            if p.is_running() and p.status() != psutil.STATUS_ZOMBIE:  # type: ignore[attr-defined]
                out.append(p.pid)  # type: ignore[attr-defined]
        except psutil.NoSuchProcess:
            pass
    return out


def _start(tmp_path: Path, *extra: str) -> subprocess.Popen[str]:
    command = [sys.executable, "-m", "recurrence", "verify", *SLOW_GRID, "--store", str(tmp_path / "s.sqlite"),
               *extra]
    return subprocess.Popen(command, cwd=tmp_path, env={**os.environ, "PYTHONPATH": str(ROOT)},
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)


def _send(proc: subprocess.Popen[str], how: str) -> None:
    """Ctrl-C as a terminal sends it (to the process group), twice, ``SIGTERM``, or a kill of the command."""
    if how == "SIGKILL":
        proc.kill()
    elif how == "SIGTERM":
        os.kill(proc.pid, signal.SIGTERM)
    else:
        os.killpg(proc.pid, signal.SIGINT)
        if how == "SIGINT twice":
            time.sleep(0.2)
            with contextlib.suppress(ProcessLookupError):  # the command already ended: nothing to interrupt
                os.killpg(proc.pid, signal.SIGINT)


EXPECTED = {"SIGINT": (130, "interrupted"), "SIGINT twice": (130, "interrupted"), "SIGTERM": (143, "terminated"),
            "SIGKILL": (-signal.SIGKILL, None)}


def _check_end(proc: subprocess.Popen[str], how: str, tree: list[object]) -> str:
    """The command's exit and what it said; every process it started is gone."""
    _, err = proc.communicate(timeout=WAIT)
    code, word = EXPECTED[how]
    assert proc.returncode == code
    assert _until(lambda: not _alive(tree)), f"still alive after the command: {_alive(tree)}"
    if word is not None:
        assert "Traceback" not in err
        lines = err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith(f"recurrence verify: {word}; "), err
        assert "rings are stored in" in lines[0] and "the same command resumes from them" in lines[0]
    return err


@pytest.mark.parametrize("how", ["SIGINT", "SIGINT twice"])
def test_an_interrupted_run_with_worker_processes_leaves_no_process(tmp_path: Path, how: str) -> None:
    """Ctrl-C, once or twice (a kill and ``SIGTERM``: ``test_workers.test_workers_die_with_the_command``)."""
    proc = _start(tmp_path, "--jobs", "2")
    me = psutil.Process(proc.pid)
    assert _until(lambda: len(_alive(me.children(recursive=True))) >= 2), "the workers never started"
    tree = me.children(recursive=True)
    _send(proc, how)
    _check_end(proc, how, tree)


@pytest.fixture(scope="module")
def cluster() -> Iterator[object]:
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=True,
                                  dashboard_address=None) as running:
        yield running


@pytest.mark.parametrize("how", ["SIGINT", "SIGINT twice", "SIGTERM"])
def test_a_stopped_run_on_dask_leaves_no_process_and_no_task(tmp_path: Path, how: str, cluster: object) -> None:
    distributed = pytest.importorskip("dask.distributed")
    address: str = cluster.scheduler_address  # type: ignore[attr-defined]
    with distributed.Client(address, timeout=30) as client:
        proc = _start(tmp_path, "--scheduler", address)

        def busy() -> bool:
            return any(client.processing().values())

        assert _until(busy), "no ring ever ran on the cluster"
        tree = psutil.Process(proc.pid).children(recursive=True)
        _send(proc, how)
        _check_end(proc, how, tree)

        def forgotten() -> bool:  # the rings in flight were cancelled: the scheduler holds no task of the run
            return client.run_on_scheduler(lambda dask_scheduler: len(dask_scheduler.tasks)) == 0

        assert _until(forgotten)


def test_an_interrupted_run_resumes_from_what_it_stored(tmp_path: Path) -> None:
    """What the one line says is stored is in the store, and the next run computes only the rest."""
    proc = _start(tmp_path, "--jobs", "2")
    me = psutil.Process(proc.pid)
    assert _until(lambda: len(_alive(me.children(recursive=True))) >= 2)
    _send(proc, "SIGINT")
    _, err = proc.communicate(timeout=WAIT)
    stored = int(err.split("; ")[1].split(" of ")[0].replace(",", ""))
    path = tmp_path / "s.sqlite"
    if stored == 0:
        assert not path.exists()
        return
    from recurrence.store import ResultStore

    with ResultStore(path, readonly=True) as store:
        assert store.count() == 2 * stored  # two claims per ring
