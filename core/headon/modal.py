"""Roots, residues and time histories of the analytical head-on ram (docs/theory.md §2; eqs 39-42, 56-60).

H(sigma) is strictly increasing between its poles -omega_k^2, so each of its K+1 real roots is
bracketed: one below the lowest pole, one in each gap, one in (-min omega_k^2, 0). The roots are
found by a safeguarded Newton iteration on the pole-free function g = H * (sigma - p_lo)(sigma - p_hi)
(bisection whenever Newton leaves the bracket), vectorised over cases and roots. Then

    F_n(t) = sum_j b_j sin(omega_j t),  b_j = keq v sin(beta) a_j / omega_j,  a_j = 1 / H'(sigma_j),

and every oscillator coordinate is q_k(t) = sum_j b_j gain_k sin(omega_j t) / (sigma_j + omega_k^2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from core.headon.system import OscillatorSystem


def h_function(sigma, c_free, c, omega2):
    """H(sigma) = sigma + C_free + sum_k C_k sigma / (sigma + omega_k^2) [1/s^2] (eq 39).

    ``sigma`` has shape (n, J); ``c_free`` (n,); ``c`` and ``omega2`` (n, K).
    """
    return sigma + c_free[:, None] + np.sum(c[:, None, :] * sigma[..., None] / (sigma[..., None] + omega2[:, None, :]), axis=-1)


def h_derivative(sigma, c, omega2):
    """H'(sigma) = 1 + sum_k C_k omega_k^2 / (sigma + omega_k^2)^2 [-] (derivative of eq 39)."""
    return 1.0 + np.sum(c[:, None, :] * omega2[:, None, :] / (sigma[..., None] + omega2[:, None, :]) ** 2, axis=-1)


def find_roots(c_free, c, omega2, *, max_iter: int = 100, rtol: float = 2e-15, chunk: int = 4096):
    """All K+1 roots sigma_j < 0 of H(sigma), sorted ascending (most negative first) [1/s^2].

    Bracketed: (sigma_lo, p_1), (p_1, p_2), ..., (p_K, 0) with p = sorted -omega_k^2 (eqs 56-57).
    Returns an array of shape (n, K+1). Each root leaves the iteration as soon as its Newton step
    is below ``rtol``; the rest go on, compacted (the work follows the unconverged roots only).
    """
    c_free = np.asarray(c_free)
    n, k = c.shape
    if n > chunk:
        return np.concatenate([
            find_roots(c_free[i:i + chunk], c[i:i + chunk], omega2[i:i + chunk], max_iter=max_iter, rtol=rtol, chunk=chunk)
            for i in range(0, n, chunk)
        ])
    poles = np.sort(-omega2, axis=1)  # ascending: most negative first
    # lower bound of the first bracket: for sigma <= 2 p_1 every sigma/(sigma + omega^2) <= 2
    first = np.minimum(2.0 * poles[:, :1], -(c_free[:, None] + 2.0 * c.sum(axis=1, keepdims=True)) - 1.0) if k else -(c_free[:, None] + 1.0)
    # flat layout, root-major: element e = j n + i is root j of case i; every per-case quantity is
    # gathered once, then the iteration works on (and compacts) flat arrays of the unconverged roots
    lo = np.concatenate([first, poles], axis=1).T.ravel()
    hi = np.concatenate([poles, np.zeros((n, 1))], axis=1).T.ravel()
    # coincident poles (e.g. R_th = R_A2 gives omega_th = omega_z) leave an empty gap: its root sits on
    # the pole with zero residue, and the merged pole acts as one oscillator with C = C_a + C_b
    degenerate = (hi - lo) <= 1e-13 * np.abs(lo)
    out = lo.copy()  # degenerate roots keep it; every other entry is written by the iteration
    idx = np.flatnonzero(~degenerate)
    case = idx % n
    root = idx // n
    a, b = lo[idx], hi[idx]  # brackets: H(a+) < 0 < H(b-)
    lo, hi = a.copy(), b.copy()
    x = 0.5 * (a + b)
    wk = [omega2[case, i] for i in range(k)]
    ck = [c[case, i] for i in range(k)]
    cwk = [ci * wi for ci, wi in zip(ck, wk)]
    cf = c_free[case]
    # Newton on g = H (x - lo)(hi - x) where the bracket ends are poles (roots 1..K have a pole below,
    # roots 0..K-1 one above): smooth across the poles
    wl_on = (root > 0).astype(float)
    wh_on = (root < k).astype(float)
    err = np.seterr(all="ignore")
    for _ in range(max_iter):
        h = x + cf
        hp = np.ones_like(x)
        for ci, wi, cwi in zip(ck, wk, cwk):
            d = 1.0 / (x + wi)
            h += ci * x * d  # eq 39
            hp += cwi * d * d
        neg = h < 0
        a = np.where(neg, x, a)
        b = np.where(neg, b, x)
        # g / g' = H / (H' + H q), q = [pole below] / (x - lo) - [pole above] / (hi - x)
        q = wl_on / (x - lo)
        q -= wh_on / (hi - x)
        q *= h
        q += hp
        x_new = x - h / q
        bad = ~np.isfinite(x_new) | (x_new < a) | (x_new > b)
        x_new = np.where(bad, 0.5 * (a + b), x_new)
        done = np.abs(x_new - x) <= rtol * np.abs(x) + 1e-300
        x = x_new
        n_done = np.count_nonzero(done)
        if n_done == x.size:
            break
        if 2 * n_done >= x.size:  # compact when at least half have converged (a gather costs ~ one iteration)
            out[idx[done]] = x[done]
            keep = ~done
            idx, x, a, b, lo, hi, cf, wl_on, wh_on = (v[keep] for v in (idx, x, a, b, lo, hi, cf, wl_on, wh_on))
            wk, ck, cwk = ([v[keep] for v in vs] for vs in (wk, ck, cwk))
    out[idx] = x
    np.seterr(**err)
    return out.reshape(k + 1, n).T.copy()


