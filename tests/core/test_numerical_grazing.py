"""core/headon/numerical/adaptive.py: the contact regime after a grazing step (docs/theory.md §6).

A grazing step is an event at the restart point itself (delta touches 0, u_p or D with zero rate), stepped
over by t_skip in the same regime; _after_grazing classifies the state after it. The rule (theory §6): two-way
crushing loads for delta > 0 and flies free otherwise; irreversible crushing flies free for delta <= u_p,
crushes again at delta >= D when rising, and otherwise unloads elastically from D' = max(D, delta) over the
crushed depth u_p' of D', which the law of eq 5 / eq 65 gives: a u^n + k_ice u = k_ice D', so
u_p' = D' - F_load(D') / k_ice is the u of that equation. The tests write u_p' in closed form: n = 1,
u = k_ice D / (a + k_ice) (eq 38); for any n, D' is built from a chosen u as D' = u + a u^n / k_ice.

The rams at the end start with an event at t = 0 whose grazing step ends with delta > 0 (a contact of
~1e-4 s that the solver's first step straddles): the next segment is crushing, not free flight.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from core.headon.numerical.adaptive import _after_grazing, simulate_adaptive
from core.headon.numerical.dof import Dof

A, K_ICE = 3.0e8, 1.0e9  # crushing coefficient [N/m^n] and ice stiffness [N/m]
D = 0.04  # largest indentation so far [m]
U_P = D * K_ICE / (A + K_ICE)  # its crushed depth, n = 1 (eq 38): 0.0307692... m


def _irr(d_now, r_now, d_max=D, u_p=U_P, a=A, n=1.0):
    return _after_grazing("irreversible", d_now, r_now, d_max, u_p, a, n, K_ICE)


def _crushed(d, a=A):
    """u of a u + k_ice u = k_ice d (n = 1) [m]."""
    return d * K_ICE / (a + K_ICE)


@pytest.mark.parametrize("r_now", [-0.5, 0.0, 0.5])
def test_irreversible_at_or_below_the_crushed_depth_flies_free(r_now):
    """delta <= u_p, whatever its rate: free flight, D and u_p kept (exactly; delta = u_p itself included)."""
    for d_now in (0.5 * U_P, U_P, -1e-3):
        assert _irr(d_now, r_now) == ("free", D, U_P), d_now


@pytest.mark.parametrize("d_now", [U_P + 1e-12, 0.5 * (U_P + D), D - 1e-12])
@pytest.mark.parametrize("r_now", [-0.5, 0.0, 0.5])
def test_irreversible_between_crushed_depth_and_d_unloads_elastically_from_d(d_now, r_now):
    """u_p < delta < D, rising or not: elastic over the crushed depth of D (D kept; u_p' = k_ice D /
    (a + k_ice), 1e-14 relative), recomputed from D: also when the u_p passed in was lower (0.9 u_p)."""
    for u_p_in in (U_P, 0.9 * U_P):
        new, d_max, u_p = _irr(d_now, r_now, u_p=u_p_in)
        assert (new, d_max) == ("elastic", D)
        assert u_p == pytest.approx(U_P, rel=1e-14)


@pytest.mark.parametrize("r_now", [0.5, 1e-9])
def test_irreversible_rising_at_d_crushes_again(r_now):
    """delta = D exactly (and above it) with a positive rate: crushing again, D and u_p kept (the caller
    records a larger D of a crushing step itself)."""
    assert _irr(D, r_now) == ("load", D, U_P)
    assert _irr(1.5 * D, r_now) == ("load", D, U_P)


def test_irreversible_at_d_with_zero_rate_unloads_from_d():
    """delta = D with zero rate (a maximum): elastic from D, u_p' = k_ice D / (a + k_ice) (1e-14)."""
    new, d_max, u_p = _irr(D, 0.0, u_p=0.0)
    assert (new, d_max) == ("elastic", D)
    assert u_p == pytest.approx(U_P, rel=1e-14)


