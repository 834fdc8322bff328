"""core/headon/numerical/adaptive.py: the reload search, cancellation polling, the history's ends and the
free-flight segments of a ram with several contacts (docs/theory.md §6).

_first_crossing is checked on synthetic dense outputs whose crossing of the level is known in closed form.
The multi-contact ram is a two-DOF surge + hull-mode system (a light, fast mode carries the contact, the
heavy surge keeps closing in): in two-way crushing the law is elastic, so the total energy
sum m_i (q_i'^2 + omega_i^2 q_i^2) / 2 + W(delta), W the work of eq 38 / the series split, is conserved
through loading, free flight and re-contact; at the end (delta <= 0) it is all kinetic and modal energy.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from core.headon.numerical import adaptive
from core.headon.numerical.adaptive import (
    RELOAD_SAMPLES_PER_STEP,
    _first_crossing,
    simulate_adaptive,
)
from core.headon.numerical.dof import Dof
from core.headon.numerical.limits import NumericalRamError, RamCancelled

LEVEL = 0.08


class _Dense:
    """Dense output of one coordinate q(t) = delta(t) given as a python function (same value batched or alone)."""

    def __init__(self, steps, fn):
        self.t = np.asarray(steps, dtype=float)
        self.fn = fn

    def sol(self, t):
        q = self.fn(np.asarray(t, dtype=float))
        return np.atleast_1d(q)[None, ...] if np.ndim(t) else np.array([q])


def _crossing(steps, fn, level=LEVEL):
    return _first_crossing(_Dense(steps, fn), np.array([1.0]), 1, float(steps[0]), level)


@pytest.mark.parametrize("t_cross", [0.013, 0.09, 0.4711, 1.7])
def test_first_crossing_of_a_sine_is_its_closed_form(t_cross):
    """delta = LEVEL + 1e-3 sin(w (t - t_c)) rises through LEVEL at t_c (w = 1 rad/s, first rise after 0):
    found to 1e-14 s in the first sub-interval of a step, the second, a later one, and in a later step
    (steps 0, 1, 2)."""
    t = _crossing([0.0, 1.0, 2.0], lambda t: LEVEL + 1e-3 * np.sin(t - t_cross))
    assert t == pytest.approx(t_cross, abs=1e-14)


def test_first_crossing_with_a_single_step_of_two_points():
    """A dense output of one step (two step times) is searched too: crossing of a line at 0.3 (1e-14)."""
    assert _crossing([0.0, 1.0], lambda t: LEVEL + 1e-2 * (t - 0.3)) == pytest.approx(0.3, abs=1e-14)
    assert _crossing([0.0], lambda t: LEVEL + 1e-2 * (t - 0.3)) is None  # no step: nothing to search


def test_first_crossing_finds_a_ripple_seen_by_one_sample_only():
    """A hull-mode ripple that rises above D and falls back within 1/8 of a sample spacing, centred on the
    k-th dense-output sample of the step (k = 1, 5, 16; RELOAD_SAMPLES_PER_STEP per step): the rise of the
    parabola LEVEL + c - (t - t_k)^2 through LEVEL, t_k - sqrt(c), to 1e-13 s."""
    h = 1.0 / RELOAD_SAMPLES_PER_STEP
    c = (h / 16.0) ** 2
    for k in (1, 5, 16):
        t_k = k * h
        t = _crossing([0.0, 1.0, 2.0], lambda t, t_k=t_k: LEVEL + c - (t - t_k) ** 2)
        assert t == pytest.approx(t_k - math.sqrt(c), abs=1e-13), k


def test_first_crossing_ignores_a_touch_of_the_level():
    """delta reaching D exactly at a sample without exceeding it (a tangent touch) is no reload."""
    h = 1.0 / RELOAD_SAMPLES_PER_STEP
    assert _crossing([0.0, 1.0], lambda t: LEVEL - (t - 4 * h) ** 2) is None
    assert _crossing([0.0, 1.0], lambda t: LEVEL - 1e-3 * (1.0 + 0.0 * t)) is None  # always below


class _ShiftedDense(_Dense):
    """As _Dense, the value alone (scalar t) shifted by ``shift`` against the batched one."""

    def __init__(self, steps, fn, shift):
        super().__init__(steps, fn)
        self.shift = shift

    def sol(self, t):
        out = super().sol(t)
        return out + self.shift if np.ndim(t) == 0 else out


@pytest.mark.parametrize("shift", [0.5, 1e-4])
def test_first_crossing_at_the_low_end_when_the_scalar_value_is_already_above(shift):
    """Batched samples of delta = LEVEL + 1e-3 (t - 0.3) first exceed LEVEL at the sample after 0.3; if the
    scalar evaluation brentq would use is above LEVEL already at the sample before (shifted by 1e-4 or
    0.5 against the batched one, more than the 5e-5 below LEVEL there), the crossing is that low end (exact)."""
    h = 1.0 / RELOAD_SAMPLES_PER_STEP
    sol = _ShiftedDense([0.0, 1.0], lambda t: LEVEL + 1e-3 * (t - 0.3), shift)
    t = _first_crossing(sol, np.array([1.0]), 1, 0.0, LEVEL)
    assert t == h * math.floor(0.3 / h)


# ---------------------------------------------------------------- surge-only ram (as test_numerical_solvers)

S = 0.5
G_S = 2.0e-7
V = 2.0
A_LIN, K_ICE = 1.0e8, 1.0e9
KEQ = 1.0 / (1.0 / A_LIN + 1.0 / K_ICE)
W_E = math.sqrt(S * G_S * K_ICE)
T_E = 2.0 * math.pi / W_E


def _dof(labels, omega2, gain, s, v0, surge=1, floe=None):
    row = lambda x: np.array([x], dtype=float)
    gain = row(gain)
    s = row(s)
    return Dof(labels=tuple(labels), omega2=row(omega2), gain=gain, s=s, v0=row(v0), g_mu1=np.full(1, 0.8),
               g_mu2=np.full(1, 0.6), length_m=np.full(1, 100.0), surge=surge, floe_surge=floe,
               stiffness_sum=np.sum(-gain * s, axis=-1))


def _surge():
    return _dof(["bow_heave", "surge"], [0.0, 0.0], [0.0, -G_S], [0.0, S], [0.0, V])


def test_cancel_hook_is_polled_every_cancel_poll_steps_evaluations(monkeypatch):
    """should_cancel() is asked once per CANCEL_POLL_STEPS (set to 16 here) right-hand-side evaluations (two-way linear ram:
    one contact-law call per evaluation, counted here), and True raises RamCancelled at that point."""
    calls = {"law": 0, "poll": 0}
    law = adaptive.load_force_scalar_n

    def counted_law(*args):
        calls["law"] += 1
        return law(*args)

    def never():
        calls["poll"] += 1
        return False

    monkeypatch.setattr(adaptive, "load_force_scalar_n", counted_law)
    monkeypatch.setattr(adaptive, "CANCEL_POLL_STEPS", 16)
    simulate_adaptive(_surge(), A_LIN, 1.0, K_ICE, "two-way", 30.0, 1e-11, T_E, 0.1, should_cancel=never)
    assert calls["law"] > 3 * 16
    assert calls["poll"] == calls["law"] // 16
    calls["law"] = 0
    with pytest.raises(RamCancelled):
        simulate_adaptive(_surge(), A_LIN, 1.0, K_ICE, "two-way", 30.0, 1e-11, T_E, 0.1, should_cancel=lambda: True)
    assert calls["law"] == 16 - 1  # the 16th evaluation is cancelled before its contact law


def test_history_holds_the_end_states_outside_the_ram_and_records_d_on_unloading():
    """Irreversible linear ram: times before 0 give the initial state (no indentation, surge velocity V),
    times after the end the final state (not an extrapolation); on the elastic unloading branch
    max_indentation_m is D = s v / omega (eq 38 half sine, 1e-9)."""
    ev, d_max, t_dmax, t_end, _, _ = simulate_adaptive(_surge(), A_LIN, 1.0, K_ICE, "irreversible", 30.0, 1e-11,
                                                       T_E, 0.1)
    w = math.sqrt(S * G_S * KEQ)
    assert d_max == pytest.approx(S * V / w, rel=1e-9)
    h = ev.history(np.array([-0.5 * t_end, -1e-3, 0.0, t_end, t_end + 1e-3, 2.0 * t_end]))
    np.testing.assert_array_equal(h["indentation_m"][:2], [h["indentation_m"][2]] * 2)
    np.testing.assert_array_equal(h["surge_velocity_m_s"][:3], [V] * 3)
    np.testing.assert_array_equal(h["indentation_m"][4:], [h["indentation_m"][3]] * 2)
    np.testing.assert_array_equal(h["surge_velocity_m_s"][4:], [h["surge_velocity_m_s"][3]] * 2)
    t_unload = np.linspace(t_dmax + 0.01 * (t_end - t_dmax), t_end, 7)
    np.testing.assert_allclose(ev.history(t_unload)["max_indentation_m"], S * V / w, rtol=1e-9)


# ---------------------------------------------------------------- several contacts: free flight and re-contact

M_SHIP, M_MODE = 5.0e6, 2.0e4  # surge and modal masses [kg]
A_STIFF = 1.0e9  # crushing [N/m], n = 1: keq = 5e8 N/m, the mode bounces (sqrt(keq / M_MODE) = 158 rad/s)
W_MODE = 40.0  # [rad/s]
S_MODE = 1.0


def _two_dof(v=1.0):
    """Surge (mass M_SHIP, s = S) and a hull mode (mass M_MODE, omega W_MODE, s = S_MODE): gain_i = -s_i / m_i,
    so m_i q_i'' = -m_i omega_i^2 q_i - s_i F(delta), delta = S x + S_MODE eta (conservative)."""
    return _dof(["bow_heave", "surge", "mode1"], [0.0, 0.0, W_MODE**2], [0.0, -S / M_SHIP, -S_MODE / M_MODE],
                [-0.8, S, S_MODE], [0.0, v, 0.0])  # bow_heave: inert (gain 0, at rest), for the history only


def _energy(q, qd, a):
    m = np.array([M_SHIP, M_MODE])
    w2 = np.array([0.0, W_MODE**2])
    delta = q @ np.array([S, S_MODE])
    work = np.where(delta > 0, 0.5 * (1.0 / (1.0 / a + 1.0 / K_ICE)) * delta**2, 0.0)  # eq 38 spring
    return np.sum(0.5 * m * (qd**2 + w2 * q**2), axis=-1) + work


def _run_two_dof(crushing):
    return simulate_adaptive(_two_dof(1.0), A_STIFF, 1.0, K_ICE, crushing, 60.0, 1e-11, 2.0 * math.pi / W_MODE, 0.05)


def test_two_way_ram_with_several_contacts_conserves_energy():
    """Two-way linear crushing (eq 38) is elastic: the light mode bounces off the ice and comes back while the
    heavy surge keeps closing in, so the ram has several contacts with free flight between them; the total
    energy stays M v^2 / 2 to 1e-7 on every segment (dense output, 50 times each), contacts and free
    flights alike, and the history's force is 0 inside the free segments."""
    ev, _d_max, _, t_end, n_contacts, n_steps = _run_two_dof("two-way")
    regimes = [seg[3] for seg in ev.segments]
    assert set(regimes) == {"load", "free"}
    free = [seg for seg in ev.segments if seg[3] == "free"]
    assert len(free) >= 2
    assert n_contacts == 1 + len(free)  # each free flight inside the ram ends in a new contact
    assert n_steps == sum(len(seg[2].ts) - 1 for seg in ev.segments)  # DOP853 steps of all segments
    e0 = 0.5 * M_SHIP * 1.0**2
    for t0, t1, sol, _, _, _ in ev.segments:
        y = sol(np.linspace(t0, t1, 50))
        np.testing.assert_allclose(_energy(y[1:3].T, y[4:].T, A_STIFF), e0, rtol=1e-7)
    t_free = np.concatenate([np.linspace(t0, t1, 7)[1:-1] for t0, t1, *_ in free])
    np.testing.assert_array_equal(ev.history(t_free)["normal_force_n"], 0.0)
    assert t_end == ev.segments[-1][1]


