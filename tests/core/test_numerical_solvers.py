"""docs/theory.md §6, the two time integrators of the numerical ram (RK4 and adaptive DOP853), fast.

A ship reduced to its surge coordinate (omega^2 = 0, gain -g, s = sin(beta)) meets the ice: the
indentation obeys delta'' = -s g F(delta), whose solution is known in closed form:
- linear crushing (n = 1, F = keq delta, eq 38): a half sine of omega^2 = s g keq, max indentation
  D = s v / omega at t = pi / (2 omega), two-way end at pi / omega;
- any exponent: the energy balance W(D) = s v^2 / (2 g) with W the work of the series split, written
  from eq 5 and eq 65 as W = a u^(n+1) / (n + 1) + F^2 / (2 k_ice), F = a u^n; two-way crushing is time
  symmetric (end = 2 x time of max);
- irreversible crushing unloads on the elastic ice alone (omega_e^2 = s g k_ice) from D to u_p: the
  contact ends a quarter period pi / (2 omega_e) after the maximum.
These give Fmax, the time of max and the contact end independently of the code; the clock (a time
shifted by a step) is checked to 1e-3 of a step. Each test states its tolerance.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from core.headon.numerical.adaptive import simulate_adaptive
from core.headon.numerical.dof import Dof
from core.headon.numerical.limits import NumericalRamError
from core.headon.numerical.rk4 import (
    dot_last,
    fast_load_force_n,
    hermite_root,
    rk4_load_force_n,
    simulate_rk4,
)

S = 0.5  # sin(beta)
G_S = 2.0e-7  # G_mu2 / (M (1 + dx)) [1/kg]
V = 2.0  # [m/s]
A_LIN, K_ICE = 1.0e8, 1.0e9  # crushing a [N/m] for n = 1, elastic ice [N/m]
KEQ = 1.0 / (1.0 / A_LIN + 1.0 / K_ICE)
W_E = math.sqrt(S * G_S * K_ICE)  # elastic unloading [rad/s]
T_E = 2.0 * math.pi / W_E  # the bounce period
DT = T_E / 32.0


def surge_dof(speeds=(V,), gains=None, floe_gain=None):
    """Batch of surge-only rams (the bow_heave coordinate is inert: s = 0, gain 0), optionally a floe."""
    n = len(speeds)
    g = np.full(n, G_S) if gains is None else np.asarray(gains, dtype=float)
    labels = ["bow_heave", "surge"]
    om = [np.zeros(n), np.zeros(n)]
    ga = [np.zeros(n), -g]
    ss = [np.zeros(n), np.full(n, S)]
    floe = None
    if floe_gain is not None:
        floe = 2
        labels.append("floe_surge")
        om.append(np.zeros(n))
        ga.append(np.full(n, floe_gain))
        ss.append(np.full(n, -S))
    s = np.stack(ss, axis=-1)
    v0 = np.zeros_like(s)
    v0[:, 1] = speeds
    gain = np.stack(ga, axis=-1)
    return Dof(labels=tuple(labels), omega2=np.stack(om, axis=-1), gain=gain, s=s, v0=v0,
               g_mu1=np.full(n, 0.8), g_mu2=np.full(n, 0.6), length_m=np.full(n, 100.0), surge=1,
               floe_surge=floe, stiffness_sum=np.sum(-gain * s, axis=-1))


def energy_peak(a, n, k, v=V, g=G_S):
    """(D, Fmax) of the energy balance a u^(n+1)/(n+1) + (a u^n)^2/(2k) = s v^2/(2g) (eqs 5, 65)."""
    target = S * v * v / (2.0 * g)
    u = brentq(lambda u: a * u ** (n + 1) / (n + 1) + (a * u**n) ** 2 / (2 * k) - target, 0.0, 10.0,
               xtol=1e-16, rtol=1e-15)
    f = a * u**n
    return u + f / k, f


def lin_expected(v=V, g=G_S, k=K_ICE, a=A_LIN):
    keq = 1.0 / (1.0 / a + 1.0 / k)
    w = math.sqrt(S * g * keq)
    w_e = math.sqrt(S * g * k)
    d = S * v / w
    return dict(D=d, F=keq * d, t_max=math.pi / (2 * w), end_two=math.pi / w,
                end_irr=math.pi / (2 * w) + math.pi / (2 * w_e))


def _arr(*x, n=1):
    return [np.full(n, float(v)) for v in x]


# ---------------------------------------------------------------- helpers of rk4.py

def test_dot_last_is_the_row_sum_of_products():
    """sum_k s_k q_k (eq 3) per row, to rounding (1e-15)."""
    rng = np.random.default_rng(3)
    s, q = rng.normal(size=(4, 5)), rng.normal(size=(4, 5))
    np.testing.assert_allclose(dot_last(s, q), np.sum(s * q, axis=1), rtol=1e-14)
    np.testing.assert_array_equal(dot_last(s[:, :1], q[:, :1]), s[:, 0] * q[:, 0])


def test_hermite_root_of_a_cubic_and_of_its_derivative():
    """The cubic Hermite p of end values p0, p1 and slopes d0, d1 over a step h: the root of p(x) = level
    and of p'(x) = 0 in [0, 1] equal numpy.roots of the same cubic written in monomial form (1e-12)."""
    for p0, p1, d0, d1, h, level in ((0.0, 1.0, 3.0, -2.0, 0.5, 0.4), (2.0, -1.0, 1.0, -4.0, 1.0, 0.0),
                                     (1.0, 1.2, 0.9, -0.8, 0.3, 1.1)):  # p - level changes sign over the step
        assert (p0 - level) * (p1 - level) < 0
        # p(x) = p0 H00 + h d0 H10 + p1 H01 + h d1 H11
        c = np.polynomial.polynomial.Polynomial([p0, h * d0, 3 * (p1 - p0) - h * (2 * d0 + d1),
                                                 2 * (p0 - p1) + h * (d0 + d1)])
        assert c(0.0) == pytest.approx(p0) and c(1.0) == pytest.approx(p1)
        assert c.deriv()(0.0) == pytest.approx(h * d0) and c.deriv()(1.0) == pytest.approx(h * d1)
        for derivative, poly in ((0, c - level), (1, c.deriv())):
            roots = [r.real for r in poly.roots() if abs(r.imag) < 1e-12 and -1e-12 <= r.real <= 1 + 1e-12]
            x, val = hermite_root(np.array([p0]), np.array([p1]), np.array([d0]), np.array([d1]), h, level, derivative)
            assert min(abs(x[0] - r) for r in roots) < 1e-12, (derivative, x, roots)
            assert val[0] == pytest.approx(c(x[0]), rel=1e-12, abs=1e-12)


