"""Forked worker processes that never outlive the process that forked them.

Every pool of the package (the sweep's rings, the state-space chunks) forks its
workers through :func:`ring_pool` or :func:`chunk_pool`, whose initializer
:func:`die_with_parent` makes each worker end as soon as its parent ends, however
the parent ends (``SIGKILL`` included):

- on Linux the kernel sends the worker ``SIGKILL`` when its parent dies
  (``prctl(PR_SET_PDEATHSIG, SIGKILL)``);
- everywhere, a daemon thread of the worker watches its parent's process id and
  exits the worker when it changes (the worker was re-parented).

A worker ignores Ctrl-C (the parent is interrupted and ends its workers) and
keeps the default action of ``SIGTERM``, so that :func:`end_workers` (and a
``kill`` by hand) ends it.  Each worker leads a process group of its own, so
that :func:`end_workers` ends, with one signal per worker, whatever the worker
started (a pool of its own included); :func:`signals_held` keeps a second
Ctrl-C from stopping that ending half-way.
"""

from __future__ import annotations

import contextlib
import ctypes
import multiprocessing as mp
import multiprocessing.pool
import os
import signal
import sys
import threading
import time
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor
from typing import Any

__all__ = ["WATCH_INTERVAL", "chunk_pool", "die_with_parent", "end_workers", "forking", "ring_pool", "signals_held"]

_STOPS = {signal.SIGINT, signal.SIGTERM}
"""The signals that stop a command."""

WATCH_INTERVAL = 0.2
"""Seconds between two looks of a worker at its parent's process id."""

_PR_SET_PDEATHSIG = 1


def die_with_parent(parent: int) -> None:
    """Initialise a forked worker of ``parent``: it ends when ``parent`` does (see the module docstring).

    >>> import subprocess, sys
    >>> code = "import os; from recurrence._workers import die_with_parent; die_with_parent(os.getppid())"
    >>> subprocess.run([sys.executable, "-c", code]).returncode
    0
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if hasattr(signal, "pthread_sigmask"):  # blocked by the parent while it forked (:func:`forking`)
        signal.pthread_sigmask(signal.SIG_UNBLOCK, _STOPS)
    with contextlib.suppress(OSError):  # a group of its own: ended with whatever it starts
        os.setpgid(0, 0)
    if sys.platform.startswith("linux"):
        _kernel_death_signal()
    if os.getppid() != parent:  # the parent died before the worker could ask to be told
        os._exit(1)
    threading.Thread(target=_watch, args=(parent,), name="recurrence-parent-watch", daemon=True).start()


def _kernel_death_signal() -> None:
    """Ask the kernel for ``SIGKILL`` when the parent dies (``prctl`` of the C library this process links,
    found without starting a process)."""
    with contextlib.suppress(OSError, AttributeError):  # no C library to ask: the watching thread alone
        ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)


def _watch(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(WATCH_INTERVAL)
    os._exit(1)


def ring_pool(jobs: int) -> ProcessPoolExecutor:
    """A pool of ``jobs`` forked workers that die with this process.

    >>> pool = ring_pool(1)
    >>> pool.submit(pow, 2, 10).result()
    1024
    >>> end_workers(pool)
    """
    return ProcessPoolExecutor(jobs, mp_context=mp.get_context("fork"), initializer=die_with_parent,
                               initargs=(os.getpid(),))


def chunk_pool(jobs: int) -> multiprocessing.pool.Pool:
    """A ``multiprocessing`` pool of ``jobs`` forked workers that die with this process (leaving its
    ``with`` block terminates them).

    >>> with chunk_pool(1) as pool:
    ...     pool.apply(pow, (2, 10))
    1024
    """
    with forking():
        return mp.get_context("fork").Pool(jobs, initializer=die_with_parent, initargs=(os.getpid(),))


def end_workers(pool: ProcessPoolExecutor) -> None:
    """Stop a pool now: each worker's process group is sent ``SIGTERM`` (a worker takes it at once, in the
    middle of a task), then the pool is shut down without waiting for the tasks in flight; a worker still
    alive a moment later is killed.

    >>> pool = ring_pool(1)
    >>> pool.submit(pow, 2, 10).result()
    1024
    >>> end_workers(pool)
    >>> pool.submit(pow, 2, 10)
    Traceback (most recent call last):
    ...
    RuntimeError: cannot schedule new futures after shutdown
    """
    processes = dict(getattr(pool, "_processes", None) or {})
    for pid, process in processes.items():
        if process.is_alive():
            _signal_group(pid, process, signal.SIGTERM)
    with contextlib.suppress(Exception):  # a pool stopped half-started: what matters is that its workers end
        pool.shutdown(wait=True, cancel_futures=True)
    for pid, process in processes.items():
        process.join(timeout=2)
        if process.is_alive():
            _signal_group(pid, process, signal.SIGKILL)
            process.join(timeout=2)


def _signal_group(pid: int, process: Any, signum: int) -> None:
    """Send ``signum`` to a worker's process group (the worker and what it started), or to the worker alone
    when it has not made its group yet."""
    try:
        os.killpg(pid, signum)
    except OSError:
        with contextlib.suppress(OSError):
            os.kill(process.pid, signum)


@contextlib.contextmanager
def forking() -> Iterator[None]:
    """Ctrl-C and ``SIGTERM`` held back (blocked, not lost) while this thread forks workers: the code that
    runs around a fork (the hooks of ``os.register_at_fork``) may not raise, so an interrupt that arrived
    there would be dropped; held, it is delivered when the block ends.  The workers unblock them
    (:func:`die_with_parent`).

    >>> with forking():
    ...     signal.SIGINT in signal.pthread_sigmask(signal.SIG_BLOCK, [])
    True
    """
    if threading.current_thread() is not threading.main_thread() or not hasattr(signal, "pthread_sigmask"):
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, _STOPS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


@contextlib.contextmanager
def signals_held() -> Iterator[None]:
    """Ctrl-C and ``SIGTERM`` ignored inside (in the main thread; elsewhere nothing changes), the handlers
    restored after: what must finish once begun (ending the workers) is not stopped half-way by a second
    interrupt, which is dropped.

    >>> with signals_held():
    ...     signal.getsignal(signal.SIGINT) is signal.SIG_IGN
    True
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {s: signal.signal(s, signal.SIG_IGN) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