@dataclass(frozen=True)
class ModalSolution:
    """Residue solution of one batch: roots, residues and amplitudes (eqs 39-42, 58-60).

    Shapes: (n, J) with J = K + 1 roots; ``omega_j`` [rad/s], ``a_j`` [-] (sum 1), ``b_j`` [N].
    """

    system: OscillatorSystem
    sigma_j: np.ndarray
    omega_j: np.ndarray
    a_j: np.ndarray
    b_j: np.ndarray

    @property
    def amplitude_report(self) -> np.ndarray:
        """The report's amplitudes A_j = a_j / (2 q_j), q_j = omega_j / Omega (eq 60) [-]."""
        return self.a_j / (2.0 * self.omega_j / self.system.omega_rad_s[:, None])

    def force_n(self, t_s):
        """Normal bow force F_n(t) = sum_j b_j sin(omega_j t) [N]; ``t_s`` shape (n, m) or (m,)."""
        t = np.broadcast_to(t_s, (self.b_j.shape[0], np.shape(t_s)[-1]))  # (m,) shared by the batch, or (n, m)
        return np.einsum("nj,njm->nm", self.b_j, np.sin(self.omega_j[:, :, None] * t[:, None, :]))

    def force_rate_n_s(self, t_s):
        """dF_n/dt = sum_j b_j omega_j cos(omega_j t) [N/s]; ``t_s`` shape (n, m) or (m,)."""
        t = np.broadcast_to(t_s, (self.b_j.shape[0], np.shape(t_s)[-1]))  # (m,) shared by the batch, or (n, m)
        return np.einsum("nj,njm->nm", self.b_j * self.omega_j, np.cos(self.omega_j[:, :, None] * t[:, None, :]))

    def coordinate_amplitudes(self, label: str) -> np.ndarray:
        """Amplitudes of oscillator ``label`` per root: b_j gain_k / (sigma_j + omega_k^2) [m or rad]."""
        k = self.system.index(label)
        num = self.b_j * self.system.gain[:, k, None]
        den = self.sigma_j + self.system.omega2[:, k, None]
        return np.divide(num, den, out=np.zeros_like(num), where=num != 0.0)  # zero-residue roots: 0

    def coordinate(self, label: str, t_s, derivative: int = 0):
        """Oscillator coordinate q_k(t) (derivative 0), velocity (1) or acceleration (2) on times (m,)."""
        amp = self.coordinate_amplitudes(label)
        return _sine_series(amp, self.omega_j, np.asarray(t_s), derivative)

    def free_mass_displacement(self, gain, t_s, derivative: int = 0):
        """Response of a free mass u'' = -gain F_n with u(0) = u'(0) = 0 [m] (eqs 12, 31):

        u(t) = -gain sum_j b_j (t / omega_j - sin(omega_j t) / omega_j^2).
        """
        t = np.asarray(t_s)[None, :]
        w = self.omega_j[:, :, None]
        bj = self.b_j[:, :, None]
        if derivative == 0:
            terms = bj * (t / w - np.sin(w * t) / w**2)
        elif derivative == 1:
            terms = bj * (1.0 - np.cos(w * t)) / w
        else:
            terms = bj * np.sin(w * t)
        return -np.asarray(gain)[:, None] * terms.sum(axis=1)


