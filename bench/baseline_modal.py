"""Frozen copy of core.headon.modal's find_roots / find_peak before the issue-15 speed work (commit 55aec17).

Only for bench/: the speed of the current solver is quoted as a ratio against this baseline,
measured interleaved in the same run (the machine is shared, absolute seconds drift 3-5x).
Not imported by the service or the tests.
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
    Returns an array of shape (n, K+1).
    """
    c_free = np.asarray(c_free, dtype=float)
    n, k = c.shape
    if n > chunk:
        return np.concatenate([
            find_roots(c_free[i:i + chunk], c[i:i + chunk], omega2[i:i + chunk], max_iter=max_iter, rtol=rtol, chunk=chunk)
            for i in range(0, n, chunk)
        ])
    poles = np.sort(-omega2, axis=1)  # ascending: most negative first
    # lower bound of the first bracket: for sigma <= 2 p_1 every sigma/(sigma + omega^2) <= 2
    first = np.minimum(2.0 * poles[:, :1], -(c_free[:, None] + 2.0 * c.sum(axis=1, keepdims=True)) - 1.0) if k else -(c_free[:, None] + 1.0)
    # layout (J, n): roots first, cases contiguous; the sums over the K oscillators are loops over
    # k on whole (J, n) arrays (a numpy reduction over a short last axis costs ~10x more per element)
    lo = np.concatenate([first, poles], axis=1).T.copy()
    hi = np.concatenate([poles, np.zeros((n, 1))], axis=1).T.copy()
    # coincident poles (e.g. R_th = R_A2 gives omega_th = omega_z) leave an empty gap: its root sits on
    # the pole with zero residue, and the merged pole acts as one oscillator with C = C_a + C_b
    degenerate = (hi - lo) <= 1e-13 * np.abs(lo)
    a, b = lo.copy(), np.where(degenerate, lo, hi)  # brackets: H(a+) < 0 < H(b-)
    x = 0.5 * (a + b)
    wk = [np.ascontiguousarray(omega2[:, i]) for i in range(k)]
    ck = [np.ascontiguousarray(c[:, i]) for i in range(k)]
    cwk = [ci * wi for ci, wi in zip(ck, wk)]
    cf = c_free[None, :]
    # Newton on g = H (x - lo)(hi - x) where the bracket ends are poles (roots 1..K have a pole below,
    # roots 0..K-1 one above): smooth across the poles
    wl_on = np.zeros((k + 1, 1))
    wl_on[1:] = 1.0
    wh_on = np.zeros((k + 1, 1))
    wh_on[:k] = 1.0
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
        wl = 1.0 + wl_on * (x - lo - 1.0)
        wh = 1.0 + wh_on * (hi - x - 1.0)
        g = h * wl * wh
        gp = hp * wl * wh + h * (wl_on * wh - wl * wh_on)
        x_new = x - g / gp
        bad = ~np.isfinite(x_new) | (x_new < a) | (x_new > b)
        x_new = np.where(bad, 0.5 * (a + b), x_new)
        done = np.abs(x_new - x) <= rtol * np.abs(x) + 1e-300
        x = x_new
        if np.all(done):
            break
    np.seterr(**err)
    return np.where(degenerate, lo, x).T.copy()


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
        t = np.asarray(t_s, dtype=float)
        t = np.broadcast_to(t, (self.b_j.shape[0],) + t.shape[-1:]) if t.ndim == 1 else t
        return np.einsum("nj,njm->nm", self.b_j, np.sin(self.omega_j[:, :, None] * t[:, None, :]))

    def force_rate_n_s(self, t_s):
        """dF_n/dt [N/s]."""
        t = np.asarray(t_s, dtype=float)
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
        return _sine_series(amp, self.omega_j, np.asarray(t_s, dtype=float), derivative)

    def free_mass_displacement(self, gain, t_s, derivative: int = 0):
        """Response of a free mass u'' = -gain F_n with u(0) = u'(0) = 0 [m] (eqs 12, 31):

        u(t) = -gain sum_j b_j (t / omega_j - sin(omega_j t) / omega_j^2).
        """
        t = np.asarray(t_s, dtype=float)[None, :]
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


