"""docs/theory.md §10: design-rule synthesis. Expected values follow from the model, not from a fit.

Each test names the case; tolerances are stated in the docstrings. Sample counts are kept small
(2^9-2^13) so the file runs in seconds on a shared machine.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.stats import qmc

from core.constants import G, KNOT, RHO_W
from core.headon.analytical import fmax_batch, solve_headon
from core.headon.girder import consistent_shape, peak_moment_batch, station_grid
from core.headon.system import FloeParams, PhysicalInputError
from core.studies.synthesis import (
    Range,
    SynthesisCancelled,
    case_batch,
    draw_samples,
    evaluate_exact,
    rule_value,
    synthesize_rule,
    term_values,
)
from tests.conftest import arctic

EQ61_TERMS = ("kappa", "sin_stem_angle", "displacement_buoyancy", "speed_m_s")
#: eq 61's stated range plus speed and geosims (the ARCTIC study of issue 15)
EQ61_RANGES = {
    "stem_angle_rad": Range(np.radians(20.0), np.radians(40.0)),
    "kappa": Range(0.1, 1.0),
    "speed_m_s": Range(2 * KNOT, 10 * KNOT),
    "geosim_scale": Range(0.5, 2.0, log=True),
}


def rigid_arctic(**kw):
    return arctic(bending_modes=0, hull_stiffness_lambda=None, **kw)


def test_rigid_ship_infinite_ice_speed_exponent_1_and_buoyancy_exponent_half():
    """Rigid ship, infinite ice: F is linear in v (eq 39) and, at fixed kappa, F ~ sqrt(M rho_w g Awp)
    exactly (every term of H scales with Omega^2, so Fmax ~ keq v / Omega). Both exponents to 1e-3."""
    res = synthesize_rule(rigid_arctic(), EQ61_RANGES, terms=EQ61_TERMS, samples=2**12, seed=3)
    e = dict(zip(res.terms, res.exponents))
    assert e["speed_m_s"] == pytest.approx(1.0, abs=1e-3)
    assert e["displacement_buoyancy"] == pytest.approx(0.5, abs=1e-3)
    assert res.refused == 0 and res.fitted == 2**12


def test_eq61_form_over_eq61_range_kappa_near_0_4_sin_beta_well_above_0_2():
    """Eq 61's own terms over its own range (beta 20-40 deg, kappa 0.1-1, M.V. ARCTIC with one mode).

    docs/theory.md §10: kappa lands close to eq 61's 0.4, the sin(beta) exponent well above 0.2 (the
    local exponent grows from ~0.2 at kappa 0.1 to ~0.5 at kappa 1). Found here (2^12 Sobol samples):
    kappa ~0.36, sin beta ~0.39; asserted kappa in [0.3, 0.45], sin beta in [0.3, 0.5]. Eq 61 itself
    misses its claimed +-4 % on the same samples (docs/theory.md §4: about -3 % to +18 %)."""
    res = synthesize_rule(arctic(), EQ61_RANGES, terms=EQ61_TERMS, samples=2**12, seed=1)
    e = dict(zip(res.terms, res.exponents))
    assert 0.30 <= e["kappa"] <= 0.45
    assert 0.30 <= e["sin_stem_angle"] <= 0.50
    assert res.r2 > 0.99
    assert res.eq61 is not None and res.eq61.in_validity_range_fraction == 1.0
    assert res.eq61.error_percent.max > 10.0 and res.eq61.error_percent.min > -5.0


def test_local_sin_beta_exponent_grows_with_kappa():
    """docs/theory.md §10: at fixed kappa the sin(beta) exponent is ~0.2 at kappa 0.1 and ~0.5 at kappa 1
    (rigid ship, speed and geosim exact). Asserted: 0.1-0.3 and 0.4-0.6, and increasing."""
    found = []
    for kappa in (0.1, 1.0):
        rng = {**EQ61_RANGES, "kappa": Range(kappa, kappa)}
        res = synthesize_rule(rigid_arctic(), rng, terms=("sin_stem_angle", "displacement_buoyancy", "speed_m_s"),
                              samples=2**10, seed=1)
        found.append(res.exponents[0])
    assert 0.1 <= found[0] <= 0.3
    assert 0.4 <= found[1] <= 0.6


def test_conservative_rule_holds_on_fresh_samples_at_the_stated_fraction():
    """C_q with q = 0.9 from 2^13 Sobol samples (seed 1); on 4096 fresh random samples (seed 2) the
    share with rule >= exact is q within 4 binomial sigma, sigma^2 = q (1 - q) (1/n_fit + 1/n_fresh)."""
    q = 0.9
    res = synthesize_rule(rigid_arctic(), EQ61_RANGES, terms=EQ61_TERMS, samples=2**13, seed=1,
                          conservative_quantile=q)
    fresh = draw_samples(EQ61_RANGES, 4096, sampling="random", seed=2)
    ex = evaluate_exact(rigid_arctic(), fresh, terms=EQ61_TERMS)
    ok = ex.accepted
    rule = rule_value(res.coefficient_conservative, res.exponents, ex.terms[ok])
    share = float(np.mean(rule >= ex.target[ok]))
    sigma = np.sqrt(q * (1 - q) * (1 / res.fitted + 1 / ok.sum()))
    assert abs(share - q) <= 4 * sigma
    assert res.coefficient_conservative > res.coefficient
    assert res.error_percent_conservative.p5 >= res.error_percent.p5


def test_non_varying_term_is_refused_naming_it():
    """No geosim and no mass range: M rho_w g Awp is constant, so its exponent cannot be fitted (422)."""
    rng = {k: v for k, v in EQ61_RANGES.items() if k != "geosim_scale"}
    with pytest.raises(PhysicalInputError) as exc:
        synthesize_rule(rigid_arctic(), rng, terms=EQ61_TERMS, samples=256)
    assert exc.value.field == "terms"
    assert "displacement_buoyancy" in str(exc.value)


def test_floe_term_on_infinite_ice_is_refused():
    with pytest.raises(PhysicalInputError) as exc:
        synthesize_rule(rigid_arctic(), EQ61_RANGES, terms=("kappa", "floe_mass_factor"), samples=256)
    assert exc.value.field == "terms" and "floe" in str(exc.value)


def test_friction_lock_and_non_plate_floes_are_counted_not_fitted():
    """Friction up to 2.5 at beta 20-40 deg: G_mu1 = cos beta - mu sin beta <= 0 for mu >= cot beta
    (eq 13); floes of 1-60 m at H = 5 m: D < 2 H is not a plate. Counts equal the samples that meet
    each condition (friction lock counted first); fitted + refused = samples."""
    base = rigid_arctic(floe=FloeParams(diameter_m=300.0, thickness_m=5.0))
    rng = {"stem_angle_rad": Range(np.radians(20.0), np.radians(40.0)), "friction": Range(0.0, 2.5),
           "floe.diameter_m": Range(1.0, 60.0), "speed_m_s": Range(1.0, 5.0), "kappa": Range(0.1, 1.0)}
    n = 2**10
    res = synthesize_rule(base, rng, terms=("kappa", "sin_stem_angle", "speed_m_s", "floe_mass_factor"),
                          samples=n, seed=4)
    s = draw_samples(rng, n, seed=4)
    lock = s["friction"] >= 1.0 / np.tan(s["stem_angle_rad"])
    plate = (s["floe.diameter_m"] < 10.0) & ~lock
    assert res.refusals.get("friction_lock", 0) == int(lock.sum()) > 0
    assert res.refusals.get("floe_not_plate", 0) == int(plate.sum()) > 0
    assert res.fitted + res.refused == n
    assert res.refused == sum(res.refusals.values())
    assert any("refused" in w for w in res.warnings)


@pytest.mark.parametrize("sampling", ["sobol", "lhs", "random"])
def test_sampling_reproducible_with_a_seed(sampling):
    """Same seed, same samples (bit for bit); another seed, other samples; values inside the ranges."""
    a = draw_samples(EQ61_RANGES, 1000, sampling=sampling, seed=7)
    b = draw_samples(EQ61_RANGES, 1000, sampling=sampling, seed=7)
    c = draw_samples(EQ61_RANGES, 1000, sampling=sampling, seed=8)
    for k, r in EQ61_RANGES.items():
        assert np.array_equal(a[k], b[k])
        assert not np.array_equal(a[k], c[k])
        assert np.all((a[k] >= r.min) & (a[k] <= r.max))


@pytest.mark.filterwarnings("ignore:The balance properties")
def test_sobol_blocks_equal_one_scipy_draw_and_lhs_is_stratified():
    """Sobol continued over blocks is scipy's one draw of n (scrambled, same seed); LHS puts one point
    in each of the n strata of every dimension (within a block)."""
    rng = {"friction": Range(0.0, 1.0), "speed_m_s": Range(0.0, 1.0)}
    from core.studies import synthesis

    blocks = list(synthesis.sample_blocks(rng, 3000, sampling="sobol", seed=5, block=1024))
    whole = qmc.Sobol(2, scramble=True, seed=5).random(3000)
    got = np.column_stack([np.concatenate([b[k] for b in blocks]) for k in rng])
    assert np.array_equal(got, whole)
    lhs = draw_samples(rng, 500, sampling="lhs", seed=5)
    for k in rng:
        assert np.array_equal(np.sort(np.floor(lhs[k] * 500)), np.arange(500))


def test_log_range_is_uniform_in_the_logarithm():
    """geosim 0.5-2 log: ln s uniform on [ln 0.5, ln 2], so its median is 1 (to 2 % with 4096 Sobol points)."""
    s = draw_samples({"geosim_scale": Range(0.5, 2.0, log=True)}, 4096, seed=1)["geosim_scale"]
    assert np.median(s) == pytest.approx(1.0, rel=0.02)


def test_block_size_does_not_change_the_fit():
    """The QR-accumulated fit and the second pass give the same rule for any block size (1e-9)."""
    kw = dict(terms=EQ61_TERMS, samples=2000, seed=2)
    a = synthesize_rule(rigid_arctic(), EQ61_RANGES, block=256, **kw)
    b = synthesize_rule(rigid_arctic(), EQ61_RANGES, block=4096, **kw)
    assert a.coefficient == pytest.approx(b.coefficient, rel=1e-9)
    assert np.allclose(a.exponents, b.exponents, atol=1e-9)
    assert a.error_percent.p95 == pytest.approx(b.error_percent.p95, abs=1e-4)
    assert a.r2 == pytest.approx(b.r2, abs=1e-9)


def test_fit_equals_lstsq_on_all_rows():
    """The chunked fit is numpy.linalg.lstsq on [1, ln t_1..ln t_K] over the accepted samples (1e-9),
    and its percentiles are those of 100 (F_rule / F_exact - 1) (1e-4 %, float32 storage)."""
    n = 1500
    res = synthesize_rule(rigid_arctic(), EQ61_RANGES, terms=EQ61_TERMS, samples=n, seed=9, block=512)
    from core.studies import synthesis

    s = {k: np.concatenate([b[k] for b in synthesis.sample_blocks(EQ61_RANGES, n, seed=9, block=512)]) for k in EQ61_RANGES}
    ex = evaluate_exact(rigid_arctic(), s, terms=EQ61_TERMS)
    x = np.column_stack([np.ones(n), np.log(ex.terms)])
    coef = np.linalg.lstsq(x, np.log(ex.target), rcond=None)[0]
    assert np.exp(coef[0]) == pytest.approx(res.coefficient, rel=1e-9)
    assert np.allclose(coef[1:], res.exponents, atol=1e-9)
    e = 100 * (rule_value(res.coefficient, res.exponents, ex.terms) / ex.target - 1)
    assert res.error_percent.p95 == pytest.approx(np.percentile(e, 95), abs=1e-4)
    assert res.error_percent.max == pytest.approx(e.max(), abs=1e-4)


def test_terms_are_the_stated_si_quantities():
    """kappa = keq/(rho_w g Awp), M rho_w g Awp [N^2/m], floe factor mu/(1+mu) with m_floe = (1+dx) pi rho_i H D^2/4."""
    base = arctic(floe=FloeParams(diameter_m=100.0, thickness_m=2.0))
    p = case_batch(base, {"geosim_scale": np.array([1.0, 2.0])})
    t = term_values(p, ("kappa", "displacement_buoyancy", "mass_ratio", "floe_mass_factor", "length_m", "tan_stem_angle"))
    m_floe = 1.05 * np.pi * 900.0 * 2.0 * 100.0**2 / 4
    mass = 38030e3 * np.array([1.0, 8.0])
    assert np.allclose(t[:, 0], 8e6 / (RHO_W * G * 3900.0 * np.array([1.0, 4.0])))
    assert np.allclose(t[:, 1], mass * RHO_W * G * 3900.0 * np.array([1.0, 4.0]))
    assert np.allclose(t[:, 2], mass / m_floe)
    assert np.allclose(t[:, 3], (m_floe / mass) / (1 + m_floe / mass))
    assert np.allclose(t[:, 4], [196.6, 393.2])
    assert np.allclose(t[:, 5], np.tan(np.radians(30.0)))


def test_peak_moment_batch_matches_single_case_envelope():
    """The vectorised peak |M| (8 points per period, then Newton) equals solve_headon's envelope
    (64 points per period, sampled) to 1e-3 and is not below it by more than 1e-4 (on 120 random
    ARCTIC-range cases it was -1.1e-5 to +1.4e-4); same station to one grid step."""
    cases = [arctic(kappa=0.2), arctic(kappa=1.0, stem_angle_rad=np.radians(20.0)), rigid_arctic(kappa=0.5),
             arctic(kappa=0.5, floe=FloeParams(300.0, 5.0))]
    x = station_grid(201)
    for p in cases:
        sol = solve_headon(p, mass_distribution="consistent")
        _, modal, peak = fmax_batch(p, mass_distribution="consistent")
        pm, px = peak_moment_batch(modal, peak.contact_end_s, x, consistent_shape(x, 0.83, "r"),
                                   consistent_shape(x, 0.95, "r"), p.length_m, p.mass_kg, p.added_mass_heave,
                                   p.waterplane_area_m2)
        ref = sol.envelope.peak_moment_nm
        assert pm[0] == pytest.approx(ref, rel=1e-3)
        assert pm[0] >= ref * (1 - 1e-4)
        assert px[0] == pytest.approx(sol.envelope.x_over_l_of_peak_moment, abs=0.011)


def test_moment_target_geosim_exponent_is_0_7_of_displacement_buoyancy():
    """M.V. ARCTIC, one mode, consistent distribution. At fixed kappa and lambda the moment scales as F L ~ s^2.5 s = s^3.5 and M rho_w g Awp ~ s^5, so
    the exponent is 0.7; linear in v (exponent 1). Both to 1e-3."""
    rng = {"geosim_scale": Range(0.5, 2.0, log=True), "speed_m_s": Range(1.0, 5.0), "kappa": Range(0.2, 0.2)}
    res = synthesize_rule(arctic(), rng, target="moment_peak_nm", terms=("displacement_buoyancy", "speed_m_s"),
                          samples=512, seed=1)
    assert res.exponents[0] == pytest.approx(0.7, abs=1e-3)
    assert res.exponents[1] == pytest.approx(1.0, abs=1e-3)
    assert res.eq61 is None


def test_progress_reaches_one_and_cancel_stops():
    seen = []
    synthesize_rule(rigid_arctic(), EQ61_RANGES, terms=EQ61_TERMS, samples=1024, block=256, progress=seen.append)
    assert seen[-1] == 1.0 and all(a <= b for a, b in zip(seen, seen[1:])) and len(seen) >= 8
    calls = []

    def cancel():
        calls.append(1)
        return len(calls) > 2

    with pytest.raises(SynthesisCancelled):
        synthesize_rule(rigid_arctic(), EQ61_RANGES, terms=EQ61_TERMS, samples=4096, block=256, cancel=cancel)
    assert len(calls) == 3


def test_bad_inputs_are_refused_with_their_field():
    with pytest.raises(PhysicalInputError) as exc:
        synthesize_rule(rigid_arctic(), {"beam_m": Range(1, 2)}, samples=100)
    assert exc.value.field == "ranges.beam_m"
    with pytest.raises(PhysicalInputError) as exc:
        synthesize_rule(rigid_arctic(), {"geosim_scale": Range(0.0, 2.0, log=True)}, samples=100)
    assert exc.value.field == "ranges.geosim_scale"
    with pytest.raises(PhysicalInputError) as exc:
        synthesize_rule(rigid_arctic(), EQ61_RANGES, target="fmax", samples=100)
    assert exc.value.field == "target"
    with pytest.raises(PhysicalInputError) as exc:
        synthesize_rule(rigid_arctic(), EQ61_RANGES, samples=3)
    assert exc.value.field == "samples"


def test_no_seed_draws_one_and_reports_it_so_the_run_can_be_repeated():
    """seed=None: a fresh seed is drawn, used for both passes and reported; rerunning with it gives
    the same rule (1e-12)."""
    kw = dict(terms=EQ61_TERMS, samples=512, block=256)
    a = synthesize_rule(rigid_arctic(), EQ61_RANGES, seed=None, **kw)
    b = synthesize_rule(rigid_arctic(), EQ61_RANGES, seed=a.seed, **kw)
    assert isinstance(a.seed, int)
    assert a.coefficient == pytest.approx(b.coefficient, rel=1e-12)
    assert a.error_percent == b.error_percent


def _pooled_rule(monkeypatch, base, ranges=EQ61_RANGES, **kw):
    """synthesize_rule with workers=2 honoured at test sizes (the 2^17 floor lowered) and a lost helper
    an error: the first two blocks always go to the helper, so this runs the pool for real."""
    from core.studies.synthesis import parallel

    monkeypatch.setattr(parallel, "PARALLEL_MIN_SAMPLES", 1)
    assert parallel.resolve_workers(2, kw["samples"]) == 2
    with warnings.catch_warnings():
        warnings.simplefilter("error", parallel.HelperLostWarning)
        return synthesize_rule(base, ranges, workers=2, **kw)


def test_two_process_pass_one_gives_the_serial_rule(monkeypatch):
    """Pass 1 shared by the driver and a helper process (4 blocks of 1024) gives the serial rule: exponents,
    coefficient, r^2 and percentiles identical to 1e-12 (the same blocks are evaluated by the same code)."""
    kw = dict(terms=EQ61_TERMS, samples=4096, seed=4, block=1024)
    serial = synthesize_rule(arctic(), EQ61_RANGES, workers=1, **kw)
    pooled = _pooled_rule(monkeypatch, arctic(), **kw)
    assert np.allclose(pooled.exponents, serial.exponents, rtol=0, atol=1e-12)
    assert pooled.coefficient == pytest.approx(serial.coefficient, rel=1e-12)
    assert pooled.r2 == pytest.approx(serial.r2, abs=1e-12)
    assert pooled.error_percent == serial.error_percent
    assert pooled.refusals == serial.refusals and pooled.fitted == serial.fitted


def test_workers_default_shares_pass_one_from_four_blocks_on_two_cores_and_refuses_zero(monkeypatch):
    """resolve_workers: None gives min(2, usable cores) processes from 2^18 samples and 1 below; an explicit
    count is honoured from 2^17 samples; workers = 0 is refused naming the field. Exact integers."""
    from core.studies.synthesis import AUTO_MIN_SAMPLES, PARALLEL_MIN_SAMPLES, parallel, resolve_workers

    assert AUTO_MIN_SAMPLES == 2**18 and PARALLEL_MIN_SAMPLES == 2**17
    for cores, auto in ((1, 1), (2, 2), (8, 2)):
        monkeypatch.setattr(parallel, "usable_cores", lambda c=cores: c)
        assert resolve_workers(None, AUTO_MIN_SAMPLES) == auto
        assert resolve_workers(None, 10**7) == auto
        assert resolve_workers(None, AUTO_MIN_SAMPLES - 1) == 1
    assert resolve_workers(2, PARALLEL_MIN_SAMPLES - 1) == 1
    assert resolve_workers(2, PARALLEL_MIN_SAMPLES) == 2
    with pytest.raises(PhysicalInputError) as e:
        resolve_workers(0, 10)
    assert e.value.field == "workers"


def test_pass_one_in_pieces_counts_the_serial_refusals(monkeypatch):
    """Friction up to 2.5 at beta 20-40 deg (friction lock, eq 13) and floes below 2 H (not plates): the
    pooled pass 1 (blocks cut into pieces, joined again) counts the same refusals per reason and fits
    the same samples as the serial one; exponents to 1e-12."""
    base = rigid_arctic(floe=FloeParams(diameter_m=300.0, thickness_m=5.0))
    rng = {"stem_angle_rad": Range(np.radians(20.0), np.radians(40.0)), "friction": Range(0.0, 2.5),
           "floe.diameter_m": Range(1.0, 60.0), "speed_m_s": Range(1.0, 5.0), "kappa": Range(0.1, 1.0)}
    kw = dict(terms=("kappa", "sin_stem_angle", "speed_m_s", "floe_mass_factor"), samples=2**11, seed=4, block=512)
    serial = synthesize_rule(base, rng, workers=1, **kw)
    pooled = _pooled_rule(monkeypatch, base, rng, **kw)
    assert serial.refusals.get("friction_lock", 0) > 0 and serial.refusals.get("floe_not_plate", 0) > 0
    assert pooled.refusals == serial.refusals and pooled.fitted == serial.fitted
    assert np.allclose(pooled.exponents, serial.exponents, rtol=0, atol=1e-12)
    assert pooled.error_percent == serial.error_percent


def test_pass_one_shared_with_a_spawned_helper_gives_the_serial_rule(monkeypatch):
    """The spawn start method (used when the caller runs other threads, e.g. the service) gives the
    serial rule too: exponents to 1e-12, percentiles identical (the same blocks, the same code)."""
    from core.studies.synthesis import parallel

    monkeypatch.setattr(parallel, "start_method", lambda: "spawn")
    kw = dict(terms=EQ61_TERMS, samples=4096, seed=5, block=512)
    serial = synthesize_rule(rigid_arctic(), EQ61_RANGES, workers=1, **kw)
    pooled = _pooled_rule(monkeypatch, rigid_arctic(), **kw)
    assert np.allclose(pooled.exponents, serial.exponents, rtol=0, atol=1e-12)
    assert pooled.error_percent == serial.error_percent
    assert pooled.fitted == serial.fitted
