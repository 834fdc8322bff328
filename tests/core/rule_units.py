"""Rule-unit adapters for the UR I2 tests: core.rules is SI in and out (kg, rad -> N, Pa, N m); the
tests state their references in the rule's published units (kt, deg in; MN, MN/m, MPa, MNm out).
These wrappers convert the inputs to SI and view the SI results in the rule's units."""

from __future__ import annotations

import math

from core.constants import KILOTONNE, MN, MPA
from core.rules import iacs_ur_i2 as ur

# ---------------------------------------------------------------------------------------
# rule-unit adapters around the SI core (inputs: kt, deg -> kg, rad; results viewed in MN, kt, deg)
# ---------------------------------------------------------------------------------------
#: rule-unit argument name -> (SI argument name, factor to SI); non-numbers pass unchanged
_TO_SI = {
    "delta_kt": ("displacement_kg", KILOTONNE), "displacement_kt": ("displacement_kg", KILOTONNE),
    "gamma_stem_deg": ("gamma_stem_rad", None), "alpha_stem_deg": ("alpha_stem_rad", None),
    "waterline_angle_deg": ("waterline_angle_rad", None), "beta_prime_deg": ("beta_prime_rad", None),
    "frame_angle_deg": ("frame_angle_rad", None), "buttock_angle_deg": ("buttock_angle_rad", None),
}
#: the SI field a RuleInputError names for a rule-unit argument
SI_FIELD = {k: v[0] for k, v in _TO_SI.items()}


def _si_kwargs(kw: dict) -> dict:
    out = {}
    for k, v in kw.items():
        name, factor = _TO_SI.get(k, (k, 1.0))
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            v = math.radians(v) if factor is None else v * factor
        out[name] = v
    return out


class _RuleUnits:
    """Read-only view of an SI result of core.rules in the rule's units (MN, MN/m, MPa, MNm, kt, deg)."""

    __slots__ = ("si",)
    _VIEW = {
        "force_mn": ("force_n", MN), "line_load_mn_m": ("line_load_n_m", MN), "pressure_mpa": ("pressure_pa", MPA),
        "displacement_kt_used": ("displacement_kg_used", KILOTONNE), "delta_kt_used": ("displacement_kg_used", KILOTONNE),
        "k_h_mn_m": ("k_h_n_m", MN), "f_ib1_mn": ("f_ib1_n", MN), "f_ib2_mn": ("f_ib2_n", MN), "f_ib_mn": ("f_ib_n", MN),
        "m_i_mnm": ("m_i_n_m", MN), "positive_mn": ("positive_n", MN), "negative_mn": ("negative_n", MN),
    }

    def __init__(self, si):
        object.__setattr__(self, "si", si)

    def __setattr__(self, name, value):
        raise AttributeError(f"{name}: read-only")

    def __getattr__(self, name):
        if name in _RuleUnits._VIEW:
            si_name, factor = _RuleUnits._VIEW[name]
            return getattr(self.si, si_name) / factor
        if name == "gamma_stem_deg":
            return math.degrees(self.si.gamma_stem_rad)
        return getattr(self.si, name)

    def shear_distribution(self, x_over_l):
        return _RuleUnits(self.si.shear_distribution(x_over_l))

    def moment_distribution(self, x_over_l):
        return self.si.moment_distribution(x_over_l) / MN


def longitudinal_loads(polar_class, **kw):
    return _RuleUnits(ur.longitudinal_loads(polar_class, **_si_kwargs(kw)))


def bow_area_loads(polar_class, **kw):
    return _RuleUnits(ur.bow_area_loads(polar_class, **_si_kwargs(kw)))


def normal_frame_angle_deg(**kw):
    return math.degrees(ur.normal_frame_angle_rad(**_si_kwargs(kw)))


def displacement_factor(polar_class, displacement_kt):
    """I2.3.3 DF of a displacement in kt (the core takes kg)."""
    return ur.displacement_factor(polar_class, displacement_kt * KILOTONNE)
