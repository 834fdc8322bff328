"""core/headon/analytical.py: the single-case driver and the batch path (docs/theory.md §2-5), fast.

What the driver adds to the oscillators and roots is checked against the physics it states:
the indentation law F_n = keq (u_x sin b - u_z cos b) of eq 3 on the returned histories (the ship's
surge displacement integrated here from the returned surge velocity; for a floe, minus the floe's
motion), the momentum balance M (1+dx) dv/dt = -G_mu2 F_n (eq 12), the force components of eq 13,
the eq 61 deviation, the eq 70 correction and its warnings, and the mass-shape wiring of the modes.
Tolerances per test.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid

from core.constants import KNOT
from core.errors import PhysicalInputError
from core.headon.analytical import (
    CrushingLaw,
    fmax_batch,
    solve_headon,
    with_mode_mass_shape,
)
from core.headon.energy import (
    c2_correction_factor,
    energy_fmax_n,
    normal_kinetic_energy_j,
)
from core.headon.girder import consistent_shape, station_grid
from core.headon.one_line import one_line_fmax_n
from core.headon.system import FloeParams
from tests.conftest import arctic


def _g(p):
    b = p.stem_angle_rad
    return math.cos(b) - p.friction * math.sin(b), math.sin(b) + p.friction * math.cos(b)


@pytest.mark.parametrize("over", [dict(kappa=0.3, bending_modes=2),
                                  dict(kappa=0.5, bending_modes=1, floe=FloeParams(200.0, 4.0))])
def test_histories_satisfy_the_indentation_law_eq3_and_the_surge_momentum_eq12(over):
    """On the returned history (4001 points): F_n = keq ((x_ship - x_floe) sin b - (u_z,bow + u_iz) cos b)
    with x from the returned velocities by the trapezoid rule (1e-6 of Fmax), u_z,bow = z + (L/2) th +
    sum w_nc q_n the returned bow heave (eq 30); M (1+dx) (v0 - v(t)) = G_mu2 int F_n dt (1e-6 of the
    momentum change); F_z = G_mu1 F_n, F_x = -G_mu2 F_n (eq 13, 1e-12)."""
    p = arctic(**over)
    sol = solve_headon(p, mass_distribution="uniform")
    h = sol.history(4001)
    t = h["time_s"]
    assert t[0] == 0.0 and t[-1] == sol.contact_duration_s and t.size == 4001
    assert sol.history()["time_s"].size == 201  # the default resolution
    f = h["normal_force_n"]
    g1, g2 = _g(p)
    np.testing.assert_allclose(h["vertical_force_n"], g1 * f, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(h["longitudinal_force_n"], -g2 * f, rtol=1e-12, atol=1e-9)
    bow = h["heave_m"] + p.length_m / 2 * h["pitch_rad"]
    mz = p.mass_kg * (1 + p.added_mass_heave)
    for n in range(1, p.bending_modes + 1):
        bow = bow + (-1) ** (n + 1) * 2 / math.sqrt(mz) * h[f"mode{n}_coordinate"]
    np.testing.assert_allclose(h["bow_heave_m"], bow, rtol=0, atol=1e-12 * np.max(np.abs(bow)))
    still = np.zeros_like(t)  # infinite ice does not move
    x_rel = cumulative_trapezoid(h["surge_velocity_m_s"] - h.get("floe_surge_velocity_m_s", still), t, initial=0.0)
    uz = h["bow_heave_m"] + h.get("floe_edge_heave_m", still)
    b = p.stem_angle_rad
    f_law = p.keq_n_m * (x_rel * math.sin(b) - uz * math.cos(b))
    assert np.max(np.abs(f_law - f)) < 1e-6 * sol.fmax_n
    impulse = cumulative_trapezoid(f, t, initial=0.0)
    dv = p.speed_m_s - h["surge_velocity_m_s"]
    assert np.max(np.abs(p.mass_kg * (1 + p.added_mass_surge) * dv - g2 * impulse)) < 1e-6 * g2 * impulse[-1]
    assert sol.params_speed == p.speed_m_s
    assert ("floe_edge_heave_m" in h) == (p.floe is not None)


def test_solution_scalars_eq13_eq61():
    """fmax_n is the peak of the history (Newton-refined; 1e-9 above the 20001-point sample maximum at
    most), at time_of_max_s; F_z = G_mu1 Fmax; eq 61's value is one_line_fmax_n(kappa, beta, M, Awp, v)
    and the deviation 100 (F61 - Fmax)/Fmax."""
    p = arctic(kappa=0.2)
    sol = solve_headon(p, mass_distribution="uniform")
    h = sol.history(20001)
    assert h["normal_force_n"].max() <= sol.fmax_n * (1 + 1e-12)
    assert h["normal_force_n"].max() >= sol.fmax_n * (1 - 1e-6)
    assert float(sol.modal.force_n(np.array([sol.time_of_max_s]))[0, 0]) == pytest.approx(sol.fmax_n, rel=1e-12)
    g1, _ = _g(p)
    assert sol.fmax_vertical_n == pytest.approx(g1 * sol.fmax_n, rel=1e-12)
    ol = float(one_line_fmax_n(0.2, p.stem_angle_rad, p.mass_kg, p.waterplane_area_m2, p.speed_m_s))
    assert sol.one_line_fmax_n == pytest.approx(ol, rel=1e-9)
    assert sol.one_line_deviation_percent == pytest.approx(100 * (ol - sol.fmax_n) / sol.fmax_n, rel=1e-9)
    assert sol.one_line_in_validity_range and sol.warnings == ()
    assert sol.c2_factor == 1.0 and sol.c2_corrected_fmax_n == sol.fmax_n
    assert sol.c2_law_exponent is None and sol.energy_fmax_n is None and sol.energy_fmax_c2_05_n is None


def test_envelope_times_cover_the_contact_at_64_points_per_shortest_period():
    """The envelope grid spans (0, t_end) with at least 512 and at least 64 points per shortest period."""
    sol = solve_headon(arctic(kappa=0.2, bending_modes=3), mass_distribution="uniform")
    t = sol.envelope_times_s
    n_min = sol.contact_duration_s * sol.modal.omega_j[0].max() / (2 * np.pi) * 64
    assert t[0] == 0.0 and t[-1] == sol.contact_duration_s and t.size >= max(512, n_min)
    assert t.size <= max(512, n_min) + 1


@pytest.mark.parametrize("c2, linear", [(0.5, True), (0.7, False)])
def test_crushing_law_gives_the_eq70_correction_and_the_energy_method_eqs_65_69(c2, linear):
    """With C1: factor = eq 70's c2_correction_factor(C1, C2, alpha, beta, T_n), T_n = eq 65's
    normal_kinetic_energy_j(M, dx, v, beta); the corrected Fmax = factor Fmax; the energy method at C2
    and at 0.5; C2 != 0.5 leaves eq 61's range and warns twice (range, linear history). 1e-12."""
    p = arctic(kappa=0.2)
    sol = solve_headon(p, crushing=CrushingLaw(c1_pa=3e6, c2=c2), mass_distribution="uniform")
    t_n = normal_kinetic_energy_j(p.mass_kg, p.added_mass_surge, p.speed_m_s, p.stem_angle_rad)
    fac = float(c2_correction_factor(3e6, c2, p.waterline_angle_rad, p.stem_angle_rad, t_n))
    assert sol.c2_factor == pytest.approx(fac, rel=1e-12)
    assert sol.c2_corrected_fmax_n == pytest.approx(fac * sol.fmax_n, rel=1e-12)
    assert sol.energy_fmax_n == pytest.approx(float(energy_fmax_n(3e6, c2, p.waterline_angle_rad, p.stem_angle_rad, t_n)),
                                              rel=1e-12)
    assert sol.energy_fmax_c2_05_n == pytest.approx(
        float(energy_fmax_n(3e6, 0.5, p.waterline_angle_rad, p.stem_angle_rad, t_n)), rel=1e-12)
    assert sol.c2_law_exponent == c2
    assert sol.one_line_in_validity_range == linear
    assert len(sol.warnings) == (0 if linear else 2)


