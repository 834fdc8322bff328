"""Numerical 2D time-domain ram (docs/theory.md §6; report section 3.7) for any pressure-area law."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from app import deadline
from app.convert import ensure_finite, headon_inputs, provenance
from app.schemas.numerical import NumericalRequest
from core.constants import MN
from core.headon.analytical import with_mode_mass_shape
from core.headon.modal import solve_modal
from core.headon.numerical import NumericalRamError, PressureLaw, simulate_ram
from core.headon.system import PhysicalInputError, build_system


def pressure_law(req: NumericalRequest, params) -> PressureLaw:
    ice = req.ice
    k_ice = ice.elastic_stiffness_mn_m * MN
    if ice.pressure_c1_mpa is not None:
        return PressureLaw(c1_pa=ice.pressure_c1_mpa * MN, c2=ice.pressure_exponent_c2, elastic_stiffness_n_m=k_ice,
                           kind=req.pressure_law)
    if req.pressure_law == "constant":
        raise PhysicalInputError("ice.pressure_c1_mpa", "a constant-pressure law needs pressure_c1_mpa (p = C1)")
    # keq or kappa given: the linear C2 = 0.5 law whose series stiffness is that keq (eq 38)
    return PressureLaw.linear_from_keq(float(params.keq_n_m), float(params.waterline_angle_rad),
                                       float(params.stem_angle_rad), k_ice)


#: A synchronous ram stops (422) beyond this many time steps: a bounded request (run longer ones as jobs).
MAX_SYNC_STEPS = 20_000


def run_numerical(req: NumericalRequest, should_cancel=None):
    """Simulate one ram (bounded to MAX_SYNC_STEPS); stops when ``should_cancel`` (default: the request
    deadline) says so (core.headon.numerical.RamCancelled)."""
    inp = headon_inputs(req)
    params = with_mode_mass_shape(inp.params, inp.mass_distribution, inp.table)
    law = pressure_law(req, params)
    try:
        res = simulate_ram(params, law, crushing=req.crushing, method=req.method, dt_s=req.dt_s,
                           max_time_s=req.max_time_s, n_history=req.output.history_points, bow_dof=req.bow_dof,
                           max_steps=MAX_SYNC_STEPS, should_cancel=deadline.hook(should_cancel))
    except NumericalRamError as e:  # the step budget stopped the computation (not only the wait)
        if e.field == "body" and "steps" in str(e):
            from app.services.budget import WorkBudgetError

            raise WorkBudgetError("dt_s", (
                f"{e.reason if hasattr(e, 'reason') else e}; the synchronous work budget is {MAX_SYNC_STEPS:,} time "
                "steps: submit it as a background job of kind 'numerical_sweep' (one value) or raise dt_s")) from None
        raise
    return params, law, res


def numerical_result(req: NumericalRequest, params, law, res) -> dict:
    h = res.history
    t = h["time_s"]
    # the analytical ram (C2 = 0.5 law, two-way) at the same times; zero after its contact ends (Fig 31)
    analytical = solve_modal(build_system(replace(params, keq_n_m=res.analytical_keq_n_m))).force_n(t)[0]
    analytical = np.where(t <= res.analytical_contact_end_s, analytical, 0.0)
    return ensure_finite({
        "fmax_normal_mn": res.fmax_n / MN, "fmax_vertical_mn": res.fmax_vertical_n / MN,
        "time_of_max_s": res.time_of_max_s, "contact_duration_s": res.contact_end_s, "n_contacts": res.n_contacts,
        "max_indentation_m": res.max_indentation_m, "crushing": res.crushing, "method": res.method, "bow_dof": res.bow_dof,
        "law": {"kind": law.kind, "c1_mpa": float(law.c1_pa) / MN, "c2": float(law.effective_c2),
                "elastic_stiffness_mn_m": float(law.elastic_stiffness_n_m) / MN},
        "analytical_fmax_normal_mn": res.analytical_fmax_n / MN, "eq70_fmax_normal_mn": res.eq70_fmax_n / MN,
        "c2_factor": res.c2_factor, "bounce_period_s": res.bounce_period_s, "n_steps": res.n_steps,
        "time_history": {
            "time_s": t.tolist(), "normal_force_mn": (h["normal_force_n"] / MN).tolist(),
            "vertical_force_mn": (h["vertical_force_n"] / MN).tolist(), "indentation_m": h["indentation_m"].tolist(),
            "crush_depth_m": h["crush_depth_m"].tolist(), "surge_velocity_m_s": h["surge_velocity_m_s"].tolist(),
            "heave_m": h["heave_m"].tolist(), "pitch_deg": np.degrees(h["pitch_rad"]).tolist(),
            "analytical_normal_force_mn": (analytical / MN).tolist(),
        },
        "warnings": list(res.warnings),
        "provenance": provenance(req, f"numerical 2D ram ({res.method}, {res.crushing} crushing), docs/theory.md §6"),
    })


def numerical(req: NumericalRequest) -> dict:
    """The result dict of ``POST /api/v1/headon/numerical``."""
    return numerical_result(req, *run_numerical(req))
