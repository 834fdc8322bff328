"""docs/theory.md §10: the synthesis driver (two passes, fit, conservative coefficient) and pass 1's
pool of helper processes (issue 18).

The fit is checked on synthetic targets, F = C prod t_k^e_k exp(noise) with C, e_k and the noise
written here, put in place of the exact model's target (the real refusals and terms are kept), so the
expected exponents, r^2 = 1 - SSE/SST, the error percentiles of e = 100 (F_rule/F - 1), C_q = C
exp(quantile_q(ln F - ln F_rule)) and eq 61's errors are evaluated here by numpy.linalg.lstsq and
numpy.percentile on the same samples. The pool is checked against the serial evaluation bit for bit.
Residuals are stored as float32 (package docstring: about 1e-7 absolute in ln F, 1e-5 % on an error);
tolerances are stated per test. Sample counts are small (up to a few thousand).
"""

from __future__ import annotations

import os
import time
import warnings
from concurrent.futures import Future
from concurrent.futures.process import BrokenProcessPool
from dataclasses import replace

import numpy as np
import pytest

from core.headon.system import FloeParams, PhysicalInputError
from core.studies.synthesis import (
    MAX_SAMPLES,
    Range,
    SynthesisCancelled,
    draw_samples,
    evaluate_exact,
    format_formula,
    rule_value,
    sample_blocks,
    synthesize_rule,
)
from core.studies.synthesis import parallel as par
from core.studies.synthesis import rule as rule_mod
from tests.conftest import arctic

TERMS4 = ("kappa", "sin_stem_angle", "displacement_buoyancy", "speed_m_s")
#: friction up to 1.9 at beta 20-40 deg: G_mu1 = cos beta - mu sin beta <= 0 (friction lock, eq 13) on part of the samples
#: kappa 0.05-1.2 reaches outside eq 61's stated 0.1-1, so only part of the samples is in its range
RANGES = {"stem_angle_rad": Range(np.radians(20.0), np.radians(40.0)), "kappa": Range(0.05, 1.2),
          "speed_m_s": Range(1.0, 5.0), "geosim_scale": Range(0.5, 2.0, log=True), "friction": Range(0.0, 1.9)}
LAW_C = 2.5
LAW_E = np.array([0.4, 0.7, 0.5, 1.1])


def rigid_arctic(**kw):
    return arctic(bending_modes=0, hull_stiffness_lambda=None, **kw)


def law(terms, v, noise, exponents=LAW_E):
    """Synthetic target F = C kappa^0.4 sin^0.7 beta (M rho_w g Awp)^0.5 v^1.1 exp(noise sin(7 v)) [N]."""
    return LAW_C * np.exp(np.log(terms) @ exponents + noise * np.sin(7.0 * v))


def synthetic_model(monkeypatch, noise=0.0, refuse=None, exponents=LAW_E, delay_s=0.0):
    """Replace pass 1's target by ``law`` (the real refusals and terms kept); ``refuse(index)`` marks extra
    samples (global sample index) refused under the reason model:test; each block takes ``delay_s`` more."""
    real = par.evaluate_blocks  # not rule_mod's name: a second call must not wrap the first

    def fake(base, blocks, **kw):
        pos = 0
        for smp, ex in real(base, blocks, **kw):
            m = ex.accepted.size
            ok = ex.accepted.copy()
            refusals = dict(ex.refusals)
            if refuse is not None:
                extra = refuse(np.arange(pos, pos + m)) & ok
                ok &= ~extra
                if extra.any():
                    refusals["model:test"] = int(extra.sum())
            f = np.where(ok, law(ex.terms, smp["speed_m_s"], noise, exponents), np.nan)
            pos += m
            time.sleep(delay_s)
            yield smp, replace(ex, accepted=ok, target=f, terms=np.where(ok[:, None], ex.terms, np.nan),
                               fmax_normal_n=f, refusals=refusals)

    monkeypatch.setattr(rule_mod, "evaluate_blocks", fake)


def reference(n, seed, sampling, noise, refuse=None, block=256):
    """The same samples through evaluate_exact and ``law``: (accepted mask, ln t, ln F, eq 61 [N], in range, real batch)."""
    parts = list(sample_blocks(RANGES, n, sampling=sampling, seed=seed, block=block))  # LHS is stratified per block
    s = {k: np.concatenate([b[k] for b in parts]) for k in RANGES}
    ex = evaluate_exact(rigid_arctic(), s, terms=TERMS4)
    ok = ex.accepted.copy()
    if refuse is not None:
        ok &= ~refuse(np.arange(n))
    lt = np.log(ex.terms[ok])
    return ok, lt, np.log(law(ex.terms[ok], s["speed_m_s"][ok], noise)), ex.eq61_n[ok], ex.eq61_in_range[ok], ex


def pct(e):
    return np.percentile(e, [0, 5, 50, 95, 100])


