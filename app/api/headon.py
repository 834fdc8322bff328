"""Head-on ram endpoints: thin translation of HTTP to ``core`` calls (THEORY sections 2-5)."""

from __future__ import annotations

import numpy as np
from fastapi import APIRouter, Body

from app.api.deps import SettingsDep
from app.convert import ensure_finite, headon_inputs, headon_result, provenance, speed_m_s
from app.schemas.sweep import SWEEP_EXAMPLE, HeadOnSweepRequest, HeadOnSweepResult
from app.sweep import sweep_inputs
from core.studies.sweep import headon_sweep
from app.schemas.headon import (
    ARCTIC_EXAMPLE,
    ARCTIC_FLOE_EXAMPLE,
    C2CorrectionRequest,
    C2CorrectionResult,
    HeadOnRequest,
    HeadOnResult,
)
from core.constants import MN, TONNE
from core.headon.analytical import solve_headon
from core.headon.energy import c2_correction_factor, energy_fmax_n, max_crush_depth_m, normal_kinetic_energy_j

router = APIRouter(prefix="/api/v1", tags=["head-on"])

#: a 10^5-point sweep is about 2 MB of JSON: sweeps get a larger body limit than other requests
SWEEP_MAX_BODY_BYTES = 8 * 1024 * 1024

HEADON_EXAMPLES = {
    "arctic": {"summary": "M.V. ARCTIC, 4 kn, infinite ice (report Table 2)", "value": ARCTIC_EXAMPLE},
    "arctic_floe": {"summary": "M.V. ARCTIC, 4 kn, 328 m floe 5 m thick", "value": ARCTIC_FLOE_EXAMPLE},
}


def run_headon(req: HeadOnRequest):
    """Solve one head-on case (shared by the JSON endpoint, the report page and jobs)."""
    inp = headon_inputs(req)
    return solve_headon(inp.params, crushing=inp.crushing, mass_distribution=inp.mass_distribution, table=inp.table)


@router.post("/headon", operation_id="headon_analytical", response_model=HeadOnResult,
             summary="Analytical head-on ram: Fmax, histories, hull girder envelopes")
def headon(req: HeadOnRequest = Body(openapi_examples=HEADON_EXAMPLES)) -> dict:
    return headon_result(req, run_headon(req))


@router.post("/c2-correction", operation_id="c2_correction", response_model=C2CorrectionResult,
             summary="Eq 70 pressure-area correction factor r(C2) and the energy-method force")
def c2_correction(req: C2CorrectionRequest) -> dict:
    ship = req.ship
    alpha, beta = np.radians(ship.waterline_angle_deg), np.radians(ship.stem_angle_deg)
    c1 = req.pressure_c1_mpa * MN
    t_n = float(normal_kinetic_energy_j(ship.displacement_t * TONNE, ship.added_mass_surge, speed_m_s(req), beta))
    f = float(energy_fmax_n(c1, req.pressure_exponent_c2, alpha, beta, t_n))
    u_max = float(max_crush_depth_m(c1, req.pressure_exponent_c2, alpha, beta, t_n))  # eq 68
    return ensure_finite({
        "factor": float(c2_correction_factor(c1, req.pressure_exponent_c2, alpha, beta, t_n)),
        "energy_fmax_normal_mn": f / MN,
        "energy_fmax_c2_05_mn": float(energy_fmax_n(c1, 0.5, alpha, beta, t_n)) / MN,
        "normal_kinetic_energy_mj": t_n / MN,
        "max_crush_depth_m": u_max,
    })


@router.post("/headon/sweep", operation_id="headon_sweep", response_model=HeadOnSweepResult,
             max_body_size=SWEEP_MAX_BODY_BYTES,
             summary="Vectorised sweep of one or two inputs of the analytical head-on ram")
def sweep(settings: SettingsDep, req: HeadOnSweepRequest = Body(openapi_examples={"speed": {"summary": "ARCTIC, 2-10 kn", "value": SWEEP_EXAMPLE}})) -> dict:
    paths, axes, inp = sweep_inputs(req, settings.max_sweep_points)
    r = headon_sweep(inp.params, crushing=inp.crushing, mass_distribution=inp.mass_distribution, table=inp.table)
    out = {
        "parameter": paths[0], "values": axes[0].tolist(),
        "parameter2": paths[1] if len(paths) > 1 else None, "values2": axes[1].tolist() if len(paths) > 1 else None,
        "shape": [a.size for a in axes],
        "fmax_normal_mn": (r["fmax_n"] / MN).tolist(), "fmax_vertical_mn": (r["fmax_vertical_n"] / MN).tolist(),
        "time_of_max_s": r["time_of_max_s"].tolist(), "contact_duration_s": r["contact_end_s"].tolist(),
        "kappa": r["kappa"].tolist(), "rule_fmax_normal_mn": (r["one_line_fmax_n"] / MN).tolist(),
        "c2_factor": r["c2_factor"].tolist(), "c2_corrected_fmax_normal_mn": (r["c2_corrected_fmax_n"] / MN).tolist(),
        "provenance": provenance(req, "vectorised analytical residue solution, TP 12734E eqs 39-42, 61, 70"),
    }
    if req.include_modes:
        out.update(frequencies_hz=r["frequency_hz"].tolist(), amplitudes=r["amplitude_report"].tolist(),
                   residues=r["residue"].tolist())
    return ensure_finite(out)
