"""Benchmark of the sampled sweep (``recurrence verify --sampled``) on rings of 1000 sites.

The grid: N = 1000, booth spacings L = 5 and 10, V_max 2–4, t_wait 1–2 (12 rings), the lowest, middle
and highest car count inside each piece of Theorem 1, 32 random states per case, every built-in claim,
in 2 worker processes.  It prints one small table: the rings and cases, the distinct attractors and
their states examined (those Theorem 1 saw: it applies to every case), the claim evaluations in all
(a state counts once per claim that examined it), the wall time, and the states examined per second,
with the machine it ran on (os.cpu_count, platform).  The target is 1000 attractors or more in under
five minutes on two cores.

Run:  python benchmarks/bench_sampled.py [--quick] [--jobs J] [--samples K]
"""

from __future__ import annotations

import argparse
import os
import platform
import time

from recurrence.verify import SampledGrid, verify_sampled


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="N = 200 instead of 1000 (a smoke run)")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--samples", type=int, default=32)
    args = parser.parse_args()
    sites = 200 if args.quick else 1000
    grid = SampledGrid(sites=(sites,), spacing=(5, 10), vmax=(2, 3, 4), t_wait=(1, 2), samples=args.samples)
    cases = sum(len(grid.cars(r)) for r in grid.rings())
    t0 = time.perf_counter()
    verdicts = verify_sampled(grid, jobs=args.jobs, progress=None)
    seconds = time.perf_counter() - t0
    seen = verdicts["theorem1"]
    evaluations = sum(v.states for v in verdicts.values())
    print(f"machine: {platform.platform()}, {os.cpu_count()} CPUs, Python {platform.python_version()}; "
          f"{args.jobs} worker processes")
    print(f"grid: N = {sites}, L 5 and 10, V_max 2-4, t_wait 1-2, {args.samples} samples per case, "
          f"{len(verdicts)} claims")
    head = ("rings", "cases", "attractors", "states", "claim x state", "seconds", "states/s", "claim x state/s")
    row = (len(grid.rings()), cases, seen.attractors, seen.states, evaluations, f"{seconds:.1f}",
           f"{seen.states / seconds:,.0f}", f"{evaluations / seconds:,.0f}")
    widths = [max(len(str(h)), len(f"{v:,}" if isinstance(v, int) else v)) for h, v in zip(head, row, strict=True)]
    print("  ".join(f"{h:>{w}}" for h, w in zip(head, widths, strict=True)))
    print("  ".join(f"{(f'{v:,}' if isinstance(v, int) else v):>{w}}" for v, w in zip(row, widths, strict=True)))
    refuted = [name for name, v in verdicts.items() if v.status == "refuted"]
    print("refuted: " + (", ".join(refuted) or "none"))


if __name__ == "__main__":
    main()