def as_list(ep):
    return [ep.min, ep.p5, ep.p50, ep.p95, ep.max]


# --- the fit ------------------------------------------------------------------------------------
def test_fit_recovers_the_exponents_and_coefficient_of_an_exact_power_law(monkeypatch):
    """Noise-free synthetic law, no refusals (friction 0-0.3): exponents (0.4, 0.7, 0.5, 1.1) to 1e-9,
    C = 2.5 to 1e-9 relative, r^2 = 1 to 1e-9, every error percentile 0 to 1e-4 %, full rank, no warning."""
    synthetic_model(monkeypatch)
    rng = {**RANGES, "friction": Range(0.0, 0.3)}
    res = synthesize_rule(rigid_arctic(), rng, terms=TERMS4, samples=700, seed=3, block=256)
    assert np.allclose(res.exponents, LAW_E, rtol=0, atol=1e-9)
    assert res.coefficient == pytest.approx(LAW_C, rel=1e-9)
    assert res.r2 == pytest.approx(1.0, abs=1e-9)
    assert np.allclose(as_list(res.error_percent), 0.0, atol=1e-4)
    assert res.rank == 5 and res.warnings == () and res.refused == 0 and res.fitted == 700 and res.refusals == {}


@pytest.mark.parametrize("sampling", ["sobol", "lhs"])
def test_noisy_fit_with_refusals_equals_lstsq_percentiles_and_quantile_on_the_accepted_samples(monkeypatch, sampling):
    """Synthetic law with noise 0.05 sin(7 v), friction-locked samples (real refusals) and the whole
    first block refused (model:test; the fit then starts in block 2), 1100 samples in blocks of 256.
    Against numpy on the accepted samples: exponents and ln C (lstsq on [1, ln t]) to 1e-9; r^2 =
    1 - SSE/SST to 1e-6; percentiles of e = 100 (F_rule/F - 1) and of the conservative rule's error,
    and eq 61's percentiles of 100 (F_61/F - 1), to 1e-4 %; C_q = C exp(quantile_0.8(ln F - ln F_rule))
    to 1e-6 relative; the in-range share and the counts exactly; fitted + refused = samples."""
    n, q, block = 1100, 0.8, 256
    refuse = lambda i: i < block
    synthetic_model(monkeypatch, noise=0.05, refuse=refuse)
    res = synthesize_rule(rigid_arctic(), RANGES, terms=TERMS4, samples=n, seed=5, sampling=sampling, block=block,
                          conservative_quantile=q)
    ok, lt, y, f61, in61, real = reference(n, 5, sampling, 0.05, refuse, block)
    x = np.column_stack([np.ones(ok.sum()), lt])
    coef = np.linalg.lstsq(x, y, rcond=None)[0]
    assert np.allclose(res.exponents, coef[1:], rtol=0, atol=1e-9)
    assert np.log(res.coefficient) == pytest.approx(coef[0], abs=1e-9)
    r = y - x @ coef
    assert res.r2 == pytest.approx(1 - (r @ r) / np.sum((y - y.mean()) ** 2), abs=1e-6)
    assert as_list(res.error_percent) == pytest.approx(list(pct(100 * np.expm1(-r))), abs=1e-4)
    c_q = np.exp(coef[0] + np.quantile(r, q))
    assert res.coefficient_conservative == pytest.approx(c_q, rel=1e-6)
    rule_q = c_q * np.exp(lt @ coef[1:])
    assert as_list(res.error_percent_conservative) == pytest.approx(list(pct(100 * (rule_q / np.exp(y) - 1))), abs=1e-4)
    assert as_list(res.eq61.error_percent) == pytest.approx(list(pct(100 * (f61 / np.exp(y) - 1))), abs=1e-4)
    assert res.eq61.in_validity_range_fraction == pytest.approx(in61.mean(), abs=1e-15)
    assert 0.5 < in61.mean() < 0.95
    assert set(real.refusals) == {"friction_lock"} and np.sum(~real.accepted[block:]) > 0
    assert res.refusals == {"friction_lock": real.refusals["friction_lock"], "model:test": int(real.accepted[:block].sum())}
    assert res.fitted == ok.sum() and res.refused == n - ok.sum() and res.samples == n
    assert any(f"{n - ok.sum()} of {n} samples were refused" in w for w in res.warnings)
    assert res.rank == 5 and res.conservative_quantile == q and res.sampling == sampling


def test_conservative_coefficient_is_exceeded_by_the_rule_on_the_stated_share_of_fitted_samples(monkeypatch):
    """q = 0.7 on a noisy synthetic law (2000 samples): C_q prod t^e >= F on at least q of the fitted
    samples and below on at least 1 - q - 1/n (an order statistic of the residuals)."""
    synthetic_model(monkeypatch, noise=0.1)
    res = synthesize_rule(rigid_arctic(), RANGES, terms=TERMS4, samples=2000, seed=2, block=512, conservative_quantile=0.7)
    _, lt, y, *_ = reference(2000, 2, "sobol", 0.1, block=512)
    share = np.mean(rule_value(res.coefficient_conservative, res.exponents, np.exp(lt)) >= np.exp(y))
    assert 0.7 - 1 / 2000 <= share <= 0.7 + 1 / 2000 + 1e-6