@pytest.mark.parametrize("r_now", [0.0, -0.5])
def test_irreversible_above_d_not_rising_unloads_from_the_new_maximum(r_now):
    """delta = 1.5 D > D with rate <= 0 (an elastic step that crept above D): D' = delta, u_p' its crushed
    depth k_ice D' / (a + k_ice) (1e-14)."""
    new, d_max, u_p = _irr(1.5 * D, r_now)
    assert (new, d_max) == ("elastic", 1.5 * D)
    assert u_p == pytest.approx(_crushed(1.5 * D), rel=1e-14)


@pytest.mark.parametrize("n", [2.0, 1.5, 0.4])
def test_irreversible_crushed_depth_of_a_power_law(n):
    """Any exponent (the n = 2 closed form, the bracketed Newton otherwise): D' = u + a u^n / k_ice from a
    chosen u = 0.03 m (a = 1e9 N/m^n) gives u_p' = u to 1e-11 relative; D' above the former D (0.01 m)."""
    u, a = 0.03, 1.0e9
    d_new = u + a * u**n / K_ICE
    new, d_max, u_p = _irr(d_new, -0.1, d_max=0.01, u_p=0.005, a=a, n=n)
    assert (new, d_max) == ("elastic", d_new)
    assert u_p == pytest.approx(u, rel=1e-11)


@pytest.mark.parametrize("r_now", [-0.5, 0.0, 0.5])
def test_two_way_loads_for_positive_delta_and_flies_free_otherwise(r_now):
    """Two-way crushing: delta > 0 (1e-15 m or 0.5 m) loads, delta <= 0 (0 itself, -1e-3 m) flies free; the
    rate does not matter and D, u_p are never changed."""
    for d_now, regime in ((1e-15, "load"), (0.5, "load"), (2.0 * D, "load"), (0.0, "free"), (-1e-3, "free")):
        assert _after_grazing("two-way", d_now, r_now, D, U_P, A, 1.0, K_ICE) == (regime, D, U_P), d_now


# ---------------------------------------------------------------- rams whose first event is at t = 0

S = 0.5  # sin beta: surge's share of delta
M_SHIP, M1, M2 = 5.0e6, 2.0e4, 5.0e4  # surge and two hull modes [kg]
W1, W2 = 40.0, 5.0  # [rad/s]
A_STIFF = 1.0e9  # n = 1
V_SURGE, V1 = 1.0, 1.0
T_FAST = 2.0 * math.pi / W1


def _dof(r0):
    """Surge and two modes (s = 1, gain -s / m): delta' = S V_SURGE + V1 + v2 = r0 at t = 0 and
    delta''' = -(W1^2 V1 + W2^2 v2) < 0, so delta = r0 t - |delta'''| t^3 / 6: a contact of
    t_c = sqrt(6 r0 / |delta'''|) ~ 1e-4 s (r0 = 2e-6 m/s) whose end the first solver step steps over."""
    row = lambda x: np.array([x], dtype=float)
    v2 = r0 - (S * V_SURGE + V1)
    gain = row([0.0, -S / M_SHIP, -1.0 / M1, -1.0 / M2])
    s = row([-0.8, S, 1.0, 1.0])
    return Dof(labels=("bow_heave", "surge", "mode1", "mode2"), omega2=row([0.0, 0.0, W1**2, W2**2]), gain=gain,
               s=s, v0=row([0.0, V_SURGE, V1, v2]), g_mu1=np.full(1, 0.8), g_mu2=np.full(1, 0.6),
               length_m=np.full(1, 100.0), surge=1, floe_surge=None, stiffness_sum=np.sum(-gain * s, axis=-1))


def _energy(ev, r0):
    """Per segment: regime and the total energy at 50 times (kinetic + modal + eq 38 spring keq delta^2 / 2
    for delta > 0) relative to the initial kinetic energy."""
    m = np.array([M_SHIP, M1, M2])
    w2 = np.array([0.0, W1**2, W2**2])
    keq = 1.0 / (1.0 / A_STIFF + 1.0 / 1.0e9)
    e0 = 0.5 * np.sum(m * np.array([V_SURGE, V1, r0 - (S * V_SURGE + V1)]) ** 2)
    out = []
    for t0, t1, sol, regime, _, _ in ev.segments:
        y = sol(np.linspace(t0, t1, 50))
        q, qd = y[1:4].T, y[5:].T
        delta = q @ np.array([S, 1.0, 1.0])
        e = np.sum(0.5 * m * (qd**2 + w2 * q**2), axis=-1) + 0.5 * keq * np.maximum(delta, 0.0) ** 2
        out.append((regime, e / e0))
    return out