def test_irreversible_ram_with_several_contacts_loses_energy_only_while_crushing():
    """Irreversible crushing: the elastic unloading (F = k_ice (delta - u_p)) and the free flights conserve
    kinetic + modal + k_ice (delta - u_p)^2 / 2 (1e-7 relative to M v^2 / 2); the energy only drops on the
    crushing segments; the mode's bounces give several contacts: elastic -> free -> elastic (touch at u_p)
    -> crushing again (reload at D)."""
    ev, _d_max, _, _t_end, n_contacts, _ = _run_two_dof("irreversible")
    assert n_contacts >= 3
    regimes = [seg[3] for seg in ev.segments]
    assert "free" in regimes and regimes.count("load") >= 2
    m = np.array([M_SHIP, M_MODE])
    w2 = np.array([0.0, W_MODE**2])
    e0 = 0.5 * M_SHIP
    previous = e0 * (1.0 + 1e-9)
    for t0, t1, sol, regime, _, u_p in ev.segments:
        y = sol(np.linspace(t0, t1, 50))
        q, qd = y[1:3].T, y[4:].T
        delta = q @ np.array([S, S_MODE])
        f_load = delta / (1.0 / A_STIFF + 1.0 / K_ICE)  # eq 38; the ice stores F^2 / (2 k_ice)
        e = np.sum(0.5 * m * (qd**2 + w2 * q**2), axis=-1) + {
            "load": 0.5 * f_load**2 / K_ICE, "free": 0.0 * delta, "elastic": 0.5 * K_ICE * (delta - u_p) ** 2}[regime]
        assert e[0] <= previous + 1e-7 * e0, regime
        conserved = regime != "load"
        np.testing.assert_array_less(np.abs(e - e[0]) * conserved, 1e-7 * e0)
        previous = e[-1]
    assert previous < e0 * (1.0 - 1e-3)  # crushing dissipated energy