def test_a_constant_target_has_no_r2_and_zero_exponents(monkeypatch):
    """F = 2.5 N on every sample: SST = 0, so r^2 is NaN (undefined), the exponents 0 and C = 2.5 (1e-9)."""
    synthetic_model(monkeypatch, exponents=np.zeros(4))
    res = synthesize_rule(rigid_arctic(), RANGES, terms=TERMS4, samples=300, seed=1, block=128)
    assert np.isnan(res.r2)
    assert np.allclose(res.exponents, 0.0, atol=1e-9) and res.coefficient == pytest.approx(LAW_C, rel=1e-9)


def test_a_target_with_little_spread_still_has_its_r2(monkeypatch):
    """F = 2.5 kappa^0.01 (noise-free) on 200 samples: SST = sum (ln F - mean)^2 is about 200 x 1e-4 x
    var(ln kappa), well below 1, yet defined: r^2 = 1 to 1e-6, the kappa exponent 0.01 to 1e-9."""
    synthetic_model(monkeypatch, exponents=np.array([0.01, 0.0, 0.0, 0.0]))
    res = synthesize_rule(rigid_arctic(), {**RANGES, "friction": Range(0.0, 0.3)}, terms=TERMS4, samples=200, seed=1)
    ok, lt, *_ = reference(200, 1, "sobol", 0.0, block=2**16)
    assert np.sum((0.01 * lt[:, 0] - 0.01 * lt[:, 0].mean()) ** 2) < 0.1
    assert res.r2 == pytest.approx(1.0, abs=1e-6)
    assert res.exponents[0] == pytest.approx(0.01, abs=1e-9)


def test_collinear_terms_give_the_minimum_norm_exponents_and_a_warning():
    """Only the geosim varies (keq fixed): ln kappa = a - 2 ln s and ln(M rho_w g Awp) = b + 5 ln s, so
    the design [1, ln kappa, ln MgA] has rank 2 of 3; the minimum-norm exponents are proportional to
    (-2, 5) (ratio to 1e-6, one block so the centring is the mean) and a warning names the rank."""
    res = synthesize_rule(rigid_arctic(), {"geosim_scale": Range(0.5, 2.0, log=True)},
                          terms=("kappa", "displacement_buoyancy"), samples=200, seed=1)
    assert res.rank == 2
    assert res.exponents[0] / res.exponents[1] == pytest.approx(-2.0 / 5.0, rel=1e-6)
    assert any(w.startswith("the terms are collinear over these ranges (rank 2 of 3)")
               and w.endswith("minimum-norm solution and not unique") for w in res.warnings)


def test_result_reports_its_inputs_the_formula_and_times():
    """The validated ranges (floats, given as a tuple), target, terms, seed, sampling, distribution and q
    are reported as given; the formula is format_formula of the fit; 0 < solve time <= total time."""
    rng = {"speed_m_s": (1.0, 5.0), "kappa": Range(0.2, 0.9)}
    t0 = time.perf_counter()
    res = synthesize_rule(rigid_arctic(), rng, terms=["speed_m_s", "kappa"], samples=64, seed=11, sampling="random",
                          mass_distribution="uniform", conservative_quantile=0.6)
    assert res.ranges == {"speed_m_s": Range(1.0, 5.0), "kappa": Range(0.2, 0.9)}
    assert res.terms == ("speed_m_s", "kappa") and res.target == "fmax_normal_n" and res.seed == 11
    assert res.sampling == "random" and res.mass_distribution == "uniform" and res.conservative_quantile == 0.6
    assert res.formula == format_formula("fmax_normal_n", res.terms, res.coefficient, res.exponents)
    assert isinstance(res.exponents, tuple) and len(res.exponents) == 2
    assert 0.0 < res.solve_seconds <= res.total_seconds <= time.perf_counter() - t0


@pytest.mark.parametrize("target, unit", [("fmax_vertical_n", "F [N] = "), ("moment_peak_nm", "M [N m] = ")])
def test_eq61_is_compared_only_for_the_normal_force(target, unit):
    """Eq 61 predicts the normal force: for the vertical force and the moment no comparison is made."""
    res = synthesize_rule(arctic(), {"speed_m_s": Range(1.0, 5.0)}, target=target, terms=("speed_m_s",), samples=16, seed=1)
    assert res.eq61 is None
    assert res.exponents[0] == pytest.approx(1.0, abs=1e-6)  # linear in v (eq 39)
    assert res.formula == format_formula(target, ("speed_m_s",), res.coefficient, res.exponents)
    assert res.formula.startswith(unit)


