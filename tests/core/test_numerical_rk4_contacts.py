"""core/headon/numerical/rk4.py: fixed-step RK4 rams with several contacts (free flight and re-contact),
checked by invariants that do not come from rk4.py (docs/theory.md §6).

The ram is a two-DOF surge + hull-mode system as in test_numerical_adaptive_paths.py, with a lighter ship
(M_SHIP = 2e5 kg) so that it lasts ~0.5 s: the light mode (M_MODE, omega W_MODE) bounces off the ice and
comes back while the surge keeps closing in at s V = 0.5 m/s (6 contacts two-way, 4 irreversible), and
m_i q_i'' = -m_i omega_i^2 q_i - s_i F(delta), delta = S x + S_MODE eta (gain_i = -s_i / m_i). Linear law
(n = 1, eq 38): F_load = KEQ delta, KEQ = 1 / (1 / A + 1 / k_ice); the ice's elastic part stores
F^2 / (2 k_ice), the crushed part (irreversible, u(D) = D - F_load(D) / k_ice, eq 65) dissipates.

Tolerances come from the step: DT = 2e-4 s, omega_c DT = 0.03 for the contact frequency
omega_c = sqrt(KEQ (S^2 / M_SHIP + 1 / M_MODE)) = 158 rad/s. The law's kink at delta = 0 (and at D) makes
RK4's error there larger than (omega DT)^4; halving the step (measured 4e-4, 2e-4, 1e-4 s) the two-way energy
error is 7.9e-6, 5.1e-6, 4.3e-7 of M v^2 / 2, the max indentation's relative error against the adaptive
DOP853 (rtol 1e-12) 4e-5, 3e-5, 2.4e-6 and the time of the max and the contact end within 2.7e-6 s: so
1e-5 (energy), 1e-4 (D, Fmax) and 1e-5 s = DT / 20 (times) at DT.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from core.headon.numerical.adaptive import simulate_adaptive
from core.headon.numerical.dof import Dof
from core.headon.numerical.rk4 import simulate_rk4

S = 0.5  # surge's share of delta (sin of the stem angle)
M_SHIP, M_MODE = 2.0e5, 2.0e4  # [kg]
W_MODE = 35.0  # [rad/s]
S_MODE = 1.0
V = 1.0  # [m/s]
A_STIFF, K_ICE = 1.0e9, 1.0e9  # [N/m], n = 1
KEQ = 1.0 / (1.0 / A_STIFF + 1.0 / K_ICE)  # eq 38
DT = 2.0e-4  # [s]
E0 = 0.5 * M_SHIP * V**2  # [J]
MASS = np.array([0.0, M_SHIP, M_MODE])
OMEGA2 = np.array([0.0, 0.0, W_MODE**2])
T_CAP = 60.0


def _dof(rows, labels=("bow_heave", "surge", "mode1")):
    """Batch Dof from rows (omega2, gain, s, v0), one row per case."""
    om, ga, s, v0 = (np.array([r[i] for r in rows], dtype=float) for i in range(4))
    n = len(rows)
    return Dof(labels=tuple(labels), omega2=om, gain=ga, s=s, v0=v0, g_mu1=np.full(n, 0.8), g_mu2=np.full(n, 0.6),
               length_m=np.full(n, 100.0), surge=1, floe_surge=None, stiffness_sum=np.sum(-ga * s, axis=-1))


# the surge + bouncing mode (several contacts); bow_heave: inert (gain 0, at rest), for the history only
MULTI = ([0.0, 0.0, W_MODE**2], [0.0, -S / M_SHIP, -S_MODE / M_MODE], [-0.8, S, S_MODE], [0.0, V, 0.0])
# the surge alone at 2 m/s (the mode column inert: s = 0, gain = 0): one contact, a half sine of eq 38
SINGLE = ([0.0, 0.0, W_MODE**2], [0.0, -S / M_SHIP, 0.0], [-0.8, S, 0.0], [0.0, 2.0, 0.0])


def _arr(n):
    return np.full(n, A_STIFF), np.full(n, 1.0), np.full(n, K_ICE)


def _memo(fn):
    """Runs shared by the tests of one session (a fixture, not a module-level cache: each test session, e.g.
    each mutant's, computes its own)."""
    memo = {}

    def run(*args):
        if args not in memo:
            memo[args] = fn(*args)
        return memo[args]
    return run


@pytest.fixture(scope="module")
def rk4():
    def run(cases, crushing, record=False):
        rows = [{"multi": MULTI, "single": SINGLE}[c] for c in cases]
        return simulate_rk4(_dof(rows), *_arr(len(rows)), crushing, DT, T_CAP, record=record)
    return _memo(run)


@pytest.fixture(scope="module")
def adaptive():
    def run(crushing):
        return simulate_adaptive(_dof([MULTI]), A_STIFF, 1.0, K_ICE, crushing, T_CAP, 1e-12, 2.0 * math.pi / W_MODE,
                                 0.05)
    return _memo(run)


def _delta(q):
    return q @ np.array(MULTI[2])


def _energy(q, qd, stored):
    """Kinetic + modal energy of the coordinates plus the energy stored in the contact [J]."""
    return np.sum(0.5 * MASS * (qd**2 + OMEGA2 * q**2), axis=-1) + stored


def _contacts_of(delta, level):
    """Contacts seen in the step samples: one per rise from <= level to > level (the first from delta(0) = 0)."""
    return int(np.sum((delta[:-1] <= level[:-1]) & (delta[1:] > level[1:])))


def _assert_coasts(record, level):
    """Out of contact no force acts: on the steps whose samples are both below the contact level (delta = 0
    two-way, u_p irreversible) by more than 2 max|delta'| DT (so that no RK4 stage touches the ice) the surge
    velocity is unchanged, exactly (the surge has no spring: its acceleration is 0 * F). Returns their count."""
    delta = _delta(record["q"])
    rate = record["qd"] @ np.array(MULTI[2])
    margin = 2.0 * np.max(np.abs(rate)) * DT
    free = (delta[:-1] < level[:-1] - margin) & (delta[1:] < level[1:] - margin)
    v = record["qd"][:, 1]
    np.testing.assert_array_equal(v[1:][free], v[:-1][free])
    return int(np.sum(free))


def test_two_way_rk4_ram_with_several_contacts_conserves_energy(rk4, adaptive):
    """Two-way crushing is elastic (eq 38 spring KEQ delta^2 / 2 for delta > 0): the total energy stays
    M v^2 / 2 to 1e-5 at every step through contacts and free flights (the step samples show delta < 0 between
    contacts, and the surge coasts there at a constant speed); the contacts counted from the samples (a rise of
    delta above 0) are out['n_contacts'] and the adaptive solver's, 6."""
    out = rk4(("multi",), "two-way", True)
    r = out["record"]
    delta = _delta(r["q"])
    e = _energy(r["q"], r["qd"], np.where(delta > 0.0, 0.5 * KEQ * delta**2, 0.0))
    np.testing.assert_array_less(np.abs(e - E0), 1e-5 * E0)
    assert _assert_coasts(r, np.zeros_like(delta)) > 10  # free flights between the contacts
    n_seen = _contacts_of(delta, np.zeros_like(delta))
    assert n_seen == 6
    assert out["n_contacts"][0] == n_seen
    assert adaptive("two-way")[4] == n_seen
    assert out["finished"][0]


def test_irreversible_rk4_ram_with_several_contacts_loses_energy_only_while_crushing(rk4, adaptive):
    """Irreversible crushing: kinetic + modal + F^2 / (2 k_ice) (F = min(k_ice (delta - u_p), KEQ delta) above
    u_p, else 0; eq 65) is conserved to 1e-5 of M v^2 / 2 (summed over the steps) on the steps where D does not
    grow (elastic unloading, free flight, elastic reloading), never rises by more than 1e-6 on a crushing step,
    and ends at the adaptive solver's final energy (1e-5) after losing ~5 % of it. The recorded D is the running
    maximum of delta (never below the step samples, above them by at most max|delta''| DT^2 / 8, the
    excess of an in-step peak) and u_p = D (1 - KEQ / k_ice) (eq 65, 1e-12); 4 contacts (a rise above u_p), with
    free flights between them where the surge coasts (constant speed: no force below u_p)."""
    out = rk4(("multi",), "irreversible", True)
    r = out["record"]
    q, qd, d_rec, u_p = r["q"], r["qd"], r["dmax"], r["up"]
    delta = _delta(q)
    running = np.maximum.accumulate(delta)
    assert np.all(d_rec >= running)
    excess = np.max(np.abs(r["acc"] @ np.array(MULTI[2]))) * DT**2 / 8.0
    np.testing.assert_array_less(d_rec - running, 2.0 * excess)
    np.testing.assert_allclose(u_p, d_rec * (1.0 - KEQ / K_ICE), rtol=1e-12, atol=0.0)
    force = np.where(delta > u_p, np.minimum(K_ICE * (delta - u_p), KEQ * delta), 0.0)
    e = _energy(q, qd, 0.5 * force**2 / K_ICE)
    de = np.diff(e)
    crushing = np.diff(d_rec) > 0.0
    assert 0 < np.sum(crushing) < crushing.size // 2
    assert np.sum(np.abs(de[~crushing])) < 1e-5 * E0
    np.testing.assert_array_less(de[crushing], 1e-6 * E0)
    ev, *_, t_end, _n, _steps = adaptive("irreversible")
    y = ev.segments[-1][2](t_end)
    delta_end = _delta(y[:3])
    assert delta_end <= ev.segments[-1][5] + 1e-12  # the adaptive ram ends out of contact: nothing stored
    e_end = _energy(y[:3], y[3:], 0.0)
    assert e[-1] == pytest.approx(e_end, abs=1e-5 * E0)
    assert e[-1] < 0.97 * E0
    n_seen = _contacts_of(delta, u_p)
    assert n_seen == 4
    assert _assert_coasts(r, u_p) > 10
    assert out["n_contacts"][0] == n_seen


@pytest.mark.parametrize("crushing", ["two-way", "irreversible"])
def test_rk4_ram_with_several_contacts_matches_the_adaptive_solver(rk4, adaptive, crushing):
    """Same ram by DOP853 (rtol 1e-12): the same number of contacts, the max indentation to 1e-4, Fmax = F_load(D)
    = KEQ D (eq 38, to rounding) to 1e-4 of the adaptive KEQ D, the time of the max and the contact end to 1e-5 s."""
    out = rk4(("multi",), crushing)
    _ev, d_max, t_dmax, t_end, n_contacts, _ = adaptive(crushing)
    assert out["n_contacts"][0] == n_contacts
    assert out["max_indentation_m"][0] == pytest.approx(d_max, rel=1e-4)
    assert out["fmax_n"][0] == pytest.approx(KEQ * out["max_indentation_m"][0], rel=1e-13)
    assert out["fmax_n"][0] == pytest.approx(KEQ * d_max, rel=1e-4)
    assert out["time_of_max_s"][0] == pytest.approx(t_dmax, abs=1e-5)
    assert out["contact_end_s"][0] == pytest.approx(t_end, abs=1e-5)


@pytest.mark.parametrize("crushing", ["two-way", "irreversible"])
@pytest.mark.parametrize("cases", [("single", "multi"), ("multi", "single")])
def test_rk4_batch_of_one_and_several_contacts_equals_single_runs(rk4, crushing, cases):
    """A batch of the one-contact surge ram (2 m/s, ends first and is dropped from the working arrays) and the
    several-contact ram, in both orders: every output of each case is bitwise its single-case run, and the
    batch takes the longer case's steps. The one-contact case loads on eq 38's sine: D = s v / omega,
    omega = sqrt(S^2 KEQ / M_SHIP), to 1e-6; its contact ends (1e-5 s) at pi / omega (two-way: a half sine), or
    irreversible at pi / (2 omega) + pi / (2 omega_k), omega_k = sqrt(S^2 k_ice / M_SHIP) (the elastic
    unloading F = k_ice (delta - u_p) of eq 65 is a quarter sine of its own)."""
    batch = rk4(cases, crushing)
    singles = [rk4((c,), crushing) for c in cases]
    for key in ("fmax_n", "time_of_max_s", "contact_end_s", "max_indentation_m", "n_contacts", "finished"):
        np.testing.assert_array_equal(batch[key], [s[key][0] for s in singles], err_msg=key)
    assert batch["n_steps"] == max(s["n_steps"] for s in singles)
    one = cases.index("single")
    w = math.sqrt(S**2 * KEQ / M_SHIP)
    assert batch["n_contacts"][one] == 1 and batch["n_contacts"][1 - one] > 1
    assert batch["max_indentation_m"][one] == pytest.approx(S * 2.0 / w, rel=1e-6)
    w_k = math.sqrt(S**2 * K_ICE / M_SHIP)
    t_end = math.pi / w if crushing == "two-way" else 0.5 * math.pi / w + 0.5 * math.pi / w_k
    assert batch["contact_end_s"][one] == pytest.approx(t_end, abs=1e-5)


# ---------------------------------------------------------------- a graze shorter than the first step

W1, W2_MODE, M1, M2 = 40.0, 5.0, 2.0e4, 5.0e4  # two hull modes [rad/s], [kg]
R0 = 1.0e-4  # initial closing rate of delta [m/s]
DT_GRAZE = 4.0e-4


def test_rk4_finds_a_graze_peak_inside_the_first_step():
    """Surge at V and two modes (s = 1) started at V1 = 1 and V2 = R0 - (S V + V1): delta' = R0 > 0 at t = 0,
    delta'' = 0 (no force, q = 0), delta''' = -J, J = W1^2 V1 + W2^2 V2 + c KEQ R0 (c = S^2 / M_SHIP + 1 / M1
    + 1 / M2, the force's rate): delta = R0 t - J t^3 / 6 peaks at t* = sqrt(2 R0 / J) = 3.6e-4 s < DT_GRAZE,
    D = 2 R0 t* / 3. The first step's recorded D is that peak (1e-3: the next Taylor terms are O((W1 t*)^2,
    c KEQ t*^2 / 20) = 3e-4), above both step samples (the maximum is inside the step)."""
    v2 = R0 - (S * V + 1.0)
    rows = [([0.0, 0.0, W1**2, W2_MODE**2], [0.0, -S / M_SHIP, -1.0 / M1, -1.0 / M2], [-0.8, S, 1.0, 1.0],
             [0.0, V, 1.0, v2])]
    dof = _dof(rows, labels=("bow_heave", "surge", "mode1", "mode2"))
    out = simulate_rk4(dof, *_arr(1), "two-way", DT_GRAZE, 4 * DT_GRAZE, record=True)
    c = S**2 / M_SHIP + 1.0 / M1 + 1.0 / M2
    j = W1**2 * 1.0 + W2_MODE**2 * v2 + c * KEQ * R0
    t_star = math.sqrt(2.0 * R0 / j)
    assert t_star < DT_GRAZE
    r = out["record"]
    delta = r["q"] @ np.array(rows[0][2])
    assert r["dmax"][1] == pytest.approx(2.0 * R0 * t_star / 3.0, rel=1e-3)
    assert r["dmax"][1] > max(delta[0], delta[1])
    assert out["n_steps"] == 4 and not out["finished"][0]


def test_rk4_with_a_zero_time_cap_takes_no_step():
    """t_cap = 0: no step (n_steps 0), no case finished, no result (NaN), contacts 0 (none reported)."""
    out = simulate_rk4(_dof([MULTI, SINGLE]), *_arr(2), "irreversible", DT, 0.0)
    assert out["n_steps"] == 0
    np.testing.assert_array_equal(out["finished"], [False, False])
    assert np.all(np.isnan(out["fmax_n"])) and np.all(np.isnan(out["max_indentation_m"]))
    np.testing.assert_array_equal(out["n_contacts"], [0, 0])