def test_fast_load_force_closed_forms():
    """n = 1: keq delta (eq 38); n = 2: the root of a u^2 + k u = k delta; delta <= 0: 0. 1e-13."""
    d = np.array([-1.0, 0.0, 1e-3, 0.2])
    a, k = np.full(4, 3e7), np.full(4, 2e9)
    f1 = fast_load_force_n(d, a, np.ones(4), k)
    np.testing.assert_allclose(f1, np.maximum(d, 0) / (1 / 3e7 + 1 / 2e9), rtol=1e-13, atol=0)
    f2 = fast_load_force_n(d, a, np.full(4, 2.0), k)
    u = f2 / 3e7
    u = np.sqrt(u)
    np.testing.assert_allclose((3e7 * u * u + 2e9 * u)[2:], 2e9 * d[2:], rtol=1e-13)
    np.testing.assert_array_equal(f2[:2], [0.0, 0.0])
    np.testing.assert_allclose(rk4_load_force_n(d, a, np.full(4, 1.4), k, False)[2:] / 3e7,
                               (d[2:] - rk4_load_force_n(d, a, np.full(4, 1.4), k, False)[2:] / 2e9) ** 1.4, rtol=1e-12)
    np.testing.assert_array_equal(rk4_load_force_n(d, a, np.ones(4), k, True), f1)