def test_nonlinear_crushing_warns_with_the_whole_sentences():
    """C2 = 0.7: the two warnings, checked whole (start and end): they are shown to the user as they are."""
    sol = solve_headon(arctic(kappa=0.2), crushing=CrushingLaw(c1_pa=3e6, c2=0.7), mass_distribution="uniform")
    assert sol.warnings[0].startswith("eq 61 is used outside") and sol.warnings[0].endswith("C2 = 0.5)")
    assert sol.warnings[1].startswith("C2 != 0.5: the analytical") and sol.warnings[1].endswith("applies eq 70")


def test_the_floe_is_pushed_ahead_eq31():
    """A finite floe moves forward (its surge velocity G_mu2 int F_n / m_ix > 0) once contact starts."""
    h = solve_headon(arctic(kappa=0.5, floe=FloeParams(200.0, 4.0)), mass_distribution="uniform").history(401)
    assert np.all(h["floe_surge_velocity_m_s"][1:] > 0) and h["floe_surge_velocity_m_s"][0] == 0.0


def test_c2_within_1e_12_of_a_half_counts_as_linear():
    sol = solve_headon(arctic(kappa=0.2), crushing=CrushingLaw(c1_pa=3e6, c2=0.5 + 1e-13), mass_distribution="uniform")
    assert sol.one_line_in_validity_range and sol.warnings == ()


