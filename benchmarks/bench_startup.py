"""Benchmark of the command line's start-up: ``recurrence --version`` beside a bare interpreter.

Each round runs, in fresh processes and alternating, ``python -c pass`` (the baseline: the interpreter's
own start-up on this machine, this moment) and ``python -m recurrence --version``.  It prints the median
wall time of each, their difference (the package's own share) and their ratio, with the machine it ran on.
The target is ``recurrence --version`` under 0.3 s: the command line imports an engine only in the command
that runs it.

Run:  python benchmarks/bench_startup.py [--rounds R]
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import subprocess
import sys
import time


def _wall(argv: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(argv, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=15)
    args = parser.parse_args()
    base, ours = [], []
    for _ in range(args.rounds):
        base.append(_wall([sys.executable, "-c", "pass"]))
        ours.append(_wall([sys.executable, "-m", "recurrence", "--version"]))
    b, o = statistics.median(base), statistics.median(ours)
    print(f"machine: {platform.platform()}, {os.cpu_count()} CPUs, Python {platform.python_version()}; "
          f"{args.rounds} rounds, medians")
    print(f"python -c pass                {b:.3f} s")
    print(f"recurrence --version          {o:.3f} s   (+{o - b:.3f} s, {o / b:.1f}x the bare interpreter)")


if __name__ == "__main__":
    main()
