"""docs/theory.md §8: the report's head-on validation targets (M.V. ARCTIC, Tables 1-2, Figs 6-28).

Tolerances are the ones docs/theory.md §8 states; each test names the figure or table it reproduces.
The report's own uniform mass distribution is used where the figure comes from the report.
"""

from __future__ import annotations

import numpy as np
import pytest

from core.constants import KNOT
from core.contact import kappa_from_keq, omega_heave_rad_s
from core.headon.analytical import CrushingLaw, fmax_batch, solve_headon
from core.headon.energy import c2_correction_factor, normal_kinetic_energy_j
from core.headon.system import FloeParams
from tests.conftest import arctic


def fmax_mn(params, **kw):
    return solve_headon(params, mass_distribution="uniform", **kw).fmax_n / 1e6


def test_arctic_omega_and_kappa_table2():
    """Omega = 1.015 1/s (0.1 %) and kappa = 0.20 (two printed digits) for keq = 8 MN/m."""
    omega = float(omega_heave_rad_s(38030e3, 3900.0))
    assert omega == pytest.approx(1.015, rel=1e-3)
    assert round(float(kappa_from_keq(8e6, 3900.0)), 2) == 0.20


@pytest.mark.parametrize("kappa, report_peak_mn", [(0.05, 13.0), (0.2, 23.0), (0.5, 32.0)])
def test_arctic_vertical_force_peaks_fig10(kappa, report_peak_mn):
    """Fig 10: vertical bow force peaks roughly 13 / 23 / 32 MN at 4 kn; tolerance 10 %."""
    sol = solve_headon(arctic(kappa=kappa), mass_distribution="uniform")
    assert sol.fmax_vertical_n / 1e6 == pytest.approx(report_peak_mn, rel=0.10)


def test_arctic_frequencies_fig6_qualitative():
    """Fig 6: roots near heave, pitch and first bending, and a low 'beaching' root near 0.03 Hz."""
    sol = solve_headon(arctic(kappa=0.2), mass_distribution="uniform")
    f_hz = np.sort(sol.modal.omega_j[0]) / (2 * np.pi)
    assert f_hz[0] == pytest.approx(0.03, abs=0.005)
    sys = sol.system
    uncoupled = np.sort(np.sqrt(sys.omega2[0])) / (2 * np.pi)
    # each coupled root lies above the uncoupled pole below it (interlacing, eq 56-57)
    assert np.all(f_hz[1:] > uncoupled)


def test_arctic_rule_formula_eq61_close_at_kappa_0_2():
    """Section 3.5: eq 61 and the exact solution agree within a few % at the ARCTIC case (docs/theory.md: -0.7 %)."""
    sol = solve_headon(arctic(kappa=0.2), mass_distribution="uniform")
    assert sol.one_line_in_validity_range
    assert sol.one_line_deviation_percent == pytest.approx(-0.7, abs=0.3)


def test_rule_formula_eq61_exceeds_claimed_4_percent_at_beta_20_kappa_1():
    """docs/theory.md §4: the report's +-4 % claim fails at beta = 20 deg, kappa = 1 (found about +18 %).

    This documents the disagreement; the exact model is never tuned to the claim.
    """
    sol = solve_headon(arctic(kappa=1.0, stem_angle_rad=np.radians(20.0)), mass_distribution="uniform")
    assert 10.0 < sol.one_line_deviation_percent < 25.0


def test_geosim_exponents_fig21():
    """Fig 21: geosims 2L, L, L/2 at the same ice: force ~ L^1.7, moment ~ L^2.7 (+-0.15 in the exponent)."""
    scales = np.array([0.5, 1.0, 2.0])
    f, m = [], []
    for s in scales:
        p = arctic(length_m=196.6 * s, mass_kg=38030e3 * s**3, waterplane_area_m2=3900.0 * s**2)
        sol = solve_headon(p, mass_distribution="uniform")
        f.append(sol.fmax_n)
        m.append(sol.envelope.peak_moment_nm)
    f_exp = np.polyfit(np.log(scales), np.log(f), 1)[0]
    m_exp = np.polyfit(np.log(scales), np.log(m), 1)[0]
    assert f_exp == pytest.approx(1.7, abs=0.15)
    assert m_exp == pytest.approx(2.7, abs=0.15)


def test_friction_study_fig16_vertical_force_falls_10_percent_per_0_1():
    """Fig 16 / docs/theory.md §8: mu changes the (vertical) bow force by about 10 % per 0.1 in mu;
    eq 13 as printed gives a decrease (docs/theory.md §9). The vertical force F_z = G_mu1 F_n is the
    quantity: observed -9.6 % and -10.2 % per step; window -13 % .. -7 %. A sign error in G_mu1
    gives about -1 %, one in G_mu2 gives +2 % .. +8 %: both fail. (The normal force alone moves
    about -4 % per step and a G_mu1 sign error still moves it -6 %, so it cannot tell them apart.)"""
    fz = [solve_headon(arctic(friction=mu), mass_distribution="uniform").fmax_vertical_n for mu in (0.0, 0.1, 0.2)]
    per_step = np.diff(fz) / np.array(fz[:-1])
    assert np.all(per_step > -0.13) and np.all(per_step < -0.07), per_step