def test_finite_floe_is_outside_eq61s_range_and_warns():
    sol = solve_headon(arctic(kappa=0.2, floe=FloeParams(300.0, 5.0)), mass_distribution="uniform")
    assert not sol.one_line_in_validity_range and len(sol.warnings) == 1
    assert sol.warnings[0].startswith("eq 61 is used outside") and "infinite ice" in sol.warnings[0]


def test_kappa_outside_eq61_range_warns():
    sol = solve_headon(arctic(kappa=1.5), mass_distribution="uniform")
    assert not sol.one_line_in_validity_range and len(sol.warnings) == 1


def test_batch_params_refused_by_the_single_case_driver():
    with pytest.raises(ValueError):
        solve_headon(arctic(kappa=np.array([0.2, 0.3])), mass_distribution="uniform")


def test_station_history_interpolates_the_girder_amplitudes():
    """station_history(x', t): at a grid station the sine series of that station's amplitudes; halfway
    between two stations their mean (linear interpolation). 1e-12 of the peak."""
    sol = solve_headon(arctic(kappa=0.2), mass_distribution="uniform")
    t = np.linspace(0.0, sol.contact_duration_s, 50)
    basis = np.sin(np.outer(t, sol.modal.omega_j[0]))
    g = sol.girder
    q, m = sol.station_history(float(g.x_over_l[60]), t)
    np.testing.assert_allclose(q, basis @ g.shear[:, 60], rtol=0, atol=1e-12 * sol.envelope.peak_shear_n)
    np.testing.assert_allclose(m, basis @ g.moment[:, 60], rtol=0, atol=1e-12 * sol.envelope.peak_moment_nm)
    xm = 0.5 * float(g.x_over_l[60] + g.x_over_l[61])
    q, m = sol.station_history(xm, t)
    np.testing.assert_allclose(q, basis @ (0.5 * (g.shear[:, 60] + g.shear[:, 61])), rtol=0,
                               atol=1e-9 * sol.envelope.peak_shear_n)
    np.testing.assert_allclose(m, basis @ (0.5 * (g.moment[:, 60] + g.moment[:, 61])), rtol=0,
                               atol=1e-9 * sol.envelope.peak_moment_nm)


def test_mass_distribution_selects_the_modes_and_the_girder_distribution():
    """"consistent" (default): the modes are orthogonalised against 1 + c P2 with c from R_th, the girder
    distribution is consistent and its properties give back R_th and R_A2 (trapezoid on 101 stations,
    O(h^2): 1e-3, observed 1.8e-4); "uniform":
    the report's modes and distribution; n_stations sets the girder grid."""
    p = arctic(kappa=0.2, pitch_gyradius=0.9, waterplane_gyradius=1.1)
    con = solve_headon(p, n_stations=101)
    assert con.distribution.kind == "consistent" and con.girder.x_over_l.size == 101
    x = station_grid(101)
    np.testing.assert_allclose(con.params.mode_mass_shape, consistent_shape(x, 0.9, "r"), rtol=1e-13)
    np.testing.assert_array_equal(con.params.mode_grid, x)
    assert con.system.mode_shapes is not None
    assert con.distribution_properties["mass"]["gyradius"] == pytest.approx(0.9, abs=1e-3)
    assert con.distribution_properties["breadth"]["gyradius"] == pytest.approx(1.1, abs=1e-3)
    uni = solve_headon(p, mass_distribution="uniform")
    assert uni.distribution.kind == "uniform" and uni.system.mode_shapes is None and uni.params is p
    assert uni.girder.x_over_l.size == 201 and solve_headon(p).params.mode_grid.size == 201  # default stations
    assert uni.distribution_properties["mass"]["gyradius"] == pytest.approx(1.0, abs=1e-3)


