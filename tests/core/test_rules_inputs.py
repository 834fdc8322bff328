"""UR I2 argument checks and data-file validation, called in SI directly (issue 18, mutation survivors).

core.rules.checks: the accepted sets are exactly the documented intervals (positive: v > 0,
angles (0, hi) or (0, hi]); the messages quote the interval with its bracket. core.rules.data:
every key kind of the schema is enforced as documented in its SCHEMA comment.
Exact comparisons (the checks return their input as a float).
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from core.errors import RuleInputError
from core.rules.checks import angle_open, finite, positive

TOML_PATH = Path(__file__).resolve().parents[2] / "core" / "data" / "iacs_ur_i2.toml"


@pytest.mark.parametrize("v", [1e-300, 1e-3, 0.5, 0.999999, 1.0, 2.0])
def test_positive_accepts_every_value_above_zero_including_below_one(v):
    """'must be > 0': small positive values (a 0.5 m length, 1e-3 kg) are valid and returned unchanged."""
    assert positive("length_m", v) == v


@pytest.mark.parametrize("v", [0.0, -0.0, -1e-300, -2.0])
def test_positive_refuses_zero_and_negative_naming_the_field(v):
    with pytest.raises(RuleInputError) as e:
        positive("length_m", v)
    assert e.value.field == "length_m"


@pytest.mark.parametrize("v", ["x", None, float("nan"), float("inf"), -float("inf")])
def test_finite_refuses_non_numbers_and_non_finite_naming_the_field(v):
    with pytest.raises(RuleInputError) as e:
        finite("x_from_fp_m", v)
    assert e.value.field == "x_from_fp_m"


def test_angle_message_quotes_the_interval_with_its_bracket():
    """(0, 90] deg when the upper end is allowed, (0, 90) deg when not; the value in degrees."""
    with pytest.raises(RuleInputError) as e:
        angle_open("waterline_angle_rad", math.radians(95.0), hi_inclusive=True)
    assert "(0, 90] deg" in str(e.value) and "95.0 deg" in str(e.value)
    with pytest.raises(RuleInputError) as e:
        angle_open("gamma_stem_rad", 0.5 * math.pi)
    assert "(0, 90) deg" in str(e.value) and "90.0 deg" in str(e.value)
    with pytest.raises(RuleInputError) as e:
        angle_open("alpha_stem_rad", math.radians(80.0), hi_rad=math.radians(80.0))
    assert "(0, 80) deg" in str(e.value)


# ---------------------------------------------------------------------------------------
# a replaced data file reaches every formula through data=
# ---------------------------------------------------------------------------------------
def _data_with(tmp_path, old: str, new: str):
    from core.rules import load_rule_data

    text = TOML_PATH.read_text(encoding="utf-8")
    assert text.count(old) == 1, old
    p = tmp_path / "ur_i2.toml"
    p.write_text(text.replace(old, new), encoding="utf-8")
    return load_rule_data(p)


def test_displacement_factor_uses_cf_dis_of_the_given_data_file(tmp_path):
    """PC7 with CF_DIS 22 -> 44 kt in a replaced file: D = 30 kt is below CF_DIS there, DF = 30^0.64;
    with the bundled file DF = 22^0.64 + 0.10 (30 - 22). 1e-12 relative."""
    from core.constants import KILOTONNE
    from core.rules import displacement_factor

    data = _data_with(tmp_path, "cf_dis = 22.0", "cf_dis = 44.0")
    assert displacement_factor("PC7", 30.0 * KILOTONNE, data=data) == pytest.approx(30.0**0.64, rel=1e-12)
    assert displacement_factor("PC7", 30.0 * KILOTONNE) == pytest.approx(22.0**0.64 + 0.10 * 8.0, rel=1e-12)
