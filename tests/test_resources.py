"""Tests of recurrence._resources: the memory limit reuses a recent reading, and only a recent one."""

from __future__ import annotations

import pytest

from recurrence import _resources


def _fake_readings(monkeypatch: pytest.MonkeyPatch, clock: list[float]) -> list[int]:
    """Readings of the available memory (1000, 2000, ...) counted, and a clock set by hand."""
    reads: list[int] = []

    def read() -> int:
        reads.append(1000 * (len(reads) + 1))
        return reads[-1]

    monkeypatch.setattr(_resources, "available_memory", read)
    monkeypatch.setattr(_resources.time, "monotonic", lambda: clock[0])
    monkeypatch.setattr(_resources, "_READING", [])
    return reads


def test_memory_limit_reuses_a_reading_younger_than_its_validity(monkeypatch: pytest.MonkeyPatch) -> None:
    clock = [100.0]
    reads = _fake_readings(monkeypatch, clock)
    assert _resources.memory_limit(None) == 800
    clock[0] += _resources.MEMORY_VALIDITY / 2
    assert _resources.memory_limit(None) == 800
    assert reads == [1000]
    clock[0] += _resources.MEMORY_VALIDITY
    assert _resources.memory_limit(None) == 1600
    assert reads == [1000, 2000]


@pytest.mark.parametrize("later", [-1.0, 1e9])
def test_memory_limit_reads_again_when_the_clock_is_not_within_validity(
    monkeypatch: pytest.MonkeyPatch, later: float
) -> None:
    clock = [100.0]
    reads = _fake_readings(monkeypatch, clock)
    _resources.memory_limit(None)
    clock[0] += later
    assert _resources.memory_limit(None) == 1600
    assert len(reads) == 2


def test_a_given_limit_reads_nothing(monkeypatch: pytest.MonkeyPatch) -> None:
    reads = _fake_readings(monkeypatch, [0.0])
    assert _resources.memory_limit(12345) == 12345
    assert reads == []
