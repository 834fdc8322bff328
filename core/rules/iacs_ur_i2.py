"""IACS UR I2 (Polar Class) design ice loads: bow-area glancing impact and longitudinal strength.

UNITS. SI in and out, like the rest of ``core``: force [N], line load [N/m], pressure [Pa],
moment [N m], stiffness [N/m], length [m], area [m^2], mass (displacement) [kg], angles [rad].
Every argument and result name carries its unit (``displacement_kg``, ``force_n``,
``gamma_stem_rad``...). The UR I2 formulas themselves are dimensional in the rule's published
units (F [MN] from D [kt], fa1 with angles as numbers in degrees, K_h [MN/m], ...); the data file
keeps those units. The conversion happens here only: the data file's dimensional limits are
converted to SI on load (``_SI``), and each formula converts its SI inputs to the published units
on entry and its results to SI on exit, with the factors of ``core.constants`` (1 kt = 1000 t =
1e6 kg, 1 MN = 1e6 N, 1 MPa = 1e6 Pa, 1 deg = pi/180 rad). ``ki`` (KI = K_f / K_h) and ``k_f``
stay in the rule's units (their dimensions depend on the bow form); they are documented as such.

DATA. Every coefficient, class factor and distribution comes from ``core/data/iacs_ur_i2.toml``,
which records the rule revision, the source and a confidence note for each block. The values
were collected from secondary sources and are NOT verified against the official IACS text
(``RULE_VERIFIED``); ``RULE_REVISION`` is the revision string the report page should quote.

Paragraph numbers (I2.x) follow UR I2 Rev.1 (2007) .. Rev.3 (2016).

Geometry (UR I2 Fig. I2.1; angles at the upper ice waterline, UIWL):
    alpha  waterline angle: between the waterline tangent and the centreline [deg]
    beta   frame angle: between the frame tangent (transverse section) and the vertical [deg]
    beta'  normal frame angle: beta measured in the plane normal to the waterline [deg]
    gamma  buttock angle: between the buttock tangent and the horizontal [deg]
    tan(beta) = tan(alpha) / tan(gamma),   tan(beta') = tan(beta) cos(alpha) = sin(alpha) / tan(gamma)
    gamma_stem / alpha_stem are gamma / alpha measured at the stem (centreline) at the UIWL.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from importlib import resources
from typing import Any, Literal

import numpy as np

from core.constants import DEG, KILOTONNE, MN, MPA
from core.errors import RuleInputError

__all__ = [
    "RULE_REVISION",
    "RULE_SOURCE",
    "RULE_VERIFIED",
    "POLAR_CLASSES",
    "RuleInputError",
    "ClassFactors",
    "LongitudinalLoads",
    "ShearDistribution",
    "BowAreaLoads",
    "rule_data",
    "class_factors",
    "longitudinal_loads",
    "bow_area_loads",
    "normal_frame_angle_rad",
    "displacement_factor",
    "shear_distribution_factors",
    "moment_distribution_factor",
]


# --------------------------------------------------------------------------------------
# data file
# --------------------------------------------------------------------------------------
def _load_data() -> dict[str, Any]:
    text = resources.files("core").joinpath("data", "iacs_ur_i2.toml").read_text(encoding="utf-8")
    return tomllib.loads(text)


_DATA: dict[str, Any] = _load_data()

RULE_REVISION: str = _DATA["rule"]["revision"]
"""Rule revision the tabulated values follow, e.g. for the report page."""
RULE_SOURCE: str = _DATA["rule"]["source"]
RULE_VERIFIED: bool = bool(_DATA["rule"].get("verified", False))

POLAR_CLASSES: tuple[str, ...] = tuple(
    k for k in _DATA["class_factors"] if isinstance(_DATA["class_factors"][k], dict)
)

_BOW = _DATA["bow_area"]
_LON = _DATA["longitudinal"]
_DF = _DATA["displacement_factor"]
_DIST = _DATA["distribution"]

# the data file's dimensional limits in SI (converted once, on load)
_SI = {
    "bow_d_min_kg": float(_BOW["d_min_kt"]) * KILOTONNE,  # I2.3.2.1: D not less than 5 kt
    "lon_delta_min_kg": float(_LON["delta_min_kt"]) * KILOTONNE,  # I2.13.2: Delta not less than 10 kt
    "wedge_alpha_max_rad": float(_LON["wedge_alpha_max_deg"]) * DEG,
    "k_h_coef_n_m3": float(_LON["k_h_coef"]) * MN,  # K_h = 0.01 Awp [MN/m] -> [N/m per m^2]
}


def rule_data() -> dict[str, Any]:
    """A fresh (deep) copy of the parsed data file (the rule's published units, Table I2.1 and I2.3-I2.13), for reports."""
    return _load_data()


# --------------------------------------------------------------------------------------
# errors and validation
# --------------------------------------------------------------------------------------
def _finite(field: str, value: Any) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise RuleInputError(field, f"must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise RuleInputError(field, f"must be finite, got {value!r}")
    return v


def _positive(field: str, value: Any) -> float:
    v = _finite(field, value)
    if v <= 0.0:
        raise RuleInputError(field, f"must be > 0, got {v!r}")
    return v


def _angle_open(field: str, value: Any, hi_rad: float = 0.5 * math.pi, hi_inclusive: bool = False) -> float:
    """An angle [rad] in (0, hi_rad) (or (0, hi_rad]); messages quote degrees."""
    v = _finite(field, value)
    ok = 0.0 < v <= hi_rad if hi_inclusive else 0.0 < v < hi_rad
    if not ok:
        bracket = "]" if hi_inclusive else ")"
        raise RuleInputError(field, f"must be in (0, {round(hi_rad / DEG, 10):g}{bracket} deg, got {round(v / DEG, 10)!r} deg")
    return v


# --------------------------------------------------------------------------------------
# Table I2.1 class factors
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ClassFactors:
    """UR I2 Table I2.1 class factors for one Polar Class."""

    polar_class: str
    cf_c: float  # crushing failure class factor [-]
    cf_f: float  # flexural failure class factor [-]
    cf_d: float  # load patch dimensions class factor [-]
    cf_dis_kg: float  # displacement class factor CF_DIS [kg] (published in kt)
    cf_l: float  # longitudinal strength class factor [-]


def class_factors(polar_class: str) -> ClassFactors:
    """Table I2.1 class factors for ``polar_class`` ('PC1'..'PC7', case/space-insensitive) [-, CF_DIS in kg]."""
    if not isinstance(polar_class, str):
        raise RuleInputError("polar_class", f"must be a string 'PC1'..'PC7', got {polar_class!r}")
    key = polar_class.strip().upper().replace(" ", "")
    if key not in POLAR_CLASSES:
        raise RuleInputError(
            "polar_class", f"must be one of {', '.join(POLAR_CLASSES)}, got {polar_class!r}"
        )
    row = _DATA["class_factors"][key]
    return ClassFactors(
        polar_class=key,
        cf_c=float(row["cf_c"]),
        cf_f=float(row["cf_f"]),
        cf_d=float(row["cf_d"]),
        cf_dis_kg=float(row["cf_dis"]) * KILOTONNE,
        cf_l=float(row["cf_l"]),
    )


# --------------------------------------------------------------------------------------
# geometry helper (Fig. I2.1)
# --------------------------------------------------------------------------------------
def normal_frame_angle_rad(
    *,
    waterline_angle_rad: float,
    frame_angle_rad: float | None = None,
    buttock_angle_rad: float | None = None,
) -> float:
    """Normal frame angle beta' [rad] (UR I2 Fig. I2.1), from alpha and exactly one of beta, gamma [rad].

    tan(beta') = tan(beta) cos(alpha)            (frame angle beta given)
    tan(beta') = sin(alpha) / tan(gamma)         (buttock angle gamma given; tan(beta) = tan(alpha)/tan(gamma))

    alpha in (0, pi/2], beta in (0, pi/2], gamma in (0, pi/2) [rad].
    beta = pi/2 (horizontal frame) gives beta' = pi/2.
    """
    if (frame_angle_rad is None) == (buttock_angle_rad is None):
        raise RuleInputError(
            "frame_angle_rad", "give exactly one of frame_angle_rad or buttock_angle_rad"
        )
    a = _angle_open("waterline_angle_rad", waterline_angle_rad, hi_inclusive=True)
    if frame_angle_rad is not None:
        b = _angle_open("frame_angle_rad", frame_angle_rad, hi_inclusive=True)
        if b == 0.5 * math.pi:
            return 0.5 * math.pi
        return math.atan2(math.sin(b) * math.cos(a), math.cos(b))
    g = _angle_open("buttock_angle_rad", buttock_angle_rad)
    # tan(beta') = sin(alpha) cos(gamma) / sin(gamma)
    return math.atan2(math.sin(a) * math.cos(g), math.sin(g))


# --------------------------------------------------------------------------------------
# I2.3.3 displacement factor (helper; non-bow force F_NonBow = 0.36 CF_C DF)
# --------------------------------------------------------------------------------------
def displacement_factor(polar_class: str, displacement_kg: float) -> float:
    """I2.3.3 ship displacement factor DF [-] of the displacement D [kg] (the formula takes D in kt).

    DF = D^0.64 for D <= CF_DIS, else CF_DIS^0.64 + 0.10 (D - CF_DIS)   (D, CF_DIS in kt).
    Not used by :func:`bow_area_loads` (I2.3.2.1 uses D^0.64); see the toml confidence note.
    """
    cf = class_factors(polar_class)
    d = _positive("displacement_kg", displacement_kg) / KILOTONNE  # [kt]
    cf_dis = cf.cf_dis_kg / KILOTONNE  # [kt]
    e, s = float(_DF["exponent"]), float(_DF["slope"])
    if d <= cf_dis:
        return d**e
    return cf_dis**e + s * (d - cf_dis)


# --------------------------------------------------------------------------------------
# I2.3.2.1 / I2.3.4 bow area glancing impact
# --------------------------------------------------------------------------------------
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


def bow_area_loads(
    polar_class: str,
    *,
    displacement_kg: float,
    length_m: float,
    x_from_fp_m: float,
    waterline_angle_rad: float,
    beta_prime_rad: float,
) -> BowAreaLoads:
    """I2.3.2.1 bow-area glancing impact load at a hull point and its I2.3.4 load patch [SI].

    polar_class          'PC1'..'PC7'
    displacement_kg      ship displacement D [kg] (taken not less than 5 kt)
    length_m             ship length L [m] (UR S2 length; L_UI from Rev.4)
    x_from_fp_m          distance x of the station FROM THE FORWARD PERPENDICULAR [m], 0 <= x <= L
    waterline_angle_rad  waterline angle alpha at the point [rad], (0, pi/2]
    beta_prime_rad       normal frame angle beta' at the point [rad], (0, pi/2]
                         (see :func:`normal_frame_angle_rad`)

    In the rule's units (D [kt], F [MN], Q [MN/m], P [MPa]; converted here):
    fa1 = (0.097 - 0.68 (x/L - 0.15)^2) alpha / sqrt(beta')   -- alpha, beta' as numbers in DEGREES
    fa2 = 1.2 CF_F / (sin(beta') CF_C D^0.64);  fa3 = 0.6;  fa = min(fa1, fa2, fa3)
    F = fa CF_C D^0.64 [MN];  AR = max(7.46 sin(beta'), 1.3)
    Q = F^0.61 CF_D / AR^0.35 [MN/m];  P = F^0.22 CF_D^2 AR^0.3 [MPa];  w = F/Q, b = Q/P [m]

    Raises RuleInputError when fa1 <= 0 (x/L too far from 0.15; field 'x_from_fp_m').
    """
    cf = class_factors(polar_class)
    d_kg = max(_positive("displacement_kg", displacement_kg), _SI["bow_d_min_kg"])
    length = _positive("length_m", length_m)
    x = _finite("x_from_fp_m", x_from_fp_m)
    if not 0.0 <= x <= length:
        raise RuleInputError("x_from_fp_m", f"must be in [0, L={length:g}] m, got {x!r}")
    alpha_rad = _angle_open("waterline_angle_rad", waterline_angle_rad, hi_inclusive=True)
    beta_p_rad = _angle_open("beta_prime_rad", beta_prime_rad, hi_inclusive=True)
    # to the rule's units
    d = d_kg / KILOTONNE  # [kt]
    alpha, beta_p = alpha_rad / DEG, beta_p_rad / DEG  # [deg], as numbers in fa1

    sin_bp = math.sin(beta_p_rad)
    d_term = d ** float(_BOW["d_exponent"])

    # I2.3.2.1 shape coefficient; angles enter fa1 as degrees (numbers), not radians.
    x_term = float(_BOW["fa1_const"]) - float(_BOW["fa1_quad"]) * (
        x / length - float(_BOW["fa1_x_ref"])
    ) ** 2
    if x_term <= 0.0:
        raise RuleInputError(
            "x_from_fp_m",
            f"fa1 = (0.097 - 0.68 (x/L - 0.15)^2) alpha/sqrt(beta') is not positive at x/L = {x / length:.4g}"
            " (outside the bow area formula's range)",
        )
    fa1 = x_term * alpha / math.sqrt(beta_p)
    fa2 = float(_BOW["fa2_coef"]) * cf.cf_f / (sin_bp * cf.cf_c * d_term)
    fa3 = float(_BOW["fa3"])
    candidates = {"fa1": fa1, "fa2": fa2, "fa3": fa3}
    governing = min(candidates, key=candidates.__getitem__)
    fa = candidates[governing]

    force = fa * cf.cf_c * d_term  # [MN]
    ar_raw = float(_BOW["ar_coef"]) * sin_bp
    ar_min = float(_BOW["ar_min"])
    ar = max(ar_raw, ar_min)
    q = force ** float(_BOW["q_f_exp"]) * cf.cf_d / ar ** float(_BOW["q_ar_exp"])  # [MN/m]
    p = (
        force ** float(_BOW["p_f_exp"])
        * cf.cf_d ** float(_BOW["p_cfd_exp"])
        * ar ** float(_BOW["p_ar_exp"])
    )  # [MPa]
    return BowAreaLoads(
        polar_class=cf.polar_class,
        displacement_kg_used=d_kg,
        fa1=fa1,
        fa2=fa2,
        fa3=fa3,
        fa=fa,
        governing=governing,
        force_n=force * MN,
        ar=ar,
        ar_floor_applied=ar_raw < ar_min,
        line_load_n_m=q * MN,
        pressure_pa=p * MPA,
        patch_width_m=force / q,  # I2.3.4 w = F/Q [m]
        patch_height_m=q / p,  # I2.3.4 b = Q/P [m]
    )


# --------------------------------------------------------------------------------------
# I2.13.3 / I2.13.4 distribution factors (x/L from the aft end of L)
# --------------------------------------------------------------------------------------
def _x_over_l(x_over_l: Any) -> np.ndarray:
    try:
        x = np.asarray(x_over_l, dtype=float)
    except (TypeError, ValueError):
        raise RuleInputError("x_over_l", f"must be numeric, got {x_over_l!r}") from None
    if not np.all(np.isfinite(x)) or np.any(x < 0.0) or np.any(x > 1.0):
        raise RuleInputError("x_over_l", "must be finite and within [0, 1] (0 = aft end of L)")
    return x


def _interp(x: np.ndarray, block: dict[str, Any]) -> np.ndarray:
    return np.interp(x, np.asarray(block["x_over_l"], float), np.asarray(block["factor"], float))


def _out(x_in: Any, y: np.ndarray) -> float | np.ndarray:
    return float(y) if np.ndim(x_in) == 0 else y


def shear_distribution_factors(x_over_l: Any) -> tuple[Any, Any]:
    """I2.13.3 shear distribution factors (C_f positive, C_f negative) [-] at x/L [-] from the AFT end.

    Piecewise linear (points in the toml): positive 0 up to 0.6L, 1.0 from 0.9L to the forward
    end; negative 0 at the aft end, -0.5 from 0.2L to 0.6L, 0 from 0.8L to the forward end.
    Float in -> floats out; array in -> arrays out.
    """
    x = _x_over_l(x_over_l)
    pos = _interp(x, _DIST["shear_positive"])
    neg = _interp(x, _DIST["shear_negative"])
    return _out(x_over_l, pos), _out(x_over_l, neg)


def moment_distribution_factor(x_over_l: Any) -> Any:
    """I2.13.4 bending moment distribution factor C_m [-] at x/L [-] from the AFT end.

    Piecewise linear (points in the toml): 0 at the aft end, 1.0 from 0.5L to 0.7L,
    0.3 at 0.95L, 0 at the forward end.
    """
    x = _x_over_l(x_over_l)
    return _out(x_over_l, _interp(x, _DIST["moment"]))


# --------------------------------------------------------------------------------------
# I2.13 longitudinal strength
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ShearDistribution:
    """I2.13.3 design vertical ice shear force envelope F_I = C_f F_IB [N] along x/L (from aft)."""

    x_over_l: Any  # float or ndarray [-]
    positive_n: Any  # C_f(+) F_IB [N]
    negative_n: Any  # C_f(-) F_IB [N] (<= 0)


@dataclass(frozen=True)
class LongitudinalLoads:
    """I2.13 design vertical ice force at the bow and the resulting hull girder loads."""

    polar_class: str
    bow_form: str  # 'wedge' | 'blunt'
    displacement_kg_used: float  # Delta after the I2.13.2 lower limit (10 kt) [kg]
    length_m: float  # ship length L [m]
    gamma_stem_rad: float  # stem angle [rad]
    k_f: float  # shape parameter K_f (I2.13.2), rule units
    k_h_n_m: float  # K_h = 0.01 Awp [MN/m], here [N/m]
    ki: float  # indentation parameter KI = K_f/K_h, rule units (K_h in MN/m)
    f_ib1_n: float  # F_IB,1 [N]
    f_ib2_n: float  # F_IB,2 = 1.20 CF_F [MN], here [N]
    f_ib_n: float  # F_IB = min(F_IB,1, F_IB,2) [N]
    governing: str  # 'F_IB,1' | 'F_IB,2'
    m_i_n_m: float  # peak design vertical ice bending moment (C_m = 1), hogging [N m]

    def shear_distribution(self, x_over_l: Any) -> ShearDistribution:
        """I2.13.3 F_I = C_f F_IB [N] at x/L from the aft end (positive and negative envelopes)."""
        pos, neg = shear_distribution_factors(x_over_l)
        return ShearDistribution(
            x_over_l=x_over_l,
            positive_n=pos * self.f_ib_n,
            negative_n=neg * self.f_ib_n,
        )

    def moment_distribution(self, x_over_l: Any) -> Any:
        """I2.13.4 M_I = 0.1 C_m L sin^-0.2(gamma_stem) F_IB [N m] (hogging) at x/L from the aft end."""
        return moment_distribution_factor(x_over_l) * self.m_i_n_m


def longitudinal_loads(
    polar_class: str,
    *,
    displacement_kg: float,
    awp_m2: float,
    length_m: float,
    gamma_stem_rad: float,
    alpha_stem_rad: float | None = None,
    bow_form: Literal["wedge", "blunt"] = "wedge",
    e_b: float | None = None,
    breadth_m: float | None = None,
    bow_length_m: float | None = None,
) -> LongitudinalLoads:
    """I2.13.2 design vertical ice force at the bow F_IB and I2.13.4 design moment M_I [SI].

    polar_class     'PC1'..'PC7'
    displacement_kg displacement Delta [kg] (taken not less than 10 kt)
    awp_m2          waterplane area Awp [m^2]  -> K_h = 0.01 Awp [MN/m]
    length_m        ship length L [m]
    gamma_stem_rad  stem angle (buttock angle at the stem, UIWL) [rad], (0, pi/2)
    bow_form        'wedge': needs alpha_stem_rad in (0, 80 deg); K_f = (tan a / tan^2 g)^0.9
                    'blunt': needs e_b in [0, 1], breadth_m B and bow_length_m L_B of the waterline
                    y = (B/2) (x/L_B)^e_b;  K_f = (2 C B^(1-e_b)/(1+e_b))^0.9 tan(g)^(-0.9(1+e_b)),
                    C = 1/(2 (L_B/B)^e_b).  At e_b = 1 this equals the wedge K_f with
                    tan(alpha_stem) = B/(2 L_B) (half-entrance angle of that waterline).

    In the rule's units (Delta [kt], K_h [MN/m], F [MN], M [MNm]; converted here):
    F_IB,1 = 0.534 KI^0.15 sin^0.2(g) (Delta K_h)^0.5 CF_L;  F_IB,2 = 1.20 CF_F;  F_IB = min [MN]
    M_I = 0.1 L sin^-0.2(g) F_IB [MNm] (peak, C_m = 1; use ``.moment_distribution`` along L).
    """
    cf = class_factors(polar_class)
    delta_kg = max(_positive("displacement_kg", displacement_kg), _SI["lon_delta_min_kg"])
    awp = _positive("awp_m2", awp_m2)
    length = _positive("length_m", length_m)
    gamma = _angle_open("gamma_stem_rad", gamma_stem_rad)
    tan_g = math.tan(gamma)
    n = float(_LON["k_f_exp"])
    delta = delta_kg / KILOTONNE  # [kt], the rule's unit

    if bow_form == "wedge":
        if alpha_stem_rad is None:
            raise RuleInputError("alpha_stem_rad", "required for bow_form='wedge'")
        alpha = _angle_open("alpha_stem_rad", alpha_stem_rad, hi_rad=_SI["wedge_alpha_max_rad"])
        k_f = (math.tan(alpha) / tan_g**2) ** n
    elif bow_form == "blunt":
        if e_b is None:
            raise RuleInputError("e_b", "required for bow_form='blunt'")
        eb = _finite("e_b", e_b)
        if not 0.0 <= eb <= 1.0:
            raise RuleInputError("e_b", f"bow shape exponent must be in [0, 1], got {eb!r}")
        if breadth_m is None:
            raise RuleInputError("breadth_m", "required for bow_form='blunt'")
        if bow_length_m is None:
            raise RuleInputError("bow_length_m", "required for bow_form='blunt'")
        b = _positive("breadth_m", breadth_m)
        l_b = _positive("bow_length_m", bow_length_m)
        c = 1.0 / (2.0 * (l_b / b) ** eb)
        k_f = (2.0 * c * b ** (1.0 - eb) / (1.0 + eb)) ** n * tan_g ** (-n * (1.0 + eb))
    else:
        raise RuleInputError("bow_form", f"must be 'wedge' or 'blunt', got {bow_form!r}")

    k_h_n_m = _SI["k_h_coef_n_m3"] * awp  # [N/m]
    k_h = k_h_n_m / MN  # [MN/m], the rule's unit
    ki = k_f / k_h
    sin_g = math.sin(gamma)
    f1 = (
        float(_LON["f1_coef"])
        * ki ** float(_LON["f1_ki_exp"])
        * sin_g ** float(_LON["f1_sin_exp"])
        * (delta * k_h) ** float(_LON["f1_dk_exp"])
        * cf.cf_l
    )
    f2 = float(_LON["f2_coef"]) * cf.cf_f
    f_ib = min(f1, f2)
    m_i = float(_LON["m_coef"]) * length * sin_g ** float(_LON["m_sin_exp"]) * f_ib
    return LongitudinalLoads(
        polar_class=cf.polar_class,
        bow_form=bow_form,
        displacement_kg_used=delta_kg,
        length_m=length,
        gamma_stem_rad=gamma,
        k_f=k_f,
        k_h_n_m=k_h_n_m,
        ki=ki,
        f_ib1_n=f1 * MN,
        f_ib2_n=f2 * MN,
        f_ib_n=f_ib * MN,
        governing="F_IB,1" if f1 <= f2 else "F_IB,2",
        m_i_n_m=m_i * MN,
    )
