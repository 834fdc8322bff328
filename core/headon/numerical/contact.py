"""Non-linear bow-ice contact of the numerical ram (docs/theory.md §1, 5, 6; report eqs 5, 38, 64-65).

Crushing F = a u^n (eq 65, n = 2 (1 - C2), C2 in [0, 1) so n in (0, 2]) in series with the elastic
ice spring k_ice (eq 5): the normal indentation delta = u + F / k_ice splits so that

    a u^n + k_ice u = k_ice delta,       F_load(delta) = a u^n = k_ice (delta - u).

Closed forms: n = 1 gives F = keq delta, keq = a k / (a + k) (eq 38); n = 2 gives
u = 2 k delta / (k + sqrt(k^2 + 4 a k delta)). Otherwise the split is solved for F by Newton on

    psi(F) = F + k (F / a)^(1/n) - k delta,

psi is monotone; the root lies in [min(k delta/2, a (delta/2)^n), min(k delta, a delta^n)] (one of
the two terms of psi carries at least half of k delta), which brackets a safeguarded Newton started
from the small-elastic-part series solution (2-4 iterations in practice). Vectorised over arrays; a scalar twin serves the adaptive solver.\nThe batched RK4 uses :func:`load_force_warm_n` (Newton on the crushed depth u from the previous stage).

Irreversible crushing (docs/theory.md §6): with D the largest indentation so far and u_p = u(D) the
crushed depth, F = 0 for delta <= u_p, else min(k_ice (delta - u_p), F_load(delta)).
"""

from __future__ import annotations

import math

import numpy as np

NEWTON_MAX_ITER = 60
NEWTON_RTOL = 1e-12  # on the Newton step; quadratic convergence leaves ~1e-24 relative error
U_NEWTON_MAX_ITER = 12  # warm-started Newton on the crushed depth u, before the fallback on F
U_NEWTON_RTOL = 1e-15  # on the predicted error in u after the last step (F = a u^n exact to rounding)


def load_force_n(delta_m, a, n, k_ice_n_m):
    """Loading-branch normal force F_load(delta) [N] of crushing a u^n in series with k_ice (eqs 5, 65).

    Arrays broadcast; F = 0 for delta <= 0. Each element's result depends on that element only (the
    Newton iteration freezes converged elements), so a batch reproduces single evaluations bit for bit.
    """
    d, a, n, k = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (delta_m, a, n, k_ice_n_m)))
    pos = d > 0.0
    d = np.where(pos, d, 1.0)  # placeholder, masked at the end
    out = np.empty(d.shape)
    lin = n == 1.0
    quad = n == 2.0
    gen = ~(lin | quad)
    if np.any(lin):
        out = np.where(lin, a * k * d / (a + k), out)  # eq 38: F = keq delta
    if np.any(quad):
        u = 2.0 * k * d / (k + np.sqrt(k * k + 4.0 * a * k * d))
        out = np.where(quad, a * u * u, out)
    if np.any(gen):
        out = np.where(gen, _newton_force(d, a, n, k), out)
    return np.where(pos, out, 0.0)


def _newton_force(d, a, n, k):
    """Root F of psi(F) = F + k (F/a)^(1/n) - k d by bracketed Newton (vectorised).

    Bracket [min(k d/2, a (d/2)^n), min(k d, a d^n)]; start from the first-order series solution
    F0 = a d^n / (1 + n a d^(n-1) / k) (small elastic part), clipped into the bracket; bisection
    whenever a Newton step leaves the bracket. Converged elements are frozen.
    """
    with np.errstate(all="ignore"):
        hi = np.minimum(k * d, a * d**n)
        lo = np.minimum(0.5 * k * d, a * (0.5 * d) ** n)
        m = 1.0 / n
        crush = a * d**n
        f = np.clip(crush / (1.0 + n * crush / (k * d)), lo, hi)
        done = np.zeros(f.shape, dtype=bool)
        for _ in range(NEWTON_MAX_ITER):
            r = (f / a) ** m
            psi = f + k * r - k * d
            lo = np.where(psi < 0.0, f, lo)
            hi = np.where(psi > 0.0, f, hi)
            f_new = f - psi / (1.0 + k * m * r / f)
            f_new = np.where((f_new >= lo) & (f_new <= hi) & np.isfinite(f_new), f_new, 0.5 * (lo + hi))
            step_small = (np.abs(f_new - f) <= NEWTON_RTOL * f) | (psi == 0.0)
            f = np.where(done, f, f_new)
            done |= step_small
            if np.all(done):
                break
    return f