def _sine_series(amp, omega, t, derivative):
    w = omega[:, :, None]
    arg = w * t[None, None, :]
    if derivative == 0:
        basis = np.sin(arg)
    elif derivative == 1:
        basis = w * np.cos(arg)
    else:
        basis = -(w**2) * np.sin(arg)
    return np.einsum("nj,njm->nm", amp, basis)


def solve_modal(system: OscillatorSystem) -> ModalSolution:
    """Roots sigma_j [1/s^2] and residues of eq 39 (eqs 40-42), omega_j [rad/s], b_j [N], for every case of the batch."""
    sigma = find_roots(system.c_free, system.c, system.omega2)
    with np.errstate(divide="ignore"):
        a_j = 1.0 / h_derivative(sigma, system.c, system.omega2)  # residues, sum to 1 (0 on a merged pole)
    omega_j = np.sqrt(-sigma)
    b_j = system.force_scale[:, None] * a_j / omega_j
    return ModalSolution(system=system, sigma_j=sigma, omega_j=omega_j, a_j=a_j, b_j=b_j)


@dataclass(frozen=True)
class PeakResult:
    """Fmax [N], its time [s] and the end of contact (first zero of F_n after t = 0) [s]; shape (n,)."""

    fmax_n: np.ndarray
    time_of_max_s: np.ndarray
    contact_end_s: np.ndarray


def find_peak(sol: ModalSolution, *, points_per_period: int = 12, candidates: int = 3, chunk: int = 4096) -> PeakResult:
    """Fmax [N] and its time [s] on the first contact interval (0, t_end) of eq 42, refined by Newton on dF_n/dt = 0.

    A grid of ``points_per_period`` per shortest period finds the first sign change of F_n and the
    largest grid maxima; the end is refined by safeguarded Newton and the ``candidates`` largest local
    maxima by Newton (guards against the two near-equal humps of docs/theory.md §4). A candidate is
    not refined when it cannot win: a local maximum of F_n lies within one grid step dt of its grid
    maximum, so it exceeds the grid value by at most max|F''| dt^2 / 2 <= sum_j |b_j| omega_j^2 dt^2 / 2,
    and a candidate whose grid value plus sum_j |b_j| omega_j^2 dt^2 stays below the best grid value is
    dropped (the answer is the same as refining it). Cases are chunked in order of the grid length
    they need, so short contacts do not pay for long ones; every Newton iteration works only on the
    cases (candidates) not yet converged.
    """
    n = sol.b_j.shape[0]
    out_f = np.empty(n)
    out_t = np.empty(n)
    out_e = np.empty(n)
    grid_len = sol.omega_j.max(axis=1) / sol.omega_j.min(axis=1)  # horizon / dt up to a constant
    order = np.argsort(grid_len, kind="stable") if n > chunk else np.arange(n)
    for s in range(0, n, chunk):
        sl = order[s:s + chunk]
        f, t, e = _peak_chunk(sol.b_j[sl], sol.omega_j[sl], points_per_period, candidates)
        out_f[sl], out_t[sl], out_e[sl] = f, t, e
    return PeakResult(out_f, out_t, out_e)


