"""Numerical 2D head-on ram in the time domain (docs/theory.md §6; report section 3.7, Figs 29-40).

Degrees of freedom (docs/theory.md §6 table), taken from :func:`core.headon.system.build_system` so that
the numerical and analytical models share one set of oscillators (including the consistent-mode option
``HeadOnParams.mode_mass_shape``). In the normalised form used here every coordinate obeys

    q_k'' + omega_k^2 q_k = gain_k F_n,          delta = sum_k s_k q_k   (eq 3)

which is m_k q_k'' + k_k q_k = f_k F_n with gain_k = f_k / m_k, omega_k^2 = k_k / m_k, s_k = g_k:
- heave, pitch, bending modes, floe edge heave (eqs 16, 22-30, 33-37): s_k = -cos(beta) b_k with
  the bow factors b_k = 1, L/2, w_nc, 1;
- ship surge (eq 12): omega^2 = 0, gain = -G_mu2 / (M (1 + dx)), s = +sin(beta);
- floe surge (eq 31): omega^2 = 0, gain = +G_mu2 / m_ix, s = -sin(beta);
- option ``bow_dof='combined'`` (report Fig 30): heave and pitch replaced by one bow-heave oscillator
  with 1/M_y = 1/(M (1 + dz)) + (L/2)^2 / I_th and 1/K_y = 1/(rho_w g Awp) + (L/2)^2 / (rho_w g A2).
Initial state: all zero except the ship surge velocity u_x' = v.

Contact (core.headon.numerical.contact): crushing a u^(2 (1 - C2)) (eq 65) or constant pressure, in
series with k_ice; irreversible crushing by default, or 'two-way' (F = F_load(delta) for delta > 0,
the analytical model's assumption).

The ram ends at the first loss of contact after the closing surge velocity sin(beta) (u_x' - u_ix')
has reached zero (for infinite ice u_ix = 0: the ship's surge velocity); earlier separations and
re-contacts are followed. With a finite floe the ship's own surge velocity need not ever reach zero
(a small floe is pushed away), hence the relative velocity.

Solvers: ``adaptive`` (scipy DOP853, restarted at every change of contact regime and at the maxima of
delta, with max_step below the elastic bounce period) and ``rk4`` (vectorised fixed-step RK4 over a
leading batch axis; a single ram is a batch of one). Fmax = F_load(max delta): on the loading branch
F grows with delta and on the unloading branch F <= F_load(D), so the largest force is at the largest
indentation, found by an event (adaptive) or a cubic Hermite maximum inside the step (RK4).
SI units inside.

Modules (one idea each): ``contact`` (crushing in series with k_ice), ``law`` (pressure law, analytical
reference), ``dof`` (oscillators), ``limits`` (caps and checks), ``history`` (output arrays),
``adaptive`` (DOP853 with events), ``rk4`` (batched fixed step), ``ram`` (simulate_ram,
simulate_ram_batch), ``c2_study`` (Figs 38-40).
"""

from __future__ import annotations

from .c2_study import c2_study
from .dof import bounce_period_s, build_dof, fastest_period_s
from .law import PressureLaw
from .limits import (
    CRUSHING_MODES,
    DEFAULT_STEPS_PER_PERIOD,
    DEFAULT_TIME_MULTIPLE,
    MAX_SEGMENTS,
    MAX_TIME_CAP_S,
    MIN_STEPS_PER_PERIOD,
    NumericalRamError,
    RamCancelled,
)
from .ram import NumericalBatchResult, NumericalRamResult, simulate_ram, simulate_ram_batch

__all__ = [
    "NumericalBatchResult", "NumericalRamError", "NumericalRamResult", "PressureLaw", "RamCancelled",
    "bounce_period_s", "build_dof", "c2_study", "fastest_period_s", "simulate_ram", "simulate_ram_batch",
]
