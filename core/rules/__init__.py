"""Classification-rule load cores, SI in and out (the rule data keep their published units).

IACS UR I2 Polar Class design ice loads, in modules of one idea each (see ``core.rules.iacs_ur_i2``):
``data`` (tables, replaceable file), ``class_factors``, ``bow_area``, ``longitudinal``.
In this code base "rule" means UR I2 only.
"""

from core.rules.iacs_ur_i2 import (
    POLAR_CLASSES,
    RULE_REVISION,
    RULE_SOURCE,
    RULE_VERIFIED,
    BowAreaLoads,
    ClassFactors,
    LongitudinalLoads,
    RuleData,
    RuleDataError,
    RuleInputError,
    ShearDistribution,
    bow_area_loads,
    bow_region_length_m,
    bow_sub_region_positions_m,
    class_factors,
    default_rule_data,
    displacement_factor,
    load_rule_data,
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
    "RuleData",
    "RuleDataError",
    "RuleInputError",
    "ShearDistribution",
    "bow_area_loads",
    "bow_region_length_m",
    "bow_sub_region_positions_m",
    "class_factors",
    "default_rule_data",
    "displacement_factor",
    "load_rule_data",
    "longitudinal_loads",
    "moment_distribution_factor",
    "normal_frame_angle_rad",
    "rule_data",
    "shear_distribution_factors",
]
