"""UR I2 Table I2.1 class factors and the I2.3.3 displacement factor DF (SI: CF_DIS in kg)."""

from __future__ import annotations

from dataclasses import dataclass

from core.constants import KILOTONNE
from core.errors import RuleInputError
from core.rules.checks import positive
from core.rules.data import POLAR_CLASS_KEYS, RuleData, default_rule_data

POLAR_CLASSES: tuple[str, ...] = POLAR_CLASS_KEYS


@dataclass(frozen=True)
class ClassFactors:
    """UR I2 Table I2.1 class factors for one Polar Class."""

    polar_class: str
    cf_c: float  # crushing failure class factor [-]
    cf_f: float  # flexural failure class factor [-]
    cf_d: float  # load patch dimensions class factor [-]
    cf_dis_kg: float  # displacement class factor CF_DIS [kg] (published in kt)
    cf_l: float  # longitudinal strength class factor [-]


def polar_class_key(polar_class: str) -> str:
    """'pc 4' -> 'PC4'; RuleInputError('polar_class') for anything else."""
    if not isinstance(polar_class, str):
        raise RuleInputError("polar_class", f"must be a string 'PC1'..'PC7', got {polar_class!r}")
    key = polar_class.strip().upper().replace(" ", "")
    if key not in POLAR_CLASSES:
        raise RuleInputError("polar_class", f"must be one of {', '.join(POLAR_CLASSES)}, got {polar_class!r}")
    return key


def class_factors(polar_class: str, *, data: RuleData | None = None) -> ClassFactors:
    """Table I2.1 class factors for ``polar_class`` ('PC1'..'PC7', case/space-insensitive) [-, CF_DIS in kg]."""
    key = polar_class_key(polar_class)
    row = (data or default_rule_data()).block("class_factors")[key]
    return ClassFactors(polar_class=key, cf_c=row["cf_c"], cf_f=row["cf_f"], cf_d=row["cf_d"],
                        cf_dis_kg=row["cf_dis"] * KILOTONNE, cf_l=row["cf_l"])


def displacement_factor(polar_class: str, displacement_kg: float, *, data: RuleData | None = None) -> float:
    """I2.3.3 ship displacement factor DF [-] of the displacement D [kg] (the formula takes D in kt).

    DF = D^0.64 for D <= CF_DIS, else CF_DIS^0.64 + 0.10 (D - CF_DIS)   (D, CF_DIS in kt).
    Not used by the bow-area load (I2.3.2.1 uses D^0.64); see the toml confidence note.
    """
    data = data or default_rule_data()
    cf = class_factors(polar_class, data=data)
    d = positive("displacement_kg", displacement_kg) / KILOTONNE  # [kt]
    cf_dis = cf.cf_dis_kg / KILOTONNE  # [kt]
    e, s = data.num("displacement_factor", "exponent"), data.num("displacement_factor", "slope")
    if d <= cf_dis:
        return d**e
    return cf_dis**e + s * (d - cf_dis)
