"""UR I2 argument checks and data-file validation, called in SI directly (issue 18, mutation survivors).

core.rules.checks: the accepted sets are exactly the documented intervals (positive: v > 0,
angles (0, hi) or (0, hi]); the messages quote the interval with its bracket. core.rules.data:
every key kind of the schema is enforced as documented in its SCHEMA comment.
Exact comparisons (the checks return their input as a float).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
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


# ---------------------------------------------------------------------------------------
# core.rules.data: load_rule_data(None), RuleData accessors, every SCHEMA kind
# ---------------------------------------------------------------------------------------
def test_load_rule_data_without_a_path_reads_the_bundled_file_and_says_so():
    """path '<bundled> core/data/iacs_ur_i2.toml', bundled True, SHA-256 of the file's bytes, the same
    tables as the cached default; info() quotes path, hash, flag and the [rule] texts of the file."""
    import hashlib
    import tomllib

    from core.rules import default_rule_data, load_rule_data

    d = load_rule_data()
    raw = tomllib.loads(TOML_PATH.read_text(encoding="utf-8"))
    assert d.path == "<bundled> core/data/iacs_ur_i2.toml" and d.bundled is True
    assert d.sha256 == hashlib.sha256(TOML_PATH.read_bytes()).hexdigest()
    assert d.tables == default_rule_data().tables
    assert d.info() == {"path": d.path, "sha256": d.sha256, "verified": raw["rule"]["verified"], "bundled": True,
                        "title": raw["rule"]["title"], "revision": raw["rule"]["revision"],
                        "source": raw["rule"]["source"], "confidence": raw["rule"]["confidence"]}
    assert d.clause("longitudinal") == raw["longitudinal"]["clause"]
    assert d.clause("longitudinal", "moment_clause") == raw["longitudinal"]["moment_clause"]


def test_a_replaced_file_reports_the_sha256_of_its_own_bytes(tmp_path):
    import hashlib

    data = _data_with(tmp_path, "cf_dis = 22.0", "cf_dis = 23.0")
    assert data.sha256 == hashlib.sha256((tmp_path / "ur_i2.toml").read_bytes()).hexdigest()
    assert data.sha256 != hashlib.sha256(TOML_PATH.read_bytes()).hexdigest()


@pytest.mark.parametrize("old, new, key", [
    ('title = "IACS UR I2 Structural Requirements for Polar Class Ships"', "title = 3", "rule.title"),
    ('title = "IACS UR I2 Structural Requirements for Polar Class Ships"', 'title = "  "', "rule.title"),
    ("fa1_const = 0.097", "fa1_const = 0.0", "bow_area.fa1_const"),  # 'pos': > 0
    ("fa1_const = 0.097", "fa1_const = -0.097", "bow_area.fa1_const"),
    ("sub_regions = 4", "sub_regions = 2.5", "bow_region.sub_regions"),  # 'int+'
    ("cf_d = 1.53\n", "cf_d = 0.0\n", "class_factors.PC3.cf_d"),  # class factors are 'pos'
    ("cf_d = 1.53\n", "cf_d = -1.53\n", "class_factors.PC3.cf_d"),
    ("factor = [0.0, 1.0, 1.0, 0.3, 0.0]", 'factor = [0.0, "1.0", 1.0, 0.3, 0.0]', "distribution.moment.factor[1]"),
    ("factor = [0.0, 1.0, 1.0, 0.3, 0.0]", "factor = 0.5", "distribution.moment.factor"),
    ("x_over_l = [0.0, 0.5, 0.7, 0.95, 1.0]", "x_over_l = [0.1, 0.5, 0.7, 0.95, 1.0]", "distribution.moment.x_over_l"),
    ("x_over_l = [0.0, 0.5, 0.7, 0.95, 1.0]", "x_over_l = [0.0, 0.5, 0.7, 0.95, 0.99]", "distribution.moment.x_over_l"),
    ("x_over_l = [0.0, 0.5, 0.7, 0.95, 1.0]", "x_over_l = [0.0, 0.5, 0.5, 0.95, 1.0]", "distribution.moment.x_over_l"),
    ("[class_factors.PC7]", "[class_factors.PC8]\ncf_c = 1.0\ncf_f = 1.0\ncf_d = 1.0\ncf_dis = 1.0\ncf_l = 1.0\n"
     "[class_factors.PC7]", "class_factors.PC8"),
])
def test_malformed_value_of_each_schema_kind_is_refused_naming_the_key_and_file(tmp_path, old, new, key):
    """str: non-empty text; pos: finite > 0; int+: an integer >= 1; distribution points: numbers, x/L from
    0 to 1 strictly increasing; class factor rows: only PC1..PC7. The error names the key and the file."""
    from core.rules import RuleDataError

    with pytest.raises(RuleDataError) as e:
        _data_with(tmp_path, old, new)
    assert e.value.key == key and e.value.path == str(tmp_path / "ur_i2.toml")
    assert f"'{key}'" in str(e.value) and str(tmp_path / "ur_i2.toml") in str(e.value)


def test_smallest_valid_values_are_accepted(tmp_path):
    """int+ accepts 1 (one bow sub-region: the stem and its mid-length), an integral float is returned
    as an int, a distribution of exactly 2 points is valid and interpolated linearly (from the file)."""
    from core.rules import bow_sub_region_positions_m, moment_distribution_factor

    one = _data_with(tmp_path, "sub_regions = 4", "sub_regions = 1")
    assert bow_sub_region_positions_m(40.0, data=one) == [0.0, 20.0]
    four = _data_with(tmp_path, "sub_regions = 4", "sub_regions = 4.0")
    assert type(four.block("bow_region")["sub_regions"]) is int
    two = _data_with(tmp_path, "x_over_l = [0.0, 0.5, 0.7, 0.95, 1.0]\nfactor = [0.0, 1.0, 1.0, 0.3, 0.0]",
                     "x_over_l = [0.0, 1.0]\nfactor = [0.2, 0.6]")
    assert moment_distribution_factor(0.25, data=two) == pytest.approx(0.3, rel=1e-12)


def test_validate_tables_names_a_missing_block_or_sub_table_and_the_source():
    """A parsed file without [longitudinal], or without [distribution.moment]: the key is that table's
    name; the default source name is '<rule data>'."""
    import copy
    import tomllib

    from core.rules import RuleDataError
    from core.rules.data import validate_tables

    raw = tomllib.loads(TOML_PATH.read_text(encoding="utf-8"))
    no_block = copy.deepcopy(raw)
    del no_block["longitudinal"]
    with pytest.raises(RuleDataError) as e:
        validate_tables(no_block)
    assert e.value.key == "longitudinal" and e.value.path == "<rule data>" and "<rule data>" in str(e.value)
    no_dist = copy.deepcopy(raw)
    del no_dist["distribution"]["moment"]
    with pytest.raises(RuleDataError) as e:
        validate_tables(no_dist, "mine.toml")
    assert e.value.key == "distribution.moment" and e.value.path == "mine.toml"
    bad_row = copy.deepcopy(raw)
    bad_row["class_factors"]["PC2"]["cf_f"] = 0.0
    with pytest.raises(RuleDataError) as e:
        validate_tables(bad_row, "mine.toml")
    assert e.value.key == "class_factors.PC2.cf_f" and e.value.path == "mine.toml"


# ---------------------------------------------------------------------------------------
# core.rules.bow_area: the interval ends of I2.3.2.1 as documented, in SI
# ---------------------------------------------------------------------------------------
BOW = dict(displacement_kg=20.0e6, length_m=100.0, x_from_fp_m=15.0, waterline_angle_rad=math.radians(30.0),
           beta_prime_rad=math.radians(40.0))


def test_bow_area_uses_the_class_factors_of_the_given_data_file(tmp_path):
    """PC3 with CF_C 6.06 -> 12.12 in a replaced file: fa1 governs at this point, F = fa1 CF_C D^0.64,
    so F doubles exactly (1e-12)."""
    from core.rules import bow_area_loads

    data = _data_with(tmp_path, "cf_c = 6.06", "cf_c = 12.12")
    base, new = bow_area_loads("PC3", **BOW), bow_area_loads("PC3", data=data, **BOW)
    assert base.governing == new.governing == "fa1"
    assert new.force_n / base.force_n == pytest.approx(2.0, rel=1e-12)


def test_bow_area_results_carry_x_and_the_floors_are_flagged_only_below_their_limits(tmp_path):
    """x_from_fp_m echoes x; D = 5 kt exactly is not raised ('True when D < 5 kt'); AR = 7.46 sin beta'
    equal to the 1.3 floor (a file with ar_coef 1.3, beta' = 90 deg, sin = 1 exactly) is not floored."""
    from core.rules import bow_area_loads

    r = bow_area_loads("PC3", **{**BOW, "x_from_fp_m": 12.5, "displacement_kg": 5.0e6})
    assert r.x_from_fp_m == 12.5 and r.x_over_l == 0.125
    assert r.displacement_floor_applied is False and r.displacement_kg_used == 5.0e6
    data = _data_with(tmp_path, "ar_coef = 7.46", "ar_coef = 1.3")
    r = bow_area_loads("PC3", data=data, **{**BOW, "beta_prime_rad": 0.5 * math.pi})
    assert r.ar_raw == r.ar == 1.3 and r.ar_floor_applied is False


def test_bow_area_accepts_x_equal_to_l_and_refuses_fa1_exactly_zero(tmp_path):
    """'0 <= x <= L': with the fa1 peak moved to x/L = 1 (a replaced file, fa1_x_ref = 1.0) x = L is valid;
    'fa1 <= 0 is refused': a file with fa1 = 0.0625 - 1.0 (x/L - 0)^2 gives fa1 = 0 exactly at x/L = 0.25."""
    from core.rules import bow_area_loads

    at_l = _data_with(tmp_path, "fa1_x_ref = 0.15", "fa1_x_ref = 1.0")
    r = bow_area_loads("PC3", data=at_l, **{**BOW, "x_from_fp_m": 100.0})
    assert r.x_over_l == 1.0 and r.x_term == pytest.approx(0.097, rel=1e-12)
    zero = _data_with(tmp_path, "fa1_const = 0.097\nfa1_quad = 0.68\nfa1_x_ref = 0.15",
                      "fa1_const = 0.0625\nfa1_quad = 1.0\nfa1_x_ref = 0.0")
    assert bow_area_loads("PC3", data=zero, **{**BOW, "x_from_fp_m": 20.0}).x_term > 0
    with pytest.raises(RuleInputError) as e:
        bow_area_loads("PC3", data=zero, **{**BOW, "x_from_fp_m": 25.0})
    assert e.value.field == "x_from_fp_m"


@pytest.mark.parametrize("call, field", [
    (lambda f: f.bow_region_length_m(0.0, 20.0), "length_m"),
    (lambda f: f.bow_region_length_m(100.0, -1.0), "parallel_start_m"),
    (lambda f: f.bow_sub_region_positions_m(0.0), "bow_length_m"),
])
def test_bow_region_inputs_are_refused_naming_their_field(call, field):
    import core.rules as f

    with pytest.raises(RuleInputError) as e:
        call(f)
    assert e.value.field == field


# ---------------------------------------------------------------------------------------
# core.rules.longitudinal: data file, echoed inputs, interval ends
# ---------------------------------------------------------------------------------------
LONG = dict(displacement_kg=20.0e6, awp_m2=1000.0, length_m=100.0, gamma_stem_rad=math.radians(30.0),
            alpha_stem_rad=math.radians(30.0))


def test_longitudinal_uses_cf_l_and_the_distributions_of_the_given_data_file(tmp_path):
    """PC7 with CF_L 1.81 -> 0.905 in a replaced file: F_IB,1 halves exactly (F_IB,1 ~ CF_L); the
    result keeps that file, so its moment distribution follows the file's C_m (0.5 at x/L = 0.5 in a
    file with C_m = 0.5 on 0.5-0.7 L) and its shear the file's C_f."""
    from core.rules import longitudinal_loads

    half = _data_with(tmp_path, "cf_l = 1.81", "cf_l = 0.905")
    base, new = longitudinal_loads("PC7", **LONG), longitudinal_loads("PC7", data=half, **LONG)
    assert new.f_ib1_n / base.f_ib1_n == pytest.approx(0.5, rel=1e-12)
    assert new.data is half
    cm = _data_with(tmp_path, "factor = [0.0, 1.0, 1.0, 0.3, 0.0]", "factor = [0.0, 0.5, 0.5, 0.3, 0.0]")
    r = longitudinal_loads("PC7", data=cm, **LONG)
    assert r.moment_distribution(0.6) == pytest.approx(0.5 * r.m_i_n_m, rel=1e-12)
    cf = _data_with(tmp_path, "factor = [0.0, 0.0, 1.0, 1.0]", "factor = [0.0, 0.0, 0.5, 0.5]")
    r = longitudinal_loads("PC7", data=cf, **LONG)
    assert r.shear_distribution(0.95).positive_n == pytest.approx(0.5 * r.f_ib_n, rel=1e-12)


def test_scalar_x_over_l_gives_floats_and_arrays_give_arrays():
    from core.rules import moment_distribution_factor, shear_distribution_factors

    pos, neg = shear_distribution_factors(0.95)
    assert type(pos) is float and type(neg) is float and type(moment_distribution_factor(0.6)) is float
    arr = moment_distribution_factor(np.array([0.25, 0.6]))
    assert isinstance(arr, np.ndarray) and np.allclose(arr, [0.5, 1.0], rtol=1e-12)


def test_longitudinal_results_echo_the_angles_and_the_floor_is_flagged_only_below_10_kt():
    """gamma and (wedge) alpha as given; a blunt bow has no alpha (None); Delta = 10 kt is not raised."""
    from core.rules import longitudinal_loads

    r = longitudinal_loads("PC5", **{**LONG, "displacement_kg": 10.0e6})
    assert r.gamma_stem_rad == LONG["gamma_stem_rad"] and r.alpha_stem_rad == LONG["alpha_stem_rad"]
    assert r.displacement_floor_applied is False and r.displacement_kg_used == 10.0e6
    b = longitudinal_loads("PC5", displacement_kg=20.0e6, awp_m2=1000.0, length_m=100.0,
                           gamma_stem_rad=math.radians(30.0), bow_form="blunt", e_b=0.5, breadth_m=20.0,
                           bow_length_m=30.0)
    assert b.alpha_stem_rad is None and b.tan_alpha_stem is None


def test_blunt_bow_e_b_0_is_accepted_and_gives_the_printed_k_f():
    """e_b = 0 (a flat-fronted waterline, in [0, 1]): C = 1/2, K_f = (2 C B)^0.9 tan(g)^-0.9 = B^0.9 tan(g)^-0.9."""
    from core.rules import longitudinal_loads

    g = math.radians(25.0)
    r = longitudinal_loads("PC5", displacement_kg=20.0e6, awp_m2=1000.0, length_m=100.0, gamma_stem_rad=g,
                           bow_form="blunt", e_b=0.0, breadth_m=20.0, bow_length_m=30.0)
    assert r.k_f == pytest.approx(20.0**0.9 * math.tan(g) ** -0.9, rel=1e-12)
