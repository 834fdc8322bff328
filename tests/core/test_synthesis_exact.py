"""docs/theory.md §10: the synthesis' exact model on a block, the driver's passes and pass 1's pool (issue 18).

Expected values are written here from the formulas of the docstrings (core/studies/synthesis/*.py)
and docs/theory.md §10: the terms (eqs 13, 29, 31, 52), the refusal conditions (G_mu1 <= 0, eq 13;
kappa > MAX_KAPPA; D < 2 H and G_i = 5 G_mu1 + s 4 (H/D) G_mu2 <= 0, eqs 31-37; the P2 family's
gyradius bounds), eq 61 = 0.766 kappa^0.4 sin^0.2 beta sqrt(M rho_w g Awp) v. Targets are compared
with the single-case solver or the batch solver on the accepted cases alone. Tolerances per test.
Sample counts are small (tens to a few thousand) so the file runs in seconds.
"""

from __future__ import annotations

import numpy as np
import pytest

from core.constants import RHO_W, G
from core.headon.analytical import fmax_batch, solve_headon
from core.headon.system import MAX_KAPPA, FloeParams, PhysicalInputError
from core.studies.synthesis import (
    Range,
    case_batch,
    draw_samples,
    evaluate_exact,
    floe_mass_kg,
    term_values,
)
from core.studies.synthesis import exact as exact_mod
from tests.conftest import arctic


def rigid_arctic(**kw):
    return arctic(bending_modes=0, hull_stiffness_lambda=None, **kw)


def g_mu(beta, mu):
    """eq 13: G_mu1 = cos beta - mu sin beta, G_mu2 = sin beta + mu cos beta."""
    return np.cos(beta) - mu * np.sin(beta), np.sin(beta) + mu * np.cos(beta)


def eq61(kappa, beta, m, awp, v):
    return 0.766 * kappa**0.4 * np.sin(beta) ** 0.2 * np.sqrt(m * RHO_W * G * awp) * v


# --- terms ------------------------------------------------------------------------------------
def test_every_term_is_its_stated_si_quantity_per_case():
    """All nine terms on 3 cases with beta, v, lambda, L (geosim), M and the floe's own added mass and
    density varied: kappa = keq/(rho_w g Awp), sin beta, tan beta, M rho_w g Awp, v, M/m_floe,
    mu/(1+mu) with m_floe = (1 + dx_floe) pi rho_i H D^2/4, lambda, L. Relative 1e-12."""
    floe = FloeParams(diameter_m=np.array([50.0, 80.0, 120.0]), thickness_m=1.5, density_kg_m3=np.array([880.0, 900.0, 920.0]),
                      added_mass_surge=0.2)
    base = arctic(floe=floe)
    smp = {"stem_angle_rad": np.radians([20.0, 30.0, 45.0]), "speed_m_s": np.array([1.0, 2.5, 4.0]),
           "hull_stiffness_lambda": np.array([10.0, 25.0, 60.0]), "geosim_scale": np.array([0.5, 1.0, 1.5]),
           "keq_n_m": np.array([2e6, 5e6, 9e6])}
    p = case_batch(base, smp)
    names = ("kappa", "sin_stem_angle", "tan_stem_angle", "displacement_buoyancy", "speed_m_s", "mass_ratio",
             "floe_mass_factor", "hull_stiffness_lambda", "length_m")
    t = term_values(p, names)
    s = smp["geosim_scale"]
    awp, mass, length = 3900.0 * s**2, 38030e3 * s**3, 196.6 * s
    m_floe = 1.2 * np.pi * np.array([880.0, 900.0, 920.0]) * 1.5 * np.array([50.0, 80.0, 120.0]) ** 2 / 4
    mu = m_floe / mass
    want = np.column_stack([smp["keq_n_m"] / (RHO_W * G * awp), np.sin(smp["stem_angle_rad"]), np.tan(smp["stem_angle_rad"]),
                            mass * RHO_W * G * awp, smp["speed_m_s"], mass / m_floe, mu / (1 + mu),
                            smp["hull_stiffness_lambda"], length])
    assert t.shape == (3, 9)
    assert np.allclose(t, want, rtol=1e-12, atol=0)
    assert np.allclose(floe_mass_kg(p), m_floe, rtol=1e-12, atol=0)


