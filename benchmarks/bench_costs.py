"""The per-unit costs behind the up-front time estimates (``recurrence.costs``).

Each engine is timed once on a case of a few seconds and its speed printed beside the constant the
package states; a constant is conservative when the measured speed is above it (the estimate then
says more time than the run takes).

1. the state-space engine on the whole space: states per second of :func:`recurrence.exploration.explore`
   with ``symmetry=False``;
2. the same engine on rotation classes: classes per second of :func:`~recurrence.exploration.explore`;
3. the claims of ``verify`` on top of the engine: states (or classes) per second of a small grid,
   and the cost of one (ring, car count) case on a grid of tiny rings;
4. the batched orbit engine of ``ensemble``: car-steps (rows times cars times steps) per second;
5. the reference step of ``orbit``: site-steps (sites times steps) per second.

Run:  python benchmarks/bench_costs.py   (about a minute; run it on an otherwise idle machine and note the load)
"""

from __future__ import annotations

import os
import platform
import time
from collections.abc import Callable
from fractions import Fraction

from recurrence import costs
from recurrence.ensemble import random_ensemble
from recurrence.exploration import explore
from recurrence.indexing import state_space_size
from recurrence.model import Ring, State
from recurrence.rules import step
from recurrence.symmetry import class_count
from recurrence.verify import Grid, verify


def timed(run: Callable[[], object]) -> float:
    t0 = time.perf_counter()
    run()
    return time.perf_counter() - t0


def report(what: str, units: int, seconds: float, stated: int | Fraction) -> None:
    rate = units / seconds
    print(f"{what}: {units:,} in {seconds:.2f} s = {rate:,.0f} per second; stated {float(stated):,.0f} "
          f"(measured / stated = {rate / float(stated):.2f})")


def main() -> None:
    print(f"python {platform.python_version()}, {os.cpu_count()} processors, load {os.getloadavg()}")
    whole = Ring(24, (0, 7), 3, 1)  # no rotation maps it to itself: the whole space
    n = 12
    report("explore, whole space, S(24, 12), booths at 0 and 7", state_space_size(whole, n),
           timed(lambda: explore(whole, n, symmetry=False)), costs.STATES_PER_SECOND)
    sym = Ring.uniform(24, 4, 3, 1)
    report("explore, rotation classes, S(24, 12) of 4 booths (classes)", class_count(sym, 12),
           timed(lambda: explore(sym, 12)), costs.CLASSES_PER_SECOND)
    grid = Grid(min_sites=12, max_sites=12, vmax=(3,), t_wait=(1, 2))
    units = sum(costs.sector_units(r, c) for r in grid.rings() for c in range(1, r.sites + 1))
    report("verify, every built-in claim, N = 12, V_max 3, t_wait 1-2 (states or classes)", units,
           timed(lambda: verify(grid)), costs.VERIFY_UNITS_PER_SECOND)
    tiny = Grid(max_sites=5)
    cases = tiny.case_count()
    seconds = timed(lambda: verify(tiny))
    print(f"verify, N <= 5: {cases:,} cases in {seconds:.2f} s = {seconds / cases * 1000:.2f} ms a case; "
          f"stated {float(costs.SECONDS_PER_CASE) * 1000:.2f} ms")
    big = Ring.uniform(10_000, 1_000, 4, 2)  # the flat regime of case (c): long transients, few rows close
    rows, cars, steps = 64, 1600, 3000
    res: list[object] = []
    seconds = timed(lambda: res.append(random_ensemble(big, cars, rows, max_steps=steps)))
    done = sum(r.steps for r in res[0].rows)  # type: ignore[attr-defined]
    report("ensemble, N = 10^4, 1000 booths, V_max = 4, 64 rows of 1600 cars (car-steps)", done * cars, seconds,
           costs.CAR_STEPS_PER_SECOND)
    ring = Ring.uniform(1000, 10, 3, 2)
    x0 = State.from_cars(1000, range(0, 1000, 3))

    def evolve() -> None:
        s = x0
        for _ in range(3000):
            s = step(ring, s).state

    seconds = timed(evolve)
    report("orbit, reference step, N = 1000, 334 cars, 3000 steps (site-steps)", 3000 * 1000, seconds,
           costs.SITE_STEPS_PER_SECOND)


if __name__ == "__main__":
    main()
