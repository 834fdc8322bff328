"""IACS UR I2 Polar Class design loads beside the direct calculation (issue 7): the head-on ship's
longitudinal and bow-area loads (``POST /api/v1/rules/polar-class``) and the shoulder case's
bow-area glancing load (the 3D job page)."""

from __future__ import annotations

import math

import numpy as np

from app.convert import ensure_finite, shoulder_case
from app.schemas.rules import PolarClassRequest
from app.schemas.shoulder import ShoulderRequest
from core.constants import DEG, KILOTONNE, MN, MPA, TONNE
from core.errors import located
from core.shoulder.derived import case_geometry
from core.rules import (
    RULE_REVISION,
    RULE_SOURCE,
    RULE_VERIFIED,
    RuleInputError,
    bow_area_loads,
    class_factors,
    longitudinal_loads,
    normal_frame_angle_rad,
)

#: core argument names -> request field paths, so a 422 names the field the user sent
FIELD_PATHS = {
    "alpha_stem_rad": "ship.waterline_angle_deg", "gamma_stem_rad": "ship.stem_angle_deg",
    "displacement_kg": "ship.displacement_t", "length_m": "ship.length_m",
    "bow_form": "bow.form", "e_b": "bow.bow_shape_exponent", "breadth_m": "bow.bow_breadth_m",
    "bow_length_m": "bow.bow_length_m", "x_from_fp_m": "bow_area.x_from_fp_m",
    "beta_prime_rad": "bow_area.normal_frame_angle_deg", "frame_angle_rad": "bow_area.frame_angle_deg",
    "buttock_angle_rad": "ship.stem_angle_deg", "waterline_angle_rad": "bow_area.waterline_angle_deg",
}


def polar_class_loads(req: PolarClassRequest) -> dict:
    """UR I2 longitudinal (I2.13) and bow-area (I2.3) loads for the head-on ship.

    The API speaks the rule's units (t, deg in; MN, MN/m, MPa, MNm, kt out); core.rules is SI: converted here.
    """
    ship, bow, pt = req.ship, req.bow, req.bow_area
    mass_kg = ship.displacement_t * TONNE
    lon = longitudinal_loads(
        req.polar_class, displacement_kg=mass_kg, awp_m2=ship.waterplane_area_m2,
        length_m=ship.length_m, gamma_stem_rad=ship.stem_angle_deg * DEG, alpha_stem_rad=ship.waterline_angle_deg * DEG,
        bow_form=bow.form, e_b=bow.bow_shape_exponent, breadth_m=bow.bow_breadth_m, bow_length_m=bow.bow_length_m,
    )
    x = np.linspace(0.0, 1.0, req.stations)
    shear = lon.shear_distribution(x)
    alpha = pt.waterline_angle_deg if pt.waterline_angle_deg is not None else ship.waterline_angle_deg
    if pt.normal_frame_angle_deg is not None:
        beta_p = pt.normal_frame_angle_deg
    elif pt.frame_angle_deg is not None:
        beta_p = normal_frame_angle_rad(waterline_angle_rad=alpha * DEG, frame_angle_rad=pt.frame_angle_deg * DEG) / DEG
    else:
        beta_p = normal_frame_angle_rad(waterline_angle_rad=alpha * DEG, buttock_angle_rad=ship.stem_angle_deg * DEG) / DEG
    ba = bow_area_loads(req.polar_class, displacement_kg=mass_kg, length_m=ship.length_m,
                        x_from_fp_m=pt.x_from_fp_m, waterline_angle_rad=alpha * DEG, beta_prime_rad=beta_p * DEG)
    cf = class_factors(req.polar_class)
    return ensure_finite({
        "polar_class": req.polar_class, "rule_revision": RULE_REVISION, "rule_source": RULE_SOURCE,
        "rule_verified": RULE_VERIFIED,
        "class_factors": {"cf_c": cf.cf_c, "cf_f": cf.cf_f, "cf_d": cf.cf_d, "cf_dis": cf.cf_dis_kg / KILOTONNE, "cf_l": cf.cf_l},
        "longitudinal": {
            "f_ib_mn": lon.f_ib_n / MN, "f_ib1_mn": lon.f_ib1_n / MN, "f_ib2_mn": lon.f_ib2_n / MN,
            "governing": lon.governing, "k_f": lon.k_f, "k_h_mn_m": lon.k_h_n_m / MN, "ki": lon.ki,
            "m_i_mnm": lon.m_i_n_m / MN,
            "x_over_l": x.tolist(), "shear_positive_mn": (np.asarray(shear.positive_n) / MN).tolist(),
            "shear_negative_mn": (np.asarray(shear.negative_n) / MN).tolist(),
            "moment_mnm": (np.asarray(lon.moment_distribution(x)) / MN).tolist(),
        },
        "bow_area": {
            "x_from_fp_m": pt.x_from_fp_m, "normal_frame_angle_deg": float(beta_p),
            "fa1": ba.fa1, "fa2": ba.fa2, "fa3": ba.fa3, "fa": ba.fa, "governing": ba.governing,
            "force_mn": ba.force_n / MN, "aspect_ratio": ba.ar, "line_load_mn_m": ba.line_load_n_m / MN,
            "pressure_mpa": ba.pressure_pa / MPA, "patch_width_m": ba.patch_width_m, "patch_height_m": ba.patch_height_m,
        },
    })


def polar_class(req: PolarClassRequest) -> dict:
    """``polar_class_loads`` with a ``RuleInputError`` naming the request field (not the core argument)."""
    try:
        return polar_class_loads(req)
    except RuleInputError as exc:
        raise RuleInputError(FIELD_PATHS.get(exc.field, exc.field), exc.reason) from None


def rule_glancing(inp: dict, polar_class: str) -> dict:
    """UR I2 bow-area (I2.3.2.1) glancing load for the shoulder case: that ship's displacement and length,
    the impact point's distance aft of the FP (stem at the FP) and its alpha and beta' (from the vertical)."""
    req = ShoulderRequest.model_validate(inp)
    case = shoulder_case(req)
    sd, fd, pg = case_geometry(case)  # the geometry the 3D run uses
    x_fp = 0.5 * case.length_m - pg.point_body_m[0]
    alpha = math.degrees(case.waterline_angle_rad)
    beta_p = math.degrees(pg.beta_vertical_rad)
    out = {"polar_class": polar_class, "rule_revision": RULE_REVISION, "rule_verified": RULE_VERIFIED,
           "displacement_t": sd.mass_kg / TONNE, "length_m": case.length_m, "x_from_fp_m": x_fp,
           "waterline_angle_deg": alpha, "normal_frame_angle_deg": beta_p}
    try:
        ba = bow_area_loads(polar_class, displacement_kg=sd.mass_kg, length_m=case.length_m,
                            x_from_fp_m=x_fp, waterline_angle_rad=case.waterline_angle_rad,
                            beta_prime_rad=pg.beta_vertical_rad)
    except (RuleInputError, ArithmeticError, ValueError) as exc:
        out["error"] = located(exc)
        return out
    out.update(force_mn=ba.force_n / MN, governing=ba.governing, fa=ba.fa, line_load_mn_m=ba.line_load_n_m / MN,
               pressure_mpa=ba.pressure_pa / MPA, patch_width_m=ba.patch_width_m, patch_height_m=ba.patch_height_m)
    return out