def test_scalar_terms_are_broadcast_to_the_batch_and_no_terms_give_an_empty_matrix():
    """Only the speed sampled (4 cases): the constant terms (kappa, lambda, L of the base) are repeated
    on every row; no terms: shape (4, 0)."""
    p = case_batch(arctic(), {"speed_m_s": np.array([1.0, 2.0, 3.0, 4.0])})
    t = term_values(p, ("kappa", "hull_stiffness_lambda", "length_m", "speed_m_s"))
    assert t.shape == (4, 4)
    assert np.allclose(t[:, 0], 8e6 / (RHO_W * G * 3900.0), rtol=1e-12)
    assert np.array_equal(t[:, 1], np.full(4, 25.0)) and np.array_equal(t[:, 2], np.full(4, 196.6))
    assert np.array_equal(t[:, 3], [1.0, 2.0, 3.0, 4.0])
    assert term_values(p, ()).shape == (4, 0)


def test_floe_mass_uses_the_ships_surge_added_mass_when_the_floe_has_none():
    """m_floe = (1 + dx) pi rho_i H D^2 / 4 with the ship's dx = 0.05 and rho_i = 900 (the default). 1e-12."""
    p = arctic(floe=FloeParams(diameter_m=100.0, thickness_m=2.0))
    assert float(floe_mass_kg(p)) == pytest.approx(1.05 * np.pi * 900.0 * 2.0 * 100.0**2 / 4, rel=1e-12)


@pytest.mark.parametrize("term, base, word", [
    ("hull_stiffness_lambda", rigid_arctic(), "stiffness"),
    ("mass_ratio", arctic(), "floe"),
    ("beam_m", arctic(), "unknown"),
])
def test_terms_the_case_cannot_give_are_refused_naming_the_field(term, base, word):
    with pytest.raises(PhysicalInputError) as e:
        term_values(case_batch(base, {"speed_m_s": np.array([1.0, 2.0])}), (term,))
    assert e.value.field == "terms" and word in str(e.value)


# --- refusals counted before solving ----------------------------------------------------------
def test_prescreen_counts_each_refusal_once_in_the_stated_order():
    """ARCTIC (rigid) on a 50 m floe, ice_sign -1 (eq 32's sign), 2000 random samples of beta 25-35 deg,
    mu 1.2-2.0 (lock near cot beta), kappa 60-140 (limit 100), H 1-40 m. Each case is counted once,
    under the first of: friction_lock (G_mu1 <= 0), kappa_above_limit, floe_not_plate (D < 2 H),
    floe_edge_factor (5 G_mu1 - 4 (H/D) G_mu2 <= 0); all four occur; accepted = none of them. Exact counts."""
    base = rigid_arctic(floe=FloeParams(diameter_m=50.0, thickness_m=2.0, ice_sign=-1.0))
    rng = {"stem_angle_rad": Range(np.radians(25.0), np.radians(35.0)), "friction": Range(1.2, 2.0),
           "kappa": Range(60.0, 140.0), "floe.thickness_m": Range(1.0, 40.0)}
    s = draw_samples(rng, 2000, sampling="random", seed=3)
    ex = evaluate_exact(base, s, terms=("kappa", "speed_m_s"))
    g1, g2 = g_mu(s["stem_angle_rad"], s["friction"])
    h = s["floe.thickness_m"]
    lock = g1 <= 0
    kap = (s["kappa"] > MAX_KAPPA) & ~lock
    plate = (50.0 < 2 * h) & ~lock & ~kap
    edge = (5 * g1 - 4 * (h / 50.0) * g2 <= 0) & ~lock & ~kap & ~plate
    want = {"friction_lock": lock, "kappa_above_limit": kap, "floe_not_plate": plate, "floe_edge_factor": edge}
    assert all(v.sum() > 0 for v in want.values())
    assert ex.refusals == {k: int(v.sum()) for k, v in want.items()}
    assert np.array_equal(ex.accepted, ~(lock | kap | plate | edge))
    assert np.all(np.isnan(ex.target[~ex.accepted])) and np.all(np.isnan(ex.terms[~ex.accepted]))
    assert np.all(np.isnan(ex.fmax_normal_n[~ex.accepted]))
    assert np.all(ex.target[ex.accepted] > 0)


