"""IACS UR I2 Polar Class design loads beside the direct calculation (issue 7): the head-on ship's
longitudinal and bow-area loads (``POST /api/v1/rules/polar-class``) and the shoulder case's
bow-area glancing load (the 3D job page)."""

from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path

import numpy as np

from app.convert import ensure_finite, shoulder_case
from app.schemas.rules import PolarClassRequest
from app.schemas.shoulder import ShoulderRequest
from app.settings import get_settings
from core.constants import DEG, KILOTONNE, MN, MPA, TONNE
from core.errors import located
from core.shoulder.derived import case_geometry
from core.rules import (
    BowAreaLoads,
    LongitudinalLoads,
    RuleData,
    RuleInputError,
    bow_area_loads,
    bow_region_length_m,
    bow_sub_region_positions_m,
    class_factors,
    load_rule_data,
    longitudinal_loads,
    normal_frame_angle_rad,
)


@lru_cache(maxsize=8)
def _rule_data_at(path: str | None) -> RuleData:
    return load_rule_data(Path(path) if path else None)


def rule_data_in_use() -> RuleData:
    """The UR I2 tables of the setting ``FMAX_RULE_DATA`` (validated once per path), else the bundled ones."""
    path = get_settings().rule_data
    return _rule_data_at(str(path) if path is not None else None)


#: core argument names -> request field paths, so a 422 names the field the user sent
FIELD_PATHS = {
    "alpha_stem_rad": "ship.waterline_angle_deg", "gamma_stem_rad": "ship.stem_angle_deg",
    "displacement_kg": "ship.displacement_t", "length_m": "ship.length_m",
    "bow_form": "bow.form", "e_b": "bow.bow_shape_exponent", "breadth_m": "bow.bow_breadth_m",
    "bow_length_m": "bow.bow_length_m", "x_from_fp_m": "bow_area.x_from_fp_m",
    "beta_prime_rad": "bow_area.normal_frame_angle_deg", "frame_angle_rad": "bow_area.frame_angle_deg",
    "buttock_angle_rad": "ship.stem_angle_deg", "waterline_angle_rad": "bow_area.waterline_angle_deg",
}


def _beta_prime_deg(alpha_deg: float, normal_deg: float | None, frame_deg: float | None, stem_deg: float) -> float:
    """beta' [deg]: given, from the frame angle beta, else from the stem angle as buttock angle."""
    if normal_deg is not None:
        return float(normal_deg)
    if frame_deg is not None:
        return normal_frame_angle_rad(waterline_angle_rad=alpha_deg * DEG, frame_angle_rad=frame_deg * DEG) / DEG
    return normal_frame_angle_rad(waterline_angle_rad=alpha_deg * DEG, buttock_angle_rad=stem_deg * DEG) / DEG


def _station_json(label: str, alpha_deg: float, beta_p_deg: float, ba: BowAreaLoads) -> dict:
    return {"label": label, "x_from_fp_m": ba.x_from_fp_m, "x_over_l": ba.x_over_l, "waterline_angle_deg": alpha_deg,
            "normal_frame_angle_deg": beta_p_deg, "fa1": ba.fa1, "fa2": ba.fa2, "fa3": ba.fa3, "fa": ba.fa,
            "governing": ba.governing, "force_mn": ba.force_n / MN, "aspect_ratio": ba.ar,
            "aspect_ratio_floor_applied": ba.ar_floor_applied, "line_load_mn_m": ba.line_load_n_m / MN,
            "pressure_mpa": ba.pressure_pa / MPA, "patch_width_m": ba.patch_width_m, "patch_height_m": ba.patch_height_m}