def load_force_warm_n(delta_m, a, n, k_ice_n_m, elastic_prev_m):
    """F_load(delta) [N] (eqs 5, 65) by Newton on the crushed depth u, warm-started; also F / k_ice [m].

    The root of g(u) = a u^n + k u - k delta (then F = a u^n), the same as :func:`load_force_n` to
    rounding, started from u0 = delta - e_prev with e_prev = F_prev / k_ice [m] the elastic part of a
    nearby solution (the previous RK4 stage of the same case; <= 0: none, the series start of
    :func:`load_force_n` is used). Ice k_ice is far stiffer than the crushing, so g is nearly linear
    (g' = n a u^(n-1) + k ~ k) and one Newton step usually suffices: iteration stops once the
    predicted error |g''| / (2 g') step^2 is below U_NEWTON_RTOL u. Bracket [0, delta] with bisection;
    elements not converged within U_NEWTON_MAX_ITER (stiff crushing, u << delta) fall back to the
    bracketed Newton on F. Exponents 1 and 2 take the closed forms of :func:`load_force_n` (bit for bit).
    Each element depends on its own inputs only (converged elements are frozen).
    """
    args = [np.asarray(x, dtype=float) for x in (delta_m, a, n, k_ice_n_m, elastic_prev_m)]
    if any(x.shape != args[0].shape for x in args[1:]):
        args = np.broadcast_arrays(*args)
    d, a, n, k, e0 = args
    pos = d > 0.0
    d = np.where(pos, d, 1.0)  # placeholder, masked at the end
    with np.errstate(all="ignore"):
        u = d - e0
        cold = pos & ~((e0 > 0.0) & (u > 0.0) & (u < d))
        if np.any(cold):
            crush = a * d**n
            u = np.where(cold, d - crush / (k + n * crush / d), u)  # F0 / k of the series start
            u = np.where((u > 0.0) & (u <= d), u, 0.5 * d)
        lo = np.zeros(d.shape)
        hi = d.copy()
        nm1 = n - 1.0
        c_err = np.abs(nm1) / (2.0 * U_NEWTON_RTOL)
        na = n * a
        lin = n == 1.0
        quad = n == 2.0
        done = ~pos | lin | quad  # closed forms below, exactly as load_force_n
        for _ in range(U_NEWTON_MAX_ITER):
            p = u**nm1
            g = a * p * u + k * (u - d)
            nap = na * p  # F'(u)
            dg = nap + k
            lo = np.where(g < 0.0, u, lo)
            hi = np.where(g > 0.0, u, hi)
            step = g / dg
            u_new = u - step
            inside = (u_new >= lo) & (u_new <= hi) & (u_new > 0.0)  # NaN fails the comparisons
            u_new = np.where(inside, u_new, 0.5 * (lo + hi))
            # predicted error after this step |g''| / (2 g') step^2, g'' = (n - 1) F'(u) / u
            small = inside & (c_err * nap * step * step <= dg * u * u) | (g == 0.0)
            u = np.where(done, u, u_new)
            done |= small
            if np.all(done):
                break
        f = a * u**n
        if not np.all(done):
            bad = ~done
            f[bad] = _newton_force(d[bad], a[bad], n[bad], k[bad])
        if np.any(lin):
            f = np.where(lin, a * k * d / (a + k), f)  # eq 38: F = keq delta
        if np.any(quad):
            u2 = 2.0 * k * d / (k + np.sqrt(k * k + 4.0 * a * k * d))
            f = np.where(quad, a * u2 * u2, f)
    f = np.where(pos, f, 0.0)
    return f, f / k


def load_force_scalar_n(delta_m: float, a: float, n: float, k_ice_n_m: float) -> float:
    """Scalar twin of :func:`load_force_n` (python floats, for the adaptive right-hand side) [N] (eqs 5, 65)."""
    d = delta_m
    if d <= 0.0:
        return 0.0
    k = k_ice_n_m
    if n == 1.0:
        return a * k * d / (a + k)
    if n == 2.0:
        u = 2.0 * k * d / (k + math.sqrt(k * k + 4.0 * a * k * d))
        return a * u * u
    hi = min(k * d, a * d**n)
    lo = min(0.5 * k * d, a * (0.5 * d) ** n)
    m = 1.0 / n
    crush = a * d**n
    f = min(max(crush / (1.0 + n * crush / (k * d)), lo), hi)
    for _ in range(NEWTON_MAX_ITER):
        r = (f / a) ** m
        psi = f + k * r - k * d
        if psi == 0.0:
            return f
        if psi < 0.0:
            lo = f
        else:
            hi = f
        f_new = f - psi / (1.0 + k * m * r / f)
        if not (lo <= f_new <= hi):
            f_new = 0.5 * (lo + hi)
        if abs(f_new - f) <= NEWTON_RTOL * f:
            return f_new
        f = f_new
    return f


def crushed_depth_m(delta_m, force_n, k_ice_n_m):
    """Crushing part of the indentation u = delta - F / k_ice [m] (eq 5)."""
    return np.asarray(delta_m) - np.asarray(force_n) / k_ice_n_m


def irreversible_force_n(delta_m, plastic_depth_m, load_n, k_ice_n_m):
    """F = 0 for delta <= u_p, else min(k_ice (delta - u_p), F_load(delta)) [N] (docs/theory.md §6)."""
    elastic = k_ice_n_m * (delta_m - plastic_depth_m)
    return np.where(delta_m > plastic_depth_m, np.minimum(elastic, load_n), 0.0)
