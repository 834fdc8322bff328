"""Benchmark: design-rule synthesis end to end (sample, solve, fit) vs the exact solver alone.

Run: .venv/bin/python bench/bench_synthesis.py [n_samples] [n_moment] [--serial]
Target (issue 15): 10^6 samples end to end <= 10 s on this machine (2 cores). Printed, in the same
run: the end-to-end wall time with the default settings (workers=None: the driver and one helper
process on 2 cores, core.studies.synthesis.parallel) and its CPU seconds (this process and its
helpers, from getrusage: on a loaded machine the wall time is inflated, the CPU time much less);
the solver's cases/s alone (fmax_batch on the same kind of samples) against the pre-speed solver
(bench/baseline_modal.py), timed interleaved, as a ratio; with ``--serial`` the serial run (workers=1)
too, as wall and CPU ratios, and the largest difference of the two rules; the moment target's cost
per 10^5 samples, and the peak resident memory of the process.
Case: M.V. ARCTIC (one bending mode, consistent distribution) over beta 20-40 deg, kappa 0.1-1,
2-10 kn, geosims 0.5-2 (log), eq 61's four terms, Sobol, seed 1.
"""

from __future__ import annotations

import os
import resource
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from core.constants import G, KNOT, RHO_W  # noqa: E402
from core.headon.analytical import PEAK_POINTS_PER_PERIOD, fmax_batch, with_mode_mass_shape  # noqa: E402
from core.headon.system import HeadOnParams, build_system  # noqa: E402

import baseline_modal  # noqa: E402  (bench/, the solver before the speed work)
from core.studies.synthesis import Range, case_batch, draw_samples, resolve_workers, synthesize_rule  # noqa: E402

ARCTIC = HeadOnParams(
    length_m=196.6, mass_kg=38030e3, waterplane_area_m2=3900.0, stem_angle_rad=np.radians(30.0),
    waterline_angle_rad=np.radians(30.0), keq_n_m=8.0e6, speed_m_s=4 * KNOT, friction=0.1,
    added_mass_surge=0.05, added_mass_heave=0.85, pitch_gyradius=0.83, waterplane_gyradius=0.95,
    hull_stiffness_lambda=25.0, bending_modes=1,
)
RANGES = {
    "stem_angle_rad": Range(np.radians(20.0), np.radians(40.0)),
    "kappa": Range(0.1, 1.0),
    "speed_m_s": Range(2 * KNOT, 10 * KNOT),
    "geosim_scale": Range(0.5, 2.0, log=True),
}
TERMS = ("kappa", "sin_stem_angle", "displacement_buoyancy", "speed_m_s")


def peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def baseline_fmax_batch(p):
    """fmax_batch with the pre-speed roots and peak search (same system, same grid density)."""
    system = build_system(with_mode_mass_shape(p, "consistent"))
    modal = baseline_modal.solve_modal(system)
    return baseline_modal.find_peak(modal, points_per_period=PEAK_POINTS_PER_PERIOD)


def bench_solver(n=2**16, repeats=3):
    """Solver cases/s (wall and CPU of this one process), new and baseline interleaved (best of ``repeats``
    each); also checks they agree. Returns (cases/s by CPU time, CPU-time ratio new / baseline)."""
    p = case_batch(ARCTIC, draw_samples(RANGES, n, seed=2))
    warm = case_batch(ARCTIC, draw_samples(RANGES, 256, seed=3))
    fmax_batch(warm, mass_distribution="consistent")
    baseline_fmax_batch(warm)
    new, old, new_cpu, old_cpu = [], [], [], []
    for _ in range(repeats):
        c0, t0 = time.process_time(), time.perf_counter()
        _, _, peak = fmax_batch(p, mass_distribution="consistent")
        new.append(time.perf_counter() - t0)
        new_cpu.append(time.process_time() - c0)
        c0, t0 = time.process_time(), time.perf_counter()
        ref = baseline_fmax_batch(p)
        old.append(time.perf_counter() - t0)
        old_cpu.append(time.process_time() - c0)
    dev = float(np.max(np.abs(peak.fmax_n / ref.fmax_n - 1.0)))
    rate, rate_old = n / min(new), n / min(old)
    rate_cpu, rate_old_cpu = n / min(new_cpu), n / min(old_cpu)
    print(f"solver alone (fmax_batch, same ranges): {n} cases at {rate:,.0f} cases/s wall, {rate_cpu:,.0f} per CPU s; "
          f"baseline {rate_old:,.0f} wall, {rate_old_cpu:,.0f} per CPU s; ratio {rate / rate_old:.2f}x wall, "
          f"{rate_cpu / rate_old_cpu:.2f}x CPU (interleaved, best of {repeats}); max |Fmax/Fmax_baseline - 1| = {dev:.1e}")
    return rate_cpu, rate_cpu / rate_old_cpu


