"""Fixed-step RK4 of the shoulder model (the report's Mathcad ``rkfixed``), vectorised over a batch.

State array shape (22, N): the 20 states of Table 5, the contact work and the drag work [SI].
"""

from __future__ import annotations

import math
from typing import Callable, Sequence

import numpy as np

from core.errors import ShoulderInputError

from .case import N_STATES, ShoulderCase, SimulationCancelled
from .dynamics import energy_j, initial_state, rhs
from .params import pack_cases
from .results import ShoulderResult, count_peaks, decimation, first_peak_separate
from .validation import check_run

__all__ = ["rk4_batch", "simulate_batch", "simulate"]


def rk4_batch(p: dict, n_steps: int, dt: float, max_points: int, progress, should_cancel, progress_every: int):
    """RK4 of packed cases ``p`` over ``n_steps`` steps of ``dt`` [s]; one ShoulderResult per case."""
    N = p["v0"].shape[0]
    Y = initial_state(p)
    e0_k, e0_p = energy_j(Y, p)
    e0 = e0_k + e0_p
    dec = decimation(n_steps, max_points)
    rec_idx = list(range(0, n_steps + 1, dec))
    if rec_idx[-1] != n_steps:
        rec_idx.append(n_steps)
    n_rec = len(rec_idx)
    rec_t = np.array(rec_idx, dtype=float) * dt
    rec_F = np.empty((n_rec, N))
    rec_ship = np.empty((n_rec, N, 6))
    rec_floe = np.empty((n_rec, N, 3))
    rec_hull = np.empty((n_rec, N, 3))
    rec_zeta = np.empty((n_rec, N))
    f_full = np.empty((n_steps + 1, N))  # full-resolution force (peaks, first-peak separation)
    fmax = np.zeros(N)
    i_max = np.zeros(N, dtype=np.int64)
    f_prev = np.zeros(N)
    first_f = np.full(N, np.nan)
    first_i = np.full(N, -1, dtype=np.int64)
    roll_max = np.zeros(N)
    side_max = np.zeros(N)
    pk_ship = np.zeros((N, 6))  # poses at the step of Fmax (full resolution, for the 3D view)
    pk_floe = np.zeros((N, 3))
    pk_hull = np.full((N, 3), np.nan)
    j = 0
    half = 0.5 * dt
    sixth = dt / 6.0
    proj = p["proj"]
    for i in range(n_steps + 1):
        if p["_any_proj"] and i > 0:
            _, a0 = rhs(Y, p, aux=True)
            Y[18] = np.where(proj, np.maximum(Y[18], a0["zeta"]), Y[18])
        k1, a = rhs(Y, p, aux=True)
        F = a["force"]
        f_full[i] = F
        better = F > fmax
        fmax = np.where(better, F, fmax)
        i_max = np.where(better, i, i_max)
        if better.any():
            b = better[:, None]
            pk_ship = np.where(b, Y[0:12:2].T, pk_ship)
            pk_floe = np.where(b, Y[12:18:2].T, pk_floe)
            pk_hull = np.where(b, np.stack(a["hull"], axis=1), pk_hull)
        newfirst = (first_i < 0) & (F < f_prev) & (f_prev > 0.0)
        first_f = np.where(newfirst, f_prev, first_f)
        first_i = np.where(newfirst, i - 1, first_i)
        f_prev = F
        roll_max = np.maximum(roll_max, np.abs(a["roll"]))
        side_max = np.maximum(side_max, a["side"])
        if j < n_rec and rec_idx[j] == i:
            rec_F[j] = F
            rec_ship[j] = Y[0:12:2].T
            rec_floe[j] = Y[12:18:2].T
            incontact = F > 0.0
            for c in range(3):
                rec_hull[j, :, c] = np.where(incontact, a["hull"][c], np.nan)
            rec_zeta[j] = a["zeta"]
            j += 1
        if i == n_steps:
            velpen_end = a["velpen"]
            break
        k2 = rhs(Y + half * k1, p)
        k3 = rhs(Y + half * k2, p)
        k4 = rhs(Y + dt * k3, p)
        Y = Y + sixth * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        if (i + 1) % progress_every == 0:
            if should_cancel is not None and should_cancel():
                raise SimulationCancelled(f"cancelled at t = {(i + 1) * dt:.3f} s")
            if progress is not None:
                progress((i + 1) / n_steps)
    if progress is not None:
        progress(1.0)
    ek, ep = energy_j(Y, p)
    out = []
    for r in range(N):
        fr = rec_F[:, r]
        fi = int(first_i[r])
        sep = first_peak_separate(f_full[:, r], fi, float(first_f[r])) if fi >= 0 else False
        st = Y[:N_STATES, r].copy()
        st[19] = velpen_end[r]
        out.append(
            ShoulderResult(
                time_s=rec_t.copy(),
                force_n=fr.copy(),
                ship_motion=rec_ship[:, r, :].copy(),
                floe_motion=rec_floe[:, r, :].copy(),
                contact_point_hull_m=rec_hull[:, r, :].copy(),
                penetration_m=rec_zeta[:, r].copy(),
                fmax_n=float(fmax[r]),
                time_of_max_s=float(i_max[r] * dt),
                n_contact_peaks=count_peaks(f_full[:, r], float(fmax[r])),
                max_penetration_m=float(Y[18, r]),
                first_peak_n=float(first_f[r]),
                first_peak_time_s=float(first_i[r] * dt) if fi >= 0 else float("nan"),
                first_peak_separate=sep,
                initial_energy_j=float(e0[r]),
                final_kinetic_j=float(ek[r]),
                final_potential_j=float(ep[r]),
                contact_work_j=float(Y[20, r]),
                drag_work_j=float(Y[21, r]),
                energy_residual=float((ek[r] + ep[r] + Y[20, r] + Y[21, r] - e0[r]) / e0[r]),
                max_roll_rad=float(roll_max[r]),
                max_side_depth_ratio=float(side_max[r]),
                solver="rk4",
                dt_s=dt,
                n_steps=n_steps,
                final_state=st,
                peak_ship_motion=pk_ship[r].copy(),
                peak_floe_motion=pk_floe[r].copy(),
                peak_contact_point_hull_m=pk_hull[r].copy(),
            )
        )
    return out