def test_floe_edge_factor_with_eq35s_printed_sign_never_refuses_a_free_bow():
    """ice_sign +1: G_i = 5 G_mu1 + 4 (H/D) G_mu2 > 0 whenever G_mu1 > 0, so with the same ranges as above
    but kappa 0.2-0.8 only friction lock and D < 2 H are counted. Exact counts."""
    base = rigid_arctic(floe=FloeParams(diameter_m=50.0, thickness_m=2.0))
    rng = {"stem_angle_rad": Range(np.radians(25.0), np.radians(35.0)), "friction": Range(1.2, 2.0),
           "kappa": Range(0.2, 0.8), "floe.thickness_m": Range(1.0, 40.0)}
    s = draw_samples(rng, 500, sampling="random", seed=4)
    ex = evaluate_exact(base, s, terms=("kappa",))
    lock = g_mu(s["stem_angle_rad"], s["friction"])[0] <= 0
    plate = (50.0 < 2 * s["floe.thickness_m"]) & ~lock
    assert ex.refusals == {"friction_lock": int(lock.sum()), "floe_not_plate": int(plate.sum())}
    assert np.array_equal(ex.accepted, ~(lock | plate))


GYRADIUS_RANGES = {"pitch_gyradius": Range(0.70, 0.85), "waterplane_gyradius": Range(1.25, 1.40)}


def _gyradius_case(modes, target, dist):
    s = draw_samples(GYRADIUS_RANGES, 64, sampling="random", seed=5)
    ex = evaluate_exact(arctic(bending_modes=modes, hull_stiffness_lambda=25.0), s, target=target, terms=("kappa",),
                        mass_distribution=dist)
    bad = (s["pitch_gyradius"] < np.sqrt(0.6)) | (s["waterplane_gyradius"] > np.sqrt(1.8))
    assert 0 < bad.sum() < 64
    return ex, bad


@pytest.mark.parametrize("modes, target", [(1, "fmax_normal_n"), (0, "moment_peak_nm")])
def test_gyradius_outside_the_p2_family_is_counted_where_the_consistent_shapes_are_used(modes, target):
    """c = 5 (R^2 - 1)/2 must lie in [-1, 2] (R_th >= sqrt(0.6), R_A2 <= sqrt(1.8)) where the consistent
    distribution shapes the modes (one mode) or the moment (moment target); R_th 0.70-0.85 and R_A2
    1.25-1.40 on 64 random samples. Exact counts."""
    ex, bad = _gyradius_case(modes, target, "consistent")
    assert ex.refusals == {"gyradius_outside_consistent_family": int(bad.sum())}
    assert np.array_equal(ex.accepted, ~bad)


@pytest.mark.parametrize("modes, dist", [(0, "consistent"), (1, "uniform")])
def test_gyradius_outside_the_p2_family_is_accepted_where_no_consistent_shape_is_used(modes, dist):
    """The same samples on a rigid ship with the force target, or with the uniform distribution: no
    shape depends on the P2 family, nothing is refused."""
    ex, _ = _gyradius_case(modes, "fmax_normal_n", dist)
    assert ex.refusals == {} and ex.accepted.all()


def test_non_positive_terms_are_counted_after_the_model_refusals():
    """Speed -1..3 m/s as a term, friction 0-2.5 at beta 30 deg: v <= 0 has no logarithm (non_positive),
    but a case that is also friction-locked (mu >= cot 30 deg) counts as friction_lock only. Exact counts."""
    rng = {"speed_m_s": Range(-1.0, 3.0), "friction": Range(0.0, 2.5)}
    s = draw_samples(rng, 400, sampling="random", seed=6)
    ex = evaluate_exact(rigid_arctic(), s, terms=("kappa", "speed_m_s"))
    lock = g_mu(np.radians(30.0), s["friction"])[0] <= 0
    neg = (s["speed_m_s"] <= 0) & ~lock
    assert lock.sum() > 0 and neg.sum() > 0 and (lock & (s["speed_m_s"] <= 0)).sum() > 0
    assert ex.refusals == {"friction_lock": int(lock.sum()), "non_positive": int(neg.sum())}
    assert np.array_equal(ex.accepted, ~(lock | neg))


