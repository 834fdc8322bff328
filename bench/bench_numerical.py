"""Benchmark of the numerical 2D head-on ram (core.headon.numerical, docs/theory.md §6).

    python bench/bench_numerical.py [--batch 1000] [--loop 10]

M.V. ARCTIC (report Table 2, one bending mode), C1 = 3 MPa, k_ice = 20 GN/m, irreversible crushing.
Prints: one ram with the adaptive solver (target <= 0.2 s); a vectorised RK4 batch of N rams over
speed 2-10 kn and C2 0-0.9 (target <= 5 ms per ram on one core); a loop of single RK4 rams (per run,
extrapolated to N) and the batch speed-up. RK4 step: fastest period / 32 (about 4.4 ms).
For the mixed-C2 batch it also times, in the same run, the batch with the previous contact solve
(``--no-cold`` skips it): every stage's F_load by the bracketed Newton on F from the series start,
instead of the Newton on the crushed depth warm-started from the previous stage.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from core.constants import KNOT  # noqa: E402
from core.headon.numerical import PressureLaw, build_dof, fastest_period_s, simulate_ram, simulate_ram_batch  # noqa: E402
from core.headon.system import HeadOnParams  # noqa: E402

ARCTIC = dict(
    length_m=196.6, mass_kg=38030e3, waterplane_area_m2=3900.0, stem_angle_rad=np.radians(30.0),
    waterline_angle_rad=np.radians(30.0), keq_n_m=8.0e6, speed_m_s=4 * KNOT, friction=0.1,
    added_mass_surge=0.05, added_mass_heave=0.85, pitch_gyradius=0.83, waterplane_gyradius=0.95,
    hull_stiffness_lambda=25.0, bending_modes=1,
)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--batch", type=int, default=1000)
    ap.add_argument("--loop", type=int, default=10)
    ap.add_argument("--no-cold", action="store_true", help="skip the batch with the previous (cold) contact solve")
    ap.add_argument("--repeat", type=int, default=2, help="interleaved repeats of the mixed-C2 before/after timing")
    ap.add_argument("--skip-adaptive", action="store_true", help="skip the adaptive single-ram timing")
    args = ap.parse_args()
    law = PressureLaw(c1_pa=3.0e6, c2=0.5)
    p = HeadOnParams(**ARCTIC)
    dt = float(fastest_period_s(build_dof(p), law.elastic_stiffness_n_m)[0]) / 32
    simulate_ram(p, law)  # warm-up (imports, caches)
    for c2 in () if args.skip_adaptive else (0.5, 0.2):
        t0 = time.perf_counter()
        n = 5
        for _ in range(n):
            r = simulate_ram(p, PressureLaw(c1_pa=3.0e6, c2=c2))
        el = (time.perf_counter() - t0) / n
        print(f"adaptive, one ram (C2 = {c2}): {el:.3f} s  (Fmax {r.fmax_n / 1e6:.2f} MN, {r.n_steps} steps, target <= 0.2 s)")

    rng = np.random.default_rng(1)
    nb = args.batch
    speeds = rng.uniform(2.0, 10.0, nb) * KNOT
    for label, c2 in (("C2 = 0.5", np.full(nb, 0.5)), ("C2 in 0-0.9", rng.uniform(0.0, 0.9, nb))):
        params = HeadOnParams(**{**ARCTIC, "speed_m_s": speeds})
        t0 = time.perf_counter()
        b = simulate_ram_batch(params, PressureLaw(c1_pa=3.0e6, c2=c2), dt_s=dt)
        el_b = time.perf_counter() - t0
        nl = args.loop
        t0 = time.perf_counter()
        for i in range(nl):
            simulate_ram_batch(HeadOnParams(**{**ARCTIC, "speed_m_s": speeds[i]}), PressureLaw(c1_pa=3.0e6, c2=float(c2[i])), dt_s=dt)
        el_l = (time.perf_counter() - t0) / nl
        print(f"RK4 batch of {nb} ({label}): {el_b:.2f} s = {1e3 * el_b / nb:.2f} ms per ram, {b.n_steps} steps "
              f"(target <= 5 ms per ram); loop of single RK4 rams: {1e3 * el_l:.1f} ms per ram -> {el_l * nb:.1f} s "
              f"extrapolated; batch / loop time per ram {el_b / nb / el_l:.3f} (speed-up {el_l * nb / el_b:.0f}x); "
              f"all finished: {bool(np.all(b.finished))}")
        if label.startswith("C2 in") and not args.no_cold:
            # interleaved (now, previous, now, previous, ...), best of each: fair on a shared machine
            law_mixed = PressureLaw(c1_pa=3.0e6, c2=c2)
            el_now, el_prev = [el_b], []
            for _ in range(args.repeat):
                cold = _cold_contact()
                try:
                    t0 = time.perf_counter()
                    bc = simulate_ram_batch(params, law_mixed, dt_s=dt)
                    el_prev.append(time.perf_counter() - t0)
                finally:
                    cold()
                if len(el_now) < args.repeat:
                    t0 = time.perf_counter()
                    simulate_ram_batch(params, law_mixed, dt_s=dt)
                    el_now.append(time.perf_counter() - t0)
            dev = float(np.max(np.abs(bc.fmax_n / b.fmax_n - 1.0)))
            e_now, e_prev = min(el_now), min(el_prev)
            print(f"  mixed C2, best of {args.repeat} interleaved: previous (cold) contact solve {1e3 * e_prev / nb:.2f} ms "
                  f"per ram -> now {1e3 * e_now / nb:.2f} ms per ram ({e_prev / e_now:.2f}x); now / loop per ram "
                  f"{e_now / nb / el_l:.4f}; max |dFmax|/Fmax between the two {dev:.1e}")


def _cold_contact():
    """Swap the RK4 stage solve for the previous one (load_force_n from the series start); returns the undo."""
    from core.headon.numerical import contact, rk4

    warm = rk4.load_force_warm_n

    def cold(delta, a, n, k, _e_prev):
        f = contact.load_force_n(delta, a, n, k)
        return f, f / k

    rk4.load_force_warm_n = cold
    return lambda: setattr(rk4, "load_force_warm_n", warm)


if __name__ == "__main__":
    main()
