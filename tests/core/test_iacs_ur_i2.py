"""Tests for core.rules.iacs_ur_i2 (IACS UR I2 Polar Class design loads).

The reference numbers are recomputed "spreadsheet style": plain arithmetic with the coefficient
values typed from the issue text, never the module's helpers or its toml file.
The numbers are in the rule's published units (MN, MN/m, MPa, MNm, m, m^2, kt, deg); core.rules is
SI in and out, so the module's functions are called through thin unit adapters defined below
(``longitudinal_loads``, ``bow_area_loads``, ``normal_frame_angle_deg``) that convert the inputs to SI
and view the SI results in the rule's units.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from core.constants import KILOTONNE, MN
from core.rules import iacs_ur_i2 as ur
from core.rules.iacs_ur_i2 import (
    RULE_REVISION,
    BowAreaLoads,
    LongitudinalLoads,
    RuleInputError,
    class_factors,
    moment_distribution_factor,
    shear_distribution_factors,
)

from rule_units import SI_FIELD, bow_area_loads, longitudinal_loads, normal_frame_angle_deg  # rule-unit adapters


TOML_PATH = Path(__file__).resolve().parents[2] / "core" / "data" / "iacs_ur_i2.toml"

# Table I2.1 typed from the issue text: CF_C, CF_F, CF_D, CF_DIS, CF_L
TABLE = {
    "PC1": (17.69, 68.60, 2.01, 250, 7.46),
    "PC2": (9.89, 46.80, 1.75, 210, 5.46),
    "PC3": (6.06, 21.17, 1.53, 180, 4.17),
    "PC4": (4.50, 13.48, 1.42, 130, 3.15),
    "PC5": (3.10, 9.00, 1.31, 70, 2.50),
    "PC6": (2.40, 5.49, 1.17, 40, 2.37),
    "PC7": (1.80, 4.06, 1.11, 22, 1.81),
}

D2R = math.pi / 180.0

# Ships. ARCTIC: L 196.6 m, 38030 t, Awp 3900 m2, B 22.9 m, stem 30 deg, waterline 30 deg.
ARCTIC = dict(L=196.6, delta_kt=38.030, awp=3900.0, B=22.9, gamma=30.0, alpha=30.0)
# Smaller ship: L 100 m, B 13.3 m, 5467 t, Awp 1150 m2; angles chosen for the test.
SMALL = dict(L=100.0, delta_kt=5.467, awp=1150.0, B=13.3, gamma=22.0, alpha=20.0)
SHIPS = {"ARCTIC": ARCTIC, "SMALL": SMALL}
CLASSES = ["PC1", "PC4", "PC7"]


# ---------------------------------------------------------------------------------------
# spreadsheet-style reference calculations (no module helpers)
# ---------------------------------------------------------------------------------------
def sheet_longitudinal(pc: str, s: dict) -> dict:
    cf_c, cf_f, cf_d, cf_dis, cf_l = TABLE[pc]
    delta = max(s["delta_kt"], 10.0)  # I2.13.2: Delta not less than 10 kt
    k_h = 0.01 * s["awp"]  # MN/m
    ta = math.tan(s["alpha"] * D2R)
    tg = math.tan(s["gamma"] * D2R)
    k_f = (ta / (tg * tg)) ** 0.9  # wedge bow
    ki = k_f / k_h
    sg = math.sin(s["gamma"] * D2R)
    f1 = 0.534 * ki**0.15 * sg**0.2 * math.sqrt(delta * k_h) * cf_l
    f2 = 1.20 * cf_f
    f_ib = f1 if f1 < f2 else f2
    m_i = 0.1 * 1.0 * s["L"] * sg ** (-0.2) * f_ib  # C_m = 1
    return dict(k_f=k_f, k_h=k_h, ki=ki, f1=f1, f2=f2, f_ib=f_ib, m_i=m_i)


def sheet_bow(pc: str, d_kt: float, L: float, x_fp: float, alpha: float, beta_p: float) -> dict:
    cf_c, cf_f, cf_d, cf_dis, cf_l = TABLE[pc]
    d = max(d_kt, 5.0)  # I2.3.2.1: D not less than 5 kt
    d64 = d**0.64
    fa1 = (0.097 - 0.68 * (x_fp / L - 0.15) ** 2) * alpha / beta_p**0.5  # degrees
    fa2 = 1.2 * cf_f / (math.sin(beta_p * D2R) * cf_c * d64)
    fa3 = 0.6
    fa = min(fa1, fa2, fa3)
    F = fa * cf_c * d64
    ar = 7.46 * math.sin(beta_p * D2R)
    if ar < 1.3:
        ar = 1.3
    Q = F**0.61 * cf_d / ar**0.35
    P = F**0.22 * cf_d**2 * ar**0.3
    return dict(fa1=fa1, fa2=fa2, fa3=fa3, fa=fa, F=F, ar=ar, Q=Q, P=P, w=F / Q, b=Q / P)


def beta_prime_from(alpha: float, gamma: float) -> float:
    # tan(beta) = tan(alpha)/tan(gamma); tan(beta') = tan(beta) cos(alpha)
    tb = math.tan(alpha * D2R) / math.tan(gamma * D2R)
    return math.atan(tb * math.cos(alpha * D2R)) / D2R


# ---------------------------------------------------------------------------------------
# class factors and data file
# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("pc", list(TABLE))
def test_class_factors_match_issue_table(pc):
    cf = class_factors(pc)
    assert (cf.cf_c, cf.cf_f, cf.cf_d, cf.cf_dis_kg / KILOTONNE, cf.cf_l) == pytest.approx(TABLE[pc], abs=0)
    assert cf.polar_class == pc
    assert class_factors(f" {pc.lower()} ").polar_class == pc


def test_toml_has_all_classes_and_revision_source_per_block():
    data = tomllib.loads(TOML_PATH.read_text(encoding="utf-8"))
    assert set(TABLE) <= set(data["class_factors"])
    for pc in TABLE:
        row = data["class_factors"][pc]
        assert set(row) >= {"cf_c", "cf_f", "cf_d", "cf_dis", "cf_l"}

    blocks = {name: blk for name, blk in data.items() if isinstance(blk, dict)}
    blocks.update({f"distribution.{k}": v for k, v in data["distribution"].items() if isinstance(v, dict)})
    assert len(blocks) >= 9
    for name, blk in blocks.items():
        for key in ("revision", "source"):
            assert isinstance(blk.get(key), str) and blk[key].strip(), f"[{name}] lacks '{key}'"
        if name != "rule":
            assert "confidence" in blk, f"[{name}] lacks 'confidence'"
    assert RULE_REVISION == data["rule"]["revision"]
    assert "I2" in RULE_REVISION and "Rev" in RULE_REVISION
    assert ur.RULE_VERIFIED is False  # flip in the toml once checked against the official text


def test_distributions_in_toml_are_monotone_grids_on_unit_interval():
    data = tomllib.loads(TOML_PATH.read_text(encoding="utf-8"))
    for k in ("shear_positive", "shear_negative", "moment"):
        blk = data["distribution"][k]
        x = blk["x_over_l"]
        assert x[0] == 0.0 and x[-1] == 1.0
        assert all(b > a for a, b in zip(x, x[1:]))
        assert len(blk["factor"]) == len(x)


# ---------------------------------------------------------------------------------------
# I2.13 longitudinal strength
# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("ship", list(SHIPS))
@pytest.mark.parametrize("pc", CLASSES)
def test_longitudinal_matches_spreadsheet(ship, pc):
    s = SHIPS[ship]
    ref = sheet_longitudinal(pc, s)
    r = longitudinal_loads(
        pc,
        delta_kt=s["delta_kt"],
        awp_m2=s["awp"],
        length_m=s["L"],
        gamma_stem_deg=s["gamma"],
        alpha_stem_deg=s["alpha"],
    )
    assert isinstance(r.si, LongitudinalLoads)
    rel = 1e-12
    assert r.k_f == pytest.approx(ref["k_f"], rel=rel)
    assert r.k_h_mn_m == pytest.approx(ref["k_h"], rel=rel)
    assert r.ki == pytest.approx(ref["ki"], rel=rel)
    assert r.f_ib1_mn == pytest.approx(ref["f1"], rel=rel)
    assert r.f_ib2_mn == pytest.approx(ref["f2"], rel=rel)
    assert r.f_ib_mn == pytest.approx(ref["f_ib"], rel=rel)
    assert r.m_i_mnm == pytest.approx(ref["m_i"], rel=rel)
    assert r.governing == ("F_IB,1" if ref["f1"] <= ref["f2"] else "F_IB,2")


def test_arctic_hand_values():
    # Worked by hand (4 s.f.): K_f = (1/tan30)^0.9 = 1.6395, K_h = 39 MN/m, KI = 0.042039,
    # F_IB,1 = 0.534 * 0.62163 * 0.87055 * sqrt(38.03*39) * CF_L = 11.129 * CF_L
    r1 = longitudinal_loads("PC1", delta_kt=38.03, awp_m2=3900, length_m=196.6,
                            gamma_stem_deg=30, alpha_stem_deg=30)
    assert r1.k_f == pytest.approx(1.6395, rel=1e-4)
    assert r1.f_ib1_mn == pytest.approx(11.129 * 7.46, rel=2e-4)
    assert r1.f_ib_mn == pytest.approx(82.32, rel=1e-12)  # 1.2 * 68.60 governs
    # M_I = 0.1 * 196.6 * 0.5^-0.2 * 82.32
    assert r1.m_i_mnm == pytest.approx(0.1 * 196.6 * 2**0.2 * 82.32, rel=1e-12)


def test_small_ship_delta_lower_limit_10kt():
    s = SMALL
    r = longitudinal_loads("PC7", delta_kt=s["delta_kt"], awp_m2=s["awp"], length_m=s["L"],
                           gamma_stem_deg=s["gamma"], alpha_stem_deg=s["alpha"])
    assert r.delta_kt_used == 10.0
    r12 = longitudinal_loads("PC7", delta_kt=12.0, awp_m2=s["awp"], length_m=s["L"],
                             gamma_stem_deg=s["gamma"], alpha_stem_deg=s["alpha"])
    assert r12.delta_kt_used == 12.0


def test_blunt_kf_matches_spreadsheet():
    B, L_B, e_b, g = 22.9, 30.0, 0.5, 25.0
    C = 1.0 / (2.0 * (L_B / B) ** e_b)
    k_f = (2 * C * B ** (1 - e_b) / (1 + e_b)) ** 0.9 * math.tan(g * D2R) ** (-0.9 * (1 + e_b))
    r = longitudinal_loads("PC3", delta_kt=38.03, awp_m2=3900, length_m=196.6, gamma_stem_deg=g,
                           bow_form="blunt", e_b=e_b, breadth_m=B, bow_length_m=L_B)
    assert r.k_f == pytest.approx(k_f, rel=1e-12)
    assert r.bow_form == "blunt"


@pytest.mark.parametrize("lb_over_b", [0.5, 1.0, 1.37, 2.5, 4.0])
@pytest.mark.parametrize("gamma", [15.0, 22.0, 30.0, 45.0, 60.0])
def test_wedge_kf_equals_blunt_kf_at_eb_1(lb_over_b, gamma):
    """Algebra: e_b = 1 -> C = B/(2 L_B); 2 C B^0 / 2 = C = B/(2 L_B); tan(g)^(-1.8) = (1/tan^2 g)^0.9.
    The waterline y = (B/2)(x/L_B) has half-entrance angle tan(alpha_stem) = (B/2)/L_B, hence
    blunt K_f(e_b=1) = (tan(alpha_stem)/tan^2(gamma))^0.9 = wedge K_f -- only when alpha_stem is
    the angle of THAT waterline (B = full moulded breadth, L_B = length over which y reaches B/2).
    """
    B = 22.9
    L_B = lb_over_b * B
    alpha = math.atan(B / (2.0 * L_B)) / D2R
    # algebra, plain arithmetic
    C = 1.0 / (2.0 * (L_B / B) ** 1.0)
    blunt = (2 * C * B**0.0 / 2.0) ** 0.9 * math.tan(gamma * D2R) ** (-1.8)
    wedge = (math.tan(alpha * D2R) / math.tan(gamma * D2R) ** 2) ** 0.9
    assert blunt == pytest.approx(wedge, rel=1e-12)
    # and the module agrees on both branches
    common = dict(delta_kt=38.03, awp_m2=3900, length_m=196.6, gamma_stem_deg=gamma)
    rb = longitudinal_loads("PC4", bow_form="blunt", e_b=1.0, breadth_m=B, bow_length_m=L_B, **common)
    if alpha < 80.0:
        rw = longitudinal_loads("PC4", bow_form="wedge", alpha_stem_deg=alpha, **common)
        assert rb.k_f == pytest.approx(rw.k_f, rel=1e-12)
        assert rb.f_ib_mn == pytest.approx(rw.f_ib_mn, rel=1e-12)
    assert rb.k_f == pytest.approx(wedge, rel=1e-12)


def test_wedge_blunt_disagree_if_alpha_not_consistent_with_lb():
    # If L_B is taken independently of alpha_stem (e.g. half-breadth B/2 by mistake), the two differ.
    B, g, alpha = 22.9, 30.0, 30.0
    L_B_consistent = B / (2 * math.tan(alpha * D2R))
    common = dict(delta_kt=38.03, awp_m2=3900, length_m=196.6, gamma_stem_deg=g)
    rw = longitudinal_loads("PC4", alpha_stem_deg=alpha, **common)
    ok = longitudinal_loads("PC4", bow_form="blunt", e_b=1.0, breadth_m=B, bow_length_m=L_B_consistent, **common)
    bad = longitudinal_loads("PC4", bow_form="blunt", e_b=1.0, breadth_m=B / 2, bow_length_m=L_B_consistent, **common)
    assert ok.k_f == pytest.approx(rw.k_f, rel=1e-12)
    assert bad.k_f == pytest.approx(rw.k_f * 0.5**0.9, rel=1e-12)


# ---------------------------------------------------------------------------------------
# I2.13.3 / I2.13.4 distributions
# ---------------------------------------------------------------------------------------
def _trapz(y, x):
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x)))


def test_moment_distribution_shape():
    x = np.linspace(0.0, 1.0, 20001)
    cm = moment_distribution_factor(x)
    assert cm[0] == 0.0 and cm[-1] == 0.0  # zero at both ends
    assert moment_distribution_factor(0.5) == 1.0 and moment_distribution_factor(0.7) == 1.0
    assert moment_distribution_factor(0.6) == 1.0
    assert moment_distribution_factor(0.95) == pytest.approx(0.3)
    assert moment_distribution_factor(0.25) == pytest.approx(0.5)
    assert cm.max() == 1.0 and cm.min() == 0.0
    # area: 0.5*0.5 + 0.2 + 0.25*(1+0.3)/2 + 0.05*0.3/2 = 0.62
    assert _trapz(cm, x) == pytest.approx(0.62, abs=1e-9)
    assert isinstance(moment_distribution_factor(0.3), float)


def test_shear_distribution_shape():
    x = np.linspace(0.0, 1.0, 20001)
    pos, neg = shear_distribution_factors(x)
    assert pos[0] == 0.0 and neg[0] == 0.0 and neg[-1] == 0.0  # zero at AP; negative zero at FP
    assert pos[-1] == 1.0  # positive shear = F_IB at the forward end (force applied at the stem)
    assert np.all(pos[x <= 0.6] == 0.0) and np.all(pos[x >= 0.9] == 1.0)
    assert np.all(neg[(x >= 0.2) & (x <= 0.6)] == -0.5) and np.all(neg[x >= 0.8] == 0.0)
    assert np.all(np.diff(pos) >= 0.0)
    assert _trapz(pos, x) == pytest.approx(0.3 / 2 + 0.1, abs=1e-9)
    assert _trapz(neg, x) == pytest.approx(-(0.05 + 0.2 + 0.05), abs=1e-9)
    p, n = shear_distribution_factors(0.75)
    assert (p, n) == (pytest.approx(0.5), pytest.approx(-0.125))  # -0.5 * (0.8-0.75)/0.2


def test_loads_along_hull_scale_with_f_ib():
    s = ARCTIC
    r = longitudinal_loads("PC2", delta_kt=s["delta_kt"], awp_m2=s["awp"], length_m=s["L"],
                           gamma_stem_deg=s["gamma"], alpha_stem_deg=s["alpha"])
    x = np.array([0.0, 0.3, 0.6, 0.8, 0.95, 1.0])
    sh = r.shear_distribution(x)
    assert np.allclose(sh.positive_mn, [0, 0, 0, 2 / 3 * r.f_ib_mn, r.f_ib_mn, r.f_ib_mn])
    assert np.allclose(sh.negative_mn, [0, -0.5 * r.f_ib_mn, -0.5 * r.f_ib_mn, 0, 0, 0])
    m = r.moment_distribution(x)
    assert np.allclose(m, np.array([0, 0.6, 1.0, 0.72, 0.3, 0.0]) * r.m_i_mnm)
    assert r.moment_distribution(0.6) == pytest.approx(r.m_i_mnm)


@pytest.mark.parametrize("bad", [-0.01, 1.01, float("nan"), [0.2, 1.5]])
def test_distribution_rejects_x_outside_unit_interval(bad):
    with pytest.raises(RuleInputError) as e:
        moment_distribution_factor(bad)
    assert e.value.field == "x_over_l"
    with pytest.raises(RuleInputError):
        shear_distribution_factors(bad)


# ---------------------------------------------------------------------------------------
# I2.3.2.1 bow area
# ---------------------------------------------------------------------------------------
BOW_CASES = [
    # ship, x_from_fp / L, alpha [deg], beta' [deg]
    ("ARCTIC", 0.0, 30.0, beta_prime_from(30.0, 30.0)),
    ("ARCTIC", 0.15, 25.0, 35.0),
    ("SMALL", 0.05, 20.0, beta_prime_from(20.0, 22.0)),
    ("SMALL", 0.2, 15.0, 8.0),  # AR floor (7.46 sin 8 = 1.04 < 1.3)
]


@pytest.mark.parametrize("pc", CLASSES)
@pytest.mark.parametrize("ship,xl,alpha,beta_p", BOW_CASES)
def test_bow_area_matches_spreadsheet(pc, ship, xl, alpha, beta_p):
    s = SHIPS[ship]
    x_fp = xl * s["L"]
    ref = sheet_bow(pc, s["delta_kt"], s["L"], x_fp, alpha, beta_p)
    r = bow_area_loads(pc, displacement_kt=s["delta_kt"], length_m=s["L"], x_from_fp_m=x_fp,
                       waterline_angle_deg=alpha, beta_prime_deg=beta_p)
    assert isinstance(r.si, BowAreaLoads)
    rel = 1e-12
    for name, key in [("fa1", "fa1"), ("fa2", "fa2"), ("fa3", "fa3"), ("fa", "fa"),
                      ("force_mn", "F"), ("ar", "ar"), ("line_load_mn_m", "Q"),
                      ("pressure_mpa", "P"), ("patch_width_m", "w"), ("patch_height_m", "b")]:
        assert getattr(r, name) == pytest.approx(ref[key], rel=rel), name
    # patch consistency: P b w = F
    assert r.pressure_mpa * r.patch_height_m * r.patch_width_m == pytest.approx(r.force_mn, rel=1e-12)
    assert r.ar_floor_applied == (7.46 * math.sin(beta_p * D2R) < 1.3)


def test_bow_area_arctic_hand_values():
    # PC4, x = 0 (stem), alpha 30, beta' = atan(sin30/tan30) = 40.893 deg
    r = bow_area_loads("PC4", displacement_kt=38.03, length_m=196.6, x_from_fp_m=0.0,
                       waterline_angle_deg=30.0, beta_prime_deg=40.8934)
    assert r.fa1 == pytest.approx((0.097 - 0.68 * 0.0225) * 30 / 40.8934**0.5, rel=1e-12)
    assert r.governing == "fa1"
    assert r.force_mn == pytest.approx(17.70, rel=1e-3)
    assert r.patch_width_m == pytest.approx(3.763, rel=1e-3)
    assert r.patch_height_m == pytest.approx(0.7705, rel=1e-3)


def test_bow_area_displacement_lower_limit_5kt():
    r = bow_area_loads("PC7", displacement_kt=2.0, length_m=60.0, x_from_fp_m=3.0,
                       waterline_angle_deg=20.0, beta_prime_deg=30.0)
    assert r.displacement_kt_used == 5.0
    assert r.force_mn == pytest.approx(sheet_bow("PC7", 5.0, 60.0, 3.0, 20.0, 30.0)["F"], rel=1e-12)


# ---------------------------------------------------------------------------------------
# geometry helper
# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("alpha", [5.0, 20.0, 30.0, 45.0, 70.0, 89.0])
@pytest.mark.parametrize("gamma", [10.0, 22.0, 30.0, 60.0, 85.0])
def test_normal_frame_angle_both_routes(alpha, gamma):
    tb = math.tan(alpha * D2R) / math.tan(gamma * D2R)
    beta = math.atan(tb) / D2R
    expect = math.atan(tb * math.cos(alpha * D2R)) / D2R
    assert normal_frame_angle_deg(waterline_angle_deg=alpha, frame_angle_deg=beta) == pytest.approx(expect, rel=1e-12)
    assert normal_frame_angle_deg(waterline_angle_deg=alpha, buttock_angle_deg=gamma) == pytest.approx(expect, rel=1e-12)


def test_normal_frame_angle_via_surface_normal():
    # Independent 3-D check: plane through the waterline and buttock tangents; beta' is the
    # angle of its normal above the horizontal plane.
    a, g = 30 * D2R, 30 * D2R
    t1 = np.array([math.cos(a), math.sin(a), 0.0])  # waterline tangent
    t2 = np.array([math.cos(g), 0.0, math.sin(g)])  # buttock tangent
    n = np.cross(t1, t2)
    bp = math.degrees(math.atan2(abs(n[2]), math.hypot(n[0], n[1])))
    assert normal_frame_angle_deg(waterline_angle_deg=30, buttock_angle_deg=30) == pytest.approx(bp, rel=1e-12)
    assert normal_frame_angle_deg(waterline_angle_deg=30, frame_angle_deg=90.0) == 90.0


# ---------------------------------------------------------------------------------------
# bad input -> RuleInputError(ValueError) with .field
# ---------------------------------------------------------------------------------------
LON_OK = dict(delta_kt=38.03, awp_m2=3900.0, length_m=196.6, gamma_stem_deg=30.0, alpha_stem_deg=30.0)
BOW_OK = dict(displacement_kt=38.03, length_m=196.6, x_from_fp_m=10.0, waterline_angle_deg=30.0,
              beta_prime_deg=40.0)


@pytest.mark.parametrize("pc", ["PC0", "PC8", "pc", "", "IA Super", 3, None])
def test_bad_class(pc):
    with pytest.raises(RuleInputError) as e:
        class_factors(pc)
    assert e.value.field == "polar_class"
    assert isinstance(e.value, ValueError)
    with pytest.raises(RuleInputError):
        longitudinal_loads(pc, **LON_OK)
    with pytest.raises(RuleInputError):
        bow_area_loads(pc, **BOW_OK)


@pytest.mark.parametrize(
    "field,value",
    [
        ("delta_kt", 0.0), ("delta_kt", -1.0), ("delta_kt", float("nan")), ("delta_kt", "x"),
        ("awp_m2", 0.0), ("length_m", -5.0),
        ("gamma_stem_deg", 0.0), ("gamma_stem_deg", 90.0), ("gamma_stem_deg", float("inf")),
        ("alpha_stem_deg", 0.0), ("alpha_stem_deg", 80.0), ("alpha_stem_deg", None),
        ("bow_form", "spoon"),
    ],
)
def test_bad_longitudinal_input(field, value):
    kw = dict(LON_OK, **{field: value})
    with pytest.raises(RuleInputError) as e:
        longitudinal_loads("PC3", **kw)
    assert e.value.field == SI_FIELD.get(field, field)


@pytest.mark.parametrize(
    "field,kw",
    [
        ("e_b", dict(e_b=None, breadth_m=20.0, bow_length_m=30.0)),
        ("e_b", dict(e_b=1.2, breadth_m=20.0, bow_length_m=30.0)),
        ("e_b", dict(e_b=-0.1, breadth_m=20.0, bow_length_m=30.0)),
        ("breadth_m", dict(e_b=0.5, breadth_m=None, bow_length_m=30.0)),
        ("breadth_m", dict(e_b=0.5, breadth_m=0.0, bow_length_m=30.0)),
        ("bow_length_m", dict(e_b=0.5, breadth_m=20.0, bow_length_m=None)),
    ],
)
def test_bad_blunt_input(field, kw):
    base = dict(LON_OK)
    base.pop("alpha_stem_deg")
    with pytest.raises(RuleInputError) as e:
        longitudinal_loads("PC3", bow_form="blunt", **base, **kw)
    assert e.value.field == SI_FIELD.get(field, field)


@pytest.mark.parametrize(
    "field,value",
    [
        ("beta_prime_deg", 0.0),  # fa1 = .../sqrt(0), AR = 0
        ("beta_prime_deg", -10.0),  # sqrt of a negative angle
        ("beta_prime_deg", 95.0),
        ("waterline_angle_deg", 0.0),  # fa1 = 0
        ("waterline_angle_deg", -5.0),
        ("x_from_fp_m", -1.0),
        ("x_from_fp_m", 0.7 * 196.6),  # 0.097 - 0.68 (0.55)^2 < 0
        ("x_from_fp_m", 300.0),
        ("displacement_kt", 0.0),
        ("length_m", 0.0),
    ],
)
def test_bad_bow_input(field, value):
    kw = dict(BOW_OK, **{field: value})
    with pytest.raises(RuleInputError) as e:
        bow_area_loads("PC3", **kw)
    assert e.value.field == SI_FIELD.get(field, field)


def test_normal_frame_angle_bad_input():
    with pytest.raises(RuleInputError):
        normal_frame_angle_deg(waterline_angle_deg=30)
    with pytest.raises(RuleInputError):
        normal_frame_angle_deg(waterline_angle_deg=30, frame_angle_deg=20, buttock_angle_deg=20)
    with pytest.raises(RuleInputError) as e:
        normal_frame_angle_deg(waterline_angle_deg=30, buttock_angle_deg=0)
    assert e.value.field == "buttock_angle_rad"


def test_results_are_frozen():
    r = longitudinal_loads("PC5", **LON_OK)
    with pytest.raises(AttributeError):
        r.f_ib_mn = 0.0  # type: ignore[misc]


# ---------------------------------------------------------------------------------------
# lead's note: M.V. ARCTIC F_IB,1 and F_IB per class (run with -s to see the table)
# ---------------------------------------------------------------------------------------
def test_print_arctic_f_ib_table(capsys):
    s = ARCTIC
    lines = [f"M.V. ARCTIC (L {s['L']} m, {s['delta_kt']} kt, Awp {s['awp']} m2, stem 30, waterline 30 deg)",
             f"{'class':5s} {'F_IB,1 [MN]':>12s} {'F_IB,2 [MN]':>12s} {'F_IB [MN]':>10s} {'M_I [MNm]':>10s}"]
    for pc in TABLE:
        r = longitudinal_loads(pc, delta_kt=s["delta_kt"], awp_m2=s["awp"], length_m=s["L"],
                               gamma_stem_deg=s["gamma"], alpha_stem_deg=s["alpha"])
        ref = sheet_longitudinal(pc, s)
        assert r.f_ib_mn == pytest.approx(ref["f_ib"], rel=1e-12)
        lines.append(f"{pc:5s} {r.f_ib1_mn:12.2f} {r.f_ib2_mn:12.2f} {r.f_ib_mn:10.2f} {r.m_i_mnm:10.1f}")
    with capsys.disabled():
        print("\n" + "\n".join(lines) + f"\n(values follow {RULE_REVISION}, unverified)")


# ---------------------------------------------------------------------------------------
# intermediate terms on the results (issue 14), recomputed spreadsheet style at rel 1e-9
# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("pc", CLASSES)
@pytest.mark.parametrize("ship", list(SHIPS))
def test_intermediate_terms_of_both_ships_recomputed_from_the_formulas(ship, pc):
    s = SHIPS[ship]
    ref = sheet_longitudinal(pc, s)
    lon = longitudinal_loads(pc, delta_kt=s["delta_kt"], awp_m2=s["awp"], length_m=s["L"],
                             gamma_stem_deg=s["gamma"], alpha_stem_deg=s["alpha"])
    sg = math.sin(s["gamma"] * D2R)
    delta = max(s["delta_kt"], 10.0)
    assert lon.tan_alpha_stem == pytest.approx(math.tan(s["alpha"] * D2R), rel=1e-9)
    assert lon.tan_gamma_stem == pytest.approx(math.tan(s["gamma"] * D2R), rel=1e-9)
    assert lon.ki_term == pytest.approx(ref["ki"] ** 0.15, rel=1e-9)
    assert lon.sin_gamma_term == pytest.approx(sg**0.2, rel=1e-9)
    assert lon.dk_term == pytest.approx(math.sqrt(delta * ref["k_h"]), rel=1e-9)
    assert lon.moment_sin_term == pytest.approx(sg**-0.2, rel=1e-9)
    assert lon.displacement_floor_applied is (s["delta_kt"] < 10.0)  # SMALL (5.467 kt) is raised to 10 kt
    assert lon.displacement_kg_given / KILOTONNE == pytest.approx(s["delta_kt"], rel=1e-12)

    beta_p = beta_prime_from(s["alpha"], s["gamma"])
    x = 0.05 * s["L"]
    b = bow_area_loads(pc, displacement_kt=s["delta_kt"], length_m=s["L"], x_from_fp_m=x,
                       waterline_angle_deg=s["alpha"], beta_prime_deg=beta_p)
    sheet = sheet_bow(pc, s["delta_kt"], s["L"], x, s["alpha"], beta_p)
    assert b.x_over_l == pytest.approx(0.05, rel=1e-12)
    assert b.x_term == pytest.approx(0.097 - 0.68 * (0.05 - 0.15) ** 2, rel=1e-9)
    assert b.alpha_deg == pytest.approx(s["alpha"], rel=1e-9) and b.beta_prime_deg == pytest.approx(beta_p, rel=1e-9)
    assert b.sin_beta_prime == pytest.approx(math.sin(beta_p * D2R), rel=1e-9)
    assert b.d_term == pytest.approx(max(s["delta_kt"], 5.0) ** 0.64, rel=1e-9)
    assert b.ar_raw == pytest.approx(7.46 * math.sin(beta_p * D2R), rel=1e-9)
    assert b.fa1 == pytest.approx(sheet["fa1"], rel=1e-9) and b.force_mn == pytest.approx(sheet["F"], rel=1e-9)
    assert b.displacement_floor_applied is False  # both ships are above 5 kt


def test_bow_displacement_floor_is_reported_when_applied():
    b = bow_area_loads("PC5", displacement_kt=3.0, length_m=60.0, x_from_fp_m=0.0,
                       waterline_angle_deg=25.0, beta_prime_deg=45.0)
    assert b.displacement_floor_applied is True
    assert b.displacement_kt_used == pytest.approx(5.0, rel=1e-12) and b.displacement_kg_given == pytest.approx(3.0e6, rel=1e-12)
    assert b.d_term == pytest.approx(5.0**0.64, rel=1e-9)


def test_bow_sub_region_positions_are_the_stem_and_equal_sub_region_mid_lengths():
    xs = ur.bow_sub_region_positions_m(40.0)
    assert xs == pytest.approx([0.0, 5.0, 15.0, 25.0, 35.0], abs=1e-12)  # 4 sub-regions of 10 m (toml)
    assert ur.bow_region_length_m(200.0, 20.0) == pytest.approx(20.0 + 0.04 * 200.0, rel=1e-12)
    assert ur.bow_region_length_m(100.0, 150.0) == 100.0  # not more than L


# ---------------------------------------------------------------------------------------
# the data file: a replaceable, validated file (path, SHA-256, verified flag)
# ---------------------------------------------------------------------------------------
def test_bundled_data_reports_its_sha256_and_own_unverified_flag():
    import hashlib

    d = ur.default_rule_data()
    assert d.sha256 == hashlib.sha256(TOML_PATH.read_bytes()).hexdigest()
    assert d.bundled is True and d.verified is False and d.revision == RULE_REVISION


def _write(tmp_path, text):
    p = tmp_path / "ur_i2.toml"
    p.write_text(text, encoding="utf-8")
    return p


def test_replaced_data_file_with_one_coefficient_changed_changes_the_answer(tmp_path):
    text = TOML_PATH.read_text(encoding="utf-8")
    assert text.count("f2_coef = 1.20") == 1
    p = _write(tmp_path, text.replace("f2_coef = 1.20", "f2_coef = 1.50").replace("verified = false", "verified = true"))
    data = ur.load_rule_data(p)
    assert data.verified is True and data.bundled is False and data.path == str(p.resolve())
    kw = dict(displacement_kg=ARCTIC["delta_kt"] * KILOTONNE, awp_m2=ARCTIC["awp"], length_m=ARCTIC["L"],
              gamma_stem_rad=30 * D2R, alpha_stem_rad=30 * D2R)
    base = ur.longitudinal_loads("PC4", **kw)
    new = ur.longitudinal_loads("PC4", data=data, **kw)
    assert new.f_ib2_n / MN == pytest.approx(1.50 * 13.48, rel=1e-12)
    assert base.f_ib2_n / MN == pytest.approx(1.20 * 13.48, rel=1e-12)
    assert new.f_ib1_n == base.f_ib1_n  # only F_IB,2 depends on f2_coef


@pytest.mark.parametrize("old, new, key", [
    ("fa1_const = 0.097", 'fa1_const = "0.097"', "bow_area.fa1_const"),
    ("cf_d = 1.53\n", "", "class_factors.PC3.cf_d"),
    ("verified = false", 'verified = "no"', "rule.verified"),
    ("delta_min_kt = 10.0", "delta_min_kt = nan", "longitudinal.delta_min_kt"),
    ("sub_regions = 4", "sub_regions = 0", "bow_region.sub_regions"),
    ("x_over_l = [0.0, 0.5, 0.7, 0.95, 1.0]", "x_over_l = [0.0, 0.7, 0.5, 0.95, 1.0]", "distribution.moment.x_over_l"),
    ('clause = "I2.13.2"', "", "longitudinal.clause"),
    ("[class_factors.PC7]", "[class_factors.PC8]", "class_factors.PC7"),
    ("[bow_area]", "[bow_area]\n[[bow_area]]", "<file>"),
])
def test_malformed_data_file_raises_an_error_naming_the_key(tmp_path, old, new, key):
    text = TOML_PATH.read_text(encoding="utf-8")
    assert text.count(old) == 1, old
    p = _write(tmp_path, text.replace(old, new))
    with pytest.raises(ur.RuleDataError) as ei:
        ur.load_rule_data(p)
    assert ei.value.key == key
    assert f"'{key}'" in str(ei.value) and str(p) in str(ei.value)


def test_missing_data_file_is_a_rule_data_error(tmp_path):
    with pytest.raises(ur.RuleDataError, match="cannot be read"):
        ur.load_rule_data(tmp_path / "absent.toml")