def test_a_solved_non_positive_target_is_counted_non_positive():
    """Speed -2..-0.5 m/s (not a term): the bow moves away from the ice, the solver gives Fmax = 0,
    which has no logarithm: every case is counted non_positive, none accepted."""
    s = {"speed_m_s": np.linspace(-2.0, -0.5, 5)}
    ex = evaluate_exact(rigid_arctic(), s, terms=("kappa",))
    assert ex.refusals == {"non_positive": 5}
    assert not ex.accepted.any()
    assert np.all(np.isnan(ex.target)) and np.all(np.isnan(ex.fmax_normal_n))


def test_refusal_bounds_at_exact_ties():
    """The prescreen's bounds at float ties, as the solver's own checks: G_mu1 = cos 30 - cot(30) sin 30 = 0
    exactly is friction_lock (G_mu1 <= 0, eq 13); kappa = 100 = MAX_KAPPA exactly is accepted (> MAX
    refused); D = 2 H (10 m, 5 m) is a plate; G_i = 5 G_mu1 - 4 (H/D) G_mu2 = 0 exactly (ice_sign -1,
    mu found by a float search) is floe_edge_factor (G_i <= 0, eq 35); R_A2 = sqrt(1.8), c = 2.5 (R^2 - 1)
    = 2 exactly, is inside the P2 family (c > 2 refused). Exact counts."""
    beta = np.radians(30.0)
    mu_lock = np.cos(beta) / np.sin(beta)
    assert g_mu(beta, mu_lock)[0] == 0.0
    ex = evaluate_exact(rigid_arctic(), {"friction": np.array([mu_lock, 0.1]), "kappa": np.array([100.0, MAX_KAPPA])},
                        terms=("kappa",))
    assert ex.refusals == {"friction_lock": 1} and ex.accepted.tolist() == [False, True]
    mu_edge = 0.7868825707305726
    g1, g2 = g_mu(beta, mu_edge)
    assert 5.0 * g1 + (-1.0) * 4.0 * (5.0 / 10.0) * g2 == 0.0 and g1 > 0
    floe = rigid_arctic(floe=FloeParams(diameter_m=10.0, thickness_m=5.0, ice_sign=-1.0))
    ex = evaluate_exact(floe, {"friction": np.array([mu_edge, 0.1])}, terms=("kappa",))
    assert ex.refusals == {"floe_edge_factor": 1} and ex.accepted.tolist() == [False, True]
    r = np.sqrt(1.8)
    assert 2.5 * (r**2 - 1.0) == 2.0
    ex = evaluate_exact(arctic(), {"waterplane_gyradius": np.array([r, 1.0])}, terms=("kappa",))
    assert ex.refusals == {} and ex.accepted.all()


@pytest.mark.filterwarnings("ignore:invalid value encountered")  # eq 61 of kappa < 0 is NaN (not used)
def test_non_positive_terms_and_targets_are_summed_under_one_reason():
    """kappa -0.2 (term <= 0), v = 0 as a term (no logarithm), v = -1 with v not a term (the solver gives
    Fmax = 0): all three are non_positive, counted together; the fourth case is accepted."""
    smp = {"kappa": np.array([-0.2, 0.3, 0.3, 0.4]), "speed_m_s": np.array([1.0, 0.0, 1.0, 2.0])}
    ex = evaluate_exact(rigid_arctic(), smp, terms=("kappa", "speed_m_s"))
    assert ex.refusals == {"non_positive": 2} and ex.accepted.tolist() == [False, False, True, True]
    smp = {"kappa": np.array([-0.2, 0.3, 0.4]), "speed_m_s": np.array([1.0, -1.0, 2.0])}
    ex = evaluate_exact(rigid_arctic(), smp, terms=("kappa",))
    assert ex.refusals == {"non_positive": 2} and ex.accepted.tolist() == [False, False, True]


