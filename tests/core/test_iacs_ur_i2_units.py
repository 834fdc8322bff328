"""UR I2 formulas checked exactly -- the UNIT-DEPENDENT checks, kept in this one file (issue 18).

Everything here calls core.rules with the rule's own units (displacement in kt, forces in MN,
angles in degrees). core.rules is SI (N, kg, rad): the calls go through the rule-unit adapters of ``rule_units.py``.
Reference values are evaluated here from the formulas as printed in the module's docstrings
(UR I2 I2.3.2.1, I2.3.3, I2.13.2, I2.13.4) with the Table I2.1 values typed by hand.
Tolerance 1e-9 relative (closed forms).
"""

from __future__ import annotations

import math

import pytest

from rule_units import SI_FIELD, bow_area_loads, displacement_factor, longitudinal_loads, normal_frame_angle_deg

REL = 1e-9

# call units: the rule_units adapters take the rule's units, so these are identities
def KT(x_kt: float) -> float:  # displacement argument
    return x_kt


def DEG(x_deg: float) -> float:  # angle argument
    return x_deg


def MN_(x_result: float) -> float:  # force result -> MN
    return x_result


# Table I2.1 typed by hand: CF_C, CF_F, CF_D, CF_DIS [kt], CF_L
TABLE = {
    "PC1": (17.69, 68.60, 2.01, 250.0, 7.46),
    "PC3": (6.06, 21.17, 1.53, 180.0, 4.17),
    "PC5": (3.10, 9.00, 1.31, 70.0, 2.50),
    "PC7": (1.80, 4.06, 1.11, 22.0, 1.81),
}


def df_hand(pc: str, d_kt: float) -> float:
    """I2.3.3: DF = D^0.64 for D <= CF_DIS, else CF_DIS^0.64 + 0.10 (D - CF_DIS)."""
    cf_dis = TABLE[pc][3]
    return d_kt**0.64 if d_kt <= cf_dis else cf_dis**0.64 + 0.10 * (d_kt - cf_dis)


@pytest.mark.parametrize("pc", list(TABLE))
@pytest.mark.parametrize("frac", [0.3, 1.0, 1.5, 4.0])
def test_displacement_factor_i2_3_3_equals_hand_formula(pc, frac):
    """DF on both branches (D below, at and above CF_DIS) at 1e-9."""
    d = frac * TABLE[pc][3]
    assert abs(displacement_factor(pc, KT(d)) / df_hand(pc, d) - 1) < REL


@pytest.mark.parametrize("pc", list(TABLE))
def test_displacement_factor_slope_above_cf_dis_is_0_10(pc):
    """Above CF_DIS DF is linear with slope 0.10 per kt (a wrong slope fails at 1e-9) and it is
    continuous at CF_DIS (the two branches meet)."""
    cf_dis = TABLE[pc][3]
    d1, d2 = 1.5 * cf_dis, 2.5 * cf_dis
    slope = (displacement_factor(pc, KT(d2)) - displacement_factor(pc, KT(d1))) / (d2 - d1)
    assert abs(slope / 0.10 - 1) < REL
    below, above = displacement_factor(pc, KT(cf_dis * (1 - 1e-12))), displacement_factor(pc, KT(cf_dis * (1 + 1e-12)))
    assert abs(above / below - 1) < 1e-9
    assert abs(displacement_factor(pc, KT(cf_dis)) / cf_dis**0.64 - 1) < REL


@pytest.mark.parametrize("pc", list(TABLE))
@pytest.mark.parametrize("x_over_l, alpha, beta_p", [(0.0, 30.0, 40.0), (0.15, 20.0, 60.0), (0.3, 60.0, 10.0),
                                                     (0.05, 5.0, 85.0)])
def test_bow_area_i2_3_2_1_equals_hand_formula(pc, x_over_l, alpha, beta_p):
    """fa1 = (0.097 - 0.68 (x/L - 0.15)^2) alpha/sqrt(beta') [deg], fa2 = 1.2 CF_F/(sin beta' CF_C D^0.64),
    fa3 = 0.6; F = min(fa) CF_C D^0.64; AR = max(7.46 sin beta', 1.3); Q = F^0.61 CF_D/AR^0.35;
    P = F^0.22 CF_D^2 AR^0.3 (1e-9)."""
    cf_c, cf_f, cf_d, _, _ = TABLE[pc]
    L, d = 120.0, 12.0
    d64 = d**0.64
    fa1 = (0.097 - 0.68 * (x_over_l - 0.15) ** 2) * alpha / math.sqrt(beta_p)
    fa2 = 1.2 * cf_f / (math.sin(math.radians(beta_p)) * cf_c * d64)
    fa = min(fa1, fa2, 0.6)
    f = fa * cf_c * d64
    ar = max(7.46 * math.sin(math.radians(beta_p)), 1.3)
    q = f**0.61 * cf_d / ar**0.35
    p = f**0.22 * cf_d**2 * ar**0.3
    r = bow_area_loads(pc, displacement_kt=KT(d), length_m=L, x_from_fp_m=x_over_l * L,
                       waterline_angle_deg=DEG(alpha), beta_prime_deg=DEG(beta_p))
    for got, want in ((r.fa1, fa1), (r.fa2, fa2), (r.fa3, 0.6), (r.fa, fa), (MN_(r.force_mn), f), (r.ar, ar),
                      (r.line_load_mn_m, q), (r.pressure_mpa, p), (r.patch_width_m, f / q), (r.patch_height_m, q / p)):
        assert abs(got / want - 1) < REL
    assert r.ar_floor_applied is (7.46 * math.sin(math.radians(beta_p)) < 1.3)
    assert r.governing == min((("fa1", fa1), ("fa2", fa2), ("fa3", 0.6)), key=lambda kv: kv[1])[0]


