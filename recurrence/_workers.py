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
``kill`` by hand) ends it.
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
from concurrent.futures import ProcessPoolExecutor

__all__ = ["WATCH_INTERVAL", "chunk_pool", "die_with_parent", "end_workers", "ring_pool"]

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
    return mp.get_context("fork").Pool(jobs, initializer=die_with_parent, initargs=(os.getpid(),))


def end_workers(pool: ProcessPoolExecutor) -> None:
    """Stop a pool now: its workers are sent ``SIGTERM``, then the pool is shut down without waiting for
    the tasks in flight."""
    processes = dict(getattr(pool, "_processes", None) or {})
    for process in processes.values():
        if process.is_alive():
            process.terminate()
    with contextlib.suppress(Exception):  # a pool stopped half-started: what matters is that its workers end
        pool.shutdown(wait=True, cancel_futures=True)
    for process in processes.values():
        process.join(timeout=5)
        if process.is_alive():
            process.kill()