def test_a_tiny_positive_force_is_accepted():
    """v = 1e-9 m/s: F is linear in v (eq 39), about 1.4e-2 N, below 1 N but > 0: accepted, and equal to
    1e-9 times the force at 1 m/s (1e-9 relative)."""
    ex = evaluate_exact(rigid_arctic(), {"speed_m_s": np.array([1e-9, 1.0])}, terms=("kappa",))
    assert ex.accepted.all() and ex.refusals == {}
    assert ex.target[0] == pytest.approx(1e-9 * ex.target[1], rel=1e-9) and ex.target[0] < 1.0


# --- refusals found by the solver: bisection ---------------------------------------------------
TABLE = (np.linspace(0.0, 1.0, 11), 3.0e5 * (1.0 + 0.6 * np.sin(np.pi * np.linspace(0.0, 1.0, 11))),
         20.0 + 8.0 * np.linspace(0.0, 1.0, 11) * (1 - np.linspace(0.0, 1.0, 11)))


@pytest.mark.parametrize("modes, dist, table", [(0, "consistent", None), (1, "consistent", None), (1, "tabulated", TABLE)])
def test_bisection_isolates_exactly_the_cases_the_solver_refuses(modes, dist, table):
    """dz (heave added mass) -3..1 on 37 random cases of ARCTIC on floes of 40-120 m: 1 + dz <= 0 makes the
    oscillator non-physical (build_system refuses the whole batch, field "ship"). Bisection counts
    exactly those cases as model:ship, and the others equal the batch solver on them alone, with the
    same distribution (rigid; one mode, consistent or tabulated: the mode shapes depend on it) (1e-12)."""
    base = arctic(bending_modes=modes, hull_stiffness_lambda=25.0 if modes else None,
                  floe=FloeParams(diameter_m=80.0, thickness_m=2.0))
    rng = {"added_mass_heave": Range(-3.0, 1.0), "floe.diameter_m": Range(40.0, 120.0), "speed_m_s": Range(1.0, 4.0)}
    s = draw_samples(rng, 37, sampling="random", seed=7)
    ex = evaluate_exact(base, s, terms=("kappa", "speed_m_s", "floe_mass_factor"), mass_distribution=dist, table=table)
    bad = s["added_mass_heave"] <= -1.0
    assert 0 < bad.sum() < 37
    assert ex.refusals == {"model:ship": int(bad.sum())}
    assert np.array_equal(ex.accepted, ~bad)
    good = {k: v[~bad] for k, v in s.items()}
    want = fmax_batch(case_batch(base, good), mass_distribution=dist, table=table)[2].fmax_n
    assert np.allclose(ex.target[~bad], want, rtol=1e-12, atol=0)
    assert np.allclose(ex.fmax_normal_n[~bad], want, rtol=1e-12, atol=0)
    assert np.allclose(ex.terms[~bad, 1], good["speed_m_s"], rtol=1e-12)


def test_a_solver_error_without_a_field_is_counted_by_its_type_on_exactly_those_cases(monkeypatch):
    """A solver that raises FloatingPointError (no ``field``) whenever its batch holds a case with
    v > 3.5 m/s: the refused cases are exactly those (model:FloatingPointError), the others keep the
    real solver's values (1e-12)."""
    real = exact_mod._solve

    def flaky(p, *a, **k):
        if np.any(np.asarray(p.speed_m_s) > 3.5):
            raise FloatingPointError("flaky")
        return real(p, *a, **k)

    s = draw_samples({"speed_m_s": Range(1.0, 4.0), "kappa": Range(0.1, 1.0)}, 50, sampling="random", seed=8)
    want = evaluate_exact(rigid_arctic(), s, terms=("kappa",))
    monkeypatch.setattr(exact_mod, "_solve", flaky)
    ex = evaluate_exact(rigid_arctic(), s, terms=("kappa",))
    bad = s["speed_m_s"] > 3.5
    assert 0 < bad.sum() < 50
    assert ex.refusals == {"model:FloatingPointError": int(bad.sum())}
    assert np.array_equal(ex.accepted, ~bad)
    assert np.allclose(ex.target[~bad], want.target[~bad], rtol=1e-12, atol=0)


