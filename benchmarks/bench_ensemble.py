"""Benchmark of the batched exact orbit engine on rings of 10^4 sites.

Cases (d_booth = 1/10, t_wait = 2, N = 10^4):

(i)  V_max = 3, rho = 3/10: Theorem 1 case (b), jammed; 256 samples.
(ii) V_max = 4, rho = 4/25: case (c), the flat regime (transients and periods grow like N); 64 samples.

For each case: wall time, closed/open rows, the distinct attractor speeds, Theorem 1, the spreads
of mu and lambda, and the orbit engine's row-steps per second.  Then a side-by-side comparison on
the same rows for the same number of steps: the batched step against the reference single-state
loop ``recurrence.rules.step`` (the states reached are checked equal), and a table of how mu and
lambda grow with N in case (ii).

Run:  python benchmarks/bench_ensemble.py [--quick] [--samples-scale F]
"""

from __future__ import annotations

import argparse
import time
from fractions import Fraction

from recurrence import _ensemble_engine as engine
from recurrence.ensemble import EnsembleResult, ensemble_states, finite_size_scan, random_ensemble
from recurrence.model import Ring
from recurrence.rules import step

CASES = {"i": (3, Fraction(3, 10)), "ii": (4, Fraction(4, 25))}  # V_max, rho


def run_case(name: str, sites: int, samples: int, seed: int) -> EnsembleResult:
    vmax, density = CASES[name]
    ring = Ring.uniform(sites, sites // 10, vmax, 2)
    cars = int(density * sites)
    t0 = time.perf_counter()
    res = random_ensemble(ring, cars, samples, seed=seed, progress=None)
    seconds = time.perf_counter() - t0
    row_steps = sum(r.steps for r in res.rows)
    print(f"case ({name}): N = {sites}, V_max = {ring.vmax}, t_wait = 2, d_booth = 1/10, "
          f"n = {cars} (rho = {res.density}), {samples} samples")
    print(f"  time {seconds:.1f} s; closed {res.closed}, open {res.open}; "
          f"{row_steps:,} row-steps, {row_steps / seconds:,.0f} row-steps/s")
    print(f"  speeds {', '.join(f'{v} x{c}' for v, c in res.speeds.items())}; "
          f"Theorem 1 {res.theorem} (regime {res.regime}); mismatches {len(res.mismatches)}")
    for label, s in (("mu", res.transient), ("lambda", res.period)):
        if s is not None:
            print(f"  {label}: min {s.min}, median {s.median}, max {s.max}")
    return res


def side_by_side(sites: int, samples: int, ref_rows: int, steps: int) -> None:
    """Batched row-steps/s against the reference ``model.step`` loop on the same rows and steps."""
    ring = Ring.uniform(sites, sites // 10, 4, 2)
    states = ensemble_states(ring, int(Fraction(4, 25) * sites), samples, seed=99)
    tab, batch = engine.Tables.of(ring), engine.encode(ring, list(states))
    start, times = batch, []
    for _ in range(5):  # the batched run is short: take the median of five
        batch, t0 = start, time.perf_counter()
        for _ in range(steps):
            batch = engine.step(tab, batch)[0]
        times.append(time.perf_counter() - t0)
    batched = samples * steps / sorted(times)[2]
    t0 = time.perf_counter()
    single = engine.encode(ring, list(states[:1]))
    for _ in range(steps):
        single = engine.step(tab, single)[0]
    one_row = steps / (time.perf_counter() - t0)
    t0 = time.perf_counter()
    reached = []
    for s in states[:ref_rows]:
        for _ in range(steps):
            s = step(ring, s).state
        reached.append(s)
    reference = ref_rows * steps / (time.perf_counter() - t0)
    assert engine.decode(ring, batch)[:ref_rows] == reached, "batched and reference states differ"
    print(f"side by side (case (ii) ring, N = {sites}, {steps} steps): batched {batched:,.0f} "
          f"row-steps/s on {samples} rows; reference model.step {reference:,.1f} row-steps/s on "
          f"{ref_rows} of the same rows; ratio {batched / reference:,.0f}x (states equal)")
    print(f"  (the same numpy engine on one row: {one_row:,.0f} row-steps/s; batching gains "
          f"{batched / one_row:,.1f}x over it)")


def growth_table(sizes: list[int], samples: int, big: EnsembleResult | None) -> None:
    """mu and lambda against N in case (ii); the N = 10^4 row is the case (ii) run above."""
    scan = list(finite_size_scan(sizes, spacing=10, vmax=4, t_wait=2, density=Fraction(4, 25),
                                 samples=samples, seed=7, progress=None))
    if big is not None:
        scan.append(big)
    print("growth with N, case (ii) (V_max = 4, t_wait = 2, d_booth = 1/10, rho = 4/25):")
    print(f"  {'N':>6}  {'rows':>4}  {'closed':>6}  {'mean <V>':>8}  {'mu min/med/max':<20}  "
          f"{'mu_max/N':>8}  {'lambda min/med/max':<22}  lambda/N")
    for r in scan:
        mu, lam = r.transient, r.period
        if mu is None or lam is None:
            print(f"  {r.ring.sites:>6}  {r.samples:>4}  {r.closed:>6}  (no closed rows)")
            continue
        print(f"  {r.ring.sites:>6}  {r.samples:>4}  {r.closed:>6}  {r.mean_speed!s:>8}  "
              f"{f'{mu.min} / {mu.median} / {mu.max}':<20}  {mu.max / r.ring.sites:>8.3f}  "
              f"{f'{lam.min} / {lam.median} / {lam.max}':<22}  {lam.median / r.ring.sites}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="N = 2000 and fewer samples (smoke run)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    sites, scale = (2000, 8) if args.quick else (10_000, 1)
    t0 = time.perf_counter()
    run_case("i", sites, 256 // scale, args.seed)
    big = run_case("ii", sites, 64 // scale, args.seed)
    side_by_side(sites, 64 // scale, ref_rows=2, steps=20 if args.quick else 10)
    growth_table([500, 1000, 2000] if args.quick else [1000, 2000, 4000], 16 // min(scale, 4), big)
    print(f"total {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
