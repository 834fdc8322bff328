"""Per-case parameters of the 20-state model, packed into arrays over a batch (docs/theory-shoulder.md §2-5).

Inertias with added-mass coefficients (eq 71, section 4.3.4), restoring stiffnesses (eqs 77-79,
81-82), drag (eq 85, [G12]), plate geometry (section 4.3.5) and the contact law (eqs 91-93) [SI].
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from ..derived import case_geometry
from ..geometry import angular_edge_factor
from .case import ShoulderCase

__all__ = ["case_parameters", "pack_cases", "repeat_cases"]


def case_parameters(case: ShoulderCase) -> dict:
    """The right-hand-side parameters of one case (inverse inertias, stiffnesses, plate, contact law) [SI]."""
    sd, fd, pg = case_geometry(case)
    m = sd.mass_kg
    use_pa = case.pressure_c1_pa is not None
    k_ang = angular_edge_factor(case.edge_angle_rad, case.approach_angle_rad)  # eqs 92-93
    return dict(
        inv_mx=1.0 / (m * case.cx),
        inv_my=1.0 / (m * case.cy),
        inv_mz=1.0 / (m * case.cz),
        inv_ix=1.0 / (sd.i_roll_kg_m2 * case.ci_roll),
        inv_iy=1.0 / (sd.i_pitch_kg_m2 * case.ci_pitch),
        inv_iz=1.0 / (sd.i_yaw_kg_m2 * case.ci_yaw),
        k_heave=sd.k_heave_n_m,
        k_roll=sd.k_roll_n_m_rad,
        k_pitch=sd.k_pitch_n_m_rad,
        dy=sd.sway_drag_n_s2_m2 if case.ship_drag else 0.0,
        dpsi=sd.yaw_drag_n_m_s2 if case.ship_drag else 0.0,
        inv_mu=1.0 / (fd.mass_kg * case.ice_cm_u),
        inv_mw=1.0 / (fd.mass_kg * case.ice_cm_w),
        inv_iphi=1.0 / fd.i_pitch_kg_m2,
        k_floe_heave=fd.k_heave_n_m,
        k_floe_pitch=fd.k_pitch_n_m_rad,
        du=fd.surge_drag_n_s2_m2 if case.ice_drag else 0.0,
        nbx=pg.normal_body[0],
        nby=pg.normal_body[1],
        nbz=pg.normal_body[2],
        pbx=pg.point_body_m[0],
        pby=pg.point_body_m[1],
        pbz=pg.point_body_m[2],
        ri0x=pg.floe_cg0_m[0],
        ri0y=pg.floe_cg0_m[1],
        ri0z=pg.floe_cg0_m[2],
        eux=pg.e_u[0],
        euy=pg.e_u[1],
        R=case.floe_radius_m,
        half_h=0.5 * case.thickness_m,
        h=case.thickness_m,
        pcr=0.0 if use_pa else case.crushing_pressure_pa,
        c1=case.pressure_c1_pa if use_pa else 0.0,
        one_m_c2=1.0 - case.pressure_c2,
        use_pa=use_pa,
        angular=case.edge == "angular",
        k_ang=k_ang,
        kc=(1.0 / 3.0) if case.edge == "angular" else 0.4,
        onset=case.elastic_layer == "onset",
        inv_el=1.0 / case.elast_m,
        literal=case.area_mode == "literal",
        horiz=case.beta_convention == "horizontal",
        sin_b_lit=math.sin(case.normal_frame_angle_rad),
        tcap=case.thickness_cap,
        aft=case.plate_aft_limit,
        x_sh=pg.shoulder_x_m,
        mu=case.friction,
        proj=case.project_zmax,
        # energy weights (0.5 * generalised masses and stiffnesses)
        v0=case.speed_m_s,
        m=m,
    )


_BOOL_KEYS = ("use_pa", "angular", "onset", "literal", "horiz", "tcap", "aft", "proj")


def pack_cases(cases: Sequence[ShoulderCase]) -> dict:
    """case_parameters of every case stacked into arrays (N,), plus batch-level branch switches."""
    rows = [case_parameters(c) for c in cases]
    p = {}
    for k in rows[0]:
        dtype = bool if k in _BOOL_KEYS else float
        p[k] = np.array([r[k] for r in rows], dtype=dtype)
    # batch-level switches (Python flags) that skip unused branches; they never change values
    p["_any_pa"] = bool(p["use_pa"].any())
    p["_any_ang"] = bool(p["angular"].any())
    p["_any_onset"] = bool(p["onset"].any())
    p["_any_lit"] = bool(p["literal"].any())
    p["_any_horiz"] = bool(p["horiz"].any())
    p["_any_tcap"] = bool(p["tcap"].any())
    p["_any_aft"] = bool(p["aft"].any())
    p["_any_mu"] = bool((p["mu"] > 0).any())
    p["_any_proj"] = bool(p["proj"].any())
    return p


def repeat_cases(p: dict, n: int) -> dict:
    """Packed parameters of one case repeated n times (to evaluate the rhs on n states at once)."""
    return {k: (np.repeat(v, n) if isinstance(v, np.ndarray) else v) for k, v in p.items()}