# --- targets and eq 61 ------------------------------------------------------------------------
def test_targets_equal_the_single_case_solver():
    """Three ARCTIC cases (one mode, consistent): fmax_normal_n is solve_headon's Fmax (1e-9), fmax_vertical_n
    is G_mu1 Fmax with G_mu1 = cos beta - mu sin beta (eq 13; 1e-9), moment_peak_nm is the envelope's
    peak |M| (1e-3, the batch refines 8 points per period by Newton, the envelope samples 64)."""
    smp = {"kappa": np.array([0.2, 0.5, 0.9]), "stem_angle_rad": np.radians([22.0, 30.0, 38.0]),
           "friction": np.array([0.0, 0.1, 0.3])}
    base = arctic()
    fn = evaluate_exact(base, smp, target="fmax_normal_n")
    fz = evaluate_exact(base, smp, target="fmax_vertical_n")
    mm = evaluate_exact(base, smp, target="moment_peak_nm")
    for i in range(3):
        sol = solve_headon(arctic(kappa=smp["kappa"][i], stem_angle_rad=smp["stem_angle_rad"][i], friction=smp["friction"][i]))
        g1 = np.cos(smp["stem_angle_rad"][i]) - smp["friction"][i] * np.sin(smp["stem_angle_rad"][i])
        assert fn.target[i] == pytest.approx(sol.fmax_n, rel=1e-9)
        assert fz.target[i] == pytest.approx(g1 * sol.fmax_n, rel=1e-9)
        assert mm.target[i] == pytest.approx(sol.envelope.peak_moment_nm, rel=1e-3)
        for ex in (fn, fz, mm):
            assert ex.fmax_normal_n[i] == pytest.approx(sol.fmax_n, rel=1e-9)


@pytest.mark.parametrize("dist", ["uniform", "tabulated"])
def test_moment_target_with_uniform_or_tabulated_distribution_equals_the_single_case_envelope(dist):
    """The moment target under the uniform distribution and under a table (mass and breadth not normalised:
    the shapes are m / integral m and b / integral b) equals solve_headon's envelope peak |M| with the same
    distribution (1e-3) for two geosims."""
    kw = dict(mass_distribution=dist, table=TABLE if dist == "tabulated" else None)
    smp = {"geosim_scale": np.array([0.8, 1.3]), "kappa": np.array([0.3, 0.3])}
    ex = evaluate_exact(arctic(), smp, target="moment_peak_nm", **kw)
    for i, s in enumerate(smp["geosim_scale"]):
        p = arctic(kappa=0.3, length_m=196.6 * s, mass_kg=38030e3 * s**3, waterplane_area_m2=3900.0 * s**2)
        p = type(p)(**{**p.__dict__, "keq_n_m": 0.3 * RHO_W * G * 3900.0 * s**2})
        sol = solve_headon(p, **kw)
        assert ex.target[i] == pytest.approx(sol.envelope.peak_moment_nm, rel=1e-3)


