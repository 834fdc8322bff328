"""core/headon/girder.py: hull girder shear and moment (docs/theory.md §3, eqs 43-49), fast and direct.

The reference is the definition of docs/theory.md §3 evaluated here at a time t and a station xi
from the modal coordinates of the residue solution (ModalSolution.coordinate, not the girder
code): with eta from the CG and x_c = L/2,

    Q(t, xi) = int_xi^{x_c} [ m (z'' + eta th'' + sum_n phi_n q_n'') + rho_w g b (z + eta th) ] d eta - G_mu1 F_n
    M(t, xi) = int_xi^{x_c} (eta - xi) [ same ] d eta - (x_c - xi) G_mu1 F_n

by 64-point Gauss-Legendre quadrature of the analytic m(eta), b(eta) and mode shapes phi_n (the
uniform beam's W_n / sqrt(M (1+dz)), or for the consistent distribution the Gram-Schmidt modes of
tests/core/test_modes.py). Tolerances are stated per test, relative to the envelope peak.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from core.errors import PhysicalInputError
from core.headon.analytical import solve_headon
from core.headon.girder import (
    Distribution,
    GirderAmplitudes,
    consistent_shape,
    distribution_properties,
    envelope,
    girder_moment_amplitudes_batch,
    make_distribution,
    p2_coefficient,
    peak_moment_batch,
    station_grid,
)
from core.headon.system import FloeParams
from tests.conftest import arctic
from tests.core.test_modes import beam_mode, reference_modes

RHO_W, GRAV = 1025.0, 9.81
TABLE = ([0.0, 1.0], [1.0, 2.0], [10.0, 10.0])  # x'/L, mass [any unit], breadth [any unit]: scaled to M and Awp


def p2(x):
    u = 2 * np.asarray(x, dtype=float) - 1
    return 0.5 * (3 * u**2 - 1)


def shapes_for(p, kind):
    """(mass/m0, breadth/b0, unit-modal-mass mode shapes) as functions of x'/L, written here."""
    if kind == "uniform":
        return (lambda x: np.ones_like(x), lambda x: np.ones_like(x), lambda n, x: beam_mode(n, x))
    if kind == "tabulated":  # TABLE: m proportional to 1 + x', constant breadth; mean 1 after scaling
        lin = lambda x: (1 + np.asarray(x, dtype=float)) / 1.5
        return lin, (lambda x: np.ones_like(x)), (lambda n, x: reference_modes(lin, n, x)[n - 1])
    cm, cb = 2.5 * (p.pitch_gyradius**2 - 1), 2.5 * (p.waterplane_gyradius**2 - 1)
    mass = lambda x: 1 + cm * p2(x)
    return mass, (lambda x: 1 + cb * p2(x)), (lambda n, x: reference_modes(mass, n, x)[n - 1])


def reference_q_m(sol, t, xi_over_l, kind):
    """Q [N] and M [N m] at time t [s] and station xi (x'/L) from the definition (docs/theory.md §3)."""
    p, modal, s = sol.params, sol.modal, sol.system
    L, mz = p.length_m, p.mass_kg * (1 + p.added_mass_heave)
    m0, b0 = mz / L, p.waterplane_area_m2 / L
    mass, breadth, mode = shapes_for(p, kind)
    tt = np.array([t])
    z, th = (float(modal.coordinate(k, tt)[0, 0]) for k in ("heave", "pitch"))
    z2, th2 = (float(modal.coordinate(k, tt, 2)[0, 0]) for k in ("heave", "pitch"))
    q2 = {lab: float(modal.coordinate(lab, tt, 2)[0, 0]) for lab in s.labels if lab.startswith("mode")}
    f_n = float(modal.force_n(tt)[0, 0])
    xi = (xi_over_l - 0.5) * L
    gl, gw = np.polynomial.legendre.leggauss(64)
    eta = xi + (L / 2 - xi) * 0.5 * (gl + 1)
    w = (L / 2 - xi) * 0.5 * gw
    x = eta / L + 0.5
    acc = z2 + eta * th2
    for lab, a in q2.items():
        acc = acc + mode(int(lab[4:]), x) / math.sqrt(mz) * a
    load = m0 * mass(x) * acc + RHO_W * GRAV * b0 * breadth(x) * (z + eta * th)
    g1f = float(s.g_mu1[0]) * f_n
    return np.sum(w * load) - g1f, np.sum(w * (eta - xi) * load) - (L / 2 - xi) * g1f