#: The grid recurrence restarts from sin(k theta) every this many steps (bounds its rounding growth).
_GRID_RESTART = 64
#: The grid is extended this many points at a time until every case's F_n has turned <= 0.
_GRID_CHECK = 16
#: Longest search grid per case (points); beyond it F_n is taken never to return to zero.
_GRID_MAX_POINTS = 200_001


#: Up to this many cases the grid is evaluated directly, a block of sines at a time (the
#: recurrence's per-point array operations cost more than the sines for a few cases).
_DIRECT_MAX_CASES = 8
#: Grid points per block of the direct evaluation.
_DIRECT_BLOCK = 128


def _force_grid_direct(b, w, dt):
    """:func:`_force_grid` for a few cases: F_n(t_k) = sum_j b_j sin(k omega_j dt) evaluated directly,
    ``_DIRECT_BLOCK`` points at a time, until every case has a k >= 1 with F_n(t_k) <= 0. Same
    (rows, k_end) contract; rows differ from the recurrence's by rounding only (k eps)."""
    theta = w * dt[:, None]  # (n, J)
    n = b.shape[0]
    blocks = []
    k_end = np.zeros(n, dtype=np.intp)
    alive = np.ones(n, dtype=bool)
    k0 = 0
    while alive.any():
        if k0 + _DIRECT_BLOCK > _GRID_MAX_POINTS:
            raise ArithmeticError("the bow force did not return to zero: no end of contact found")
        k = np.arange(k0, k0 + _DIRECT_BLOCK)
        f = np.einsum("nj,mnj->mn", b, np.sin(k[:, None, None] * theta[None, :, :]))  # (m, n)
        neg = f <= 0.0
        if k0 == 0:
            neg[0] = False  # k = 0 (F = sin 0 = 0 exactly) is the start of contact, not its end
        ended = alive & neg.any(axis=0)
        k_end[ended] = k0 + neg[:, ended].argmax(axis=0)
        alive &= ~ended
        blocks.append(f)
        k0 += _DIRECT_BLOCK
    return np.concatenate(blocks), k_end


