"""Benchmark of the state-space engine: ratios measured side by side in one run.

Run:  python benchmarks/bench_statespace.py [--ladder 20,24,28] [--skip-networkx]

1. the batched numpy step against the reference step called state by state, same states;
2. the full functional-graph analysis against a plain networkx pipeline on the same successor
   table of about 10^6 states (time, and peak memory traced with tracemalloc in a second pass);
3. the scale ladder N = 20, 24, 28 (half filled, 2 booths, V_max = 3, t_wait = 1), each case in a
   fresh process so its peak resident memory is its own.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import platform
import time
import tracemalloc
from collections.abc import Callable
from typing import Any

import networkx as nx
import numpy as np

from recurrence.batch import batch_step
from recurrence.exploration import successor_table
from recurrence.graph import analyze_functional_graph
from recurrence.indexing import StateIndex
from recurrence.model import Ring
from recurrence.rules import step


def _timed(f: Callable[[], Any]) -> tuple[float, Any]:
    t = time.perf_counter()
    out = f()
    return time.perf_counter() - t, out


def _traced_peak(f: Callable[[], Any]) -> int:
    tracemalloc.start()
    f()
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return peak


def bench_step(sites: int = 20, count: int = 20_000) -> None:
    """Reference vs batched on the same states of one sector: the step alone, and the whole
    successor pipeline (unrank, T, rank); then batched at its working chunk size, one process
    and two."""
    ring = Ring.uniform(sites, 2, vmax=3, t_wait=1)
    index = StateIndex(ring, sites // 2)
    ids = np.linspace(0, index.size - 1, count).astype(np.int64)
    states = [index.unrank(int(i)) for i in ids]
    occ, wait = index.unrank_batch(ids)

    t_ref, ref = _timed(lambda: [step(ring, s).state for s in states])
    t_bat, (new_occ, new_wait, _) = _timed(lambda: batch_step(ring, occ, wait))
    assert [index.rank(s) for s in ref] == index.rank_batch(new_occ, new_wait).tolist(), "step disagrees"
    print(f"[1] N={sites}, {count:,} states of S({sites},{sites // 2}):")
    print(f"    step alone: reference {t_ref / count * 1e6:.2f} us/state, batched {t_bat / count * 1e6:.3f} "
          f"us/state, ratio {t_ref / t_bat:.0f}x")

    def reference() -> list[int]:
        return [index.rank(step(ring, index.unrank(int(i))).state) for i in ids]

    def batched() -> np.ndarray:
        return index.rank_batch(*batch_step(ring, *index.unrank_batch(ids))[:2])

    t_ref2, ref2 = _timed(reference)
    t_bat2, bat2 = _timed(batched)
    assert ref2 == bat2.tolist(), "batched pipeline disagrees with the reference"
    print(f"    unrank + T + rank: reference {t_ref2 / count * 1e6:.2f} us/state, batched "
          f"{t_bat2 / count * 1e6:.3f} us/state, ratio {t_ref2 / t_bat2:.0f}x")
    for jobs in (1, 2):
        t_tab, (succ, _) = _timed(lambda jobs=jobs: successor_table(ring, sites // 2, jobs=jobs))
        per = t_tab / succ.size * 1e6
        print(f"    whole successor table ({succ.size:,} states, {jobs} process{'es' if jobs > 1 else ''}): "
              f"{per:.3f} us/state, {t_ref2 / count * 1e6 / per:.0f}x the reference pipeline")


def _networkx_pipeline(succ: np.ndarray) -> tuple[int, int, int]:
    g = nx.DiGraph()
    g.add_nodes_from(range(succ.size))
    g.add_edges_from(zip(range(succ.size), succ.tolist(), strict=True))
    cycles = list(nx.attracting_components(g))
    basins = list(nx.weakly_connected_components(g))
    indeg = np.bincount(np.fromiter((d for _, d in g.in_degree()), dtype=np.int64))
    return len(cycles), len(basins), int(indeg[0])


def bench_analysis(sites: int = 22, skip_networkx: bool = False) -> None:
    ring = Ring.uniform(sites, 2, vmax=3, t_wait=1)
    succ, _ = successor_table(ring, sites // 2)
    t_np, g = _timed(lambda: analyze_functional_graph(succ))
    m_np = _traced_peak(lambda: analyze_functional_graph(succ))
    line = (f"[2] analysis of {succ.size:,} states (N={sites}): numpy {t_np:.2f} s, peak {m_np / 2**20:.0f} MiB")
    if skip_networkx:
        print(line)
        return
    t_nx, (cycles, basins, goe) = _timed(lambda: _networkx_pipeline(succ))
    assert cycles == basins == g.cycle_count and goe == g.garden_of_eden, "networkx disagrees"
    m_nx = _traced_peak(lambda: _networkx_pipeline(succ))
    print(f"{line}; networkx {t_nx:.2f} s, peak {m_nx / 2**20:.0f} MiB; "
          f"ratio {t_nx / t_np:.0f}x faster, {m_nx / m_np:.0f}x less memory")


def _vm_kib(field: str) -> int:
    """A ``/proc/self/status`` field in KiB (VmHWM: this process's peak resident memory)."""
    with open("/proc/self/status", encoding="ascii") as f:
        return next(int(line.split()[1]) for line in f if line.startswith(field + ":"))


def _ladder_case(sites: int, queue: Any) -> None:
    ring = Ring.uniform(sites, 2, vmax=3, t_wait=1)
    base = _vm_kib("VmRSS")
    t0 = time.perf_counter()
    succ, moves = successor_table(ring, sites // 2, jobs=2)
    t1 = time.perf_counter()
    graph = analyze_functional_graph(succ)
    t2 = time.perf_counter()
    del moves
    peak = _vm_kib("VmHWM") * 1024
    queue.put((sites, int(succ.size), t1 - t0, t2 - t1, peak, base * 1024, graph.recurrent, graph.cycle_count))


def bench_ladder(sizes: list[int]) -> None:
    ctx = mp.get_context("spawn")
    print("[3] scale ladder (half filled, 2 booths, V_max = 3, t_wait = 1), one fresh process each, "
          "successor table on 2 processes:")
    print(f"    {'N':>3} {'states':>12} {'step s':>8} {'graph s':>8} {'total s':>8} {'peak MiB':>9} "
          f"{'B/state':>8} {'recurrent':>10} {'cycles':>7}")
    for sites in sizes:
        q = ctx.Queue()
        p = ctx.Process(target=_ladder_case, args=(sites, q))
        p.start()
        n, size, ts, tg, peak, base, rec, cyc = q.get()
        p.join()
        print(f"    {n:>3} {size:>12,} {ts:>8.1f} {tg:>8.1f} {ts + tg:>8.1f} {peak / 2**20:>9.0f} "
              f"{(peak - base) / size:>8.1f} {rec:>10,} {cyc:>7,}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ladder", default="20,24,28")
    parser.add_argument("--skip-networkx", action="store_true")
    args = parser.parse_args()
    print(f"machine: {platform.machine()}, {mp.cpu_count()} cores, Python {platform.python_version()}, "
          f"numpy {np.__version__}, networkx {nx.__version__}")
    bench_step()
    bench_analysis(skip_networkx=args.skip_networkx)
    bench_ladder([int(x) for x in args.ladder.split(",") if x])


if __name__ == "__main__":
    main()