R0_RISING, R0_PAST_MAX = 2.0e-6, 1.0e-7  # initial delta' [m/s]: the grazing step ends before / after delta's maximum
T_SKIP = 1.0e-4 * T_FAST  # the grazing step (1e-4 of the fastest period)


def _run(r0, crushing):
    return simulate_adaptive(_dof(r0), A_STIFF, 1.0, 1.0e9, crushing, 60.0, 1e-11, T_FAST, 0.05)


def _short_contact(r0, t):
    """delta(t) = r0 t + j t^3 / 6 near t = 0 (q = 0, F = 0 at t = 0): j = delta''' = -sum s_i omega_i^2 v_i -
    keq r0 sum s_i^2 / m_i; the next terms are (omega t)^2 ~ 1e-5 smaller for t ~ 1e-4 s."""
    keq = 1.0 / (1.0 / A_STIFF + 1.0 / 1.0e9)
    v2 = r0 - (S * V_SURGE + V1)
    j = -(W1**2 * V1 + W2**2 * v2) - keq * r0 * (S**2 / M_SHIP + 1.0 / M1 + 1.0 / M2)
    return r0 * t + j * t**3 / 6.0, math.sqrt(-6.0 * r0 / j)


def _delta_at(seg, t):
    return float(np.array([-0.8, S, 1.0, 1.0]) @ seg[2](t)[:4])


def test_two_way_grazing_step_ending_inside_a_short_contact_goes_on_crushing():
    """delta leaves 0 at 2e-6 m/s and falls back at t_c = sqrt(6 r0 / |delta'''|) = 8.8e-5 s; the first solver
    step (~5e-4 s) ends below 0, so the loss event fires at t = 0 itself: grazing. After the step of t_skip
    delta is still > 0 (rising): the next segment loads (not free flight) with D = delta(t_skip) (its
    largest value so far; cubic closed form, 1e-4) and ends at t_c (1e-4); then free flights and contacts;
    the total energy is conserved on every segment (1e-9 relative)."""
    ev, _, _, _, n_contacts, _ = _run(R0_RISING, "two-way")
    graze, crush = ev.segments[0], ev.segments[1]
    assert graze[3] == "load" and graze[1] == pytest.approx(T_SKIP, rel=1e-12)
    d_skip, t_c = _short_contact(R0_RISING, T_SKIP)
    assert _delta_at(graze, graze[1]) == pytest.approx(d_skip, rel=1e-4) and d_skip > 0.0
    assert crush[3] == "load" and crush[0] == graze[1]
    assert crush[1] == pytest.approx(t_c, rel=1e-4)
    assert ev.history(np.array([0.5 * (crush[0] + crush[1])]))["max_indentation_m"][0] == pytest.approx(d_skip,
                                                                                                       rel=1e-4)
    regimes = [seg[3] for seg in ev.segments]
    assert regimes[2] == "free" and n_contacts == 1 + regimes.count("free") >= 3
    for regime, e in _energy(ev, R0_RISING):
        np.testing.assert_allclose(e, 1.0, rtol=1e-9, atol=0.0, err_msg=regime)


def _irreversible_energies(ev):
    """(regime, energy at 50 times) per segment: kinetic + modal + the ice's stored energy (F^2 / (2 k_ice)
    crushing with F = keq delta, k_ice (delta - u_p)^2 / 2 elastic, 0 free)."""
    m = np.array([M_SHIP, M1, M2])
    w2 = np.array([0.0, W1**2, W2**2])
    keq = 1.0 / (1.0 / A_STIFF + 1.0 / 1.0e9)
    out = []
    for t0, t1, sol, regime, _, u_p in ev.segments:
        y = sol(np.linspace(t0, t1, 50))
        q, qd = y[1:4].T, y[5:].T
        delta = q @ np.array([S, 1.0, 1.0])
        stored = {"load": 0.5 * (keq * np.maximum(delta, 0.0)) ** 2 / 1.0e9, "free": 0.0 * delta,
                  "elastic": 0.5 * 1.0e9 * (delta - u_p) ** 2}[regime]
        out.append((regime, np.sum(0.5 * m * (qd**2 + w2 * q**2), axis=-1) + stored))
    return out