def test_eq61_values_and_validity_flags_on_every_case():
    """eq 61 = 0.766 kappa^0.4 sin^0.2 beta sqrt(M rho_w g Awp) v on every sample (accepted or not; 1e-12);
    in range iff 20 <= beta <= 40 deg and 0.1 <= kappa <= 1 on infinite ice; on a floe never."""
    smp = {"stem_angle_rad": np.radians([15.0, 20.0, 30.0, 40.0, 45.0, 30.0, 30.0]),
           "kappa": np.array([0.5, 0.5, 0.05, 1.0, 0.5, 1.2, 0.3]), "geosim_scale": np.linspace(0.6, 1.8, 7),
           "speed_m_s": np.linspace(1.0, 4.0, 7), "friction": np.array([0.1, 0.1, 0.1, 0.1, 3.0, 0.1, 0.1])}
    ex = evaluate_exact(rigid_arctic(), smp, terms=("kappa",))
    s = smp["geosim_scale"]
    want = eq61(smp["kappa"], smp["stem_angle_rad"], 38030e3 * s**3, 3900.0 * s**2, smp["speed_m_s"])
    assert np.allclose(ex.eq61_n, want, rtol=1e-12, atol=0)
    assert ex.eq61_in_range.tolist() == [False, True, False, True, False, False, True]
    assert not ex.accepted[4]  # friction lock, eq 61 still given
    on_floe = evaluate_exact(rigid_arctic(floe=FloeParams(300.0, 2.0)), smp, terms=("kappa",))
    assert on_floe.eq61_in_range.shape == (7,) and not on_floe.eq61_in_range.any()
    assert np.allclose(on_floe.eq61_n, want, rtol=1e-12, atol=0)


@pytest.mark.parametrize("base, kw, field", [
    (arctic(bending_modes=9), {}, "ship.bending_modes"),
    (arctic(bending_modes=-1), {}, "ship.bending_modes"),
    (arctic(hull_stiffness_lambda=None), {}, "ship.hull_stiffness_lambda"),
    (arctic(), {"mass_distribution": "parabolic"}, "ship.mass_distribution"),
    (arctic(), {"mass_distribution": "tabulated"}, "ship.mass_distribution"),
    (arctic(), {"target": "fmax_x_n"}, "target"),
])
def test_structure_refusals_concern_the_whole_batch_and_name_the_field(base, kw, field):
    with pytest.raises(PhysicalInputError) as e:
        evaluate_exact(base, {"speed_m_s": np.array([1.0, 2.0])}, **kw)
    assert e.value.field == field


def test_the_largest_mode_count_and_a_rigid_hull_without_stiffness_are_accepted():
    """bending_modes = MAX_BENDING_MODES is inside 0..MAX; 0 modes need no hull stiffness."""
    from core.constants import MAX_BENDING_MODES

    ex = evaluate_exact(arctic(bending_modes=MAX_BENDING_MODES), {"speed_m_s": np.array([2.0])}, mass_distribution="uniform")
    assert ex.accepted.all()
    assert evaluate_exact(rigid_arctic(), {"speed_m_s": np.array([2.0])}).accepted.all()


def test_a_zero_speed_case_has_no_force_and_is_counted_non_positive():
    """v = 0 exactly when v is not a term: no contact, Fmax = 0 exactly (the peak search's zero-speed
    case), which has no logarithm: refused as ``non_positive``; the refusal counts add up to the refused
    cases. (Before the peak search's zero-speed fix this case came back as NaN.)"""
    s = {"speed_m_s": np.array([0.0, 1.0, 2.0, 0.0, 3.0])}
    ex = evaluate_exact(rigid_arctic(), s, terms=("kappa",))
    assert np.array_equal(ex.accepted, s["speed_m_s"] > 0)
    assert ex.refusals == {"non_positive": 2}
    assert sum(ex.refusals.values()) == int((~ex.accepted).sum())


def test_a_case_solved_without_a_finite_value_is_counted_non_finite(monkeypatch):
    """A case that the solver returns as NaN without raising (no such case of the model is known since
    the zero-speed fix; the count guards the bookkeeping) is refused and counted ``non_finite``, so the
    refusal counts add up to the refused cases."""
    solve = exact_mod._solve

    def nan_for_the_second_case(p, *args):
        t, f = solve(p, *args)
        t, f = np.array(t, dtype=float), np.array(f, dtype=float)
        t[np.asarray(p.speed_m_s) == 2.0] = np.nan
        return t, f

    monkeypatch.setattr(exact_mod, "_solve", nan_for_the_second_case)
    s = {"speed_m_s": np.array([1.0, 2.0, 3.0])}
    ex = evaluate_exact(rigid_arctic(), s, terms=("kappa",))
    assert ex.accepted.tolist() == [True, False, True]
    assert ex.refusals == {"non_finite": 1}