def cpu_seconds() -> float:
    """User + system CPU [s] of this process and of its finished children (the pool's helpers are joined)."""
    own, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def bench_end_to_end(n, target="fmax_normal_n", workers=None):
    c0, t0 = cpu_seconds(), time.perf_counter()
    res = synthesize_rule(ARCTIC, RANGES, target=target, terms=TERMS, samples=n, seed=1, sampling="sobol",
                          workers=workers)
    wall, cpu = time.perf_counter() - t0, cpu_seconds() - c0
    print(f"synthesis {target} (workers {workers or 'default'} -> {resolve_workers(workers, n)} processes): {n:,} samples "
          f"in {wall:.2f} s wall = {n / wall:,.0f} samples/s, {cpu:.2f} CPU s (all processes) = {cpu * 1e6 / n:.1f} CPU s "
          f"per 10^6 (waited on the exact model {res.solve_seconds:.2f} s, the rest {wall - res.solve_seconds:.2f} s)")
    print(f"  {res.formula}   r2 {res.r2:.5f}, refused {res.refused}")
    e = res.error_percent
    print(f"  rule error %: min {e.min:+.2f} p5 {e.p5:+.2f} p50 {e.p50:+.2f} p95 {e.p95:+.2f} max {e.max:+.2f}; "
          f"C_0.95 = {res.coefficient_conservative:.6g}")
    if res.eq61 is not None:
        e = res.eq61.error_percent
        print(f"  eq 61 error %: min {e.min:+.2f} p5 {e.p5:+.2f} p50 {e.p50:+.2f} p95 {e.p95:+.2f} max {e.max:+.2f}")
    return wall, cpu, res


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    n = int(float(args[0])) if args else 10**6
    n_moment = int(float(args[1])) if len(args) > 1 else 10**5
    rate, ratio = bench_solver()
    wall, cpu, res = bench_end_to_end(n)
    if "--serial" in sys.argv:
        wall_1, cpu_1, res_1 = bench_end_to_end(n, workers=1)
        same = max(abs(a / b - 1.0) for a, b in zip(res.exponents, res_1.exponents))
        print(f"serial / default: wall {wall_1 / wall:.2f}x, CPU {cpu_1 / cpu:.2f}x; max relative exponent "
              f"difference {same:.1e}")
    per_1e6 = wall * 1e6 / n
    print(f"RESULT: 10^6 samples end to end (default settings) {per_1e6:.1f} s wall, {cpu * 1e6 / n:.1f} CPU s; "
          f"solver alone {rate:,.0f} cases per CPU s = {ratio:.2f}x the baseline (same run); target <= 10 s wall: "
          f"{'met' if per_1e6 <= 10 else 'NOT met'} on this run (machine load: {os.getloadavg()[0]:.1f} on "
          f"{os.cpu_count()} CPUs)")
    if n_moment:
        wall_m, _, _ = bench_end_to_end(n_moment, target="moment_peak_nm")
        print(f"moment target: {wall_m * 1e5 / n_moment:.1f} s per 10^5 samples end to end")
    print(f"peak resident memory of this process: {peak_rss_mb():.0f} MB")


if __name__ == "__main__":
    main()