def simulate_batch(
    cases: Sequence[ShoulderCase],
    *,
    dt_s: float = 0.005,
    duration_s: float = 15.0,
    progress: Callable[[float], None] | None = None,
    should_cancel: Callable[[], bool] | None = None,
    progress_every: int = 100,
    max_points: int = 2000,
    chunk_size: int = 1000,
) -> list[ShoulderResult]:
    """Fixed-step RK4 (the report's rkfixed) of many cases at once, vectorised over the batch (docs/theory.md §7;
    eqs 71-93), dt_s and duration_s [s]; results in SI (N, m, rad, J).

    Every case is validated first (ShoulderInputError names the field; for a batch the message
    also carries the case index). progress(fraction of simulated time) is called every
    ``progress_every`` steps, and should_cancel() is polled at the same cadence (True raises
    SimulationCancelled). Results are identical to single runs of the same cases. Batches larger
    than ``chunk_size`` are run chunk by chunk (memory of the recorded histories: about
    14 x 8 x max_points bytes per run, 0.2 MB).
    """
    cases = list(cases)
    if not cases:
        return []
    n_steps = None
    for k, c in enumerate(cases):
        try:
            n = check_run(c, dt_s, duration_s)
        except ShoulderInputError as e:
            if len(cases) == 1:
                raise
            raise ShoulderInputError(e.field, f"case {k}: {e.reason}") from None
        n_steps = n
    # keep the full-resolution force record of a chunk below about 160 MB
    chunk = max(1, min(int(chunk_size), 20_000_000 // (n_steps + 1)))
    n_chunks = math.ceil(len(cases) / chunk)
    out: list[ShoulderResult] = []
    for k in range(n_chunks):
        prog = None
        if progress is not None:
            prog = (lambda f, k=k: progress((k + f) / n_chunks)) if n_chunks > 1 else progress
        p = pack_cases(cases[k * chunk : (k + 1) * chunk])
        out.extend(rk4_batch(p, n_steps, dt_s, max_points, prog, should_cancel, max(1, int(progress_every))))
    return out


def simulate(
    case: ShoulderCase,
    *,
    dt_s: float = 0.005,
    duration_s: float = 15.0,
    progress: Callable[[float], None] | None = None,
    should_cancel: Callable[[], bool] | None = None,
    progress_every: int = 100,
    max_points: int = 2000,
) -> ShoulderResult:
    """One shoulder impact by fixed-step RK4 (a batch of one; eqs 71-93), dt_s, duration_s [s]; SI results. See simulate_batch."""
    return simulate_batch(
        [case],
        dt_s=dt_s,
        duration_s=duration_s,
        progress=progress,
        should_cancel=should_cancel,
        progress_every=progress_every,
        max_points=max_points,
    )[0]
