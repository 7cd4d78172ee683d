"""The executors: a ring's check run in this process, in forked worker processes, or on a Dask cluster.

:func:`run_rings` runs one check (a picklable function of a ring and its claims,
:data:`RingCheck`) on each ring of a sweep and yields each ring's results as it
finishes.  Forked workers inherit the claims of the run (claims need not pickle)
and die with the process that forked them (:mod:`recurrence._workers`); a worker
that dies is one line naming the ring it was checking.  On Dask, the claims
travel by value (cloudpickle), a user's claims file and the modules beside it
included.  Either way a claim that raised stops the sweep: the ring's other
results are stored, and every result of the broken claim is taken out.
"""

from __future__ import annotations

import contextlib
import importlib
import multiprocessing as mp
import os
import signal
import sys
from collections.abc import Callable, Iterator, Mapping
from concurrent.futures import as_completed
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Any

from recurrence._workers import end_workers, forking, ring_pool, signals_held
from recurrence.claims import Claim
from recurrence.errors import ClaimError, ExecutionError
from recurrence.model import Ring
from recurrence.records import RingResult, ring_from_dict, ring_to_dict
from recurrence.store import ResultStore
from recurrence.verify.runner import ClaimRunError

__all__ = ["RingCheck", "run_rings"]

RingCheck = Callable[..., list[RingResult]]
"""What a sweep does on one ring: ``check(ring, claims, fingerprints=...) -> [RingResult]`` (a picklable
module-level function, or a ``functools.partial`` of one); it raises :class:`ClaimRunError` for a broken claim."""

Task = tuple[RingCheck, dict[str, Any], tuple[str, ...], dict[str, str]]

_REGISTRY: dict[str, Claim] = {}
"""The claims of the sweep in progress, inherited by forked workers (claims need not pickle)."""


_Done = tuple[list[RingResult], tuple[str, str] | None]
"""A ring's results, and the claim that broke on it with what went wrong (or ``None``)."""


def _guarded(check: RingCheck, spec: dict[str, Any], claims: list[Claim], keys: dict[str, str]) -> _Done:
    try:
        return check(ring_from_dict(spec), claims, fingerprints=keys), None
    except ClaimRunError as exc:
        return exc.results, (exc.claim, str(exc))


def _ring_task(task: Task) -> _Done:
    check, spec, names, keys = task
    return _guarded(check, spec, [_REGISTRY[n] for n in names], keys)


def _dask_task(check: RingCheck, spec: dict[str, Any], claims: bytes, keys: dict[str, str]) -> _Done:
    cloudpickle: Any = importlib.import_module("cloudpickle")
    return _guarded(check, spec, cloudpickle.loads(claims), keys)


def run_rings(todo: list[tuple[Ring, list[Claim]]], keys: dict[str, str], check: RingCheck, store: ResultStore, *,
              jobs: int = 1, scheduler: str | None = None) -> Iterator[list[RingResult]]:
    """Run ``check`` on each ring with its claims, in this process, ``jobs`` forked processes or on Dask;
    yield each ring's results as it finishes.  A claim that raised stops the sweep: the ring's other
    results are stored, and every result of the broken claim is taken out of the store."""
    if not todo:
        return
    if scheduler is not None:
        stream = _execute_dask(todo, keys, check, scheduler)
    else:
        stream = _execute_local(todo, keys, check, jobs)
    for results, error in stream:
        if error is not None:
            store.put_many(results)
            store.discard(error[0], keys[error[0]])
            raise ClaimError(error[1])
        yield results


def _execute_local(todo: list[tuple[Ring, list[Claim]]], keys: dict[str, str], check: RingCheck,
                   jobs: int) -> Iterator[_Done]:
    _REGISTRY.clear()
    _REGISTRY.update({c.name: c for _, cs in todo for c in cs})
    tasks: list[Task] = [(check, ring_to_dict(r), tuple(c.name for c in cs), {c.name: keys[c.name] for c in cs})
                         for r, cs in todo]
    try:
        if jobs <= 1 or len(tasks) == 1 or "fork" not in mp.get_all_start_methods():
            yield from map(_ring_task, tasks)
        else:
            yield from _in_processes(tasks, jobs)
    finally:
        _REGISTRY.clear()