def test_with_mode_mass_shape_wiring():
    """uniform or a rigid hull: the params unchanged; consistent: 1 + c P2 of each case's R_th, and
    R_A2 is validated too (field named); tabulated: the table's mass shape on the stations."""
    p = arctic(bending_modes=1)
    assert with_mode_mass_shape(p, "uniform") is p
    rigid = arctic(bending_modes=0, hull_stiffness_lambda=None)
    assert with_mode_mass_shape(rigid, "consistent") is rigid
    q = with_mode_mass_shape(arctic(bending_modes=1, pitch_gyradius=np.array([0.9, 1.2])), "consistent", n_stations=51)
    x = station_grid(51)
    np.testing.assert_allclose(q.mode_mass_shape, consistent_shape(x, np.array([0.9, 1.2]), "r"), rtol=1e-13)
    with pytest.raises(PhysicalInputError) as e:
        with_mode_mass_shape(arctic(bending_modes=1, waterplane_gyradius=1.5), "consistent")
    assert e.value.field == "ship.waterplane_gyradius"
    with pytest.raises(PhysicalInputError) as e:
        with_mode_mass_shape(arctic(bending_modes=1, pitch_gyradius=0.7), "consistent")
    assert e.value.field == "ship.pitch_gyradius"
    assert with_mode_mass_shape(p, "consistent").mode_grid.size == 201  # default stations
    tab = with_mode_mass_shape(p, "tabulated", table=([0.0, 1.0], [1.0, 3.0], [1.0, 1.0]), n_stations=11)
    x = station_grid(11)
    # m = 1 + 2 x' scaled to unit mean (mean 2): (1 + 2 x') / 2
    np.testing.assert_allclose(tab.mode_mass_shape, (1 + 2 * x) / 2, rtol=1e-12)
    np.testing.assert_array_equal(tab.mode_grid, x)


@pytest.mark.parametrize("dist", ["uniform", "consistent"])
def test_fmax_batch_equals_single_cases(dist):
    """fmax_batch with the same mass distribution gives solve_headon's Fmax, time of max and contact end
    per case (1e-10, 1e-8, 1e-10) for cases with bending modes."""
    kappas = np.array([0.1, 0.7])
    system, _, peak = fmax_batch(arctic(kappa=kappas, bending_modes=2, speed_m_s=3 * KNOT), mass_distribution=dist)
    assert (system.mode_shapes is None) == (dist == "uniform")
    for i, k in enumerate(kappas):
        one = solve_headon(arctic(kappa=float(k), bending_modes=2, speed_m_s=3 * KNOT), mass_distribution=dist)
        assert peak.fmax_n[i] == pytest.approx(one.fmax_n, rel=1e-10)
        assert peak.time_of_max_s[i] == pytest.approx(one.time_of_max_s, rel=1e-8)
        assert peak.contact_end_s[i] == pytest.approx(one.contact_duration_s, rel=1e-10)


def test_fmax_batch_defaults_to_the_reports_uniform_modes():
    """fmax_batch's default mass distribution is "uniform": no mode shapes, the same Fmax as asked for explicitly."""
    p = arctic(kappa=np.array([0.1, 0.7]), bending_modes=2)
    system, _, peak = fmax_batch(p)
    assert system.mode_shapes is None
    np.testing.assert_array_equal(peak.fmax_n, fmax_batch(p, mass_distribution="uniform")[2].fmax_n)


def test_tabulated_distribution_reaches_the_girder_and_the_modes():
    """mass_distribution="tabulated" with m proportional to 1 + x' (scaled to M, eq 43's m(x) with added mass):
    the girder's sectional mass is M (1+dz)/L (1 + x')/1.5 and the modes are orthogonalised against the
    same shape (1 + x')/1.5 on the stations (1e-12)."""
    p = arctic(kappa=0.3, bending_modes=2)
    sol = solve_headon(p, mass_distribution="tabulated", table=([0.0, 1.0], [1.0, 2.0], [10.0, 10.0]))
    x = station_grid(201)
    assert sol.distribution.kind == "tabulated"
    np.testing.assert_allclose(sol.distribution.mass_kg_m,
                               p.mass_kg * (1 + p.added_mass_heave) / p.length_m * (1 + x) / 1.5, rtol=1e-12)
    np.testing.assert_allclose(sol.params.mode_mass_shape, (1 + x) / 1.5, rtol=1e-12)
    assert sol.system.mode_shapes is not None


def test_fmax_batch_with_a_table_equals_the_single_case():
    """fmax_batch passes the table on: a tabulated batch gives solve_headon's tabulated Fmax (1e-10)."""
    table = ([0.0, 1.0], [1.0, 2.0], [10.0, 10.0])
    _, _, peak = fmax_batch(arctic(kappa=np.array([0.3]), bending_modes=2), mass_distribution="tabulated", table=table)
    one = solve_headon(arctic(kappa=0.3, bending_modes=2), mass_distribution="tabulated", table=table)
    assert peak.fmax_n[0] == pytest.approx(one.fmax_n, rel=1e-10)
