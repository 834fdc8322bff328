"""Shoulder impact (docs/theory.md §7): the synchronous 1D energy (Popov) estimate."""

from __future__ import annotations

from app.convert import ensure_finite, provenance, shoulder_case
from app.schemas.shoulder import ShoulderRequest
from core.constants import MN, TONNE


def estimate_dict(case) -> dict:
    """The 1D energy (Popov) estimate of a ``ShoulderCase``: the fields of POST /api/v1/shoulder/estimate."""
    from core.shoulder import popov_estimate

    r = popov_estimate(case)
    return {
        "fmax_normal_mn": r.fmax_n / MN, "fmax_mn": r.fmax_n / MN, "time_of_max_s": r.time_of_max_s,
        "effective_mass_t": r.effective_mass_kg / TONNE, "ship_effective_mass_t": r.ship_effective_mass_kg / TONNE,
        "ice_effective_mass_t": r.ice_effective_mass_kg / TONNE, "normal_speed_m_s": r.normal_speed_m_s,
        "energy_mj": r.energy_j / 1e6, "energy_kj": r.energy_j / 1e3, "penetration_m": r.penetration_m, "contact_area_m2": r.area_m2,
    }


def estimate(req: ShoulderRequest) -> dict:
    """The result dict of ``POST /api/v1/shoulder/estimate`` (the case is checked first)."""
    from core.shoulder import validate_case

    case = shoulder_case(req)
    validate_case(case)
    return ensure_finite({**estimate_dict(case),
                          "provenance": provenance(req, "1D energy (Popov) estimate, docs/theory.md §7")})
