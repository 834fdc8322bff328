"""IACS UR I2 (Polar Class) design ice loads: the names of the UR I2 modules in one place.

UNITS. SI in and out, like the rest of ``core``: force [N], line load [N/m], pressure [Pa],
moment [N m], stiffness [N/m], length [m], area [m^2], mass (displacement) [kg], angles [rad].
The UR I2 formulas are dimensional in the rule's published units (F [MN] from D [kt], fa1 with
angles as numbers in degrees, K_h [MN/m], ...); the data file keeps those units and each formula
converts on entry and exit with the factors of ``core.constants``.

MODULES (one idea each):
    core.rules.data           load and validate the rule tables (a replaceable file; path, SHA-256, verified flag)
    core.rules.class_factors  Table I2.1 class factors, I2.3.3 displacement factor
    core.rules.bow_area       I2.3.2.1 bow-area glancing load, I2.3.4 patch, bow sub-regions, beta'
    core.rules.longitudinal   I2.13.2 F_IB, I2.13.3/I2.13.4 distributions

Every formula takes ``data=`` (a :class:`RuleData` from :func:`load_rule_data`); without it, the
bundled ``core/data/iacs_ur_i2.toml``, whose values were collected from secondary sources and are
NOT verified against the official IACS text (``RULE_VERIFIED`` is that file's own flag).
"""

from __future__ import annotations

from core.errors import RuleInputError
from core.rules.bow_area import (
    BowAreaLoads,
    bow_area_loads,
    bow_region_length_m,
    bow_sub_region_positions_m,
    normal_frame_angle_rad,
)
from core.rules.class_factors import POLAR_CLASSES, ClassFactors, class_factors, displacement_factor
from core.rules.data import RuleData, RuleDataError, default_rule_data, load_rule_data
from core.rules.longitudinal import (
    LongitudinalLoads,
    ShearDistribution,
    longitudinal_loads,
    moment_distribution_factor,
    shear_distribution_factors,
)

__all__ = [
    "RULE_REVISION", "RULE_SOURCE", "RULE_VERIFIED", "POLAR_CLASSES", "RuleInputError", "RuleData",
    "RuleDataError", "ClassFactors", "LongitudinalLoads", "ShearDistribution", "BowAreaLoads", "rule_data",
    "load_rule_data", "default_rule_data", "class_factors", "longitudinal_loads", "bow_area_loads",
    "bow_region_length_m", "bow_sub_region_positions_m", "normal_frame_angle_rad", "displacement_factor",
    "shear_distribution_factors", "moment_distribution_factor",
]

RULE_REVISION: str = default_rule_data().revision
"""Rule revision of the bundled tables, e.g. for the report page."""
RULE_SOURCE: str = default_rule_data().source
RULE_VERIFIED: bool = default_rule_data().verified
"""The bundled file's own ``[rule] verified`` flag."""


def rule_data() -> dict:
    """A fresh (deep) copy of the bundled tables as parsed (the rule's published units), for reports."""
    import copy

    return copy.deepcopy(default_rule_data().tables)
