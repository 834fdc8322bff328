"""Fixed-step RK4 of numerical rams, vectorised over a leading batch axis [SI]."""

from __future__ import annotations

import math

import numpy as np

from .contact import load_force_n, load_force_warm_n
from .history import history_dict
from .limits import CANCEL_POLL_STEPS, poll_cancel

__all__ = ["RK4Evaluator", "simulate_rk4", "dot_last", "hermite_root", "fast_load_force_n", "rk4_load_force_n"]


class RK4Evaluator:
    """Cubic Hermite interpolation of recorded RK4 steps (one case)."""

    def __init__(self, dof, a, expo, k, crushing, t, q, qd, acc, dmax, up):
        self.dof, self.a, self.expo, self.k, self.crushing = dof, a, expo, k, crushing
        self.t, self.q, self.qd, self.acc, self.dmax, self.up = t, q, qd, acc, dmax, up
        self.g_mu1 = float(dof.g_mu1[0])

    def history(self, t):
        tt = self.t
        i = np.clip(np.searchsorted(tt, t, side="right") - 1, 0, tt.size - 2)
        h = tt[i + 1] - tt[i]
        x = ((t - tt[i]) / h)[:, None]
        hh = h[:, None]
        q0, q1, v0, v1 = self.q[i], self.q[i + 1], self.qd[i], self.qd[i + 1]
        h00, h10, h01, h11 = 2 * x**3 - 3 * x**2 + 1, x**3 - 2 * x**2 + x, -2 * x**3 + 3 * x**2, x**3 - x**2
        q = h00 * q0 + h10 * hh * v0 + h01 * q1 + h11 * hh * v1
        a0, a1 = self.acc[i], self.acc[i + 1]
        qd = h00 * v0 + h10 * hh * a0 + h01 * v1 + h11 * hh * a1
        # the step used D and u_p of its start (the RK4 stages do); where delta exceeds D, F_load applies
        return history_dict(self.dof, q, qd, t, self.dmax[i], self.up[i], self.a, self.expo, self.k,
                             self.crushing)


def dot_last(s, q):
    """sum_k s_k q_k over the last axis, term by term (bitwise independent of the batch size)."""
    out = s[:, 0] * q[:, 0]
    for j in range(1, s.shape[1]):
        out = out + s[:, j] * q[:, j]
    return out


def hermite_root(p0, p1, d0, d1, h, level, derivative):
    """Root in [0, 1] of the cubic Hermite p(x) - level (derivative=0) or p'(x) (derivative=1)."""
    c0, c1 = p0 - level, h * d0
    c2 = 3.0 * (p1 - p0) - h * (2.0 * d0 + d1)
    c3 = 2.0 * (p0 - p1) + h * (d0 + d1)
    with np.errstate(all="ignore"):
        if derivative:
            x = np.clip(d0 / (d0 - d1), 0.0, 1.0)
        else:
            x = np.clip(c0 / (c0 - (p1 - level)), 0.0, 1.0)
        for _ in range(8):
            if derivative:
                f, fp = c1 + 2 * c2 * x + 3 * c3 * x * x, 2 * c2 + 6 * c3 * x
            else:
                f, fp = c0 + c1 * x + c2 * x * x + c3 * x**3, c1 + 2 * c2 * x + 3 * c3 * x * x
            x_new = np.clip(x - f / fp, 0.0, 1.0)
            x = np.where(np.isfinite(x_new), x_new, x)
    value = p0 + c1 * x + c2 * x * x + c3 * x**3
    return x, value