def test_a_ram_cut_by_the_time_cap_says_so():
    """A cap (0.5 s) below the contact duration of the linear ram (pi / omega = 1.04 s): NumericalRamError on max_time_s
    whose message names the simulated-time cap and its value (not a chattering ram)."""
    with pytest.raises(NumericalRamError) as ex:
        simulate_adaptive(_surge(), A_LIN, 1.0, K_ICE, "two-way", 0.5, 1e-11, T_E, 0.1)
    assert ex.value.field == "max_time_s"
    assert "simulated-time cap of 0.5 s" in str(ex.value)


# ---------------------------------------------------------------- grazing: an event at the restart point itself

W1, W2, M1, M2 = 40.0, 5.0, 2.0e4, 5.0e4  # two hull modes [rad/s], [kg]
V_SURGE, V1 = 1.0, 1.0


def _grazing_dof():
    """Surge at V_SURGE and two modes (s = 1) started so that delta' = S V_SURGE + V1 + V2 = 0 at t = 0 with
    delta''' = -(W1^2 V1 + W2^2 V2) < 0: delta leaves 0 downwards with zero rate, the loss event fires at the
    start point itself (grazing), while the surge still closes in (the ram goes on: free flight, contacts)."""
    v2 = -(S * V_SURGE + V1)
    return _dof(["bow_heave", "surge", "mode1", "mode2"], [0.0, 0.0, W1**2, W2**2],
                [0.0, -S / M_SHIP, -1.0 / M1, -1.0 / M2], [-0.8, S, 1.0, 1.0], [0.0, V_SURGE, V1, v2])


