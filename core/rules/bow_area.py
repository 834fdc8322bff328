"""UR I2 bow-area glancing impact (I2.3.2.1), its design load patch (I2.3.4) and the bow sub-regions.

SI in and out (force [N], line load [N/m], pressure [Pa], length [m], mass [kg], angles [rad]); the
formulas are evaluated in the rule's published units (D [kt], F [MN], angles as degrees in fa1).

Geometry (angles at the upper ice waterline, UIWL):
    alpha  waterline angle: between the waterline tangent and the centreline
    beta   frame angle: between the frame tangent (transverse section) and the vertical
    beta'  normal frame angle: beta measured in the plane normal to the waterline
    gamma  buttock angle: between the buttock tangent and the horizontal
    tan(beta) = tan(alpha) / tan(gamma),   tan(beta') = tan(beta) cos(alpha) = sin(alpha) / tan(gamma)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from core.constants import DEG, KILOTONNE, MN, MPA
from core.errors import RuleInputError
from core.rules.checks import angle_open, finite, positive
from core.rules.class_factors import class_factors
from core.rules.data import RuleData, default_rule_data


def normal_frame_angle_rad(
    *,
    waterline_angle_rad: float,
    frame_angle_rad: float | None = None,
    buttock_angle_rad: float | None = None,
) -> float:
    """Normal frame angle beta' [rad], from alpha and exactly one of beta, gamma [rad].

    tan(beta') = tan(beta) cos(alpha)            (frame angle beta given)
    tan(beta') = sin(alpha) / tan(gamma)         (buttock angle gamma given; tan(beta) = tan(alpha)/tan(gamma))

    alpha in (0, pi/2], beta in (0, pi/2], gamma in (0, pi/2) [rad].
    beta = pi/2 (horizontal frame) gives beta' = pi/2.
    """
    if (frame_angle_rad is None) == (buttock_angle_rad is None):
        raise RuleInputError("frame_angle_rad", "give exactly one of frame_angle_rad or buttock_angle_rad")
    a = angle_open("waterline_angle_rad", waterline_angle_rad, hi_inclusive=True)
    if frame_angle_rad is not None:
        b = angle_open("frame_angle_rad", frame_angle_rad, hi_inclusive=True)
        if b == 0.5 * math.pi:
            return 0.5 * math.pi
        return math.atan2(math.sin(b) * math.cos(a), math.cos(b))
    g = angle_open("buttock_angle_rad", buttock_angle_rad)
    return math.atan2(math.sin(a) * math.cos(g), math.sin(g))  # tan(beta') = sin(alpha) cos(gamma) / sin(gamma)


@dataclass(frozen=True)
class BowAreaLoads:
    """I2.3.2.1 bow-area glancing impact load and I2.3.4 design load patch at one hull point."""

    polar_class: str
    displacement_kg_used: float  # D after the I2.3.2.1 lower limit (5 kt) [kg]
    fa1: float  # shape coefficient, x/L and angle term [-]
    fa2: float  # shape coefficient, flexural limit [-]
    fa3: float  # shape coefficient, cap [-]
    fa: float  # min(fa1, fa2, fa3) [-]
    governing: str  # 'fa1' | 'fa2' | 'fa3'
    force_n: float  # F [N]
    ar: float  # load patch aspect ratio AR (after the 1.3 floor) [-]
    ar_floor_applied: bool  # True when 7.46 sin(beta') < 1.3
    line_load_n_m: float  # Q [N/m]
    pressure_pa: float  # P [Pa]
    patch_width_m: float  # w = F/Q [m]
    patch_height_m: float  # b = Q/P [m]
    # intermediate terms, for a reviewer (additive)
    displacement_kg_given: float = math.nan  # D as given [kg]
    displacement_floor_applied: bool = False  # True when D < 5 kt was raised to 5 kt
    x_from_fp_m: float = math.nan  # x of the point from the FP [m]
    x_over_l: float = math.nan  # x/L [-]
    x_term: float = math.nan  # 0.097 - 0.68 (x/L - 0.15)^2 [-]
    alpha_deg: float = math.nan  # alpha as the number of degrees entering fa1
    beta_prime_deg: float = math.nan  # beta' as the number of degrees entering fa1
    sin_beta_prime: float = math.nan  # sin(beta') [-]
    d_term: float = math.nan  # D^0.64 (D in kt)
    ar_raw: float = math.nan  # 7.46 sin(beta') before the floor [-]


def bow_area_loads(
    polar_class: str,
    *,
    displacement_kg: float,
    length_m: float,
    x_from_fp_m: float,
    waterline_angle_rad: float,
    beta_prime_rad: float,
    data: RuleData | None = None,
) -> BowAreaLoads:
    """I2.3.2.1 bow-area glancing impact load at a hull point and its I2.3.4 load patch [SI].

    polar_class          'PC1'..'PC7'
    displacement_kg      ship displacement D [kg] (taken not less than 5 kt)
    length_m             ship length L [m] (UR S2 length; L_UI from Rev.4)
    x_from_fp_m          distance x of the station FROM THE FORWARD PERPENDICULAR [m], 0 <= x <= L
    waterline_angle_rad  waterline angle alpha at the point [rad], (0, pi/2]
    beta_prime_rad       normal frame angle beta' at the point [rad], (0, pi/2] (:func:`normal_frame_angle_rad`)
    data                 the rule tables (default: the bundled file)

    In the rule's units (D [kt], F [MN], Q [MN/m], P [MPa]; converted here):
    fa1 = (0.097 - 0.68 (x/L - 0.15)^2) alpha / sqrt(beta')   -- alpha, beta' as numbers in DEGREES
    fa2 = 1.2 CF_F / (sin(beta') CF_C D^0.64);  fa3 = 0.6;  fa = min(fa1, fa2, fa3)
    F = fa CF_C D^0.64 [MN];  AR = max(7.46 sin(beta'), 1.3)
    Q = F^0.61 CF_D / AR^0.35 [MN/m];  P = F^0.22 CF_D^2 AR^0.3 [MPa];  w = F/Q, b = Q/P [m]

    Raises RuleInputError when fa1 <= 0 (x/L too far from 0.15; field 'x_from_fp_m').
    """
    data = data or default_rule_data()
    k = data.block("bow_area")
    cf = class_factors(polar_class, data=data)
    d_given = positive("displacement_kg", displacement_kg)
    d_min = k["d_min_kt"] * KILOTONNE
    d_kg = max(d_given, d_min)
    length = positive("length_m", length_m)
    x = finite("x_from_fp_m", x_from_fp_m)
    if not 0.0 <= x <= length:
        raise RuleInputError("x_from_fp_m", f"must be in [0, L={length:g}] m, got {x!r}")
    alpha_rad = angle_open("waterline_angle_rad", waterline_angle_rad, hi_inclusive=True)
    beta_p_rad = angle_open("beta_prime_rad", beta_prime_rad, hi_inclusive=True)
    d = d_kg / KILOTONNE  # [kt]
    alpha, beta_p = alpha_rad / DEG, beta_p_rad / DEG  # [deg], as numbers in fa1

    sin_bp = math.sin(beta_p_rad)
    d_term = d ** k["d_exponent"]
    x_term = k["fa1_const"] - k["fa1_quad"] * (x / length - k["fa1_x_ref"]) ** 2
    if x_term <= 0.0:
        raise RuleInputError(
            "x_from_fp_m",
            f"fa1 = (0.097 - 0.68 (x/L - 0.15)^2) alpha/sqrt(beta') is not positive at x/L = {x / length:.4g}"
            " (outside the bow area formula's range)",
        )
    fa1 = x_term * alpha / math.sqrt(beta_p)
    fa2 = k["fa2_coef"] * cf.cf_f / (sin_bp * cf.cf_c * d_term)
    fa3 = k["fa3"]
    candidates = {"fa1": fa1, "fa2": fa2, "fa3": fa3}
    governing = min(candidates, key=candidates.__getitem__)
    fa = candidates[governing]

    force = fa * cf.cf_c * d_term  # [MN]
    ar_raw = k["ar_coef"] * sin_bp
    ar = max(ar_raw, k["ar_min"])
    q = force ** k["q_f_exp"] * cf.cf_d / ar ** k["q_ar_exp"]  # [MN/m]
    p = force ** k["p_f_exp"] * cf.cf_d ** k["p_cfd_exp"] * ar ** k["p_ar_exp"]  # [MPa]
    return BowAreaLoads(
        polar_class=cf.polar_class, displacement_kg_used=d_kg, fa1=fa1, fa2=fa2, fa3=fa3, fa=fa,
        governing=governing, force_n=force * MN, ar=ar, ar_floor_applied=ar_raw < k["ar_min"],
        line_load_n_m=q * MN, pressure_pa=p * MPA,
        patch_width_m=force / q,  # w = F/Q [m]
        patch_height_m=q / p,  # b = Q/P [m]
        displacement_kg_given=d_given, displacement_floor_applied=d_given < d_min,
        x_from_fp_m=x, x_over_l=x / length, x_term=x_term, alpha_deg=alpha, beta_prime_deg=beta_p,
        sin_beta_prime=sin_bp, d_term=d_term, ar_raw=ar_raw,
    )


def bow_region_length_m(length_m: float, parallel_start_m: float, *, data: RuleData | None = None) -> float:
    """Length of the bow area aft of the FP [m]: where the waterline reaches the full breadth plus
    ``bow_region.aft_margin_l`` L (hull area extents), not more than L."""
    data = data or default_rule_data()
    length = positive("length_m", length_m)
    start = positive("parallel_start_m", parallel_start_m)
    return min(start + data.num("bow_region", "aft_margin_l") * length, length)


def bow_sub_region_positions_m(bow_length_m: float, *, data: RuleData | None = None) -> list[float]:
    """x from the FP [m] of the stem (0) and of the mid-length of each of the ``bow_region.sub_regions``
    equal sub-regions of a bow area ``bow_length_m`` long (I2.3.2.1), increasing."""
    data = data or default_rule_data()
    lb = positive("bow_length_m", bow_length_m)
    n = int(data.block("bow_region")["sub_regions"])
    return [0.0] + [(i + 0.5) * lb / n for i in range(n)]
