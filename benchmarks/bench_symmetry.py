"""Benchmark of the rotation quotient: the engine on rotation classes against the whole space, side by side.

Run:  python benchmarks/bench_symmetry.py [--jobs 2] [--big] [--big-full] [--skip-ratios]

1. uniform rings with K = 2, 3, 4, 6 and 12 booths, each sector explored whole (``symmetry=False``) and on
   rotation classes, one fresh process per run so that each peak resident memory is its own; the summaries
   are compared, and the ratios (time, peak memory above the interpreter's baseline) are printed beside the
   target K/2;
2. with ``--big``: the N = 28, 2-booth, half-filled sector (89,890,900 states) on rotation classes, its wall
   time and peak memory; ``--big-full`` runs the whole space of it too (about 3 GiB, minutes).
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import platform
import time
from typing import Any

import numpy as np

from recurrence.exploration import explore
from recurrence.model import Ring
from recurrence.symmetry import class_count

CASES = [  # (N, K, V_max, t_wait, n): sectors of 4·10^6 - 1.5·10^7 states
    (24, 2, 3, 1, 12),
    (24, 3, 3, 1, 12),
    (24, 4, 3, 1, 10),
    (24, 6, 3, 1, 10),
    (12, 12, 3, 3, 7),
]


def _vm_kib(field: str) -> int:
    """A ``/proc/self/status`` field in KiB (VmHWM: this process's peak resident memory)."""
    with open("/proc/self/status", encoding="ascii") as f:
        return next(int(line.split()[1]) for line in f if line.startswith(field + ":"))


def _case(spec: tuple[int, int, int, int, int], symmetry: bool, jobs: int, queue: Any) -> None:
    sites, booths, vmax, t_wait, cars = spec
    ring = Ring.uniform(sites, booths, vmax, t_wait)
    base = _vm_kib("VmRSS")
    t0 = time.perf_counter()
    summary = explore(ring, cars, symmetry=symmetry, jobs=jobs).summary()
    seconds = time.perf_counter() - t0
    queue.put((summary, seconds, (_vm_kib("VmHWM") - base) * 1024))


def _run(spec: tuple[int, int, int, int, int], symmetry: bool, jobs: int) -> tuple[Any, float, int]:
    ctx = mp.get_context("spawn")
    queue = ctx.Queue()
    p = ctx.Process(target=_case, args=(spec, symmetry, jobs, queue))
    p.start()
    out = queue.get()
    p.join()
    return out  # type: ignore[no-any-return]


def bench_ratios(jobs: int) -> None:
    print(f"[1] whole space vs rotation classes, one fresh process per run, {jobs} process(es) stepping:")
    print(f"    {'ring':<22} {'states':>11} {'classes':>10} {'full s':>7} {'quot s':>7} {'faster':>7} "
          f"{'full MiB':>9} {'quot MiB':>9} {'leaner':>7} {'K/2':>5}")
    for spec in CASES:
        sites, booths, vmax, t_wait, cars = spec
        ring = Ring.uniform(sites, booths, vmax, t_wait)
        full, t_full, m_full = _run(spec, False, jobs)
        quot, t_quot, m_quot = _run(spec, True, jobs)
        assert full == quot, f"the quotient's summary differs on {spec}"
        name = f"N={sites} K={booths} V={vmax} t={t_wait} n={cars}"
        print(f"    {name:<22} {full.size:>11,} {class_count(ring, cars):>10,} {t_full:>7.1f} {t_quot:>7.1f} "
              f"{t_full / t_quot:>6.1f}x {m_full / 2**20:>9.0f} {m_quot / 2**20:>9.0f} {m_full / m_quot:>6.1f}x "
              f"{booths / 2:>5.1f}")


def bench_big(jobs: int, full: bool) -> None:
    spec = (28, 2, 3, 1, 14)
    print(f"[2] N=28, 2 booths, V_max=3, t_wait=1, n=14, {jobs} process(es) stepping:")
    quot, t_quot, m_quot = _run(spec, True, jobs)
    print(f"    rotation classes: {quot.size:,} states, {t_quot:.1f} s, peak {m_quot / 2**30:.2f} GiB above "
          "the interpreter")
    if full:
        whole, t_full, m_full = _run(spec, False, jobs)
        assert whole == quot, "the quotient's summary differs"
        print(f"    whole space:      {t_full:.1f} s, peak {m_full / 2**30:.2f} GiB; ratios "
              f"{t_full / t_quot:.1f}x faster, {m_full / m_quot:.1f}x leaner")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--big", action="store_true", help="also the N = 28 half-filled sector")
    parser.add_argument("--big-full", action="store_true", help="and its whole space")
    parser.add_argument("--skip-ratios", action="store_true", help="only the N = 28 sector")
    args = parser.parse_args()
    print(f"machine: {platform.machine()}, {mp.cpu_count()} cores, Python {platform.python_version()}, "
          f"numpy {np.__version__}")
    if not args.skip_ratios:
        bench_ratios(args.jobs)
    if args.big or args.big_full:
        bench_big(args.jobs, args.big_full)


if __name__ == "__main__":
    main()