def test_solve_time_is_the_wait_on_pass_one_summed_over_blocks(monkeypatch):
    """A synthetic model that takes 0.03 s per block, 4 blocks: solve_seconds >= 4 x 0.03 s and below the
    total time (pass 2 and the fit come on top)."""
    synthetic_model(monkeypatch, delay_s=0.03)
    res = synthesize_rule(rigid_arctic(), RANGES, terms=TERMS4, samples=1000, seed=1, block=256)
    assert 0.12 <= res.solve_seconds < res.total_seconds


def test_a_constant_term_is_refused_before_the_exact_model_is_called(monkeypatch):
    """No geosim and no mass range: M rho_w g Awp is constant; refused (field "terms") on the first block,
    before any case is solved (evaluate_exact not called)."""
    calls = []
    monkeypatch.setattr(par, "evaluate_exact", lambda *a, **k: calls.append(1))
    rng = {k: v for k, v in RANGES.items() if k != "geosim_scale"}
    with pytest.raises(PhysicalInputError) as e:
        synthesize_rule(rigid_arctic(), rng, terms=TERMS4, samples=2000, block=256)
    assert e.value.field == "terms" and "displacement_buoyancy" in str(e.value)
    assert calls == []


def test_a_term_with_non_positive_samples_is_counted_not_refused_as_constant():
    """Speed -1..4 m/s as a term: v <= 0 has no logarithm (counted non_positive, package docstring),
    the term still varies over the others and is fitted (linear in v, eq 39: exponent 1 to 1e-6)."""
    res = synthesize_rule(rigid_arctic(), {"speed_m_s": Range(-1.0, 4.0)}, terms=("speed_m_s",), samples=200, seed=1,
                          sampling="random")
    s = draw_samples({"speed_m_s": Range(-1.0, 4.0)}, 200, sampling="random", seed=1)
    assert res.refusals == {"non_positive": int(np.sum(s["speed_m_s"] <= 0))} and res.refused > 0
    assert res.exponents[0] == pytest.approx(1.0, abs=1e-6)


def pure_synthetic_model(monkeypatch, constant_term=None):
    """Pass 1 without any solve: every sample accepted, F = ``law`` of the sampled terms (noise-free); with
    ``constant_term`` = j, the model gives that term the value 0.5 on every accepted case."""

    def fake(base, blocks, *, terms, **kw):
        from core.studies.synthesis.exact import ExactBatch, term_values

        for smp in blocks:
            t = term_values(rule_mod.case_batch(base, smp), terms)
            if constant_term is not None:
                t[:, constant_term] = 0.5
            f = law(t, smp["speed_m_s"], 0.0)
            m = f.size
            yield smp, ExactBatch(np.ones(m, bool), f, t, f, f, np.ones(m, bool), {})

    monkeypatch.setattr(rule_mod, "evaluate_blocks", fake)


def test_defaults_are_100000_sobol_samples_seed_1_and_the_95_percent_coefficient(monkeypatch):
    """synthesize_rule(base, ranges) without options: 10^5 Sobol samples (seed 1), eq 61's four terms, the
    normal force, the consistent distribution, q = 0.95 (on a solver-free synthetic law: exponents to 1e-9)."""
    pure_synthetic_model(monkeypatch)
    res = synthesize_rule(rigid_arctic(), {k: v for k, v in RANGES.items() if k != "friction"})
    assert (res.samples, res.seed, res.sampling, res.terms) == (100_000, 1, "sobol", TERMS4)
    assert (res.target, res.mass_distribution, res.conservative_quantile) == ("fmax_normal_n", "consistent", 0.95)
    assert res.fitted == 100_000 and np.allclose(res.exponents, LAW_E, atol=1e-9)


def test_a_term_constant_over_the_fitted_samples_is_refused_after_pass_one(monkeypatch):
    """A model that gives sin beta = 0.5 on every accepted case while the samples' beta varies (so the
    first block's check passes): the spread over the fitted samples refuses sin_stem_angle (field terms)."""
    pure_synthetic_model(monkeypatch, constant_term=1)
    with pytest.raises(PhysicalInputError) as e:
        synthesize_rule(rigid_arctic(), RANGES, terms=TERMS4, samples=600, block=256)
    assert e.value.field == "terms" and "'sin_stem_angle'" in str(e.value)


def test_a_term_with_small_values_varies_and_is_fitted():
    """v = 1e-12..1e-11 m/s: ln v spans ln 10, far above the spread threshold, so the speed is fitted
    (F linear in v, eq 39: exponent 1 to 1e-6) though every value is tiny."""
    res = synthesize_rule(rigid_arctic(), {"speed_m_s": Range(1e-12, 1e-11)}, terms=("speed_m_s",), samples=64, seed=1)
    assert res.fitted == 64 and res.exponents[0] == pytest.approx(1.0, abs=1e-6)


