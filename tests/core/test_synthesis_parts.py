"""The rule synthesis' building blocks (docs/theory.md §10): formula, fit helpers, sampling (issue 18).

Fast, no head-on solves. Expected values are the formulas of the modules' docstrings typed here:
F = C prod t_k^e_k; e = 100 (exp(-r) - 1) with its percentiles mapped from r's; a term is refused
when ptp(ln t) <= 1e-9 (1 + max |ln t|); uniform / log-uniform maps of the unit cube; geosims
L s, M s^3, Awp s^2 and keq = kappa rho_w g Awp. Tolerances 1e-12 relative unless stated.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from core.constants import G, RHO_W
from core.headon.one_line import one_line_fmax_n
from core.headon.system import FloeParams, PhysicalInputError
from core.studies.synthesis.fit import TERM_SPREAD_MIN, _check_spread, _percentiles_of_error
from core.studies.synthesis.formula import EQ61_COEFFICIENT, EQ61_EXPONENTS, format_formula, rule_value
from core.studies.synthesis.sampling import Range, _map_unit, _unit_blocks, case_batch, draw_samples, sample_blocks, \
    validate_ranges
from tests.conftest import arctic


# --- formula ---------------------------------------------------------------------------------
def test_rule_value_is_c_times_the_product_of_powers():
    t = np.array([[2.0, 3.0, 0.5], [10.0, 0.1, 7.0]])
    e = [0.4, -1.5, 2.0]
    want = [1.7 * 2.0**0.4 * 3.0**-1.5 * 0.5**2.0, 1.7 * 10.0**0.4 * 0.1**-1.5 * 7.0**2.0]
    assert np.allclose(rule_value(1.7, e, t), want, rtol=1e-12, atol=0)


def test_eq61_constants_reproduce_the_one_line_formula():
    """0.766 kappa^0.4 sin^0.2 beta (M rho_w g Awp)^0.5 v: the constants in the rule's form equal eq 61."""
    kappa, beta, m, awp, v = 0.37, math.radians(27.0), 38030e3, 3900.0, 2.1
    terms = {"kappa": kappa, "sin_stem_angle": math.sin(beta), "displacement_buoyancy": m * RHO_W * G * awp, "speed_m_s": v}
    names = list(EQ61_EXPONENTS)
    f = rule_value(EQ61_COEFFICIENT, [EQ61_EXPONENTS[k] for k in names], np.array([[terms[k] for k in names]]))[0]
    assert f == pytest.approx(float(one_line_fmax_n(kappa, beta, m, awp, v)), rel=1e-12)
    assert EQ61_COEFFICIENT == 0.766 and EQ61_EXPONENTS == {"kappa": 0.4, "sin_stem_angle": 0.2,
                                                            "displacement_buoyancy": 0.5, "speed_m_s": 1.0}


def test_format_formula_names_the_target_unit_and_rounds_as_documented():
    """'F [N] = C * t^e * ...' (C to 6 significant digits, exponents to 4 decimals); the moment target says M [N m]."""
    assert format_formula("fmax_n", ["kappa", "speed_m_s"], 0.00671234567, [0.40123, 1.0]) == \
        "F [N] = 0.00671235 * kappa^0.4012 * speed_m_s^1.0000"
    assert format_formula("moment_peak_nm", ["length_m"], 12.5, [-0.25]) == "M [N m] = 12.5 * length_m^-0.2500"


# --- fit helpers -----------------------------------------------------------------------------
def test_error_percentiles_are_those_of_100_rule_over_exact_minus_1():
    """101 residuals r = ln F_exact - ln F_rule: the 0/5/50/95/100 percentiles fall on samples, so those
    of e = 100 (F_rule/F_exact - 1) computed directly equal the mapped ones (1e-12)."""
    rng = np.random.default_rng(0)
    r = rng.normal(0.0, 0.1, 101)
    e = 100 * (np.exp(-r) - 1)
    got = _percentiles_of_error(r.copy())
    want = np.percentile(e, [0, 5, 50, 95, 100])
    assert [got.min, got.p5, got.p50, got.p95, got.max] == pytest.approx(list(want), rel=1e-12)
    assert got.min < got.p5 < got.p50 < got.p95 < got.max


def test_constant_term_is_refused_and_a_varying_one_accepted():
    """ptp(ln t) <= 1e-9 (1 + max |ln t|) is refused naming the term (from values or from min/max);
    twice the threshold passes (1.5 times near ln t = 0, where the threshold is 1e-9 (1 + 0)); a non-finite
    ln t (t = 0) is refused."""
    lt = np.log(np.array([[2.0, 5.0], [3.0, 5.0], [4.0, 5.0]]))
    with pytest.raises(PhysicalInputError) as e:
        _check_spread(("kappa", "length_m"), lt, None, None)
    assert e.value.field == "terms" and "'length_m'" in str(e.value)
    _check_spread(("kappa",), lt[:, :1], None, None)
    for lo, hi in [(3.0, 3.0), (-40.0, -40.0 + 0.5 * TERM_SPREAD_MIN * 41.0), (20.0, 20.0 + 0.5 * TERM_SPREAD_MIN * 21.0)]:
        with pytest.raises(PhysicalInputError):
            _check_spread(("t",), None, [lo], [hi])
    for lo, hi in [(-40.0, -40.0 + 2 * TERM_SPREAD_MIN * 41.0), (20.0, 20.0 + 2 * TERM_SPREAD_MIN * 21.0),
                   (0.0, 1.5 * TERM_SPREAD_MIN)]:
        _check_spread(("t",), None, [lo], [hi])
    with pytest.raises(PhysicalInputError):
        _check_spread(("t",), None, [-np.inf], [1.0])


