"""Benchmark of the certificate search: graph and LP sizes and times of the known truths, beside the
brute-force check of the same certificate on every ring N <= 12 (the baseline, run side by side).

Run:  python benchmarks/bench_certificates.py [--max-window 4]

For each case: the window graph of the window that was proved (or of the largest tried), the LP's
variables and constraints there, the time of the whole search (every window tried), of the exact check
alone, and of the brute-force check (every state of every ring N <= 12 stepped with the reference step);
the last column is the exact check's time as a fraction of the brute force's.
"""

from __future__ import annotations

import argparse
import platform
import time

from recurrence.allsizes.certificate import brute_force_check, parse_density
from recurrence.allsizes.lifted import Family
from recurrence.allsizes.lp import solve_lp
from recurrence.allsizes.recurrent import check_certificate, prove_recurrent
from recurrence.allsizes.windows import build_window_graph

CASES: list[tuple[str, Family, list[str], str | None]] = [
    ("rule 184: 1100", Family(None, 1, 0, "fi"), ["1100"], None),
    ("rule 184: 0011", Family(None, 1, 0, "fi"), ["0011"], None),
    ("shift (tollbooth, V_max 1): 11", Family(None, 1, 0), ["11"], None),
    ("L 2, V 2, t 1: [1]10", Family(2, 2, 1), ["[1]10"], None),
    ("L 2, V 2, t 1: 01[1:+]", Family(2, 2, 1), ["01[1:+]"], None),
    ("L 3, V 2, t 0: 10[0]", Family(3, 2, 0), ["10[0]"], None),
    ("Lemma 3, L 2, V 2: 11, <=1/2", Family(2, 2, 0), ["11"], "<=1/2"),
    ("Lemma 3, L 4, V 3: 00, >=1/2", Family(4, 3, 0), ["00"], ">=1/2"),
]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--max-window", type=int, default=4)
    args = parser.parse_args()
    print(f"python {platform.python_version()}, {platform.machine()}")
    head = (f"{'case':32} {'status':8} {'m':>2} {'nodes':>6} {'edges':>7} {'LP vars':>8} {'LP rows':>8} "
            f"{'LP s':>6} {'search s':>9} {'exact s':>8} {'brute s':>8} {'exact/brute':>11}")
    print(head)
    for name, family, patterns, density in CASES:
        t0 = time.perf_counter()
        proof = prove_recurrent(family, patterns, density=density, max_window=args.max_window)
        search = time.perf_counter() - t0
        m = proof.window or args.max_window
        graph = build_window_graph(family, m, patterns)
        lp = solve_lp(graph, None if density is None else parse_density(density))
        exact = brute = None
        if proof.certificate is not None:
            exact = check_certificate(proof.certificate).seconds
            t1 = time.perf_counter()
            assert brute_force_check(proof.certificate, 12).valid
            brute = time.perf_counter() - t1
        ratio = f"{exact / brute:11.4f}" if exact is not None and brute else f"{'-':>11}"
        print(f"{name:32} {proof.status:8} {m:2d} {graph.nodes:6,d} {graph.edges:7,d} {lp.variables:8,d} "
              f"{lp.constraints:8,d} {lp.seconds:6.2f} {search:9.2f} "
              f"{exact if exact is not None else float('nan'):8.3f} {brute if brute is not None else float('nan'):8.2f}"
              f" {ratio}")


if __name__ == "__main__":
    main()