def test_bow_area_displacement_taken_not_less_than_5_kt():
    """I2.3.2.1: D below 5 kt is taken as 5 kt: D = 1 kt and 5 kt give the same force, 6 kt more."""
    kw = dict(length_m=60.0, x_from_fp_m=9.0, waterline_angle_deg=DEG(30.0), beta_prime_deg=DEG(40.0))
    a = bow_area_loads("PC5", displacement_kt=KT(1.0), **kw)
    b = bow_area_loads("PC5", displacement_kt=KT(5.0), **kw)
    c = bow_area_loads("PC5", displacement_kt=KT(6.0), **kw)
    assert a.force_mn == b.force_mn < c.force_mn and a.displacement_kt_used == 5.0


@pytest.mark.parametrize("pc", list(TABLE))
@pytest.mark.parametrize("delta_kt, gamma, alpha", [(38.03, 30.0, 30.0), (5.0, 22.0, 20.0), (150.0, 45.0, 60.0)])
def test_longitudinal_i2_13_equals_hand_formula(pc, delta_kt, gamma, alpha):
    """K_h = 0.01 Awp; K_f = (tan a/tan^2 g)^0.9; KI = K_f/K_h; F_IB,1 = 0.534 KI^0.15 sin^0.2 g
    (Delta K_h)^0.5 CF_L; F_IB,2 = 1.2 CF_F; M_I = 0.1 L sin^-0.2 g F_IB; Delta >= 10 kt (1e-9)."""
    _, cf_f, _, _, cf_l = TABLE[pc]
    awp, L = 3900.0, 196.6
    d = max(delta_kt, 10.0)
    k_h = 0.01 * awp
    k_f = (math.tan(math.radians(alpha)) / math.tan(math.radians(gamma)) ** 2) ** 0.9
    sg = math.sin(math.radians(gamma))
    f1 = 0.534 * (k_f / k_h) ** 0.15 * sg**0.2 * math.sqrt(d * k_h) * cf_l
    f2 = 1.2 * cf_f
    f_ib = min(f1, f2)
    r = longitudinal_loads(pc, delta_kt=KT(delta_kt), awp_m2=awp, length_m=L, gamma_stem_deg=DEG(gamma),
                           alpha_stem_deg=DEG(alpha))
    for got, want in ((r.k_h_mn_m, k_h), (r.k_f, k_f), (r.ki, k_f / k_h), (MN_(r.f_ib1_mn), f1), (MN_(r.f_ib2_mn), f2),
                      (MN_(r.f_ib_mn), f_ib), (r.m_i_mnm, 0.1 * L * sg**-0.2 * f_ib)):
        assert abs(got / want - 1) < REL
    assert r.governing == ("F_IB,1" if f1 <= f2 else "F_IB,2")


@pytest.mark.parametrize("alpha, beta, gamma", [(30.0, 50.0, None), (15.0, None, 25.0), (70.0, 10.0, None)])
def test_normal_frame_angle_fig_i2_1_equals_hand_formula(alpha, beta, gamma):
    """tan beta' = tan beta cos alpha; tan beta' = sin alpha / tan gamma (1e-9)."""
    a = math.radians(alpha)
    if beta is not None:
        want = math.degrees(math.atan(math.tan(math.radians(beta)) * math.cos(a)))
        got = normal_frame_angle_deg(waterline_angle_deg=DEG(alpha), frame_angle_deg=DEG(beta))
    else:
        want = math.degrees(math.atan(math.sin(a) / math.tan(math.radians(gamma))))
        got = normal_frame_angle_deg(waterline_angle_deg=DEG(alpha), buttock_angle_deg=DEG(gamma))
    assert abs(got / want - 1) < REL


def test_bow_area_fa2_governs_for_a_large_ship_of_a_low_class():
    """PC7, D = 200 kt, x/L = 0.15, alpha 30, beta' 85 deg: fa2 = 1.2 CF_F/(sin beta' CF_C D^0.64)
    (0.091) is below fa1 (0.315) and fa3: governing 'fa2', F = fa2 CF_C D^0.64 = 1.2 CF_F/sin beta'."""
    r = bow_area_loads("PC7", displacement_kt=KT(200.0), length_m=150.0, x_from_fp_m=22.5,
                       waterline_angle_deg=DEG(30.0), beta_prime_deg=DEG(85.0))
    assert r.governing == "fa2" and r.polar_class == "PC7"
    assert abs(MN_(r.force_mn) / (1.2 * 4.06 / math.sin(math.radians(85.0))) - 1) < REL


