"""core/headon/modal.py: roots, residues, histories and the peak search (docs/theory.md §2; eqs 39-42, 56-60), fast.

References written here: H(sigma) of eq 39 and its derivative by a central difference; the
pole interlacing that H's monotonicity between poles implies; the residue theorem's sum a_j = 1;
a direct solve_ivp integration of the ram ODEs (tests/core/test_headon_residues_vs_ode.py's
``ode_force_history``, written from eqs 3, 12, 16, 22-37); dense sampling of the sine series for
the peak and the end of contact; finite differences and the trapezoid rule for derivatives and
integrals. Tolerances per test.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from core.headon.analytical import solve_headon
from core.headon.modal import (
    ModalSolution,
    _force_grid,
    find_peak,
    find_roots,
    h_derivative,
    h_function,
    solve_modal,
)
from core.headon.system import FloeParams, build_system
from tests.conftest import arctic
from tests.core.test_headon_residues_vs_ode import ode_force_history

SYSTEMS = {
    "rigid": dict(bending_modes=0, hull_stiffness_lambda=None, kappa=0.2),
    "one_mode": dict(kappa=0.2),
    "three_modes_floe": dict(kappa=0.8, bending_modes=3, floe=FloeParams(150.0, 5.0)),
    "five_modes_stiff_ice": dict(kappa=5.0, bending_modes=5, hull_stiffness_lambda=3.0),
}


def h_written(sigma, s, i):
    """H(sigma) = sigma + C_x + C_ix + sum_k C_k sigma / (sigma + omega_k^2) (eq 39), one case i."""
    return sigma + s.c_free[i] + sum(ck * sigma / (sigma + wk) for ck, wk in zip(s.c[i], s.omega2[i]))


@pytest.mark.parametrize("name", list(SYSTEMS))
def test_roots_are_the_zeros_of_eq39_interlaced_with_its_poles(name):
    """K+1 roots, ascending, one below the lowest pole, one in each gap and one in (-min omega^2, 0)
    (H rises between poles, eqs 56-57); H(sigma_j) = 0 to 1e-12 of the terms' scale."""
    s = build_system(arctic(**SYSTEMS[name]))
    sig = find_roots(s.c_free, s.c, s.omega2)
    k = s.omega2.shape[1]
    assert sig.shape == (1, k + 1)
    poles = np.sort(-s.omega2[0])
    bounds = np.concatenate([[-np.inf], poles, [0.0]])
    for j in range(k + 1):
        assert bounds[j] < sig[0, j] < bounds[j + 1]
        scale = abs(sig[0, j]) + s.c_free[0] + np.sum(np.abs(s.c[0] * sig[0, j] / (sig[0, j] + s.omega2[0])))
        assert abs(h_written(sig[0, j], s, 0)) < 1e-12 * scale


def test_h_function_and_derivative_are_eq39():
    """h_function = eq 39 (1e-13) and h_derivative = its central difference (1e-6) at points between poles."""
    s = build_system(arctic(**SYSTEMS["three_modes_floe"]))
    poles = np.sort(-s.omega2[0])
    pts = np.concatenate([[poles[0] * 1.5], 0.5 * (poles[:-1] + poles[1:]), [poles[-1] / 2]])
    h = h_function(pts[None, :], s.c_free, s.c, s.omega2)[0]
    hp = h_derivative(pts[None, :], s.c, s.omega2)[0]
    for j, x in enumerate(pts):
        assert h[j] == pytest.approx(h_written(x, s, 0), rel=1e-13)
        e = 1e-6 * abs(x)
        fd = (h_written(x + e, s, 0) - h_written(x - e, s, 0)) / (2 * e)
        assert hp[j] == pytest.approx(fd, rel=1e-6)


@pytest.mark.parametrize("name", list(SYSTEMS))
def test_residues_sum_to_one_and_give_the_amplitudes_eqs_40_42(name):
    """a_j = 1/H'(sigma_j) (central difference of eq 39, 1e-6), sum a_j = 1 (1e-12, F_n(s) ~ keq v sin b / s^2),
    omega_j = sqrt(-sigma_j), b_j = keq v sin(b) a_j / omega_j (1e-13); the report's A_j = a_j / (2 omega_j / Omega)."""
    s = build_system(arctic(**SYSTEMS[name]))
    sol = solve_modal(s)
    sig = sol.sigma_j[0]
    for j, x in enumerate(sig):
        e = 1e-7 * abs(x)
        fd = (h_written(x + e, s, 0) - h_written(x - e, s, 0)) / (2 * e)
        assert sol.a_j[0, j] == pytest.approx(1 / fd, rel=1e-6)
    assert np.sum(sol.a_j[0]) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(sol.omega_j[0], np.sqrt(-sig), rtol=1e-15)
    np.testing.assert_allclose(sol.b_j[0], s.force_scale[0] * sol.a_j[0] / sol.omega_j[0], rtol=1e-13)
    np.testing.assert_allclose(sol.amplitude_report[0], sol.a_j[0] / (2 * sol.omega_j[0] / s.omega_rad_s[0]), rtol=1e-13)


