"""Benchmark of ``recurrence conjecture``: the whole command against the exploration of its data alone.

Run:  python benchmarks/bench_conjecture.py [--spacing 3 --vmax 2 --t-wait 1] [--max-sites N]

Each run is a fresh process, so that its peak resident memory (``ru_maxrss`` of the child) is its own:

1. the baseline: every sector ``S(N, n)`` of the family's rings explored exhaustively and summarized, nothing
   else (what the fit needs as data);
2. ``recurrence conjecture`` at the same size: the data, the fit, the held-out checks (the next ring
   exhaustively, sampled states on a ring of about a thousand sites) and the report.

The ratios of (2) to (1) are printed beside the absolute figures; absolute times depend on the machine and on
what else runs on it.
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import time

BASELINE = """
import sys
from recurrence.conjecture.data import Family, default_max_sites, family_points
fam = Family({spacing}, {vmax}, ({t_wait},))
top = {max_sites} or default_max_sites(fam)
print(len(family_points(fam, top)), top)
"""

COMMAND = """
import resource, sys
from recurrence.cli import main
code = main({argv!r})
use = resource.getrusage(resource.RUSAGE_SELF)
print("peak", use.ru_maxrss, use.ru_utime + use.ru_stime, file=sys.stderr)
"""

PEAK = """
import resource
use = resource.getrusage(resource.RUSAGE_SELF)
print("peak", use.ru_maxrss, use.ru_utime + use.ru_stime, file=sys.stderr)
"""


def _run(code: str) -> tuple[float, float, int, str]:
    """Wall time, processor time, peak resident memory (KiB) as the child reports them, and its output."""
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    wall = time.perf_counter() - start
    _, peak, cpu = next(line.split() for line in done.stderr.splitlines() if line.startswith("peak "))
    return wall, float(cpu), int(peak), done.stdout


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--spacing", type=int, default=3)
    p.add_argument("--vmax", type=int, default=2)
    p.add_argument("--t-wait", type=int, default=1)
    p.add_argument("--max-sites", type=int, default=0, help="0: the command's default size")
    a = p.parse_args()
    machine = platform.processor() or platform.machine()
    print(f"{machine}, {os.cpu_count()} processors, Python {platform.python_version()}")
    code = BASELINE.format(spacing=a.spacing, vmax=a.vmax, t_wait=a.t_wait, max_sites=a.max_sites)
    base_wall, base_cpu, base_peak, out = _run(code + PEAK)
    sectors, top = out.split()
    print(f"baseline (explore the {sectors} sectors of N <= {top}): {base_wall:.1f} s wall, {base_cpu:.1f} s CPU, "
          f"peak {base_peak / 1024:.0f} MiB")
    argv = ["conjecture", "--spacing", str(a.spacing), "--vmax", str(a.vmax),
            "--t-wait", str(a.t_wait), "--quiet", *(["--max-sites", str(a.max_sites)] if a.max_sites else [])]
    wall, cpu, peak, out = _run(COMMAND.format(argv=argv))
    print(f"recurrence conjecture (data, fit, held-out, report): {wall:.1f} s wall, {cpu:.1f} s CPU, "
          f"peak {peak / 1024:.0f} MiB")
    print(f"ratios: wall {wall / base_wall:.2f}, CPU {cpu / base_cpu:.2f}, peak memory {peak / base_peak:.2f}")
    print(f"load average {os.getloadavg()[0]:.1f} at the end (other processes share the processors)")
    print(out.split("\n\nsympy")[0])


if __name__ == "__main__":
    main()