# ---------------------------------------------------------------- RK4 against the closed forms

@pytest.mark.parametrize("crushing", ["two-way", "irreversible"])
def test_rk4_linear_ram_is_the_half_sine_and_its_clock(crushing):
    """n = 1: Fmax = keq s v / omega (1e-7), max indentation D (1e-7), time of max pi / (2 omega) and contact end
    (two-way pi / omega, irreversible + pi / (2 omega_e)) to 1e-3 of a step; one contact; the steps taken
    are those up to the step containing the end; recorded times are k dt."""
    e = lin_expected()
    end = e["end_two"] if crushing == "two-way" else e["end_irr"]
    out = simulate_rk4(surge_dof(), *_arr(A_LIN, 1.0, K_ICE), crushing, DT, 30.0, record=True)
    assert out["finished"][0]
    assert out["fmax_n"][0] == pytest.approx(e["F"], rel=1e-7)
    assert out["max_indentation_m"][0] == pytest.approx(e["D"], rel=1e-7)
    assert abs(out["time_of_max_s"][0] - e["t_max"]) < 1e-3 * DT
    assert abs(out["contact_end_s"][0] - end) < 1e-3 * DT
    assert out["n_contacts"][0] == 1
    assert out["n_steps"] == math.ceil(end / DT)
    rec = out["record"]
    np.testing.assert_allclose(rec["t"], np.arange(out["n_steps"] + 1) * DT, rtol=1e-15, atol=0)
    i_max = int(e["t_max"] // DT)
    assert rec["dmax"][i_max] < e["D"] <= rec["dmax"][i_max + 2] * (1 + 1e-7)
    # crushed depth u_p = D - F(D) / k_ice (irreversible), none in two-way crushing
    u_p = {"irreversible": e["D"] - e["F"] / K_ICE, "two-way": 0.0}[crushing]
    assert rec["up"][-1] == pytest.approx(u_p, rel=1e-7, abs=0.0)
    assert rec["up"][0] == 0.0


def test_rk4_is_fourth_order():
    """Linear two-way ram: the Fmax error falls about 16x per halving of dt (> 12x), as RK4 should."""
    e = lin_expected()
    err = []
    w = math.sqrt(S * G_S * KEQ)
    for m in (8, 16):
        dt = 2 * math.pi / w / m
        out = simulate_rk4(surge_dof(), *_arr(A_LIN, 1.0, K_ICE), "two-way", dt, 30.0)
        err.append(abs(out["max_indentation_m"][0] - e["D"]) / e["D"])
    assert err[0] / err[1] > 12.0, err


@pytest.mark.parametrize("n", [1.4, 0.6, 2.0])
def test_rk4_any_exponent_meets_the_energy_balance(n):
    """F = a u^n in series with k_ice: Fmax and D from the energy balance (1e-4: u^n is not smooth at the
    first touch, so RK4 at 32 steps per bounce period is not fourth order here; observed <= 3e-5); two-way end = 2 x time of max;
    irreversible: the same time of max and end = time of max + pi / (2 omega_e) (1e-3 of a step)."""
    a = 3.0e8 if n != 2.0 else 5.0e9
    d_ref, f_ref = energy_peak(a, n, K_ICE)
    two = simulate_rk4(surge_dof(), *_arr(a, n, K_ICE), "two-way", DT, 30.0)
    irr = simulate_rk4(surge_dof(), *_arr(a, n, K_ICE), "irreversible", DT, 30.0)
    for out in (two, irr):
        assert out["finished"][0] and out["n_contacts"][0] == 1
        assert out["fmax_n"][0] == pytest.approx(f_ref, rel=1e-4)
        assert out["max_indentation_m"][0] == pytest.approx(d_ref, rel=1e-4)
    t_max = two["time_of_max_s"][0]
    assert abs(two["contact_end_s"][0] - 2.0 * t_max) < 1e-3 * DT
    assert abs(irr["time_of_max_s"][0] - t_max) < 1e-3 * DT
    assert abs(irr["contact_end_s"][0] - (t_max + math.pi / (2 * W_E))) < 1e-3 * DT


def test_rk4_batch_drops_finished_cases_and_equals_single_runs():
    """A batch of 4 rams ending at different times (speeds, gains, exponents 1 and 1.4 mixed: the general
    split) equals the single runs of the same dt (1e-13) and the closed forms (Fmax 1e-5 linear, 1e-4 for
    n = 1.4; times 1e-2 dt: the 4x-gain case has twice omega dt, observed 2.5e-3 dt); the batch takes the steps of its longest ram."""
    speeds, gains = [2.0, 1.0, 3.0, 2.5], [G_S, 4 * G_S, 0.5 * G_S, 2 * G_S]
    expo = np.array([1.0, 1.0, 1.4, 1.0])
    a = np.array([A_LIN, A_LIN, 3e8, A_LIN])
    k = np.full(4, K_ICE)
    for crushing in ("two-way", "irreversible"):
        b = simulate_rk4(surge_dof(speeds, gains), a, expo, k, crushing, DT, 30.0)
        steps = []
        for i in range(4):
            r = simulate_rk4(surge_dof([speeds[i]], [gains[i]]), a[i:i + 1], expo[i:i + 1], k[i:i + 1], crushing,
                             DT, 30.0)
            for key in ("fmax_n", "time_of_max_s", "contact_end_s", "max_indentation_m"):
                assert b[key][i] == pytest.approx(r[key][0], rel=1e-13), (crushing, i, key)
            assert b["n_contacts"][i] == r["n_contacts"][0] == 1
            steps.append(r["n_steps"])
        for i in (0, 1, 3):  # linear: the half sine
            e = lin_expected(v=speeds[i], g=gains[i])
            end = e["end_two"] if crushing == "two-way" else e["end_irr"]
            assert b["fmax_n"][i] == pytest.approx(e["F"], rel=1e-5)
            assert abs(b["time_of_max_s"][i] - e["t_max"]) < 1e-2 * DT
            assert abs(b["contact_end_s"][i] - end) < 1e-2 * DT
        assert b["fmax_n"][2] == pytest.approx(energy_peak(a[2], expo[2], K_ICE, speeds[2], gains[2])[1], rel=1e-4)
        assert b["n_steps"] == max(steps) and len(set(steps)) == 4
        assert b["finished"].all()


def test_rk4_ends_on_the_relative_surge_velocity_of_a_light_floe():
    """A floe lighter than the ship (floe gain 3 g): after the bounce the ship still moves forward,
    but the closing velocity s (u_x' - u_ix') is negative, so the ram ends at the first separation;
    reduced mass: g_rel = 4 g. Two-way linear: end pi / omega (1e-3 dt), Fmax keq s v / omega (1e-5; omega dt
    is twice the ship-alone one, observed 6e-7)."""
    out = simulate_rk4(surge_dof(floe_gain=3 * G_S), *_arr(A_LIN, 1.0, K_ICE), "two-way", DT, 30.0, record=True)
    e = lin_expected(g=4 * G_S)
    assert out["finished"][0]
    assert out["fmax_n"][0] == pytest.approx(e["F"], rel=1e-5)
    assert abs(out["contact_end_s"][0] - e["end_two"]) < 1e-3 * DT
    v_ship = out["record"]["qd"][-1][1]
    # still forward: v (g_f - g_s) / (g_f + g_s); 1e-3 (the last step crosses the separation kink)
    assert v_ship == pytest.approx(V * (1 - 2 * 1 / 4), rel=1e-3)


def test_rk4_unfinished_case_is_not_finished():
    """A time cap shorter than the contact: not finished, NaN results (float arrays), no contacts counted,
    steps = ceil(cap / dt)."""
    out = simulate_rk4(surge_dof(), *_arr(A_LIN, 1.0, K_ICE), "two-way", DT, 0.5)
    assert not out["finished"][0] and out["n_steps"] == math.ceil(0.5 / DT)
    for key in ("fmax_n", "time_of_max_s", "contact_end_s", "max_indentation_m"):
        assert out[key].dtype == np.float64 and np.isnan(out[key][0]), key
    assert out["n_contacts"].dtype.kind == "i" and out["n_contacts"][0] == 0


def test_rk4_evaluator_history_follows_the_half_sine():
    """Cubic Hermite dense output of the recorded steps: F(t) = keq D sin(omega t) to 1e-6 of Fmax; the
    surge velocity v cos(omega t) to 1e-6 v; times as asked."""
    from core.headon.numerical.rk4 import RK4Evaluator

    e = lin_expected()
    w = math.sqrt(S * G_S * KEQ)
    out = simulate_rk4(surge_dof(), *_arr(A_LIN, 1.0, K_ICE), "two-way", DT, 30.0, record=True)
    r = out["record"]
    ev = RK4Evaluator(surge_dof(), A_LIN, 1.0, K_ICE, "two-way", r["t"], r["q"], r["qd"], r["acc"], r["dmax"], r["up"])
    t = np.linspace(0.0, 0.999 * e["end_two"], 157)
    h = ev.history(t)
    np.testing.assert_array_equal(h["time_s"], t)
    assert np.max(np.abs(h["normal_force_n"] - e["F"] * np.sin(w * t))) < 1e-6 * e["F"]
    assert np.max(np.abs(h["surge_velocity_m_s"] - V * np.cos(w * t))) < 1e-6 * V
    assert np.max(np.abs(h["indentation_m"] - e["D"] * np.sin(w * t))) < 1e-6 * e["D"]
    # the whole recorded span, both ends included: the recorded states themselves (1e-12)
    ends = ev.history(r["t"][[0, -1]])
    np.testing.assert_allclose(ends["surge_m"], [r["q"][0][1], r["q"][-1][1]], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(ends["surge_velocity_m_s"], [r["qd"][0][1], r["qd"][-1][1]], rtol=1e-12)
    # the largest indentation so far, of the step's start: 0 at t = 0, D after the maximum (1e-7)
    assert h["max_indentation_m"][0] == 0.0 and h["max_indentation_m"][-1] == pytest.approx(e["D"], rel=1e-7)


# ---------------------------------------------------------------- adaptive against the closed forms

def _adaptive(dof, a, n, crushing, rtol=1e-11, k=K_ICE, t_cap=30.0, max_steps=None):
    d_ref = 0.1
    return simulate_adaptive(dof, a, n, k, crushing, t_cap, rtol, T_E, d_ref, max_steps)


@pytest.mark.parametrize("crushing", ["two-way", "irreversible"])
def test_adaptive_linear_ram_is_the_half_sine(crushing):
    """n = 1: D = s v / omega (1e-9), time of max pi / (2 omega), end pi / omega or + pi / (2 omega_e) (1e-9 s);
    one contact; the dense output is the half sine (1e-8 of Fmax)."""
    e = lin_expected()
    end = e["end_two"] if crushing == "two-way" else e["end_irr"]
    ev, d_max, t_dmax, t_end, n_contacts, n_steps = _adaptive(surge_dof(), A_LIN, 1.0, crushing)
    assert d_max == pytest.approx(e["D"], rel=1e-9)
    assert t_dmax == pytest.approx(e["t_max"], abs=1e-9)
    assert t_end == pytest.approx(end, abs=1e-9)
    assert n_contacts == 1 and n_steps > 0
    w = math.sqrt(S * G_S * KEQ)
    t = np.linspace(0.0, e["t_max"], 50)
    h = ev.history(t)
    assert np.max(np.abs(h["normal_force_n"] - e["F"] * np.sin(w * t))) < 1e-8 * e["F"]
    # after the maximum: the half sine goes on (two-way), or the elastic quarter period (irreversible)
    t2 = np.linspace(e["t_max"], end, 50)
    f2 = {"two-way": e["F"] * np.sin(w * t2), "irreversible": e["F"] * np.cos(W_E * (t2 - e["t_max"]))}[crushing]
    assert np.max(np.abs(ev.history(t2)["normal_force_n"] - f2)) < 1e-8 * e["F"]


@pytest.mark.parametrize("n", [1.4, 0.6, 2.0])
def test_adaptive_any_exponent_meets_the_energy_balance(n):
    """As the RK4 test: D from the energy balance (1e-9), two-way end = 2 x time of max, irreversible end =
    time of max + pi / (2 omega_e) (1e-8 s)."""
    a = 3.0e8 if n != 2.0 else 5.0e9
    d_ref, _ = energy_peak(a, n, K_ICE)
    _, d2, t2, e2, c2, _ = _adaptive(surge_dof(), a, n, "two-way")
    _, di, ti, ei, ci, _ = _adaptive(surge_dof(), a, n, "irreversible")
    assert d2 == pytest.approx(d_ref, rel=1e-9) and di == pytest.approx(d_ref, rel=1e-9)
    assert e2 == pytest.approx(2 * t2, abs=1e-8)
    assert ti == pytest.approx(t2, abs=1e-8)
    assert ei == pytest.approx(ti + math.pi / (2 * W_E), abs=1e-8)
    assert c2 == ci == 1


def test_adaptive_ends_on_the_relative_surge_velocity_of_a_light_floe():
    """As the RK4 test: floe gain 3 g, the ram ends at pi / omega of g_rel = 4 g (1e-9 s)."""
    e = lin_expected(g=4 * G_S)
    _, d_max, _, t_end, n_c, _ = _adaptive(surge_dof(floe_gain=3 * G_S), A_LIN, 1.0, "two-way")
    assert t_end == pytest.approx(e["end_two"], abs=1e-9) and d_max == pytest.approx(e["D"], rel=1e-9) and n_c == 1


def test_adaptive_caps_raise():
    """The time cap and the step budget raise NumericalRamError naming max_time_s / body."""
    with pytest.raises(NumericalRamError) as ex:
        _adaptive(surge_dof(), A_LIN, 1.0, "two-way", t_cap=0.5)
    assert ex.value.field == "max_time_s"
    with pytest.raises(NumericalRamError) as ex:
        _adaptive(surge_dof(), A_LIN, 1.0, "two-way", max_steps=3)
    assert ex.value.field == "body"
    _adaptive(surge_dof(), A_LIN, 1.0, "two-way", max_steps=2000)


def test_irreversible_ram_reloads_when_a_hull_ripple_passes_d_within_one_step():
    """M.V. ARCTIC, 1 consistent mode, C1 3.986 MPa (the keq-reproducing value), C2 = 0, 4 kn.

    On the elastic unloading branch the hull mode makes delta pass the reload indentation D and fall back
    inside one DOP853 step at rtol 1e-9; a level event cannot see that, and the missed reload once lowered
    Fmax by 1.3e-4 (rtol 1e-8 and 1e-10 did not miss it). Fmax must not depend on rtol beyond 1e-7."""
    from core.constants import KNOT
    from core.headon.analytical import with_mode_mass_shape
    from core.headon.numerical import PressureLaw, simulate_ram
    from tests.conftest import arctic

    params = with_mode_mass_shape(arctic(kappa=0.2, speed_m_s=4 * KNOT, hull_stiffness_lambda=25.0, bending_modes=1),
                                  "consistent")
    law = PressureLaw(c1_pa=3.98587695451206e6, c2=0.0, elastic_stiffness_n_m=2e10, kind="power")
    f = [simulate_ram(params, law, crushing="irreversible", n_history=2, rtol=r).fmax_n for r in (1e-8, 1e-9, 1e-10)]
    assert max(f) / min(f) - 1 < 1e-7