def _force_grid(b, w, dt):
    """F_n on the uniform grid t_k = k dt per case, up to the first k >= 1 with F_n <= 0 in every case:
    (rows, k_end), rows (m, n) with row k = F_n(t_k) [N], k_end (n,) the first k >= 1 with F_n(t_k) <= 0.

    Each term u_jk = b_j sin(k theta_j), theta_j = omega_j dt, follows Reinsch's form of the
    Chebyshev recurrence, u_j,k+1 = u_jk + d_jk, d_j,k+1 = d_jk - 4 sin^2(theta_j / 2) u_j,k+1
    (d_jk = u_j,k+1 - u_jk; rounding grows like k eps, not k eps / theta as with u_k+1 = 2 cos theta u_k - u_k-1),
    restarted from u = b sin(k theta), d = 2 b sin(theta/2) cos((k + 1/2) theta) every ``_GRID_RESTART``
    steps: no sine per grid point (a sine costs ~50 multiplies here), three whole-array operations
    per grid point on a (J, n) layout, in place.
    """
    if b.shape[0] <= _DIRECT_MAX_CASES:
        return _force_grid_direct(b, w, dt)
    theta = np.ascontiguousarray((w * dt[:, None]).T)  # (J, n)
    bt = np.ascontiguousarray(b.T)
    half = np.sin(0.5 * theta)
    s = 4.0 * half * half
    b2h = 2.0 * bt * half
    n_roots, n = bt.shape
    cap = 8 * _GRID_CHECK + 1
    rows = np.zeros((cap, n))
    k = 0
    alive = np.ones(n, dtype=bool)
    k_end = np.zeros(n, dtype=np.intp)
    tmp = np.empty_like(theta)
    while alive.any():
        stop = k + _GRID_CHECK
        if stop >= _GRID_MAX_POINTS:
            raise ArithmeticError("the bow force did not return to zero: no end of contact found")
        if stop >= cap:
            cap = max(2 * cap, stop + 1)
            rows = np.concatenate([rows, np.zeros((cap - rows.shape[0], n))])
        block_start = k + 1
        if k % _GRID_RESTART == 0:  # exact restart at k
            u = bt * np.sin(k * theta)
            d = b2h * np.cos((k + 0.5) * theta)
        while k < stop:
            u += d
            np.multiply(s, u, out=tmp)
            d -= tmp
            k += 1
            row = rows[k]
            np.add(u[0], u[1], out=row) if n_roots > 1 else np.copyto(row, u[0])
            for r in range(2, n_roots):
                row += u[r]
        neg = rows[block_start:k + 1] <= 0.0
        ended = alive & neg.any(axis=0)
        k_end[ended] = block_start + neg[:, ended].argmax(axis=0)
        alive &= ~ended
    return rows[:k + 1], k_end


def _series(b, w, t, derivative: int = 0):
    """sum_j b_j d^m/dt^m sin(w_j t) for t of shape (n,) or (n, C): a loop over the few roots j."""
    extra = (None,) * (t.ndim - 1)
    out = np.zeros_like(t)
    for j in range(b.shape[1]):
        wj = w[(slice(None), j) + extra]
        arg = wj * t
        bj = b[(slice(None), j) + extra]
        if derivative == 0:
            out += bj * np.sin(arg)
        elif derivative == 1:
            out += (bj * wj) * np.cos(arg)
        else:
            out -= (bj * wj * wj) * np.sin(arg)
    return out


def _halley_step(f, f1, f2, f3):
    """Halley's step h = 2 f f' / (2 f'^2 - f f'') for the zero of f, and the predicted error after it,
    |f''^2 / (4 f'^2) - f''' / (6 f')| |h|^3 (cubic convergence); NaN where it is undefined."""
    h = 2.0 * f * f1 / (2.0 * f1 * f1 - f * f2)
    r = f2 / f1
    return h, np.abs(0.25 * r * r - f3 / (6.0 * f1)) * np.abs(h) ** 3


def _end_of_contact(b, w, lo, hi, x0, max_iter: int = 60):
    """The zero of F_n in [lo, hi] (F_n(lo) > 0 >= F_n(hi)) by safeguarded Halley iteration, started at
    x0 in [lo, hi]; b, w: (n, J) [N, rad/s]; lo, hi, x0: (n,) [s].

    F, F', F'' and F''' come from the same sines and cosines. The step is Halley's (cubic), else
    Newton's, else bisection, whichever first stays inside the bracket. A case leaves when its step
    is <= 1e-14 t, or when the Halley step it just took already lands within that tolerance (predicted
    error, _halley_step, <= 1e-15 t: no further evaluation needed).
    """
    out = x0.copy()
    idx = np.arange(b.shape[0])
    x = x0.copy()
    bt, wt = b.T, w.T  # (J, m) rows
    bwt = bt * wt
    bwwt = bwt * wt
    bwwwt = bwwt * wt
    for _ in range(max_iter):
        fx = np.zeros_like(x)
        d1 = np.zeros_like(x)
        d2 = np.zeros_like(x)
        d3 = np.zeros_like(x)
        for bj, wj, bwj, bwwj, bwwwj in zip(bt, wt, bwt, bwwt, bwwwt):
            arg = wj * x
            sn = np.sin(arg)
            cs = np.cos(arg)
            fx += bj * sn
            d1 += bwj * cs
            d2 -= bwwj * sn
            d3 -= bwwwj * cs
        pos = fx > 0
        lo = np.where(pos, x, lo)
        hi = np.where(pos, hi, x)
        with np.errstate(divide="ignore", invalid="ignore"):
            h, err = _halley_step(fx, d1, d2, d3)
            x_new = x - h
            use = np.isfinite(x_new) & (x_new >= lo) & (x_new <= hi)
            x_newton = x - fx / d1
            x_new = np.where(use, x_new, x_newton)
            bad = ~np.isfinite(x_new) | (x_new < lo) | (x_new > hi)
            landed = use & (err <= 1e-15 * x)
        x_new = np.where(bad, 0.5 * (lo + hi), x_new)
        done = (np.abs(x_new - x) <= 1e-14 * x) | landed
        x = x_new
        n_done = np.count_nonzero(done)
        if n_done == x.size:
            break
        if n_done:
            out[idx[done]] = x[done]
            keep = ~done
            idx, x, lo, hi = idx[keep], x[keep], lo[keep], hi[keep]
            bt, wt, bwt, bwwt, bwwwt = bt[:, keep], wt[:, keep], bwt[:, keep], bwwt[:, keep], bwwwt[:, keep]
    out[idx] = x
    return out