def test_tabulated_distribution_reaches_the_exact_model():
    """One mode, a tabulated mass and breadth (the mode shapes depend on them): the rule equals lstsq on
    evaluate_exact with the same table (1e-9), and differs from the consistent distribution's (> 1e-6)."""
    from tests.core.test_synthesis_exact import TABLE

    rng = {"kappa": Range(0.1, 1.0), "speed_m_s": Range(1.0, 5.0)}
    kw = dict(terms=("kappa", "speed_m_s"), samples=128, seed=2)
    res = synthesize_rule(arctic(), rng, mass_distribution="tabulated", table=TABLE, **kw)
    cons = synthesize_rule(arctic(), rng, mass_distribution="consistent", **kw)
    s = draw_samples(rng, 128, seed=2)
    ex = evaluate_exact(arctic(), s, terms=("kappa", "speed_m_s"), mass_distribution="tabulated", table=TABLE)
    coef = np.linalg.lstsq(np.column_stack([np.ones(128), np.log(ex.terms)]), np.log(ex.target), rcond=None)[0]
    assert np.allclose(res.exponents, coef[1:], rtol=0, atol=1e-9)
    assert abs(res.exponents[0] - cons.exponents[0]) > 1e-6


def test_the_largest_sample_count_is_accepted():
    """samples = MAX_SAMPLES = 10^7 passes the checks (refused only above); cancelled before the first block."""
    with pytest.raises(SynthesisCancelled, match="^rule synthesis cancelled$"):
        synthesize_rule(rigid_arctic(), RANGES, terms=TERMS4, samples=MAX_SAMPLES, cancel=lambda: True)


# --- refusals of the whole study ----------------------------------------------------------------
def test_too_few_fitted_samples_are_refused_and_k_plus_2_are_fitted(monkeypatch):
    """K = 4 terms need K + 2 = 6 fitted samples: 5 accepted (the rest refused by the synthetic model)
    is refused naming ``ranges``; 6 accepted are fitted (noise-free law: exponents to 1e-6)."""
    synthetic_model(monkeypatch, refuse=lambda i: i >= 5)
    with pytest.raises(PhysicalInputError) as e:
        synthesize_rule(rigid_arctic(), {**RANGES, "friction": Range(0.0, 0.3)}, terms=TERMS4, samples=40, seed=1)
    assert e.value.field == "ranges"
    synthetic_model(monkeypatch, refuse=lambda i: i >= 6)
    res = synthesize_rule(rigid_arctic(), {**RANGES, "friction": Range(0.0, 0.3)}, terms=TERMS4, samples=40, seed=1)
    assert res.fitted == 6 and np.allclose(res.exponents, LAW_E, atol=1e-6)


def test_every_sample_friction_locked_is_refused_naming_ranges():
    """Friction 3-4 at beta 20-40 deg: mu > cot 20 deg = 2.75, every case locked (eq 13), nothing to fit."""
    with pytest.raises(PhysicalInputError) as e:
        synthesize_rule(rigid_arctic(), {**RANGES, "friction": Range(3.0, 4.0)}, terms=TERMS4, samples=64)
    assert e.value.field == "ranges" and "friction_lock" in str(e.value)


@pytest.mark.parametrize("kw, field", [
    (dict(terms=()), "terms"),
    (dict(terms=("kappa", "kappa")), "terms"),
    (dict(terms=("kappa", "beam_m")), "terms"),
    (dict(target="fmax_x_n"), "target"),
    (dict(samples=5), "samples"),  # K + 1 with K = 4
    (dict(samples=MAX_SAMPLES + 1), "samples"),
    (dict(conservative_quantile=0.0), "conservative_quantile"),
    (dict(conservative_quantile=1.0), "conservative_quantile"),
    (dict(mass_distribution="tabulated"), "ship.mass_distribution"),
    (dict(workers=0, samples=8), "workers"),
])
def test_bad_study_inputs_are_refused_naming_the_field(kw, field):
    args = dict(terms=TERMS4, samples=64)
    args.update(kw)
    with pytest.raises(PhysicalInputError) as e:
        synthesize_rule(rigid_arctic(), RANGES, **args)
    assert e.value.field == field


def test_the_smallest_sample_count_k_plus_2_is_fitted():
    """One term (speed), 3 samples: fitted (linear in v, eq 39: exponent 1 to 1e-6)."""
    res = synthesize_rule(rigid_arctic(), {"speed_m_s": Range(1.0, 5.0)}, terms=("speed_m_s",), samples=3, seed=1)
    assert res.fitted == 3 and res.exponents[0] == pytest.approx(1.0, abs=1e-6)


