"""Benchmark: vectorised head-on Fmax vs a per-case loop, and one REST call's p50 latency.

Run: .venv/bin/python bench/bench_headon.py   (prints ratios measured in the same run)
Targets (issue 2): >= 50,000 cases/s and >= 30x the loop; REST p50 <= 10 ms with history and envelopes.
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from core.constants import G, KNOT, RHO_W  # noqa: E402
from core.headon.analytical import fmax_batch  # noqa: E402
from core.headon.system import HeadOnParams, build_system  # noqa: E402

import baseline_modal  # noqa: E402  (bench/, the solver before the speed work)


def arctic(kappa, speed_kn=4.0, modes=1):
    return HeadOnParams(
        length_m=196.6, mass_kg=38030e3, waterplane_area_m2=3900.0, stem_angle_rad=np.radians(30.0),
        waterline_angle_rad=np.radians(30.0), keq_n_m=kappa * RHO_W * G * 3900.0, speed_m_s=speed_kn * KNOT,
        hull_stiffness_lambda=25.0 if modes else None, bending_modes=modes,
    )


def bench_vectorised(n_cases=100_000, n_loop=500, modes=1):
    rng = np.random.default_rng(1)
    kappa = rng.uniform(0.05, 1.0, n_cases)
    fmax_batch(arctic(kappa[:100], modes=modes))  # warm up
    t0 = time.perf_counter()
    _, _, peak = fmax_batch(arctic(kappa, modes=modes))
    t_vec = time.perf_counter() - t0
    t0 = time.perf_counter()
    loop = [fmax_batch(arctic(float(k), modes=modes))[2].fmax_n[0] for k in kappa[:n_loop]]
    t_loop = (time.perf_counter() - t0) / n_loop
    assert np.allclose(loop, peak.fmax_n[:n_loop], rtol=1e-10)
    rate_vec = n_cases / t_vec
    rate_loop = 1.0 / t_loop
    print(f"vectorised ({modes} bending mode(s)): {n_cases} cases in {t_vec:.3f} s = {rate_vec:,.0f} cases/s")
    print(f"per-case loop:                  {rate_loop:,.0f} cases/s   ratio {rate_vec / rate_loop:.1f}x")
    return rate_vec, rate_loop


def bench_vs_baseline(n_cases=100_000, modes=1, repeats=3):
    """Vectorised cases/s against the pre-speed roots + peak search, interleaved in this run (best of ``repeats``)."""
    rng = np.random.default_rng(1)
    p = arctic(rng.uniform(0.05, 1.0, n_cases), modes=modes)
    new, old = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        _, _, peak = fmax_batch(p)
        new.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        ref = baseline_modal.find_peak(baseline_modal.solve_modal(build_system(p)), points_per_period=8)
        old.append(time.perf_counter() - t0)
    assert np.allclose(peak.fmax_n, ref.fmax_n, rtol=1e-12, atol=0)
    print(f"vectorised ({modes} bending mode(s)) vs baseline: {n_cases / min(new):,.0f} vs {n_cases / min(old):,.0f} cases/s, "
          f"ratio {min(old) / min(new):.2f}x")


def bench_rest(n=200):
    from fastapi.testclient import TestClient

    from app.main import app
    from app.schemas.headon import ARCTIC_EXAMPLE

    client = TestClient(app)
    for _ in range(10):
        client.post("/api/v1/headon", json=ARCTIC_EXAMPLE)
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        r = client.post("/api/v1/headon", json=ARCTIC_EXAMPLE)
        times.append(time.perf_counter() - t0)
        assert r.status_code == 200
    p50 = statistics.median(times) * 1e3
    p99 = float(np.percentile(times, 99)) * 1e3
    print(f"REST POST /api/v1/headon (201-point history, 51-station envelopes): p50 {p50:.2f} ms, p99 {p99:.2f} ms, {len(r.content)} bytes")


if __name__ == "__main__":
    bench_vs_baseline(modes=1)
    bench_vectorised(modes=0)
    bench_vectorised(modes=1)
    bench_vectorised(modes=3, n_cases=50_000)
    bench_rest()
