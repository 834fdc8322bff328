"""Adaptive solver of one numerical ram: scipy DOP853 restarted at every change of contact regime [SI]."""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from .contact import load_force_scalar_n
from .history import history_dict
from .limits import CANCEL_POLL_STEPS, MAX_SEGMENTS, NumericalRamError, poll_cancel

__all__ = ["AdaptiveEvaluator", "simulate_adaptive"]


#: dense-output samples per solver step when checking an elastic segment for a missed reload
RELOAD_SAMPLES_PER_STEP = 16


def _first_crossing(sol, s, kk: int, t0: float, level: float) -> float | None:
    """First time after t0 (the segment's start; the steps ``sol.t`` end at its end) at which delta = s . q [m]
    rises above ``level`` (the reload indentation D).

    A level event only sees a sign change between two solver steps: when delta passes D and falls back
    within one step (a hull-mode ripple on the unloading branch), the reload to crushing is missed and the
    rest of the ram follows the wrong law. The dense output is sampled ``RELOAD_SAMPLES_PER_STEP`` times per
    step; the first sample above the level brackets the crossing, which brentq refines.
    """
    steps = np.asarray(sol.t, dtype=float)
    if steps.size < 2:
        return None
    frac = np.linspace(0.0, 1.0, RELOAD_SAMPLES_PER_STEP + 1)[1:]
    tt = (steps[:-1, None] + np.diff(steps)[:, None] * frac[None, :]).ravel()
    delta = s @ sol.sol(tt)[:kk]
    above = np.flatnonzero(delta > level)
    if above.size == 0:
        return None
    i = int(above[0])
    t_lo, t_hi = (float(tt[i - 1]) if i > 0 else t0), float(tt[i])
    if t_lo >= t_hi:
        return None

    def excess(t: float) -> float:
        return float(s @ sol.sol(t)[:kk]) - level

    # The samples above came from one batched evaluation; the scalar one brentq uses can differ from it by
    # rounding (1e-17 m), so the bracket is checked with the scalar function: a sample that is only
    # just above the level is the crossing itself, and a bracket whose low end is already above it
    # puts the crossing at that end (at the segment's own start: no crossing after it).
    if excess(t_hi) <= 0.0:
        return t_hi
    if excess(t_lo) >= 0.0:
        return t_lo if t_lo > t0 else None
    return float(brentq(excess, t_lo, t_hi, xtol=1e-15, rtol=1e-15))


def _after_grazing(crushing: str, d_now: float, r_now: float, d_max: float, u_p: float, a: float, expo: float,
                   k: float) -> tuple[str, float, float]:
    """Contact regime after a grazing step (an event at the restart point, stepped over) [SI].

    From the state after the step, delta = ``d_now`` [m] and its rate ``r_now`` [m/s], with D = ``d_max``
    and the crushed depth ``u_p``: in two-way crushing, free flight if delta <= 0, else the loading law. In
    irreversible crushing, free flight if delta <= u_p; crushing again if delta >= D and rising; otherwise
    elastic unloading from D' = max(D, delta) over the crushed depth u_p' = D' - F_load(D') / k_ice (eq 5).
    Returns (regime, D', u_p'); D and u_p are unchanged unless the new regime is the elastic one.
    """
    if crushing == "irreversible":
        if d_now <= u_p:
            return "free", d_max, u_p
        if d_now >= d_max and r_now > 0.0:
            return "load", d_max, u_p
        d_max = max(d_max, d_now)
        return "elastic", d_max, d_max - load_force_scalar_n(d_max, a, expo, k) / k
    return ("free" if d_now <= 0.0 else "load"), d_max, u_p