def _in_processes(tasks: list[Task], jobs: int) -> Iterator[_Done]:
    """The tasks in forked worker processes, as they finish; a worker that dies is one line, not a hang.
    The workers die with this process (:mod:`recurrence._workers`), and are ended at once when the sweep
    stops early (an error, an interrupt)."""
    global _RUNNING
    _RUNNING = mp.get_context("fork").RawArray("q", len(tasks))
    pool = ring_pool(jobs)
    finished = False
    try:
        with forking():  # the workers are forked as the tasks are submitted
            futures = [pool.submit(_tracked_task, i, t) for i, t in enumerate(tasks)]
        workers = dict(getattr(pool, "_processes", None) or {})
        for future in as_completed(futures):
            try:
                yield future.result()
            except BrokenProcessPool:
                with signals_held():
                    end_workers(pool)
                raise ExecutionError(_died(tasks, workers)) from None
        finished = True
    finally:
        if finished:
            pool.shutdown(wait=True)
        else:  # an error, an interrupt or a consumer that stopped early: the rings in flight are dropped
            with signals_held():  # a second Ctrl-C does not stop the ending half-way
                end_workers(pool)
        _RUNNING = None


_RUNNING: Any = None
"""Per task of the pool in progress, the process id of the worker running it (0 when none is), in memory
shared with the forked workers: what a dead worker was doing."""


def _tracked_task(index: int, task: Task) -> _Done:
    _RUNNING[index] = os.getpid()
    done = _ring_task(task)
    _RUNNING[index] = 0
    return done


def _died(tasks: list[Task], workers: Mapping[int, Any]) -> str:
    """The line for a worker that died: the ring it was checking (the workers the pool ended afterwards
    exit by ``SIGTERM``; when that does not tell, every ring that was in flight)."""
    running = [(i, pid) for i, pid in enumerate(_RUNNING) if pid]
    dead = [i for i, pid in running if pid in workers and workers[pid].exitcode != -signal.SIGTERM]
    rings = [ring_from_dict(tasks[i][1]) for i in (dead if len(dead) == 1 else [i for i, _ in running])]
    where = " or ".join(f"N = {r.sites}, booths {list(r.booths)}, V_max = {r.vmax}, t_wait = {r.t_wait}"
                        for r in rings[:3]) + (f" or {len(rings) - 3} more rings" if len(rings) > 3 else "")
    return (f"a worker process died while checking {where or 'a ring'} (killed, out of memory, or a claim that "
            "exits the process); finished rings are stored")


def _execute_dask(todo: list[tuple[Ring, list[Claim]]], keys: dict[str, str], check: RingCheck,
                  scheduler: str) -> Iterator[_Done]:
    try:
        distributed: Any = importlib.import_module("dask.distributed")
        cloudpickle: Any = importlib.import_module("cloudpickle")
    except ImportError:
        raise ExecutionError("--scheduler needs Dask: pip install 'recurrence[distributed]'") from None
    payloads = {id(cs): _pickled(cloudpickle, cs) for _, cs in todo}  # user claims travel by value
    try:
        client = distributed.Client(scheduler, timeout=10)
    except (OSError, TimeoutError, ValueError) as exc:
        raise ExecutionError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
    futures: list[Any] = []
    finished = False
    try:
        futures = [client.submit(_dask_task, check, ring_to_dict(r), payloads[id(cs)],
                                 {c.name: keys[c.name] for c in cs}, pure=False) for r, cs in todo]
        for future in distributed.as_completed(futures):
            try:
                done = future.result()
            except Exception as exc:  # a worker that died (KilledWorker) or a scheduler that went away
                raise ExecutionError(f"the Dask cluster failed a ring: {type(exc).__name__}: {exc}; finished "
                                 "rings are stored") from None
            yield done
        finished = True
    finally:
        with signals_held():  # the rings in flight are cancelled on the cluster, then the client let go
            if not finished:
                with contextlib.suppress(Exception):
                    client.cancel(futures, force=True)
            client.close()


def _pickled(cloudpickle: Any, claims: list[Claim]) -> bytes:
    """The claims as bytes a worker can load without their files: a user's claims file and the helper
    modules beside it go by value."""
    folders = {Path(c.source).resolve().parent for c in claims if c.source != "built-in"}
    for module in list(sys.modules.values()):
        path = getattr(module, "__file__", None)
        ours = module.__name__ == "recurrence" or module.__name__.startswith("recurrence.")
        if path and not ours and Path(path).resolve().parent in folders:
            cloudpickle.register_pickle_by_value(module)
    for c in claims:
        for fn in (c.applies, c.check):
            own = sys.modules.get(getattr(fn, "__module__", None) or "")
            if c.source != "built-in" and own is not None and not own.__name__.startswith("recurrence."):
                cloudpickle.register_pickle_by_value(own)
    data: bytes = cloudpickle.dumps(claims)
    return data