# --- progress and cancel ------------------------------------------------------------------------
def test_progress_is_0_95_over_pass_one_then_0_05_over_pass_two():
    """4 blocks: pass 1 reports 0.95 (b + 1)/4, pass 2 0.95 + 0.05 (b + 1)/4, then 1 (1e-12)."""
    seen = []
    synthesize_rule(rigid_arctic(), RANGES, terms=TERMS4, samples=1000, block=256, progress=seen.append)
    want = [0.95 * (b + 1) / 4 for b in range(4)] + [0.95 + 0.05 * (b + 1) / 4 for b in range(4)] + [1.0]
    assert seen == pytest.approx(want, abs=1e-12)


def test_cancel_in_pass_two_stops_before_the_next_block():
    """cancel() is asked before each block of both passes: True on the 6th call (pass 2's 2nd block of 4)
    raises SynthesisCancelled after 6 calls."""
    calls = []

    def cancel():
        calls.append(1)
        return len(calls) == 6

    with pytest.raises(SynthesisCancelled, match="^rule synthesis cancelled$"):
        synthesize_rule(rigid_arctic(), RANGES, terms=TERMS4, samples=1000, block=256, cancel=cancel)
    assert len(calls) == 6


# --- pass 1 shared with helper processes (core.studies.synthesis.parallel) ----------------------
FLOE_BASE = rigid_arctic(floe=FloeParams(diameter_m=300.0, thickness_m=5.0))
FLOE_RANGES = {"stem_angle_rad": Range(np.radians(20.0), np.radians(40.0)), "friction": Range(0.0, 2.5),
               "floe.diameter_m": Range(1.0, 60.0), "speed_m_s": Range(1.0, 5.0)}
FLOE_KW = dict(terms=("kappa", "speed_m_s", "floe_mass_factor"))
FIELDS = ("accepted", "target", "terms", "fmax_normal_n", "eq61_n", "eq61_in_range")


def blocks(n=230, block=37, seed=3):
    return list(sample_blocks(FLOE_RANGES, n, sampling="random", seed=seed, block=block))


def assert_same(got, want):
    """Same blocks in the same order: samples, accepted masks, validity flags and refusal counts equal;
    the solved values to 1e-13 relative. Not bit for bit: the batch solver's grid length and its
    direct-or-recurrence choice depend on the batch's cases, so a case solved in a piece of a block can
    differ from the whole block's value in the last bits (found: up to 6e-16)."""
    assert len(got) == len(want)
    for (gs, ge), (ws, we) in zip(got, want):
        assert all(np.array_equal(gs[k], ws[k]) for k in ws)
        assert np.array_equal(ge.accepted, we.accepted) and np.array_equal(ge.eq61_in_range, we.eq61_in_range)
        for f in ("target", "terms", "fmax_normal_n", "eq61_n"):
            assert np.allclose(getattr(ge, f), getattr(we, f), rtol=1e-13, atol=0, equal_nan=True), f
            assert getattr(ge, f).shape == getattr(we, f).shape
        assert ge.refusals == we.refusals


def test_pieces_are_consecutive_slices_of_at_most_the_given_count():
    """10 samples in 4 parts: ceil(10/4) = 3 per piece, so 3, 3, 3, 1; 2 samples: 2 pieces of 1; in order."""
    smp = {"a": np.arange(10.0), "b": np.arange(10.0) * 2}
    got = par._pieces(smp, 4)
    assert [p["a"].tolist() for p in got] == [[0, 1, 2], [3, 4, 5], [6, 7, 8], [9]]
    assert np.array_equal(np.concatenate([p["b"] for p in got]), smp["b"])
    assert [p["a"].tolist() for p in par._pieces({"a": np.arange(2.0)}, 4)] == [[0], [1]]


def test_joined_pieces_equal_the_whole_block():
    """evaluate_exact on 4 pieces, joined: the whole block's arrays (values to 1e-13, see assert_same), refusals summed."""
    smp = blocks(n=60, block=60)[0]
    whole = evaluate_exact(FLOE_BASE, smp, **FLOE_KW)
    assert whole.refusals.get("friction_lock", 0) > 0 and whole.refusals.get("floe_not_plate", 0) > 0
    joined = par._join([evaluate_exact(FLOE_BASE, p, **FLOE_KW) for p in par._pieces(smp, 4)])
    assert_same([(smp, joined)], [(smp, whole)])
    one = evaluate_exact(FLOE_BASE, smp, **FLOE_KW)
    assert par._join([one]) is one


def test_two_processes_give_the_serial_blocks_in_order():
    """7 blocks (the last short) with friction-lock and non-plate refusals: workers = 2 (fork) yields the
    same samples, masks and counts as workers = 1, block by block in order, values to 1e-13 (assert_same)."""
    bl = blocks()
    serial = list(par.evaluate_blocks(FLOE_BASE, iter(bl), workers=1, **FLOE_KW))
    pooled = list(par.evaluate_blocks(FLOE_BASE, iter(bl), workers=2, **FLOE_KW))
    assert_same(pooled, serial)
    assert len(serial) == 7 and len(serial[-1][0]["speed_m_s"]) == 230 - 6 * 37