def test_hull_stiffness_study_fig18_negligible():
    """Fig 18: lambda has a negligible effect on the bow force (within 3 % of the rigid hull, lambda 10-100)."""
    rigid = fmax_mn(arctic(bending_modes=0, hull_stiffness_lambda=None))
    for lam in (10.0, 25.0, 100.0):
        assert fmax_mn(arctic(hull_stiffness_lambda=lam, bending_modes=3)) == pytest.approx(rigid, rel=0.03)


def test_finite_floe_monotone_to_infinite_figs26_27():
    """Figs 26-27: H = 5 m floes; Fmax rises monotonically with diameter towards the infinite-ice value."""
    infinite = fmax_mn(arctic())
    diam = [20.0, 50.0, 100.0, 200.0, 500.0, 1000.0, 3000.0]
    f = [fmax_mn(arctic(floe=FloeParams(diameter_m=d, thickness_m=5.0))) for d in diam]
    assert np.all(np.diff(f) > 0)
    assert f[0] < 0.8 * infinite
    assert f[-1] == pytest.approx(infinite, rel=0.02)
    assert f[-1] < infinite


@pytest.mark.parametrize("speed_kn, expected", [(2, 1.6), (4, 2.0), (6, 2.3), (8, 2.5)])
def test_c2_correction_eq70_fig28(speed_kn, expected):
    """Fig 28 / docs/theory.md §5: r(C2 = 0) for ARCTIC, C1 = 3 MPa, about 1.6/2.0/2.3/2.5 at 2-8 kn (5 %)."""
    t_n = normal_kinetic_energy_j(38030e3, 0.05, speed_kn * KNOT, np.radians(30.0))
    r = float(c2_correction_factor(3e6, 0.0, np.radians(30.0), np.radians(30.0), t_n))
    assert r == pytest.approx(expected, rel=0.05)
    assert 1.45 <= r <= 2.65  # the report's "1.5 to about 2.5"


def test_energy_method_force_below_analytical():
    """Section 3.6: the energy-method force is lower than the analytical one (C2 = 0.5)."""
    sol = solve_headon(arctic(), crushing=CrushingLaw(c1_pa=3e6, c2=0.5), mass_distribution="uniform")
    assert sol.energy_fmax_c2_05_n < sol.fmax_n


def test_uniform_distribution_leaves_stern_moment_section3():
    """docs/theory.md §3: the report's uniform distribution leaves about -220..+440 MNm at the free stern."""
    env = solve_headon(arctic(kappa=0.2), mass_distribution="uniform").envelope
    assert env.moment_min[0] / 1e6 == pytest.approx(-220.0, rel=0.05)
    assert env.moment_max[0] / 1e6 == pytest.approx(440.0, rel=0.05)


def test_girder_peak_locations_section9():
    """docs/theory.md §9: with the printed equations the moment envelope peaks near x'/L = 0.70."""
    env = solve_headon(arctic(kappa=0.2), mass_distribution="uniform").envelope
    assert env.x_over_l_of_peak_moment == pytest.approx(0.70, abs=0.03)


def test_consistent_moment_larger_and_further_aft_section3():
    """docs/theory.md §3: the consistent envelope is markedly larger than the uniform one and peaks further aft."""
    uni = solve_headon(arctic(kappa=0.2), mass_distribution="uniform").envelope
    con = solve_headon(arctic(kappa=0.2), mass_distribution="consistent").envelope
    assert con.peak_moment_nm > 1.15 * uni.peak_moment_nm
    assert con.x_over_l_of_peak_moment < uni.x_over_l_of_peak_moment


def test_batch_equals_single_cases():
    """The vectorised path gives the single-case Fmax, time of max and contact end (rel 1e-10)."""
    kappas = np.array([0.05, 0.1, 0.2, 0.5, 1.0])
    _, _, peak = fmax_batch(arctic(kappa=kappas))
    for i, k in enumerate(kappas):
        single = solve_headon(arctic(kappa=float(k)), mass_distribution="uniform")
        assert peak.fmax_n[i] == pytest.approx(single.fmax_n, rel=1e-10)
        assert peak.time_of_max_s[i] == pytest.approx(single.time_of_max_s, rel=1e-8)
        assert peak.contact_end_s[i] == pytest.approx(single.contact_duration_s, rel=1e-10)