def test_coincident_poles_act_as_one_oscillator():
    """R_th = R_A2 makes omega_th = omega_z (eq 16): the root on the merged pole has zero residue and zero
    amplitude, and the force equals that of one oscillator with C = C_z + C_th (1e-10 of Fmax)."""
    s = build_system(arctic(bending_modes=0, hull_stiffness_lambda=None, kappa=0.3, pitch_gyradius=0.9,
                            waterplane_gyradius=0.9))
    assert s.omega2[0, 0] == pytest.approx(s.omega2[0, 1], rel=1e-14)
    sol = solve_modal(s)
    assert np.count_nonzero(sol.a_j[0] == 0.0) == 1
    assert np.all(sol.coordinate_amplitudes("pitch")[0][sol.a_j[0] == 0.0] == 0.0)
    merged = replace(s, labels=("heave",), omega2=s.omega2[:, :1], c=s.c[:, :1] + s.c[:, 1:2], gain=s.gain[:, :1])
    one = solve_modal(merged)
    t = np.linspace(0.0, 3.0, 200)
    f, f1 = sol.force_n(t)[0], one.force_n(t)[0]
    assert np.max(np.abs(f - f1)) < 1e-10 * np.max(f1)


def test_roots_of_a_batch_in_chunks_equal_the_whole_batch():
    """find_roots over 7 cases in chunks of 2 equals one chunk (1e-15): chunking is bookkeeping only."""
    s = build_system(arctic(kappa=np.linspace(0.05, 3.0, 7), bending_modes=2))
    whole = find_roots(s.c_free, s.c, s.omega2)
    parts = find_roots(s.c_free, s.c, s.omega2, chunk=2)
    np.testing.assert_allclose(parts, whole, rtol=1e-15)
    for i in range(7):
        for j in range(3):
            assert abs(h_written(whole[i, j], s, i)) < 1e-11 * (abs(whole[i, j]) + s.c_free[i] + s.c[i].sum())


@pytest.mark.parametrize("name", ["rigid", "three_modes_floe"])
def test_force_history_equals_a_direct_integration_of_the_odes(name):
    """F_n(t) = sum_j b_j sin(omega_j t) over the contact equals solve_ivp of the ram ODEs (1e-8 of Fmax)."""
    p = arctic(**SYSTEMS[name])
    sol = solve_modal(build_system(p))
    peak = find_peak(sol)
    t = np.linspace(0.0, float(peak.contact_end_s[0]), 120)
    f_ode, z_ode, th_ode = ode_force_history(p, t)
    assert np.max(np.abs(sol.force_n(t)[0] - f_ode)) < 1e-8 * peak.fmax_n[0]
    assert np.max(np.abs(sol.coordinate("heave", t)[0] - z_ode)) < 1e-8 * np.max(np.abs(z_ode))
    assert np.max(np.abs(sol.coordinate("pitch", t)[0] - th_ode)) < 1e-8 * np.max(np.abs(th_ode))


@pytest.mark.parametrize("ppp", [8, 12, 40])
def test_peak_is_the_dense_maximum_and_the_contact_ends_at_the_first_zero(ppp):
    """Fmax from find_peak equals max F_n over 20000 points per shortest period on (0, t_end) (not below it
    by more than 1e-12, not above by more than 1e-7); dF/dt = 0 there (1e-9 Fmax omega_max); F(t_end) = 0
    (1e-10 Fmax) and F > 0 on the dense grid before it; for every grid density."""
    s = build_system(arctic(kappa=np.array([0.05, 0.2, 1.0, 3.0]), bending_modes=2))
    sol = solve_modal(s)
    pk = find_peak(sol, points_per_period=ppp)
    for i in range(4):
        w, fmax, te = sol.omega_j[i], pk.fmax_n[i], pk.contact_end_s[i]
        t = np.linspace(0.0, te, int(te * w.max() / (2 * np.pi) * 20000) + 2)
        f = np.sin(np.outer(t, w)) @ sol.b_j[i]
        assert f.max() * (1 - 1e-12) <= fmax <= f.max() * (1 + 1e-7)
        assert np.all(f[1:-1] > 0)
        tm = pk.time_of_max_s[i]
        assert abs(np.cos(w * tm) @ (sol.b_j[i] * w)) < 1e-9 * fmax * w.max()
        assert abs(np.sin(w * te) @ sol.b_j[i]) < 1e-10 * fmax
        assert 0 < tm < te


def test_peak_of_a_batch_in_chunks_equals_the_whole_batch():
    """find_peak with chunk=1 (cases sorted by grid length) equals chunk=4096 (bitwise, the same arithmetic)."""
    s = build_system(arctic(kappa=np.array([2.0, 0.05, 0.5]), bending_modes=3))
    sol = solve_modal(s)
    a, b = find_peak(sol), find_peak(sol, chunk=1)
    for x, y in ((a.fmax_n, b.fmax_n), (a.time_of_max_s, b.time_of_max_s), (a.contact_end_s, b.contact_end_s)):
        np.testing.assert_allclose(x, y, rtol=1e-13)