#: the test process' pid, set by each test before the pool forks (not at import: a test runner may fork after it)
DRIVER_PID = {"pid": os.getpid()}


def evaluate_dying_in_helpers(base, smp, **kw):
    """evaluate_exact in the driver; a helper process exits at once (as if killed)."""
    if os.getpid() != DRIVER_PID["pid"]:
        os._exit(3)
    return evaluate_exact(base, smp, **kw)


def test_a_lost_helper_is_recovered_by_the_driver_with_a_warning(monkeypatch):
    """Helpers that die: HelperLostWarning once, and the driver evaluates their pieces: every block equal to
    the serial one (assert_same)."""
    monkeypatch.setattr(par, "start_method", lambda: "fork")
    bl = blocks()
    serial = list(par.evaluate_blocks(FLOE_BASE, iter(bl), workers=1, **FLOE_KW))
    monkeypatch.setitem(DRIVER_PID, "pid", os.getpid())
    monkeypatch.setattr(par, "evaluate_exact", evaluate_dying_in_helpers)
    with pytest.warns(par.HelperLostWarning) as rec:
        pooled = list(par.evaluate_blocks(FLOE_BASE, iter(bl), workers=2, **FLOE_KW))
    assert len([w for w in rec if issubclass(w.category, par.HelperLostWarning)]) == 1
    assert_same(pooled, serial)


def test_start_method_is_fork_only_without_other_threads(monkeypatch):
    """fork when the OS has it and one Python thread runs; another thread or no fork: spawn."""
    import multiprocessing
    import threading

    monkeypatch.setattr(multiprocessing, "get_all_start_methods", lambda: ["fork", "spawn"])
    monkeypatch.setattr(threading, "active_count", lambda: 1)
    assert par.start_method() == "fork"
    monkeypatch.setattr(threading, "active_count", lambda: 2)
    assert par.start_method() == "spawn"
    monkeypatch.setattr(threading, "active_count", lambda: 1)
    monkeypatch.setattr(multiprocessing, "get_all_start_methods", lambda: ["spawn"])
    assert par.start_method() == "spawn"


def test_usable_cores_is_the_affinity_mask_else_the_cpu_count(monkeypatch):
    """len(sched_getaffinity(0)); without the API os.cpu_count(), at least 1 (None counts as 1)."""
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0, 1, 2}, raising=False)
    assert par.usable_cores() == 3
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {5})
    assert par.usable_cores() == 1
    monkeypatch.delattr(os, "sched_getaffinity")
    monkeypatch.setattr(os, "cpu_count", lambda: 6)
    assert par.usable_cores() == 6
    monkeypatch.setattr(os, "cpu_count", lambda: None)
    assert par.usable_cores() == 1


def test_workers_2_hands_pass_one_to_a_helper_process(monkeypatch):
    """synthesize_rule(workers=2) at 2^17 samples' floor lowered to 1: pieces go to a helper process (here one
    that dies: HelperLostWarning proves it was used) and the rule equals the serial one (1e-12)."""
    kw = dict(terms=TERMS4, samples=1024, seed=4, block=256)
    serial = synthesize_rule(rigid_arctic(), RANGES, workers=1, **kw)
    monkeypatch.setattr(par, "PARALLEL_MIN_SAMPLES", 1)
    monkeypatch.setattr(par, "start_method", lambda: "fork")
    monkeypatch.setitem(DRIVER_PID, "pid", os.getpid())
    monkeypatch.setattr(par, "evaluate_exact", evaluate_dying_in_helpers)
    with pytest.warns(par.HelperLostWarning):
        pooled = synthesize_rule(rigid_arctic(), RANGES, workers=2, **kw)
    assert np.allclose(pooled.exponents, serial.exponents, rtol=0, atol=1e-12)
    assert pooled.coefficient == pytest.approx(serial.coefficient, rel=1e-12) and pooled.refusals == serial.refusals


class LazyFuture(Future):
    """A future that a fake pool leaves pending until its result is asked for (then computed in this process)."""

    def __init__(self, fn, args, kw):
        super().__init__()
        self._call = (fn, args, kw)

    def result(self, timeout=None):
        if not self.done() and FakePool.die:
            self.set_exception(BrokenProcessPool("helper died"))
        if not self.done():
            fn, args, kw = self._call
            self.set_result(fn(*args, **kw))
        return super().result(timeout)