CASES = {
    "uniform_1_mode": (dict(kappa=0.2), "uniform"),
    "uniform_3_modes_floe": (dict(kappa=0.5, bending_modes=3, floe=FloeParams(300.0, 5.0)), "uniform"),
    "consistent_rigid": (dict(kappa=0.5, bending_modes=0, hull_stiffness_lambda=None, pitch_gyradius=1.1), "consistent"),
    "consistent_2_modes": (dict(kappa=0.3, bending_modes=2, pitch_gyradius=0.9, waterplane_gyradius=1.2), "consistent"),
    "tabulated_2_modes": (dict(kappa=0.3, bending_modes=2), "tabulated"),
}
TIMES = (0.21, 0.5, 0.83)  # fractions of the contact
STATIONS = (0.0, 0.25, 0.5, 0.8, 1.0)


def _at(amp, omega, t, k):
    return float(np.sin(omega * t) @ amp[:, k])


@pytest.mark.parametrize("name", list(CASES))
def test_girder_shear_and_moment_equal_the_section3_integrals(name):
    """girder_amplitudes (Simpson on 201 stations) equals the Gauss-Legendre integrals of docs/theory.md §3
    at 3 times x 5 stations: uniform 1e-7 of the envelope peak, consistent 2e-5 (the product normalises
    the modes with a trapezoidal sqrt(M (1+dz)) on the grid; observed <= 2e-6)."""
    over, kind = CASES[name]
    sol = solve_headon(arctic(**over), mass_distribution=kind, table=TABLE if kind == "tabulated" else None)
    tol = 1e-7 if kind == "uniform" else 2e-5
    amps, env, om = sol.girder, sol.envelope, sol.modal.omega_j[0]
    for frac in TIMES:
        t = frac * sol.contact_duration_s
        for xs in STATIONS:
            k = round(xs * (amps.x_over_l.size - 1))
            q_ref, m_ref = reference_q_m(sol, t, xs, kind)
            assert abs(_at(amps.shear, om, t, k) - q_ref) < tol * env.peak_shear_n, (frac, xs)
            assert abs(_at(amps.moment, om, t, k) - m_ref) < tol * env.peak_moment_nm, (frac, xs)


@pytest.mark.parametrize("name", list(CASES))
def test_batched_moment_amplitudes_equal_the_section3_integral(name):
    """girder_moment_amplitudes_batch, on its shared-shape fast path (1-D shapes) and its general path
    (the same shapes given per case, 2-D), equals the reference moment (tolerances as above)."""
    over, kind = CASES[name]
    sol = solve_headon(arctic(**over), mass_distribution=kind, table=TABLE if kind == "tabulated" else None)
    p = sol.params
    x = sol.girder.x_over_l
    mass, breadth, _ = shapes_for(p, kind)
    ms, bs = mass(x), breadth(x)
    tol = 1e-7 if kind == "uniform" else 2e-5
    om = sol.modal.omega_j[0]
    for m_arg, b_arg in ((ms, bs), (ms[None, :], bs[None, :])):
        amp = girder_moment_amplitudes_batch(sol.modal, x, m_arg, b_arg, p.length_m, p.mass_kg, p.added_mass_heave,
                                             p.waterplane_area_m2)
        assert amp.shape == (1, om.size, x.size)
        for frac in TIMES:
            t = frac * sol.contact_duration_s
            for xs in STATIONS:
                k = round(xs * (x.size - 1))
                _, m_ref = reference_q_m(sol, t, xs, kind)
                assert abs(_at(amp[0], om, t, k) - m_ref) < tol * sol.envelope.peak_moment_nm, (m_arg.ndim, frac, xs)


def test_batched_moment_on_other_stations_interpolates_the_modes():
    """Stations other than the modes' grid (101 instead of 201): the general path interpolates the
    consistent mode shapes; equals the reference to 2e-5 of the peak."""
    sol = solve_headon(arctic(**CASES["consistent_2_modes"][0]), mass_distribution="consistent")
    p = sol.params
    x = station_grid(101)
    mass, breadth, _ = shapes_for(p, "consistent")
    amp = girder_moment_amplitudes_batch(sol.modal, x, mass(x), breadth(x), p.length_m, p.mass_kg,
                                         p.added_mass_heave, p.waterplane_area_m2)
    om = sol.modal.omega_j[0]
    for frac in TIMES:
        t = frac * sol.contact_duration_s
        for xs in (0.0, 0.3, 0.7, 1.0):
            _, m_ref = reference_q_m(sol, t, xs, "consistent")
            assert abs(_at(amp[0], om, t, round(xs * 100)) - m_ref) < 2e-5 * sol.envelope.peak_moment_nm