def _refine_maxima(b, w, tc, t_lo, t_hi, max_iter: int = 30):
    """Halley iteration on dF_n/dt = 0 from each candidate tc, clipped to [t_lo, t_hi] (flat arrays (m,),
    b, w (m, J)) [s]. Returns the refined times.

    F', F'', F''' and F'''' come from the same cosines and sines; where F'' >= 0 (not near a maximum)
    the candidate stays. A candidate leaves when its step h is <= 1e-13 (1 + |t|), or when the unclipped
    Halley step it just took already lands within that tolerance (predicted error, _halley_step,
    <= 1e-14 (1 + |t|)).
    """
    out = tc.copy()
    idx = np.arange(tc.size)
    bwt = (b * w).T
    wt = w.T
    bwwt = bwt * wt
    bwwwt = bwwt * wt
    bw4t = bwwwt * wt
    for _ in range(max_iter):
        d1 = np.zeros_like(tc)
        d2 = np.zeros_like(tc)
        d3 = np.zeros_like(tc)
        d4 = np.zeros_like(tc)
        for wj, bwj, bwwj, bwwwj, bw4j in zip(wt, bwt, bwwt, bwwwt, bw4t):
            arg = wj * tc
            cs = np.cos(arg)
            sn = np.sin(arg)
            d1 += bwj * cs
            d2 -= bwwj * sn
            d3 -= bwwwj * cs
            d4 += bw4j * sn
        with np.errstate(divide="ignore", invalid="ignore"):
            h, err = _halley_step(d1, d2, d3, d4)
            ok = (d2 < 0) & np.isfinite(h)
            step = np.where(ok, h, np.where(d2 < 0, d1 / d2, 0.0))
            t_free = tc - step
            t_new = np.clip(t_free, t_lo, t_hi)
            landed = ok & (t_new == t_free) & (err <= 1e-14 * (1.0 + np.abs(tc)))
        done = (np.abs(t_new - tc) <= 1e-13 * (1.0 + np.abs(tc))) | landed
        tc = t_new
        n_done = np.count_nonzero(done)
        if n_done == tc.size:
            break
        if n_done:
            out[idx[done]] = tc[done]
            keep = ~done
            idx, tc, t_lo, t_hi = idx[keep], tc[keep], t_lo[keep], t_hi[keep]
            wt, bwt, bwwt, bwwwt, bw4t = wt[:, keep], bwt[:, keep], bwwt[:, keep], bwwwt[:, keep], bw4t[:, keep]
    out[idx] = tc
    return out


