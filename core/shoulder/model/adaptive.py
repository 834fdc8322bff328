"""Adaptive cross-check of the shoulder RK4: the same equations by scipy ``solve_ivp`` [SI]."""

from __future__ import annotations

from typing import Callable

import numpy as np

from .case import N_ALL, N_STATES, ShoulderCase, SimulationCancelled
from .dynamics import energy_j, initial_state, rhs
from .params import pack_cases, repeat_cases
from .results import ShoulderResult, count_peaks, decimation, first_peak_separate
from .validation import check_run

__all__ = ["simulate_adaptive"]


def simulate_adaptive(
    case: ShoulderCase,
    *,
    duration_s: float = 15.0,
    rtol: float = 1e-8,
    atol: float = 1e-9,
    method: str = "DOP853",
    max_step_s: float = 0.05,
    sample_dt_s: float = 0.005,
    progress: Callable[[float], None] | None = None,
    should_cancel: Callable[[], bool] | None = None,
    max_points: int = 2000,
) -> ShoulderResult:
    """The same equations (eqs 71-93) by scipy solve_ivp (adaptive, dense output) as a cross-check of RK4 [SI; times s].

    The force history is evaluated from the dense output on a grid of ``sample_dt_s``; Fmax and
    its time come from that grid. project_zmax has no meaning here (y18 follows zeta exactly up
    to the tolerance). progress/should_cancel are polled in the right-hand side.
    """
    from scipy.integrate import solve_ivp

    n_grid = check_run(case, sample_dt_s, duration_s)
    p = pack_cases([case])
    y0 = initial_state(p)[:, 0]
    calls = [0]

    def fun(t, y):
        calls[0] += 1
        if calls[0] % 200 == 0:
            if should_cancel is not None and should_cancel():
                raise SimulationCancelled(f"cancelled at t = {t:.3f} s")
            if progress is not None:
                progress(min(t / duration_s, 1.0))
        return rhs(y.reshape(N_ALL, 1), p)[:, 0]

    t_end = n_grid * sample_dt_s
    sol = solve_ivp(fun, (0.0, t_end), y0, method=method, rtol=rtol, atol=atol, max_step=max_step_s, dense_output=True)
    if not sol.success:
        raise RuntimeError(f"solve_ivp failed: {sol.message}")
    if progress is not None:
        progress(1.0)
    t = np.arange(n_grid + 1) * sample_dt_s
    Yg = sol.sol(t)
    Yg[:, -1] = sol.y[:, -1]
    pg = repeat_cases(p, t.size)
    _, a = rhs(Yg, pg, aux=True)
    F = a["force"]
    i_max = int(np.argmax(F))
    fmax = float(F[i_max])
    dF = np.diff(F)
    cand = np.nonzero((dF[1:] < 0) & (F[1:-1] > 0) & (dF[:-1] >= 0))[0]
    if cand.size:
        fi = int(cand[0] + 1)
        f_first = float(F[fi])
    else:
        fi, f_first = -1, float("nan")
    dec = decimation(n_grid, max_points)
    idx = np.arange(0, n_grid + 1, dec)
    if idx[-1] != n_grid:
        idx = np.append(idx, n_grid)
    ek, ep = energy_j(Yg[:, -1:], p)
    e0k, e0p = energy_j(initial_state(p), p)
    e0 = float(e0k[0] + e0p[0])
    hull = np.stack([np.where(F > 0, a["hull"][c], np.nan) for c in range(3)], axis=1)
    st = Yg[:N_STATES, -1].copy()
    st[19] = a["velpen"][-1]
    return ShoulderResult(
        time_s=t[idx],
        force_n=F[idx],
        ship_motion=Yg[0:12:2, idx].T.copy(),
        floe_motion=Yg[12:18:2, idx].T.copy(),
        contact_point_hull_m=hull[idx],
        penetration_m=a["zeta"][idx],
        fmax_n=fmax,
        time_of_max_s=float(t[i_max]),
        n_contact_peaks=count_peaks(F, fmax),
        max_penetration_m=float(Yg[18, -1]),
        first_peak_n=f_first,
        first_peak_time_s=float(t[fi]) if fi >= 0 else float("nan"),
        first_peak_separate=first_peak_separate(F, fi, f_first) if fi >= 0 else False,
        initial_energy_j=e0,
        final_kinetic_j=float(ek[0]),
        final_potential_j=float(ep[0]),
        contact_work_j=float(Yg[20, -1]),
        drag_work_j=float(Yg[21, -1]),
        energy_residual=float((ek[0] + ep[0] + Yg[20, -1] + Yg[21, -1] - e0) / e0),
        max_roll_rad=float(np.max(np.abs(Yg[6]))),
        max_side_depth_ratio=float(np.max(a["side"])),
        solver=f"solve_ivp-{method}",
        dt_s=sample_dt_s,
        n_steps=int(sol.t.size - 1),
        final_state=st,
        peak_ship_motion=Yg[0:12:2, i_max].copy(),
        peak_floe_motion=Yg[12:18:2, i_max].copy(),
        peak_contact_point_hull_m=hull[i_max].copy(),
    )