def bow_stations(req: PolarClassRequest, alpha_deg: float, beta_p_deg: float, data: RuleData) -> dict:
    """I2.3.2.1 loads along the bow: the user's ``bow_area.stations``, else the stem and the mid-length of
    each bow sub-region with the bow-area point's alpha and beta' (a wedge bow's angles do not vary)."""
    ship, bow, pt = req.ship, req.bow, req.bow_area
    mass_kg = ship.displacement_t * TONNE
    common = dict(displacement_kg=mass_kg, length_m=ship.length_m, data=data)
    out_st = []
    if pt.stations is not None:
        for i, st in enumerate(pt.stations):
            where = f"bow_area.stations.{i}"
            try:
                a = st.waterline_angle_deg if st.waterline_angle_deg is not None else ship.waterline_angle_deg
                bp = _beta_prime_deg(a, st.normal_frame_angle_deg, st.frame_angle_deg, ship.stem_angle_deg)
                ba = bow_area_loads(req.polar_class, x_from_fp_m=st.x_from_fp_m, waterline_angle_rad=a * DEG,
                                    beta_prime_rad=bp * DEG, **common)
            except RuleInputError as exc:
                sub = {"x_from_fp_m": "x_from_fp_m", "frame_angle_rad": "frame_angle_deg",
                       "waterline_angle_rad": "waterline_angle_deg", "beta_prime_rad": "normal_frame_angle_deg"}
                raise RuleInputError(f"{where}.{sub.get(exc.field, exc.field)}", exc.reason) from None
            out_st.append(_station_json(f"station {i + 1}", a, bp, ba))
        source, lb, basis, n = "user", None, "stations given in bow_area.stations", None
    else:
        if pt.bow_region_length_m is not None:
            lb, basis = pt.bow_region_length_m, "given (bow_area.bow_region_length_m)"
        else:
            tan_a = math.tan(ship.waterline_angle_deg * DEG)
            if bow.bow_length_m is not None:
                start, how = bow.bow_length_m, f"L_B = {bow.bow_length_m:g} m (bow.bow_length_m)"
            elif bow.bow_breadth_m is not None:
                start = bow.bow_breadth_m / (2.0 * tan_a)
                how = f"B/(2 tan alpha) = {start:.4g} m with B = {bow.bow_breadth_m:g} m (bow.bow_breadth_m)"
            else:
                b_est = ship.waterplane_area_m2 / ship.length_m
                start = b_est / (2.0 * tan_a)
                how = (f"B/(2 tan alpha) = {start:.4g} m with B estimated as Awp/L = {b_est:.4g} m "
                       "(give bow.bow_breadth_m or bow_area.bow_region_length_m for the real bow)")
            margin = data.num("bow_region", "aft_margin_l")
            lb = bow_region_length_m(ship.length_m, start, data=data)
            basis = f"waterline reaches the breadth at {how}, plus {margin:g} L"
        n = int(data.block("bow_region")["sub_regions"])
        for i, x in enumerate(bow_sub_region_positions_m(lb, data=data)):
            try:
                ba = bow_area_loads(req.polar_class, x_from_fp_m=x, waterline_angle_rad=alpha_deg * DEG,
                                    beta_prime_rad=beta_p_deg * DEG, **common)
            except RuleInputError as exc:
                field = "bow_area.bow_region_length_m" if exc.field == "x_from_fp_m" else exc.field
                raise RuleInputError(field, f"bow area {lb:.4g} m long: {exc.reason}") from None
            out_st.append(_station_json("stem" if i == 0 else f"sub-region {i}", alpha_deg, beta_p_deg, ba))
        source = "sub-regions"
    return {"clause": data.clause("bow_region"), "source": source, "bow_region_length_m": lb,
            "bow_region_basis": basis, "sub_regions": n, "stations": out_st,
            "max_force_mn": max(s["force_mn"] for s in out_st),
            "max_line_load_mn_m": max(s["line_load_mn_m"] for s in out_st),
            "max_pressure_mpa": max(s["pressure_mpa"] for s in out_st)}