def simulate_rk4(dof, a, expo, k, crushing, dt, t_cap, record=False, should_cancel=None):
    """Vectorised RK4 (eq 3 with the contact of eqs 5, 65) over the batch axis, step dt [s], cap t_cap [s] [SI].

    Finished cases are dropped from the working arrays. ``should_cancel()`` is polled every
    ``CANCEL_POLL_STEPS`` steps (True raises :class:`RamCancelled`).

    Returns dict of per-case arrays (fmax_n, time_of_max_s, contact_end_s, max_indentation_m, n_contacts,
    finished) and, with ``record`` (batch of one), the step history for :class:`RK4Evaluator`.
    """
    n, kk = dof.s.shape
    n_steps_max = int(math.ceil(t_cap / dt))
    fs = dof.floe_surge
    irr = crushing == "irreversible"
    simple = bool(np.all(expo == 1.0)) or bool(np.all(expo == 2.0))

    idx = np.arange(n)
    q = np.zeros((n, kk))
    qd = dof.v0.copy()
    om, ga, sw = dof.omega2.copy(), dof.gain.copy(), dof.s.copy()
    sin_b = sw[:, dof.surge].copy()
    aa, ee, kw = a.copy(), expo.copy(), k.copy()
    d_max = np.zeros(n)
    t_dmax = np.zeros(n)
    u_p = np.zeros(n)
    in_contact = np.ones(n, dtype=bool)
    n_contacts = np.ones(n, dtype=int)
    out = {
        "fmax_n": np.full(n, np.nan), "time_of_max_s": np.full(n, np.nan), "contact_end_s": np.full(n, np.nan),
        "max_indentation_m": np.full(n, np.nan), "n_contacts": np.zeros(n, dtype=int),
        "finished": np.zeros(n, dtype=bool),
    }

    # general exponents: each case's Newton starts from its previous stage's elastic part F / k_ice
    # ("e"), and u(D) from the previous D's ("eD"); per-case state, so a batch equals single runs
    warm = {"e": np.zeros(n), "eD": np.zeros(n)}

    def stage_load(delta, update=True):
        if simple:
            return fast_load_force_n(delta, aa, ee, kw)
        f, e = load_force_warm_n(delta, aa, ee, kw, warm["e"])
        if update:
            warm["e"] = e
        return f

    def accel(qq, up, update=True):
        delta = dot_last(sw, qq)
        load = stage_load(delta, update)
        f = np.where(delta > up, np.minimum(kw * (delta - up), load), 0.0) if irr else load
        return ga * f[:, None] - om * qq

    rec = None
    if record:
        rec = {"t": [0.0], "q": [q[0].copy()], "qd": [qd[0].copy()], "acc": [accel(q, u_p, False)[0]], "dmax": [0.0], "up": [0.0]}
    delta = dot_last(sw, q)
    rate = dot_last(sw, qd)
    steps = 0
    for step in range(n_steps_max):
        t = step * dt
        if step % CANCEL_POLL_STEPS == 0:
            poll_cancel(should_cancel, t)
        k1v = accel(q, u_p)
        k2x = qd + 0.5 * dt * k1v
        k2v = accel(q + 0.5 * dt * qd, u_p)
        k3x = qd + 0.5 * dt * k2v
        k3v = accel(q + 0.5 * dt * k2x, u_p)
        k4x = qd + dt * k3v
        k4v = accel(q + dt * k3x, u_p)
        q = q + (dt / 6.0) * (qd + 2.0 * k2x + 2.0 * k3x + k4x)
        qd = qd + (dt / 6.0) * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)
        steps = step + 1
        t_new = steps * dt
        d_new = dot_last(sw, q)
        r_new = dot_last(sw, qd)
        # largest indentation D: cubic Hermite maximum inside the step, else the step end
        peak = (rate > 0.0) & (r_new <= 0.0)
        d_before = d_max
        if np.any(peak):
            x, val = hermite_root(delta, d_new, rate, r_new, dt, 0.0, True)
            grow = peak & (val > d_max)
            d_max = np.where(grow, val, d_max)
            t_dmax = np.where(grow, t + x * dt, t_dmax)
        grow = d_new > d_max
        d_max = np.where(grow, d_new, d_max)
        t_dmax = np.where(grow, t_new, t_dmax)
        grew = d_max != d_before
        if irr and np.any(grew):  # crushed depth u(D), where D grew this step
            if simple:
                e_d = fast_load_force_n(d_max, aa, ee, kw) / kw
            else:
                _, e_d = load_force_warm_n(d_max, aa, ee, kw, warm["eD"])
                warm["eD"] = np.where(grew, e_d, warm["eD"])
            u_p = np.where(grew, d_max - e_d, u_p)
        contact = d_new > u_p
        lost = in_contact & ~contact
        n_contacts = n_contacts + (~in_contact & contact)
        in_contact = contact
        if record:
            rec["t"].append(t_new)
            rec["q"].append(q[0].copy())
            rec["qd"].append(qd[0].copy())
            rec["acc"].append(accel(q, u_p, False)[0])  # not a stage: leaves the Newton start alone
            rec["dmax"].append(d_max[0])
            rec["up"].append(u_p[0])
        vrel = qd[:, dof.surge] - qd[:, fs] if fs is not None else qd[:, dof.surge]
        end = lost & (sin_b * vrel <= 0.0)
        if np.any(end):
            x, _ = hermite_root(delta, d_new, rate, r_new, dt, u_p, False)
            e = idx[end]
            out["fmax_n"][e] = rk4_load_force_n(d_max[end], aa[end], ee[end], kw[end], simple)  # Fmax = F_load(max delta)
            out["time_of_max_s"][e] = t_dmax[end]
            out["contact_end_s"][e] = t + x[end] * dt
            out["max_indentation_m"][e] = d_max[end]
            out["n_contacts"][e] = n_contacts[end]
            out["finished"][e] = True
            keep = ~end
            if not np.any(keep):
                break
            idx, q, qd, om, ga, sw, sin_b = idx[keep], q[keep], qd[keep], om[keep], ga[keep], sw[keep], sin_b[keep]
            aa, ee, kw, d_max, t_dmax, u_p = aa[keep], ee[keep], kw[keep], d_max[keep], t_dmax[keep], u_p[keep]
            in_contact, n_contacts, d_new, r_new = in_contact[keep], n_contacts[keep], d_new[keep], r_new[keep]
            warm = {key: v[keep] for key, v in warm.items()}
        delta, rate = d_new, r_new
    out["n_steps"] = steps
    if record:
        out["record"] = {key: np.asarray(v) for key, v in rec.items()}
    return out


def fast_load_force_n(delta, a, expo, k):
    """F_load [N] for a batch whose exponents are all 1 or all 2 (closed forms, eqs 38, 65); delta [m], k [N/m]."""
    d = np.maximum(delta, 0.0)
    if expo[0] == 1.0:
        return a * k * d / (a + k)
    u = 2.0 * k * d / (k + np.sqrt(k * k + 4.0 * a * k * d))
    return a * u * u


def rk4_load_force_n(delta, a, expo, k, simple):
    """F_load [N] by the closed forms (``simple``) or the general split (eqs 5, 65)."""
    return fast_load_force_n(delta, a, expo, k) if simple else load_force_n(delta, a, expo, k)