def _batch(kappas, r_th, **over):
    from core.headon.analytical import fmax_batch

    p = arctic(kappa=np.asarray(kappas), pitch_gyradius=np.asarray(r_th), bending_modes=1, **over)
    _, modal, peak = fmax_batch(p, mass_distribution="consistent")
    return p, modal, peak


SHIPS = dict(length_m=np.array([196.6, 120.0]), mass_kg=np.array([38030e3, 9e6]),
             waterplane_area_m2=np.array([3900.0, 1500.0]), added_mass_heave=np.array([0.85, 0.6]))


def _ship(i):
    return {k: float(v[i]) for k, v in SHIPS.items()}


@pytest.mark.parametrize("same_modes", [True, False])
def test_batched_moment_of_different_ships_equals_each_single_case(same_modes):
    """Two ships of different L, M, Awp and dz in one batch: case i's amplitudes equal the one-case batch's
    (1e-9 of the largest), on the shared-shape path (same R_th, 1-D shapes) and on the general path
    (different R_th, per-case 2-D shapes)."""
    x = station_grid(201)
    r = [0.83, 0.83] if same_modes else [0.83, 1.1]
    p, modal, _ = _batch([0.3, 0.9], r, **SHIPS)
    ms = consistent_shape(x, 0.83, "r") if same_modes else np.stack([consistent_shape(x, ri, "r") for ri in r])
    bs = consistent_shape(x, 0.95, "r")
    amp = girder_moment_amplitudes_batch(modal, x, ms, bs, p.length_m, p.mass_kg, p.added_mass_heave,
                                         p.waterplane_area_m2)
    for i, k in enumerate((0.3, 0.9)):
        p1, m1, _ = _batch([k], [r[i]], **_ship(i))
        one = girder_moment_amplitudes_batch(m1, x, ms if same_modes else ms[i], bs, p1.length_m, p1.mass_kg,
                                             p1.added_mass_heave, p1.waterplane_area_m2)
        assert np.max(np.abs(amp[i] - one[0])) < 1e-9 * np.max(np.abs(one)), i


def test_batched_moment_of_cases_with_different_modes_equals_each_single_case():
    """Cases whose consistent modes differ (R_th 0.85 and 1.15) leave the fast path: each case's
    amplitudes equal those of the one-case batch (1e-9 of the largest amplitude)."""
    x = station_grid(201)
    p, modal, _ = _batch([0.2, 0.6], [0.85, 1.15])
    ms = np.stack([consistent_shape(x, r, "r") for r in (0.85, 1.15)])
    bs = consistent_shape(x, 0.95, "r")
    amp = girder_moment_amplitudes_batch(modal, x, ms, bs, p.length_m, p.mass_kg, p.added_mass_heave,
                                         p.waterplane_area_m2)
    for i, (k, r) in enumerate(((0.2, 0.85), (0.6, 1.15))):
        p1, m1, _ = _batch([k], [r])
        one = girder_moment_amplitudes_batch(m1, x, ms[i], bs, p1.length_m, p1.mass_kg, p1.added_mass_heave,
                                             p1.waterplane_area_m2)
        assert np.max(np.abs(amp[i] - one[0])) < 1e-9 * np.max(np.abs(one))