def intermediate_values(req: PolarClassRequest, lon: LongitudinalLoads, ba: BowAreaLoads, data: RuleData) -> dict:
    """Every intermediate value of the UR I2 loads in the rule's units, each with its clause (the data file's)."""
    cf = class_factors(req.polar_class, data=data)
    c_tab, c_lon, c_mom = data.clause("class_factors"), data.clause("longitudinal"), data.clause("longitudinal", "moment_clause")
    c_bow, c_patch = data.clause("bow_area"), data.clause("bow_area", "patch_clause")
    v: list[dict] = []

    def add(key, symbol, value, unit, clause, meaning):
        v.append({"key": key, "symbol": symbol, "value": float(value), "unit": unit, "clause": clause, "meaning": meaning})

    add("cf_c", "CF_C", cf.cf_c, "-", c_tab, "crushing failure class factor")
    add("cf_f", "CF_F", cf.cf_f, "-", c_tab, "flexural failure class factor")
    add("cf_d", "CF_D", cf.cf_d, "-", c_tab, "load patch dimensions class factor")
    add("cf_dis", "CF_DIS", cf.cf_dis_kg / KILOTONNE, "kt", c_tab, "displacement class factor")
    add("cf_l", "CF_L", cf.cf_l, "-", c_tab, "longitudinal strength class factor")
    if lon.bow_form == "wedge":
        add("lon.tan_alpha_stem", "tan α_stem", lon.tan_alpha_stem, "-", c_lon, "waterline angle term at the stem (wedge bow)")
    else:
        add("lon.e_b", "e_b", req.bow.bow_shape_exponent, "-", c_lon, "bow shape exponent (blunt bow)")
    add("lon.tan_gamma_stem", "tan γ_stem", lon.tan_gamma_stem, "-", c_lon, "stem angle term")
    add("lon.k_f", "K_f", lon.k_f, "-", c_lon, "shape parameter")
    add("lon.k_h", "K_h", lon.k_h_n_m / MN, "MN/m", c_lon, "hull heave stiffness 0.01 Awp")
    add("lon.ki", "KI", lon.ki, "-", c_lon, "indentation parameter K_f / K_h")
    add("lon.ki_term", "KI^0.15", lon.ki_term, "-", c_lon, "indentation term of F_IB,1")
    add("lon.sin_gamma_term", "sin^0.2 γ_stem", lon.sin_gamma_term, "-", c_lon, "stem angle term of F_IB,1")
    add("lon.dk_term", "(Δ K_h)^0.5", lon.dk_term, "(kt MN/m)^0.5", c_lon, "displacement and stiffness term of F_IB,1")
    add("lon.f_ib1", "F_IB,1", lon.f_ib1_n / MN, "MN", c_lon, "bow shape and ice crushing term")
    add("lon.f_ib2", "F_IB,2", lon.f_ib2_n / MN, "MN", c_lon, "flexural failure term 1.2 CF_F")
    add("lon.f_ib", "F_IB", lon.f_ib_n / MN, "MN", c_lon, f"design vertical ice force at the bow, min (governing {lon.governing})")
    add("lon.moment_sin_term", "sin^-0.2 γ_stem", lon.moment_sin_term, "-", c_mom, "stem angle term of M_I")
    add("lon.m_i", "M_I", lon.m_i_n_m / MN, "MNm", c_mom, "peak design vertical ice bending moment (C_m = 1)")
    add("bow.x_over_l", "x/L", ba.x_over_l, "-", c_bow, "station position from the FP")
    add("bow.x_term", "0.097 − 0.68 (x/L − 0.15)²", ba.x_term, "-", c_bow, "position term of fa1")
    add("bow.alpha", "α", ba.alpha_deg, "deg", c_bow, "waterline angle (enters fa1 as degrees)")
    add("bow.beta_prime", "β′", ba.beta_prime_deg, "deg", c_bow, "normal frame angle (enters fa1 as degrees)")
    add("bow.sin_beta_prime", "sin β′", ba.sin_beta_prime, "-", c_bow, "normal frame angle term of fa2 and AR")
    add("bow.d_term", "D^0.64", ba.d_term, "kt^0.64", c_bow, "displacement term")
    add("bow.fa1", "fa1", ba.fa1, "-", c_bow, "shape coefficient: position and hull angles")
    add("bow.fa2", "fa2", ba.fa2, "-", c_bow, "shape coefficient: flexural failure 1.2 CF_F / (sin β′ CF_C D^0.64)")
    add("bow.fa3", "fa3", ba.fa3, "-", c_bow, "shape coefficient: cap")
    add("bow.fa", "fa", ba.fa, "-", c_bow, f"shape coefficient, min (governing {ba.governing})")
    add("bow.force", "F", ba.force_n / MN, "MN", c_bow, "glancing impact force fa CF_C D^0.64")
    add("bow.ar_raw", "7.46 sin β′", ba.ar_raw, "-", c_bow, "load patch aspect ratio before its floor")
    add("bow.ar", "AR", ba.ar, "-", c_bow, "load patch aspect ratio")
    add("bow.line_load", "Q", ba.line_load_n_m / MN, "MN/m", c_bow, "line load F^0.61 CF_D / AR^0.35")
    add("bow.pressure", "P", ba.pressure_pa / MPA, "MPa", c_bow, "pressure F^0.22 CF_D² AR^0.3")
    add("bow.patch_width", "w", ba.patch_width_m, "m", c_patch, "design load patch width F/Q")
    add("bow.patch_height", "b", ba.patch_height_m, "m", c_patch, "design load patch height Q/P")
    kb, kl = data.block("bow_area"), data.block("longitudinal")
    floors = [
        {"key": "bow.displacement", "symbol": "D", "given": ba.displacement_kg_given / KILOTONNE,
         "limit": kb["d_min_kt"], "used": ba.displacement_kg_used / KILOTONNE, "unit": "kt",
         "applied": ba.displacement_floor_applied, "clause": c_bow},
        {"key": "lon.displacement", "symbol": "Δ", "given": lon.displacement_kg_given / KILOTONNE,
         "limit": kl["delta_min_kt"], "used": lon.displacement_kg_used / KILOTONNE, "unit": "kt",
         "applied": lon.displacement_floor_applied, "clause": c_lon},
        {"key": "bow.aspect_ratio", "symbol": "AR", "given": ba.ar_raw, "limit": kb["ar_min"], "used": ba.ar,
         "unit": "-", "applied": ba.ar_floor_applied, "clause": c_bow},
    ]
    clauses = list(dict.fromkeys([c_tab, c_lon, c_mom, c_bow, c_patch, data.clause("bow_region")]))
    return {"values": v, "floors": floors, "clauses": clauses}