def _check_irreversible_energy(ev, r0):
    e0 = 0.5 * np.sum(np.array([M_SHIP, M1, M2]) * np.array([V_SURGE, V1, r0 - (S * V_SURGE + V1)]) ** 2)
    previous = e0
    for regime, e in _irreversible_energies(ev):
        assert e[0] <= previous + 1e-9 * e0, regime
        np.testing.assert_array_less(np.abs(e - e[0]) * (regime != "load"), 1e-9 * e0)
        previous = e[-1]
    assert previous < e0 * (1.0 - 1e-3)


def _grazing_reloads(ev):
    """Elastic segments of length t_skip followed by crushing: a touch at u_p whose reload at D fires within
    t_tiny (D - u_p = D / 2 ~ 1e-11 m here), stepped over and classified as crushing (rising at D)."""
    segs = ev.segments
    return [i for i in range(1, len(segs) - 1) if segs[i][3] == "elastic" and segs[i - 1][3] == "free"
            and segs[i][1] - segs[i][0] == pytest.approx(T_SKIP, rel=1e-12) and segs[i + 1][3] == "load"]


def test_irreversible_grazing_step_ending_before_the_maximum_goes_on_crushing():
    """As the two-way case: the grazing step ends rising, at delta = D: crushing again with D = delta(t_skip)
    (1e-4, cubic) and u_p = 0 (nothing unloaded yet); that contact's maximum starts the elastic unloading.
    Later touches at u_p = D / 2 (keq = k_ice / 2) reload within t_tiny: grazing steps in the elastic regime,
    classified as crushing (rising at D). Energy: conserved (1e-9) on free and elastic segments, never
    gained across segments, lost while crushing."""
    ev, _, _, _, n_contacts, _ = _run(R0_RISING, "irreversible")
    graze, crush = ev.segments[0], ev.segments[1]
    d_skip, _ = _short_contact(R0_RISING, T_SKIP)
    assert graze[3] == "load" and graze[1] == pytest.approx(T_SKIP, rel=1e-12)
    assert crush[3] == "load" and crush[4] == pytest.approx(d_skip, rel=1e-4) and crush[5] == 0.0
    assert ev.segments[2][3] == "elastic"
    assert ev.segments[2][5] == pytest.approx(0.5 * ev.segments[2][4], rel=1e-12)  # u_p of D: F = k_ice D / 2
    assert len(_grazing_reloads(ev)) >= 1
    assert n_contacts == 1 + [seg[3] for seg in ev.segments].count("free")
    _check_irreversible_energy(ev, R0_RISING)


def test_irreversible_grazing_step_ending_past_the_maximum_unloads_from_it():
    """r0 = 1e-7 m/s: delta's maximum (t_c / sqrt 3 = 1.1e-5 s) falls inside the grazing step of t_skip =
    1.6e-5 s, so the step ends at delta = D (the largest delta recorded, the step's end) falling: elastic
    unloading from D = delta(t_skip) (cubic closed form, 1e-3) with u_p = k_ice D / (a + k_ice) = D / 2 (1e-12);
    energy as above."""
    ev, _, _, _, n_contacts, _ = _run(R0_PAST_MAX, "irreversible")
    graze, unload = ev.segments[0], ev.segments[1]
    d_skip, t_c = _short_contact(R0_PAST_MAX, T_SKIP)
    assert t_c / math.sqrt(3.0) < T_SKIP < t_c
    assert graze[3] == "load" and graze[1] == pytest.approx(T_SKIP, rel=1e-12)
    assert unload[3] == "elastic" and unload[4] == pytest.approx(d_skip, rel=1e-3)
    assert unload[4] == pytest.approx(_delta_at(graze, graze[1]), rel=1e-12)
    assert unload[5] == pytest.approx(unload[4] * 1.0e9 / (A_STIFF + 1.0e9), rel=1e-12)
    assert ev.segments[2][3] == "free" and len(_grazing_reloads(ev)) >= 1
    assert n_contacts == 1 + [seg[3] for seg in ev.segments].count("free")
    _check_irreversible_energy(ev, R0_PAST_MAX)