def _segment_energies(ev, crushing):
    """(regime, energies at 50 times) per segment: kinetic + modal + the ice's stored energy (eq 38 law:
    F^2 / (2 k_ice) crushing, k_ice (delta - u_p)^2 / 2 elastic; two-way: the eq 38 spring keq delta^2 / 2)."""
    m = np.array([M_SHIP, M1, M2])
    w2 = np.array([0.0, W1**2, W2**2])
    keq = 1.0 / (1.0 / A_STIFF + 1.0 / K_ICE)
    out = []
    for t0, t1, sol, regime, _, u_p in ev.segments:
        y = sol(np.linspace(t0, t1, 50))
        q, qd = y[1:4].T, y[5:].T
        delta = q @ np.array([S, 1.0, 1.0])
        pos = np.maximum(delta, 0.0)
        stored = {"two-way": 0.5 * keq * pos**2, "irreversible": {
            "load": 0.5 * (keq * pos) ** 2 / K_ICE, "free": 0.0 * delta,
            "elastic": 0.5 * K_ICE * (delta - u_p) ** 2}[regime]}[crushing]
        out.append((regime, np.sum(0.5 * m * (qd**2 + w2 * q**2), axis=-1) + stored))
    return out


def _run_grazing(crushing):
    return simulate_adaptive(_grazing_dof(), A_STIFF, 1.0, K_ICE, crushing, 60.0, 1e-11, 2.0 * math.pi / W1, 0.05)


