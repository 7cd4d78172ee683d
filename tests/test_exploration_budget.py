"""Tests of recurrence.exploration.budget: estimates, the refusal of a run up front, and one check per exploration."""

from __future__ import annotations

import tracemalloc

import pytest

import recurrence.exploration.budget as budget
from recurrence.errors import MemoryLimitError
from recurrence.exploration import analyze_state_space, check_sectors, estimate_memory, explore, state_graph
from recurrence.indexing import state_space_size
from recurrence.model import Ring


@pytest.mark.parametrize(("symmetry", "gib"), [(False, "2"), (True, "1")])
def test_memory_refused_up_front(symmetry: bool, gib: str) -> None:
    ring = Ring.uniform(28, 2, vmax=3, t_wait=1)
    assert (estimate_memory(ring, 14, symmetry=symmetry) > 2 * 10**9) == (not symmetry)
    with pytest.raises(MemoryLimitError, match=rf"S\(28, 14\) has 89,890,900 states and needs about {gib}.\d\d GiB"):
        analyze_state_space(ring, 14, max_memory=2**30, symmetry=symmetry)


@pytest.mark.parametrize(("sites", "booths", "t_wait", "cars", "message"), [
    (2000, 1, 1, 1000, r"S\(2000, 1000\) has 3\.07×10\^600 states, more than the 2\^62"),
    (10**6, 1, 1, 5 * 10**5, r"S\(1000000, 500000\) has about .*×10\^301027 states, more than the 2\^62"),
    (10000, 1, 1, 5000, r"S\(10000, 5000\) has 2\.38×10\^3008 states, more than the 2\^62"),
    (100_000, 1, 1, 99_999, r"S\(100000, 99999\) has 199,999 states and needs about 7\d\d\.\d\d GiB"),
    (3, 1, 2**62 - 1, 1, r"S\(3, 1\) has 4\.61×10\^18 states, more than the 2\^62"),
])
def test_huge_state_spaces_refused_before_any_table(sites: int, booths: int, t_wait: int, cars: int,
                                                    message: str) -> None:
    """Sizes and estimates in exact integers (no float overflow), and no index table is built:
    a table for S(100000, 99999) alone would hold 10^10 integers."""
    ring = Ring.uniform(sites, booths, vmax=2, t_wait=t_wait)
    for run in (explore, analyze_state_space, state_graph):
        with pytest.raises(MemoryLimitError, match=message if run is not state_graph else "states"):
            run(ring, cars, **({} if run is state_graph else {"max_memory": 2**34}))


def test_check_sectors_names_the_largest_sector() -> None:
    ring = Ring.uniform(24, 2, vmax=3, t_wait=1)
    sizes = {n: state_space_size(ring, n) for n in range(1, 25)}
    largest = max(sizes, key=lambda n: estimate_memory(ring, n))
    assert largest == 12 and sizes[12] == max(sizes.values())
    with pytest.raises(MemoryLimitError, match=r"^the largest sector S\(24, 12\) has 6,054,958 states"):
        check_sectors(ring, range(1, 25), max_memory=estimate_memory(ring, 12) - 1)
    check_sectors(ring, range(1, 25), max_memory=estimate_memory(ring, 12))
    check_sectors(ring, [], max_memory=0)


@pytest.mark.parametrize(("ring", "cars"), [(Ring.uniform(20, 4, 3, 1), 10), (Ring.uniform(10, 10, 3, 3), 7)],
                         ids=["N20-K4", "N10-K10"])
def test_estimates_count_classes_and_bound_the_traced_peak(ring: Ring, cars: int) -> None:
    need = estimate_memory(ring, cars)
    assert need < estimate_memory(ring, cars, symmetry=False)
    tracemalloc.start()
    explore(ring, cars)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak <= need


@pytest.mark.parametrize("symmetry", [False, True])
def test_explore_checks_its_sector_once_on_the_way_in(monkeypatch: pytest.MonkeyPatch, symmetry: bool) -> None:
    checked: list[tuple[int, ...]] = []
    real = budget.largest_sector

    def counting(cases: list[tuple[Ring, int]], *, symmetry: bool = True) -> tuple[int, Ring, int] | None:
        checked.append(tuple(cars for _, cars in cases))
        return real(cases, symmetry=symmetry)

    monkeypatch.setattr(budget, "largest_sector", counting)
    explore(Ring.uniform(8, 2, vmax=2, t_wait=1), 4, symmetry=symmetry)
    assert checked == [(4,)]