def polar_class_loads(req: PolarClassRequest) -> dict:
    """UR I2 longitudinal (I2.13) and bow-area (I2.3) loads for the head-on ship, with the intermediate
    values, the loads along the bow and the data file used (``FMAX_RULE_DATA`` or the bundled tables).

    The API speaks the rule's units (t, deg in; MN, MN/m, MPa, MNm, kt out); core.rules is SI: converted here.
    """
    data = rule_data_in_use()
    ship, bow, pt = req.ship, req.bow, req.bow_area
    mass_kg = ship.displacement_t * TONNE
    lon = longitudinal_loads(
        req.polar_class, displacement_kg=mass_kg, awp_m2=ship.waterplane_area_m2,
        length_m=ship.length_m, gamma_stem_rad=ship.stem_angle_deg * DEG, alpha_stem_rad=ship.waterline_angle_deg * DEG,
        bow_form=bow.form, e_b=bow.bow_shape_exponent, breadth_m=bow.bow_breadth_m, bow_length_m=bow.bow_length_m,
        data=data,
    )
    x = np.linspace(0.0, 1.0, req.stations)
    shear = lon.shear_distribution(x)
    alpha = pt.waterline_angle_deg if pt.waterline_angle_deg is not None else ship.waterline_angle_deg
    beta_p = _beta_prime_deg(alpha, pt.normal_frame_angle_deg, pt.frame_angle_deg, ship.stem_angle_deg)
    ba = bow_area_loads(req.polar_class, displacement_kg=mass_kg, length_m=ship.length_m,
                        x_from_fp_m=pt.x_from_fp_m, waterline_angle_rad=alpha * DEG, beta_prime_rad=beta_p * DEG,
                        data=data)
    cf = class_factors(req.polar_class, data=data)
    return ensure_finite({
        "polar_class": req.polar_class, "rule_revision": data.revision, "rule_source": data.source,
        "rule_verified": data.verified,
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
        "rule_data": data.info(),
        "intermediate": intermediate_values(req, lon, ba, data),
        "bow_area_stations": bow_stations(req, alpha, beta_p, data),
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
    data = rule_data_in_use()
    out = {"polar_class": polar_class, "rule_revision": data.revision, "rule_verified": data.verified,
           "rule_data": data.info(),
           "displacement_t": sd.mass_kg / TONNE, "length_m": case.length_m, "x_from_fp_m": x_fp,
           "waterline_angle_deg": alpha, "normal_frame_angle_deg": beta_p}
    try:
        ba = bow_area_loads(polar_class, displacement_kg=sd.mass_kg, length_m=case.length_m,
                            x_from_fp_m=x_fp, waterline_angle_rad=case.waterline_angle_rad,
                            beta_prime_rad=pg.beta_vertical_rad, data=data)
    except (RuleInputError, ArithmeticError, ValueError) as exc:
        out["error"] = located(exc)
        return out
    out.update(force_mn=ba.force_n / MN, governing=ba.governing, fa=ba.fa, line_load_mn_m=ba.line_load_n_m / MN,
               pressure_mpa=ba.pressure_pa / MPA, patch_width_m=ba.patch_width_m, patch_height_m=ba.patch_height_m)
    return out