def test_peak_moment_batch_is_the_dense_maximum_of_the_moment_over_contact_and_stations():
    """peak_moment_batch (coarse grid, Newton) equals max |M(t, x')| over the contact sampled at 4000
    points per shortest period on every station (a 1e-6 relative sampling error at most), and is not
    below it; chunking (chunk=1, cases in a different order of grid length) changes nothing (1e-12)."""
    x = station_grid(201)
    p, modal, peak = _batch([1.0, 0.3], [0.83, 0.83])
    ms, bs = consistent_shape(x, 0.83, "r"), consistent_shape(x, 0.95, "r")
    args = (modal, peak.contact_end_s, x, ms, bs, p.length_m, p.mass_kg, p.added_mass_heave, p.waterplane_area_m2)
    pm, px = peak_moment_batch(*args)
    pm1, px1 = peak_moment_batch(*args, chunk=1)
    np.testing.assert_allclose(pm1, pm, rtol=1e-12)
    np.testing.assert_array_equal(px1, px)
    amp = girder_moment_amplitudes_batch(modal, x, ms, bs, p.length_m, p.mass_kg, p.added_mass_heave,
                                         p.waterplane_area_m2)
    for i in range(2):
        w = modal.omega_j[i]
        t = np.linspace(0.0, peak.contact_end_s[i], int(peak.contact_end_s[i] * w.max() / (2 * np.pi) * 4000) + 2)
        mm = np.abs(np.sin(np.outer(t, w)) @ amp[i])
        ref = mm.max()
        assert ref * (1 - 1e-9) <= pm[i] <= ref * (1 + 1e-6), i
        assert px[i] == x[np.unravel_index(mm.argmax(), mm.shape)[1]]


def test_envelope_of_known_amplitudes():
    """One root of omega 1 rad/s over a full period: shear/moment max and min are +-|amplitude| per
    station, the stern residuals are station 0's amplitudes, the peaks the largest, and the peak
    moment's station is where |M| is largest (exact, sin = +-1 on the grid)."""
    amps = GirderAmplitudes(np.array([0.0, 0.5, 1.0]), np.array([[1.0, -2.0, 3.0]]), np.array([[0.5, -4.0, 1.0]]))
    env = envelope(amps, np.array([1.0]), np.linspace(0.0, 2 * np.pi, 1001))
    assert env.x_over_l is amps.x_over_l
    np.testing.assert_allclose(env.shear_max, [1, 2, 3], rtol=1e-12)
    np.testing.assert_allclose(env.shear_min, [-1, -2, -3], rtol=1e-12)
    np.testing.assert_allclose(env.moment_max, [0.5, 4, 1], rtol=1e-12)
    np.testing.assert_allclose(env.moment_min, [-0.5, -4, -1], rtol=1e-12)
    assert env.stern_shear_residual_n == pytest.approx(1.0, rel=1e-12)
    assert env.stern_moment_residual_nm == pytest.approx(0.5, rel=1e-12)
    assert env.peak_shear_n == pytest.approx(3.0, rel=1e-12)
    assert env.peak_moment_nm == pytest.approx(4.0, rel=1e-12)
    assert env.x_over_l_of_peak_moment == 0.5


def test_p2_coefficient_gives_the_gyradius_section3():
    """c = 5 (R^2 - 1)/2: the distribution 1 + c P2(2x'/L - 1) has the radius of gyration R L/sqrt(12)
    (second moment by Gauss-Legendre, 1e-12) for R in 0.8..1.3, and its mean is 1."""
    gl, gw = np.polynomial.legendre.leggauss(20)
    xq, wq = 0.5 * (gl + 1), 0.5 * gw
    for r in (0.8, 1.0, 1.3):
        c = float(p2_coefficient(r))
        m = 1 + c * p2(xq)
        assert abs(np.sum(wq * m) - 1) < 1e-12
        assert abs(math.sqrt(12 * np.sum(wq * m * (xq - 0.5) ** 2)) - r) < 1e-12


def test_consistent_shape_limits_and_batch():
    """The P2 family stays non-negative for c in [-1, 2], i.e. R in [sqrt(0.6), sqrt(1.8)] = 0.775..1.342:
    just inside is accepted (and its minimum is ~0), just outside refused naming the field; an array of R
    gives one row per R."""
    x = station_grid(201)
    lo, hi = math.sqrt(0.6) + 1e-9, math.sqrt(1.8) - 1e-9
    assert consistent_shape(x, lo, "f").min() == pytest.approx(0.0, abs=1e-8)
    assert consistent_shape(x, hi, "f").min() == pytest.approx(0.0, abs=1e-8)
    for r in (math.sqrt(0.6) - 1e-6, math.sqrt(1.8) + 1e-6):
        with pytest.raises(PhysicalInputError) as e:
            consistent_shape(x, r, "ship.some_field")
        assert e.value.field == "ship.some_field"
    both = consistent_shape(x, np.array([0.9, 1.2]), "f")
    assert both.shape == (2, x.size)
    np.testing.assert_allclose(both[1], 1 + 2.5 * (1.2**2 - 1) * p2(x), rtol=1e-13)