def _peak_chunk(b, w, ppp, candidates):
    n = b.shape[0]
    w_max = w.max(axis=1)
    dt = (2.0 * np.pi / w_max) / ppp
    g, k_end = _force_grid(b, w, dt)  # (m, n): rows are grid times; k_end: first k >= 1 with F_n <= 0
    # end of contact: safeguarded Newton between grid points k_end-1 (F > 0) and k_end (F <= 0), from
    # the chord's zero (error O(dt^2) instead of O(dt): two to three fewer iterations). F = 0 at both
    # (every b_j = 0: zero speed) has no chord; the start k_end - 1 = 0 is the answer, no contact
    cols = np.arange(n)
    f_pos, f_neg = g[k_end - 1, cols], g[k_end, cols]
    chord = np.divide(f_neg, f_neg - f_pos, out=np.ones(n), where=f_neg != f_pos)
    end = _end_of_contact(b, w, dt * (k_end - 1), dt * k_end, dt * (k_end - chord))
    # candidate maxima: grid-local maxima inside the contact, at most ``candidates`` per case (the
    # largest; equal values: the earlier first), and only those that can beat the best grid value after
    # refinement (docstring). The best grid value on 1..k_end-1 is itself a local maximum (F > 0 there,
    # F(t_k_end) <= 0), so it is the largest local maximum; cases with k_end = 1 have none.
    m = g.shape[0]
    inside = np.arange(1, m - 1)[:, None] < k_end[None, :]
    mid = np.where(inside, g[1:-1], -np.inf)
    best = mid.max(axis=0)
    rise = np.sum(np.abs(b) * w * w, axis=1) * dt * dt
    # grid points that can beat the best after refinement (a superset: the band is widened by 1e-12 of
    # the best; every point when best = -inf, k_end = 1), then the exact tests on those few: inside the
    # contact, local maximum, value + rise >= best
    ki, ci = np.nonzero(mid >= best - rise - 1e-12 * np.abs(best))
    ki += 1
    vals = g[ki, ci]
    exact = (ki < k_end[ci]) & (vals >= g[ki - 1, ci]) & (vals >= g[ki + 1, ci]) & (vals + rise[ci] >= best[ci])
    ki, ci, vals = ki[exact], ci[exact], vals[exact]
    order = np.lexsort((ki, -vals, ci))  # by case, then descending value, then time
    ci, ki = ci[order], ki[order]
    first = np.searchsorted(ci, cols)
    keep = np.arange(ci.size) - first[ci] < candidates
    ci, ki = ci[keep], ki[keep]
    has = k_end >= 2
    if not has.all():  # no interior grid maximum (contact within one step): refine from t = 0
        none = np.flatnonzero(~has)
        ci, ki = np.concatenate([ci, none]), np.concatenate([ki, np.zeros_like(none)])
    tc = dt[ci] * ki
    t_lo = np.maximum(tc - dt[ci], 0.0)
    t_hi = np.minimum(tc + dt[ci], end[ci])
    # Newton starts at the vertex of the parabola through the three grid points: with rises A = f0 - fm >= 0
    # and B = f0 - fp >= 0 (a grid-local maximum) the shift 0.5 (A - B) / (A + B) is within half a step,
    # so the start stays above t_lo = t_k - dt; only the end of contact can cut it
    km = np.maximum(ki, 1)
    fm, f0, fp = g[km - 1, ci], g[km, ci], g[km + 1, ci]
    curv = fm - 2.0 * f0 + fp
    with np.errstate(divide="ignore", invalid="ignore"):
        shift = np.where((ki > 0) & (curv < 0), 0.5 * (fm - fp) / curv, 0.0)
    tc = np.minimum(tc + dt[ci] * shift, t_hi)
    bc, wc = b[ci], w[ci]
    tc = _refine_maxima(bc, wc, tc, t_lo, t_hi)
    fc = _series(bc, wc, tc)
    # the largest refined candidate per case (ties: the first in the order above, as argmax would)
    order = np.lexsort((-fc, ci))
    pick = order[np.searchsorted(ci[order], cols)]
    return fc[pick], tc[pick], end
