"""Benchmark of the proofs for every ring size: the k-step image graph's size and time, per family.

Run:  python benchmarks/bench_allsizes.py [--quick] [--max-nodes M] [--pattern P]

For V_max 1–3, t_wait 0–2, spacing L 1–6 and k 1–3 (``--quick``: V_max 1–2, k 1–2), the image graph of
the pattern (``[1]01`` by default) is built and the ring sizes whose rings with an empty site show it in
T^k(S) are computed (the full ring is decided apart, in no time): one row per family with the graph's
nodes and edges, the seconds spent building it and computing the lengths, and the answer.  A graph above
``--max-nodes`` is refused up front with the count of windows reached.  On graphs of at most 3,000 nodes
the lengths are also computed by the naive twin (reachable sets until they repeat), side by side: the
ratio of the two times is printed, and the two answers must agree.
"""

from __future__ import annotations

import argparse
import itertools
import platform
import time

from recurrence.allsizes.image import check_patterns, image_graph, in_blocks, marked_nodes, nonfull_nodes
from recurrence.allsizes.lengths import naive_walk_lengths, walk_lengths
from recurrence.allsizes.lifted import Family
from recurrence.errors import ResourceError

NAIVE_NODES = 3_000


def row(family: Family, steps: int, pattern: str, max_nodes: int) -> str:
    """One line of the table."""
    head = f"{family.spacing:>2} {family.vmax:>2} {family.t_wait:>2} {steps:>2}"
    pats = check_patterns(family, [pattern])
    t0 = time.perf_counter()
    try:
        g = image_graph(family, steps, pats, max_nodes=max_nodes)
    except ResourceError as exc:
        return f"{head}  refused: {exc}"
    t1 = time.perf_counter()
    marked, required = marked_nodes(g, pats), nonfull_nodes(g)
    clever = walk_lengths(g.succ, marked, required)
    t2 = time.perf_counter()
    ratio = ""
    if g.size.nodes <= NAIVE_NODES:
        naive = naive_walk_lengths(g.succ, marked, required)
        t3 = time.perf_counter()
        assert clever.lengths == naive.lengths
        ratio = f"  (naive twin {(t3 - t2) / max(t2 - t1, 1e-9):.1f}x the time)"
    answer = in_blocks(clever.lengths, family.period).describe()
    return (f"{head} {g.size.nodes:>9,} {g.size.edges:>10,} {t1 - t0:8.2f} {t2 - t1:9.2f}  "
            f"{answer} (rings with an empty site){ratio}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="V_max 1-2 and k 1-2 only")
    parser.add_argument("--max-nodes", type=int, default=400_000, help="refuse a graph above this")
    parser.add_argument("--pattern", default="[1]01", help="the pattern asked for (default [1]01)")
    args = parser.parse_args()
    vmaxes, steps = ((1, 2), (1, 2)) if args.quick else ((1, 2, 3), (1, 2, 3))
    print(f"# {platform.python_implementation()} {platform.python_version()}, pattern {args.pattern}")
    print(" L  V  t  k     nodes      edges  graph s  lengths s  ring sizes with the pattern in T^k(S)")
    for vmax, t_wait, spacing, k in itertools.product(vmaxes, (0, 1, 2), range(1, 7), steps):
        print(row(Family(spacing, vmax, t_wait), k, args.pattern, args.max_nodes), flush=True)


if __name__ == "__main__":
    main()