# --- sampling --------------------------------------------------------------------------------
@pytest.mark.parametrize("ranges, field", [
    ({}, "ranges"),
    ({"beam_m": Range(1, 2)}, "ranges.beam_m"),
    ({"speed_m_s": Range(3.0, 2.0)}, "ranges.speed_m_s"),
    ({"speed_m_s": Range(1.0, np.inf)}, "ranges.speed_m_s"),
    ({"speed_m_s": Range(np.nan, 2.0)}, "ranges.speed_m_s"),
    ({"geosim_scale": Range(0.0, 2.0, log=True)}, "ranges.geosim_scale"),
    ({"geosim_scale": Range(-1.0, 2.0, log=True)}, "ranges.geosim_scale"),
    ({"kappa": Range(0.1, 1.0), "keq_n_m": Range(1e6, 2e6)}, "ranges.kappa"),
])
def test_bad_ranges_are_refused_naming_the_field(ranges, field):
    with pytest.raises(PhysicalInputError) as e:
        validate_ranges(ranges)
    assert e.value.field == field


def test_ranges_accept_mappings_tuples_and_a_point_range():
    out = validate_ranges({"speed_m_s": {"min": 1, "max": 2, "log": True}, "friction": (0.1, 0.1),
                           "kappa": Range(0.2, 0.9)})
    assert out == {"speed_m_s": Range(1.0, 2.0, True), "friction": Range(0.1, 0.1, False), "kappa": Range(0.2, 0.9, False)}
    assert all(type(r.min) is float and type(r.max) is float and type(r.log) is bool for r in out.values())


def test_unit_map_is_uniform_or_log_uniform_on_the_range():
    """u in [0, 1]: min + u (max - min); log: exp(ln min + u ln(max/min)), so u = 1/2 is the geometric mean."""
    u = np.array([[0.0, 0.0], [0.5, 0.5], [1.0, 1.0], [0.25, 0.75]])
    out = _map_unit(u, {"speed_m_s": Range(2.0, 6.0), "geosim_scale": Range(0.5, 2.0, True)})
    assert np.allclose(out["speed_m_s"], [2.0, 4.0, 6.0, 3.0], rtol=1e-12)
    assert np.allclose(out["geosim_scale"], [0.5, 1.0, 2.0, 0.5 * 4.0**0.75], rtol=1e-12)


@pytest.mark.parametrize("sampling", ["sobol", "lhs", "random"])
def test_unit_blocks_cover_n_points_in_blocks_inside_the_unit_cube(sampling):
    """n = 2500, block 1024: blocks of 1024, 1024, 452 points of dim 3 in [0, 1); unknown method refused."""
    blocks = list(_unit_blocks(3, 2500, sampling, 11, block=1024))
    assert [b.shape for b in blocks] == [(1024, 3), (1024, 3), (452, 3)]
    allp = np.concatenate(blocks)
    assert np.all((allp >= 0) & (allp < 1)) and np.unique(allp[:, 0]).size == 2500
    assert np.array_equal(np.concatenate(list(_unit_blocks(3, 2500, sampling, 11, block=1024))), allp)
    with pytest.raises(PhysicalInputError) as e:
        next(_unit_blocks(3, 10, "halton", 1))
    assert e.value.field == "sampling"


def test_sample_blocks_and_draw_samples_give_the_same_values():
    rng = {"speed_m_s": Range(1.0, 5.0), "friction": Range(0.0, 0.3)}
    blocks = list(sample_blocks(rng, 300, sampling="lhs", seed=2, block=128))
    assert [b["speed_m_s"].size for b in blocks] == [128, 128, 44]
    whole = draw_samples(rng, 300, sampling="lhs", seed=2)
    parts = list(sample_blocks(rng, 300, sampling="lhs", seed=2))
    assert all(np.array_equal(whole[k], np.concatenate([p[k] for p in parts])) for k in rng)


def test_case_batch_sets_geosims_kappa_and_floe_fields():
    """geosim s: L s, M s^3, Awp s^2; kappa: keq = kappa rho_w g Awp (the scaled Awp); floe fields set on
    the base's floe; unsampled fields keep the base value; floe ranges without a floe are refused."""
    base = arctic(floe=FloeParams(diameter_m=100.0, thickness_m=2.0))
    s = np.array([0.5, 1.0, 2.0])
    p = case_batch(base, {"geosim_scale": s, "kappa": np.array([0.1, 0.2, 0.4]), "floe.thickness_m": np.array([1.0, 2.0, 3.0]),
                          "speed_m_s": np.array([1.0, 2.0, 3.0])})
    assert np.allclose(p.length_m, 196.6 * s, rtol=1e-12)
    assert np.allclose(p.mass_kg, 38030e3 * s**3, rtol=1e-12)
    assert np.allclose(p.waterplane_area_m2, 3900.0 * s**2, rtol=1e-12)
    assert np.allclose(p.keq_n_m, np.array([0.1, 0.2, 0.4]) * RHO_W * G * 3900.0 * s**2, rtol=1e-12)
    assert np.array_equal(p.speed_m_s, [1.0, 2.0, 3.0]) and np.array_equal(p.floe.thickness_m, [1.0, 2.0, 3.0])
    assert p.floe.diameter_m == 100.0 and p.friction == base.friction and p.keq_n_m.shape == (3,)
    q = case_batch(base, {"friction": np.array([0.0, 0.2])})
    assert np.array_equal(q.length_m, [196.6, 196.6]) and np.array_equal(q.mass_kg, [38030e3, 38030e3])
    assert q.keq_n_m == base.keq_n_m and q.floe == base.floe
    with pytest.raises(PhysicalInputError) as e:
        case_batch(arctic(), {"floe.diameter_m": np.array([50.0])})
    assert e.value.field == "ranges"