class FakePool:
    """Stands in for ProcessPoolExecutor: records its arguments, the pieces outstanding at each submit and the
    shutdown; ``broken_at`` = k makes the k-th submit raise BrokenProcessPool (a pool that broke meanwhile)."""

    made: list = []
    broken_at = None
    die = False  # every piece handed over fails with BrokenProcessPool (its helper died)

    def __init__(self, max_workers=None, mp_context=None):
        self.max_workers, self.mp_context = max_workers, mp_context
        self.futures, self.outstanding, self.shutdown_args = [], [], None
        FakePool.made.append(self)

    def submit(self, fn, *args, **kw):
        if FakePool.broken_at is not None and len(self.futures) + 1 >= FakePool.broken_at:
            raise BrokenProcessPool("gone")
        self.outstanding.append(1 + sum(not f.done() for f in self.futures))
        self.futures.append(LazyFuture(fn, args, kw))
        return self.futures[-1]

    def shutdown(self, wait=True, cancel_futures=False):
        self.shutdown_args = (wait, cancel_futures)


@pytest.fixture
def fake_pool(monkeypatch):
    monkeypatch.setattr(FakePool, "made", [])
    monkeypatch.setattr(FakePool, "broken_at", None)
    monkeypatch.setattr(FakePool, "die", False)
    monkeypatch.setattr(par, "ProcessPoolExecutor", FakePool)
    return FakePool


def test_pool_of_w_minus_1_helpers_each_at_most_two_pieces_ahead(fake_pool, monkeypatch):
    """workers = 3 with a pool that never finishes a piece by itself: the pool is made once with W - 1 = 2
    helpers and the start method's context ("spawn" here); at most 2 x 2 pieces are outstanding and that
    depth is reached; the pool is shut down waiting, queued pieces cancelled; blocks equal serial (assert_same)."""
    monkeypatch.setattr(par, "start_method", lambda: "spawn")
    bl = blocks()
    serial = list(par.evaluate_blocks(FLOE_BASE, iter(bl), **FLOE_KW))
    assert fake_pool.made == []  # the default is serial: no pool
    pooled = list(par.evaluate_blocks(FLOE_BASE, iter(bl), workers=3, **FLOE_KW))
    assert_same(pooled, serial)
    (pool,) = fake_pool.made
    assert pool.max_workers == 2 and pool.mp_context.get_start_method() == "spawn"
    assert max(pool.outstanding) == 4
    assert pool.shutdown_args == (True, True)


def test_a_pool_found_broken_at_submit_is_recovered_with_one_warning(fake_pool):
    """The pool breaks before the 2nd piece is handed over: one HelperLostWarning with its message, no
    further submit, the driver evaluates the rest; blocks equal serial (assert_same)."""
    fake_pool.broken_at = 2
    bl = blocks()
    serial = list(par.evaluate_blocks(FLOE_BASE, iter(bl), workers=1, **FLOE_KW))
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        pooled = list(par.evaluate_blocks(FLOE_BASE, iter(bl), workers=2, **FLOE_KW))
    lost = [w for w in rec if w.category is par.HelperLostWarning]
    assert len(lost) == 1 and len(rec) == 1
    assert str(lost[0].message) == "a helper process died; pass 1 goes on in this process"
    assert len(fake_pool.made[0].futures) == 1
    assert_same(pooled, serial)


def test_a_piece_whose_helper_died_is_evaluated_by_the_driver_with_one_warning(fake_pool):
    """The pieces handed over fail with BrokenProcessPool when their result is asked for: one HelperLostWarning
    with its message, nothing handed over after it, those pieces evaluated by the driver; blocks equal
    serial (assert_same)."""
    fake_pool.die = True
    bl = blocks()
    serial = list(par.evaluate_blocks(FLOE_BASE, iter(bl), workers=1, **FLOE_KW))
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        pooled = list(par.evaluate_blocks(FLOE_BASE, iter(bl), workers=2, **FLOE_KW))
    assert [(w.category, str(w.message)) for w in rec] == [
        (par.HelperLostWarning, "a helper process died; pass 1 goes on in this process")]
    assert len(fake_pool.made[0].futures) == 2  # the first block's two pieces, then none
    assert_same(pooled, serial)


def test_the_driver_holds_at_most_workers_plus_2_blocks_while_a_helper_is_busy(fake_pool):
    """A helper that has not finished its pieces: the driver evaluates the other pieces itself and draws
    blocks ahead, but never more than W + 2 = 4 beyond those handed out, and it reaches 4 (8 blocks,
    workers = 2). Results equal serial (assert_same)."""
    bl = blocks(n=8 * 12, block=12)
    serial = list(par.evaluate_blocks(FLOE_BASE, iter(bl), workers=1, **FLOE_KW))
    drawn = []

    def source():
        for b in bl:
            drawn.append(1)
            yield b

    ahead, got = [], []
    for item in par.evaluate_blocks(FLOE_BASE, source(), workers=2, **FLOE_KW):
        got.append(item)
        ahead.append(len(drawn) - (len(got) - 1))
    assert max(ahead) == 4
    assert_same(got, serial)