def test_grazing_start_is_stepped_over_and_the_two_way_ram_conserves_energy():
    """The first segment is the grazing step over t_skip = 1e-4 t_fast in the same regime, classified as
    free flight (delta < 0); then free flights and contacts; two-way crushing conserves the total energy
    (1e-7 of the initial one) on every segment; the contact count is 1 + the free flights."""
    ev, _, _, _t_end, n_contacts, _ = _run_grazing("two-way")
    t_fast = 2.0 * math.pi / W1
    assert ev.segments[0][3] == "load" and ev.segments[0][1] - ev.segments[0][0] == pytest.approx(1e-4 * t_fast,
                                                                                                  rel=1e-12)
    assert ev.segments[1][3] == "free"
    y = ev.segments[0][2](ev.segments[0][1])
    assert float(np.array([-0.8, S, 1.0, 1.0]) @ y[:4]) < 0.0
    regimes = [seg[3] for seg in ev.segments]
    assert n_contacts == 1 + regimes.count("free") >= 3
    e0 = 0.5 * (M_SHIP * V_SURGE**2 + M1 * V1**2 + M2 * (S * V_SURGE + V1) ** 2)
    for regime, e in _segment_energies(ev, "two-way"):
        np.testing.assert_allclose(e, e0, rtol=1e-7, err_msg=regime)


def test_grazing_in_irreversible_crushing_keeps_the_energy_balance():
    """Irreversible crushing from the grazing start: free flight, elastic segments (some of them grazing
    steps of t_skip at u_p) and crushing; energy conserved (1e-7 of the initial) on free and elastic segments,
    never gained across segments, lost only while crushing."""
    ev, _, _, _t_end, n_contacts, _ = _run_grazing("irreversible")
    t_fast = 2.0 * math.pi / W1
    regimes = [seg[3] for seg in ev.segments]
    assert regimes[:2] == ["load", "free"] and set(regimes) == {"load", "elastic", "free"}
    assert any(seg[3] == "elastic" and seg[1] - seg[0] == pytest.approx(1e-4 * t_fast, rel=1e-12)
               for seg in ev.segments)
    assert n_contacts == 1 + regimes.count("free")
    e0 = 0.5 * (M_SHIP * V_SURGE**2 + M1 * V1**2 + M2 * (S * V_SURGE + V1) ** 2)
    previous = e0
    for regime, e in _segment_energies(ev, "irreversible"):
        assert e[0] <= previous + 1e-7 * e0, regime
        np.testing.assert_array_less(np.abs(e - e[0]) * (regime != "load"), 1e-7 * e0)
        previous = e[-1]
    assert previous < e0 * (1.0 - 1e-3)