def find_peak(sol: ModalSolution, *, points_per_period: int = 12, candidates: int = 3, chunk: int = 2048) -> PeakResult:
    """Fmax [N] and its time [s] on the first contact interval (0, t_end) of eq 42, refined by Newton on dF_n/dt = 0.

    A grid of ``points_per_period`` per shortest period finds the first sign change of F_n and the
    largest grid maxima; the end is refined by safeguarded Newton and the ``candidates`` largest local
    maxima by Newton (guards against the two near-equal humps of docs/theory.md §4). Cases are
    chunked in order of the grid length they need, so short contacts do not pay for long ones.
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


def _force_grid(b, w, dt, n_pts):
    """F_n on the uniform grid t_k = k dt, k < n_pts, per case: (n, n_pts) [N].

    Angle addition on a P x Q block split of k = P p + q turns n_pts sines per root into
    sqrt(n_pts)-many and a small batched matrix product:
    sin(w dt (Q p + q)) = sin(w dt Q p) cos(w dt q) + cos(w dt Q p) sin(w dt q).
    """
    q_len = max(1, int(np.ceil(np.sqrt(n_pts))))
    p_len = -(-n_pts // q_len)
    wd = (w * dt[:, None])[:, :, None]  # (n, J, 1)
    ang_q = wd * np.arange(q_len)[None, None, :]
    ang_p = wd * (q_len * np.arange(p_len))[None, None, :]
    bs = b[:, :, None] * np.sin(ang_p)  # (n, J, P)
    bc = b[:, :, None] * np.cos(ang_p)
    f = np.matmul(bs.transpose(0, 2, 1), np.cos(ang_q)) + np.matmul(bc.transpose(0, 2, 1), np.sin(ang_q))
    return f.reshape(b.shape[0], p_len * q_len)[:, :n_pts]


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


def _series_d1_d2(b, w, t):
    """(dF/dt, d2F/dt2) of F = sum_j b_j sin(w_j t) at t (n, C)."""
    d1 = np.zeros_like(t)
    d2 = np.zeros_like(t)
    for j in range(b.shape[1]):
        wj = w[:, j, None]
        arg = wj * t
        bw = b[:, j, None] * wj
        d1 += bw * np.cos(arg)
        d2 -= (bw * wj) * np.sin(arg)
    return d1, d2


def _peak_chunk(b, w, ppp, candidates, max_extend: int = 6):
    n, j = b.shape
    w_min = w.min(axis=1)
    w_max = w.max(axis=1)
    dt = (2.0 * np.pi / w_max) / ppp
    horizon = 1.3 * np.pi / w_min  # first guess for the end of contact; extended if F_n stays positive
    n_pts = int(np.clip(np.ceil(np.max(horizon / dt)), 16, 200000)) + 1
    for _ in range(max_extend):
        f = _force_grid(b, w, dt, n_pts)
        neg = f[:, 1:] <= 0.0
        first = np.where(neg.any(axis=1), neg.argmax(axis=1) + 1, -1)
        if np.all(first > 0):
            break
        n_pts *= 2
    if np.any(first <= 0):
        raise ArithmeticError("the bow force did not return to zero: no end of contact found")
    k_end = first
    # end of contact: safeguarded Newton between grid points k_end-1 (F > 0) and k_end (F <= 0)
    lo = dt * (k_end - 1)
    hi = dt * k_end
    x = hi.copy()
    for _ in range(60):
        fx = _series(b, w, x, 0)
        dfx = _series(b, w, x, 1)
        pos = fx > 0
        lo = np.where(pos, x, lo)
        hi = np.where(pos, hi, x)
        with np.errstate(divide="ignore", invalid="ignore"):
            x_new = x - fx / dfx
        bad = ~np.isfinite(x_new) | (x_new < lo) | (x_new > hi)
        x_new = np.where(bad, 0.5 * (lo + hi), x_new)
        converged = np.all(np.abs(x_new - x) <= 1e-14 * x)
        x = x_new
        if converged:
            break
    end = x
    # candidate maxima: the largest grid-local maxima inside the contact (one per hump), by repeated argmax
    idx = np.arange(f.shape[1])[None, :]
    inside = idx < k_end[:, None]
    local = np.zeros_like(inside)
    local[:, 1:-1] = (f[:, 1:-1] >= f[:, :-2]) & (f[:, 1:-1] >= f[:, 2:])
    masked = np.where(inside & local, f, -np.inf)
    masked[:, 0] = -np.inf
    rows = np.arange(n)
    cand = np.empty((n, candidates), dtype=int)
    for c in range(candidates):
        k = np.argmax(masked, axis=1)
        cand[:, c] = k
        masked[rows, k] = -np.inf
    tc = dt[:, None] * cand
    t_lo = np.maximum(tc - dt[:, None], 0.0)
    t_hi = np.minimum(tc + dt[:, None], end[:, None])
    for _ in range(30):
        d1, d2 = _series_d1_d2(b, w, tc)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.where(d2 < 0, d1 / d2, 0.0)
        t_new = np.clip(tc - step, t_lo, t_hi)
        if np.all(np.abs(t_new - tc) <= 1e-13 * (1.0 + np.abs(tc))):
            tc = t_new
            break
        tc = t_new
    fc = _series(b, w, tc, 0)
    best = np.argmax(fc, axis=1)
    return fc[rows, best], tc[rows, best], end