@pytest.mark.parametrize("copies", [1, 5], ids=["2 cases: direct grid", "10 cases: recurrence"])
def test_force_grid_equals_the_direct_sine_sum(copies):
    """_force_grid equals sum_j b_j sin(omega_j k dt) on every grid point (1e-12 of max |b|), over more
    than 64 steps (the recurrence's restarts), for few cases (evaluated directly) and for a batch (the
    Chebyshev recurrence); k_end is the first k >= 1 with F <= 0 and the grid stops within one check
    block (16 points, recurrence) or one direct block (128 points) after the last case's end."""
    from core.headon.modal import _DIRECT_BLOCK, _DIRECT_MAX_CASES, _GRID_CHECK

    s = build_system(arctic(kappa=np.array([0.2, 1.0]), bending_modes=3))
    sol = solve_modal(s)
    b, w = np.tile(sol.b_j, (copies, 1)), np.tile(sol.omega_j, (copies, 1))
    dt = np.tile(2 * np.pi / sol.omega_j.max(axis=1) / 40, copies)
    rows, k_end = _force_grid(b, w, dt)
    f = rows.T  # (cases, m)
    k = np.arange(f.shape[1])
    for i in range(b.shape[0]):
        direct = np.sin(np.outer(k * dt[i], w[i])) @ b[i]
        assert np.max(np.abs(f[i] - direct)) < 1e-12 * np.abs(b[i]).sum()
    assert f.shape[1] > 64
    first_nonpos = np.array([int(np.argmax(f[i, 1:] <= 0)) + 1 for i in range(b.shape[0])])
    np.testing.assert_array_equal(k_end, first_nonpos)
    block = _DIRECT_BLOCK if b.shape[0] <= _DIRECT_MAX_CASES else _GRID_CHECK
    assert f.shape[1] - 1 >= first_nonpos.max() and f.shape[1] - 1 < first_nonpos.max() + block + 1


def test_a_force_that_never_returns_to_zero_is_refused():
    """F_n = 1e-9 sin(t) + sin(1e-6 t) > 0 until t = pi 1e6 s: the grid (12 points per 2 pi s) would need ~6e6
    points, more than its 200001; refused rather than taken as a contact end."""
    s = build_system(arctic(bending_modes=0, hull_stiffness_lambda=None))
    sol = ModalSolution(system=s, sigma_j=-np.array([[1.0, 1e-12]]), omega_j=np.array([[1.0, 1e-6]]),
                        a_j=np.array([[0.5, 0.5]]), b_j=np.array([[1e-9, 1.0]]))
    with pytest.raises(ArithmeticError):
        find_peak(sol)


def test_derivatives_and_the_free_mass_response_eqs_12_31():
    """coordinate(.., 1 and 2) and force_rate_n_s equal central differences of the series (1e-5 of their
    peaks; the difference's error (omega h)^2/6 is ~2e-6 for the mode); the free mass u'' = -gain F_n with u(0) = u'(0) = 0: derivative 2 is -gain F_n (1e-13), and
    derivatives 1 and 0 are its first and second trapezoid integrals (1e-6)."""
    sol = solve_headon(arctic(kappa=0.3, bending_modes=1), mass_distribution="uniform").modal
    te = float(find_peak(sol).contact_end_s[0])
    t = np.linspace(0.0, te, 20001)
    h = t[1] - t[0]
    for lab in ("heave", "mode1"):
        q = sol.coordinate(lab, t)[0]
        v = sol.coordinate(lab, t, 1)[0]
        a = sol.coordinate(lab, t, 2)[0]
        assert np.max(np.abs(v[1:-1] - (q[2:] - q[:-2]) / (2 * h))) < 1e-5 * np.max(np.abs(v))
        assert np.max(np.abs(a[1:-1] - (v[2:] - v[:-2]) / (2 * h))) < 1e-5 * np.max(np.abs(a))
    f = sol.force_n(t)[0]
    fr = sol.force_rate_n_s(t)[0]
    assert np.max(np.abs(fr[1:-1] - (f[2:] - f[:-2]) / (2 * h))) < 1e-5 * np.max(np.abs(fr))
    gain = np.array([2.5e-8])
    u2 = sol.free_mass_displacement(gain, t, 2)[0]
    u1 = sol.free_mass_displacement(gain, t, 1)[0]
    u0 = sol.free_mass_displacement(gain, t, 0)[0]
    np.testing.assert_allclose(u2, -gain[0] * f, rtol=0, atol=1e-13 * gain[0] * np.max(f))
    from scipy.integrate import cumulative_trapezoid

    i1 = cumulative_trapezoid(u2, t, initial=0.0)
    i0 = cumulative_trapezoid(u1, t, initial=0.0)
    assert u1[0] == 0.0 and u0[0] == 0.0
    assert np.max(np.abs(u1 - i1)) < 1e-6 * np.max(np.abs(u1))
    assert np.max(np.abs(u0 - i0)) < 1e-6 * np.max(np.abs(u0))
