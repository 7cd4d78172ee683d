"""Machine resources: the memory a run may use and the processors it may run on.

:func:`available_memory` is the least of what the machine has free
(``MemAvailable``), what the process's own limits leave (``RLIMIT_AS`` and
``RLIMIT_DATA`` minus what it already uses) and what its control group leaves
(cgroup v2 ``memory.max`` minus ``memory.current``; cgroup v1
``memory.limit_in_bytes``), so that a run is refused up front rather than
failing halfway with ``MemoryError``.

:func:`check_jobs` is the one bound on worker processes, for the command line and the Python API
alike: at least one, at most :func:`usable_cpus`.

A sweep asks for the memory limit once per sector, over thousands of small
sectors, so :func:`memory_limit` reuses a reading younger than
:data:`MEMORY_VALIDITY` seconds (a dozen system files each time, otherwise);
:func:`available_memory` itself always reads afresh.
"""

from __future__ import annotations

import os
import posixpath
import time

from recurrence.errors import ModelError, ModelTypeError
from recurrence.validate import check_int

__all__ = ["MEMORY_VALIDITY", "available_memory", "check_jobs", "memory_limit", "usable_cpus"]

MEMORY_VALIDITY = 0.5
"""Seconds for which :func:`memory_limit` reuses a reading of :func:`available_memory`."""

_FALLBACK = 8 * 2**30
"""Bytes assumed when nothing can be read (no ``/proc``, no ``sysconf``)."""


def memory_limit(max_memory: int | None) -> int:
    """The bytes a run may take: ``max_memory`` when given (an int of at least 1), else 80% of
    :func:`available_memory`.

    >>> memory_limit(2**20), memory_limit(None) > 0
    (1048576, True)
    >>> memory_limit("3G")
    Traceback (most recent call last):
    ...
    recurrence.errors.ModelTypeError: max_memory must be an integer, got '3G'
    """
    if max_memory is None:
        return _recent_available() * 4 // 5
    return check_int("max_memory", max_memory, 1)


_READING: list[tuple[float, int]] = []
"""The last reading of :func:`available_memory` and its time (``time.monotonic``), at most one."""


def _recent_available() -> int:
    """:func:`available_memory`, read again only when the last reading is older than :data:`MEMORY_VALIDITY`."""
    now = time.monotonic()
    if not _READING or not 0 <= now - _READING[0][0] < MEMORY_VALIDITY:
        _READING[:] = [(now, available_memory())]
    return _READING[0][1]


def check_jobs(jobs: object, name: str = "jobs") -> int:
    """``jobs`` if it is an int from 1 to :func:`usable_cpus`: worker processes a run may fork.

    >>> check_jobs(1)
    1
    >>> check_jobs(10**6)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    recurrence.errors.ModelError: jobs must be at most ..., got 1000000 (this process may use ... processors)
    """
    cpus = usable_cpus()
    try:
        return check_int(name, jobs, 1, cpus)
    except ModelTypeError:
        raise
    except ModelError as exc:
        raise ModelError(f"{exc} (this process may use {cpus} processors)") from None


def available_memory() -> int:
    """Bytes of memory this process may still allocate: the least of every limit that applies.

    >>> available_memory() > 0
    True
    """
    limits = [_machine_available(), _rlimit_headroom(), _cgroup_headroom()]
    return max(0, min(x for x in limits if x is not None))


def usable_cpus() -> int:
    """Processors this process may run on (its CPU affinity where known, else the CPU count).

    >>> usable_cpus() >= 1
    True
    """
    if hasattr(os, "sched_getaffinity"):
        try:
            return max(1, len(os.sched_getaffinity(0)))
        except OSError:  # pragma: no cover - affinity unreadable
            pass
    return os.cpu_count() or 1


def _read_file(path: str) -> str | None:
    """The text of a small system file, ``None`` when it cannot be read."""
    try:
        with open(path, encoding="ascii", errors="replace") as f:
            return f.read()
    except OSError:
        return None


def _fields(text: str | None) -> dict[str, int]:
    """``Name: value kB`` lines (``/proc/meminfo``, ``/proc/self/status``) as bytes."""
    out: dict[str, int] = {}
    for line in (text or "").splitlines():
        name, _, rest = line.partition(":")
        words = rest.split()
        if words and words[0].isascii() and words[0].isdigit():
            out[name.strip()] = int(words[0]) * (1024 if words[1:] == ["kB"] else 1)
    return out


def _machine_available() -> int:
    """``MemAvailable``, else the physical memory, else 8 GiB."""
    available = _fields(_read_file("/proc/meminfo")).get("MemAvailable")
    if available is not None:
        return available
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):  # pragma: no cover - non-POSIX
        return _FALLBACK


def _rlimit_headroom() -> int | None:
    """What ``RLIMIT_AS`` and ``RLIMIT_DATA`` leave beyond the address space and data already in use."""
    try:
        import resource
    except ImportError:  # pragma: no cover - non-POSIX
        return None
    usage = _fields(_read_file("/proc/self/status"))
    room = []
    for limit, used in ((resource.RLIMIT_AS, "VmSize"), (resource.RLIMIT_DATA, "VmData")):
        soft, _ = resource.getrlimit(limit)
        if soft != resource.RLIM_INFINITY and soft >= 0:
            room.append(soft - usage.get(used, 0))
    return min(room) if room else None


def _cgroup_headroom() -> int | None:
    """What the process's memory control group and its ancestors leave, ``None`` without a limit."""
    room = []
    for version, path in _cgroup_paths():
        for directory in _ancestors(path, "/sys/fs/cgroup" if version == 2 else "/sys/fs/cgroup/memory"):
            if version == 2:
                limit = _number(_read_file(posixpath.join(directory, "memory.max")))
                current = _number(_read_file(posixpath.join(directory, "memory.current")))
                if limit is not None:
                    room.append(limit - (current or 0))
            else:
                limit = _number(_read_file(posixpath.join(directory, "memory.limit_in_bytes")))
                if limit is not None and limit < 2**62:  # v1 writes "no limit" as a huge number
                    room.append(limit)
    return min(room) if room else None


def _cgroup_paths() -> list[tuple[int, str]]:
    """``(version, path)`` of this process's memory control groups, from ``/proc/self/cgroup``."""
    out = []
    for line in (_read_file("/proc/self/cgroup") or "").splitlines():
        parts = line.split(":", 2)
        if len(parts) != 3:
            continue
        if parts[0] == "0" and parts[1] == "":
            out.append((2, parts[2]))
        elif "memory" in parts[1].split(","):
            out.append((1, parts[2]))
    return out or [(2, "/"), (1, "/")]


def _ancestors(path: str, mount: str) -> list[str]:
    """The directory of ``path`` under ``mount`` and every directory above it up to ``mount``."""
    parts = [p for p in path.split("/") if p and p not in (".", "..")]
    return [posixpath.join(mount, *parts[:k]) for k in range(len(parts), -1, -1)]


def _number(text: str | None) -> int | None:
    """A cgroup number; ``None`` for ``max`` (no limit) or an unreadable file."""
    word = (text or "").strip()
    return int(word) if word.isascii() and word.isdigit() else None
