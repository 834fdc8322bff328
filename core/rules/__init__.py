"""Classification-rule load cores, SI in and out (the rule data keep their published units).

``iacs_ur_i2``: IACS UR I2 Polar Class design ice loads. In this code base "rule" means UR I2 only.
"""

from core.rules.iacs_ur_i2 import (
    POLAR_CLASSES,
    RULE_REVISION,
    RULE_SOURCE,
    RULE_VERIFIED,
    BowAreaLoads,
    ClassFactors,
    LongitudinalLoads,
    RuleInputError,
    ShearDistribution,
    bow_area_loads,
    class_factors,
    displacement_factor,
    longitudinal_loads,
    moment_distribution_factor,
    normal_frame_angle_rad,
    rule_data,
    shear_distribution_factors,
)

__all__ = [
    "POLAR_CLASSES",
    "RULE_REVISION",
    "RULE_SOURCE",
    "RULE_VERIFIED",
    "BowAreaLoads",
    "ClassFactors",
    "LongitudinalLoads",
    "RuleInputError",
    "ShearDistribution",
    "bow_area_loads",
    "class_factors",
    "displacement_factor",
    "longitudinal_loads",
    "moment_distribution_factor",
    "normal_frame_angle_rad",
    "rule_data",
    "shear_distribution_factors",
]
