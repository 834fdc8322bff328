"""The residue solution (eqs 39-42) against a direct solve_ivp integration of the same ODEs.

The ODEs are written here from the physical equations (eqs 3, 12, 16, 22-37), independently of
core.headon.system: ship surge, heave, pitch, N mass-normalised uniform-beam modes, floe surge and
floe edge heave, coupled by F_n = keq * (indentation of eq 3). Tolerance: 1e-8 relative to Fmax.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad, solve_ivp

from core.constants import BEAM_ROOTS, G, RHO_W
from core.headon.analytical import solve_headon
from core.headon.system import FloeParams
from tests.conftest import arctic


def ode_force_history(p, t_eval, mode_bow_shape=None):
    """Integrate the ram ODEs directly; returns F_n(t) [N], heave [m], pitch [rad].

    ``mode_bow_shape`` (dimensionless W_n at the bow, unit modal mass) replaces the uniform beam's
    +-2 when the modes are not the uniform ones."""
    L, M, awp, beta = p.length_m, p.mass_kg, p.waterplane_area_m2, p.stem_angle_rad
    mu, dx, dz, keq, v = p.friction, p.added_mass_surge, p.added_mass_heave, p.keq_n_m, p.speed_m_s
    g1, g2 = np.cos(beta) - mu * np.sin(beta), np.sin(beta) + mu * np.cos(beta)
    mz = M * (1 + dz)
    ith = mz * (p.pitch_gyradius * L) ** 2 / 12
    a2 = (p.waterplane_gyradius * L / 2) ** 2 * awp / 3
    omega2 = RHO_W * G * awp / M
    nm = p.bending_modes
    # bow value of the mass-normalised free-free modes: +-2 / sqrt(M (1+dz)), sign (-1)^(n+1)
    wnc = np.array([2.0 * (-1) ** (n + 1) for n in range(1, nm + 1)]) / np.sqrt(mz)
    if mode_bow_shape is not None:
        wnc = np.asarray(mode_bow_shape, dtype=float) / np.sqrt(mz)
    wn2 = np.array([p.hull_stiffness_lambda * omega2 * (BEAM_ROOTS[n] / BEAM_ROOTS[0]) ** 4 for n in range(nm)])
    floe = p.floe
    if floe is not None:
        disc = np.pi * floe.density_kg_m3 * floe.thickness_m * floe.diameter_m**2 / 4
        mix, miz = (1 + dx) * disc, (1 + dz) * disc
        kiz = RHO_W * G * np.pi * floe.diameter_m**2 / 4
        gi = 5 * g1 + 4 * floe.thickness_m / floe.diameter_m * g2

    def force(y):
        ux, z, th = y[0], y[2], y[4]
        eta = y[6:6 + 2 * nm:2]
        uz = z + L / 2 * th + np.dot(wnc, eta)
        ind = ux * np.sin(beta) - uz * np.cos(beta)
        if floe is not None:
            uix, uiz = y[6 + 2 * nm], y[8 + 2 * nm]
            ind -= uix * np.sin(beta) + uiz * np.cos(beta)
        return keq * ind

    def rhs(t, y):
        f = force(y)
        d = np.zeros_like(y)
        d[0], d[1] = y[1], -g2 * f / (M * (1 + dx))
        d[2], d[3] = y[3], (g1 * f - RHO_W * G * awp * y[2]) / mz
        d[4], d[5] = y[5], (g1 * L / 2 * f - RHO_W * G * a2 * y[4]) / ith
        for n in range(nm):
            d[6 + 2 * n] = y[7 + 2 * n]
            d[7 + 2 * n] = wnc[n] * g1 * f - wn2[n] * y[6 + 2 * n]
        if floe is not None:
            k = 6 + 2 * nm
            d[k], d[k + 1] = y[k + 1], g2 * f / mix
            d[k + 2], d[k + 3] = y[k + 3], (gi * f - kiz * y[k + 2]) / miz
        return d

    y0 = np.zeros(6 + 2 * nm + (4 if floe is not None else 0))
    y0[1] = v
    sol = solve_ivp(rhs, (0.0, t_eval[-1]), y0, t_eval=t_eval, method="DOP853", rtol=1e-13, atol=1e-16)
    f = np.array([force(sol.y[:, i]) for i in range(sol.y.shape[1])])
    return f, sol.y[2], sol.y[4]


CASES = {
    "infinite_rigid": dict(bending_modes=0, hull_stiffness_lambda=None),
    "infinite_1_mode": dict(),
    "infinite_3_modes": dict(bending_modes=3),
    "finite_floe_rigid": dict(bending_modes=0, hull_stiffness_lambda=None, floe=FloeParams(diameter_m=150.0, thickness_m=5.0)),
    "finite_floe_3_modes": dict(bending_modes=3, floe=FloeParams(diameter_m=328.0, thickness_m=5.0)),
}


@pytest.mark.parametrize("name", list(CASES))
def test_residue_solution_equals_solve_ivp(name):
    """F_n, heave and pitch histories over the whole contact agree to 1e-8 relative (to their peaks)."""
    p = arctic(**CASES[name])
    sol = solve_headon(p, mass_distribution="uniform")
    t = np.linspace(0.0, sol.contact_duration_s, 400)
    f_ode, z_ode, th_ode = ode_force_history(p, t)
    h = sol.history_at(t)
    assert np.max(np.abs(h["normal_force_n"] - f_ode)) / sol.fmax_n < 1e-8
    assert np.max(np.abs(h["heave_m"] - z_ode)) / np.max(np.abs(z_ode)) < 1e-8
    assert np.max(np.abs(h["pitch_rad"] - th_ode)) / np.max(np.abs(th_ode)) < 1e-8
    # the contact ends where the ODE force crosses zero
    f_end, _, _ = ode_force_history(p, np.array([0.0, 0.999 * sol.contact_duration_s, 1.001 * sol.contact_duration_s]))
    assert f_end[1] > 0 > f_end[2]


case_strategy = st.fixed_dictionaries({
    "kappa": st.floats(0.02, 2.0),
    "stem_angle_rad": st.floats(np.radians(15), np.radians(60)),
    "friction": st.floats(0.0, 0.3),
    "bending_modes": st.integers(0, 5),
    "pitch_gyradius": st.floats(0.8, 1.3),
    "waterplane_gyradius": st.floats(0.8, 1.3),
})


@settings(max_examples=40, deadline=None)
@given(case_strategy, st.floats(0.5, 8.0))
def test_force_linear_in_speed_and_residues_sum_to_one(case, speed_m_s):
    """eq 39: F_n is linear in v (Fmax(2v) = 2 Fmax(v), same timing) and sum_j a_j = 1 (1e-12)."""
    p1 = arctic(**case, speed_m_s=speed_m_s)
    p2 = arctic(**case, speed_m_s=2 * speed_m_s)
    s1 = solve_headon(p1, mass_distribution="uniform")
    s2 = solve_headon(p2, mass_distribution="uniform")
    assert s2.fmax_n == pytest.approx(2 * s1.fmax_n, rel=1e-10)
    assert s2.time_of_max_s == pytest.approx(s1.time_of_max_s, rel=1e-8)
    assert np.sum(s1.modal.a_j) == pytest.approx(1.0, abs=1e-12)
    assert np.all(s1.modal.a_j >= 0)


@settings(max_examples=30, deadline=None)
@given(case_strategy)
def test_consistent_distribution_shear_and_moment_vanish_at_both_ends(case):
    """docs/theory.md §3: with the consistent distribution Q and M vanish at the stern, and M at the bow,
    within 1 % of their envelope peaks; the bow shear equals the bow point load -G_mu1 F_n."""
    sol = solve_headon(arctic(**case), mass_distribution="consistent")
    env = sol.envelope
    assert env.stern_shear_residual_n <= 0.01 * env.peak_shear_n
    assert env.stern_moment_residual_nm <= 0.01 * env.peak_moment_nm
    assert max(abs(env.moment_max[-1]), abs(env.moment_min[-1])) <= 0.01 * env.peak_moment_nm
    assert -env.shear_min[-1] == pytest.approx(sol.fmax_vertical_n, rel=1e-3)


def consistent_bow_values(r_th: float, n_modes: int) -> np.ndarray:
    """Bow values of the consistent-mass modes, built here with scipy quad (not Simpson, not
    core.headon.modes): mass m(u)/m0 = 1 + c P2(u), u = 2 x'/L - 1, c = 5 (R_th^2 - 1)/2 (docs/theory.md §3); uniform-beam shapes W_n (eqs 22-28, written out here) Gram-Schmidt-orthogonalised
    in the m-weighted inner product against rigid heave, rigid pitch and the lower modes, unit
    modal mass int m/m0 W^2 dx' = 1. Returns W_n(x' = L)."""
    c = 2.5 * (r_th**2 - 1.0)

    def mass(x):
        u = 2 * x - 1
        return 1 + c * (3 * u * u - 1) / 2

    def beam(n):
        bl = BEAM_ROOTS[n - 1]
        s_n = (np.cosh(bl) - np.cos(bl)) / (np.sinh(bl) - np.sin(bl))
        return lambda x: np.cos(bl * x) + np.cosh(bl * x) - s_n * (np.sin(bl * x) + np.sinh(bl * x))

    def dot(f, g):
        return quad(lambda x: mass(x) * f(x) * g(x), 0.0, 1.0, epsabs=1e-12, epsrel=1e-12, limit=200)[0]

    basis = []  # list of (callable) orthonormal functions

    def orthonormalise(f):
        coeffs = [(u, dot(f, u)) for u in basis]
        g = lambda x, f=f, coeffs=coeffs: f(x) - sum(a * u(x) for u, a in coeffs)  # noqa: E731
        norm = np.sqrt(dot(g, g))
        return lambda x, g=g, norm=norm: g(x) / norm

    for f in (lambda x: 1.0 + 0 * x, lambda x: x - 0.5):
        basis.append(orthonormalise(f))
    bow = []
    for n in range(1, n_modes + 1):
        w = orthonormalise(beam(n))
        basis.append(w)
        bow.append(w(1.0))
    return np.array(bow)


@pytest.mark.parametrize("r_th, n_modes", [(0.83, 1), (0.83, 3), (1.2, 2)])
def test_consistent_mass_modes_equal_an_independent_ode(r_th, n_modes):
    """docs/theory.md §3's default consistent mass distribution: the residue solution with the
    consistent modes equals a direct solve_ivp integration of the same equations whose mode bow
    values come from consistent_bow_values (quad Gram-Schmidt, written here). Tolerance 1e-6 of
    Fmax over the contact (observed <= 7e-9; bow values agree to 2e-7 with the product's 201-point
    Simpson quadrature). The uniform-mode ODE differs by 2-6 %, so the check has teeth."""
    p = arctic(pitch_gyradius=r_th, bending_modes=n_modes, kappa=0.5)
    sol = solve_headon(p, mass_distribution="consistent")
    bow = consistent_bow_values(r_th, n_modes)
    assert np.allclose(sol.system.mode_bow_value[0] * np.sqrt(p.mass_kg * (1 + p.added_mass_heave)), bow, rtol=1e-6)
    t = np.linspace(0.0, sol.contact_duration_s, 300)
    f_ode, _, _ = ode_force_history(p, t, mode_bow_shape=bow)
    f = sol.history_at(t)["normal_force_n"]
    assert np.max(np.abs(f - f_ode)) / sol.fmax_n < 1e-6
    # and the consistent modes do change the answer: the uniform-mode ODE differs by more than 1 %
    f_uni, _, _ = ode_force_history(p, t)
    assert np.max(np.abs(f - f_uni)) / sol.fmax_n > 1e-2
