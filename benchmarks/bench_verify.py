"""Benchmark of the main job: ``recurrence verify`` on a fresh store, a reference engine beside this one.

The reference is any git revision of this repository (``--base REV``), checked out into a temporary
worktree; this tree is the one the script lives in.  Each round runs, in fresh processes and alternating,
``python -m recurrence verify --store <fresh file> --quiet`` (plus any arguments after ``--``) with
``PYTHONPATH`` pointing at each tree.  It prints the CPU time (user + system, the run's worker processes
included) of each, their ratio, the machine and its load, and asserts that both printed the same verdict
table.  CPU time, not wall time: on a shared machine the wall time measures the other jobs too.

Run:  python benchmarks/bench_verify.py --base REV [--rounds R] [-- VERIFY-ARGS...]
e.g.  python benchmarks/bench_verify.py --base HEAD~3 -- --max-sites 8
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent.parent


def _cpu_of_children() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _run(tree: Path, store: Path, extra: list[str]) -> tuple[float, float, str]:
    """CPU seconds, wall seconds and the printed output of one ``verify`` in a fresh process."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    argv = [sys.executable, "-m", "recurrence", "verify", "--store", str(store), "--quiet", *extra]
    cpu0, wall0 = _cpu_of_children(), time.perf_counter()
    done = subprocess.run(argv, env=env, cwd=tree, capture_output=True, text=True, check=False)
    cpu, wall = _cpu_of_children() - cpu0, time.perf_counter() - wall0
    if done.returncode not in (0, 1):  # 1: a claim failed, which is a verdict, not a crash
        sys.exit(f"verify in {tree} exited {done.returncode}:\n{done.stderr}")
    return cpu, wall, done.stdout


def _checkout(rev: str, into: Path) -> Path:
    subprocess.run(["git", "-C", str(HERE), "worktree", "add", "--detach", "--quiet", str(into), rev], check=True)
    return into


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--base", required=True, help="git revision of the reference engine")
    parser.add_argument("--rounds", type=int, default=1)
    parser.add_argument("verify", nargs="*", help="arguments passed on to recurrence verify (after --)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="bench-verify-") as tmp:
        base = _checkout(args.base, Path(tmp) / "base")
        try:
            times: dict[str, list[tuple[float, float]]] = {"reference": [], "this tree": []}
            outputs: dict[str, set[str]] = {"reference": set(), "this tree": set()}
            for r in range(args.rounds):
                for name, tree in (("reference", base), ("this tree", HERE)):
                    cpu, wall, out = _run(tree, Path(tmp) / f"{name.replace(' ', '-')}-{r}.db", args.verify)
                    times[name].append((cpu, wall))
                    outputs[name].add(out)
        finally:
            subprocess.run(["git", "-C", str(HERE), "worktree", "remove", "--force", str(base)], check=True)
    assert len(outputs["reference"] | outputs["this tree"]) == 1, "the two engines printed different verdicts"
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    print(f"machine: {platform.platform()}, {os.cpu_count()} CPUs, Python {platform.python_version()}; "
          f"load average {load}; {args.rounds} round(s), medians")
    print(f"recurrence verify --quiet {' '.join(args.verify)}".rstrip())
    cpu = {name: statistics.median(c for c, _ in t) for name, t in times.items()}
    for name, t in times.items():
        print(f"  {name:<10} CPU {cpu[name]:8.2f} s   wall {statistics.median(w for _, w in t):8.2f} s")
    print(f"  ratio      {cpu['reference'] / cpu['this tree']:.2f}x less CPU time; verdict tables identical")


if __name__ == "__main__":
    main()