def test_angle_limits_90_deg_accepted_where_the_rule_allows_it():
    """alpha = 90 deg and beta' = 90 deg are valid bow-area inputs (interval (0, 90]); beta = 90 deg
    gives beta' = 90 exactly and alpha = 90 is a valid waterline angle for the normal frame angle;
    at x = L fa1 is negative, refused naming x_from_fp_m."""
    kw = dict(displacement_kt=KT(10.0), length_m=100.0, x_from_fp_m=15.0)
    r = bow_area_loads("PC5", waterline_angle_deg=DEG(90.0), beta_prime_deg=DEG(90.0), **kw)
    assert r.fa1 > 0 and math.isfinite(r.force_mn)
    assert normal_frame_angle_deg(waterline_angle_deg=DEG(90.0), frame_angle_deg=DEG(90.0)) == 90.0
    assert abs(normal_frame_angle_deg(waterline_angle_deg=DEG(90.0), frame_angle_deg=DEG(40.0)) - 0.0) < 1e-9
    with pytest.raises(ur_error()) as e:
        bow_area_loads("PC5", displacement_kt=KT(10.0), length_m=100.0, x_from_fp_m=100.0,
                       waterline_angle_deg=DEG(30.0), beta_prime_deg=DEG(40.0))
    assert e.value.field == "x_from_fp_m"  # fa1 < 0 at x = L: refused naming x


def ur_error():
    from core.rules import RuleInputError

    return RuleInputError


@pytest.mark.parametrize(
    "call, field",
    [
        (lambda: displacement_factor("PC3", KT(0.0)), "displacement_kt"),
        (lambda: displacement_factor("PC3", KT(float("nan"))), "displacement_kt"),
        (lambda: bow_area_loads("PC3", displacement_kt=KT(10.0), length_m=100.0, x_from_fp_m=float("inf"),
                                waterline_angle_deg=DEG(30.0), beta_prime_deg=DEG(40.0)), "x_from_fp_m"),
        (lambda: bow_area_loads("PC3", displacement_kt=KT(10.0), length_m=100.0, x_from_fp_m=101.0,
                                waterline_angle_deg=DEG(30.0), beta_prime_deg=DEG(40.0)), "x_from_fp_m"),
        (lambda: bow_area_loads("PC3", displacement_kt=KT(10.0), length_m=100.0, x_from_fp_m=10.0,
                                waterline_angle_deg=DEG(30.0), beta_prime_deg=DEG(90.5)), "beta_prime_deg"),
        (lambda: normal_frame_angle_deg(waterline_angle_deg=DEG(0.0), frame_angle_deg=DEG(30.0)), "waterline_angle_deg"),
        (lambda: normal_frame_angle_deg(waterline_angle_deg=DEG(30.0), frame_angle_deg=DEG(91.0)), "frame_angle_deg"),
        (lambda: normal_frame_angle_deg(waterline_angle_deg=DEG(30.0)), "frame_angle_deg"),
        (lambda: longitudinal_loads("PC3", delta_kt=KT(20.0), awp_m2=1000.0, length_m=100.0, gamma_stem_deg=DEG(30.0),
                                    bow_form="blunt", e_b="x", breadth_m=20.0, bow_length_m=30.0), "e_b"),
        (lambda: longitudinal_loads("PC3", delta_kt=KT(20.0), awp_m2=1000.0, length_m=100.0, gamma_stem_deg=DEG(30.0),
                                    bow_form="blunt", e_b=0.5, breadth_m=20.0, bow_length_m=-1.0), "bow_length_m"),
    ],
)
def test_invalid_rule_inputs_name_their_field(call, field):
    """Every refusal is a RuleInputError whose .field names the input."""
    with pytest.raises(ur_error()) as e:
        call()
    assert e.value.field == SI_FIELD.get(field, field)


def test_class_factor_names_accept_case_and_spaces_and_results_carry_their_inputs():
    """'pc 4' and ' PC4 ' are PC4 (case/space-insensitive); results echo the class and the length."""
    from core.rules import class_factors

    assert class_factors("pc 4") == class_factors(" PC4 ")
    assert class_factors("pc 4").polar_class == "PC4"
    r = longitudinal_loads("PC4", delta_kt=KT(20.0), awp_m2=1000.0, length_m=123.0, gamma_stem_deg=DEG(30.0),
                           alpha_stem_deg=DEG(30.0))
    assert r.length_m == 123.0 and r.polar_class == "PC4" and r.bow_form == "wedge"
    sd = r.shear_distribution(0.95)
    assert sd.x_over_l == 0.95 and sd.positive_mn == r.f_ib_mn