class AdaptiveEvaluator:
    """Piecewise dense output of the adaptive run: segments (t0, t1, sol, regime, D, u_p)."""

    def __init__(self, dof, a, expo, k, crushing, segments):
        self.dof, self.a, self.expo, self.k, self.crushing, self.segments = dof, a, expo, k, crushing, segments
        self.g_mu1 = float(dof.g_mu1[0])

    def history(self, t):
        kk = len(self.dof.labels)
        ends = np.array([s[1] for s in self.segments])
        idx = np.minimum(np.searchsorted(ends, t, side="left"), len(self.segments) - 1)
        y = np.empty((2 * kk, t.size))
        dmax = np.empty(t.size)
        up = np.empty(t.size)
        regime = np.empty(t.size, dtype=object)
        for j in np.unique(idx):
            sel = idx == j
            t0, t1, sol, reg, d_max, u_p = self.segments[j]
            y[:, sel] = sol(np.clip(t[sel], t0, t1))
            dmax[sel], up[sel] = d_max, u_p
            regime[sel] = reg
        q, qd = y[:kk].T, y[kk:].T
        return history_dict(self.dof, q, qd, t, dmax, up, self.a, self.expo, self.k, self.crushing,
                             regime=regime)


def simulate_adaptive(dof, a, expo, k, crushing, t_cap, rtol, t_fast, delta_ref, max_steps=None, should_cancel=None):
    """One ram by DOP853 with events (maxima of delta, loss of contact, reload) [SI].

    ``should_cancel()`` is polled every ``CANCEL_POLL_STEPS`` right-hand-side evaluations (True raises
    :class:`RamCancelled`).

    Returns (evaluator, max indentation [m], its time [s], contact end [s], contacts, steps)."""
    kk = len(dof.labels)
    evals = [0]
    max_evals = None if max_steps is None else 12 * int(max_steps)  # DOP853: 12 evaluations per step
    omega2, gain, s = dof.omega2[0].copy(), dof.gain[0].copy(), dof.s[0].copy()
    a, expo, k = float(a), float(expo), float(k)
    sin_b = float(s[dof.surge])

    def closing_velocity(y):
        vrel = y[kk + dof.surge]
        if dof.floe_surge is not None:
            vrel = vrel - y[kk + dof.floe_surge]
        return sin_b * vrel

    def make_rhs(regime, u_p):
        if regime == "load":
            def force(d):  # odd continuation keeps the law smooth across delta = 0 inside a step
                return load_force_scalar_n(d, a, expo, k) if d >= 0 else -load_force_scalar_n(-d, a, expo, k)
        elif regime == "elastic":
            def force(d):
                return k * (d - u_p)
        else:
            force = None

        def rhs(t, y):
            evals[0] += 1
            if evals[0] % CANCEL_POLL_STEPS == 0:
                poll_cancel(should_cancel, t)
            if max_evals is not None and evals[0] > max_evals:
                raise NumericalRamError(
                    "body", f"the ram needs more than {max_steps:,} adaptive steps (reached t = {t:.4g} s of a "
                    f"cap of {t_cap:.4g} s): too stiff for a synchronous request; run it as a job")
            q = y[:kk]
            acc = -omega2 * q
            if force is not None:
                acc = acc + gain * force(float(s @ q))
            return np.concatenate((y[kk:], acc))

        return rhs

    def ev_delta_rate(t, y):
        return float(s @ y[kk:])

    def make_level(level):
        def ev(t, y):
            return float(s @ y[:kk]) - level
        return ev

    scale_q = delta_ref / np.maximum(np.abs(s), 1e-300)
    scale_v = scale_q * (2.0 * np.pi / t_fast)
    atol = rtol * np.concatenate((scale_q, scale_v)) * 1e-2
    max_step = 0.25 * t_fast
    t_tiny = 1e-9 * t_fast
    t_skip = 1e-4 * t_fast

    y = np.concatenate((np.zeros(kk), dof.v0[0]))
    t0 = 0.0
    regime = "load"
    d_max, t_dmax, u_p = 0.0, 0.0, 0.0
    n_contacts = 1
    segments = []
    n_steps = 0
    for _ in range(MAX_SEGMENTS):
        rhs = make_rhs(regime, u_p)
        # the reload and touch levels sit this far above D and u_p [m]: a segment that starts on its
        # level (a restart at a maximum, a loss of contact) may start a rounding above it
        guard = 1e-12 * max(d_max, delta_ref)
        if regime == "load":
            ev_max = ev_delta_rate
            ev_max.direction = -1.0
            ev_max.terminal = crushing == "irreversible"
            ev_loss = make_level(0.0)  # only reached in two-way crushing
            ev_loss.direction, ev_loss.terminal = -1.0, True
            events = [ev_max, ev_loss]
        elif regime == "elastic":
            ev_loss = make_level(u_p)
            ev_loss.direction, ev_loss.terminal = -1.0, True
            # reload at delta = D + guard: after a restart at a maximum delta may still creep up by
            # rounding, which must not re-trigger at t0; the force error is k_ice * guard
            ev_reload = make_level(d_max + guard)
            ev_reload.direction, ev_reload.terminal = 1.0, True
            events = [ev_loss, ev_reload]
        else:
            # touch at delta = u_p + guard: the loss of contact that started this free flight is at u_p,
            # so delta may start a rounding above u_p (4e-16 m seen), dip below and rise again within
            # the first step; an event at u_p itself then sees no upward crossing, the ship passes
            # the ice edge and the ram runs to the time cap
            ev_touch = make_level(u_p + guard)
            ev_touch.direction, ev_touch.terminal = 1.0, True
            events = [ev_touch]
        sol = solve_ivp(rhs, (t0, t_cap), y, method="DOP853", rtol=rtol, atol=atol, max_step=max_step,
                        dense_output=True, events=events)
        if sol.status == 1 and float(sol.t[-1]) - t0 <= t_tiny:
            # an event at the restart point itself (grazing: delta touches u_p or D with zero rate). Step
            # over it in the same regime without events, then classify the state (F is ~0 or continuous).
            sol = solve_ivp(rhs, (t0, min(t0 + t_skip, t_cap)), y, method="DOP853", rtol=rtol, atol=atol,
                            max_step=max_step, dense_output=True)
            grazing = True
        else:
            grazing = False
        n_steps += len(sol.t) - 1
        t1 = float(sol.t[-1])
        missed_reload = None
        if regime == "elastic" and not grazing:
            missed_reload = _first_crossing(sol, s, kk, t0, d_max + guard)
        if missed_reload is not None:  # delta passed D and came back within one step: reload there
            t1 = missed_reload
        segments.append((t0, t1, sol.sol, regime, d_max, u_p))
        if regime == "load" and not grazing:
            for ty, yy in zip(sol.t_events[0], sol.y_events[0]):  # maxima of delta
                dm = float(s @ yy[:kk])
                if dm > d_max:
                    d_max, t_dmax = dm, float(ty)
        if sol.status == 0 and t1 >= t_cap:
            raise NumericalRamError(
                "max_time_s", f"the ram did not end within the simulated-time cap of {t_cap:.4g} s "
                f"({n_contacts} contacts so far); raise max_time_s or check the case")
        if sol.status < 0:
            raise NumericalRamError("solver", f"the adaptive solver failed: {sol.message}")
        y = sol.sol(t1) if missed_reload is not None else sol.y[:, -1].copy()
        t0 = t1
        was_contact = regime != "free"
        if grazing:
            d_now, r_now = float(s @ y[:kk]), float(s @ y[kk:])
            if regime == "load" and d_now > d_max:
                d_max, t_dmax = d_now, t1
            new, d_max, u_p = _after_grazing(crushing, d_now, r_now, d_max, u_p, a, expo, k)
        elif regime == "load":
            if crushing == "irreversible":  # maximum of delta: unload elastically from D
                d_max = max(d_max, float(s @ y[:kk]))
                u_p = d_max - load_force_scalar_n(d_max, a, expo, k) / k
                new = "elastic"
            else:
                new = "free"
        elif regime == "elastic":
            new = "load" if missed_reload is not None else ("free" if len(sol.t_events[0]) > 0 else "load")
        else:
            new = "elastic" if crushing == "irreversible" else "load"
        if not was_contact and new != "free":
            n_contacts += 1
        if was_contact and new == "free" and closing_velocity(y) <= 0.0:  # loss of contact ends the ram
            return AdaptiveEvaluator(dof, a, expo, k, crushing, segments), d_max, t_dmax, t1, n_contacts, n_steps
        regime = new
    raise NumericalRamError("max_time_s", f"more than {MAX_SEGMENTS} contact segments: the ram chatters")