def test_station_grid_is_uniform_with_an_odd_count():
    assert station_grid(200).size == 201 and station_grid(201).size == 201 and station_grid().size == 201
    np.testing.assert_allclose(np.diff(station_grid(11)), 0.1, rtol=1e-12)
    assert station_grid(11)[0] == 0.0 and station_grid(11)[-1] == 1.0


def test_make_distribution_uniform_consistent_and_tabulated():
    """Uniform: m0 = M (1+dz)/L, b0 = Awp/L; consistent: m0 (1 + c_m P2), b0 (1 + c_b P2); tabulated
    (m = 1 + x', b = 2 - x' on 3 points): interpolated, scaled so int m dx = M and int b dx = Awp
    (trapezoid), the mass times (1+dz); the scales are reported. 1e-12."""
    kw = dict(length_m=200.0, mass_kg=4e7, waterplane_area_m2=4000.0, added_mass_heave=0.8, pitch_gyradius=0.9,
              waterplane_gyradius=1.1)
    m0, b0 = 4e7 * 1.8 / 200.0, 4000.0 / 200.0
    u = make_distribution("uniform", **kw)
    assert u.kind == "uniform" and u.x_over_l.size == 201
    np.testing.assert_allclose(u.mass_kg_m, m0, rtol=1e-12)
    np.testing.assert_allclose(u.breadth_m, b0, rtol=1e-12)
    c = make_distribution("consistent", **kw, n_stations=51)
    x = c.x_over_l
    assert x.size == 51 and c.kind == "consistent"
    np.testing.assert_allclose(c.mass_kg_m, m0 * (1 + 2.5 * (0.81 - 1) * p2(x)), rtol=1e-12)
    np.testing.assert_allclose(c.breadth_m, b0 * (1 + 2.5 * (1.21 - 1) * p2(x)), rtol=1e-12)
    t = make_distribution("tabulated", **kw, table=([0.0, 0.5, 1.0], [1.0, 1.5, 2.0], [2.0, 1.5, 1.0]))
    x = t.x_over_l
    assert t.kind == "tabulated"
    ms, bs = 4e7 / (1.5 * 200.0), 4000.0 / (1.5 * 200.0)
    assert t.mass_scale == pytest.approx(ms, rel=1e-12) and t.breadth_scale == pytest.approx(bs, rel=1e-12)
    np.testing.assert_allclose(t.mass_kg_m, (1 + x) * ms * 1.8, rtol=1e-12)
    np.testing.assert_allclose(t.breadth_m, (2 - x) * bs, rtol=1e-12)
    with pytest.raises(PhysicalInputError) as e:
        make_distribution("parabolic", **kw)
    assert e.value.field == "ship.mass_distribution"
    with pytest.raises(PhysicalInputError) as e:
        make_distribution("consistent", **dict(kw, waterplane_gyradius=1.5))
    assert e.value.field == "ship.waterplane_gyradius"
    with pytest.raises(PhysicalInputError) as e:
        make_distribution("consistent", **dict(kw, pitch_gyradius=0.7))
    assert e.value.field == "ship.pitch_gyradius"


def test_distribution_properties_of_a_linear_distribution():
    """m = 1 + x' (and b = 2 - x'): centroid (1/2 + 1/3)/(3/2) = 5/9 (b: (1 - 1/3)/(3/2) = 4/9), second
    moment about it int (x - xc)^2 m / int m = 13/162, gyradius sqrt(12 * 13/162) (trapezoid on 201
    stations, error O(h^2) = 2.5e-5: centroids 1e-5, gyradii 1e-4; observed 2.4e-5)."""
    x = station_grid(201)
    d = Distribution("tabulated", x, 1 + x, 2 - x)
    props = distribution_properties(d, 100.0)
    r = math.sqrt(12 * 13 / 162)
    assert props["mass"]["centroid_x_over_l"] == pytest.approx(5 / 9, abs=1e-5)
    assert props["breadth"]["centroid_x_over_l"] == pytest.approx(4 / 9, abs=1e-5)
    assert props["mass"]["gyradius"] == pytest.approx(r, abs=1e-4)
    assert props["breadth"]["gyradius"] == pytest.approx(r, abs=1e-4)