def test_step_budget_is_twelve_evaluations_per_step(monkeypatch):
    """max_steps allows 12 max_steps right-hand-side evaluations (DOP853: 12 per step): with E the evaluations
    of the two-way linear ram (one contact-law call each, counted), a budget of ceil(E / 12) steps runs
    it, one of (E - 1) // 12 steps (12 max_steps < E) raises NumericalRamError on 'body'."""
    calls = {"law": 0}
    law = adaptive.load_force_scalar_n

    def counted_law(*args):
        calls["law"] += 1
        return law(*args)

    monkeypatch.setattr(adaptive, "load_force_scalar_n", counted_law)
    simulate_adaptive(_surge(), A_LIN, 1.0, K_ICE, "two-way", 30.0, 1e-11, T_E, 0.1)
    e = calls["law"]
    simulate_adaptive(_surge(), A_LIN, 1.0, K_ICE, "two-way", 30.0, 1e-11, T_E, 0.1, max_steps=-(-e // 12))
    with pytest.raises(NumericalRamError) as ex:
        simulate_adaptive(_surge(), A_LIN, 1.0, K_ICE, "two-way", 30.0, 1e-11, T_E, 0.1, max_steps=(e - 1) // 12)
    assert ex.value.field == "body"


def _heavy_mode_dof():
    """Surge (M_SHIP, s = S) and a heavy slow hull mode (1e6 kg, 10 rad/s, s = 1), at V = 1 m/s: two contacts
    (load, free flight, load), three solver calls."""
    return _dof(["bow_heave", "surge", "mode1"], [0.0, 0.0, 100.0], [0.0, -S / M_SHIP, -1.0 / 1.0e6],
                [-0.8, S, 1.0], [0.0, 1.0, 0.0])


def test_step_budget_allows_exactly_twelve_evaluations_per_step(monkeypatch):
    """The budget is 12 max_steps evaluations, the last one included: a ram of E evaluations with E a multiple
    of 12 (counted through should_cancel, polled at every evaluation with CANCEL_POLL_STEPS = 1; the first
    rtol of 1e-10..1e-7 whose E is one, the three solver calls of the ram making E = 0 mod 3) runs with
    max_steps = E / 12 to the same result as without a budget, and one step less raises on 'body'."""
    monkeypatch.setattr(adaptive, "CANCEL_POLL_STEPS", 1)
    calls = {"n": 0}

    def count():
        calls["n"] += 1
        return False

    def run(rtol, max_steps=None):
        calls["n"] = 0
        return simulate_adaptive(_heavy_mode_dof(), A_STIFF, 1.0, K_ICE, "two-way", 60.0, rtol, 2.0 * math.pi / 10.0,
                                 0.05, max_steps=max_steps, should_cancel=count)

    counts = {}
    for rtol in np.geomspace(1e-10, 1e-7, 31):
        run(rtol)
        counts[rtol] = calls["n"]
    rtol, e = next((r, n) for r, n in counts.items() if n % 12 == 0)
    free = run(rtol)
    bounded = run(rtol, max_steps=e // 12)
    assert calls["n"] == e
    assert [seg[3] for seg in bounded[0].segments] == ["load", "free", "load"]
    assert bounded[1:] == free[1:]
    with pytest.raises(NumericalRamError) as ex:
        run(rtol, max_steps=e // 12 - 1)
    assert ex.value.field == "body"
