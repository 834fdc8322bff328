"""UR I2 longitudinal strength: design vertical ice force at the bow F_IB (I2.13.2), the shear and
moment distributions along L (I2.13.3, I2.13.4). SI in and out (N, N m, N/m, kg, m, rad); the
formulas are evaluated in the rule's units (Delta [kt], K_h [MN/m], F [MN], M [MNm])."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from core.constants import DEG, KILOTONNE, MN
from core.errors import RuleInputError
from core.rules.checks import angle_open, finite, positive
from core.rules.class_factors import class_factors
from core.rules.data import RuleData, default_rule_data


# I2.13.3 / I2.13.4 distribution factors (x/L from the aft end of L)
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


def shear_distribution_factors(x_over_l: Any, *, data: RuleData | None = None) -> tuple[Any, Any]:
    """I2.13.3 shear distribution factors (C_f positive, C_f negative) [-] at x/L [-] from the AFT end.

    Piecewise linear (points in the toml): positive 0 up to 0.6L, 1.0 from 0.9L to the forward
    end; negative 0 at the aft end, -0.5 from 0.2L to 0.6L, 0 from 0.8L to the forward end.
    Float in -> floats out; array in -> arrays out.
    """
    dist = (data or default_rule_data()).block("distribution")
    x = _x_over_l(x_over_l)
    return _out(x_over_l, _interp(x, dist["shear_positive"])), _out(x_over_l, _interp(x, dist["shear_negative"]))


def moment_distribution_factor(x_over_l: Any, *, data: RuleData | None = None) -> Any:
    """I2.13.4 bending moment distribution factor C_m [-] at x/L [-] from the AFT end.

    Piecewise linear (points in the toml): 0 at the aft end, 1.0 from 0.5L to 0.7L,
    0.3 at 0.95L, 0 at the forward end.
    """
    dist = (data or default_rule_data()).block("distribution")
    return _out(x_over_l, _interp(_x_over_l(x_over_l), dist["moment"]))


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
    f_ib2_n: float  # F_IB,2 = 1.20 CF_F [MN] (flexural failure), here [N]
    f_ib_n: float  # F_IB = min(F_IB,1, F_IB,2) [N]
    governing: str  # 'F_IB,1' | 'F_IB,2'
    m_i_n_m: float  # peak design vertical ice bending moment (C_m = 1), hogging [N m]
    # intermediate terms, for a reviewer (additive)
    displacement_kg_given: float = math.nan  # Delta as given [kg]
    displacement_floor_applied: bool = False  # True when Delta < 10 kt was raised to 10 kt
    alpha_stem_rad: float | None = None  # wedge bow: alpha at the stem [rad]
    tan_alpha_stem: float | None = None  # wedge bow: tan(alpha_stem) [-]
    tan_gamma_stem: float = math.nan  # tan(gamma_stem) [-]
    sin_gamma_term: float = math.nan  # sin^0.2(gamma_stem) [-]
    ki_term: float = math.nan  # KI^0.15
    dk_term: float = math.nan  # (Delta K_h)^0.5, Delta [kt], K_h [MN/m]
    moment_sin_term: float = math.nan  # sin^-0.2(gamma_stem) [-]
    data: RuleData | None = field(default=None, repr=False, compare=False)  # the tables used (for the distributions)

    def shear_distribution(self, x_over_l: Any) -> ShearDistribution:
        """I2.13.3 F_I = C_f F_IB [N] at x/L from the aft end (positive and negative envelopes)."""
        pos, neg = shear_distribution_factors(x_over_l, data=self.data)
        return ShearDistribution(x_over_l=x_over_l, positive_n=pos * self.f_ib_n, negative_n=neg * self.f_ib_n)

    def moment_distribution(self, x_over_l: Any) -> Any:
        """I2.13.4 M_I = 0.1 C_m L sin^-0.2(gamma_stem) F_IB [N m] (hogging) at x/L from the aft end."""
        return moment_distribution_factor(x_over_l, data=self.data) * self.m_i_n_m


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
    data: RuleData | None = None,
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
    data            the rule tables (default: the bundled file)

    In the rule's units (Delta [kt], K_h [MN/m], F [MN], M [MNm]; converted here):
    F_IB,1 = 0.534 KI^0.15 sin^0.2(g) (Delta K_h)^0.5 CF_L (bow shape and crushing);
    F_IB,2 = 1.20 CF_F (flexural failure);  F_IB = min [MN]
    M_I = 0.1 L sin^-0.2(g) F_IB [MNm] (peak, C_m = 1; use ``.moment_distribution`` along L).
    """
    data = data or default_rule_data()
    k = data.block("longitudinal")
    cf = class_factors(polar_class, data=data)
    delta_given = positive("displacement_kg", displacement_kg)
    delta_min = k["delta_min_kt"] * KILOTONNE
    delta_kg = max(delta_given, delta_min)
    awp = positive("awp_m2", awp_m2)
    length = positive("length_m", length_m)
    gamma = angle_open("gamma_stem_rad", gamma_stem_rad)
    tan_g = math.tan(gamma)
    n = k["k_f_exp"]
    delta = delta_kg / KILOTONNE  # [kt], the rule's unit
    alpha = tan_a = None

    if bow_form == "wedge":
        if alpha_stem_rad is None:
            raise RuleInputError("alpha_stem_rad", "required for bow_form='wedge'")
        alpha = angle_open("alpha_stem_rad", alpha_stem_rad, hi_rad=k["wedge_alpha_max_deg"] * DEG)
        tan_a = math.tan(alpha)
        k_f = (tan_a / tan_g**2) ** n
    elif bow_form == "blunt":
        if e_b is None:
            raise RuleInputError("e_b", "required for bow_form='blunt'")
        eb = finite("e_b", e_b)
        if not 0.0 <= eb <= 1.0:
            raise RuleInputError("e_b", f"bow shape exponent must be in [0, 1], got {eb!r}")
        if breadth_m is None:
            raise RuleInputError("breadth_m", "required for bow_form='blunt'")
        if bow_length_m is None:
            raise RuleInputError("bow_length_m", "required for bow_form='blunt'")
        b = positive("breadth_m", breadth_m)
        l_b = positive("bow_length_m", bow_length_m)
        c = 1.0 / (2.0 * (l_b / b) ** eb)
        k_f = (2.0 * c * b ** (1.0 - eb) / (1.0 + eb)) ** n * tan_g ** (-n * (1.0 + eb))
    else:
        raise RuleInputError("bow_form", f"must be 'wedge' or 'blunt', got {bow_form!r}")

    k_h_n_m = k["k_h_coef"] * MN * awp  # [N/m]
    k_h = k_h_n_m / MN  # [MN/m], the rule's unit
    ki = k_f / k_h
    sin_g = math.sin(gamma)
    ki_term = ki ** k["f1_ki_exp"]
    sin_term = sin_g ** k["f1_sin_exp"]
    dk_term = (delta * k_h) ** k["f1_dk_exp"]
    f1 = k["f1_coef"] * ki_term * sin_term * dk_term * cf.cf_l
    f2 = k["f2_coef"] * cf.cf_f
    f_ib = min(f1, f2)
    m_sin = sin_g ** k["m_sin_exp"]
    m_i = k["m_coef"] * length * m_sin * f_ib
    return LongitudinalLoads(
        polar_class=cf.polar_class, bow_form=bow_form, displacement_kg_used=delta_kg, length_m=length,
        gamma_stem_rad=gamma, k_f=k_f, k_h_n_m=k_h_n_m, ki=ki, f_ib1_n=f1 * MN, f_ib2_n=f2 * MN,
        f_ib_n=f_ib * MN, governing="F_IB,1" if f1 <= f2 else "F_IB,2", m_i_n_m=m_i * MN,
        displacement_kg_given=delta_given, displacement_floor_applied=delta_given < delta_min,
        alpha_stem_rad=alpha, tan_alpha_stem=tan_a, tan_gamma_stem=tan_g, sin_gamma_term=sin_term,
        ki_term=ki_term, dk_term=dk_term, moment_sin_term=m_sin, data=data,
    )
