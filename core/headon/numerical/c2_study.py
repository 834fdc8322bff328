"""Fmax against the pressure-area exponent C2 at fixed C1 (report Figs 38-40; eqs 66, 70) [SI]."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from core.headon.energy import c2_correction_factor, normal_kinetic_energy_j
from core.headon.system import HeadOnParams

from .law import PressureLaw
from .limits import check_crushing
from .ram import simulate_ram

__all__ = ["c2_study"]


def c2_study(
    params: HeadOnParams,
    law: PressureLaw,
    c2_values,
    *,
    crushing: str | tuple[str, ...] = ("irreversible", "two-way"),
    method: str = "adaptive",
    rtol: float = 1e-9,
) -> dict:
    """Fmax [N] against the pressure-area exponent C2 [-] at fixed C1 [Pa] (report Figs 38-40, eqs 64-70, docs/theory.md §6).

    Returns ``c2``, for each crushing mode ``fmax_<mode>_n`` and ``ratio_<mode>`` (to C2 = 0.5, computed
    with the same C1), the eq 70 values ``fmax_eq70_n`` / ``ratio_eq70`` (analytical Fmax at C2 = 0.5
    times r(C2)), the analytical Fmax, and the law used.
    """
    modes = (crushing,) if isinstance(crushing, str) else tuple(crushing)
    c2_values = np.atleast_1d(np.asarray(c2_values, dtype=float))
    out: dict = {"c2": c2_values, "c1_pa": float(law.c1_pa), "elastic_stiffness_n_m": float(law.elastic_stiffness_n_m)}
    ref = None
    for mode in modes:
        check_crushing(mode)
        f = []
        for c2 in c2_values:
            r = simulate_ram(params, replace(law, c2=float(c2), kind="power"), crushing=mode, method=method,
                             n_history=2, rtol=rtol)
            f.append(r.fmax_n)
            ref = r
        f05 = simulate_ram(params, replace(law, c2=0.5, kind="power"), crushing=mode, method=method,
                           n_history=2, rtol=rtol).fmax_n
        key = mode.replace("-", "_")
        out[f"fmax_{key}_n"] = np.array(f)
        out[f"ratio_{key}"] = np.array(f) / f05
    alpha, beta = params.waterline_angle_rad, params.stem_angle_rad
    t_n = normal_kinetic_energy_j(params.mass_kg, params.added_mass_surge, params.speed_m_s, beta)  # eq 66
    r70 = c2_correction_factor(law.c1_pa, c2_values, alpha, beta, t_n)  # eq 70
    out["analytical_fmax_n"] = ref.analytical_fmax_n if ref is not None else float("nan")
    out["ratio_eq70"] = np.asarray(r70)
    out["fmax_eq70_n"] = out["analytical_fmax_n"] * np.asarray(r70)
    return out
