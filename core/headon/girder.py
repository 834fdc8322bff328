"""Hull girder vertical shear force and bending moment during the ram (docs/theory.md §3; eqs 43-49).

Loads on the girder forward of a station xi (from the CG, positive forward): inertia of the
sectional mass m(eta) (with heave added mass), hydrostatic restoring of the breadth b(eta), and the
bow ice force G_mu1 F_n at x_c = L/2:

    Q(t, xi) = int_xi^{x_c} [ m (z'' + eta th'' + sum_n w_n eta_n'') + rho_w g b (z + eta th) ] d eta - G_mu1 F_n
    M(t, xi) = int_xi^{x_c} (eta - xi) [ same ] d eta - (x_c - xi) G_mu1 F_n

Every term is a sum over the roots sigma_j of amp_j(xi) sin(omega_j t), so the station amplitudes
are computed once (Simpson quadrature, exact for the mode integrals of eqs 47-49 to ~1e-10 on the
default grid) and histories and envelopes are cheap matrix products.

Mass distributions: "uniform" (the report's), "consistent" (Legendre-P2 shaped mass and breadth that
honour R_th and R_A2 so Q and M vanish at both ends) or tabulated.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import cumulative_simpson

from core.constants import G, RHO_W
from core.headon.system import PhysicalInputError

#: Limits of the P2 coefficient for a non-negative distribution 1 + c P2(u) on [-1, 1].
P2_COEFF_RANGE = (-1.0, 2.0)


@dataclass(frozen=True)
class Distribution:
    """Sectional mass (with heave added mass) [kg/m] and waterline breadth [m] on stations.

    ``x_over_l`` runs from the stern (0) to the bow (1); ``kind`` names the family used.
    """

    kind: str
    x_over_l: np.ndarray
    mass_kg_m: np.ndarray
    breadth_m: np.ndarray
    mass_scale: float = 1.0  # tabulated: factor applied so the mass integrates to M (1 + dz)
    breadth_scale: float = 1.0


def p2_coefficient(gyradius):
    """c = 5 (R^2 - 1) / 2 so that m0 (1 + c P2(2 xi / L)) has radius of gyration R L / sqrt(12)."""
    return 2.5 * (np.asarray(gyradius, dtype=float) ** 2 - 1.0)


def consistent_shape(x_over_l, gyradius, field_name: str):
    """Normalised consistent distribution 1 + c P2(2 x'/L - 1), c = 5 (R^2 - 1)/2, for one or many R [-].

    Returns shape (n_stations,) for a scalar R, (n, n_stations) for an array. Refuses R outside
    0.775..1.342 where the P2 family would turn negative (docs/theory.md §3).
    """
    u = 2.0 * np.asarray(x_over_l, dtype=float) - 1.0
    p2 = 0.5 * (3.0 * u**2 - 1.0)
    c = p2_coefficient(gyradius)
    if np.any(c < P2_COEFF_RANGE[0]) or np.any(c > P2_COEFF_RANGE[1]):
        raise PhysicalInputError(
            field_name,
            "the consistent mass distribution needs a gyradius between 0.775 and 1.342 "
            "(a P2-shaped distribution would become negative); tabulate the distribution instead",
        )
    return 1.0 + np.multiply.outer(c, p2)


def station_grid(n_stations: int = 201) -> np.ndarray:
    """Uniform station grid x'/L in [0, 1] (odd count for Simpson)."""
    n = n_stations + (1 - n_stations % 2)
    return np.linspace(0.0, 1.0, n)


def make_distribution(kind, *, length_m, mass_kg, waterplane_area_m2, added_mass_heave,
                      pitch_gyradius, waterplane_gyradius, table=None, n_stations: int = 201) -> Distribution:
    """Build the mass [kg/m] and breadth [m] distribution of ``kind`` ("uniform", "consistent", "tabulated"; docs/theory.md §3).

    ``table`` = (x_over_l, mass_kg_m, breadth_m) for "tabulated", linearly interpolated and scaled so
    the mass integrates to M and the breadth to Awp (the scale factors are kept for the report).
    """
    x = station_grid(n_stations)
    m_total = mass_kg * (1.0 + added_mass_heave)
    m0 = m_total / length_m
    b0 = waterplane_area_m2 / length_m
    if kind == "uniform":
        return Distribution(kind, x, np.full_like(x, m0), np.full_like(x, b0))
    if kind == "consistent":
        m_shape = consistent_shape(x, float(pitch_gyradius), "ship.pitch_gyradius")
        b_shape = consistent_shape(x, float(waterplane_gyradius), "ship.waterplane_gyradius")
        return Distribution(kind, x, m0 * m_shape, b0 * b_shape)
    if kind == "tabulated":
        tx, tm, tb = (np.asarray(a, dtype=float) for a in table)
        m = np.interp(x, tx, tm)
        b = np.interp(x, tx, tb)
        ms = mass_kg / (np.trapezoid(m, x) * length_m)
        bs = waterplane_area_m2 / (np.trapezoid(b, x) * length_m)
        return Distribution(kind, x, m * ms * (1.0 + added_mass_heave), b * bs, float(ms), float(bs))
    raise PhysicalInputError("ship.mass_distribution", f"unknown mass distribution {kind!r}")


def distribution_properties(dist: Distribution, length_m: float) -> dict:
    """Centroid (x'/L) and radii of gyration (fractions of L/sqrt(12)) of mass and breadth."""
    x = dist.x_over_l
    out = {}
    for name, w in (("mass", dist.mass_kg_m), ("breadth", dist.breadth_m)):
        tot = np.trapezoid(w, x)
        xc = np.trapezoid(w * x, x) / tot
        r2 = np.trapezoid(w * (x - xc) ** 2, x) / tot * 12.0
        out[name] = {"centroid_x_over_l": float(xc), "gyradius": float(np.sqrt(r2))}
    return out


@dataclass(frozen=True)
class GirderAmplitudes:
    """Shear [N] and moment [N m] amplitudes per root at each station: shape (J, n_stations).

    Q(t, x) = sum_j shear[j, x] sin(omega_j t); likewise the moment.
    """

    x_over_l: np.ndarray
    shear: np.ndarray
    moment: np.ndarray


def girder_amplitudes(sol, case_index: int, dist: Distribution, length_m: float) -> GirderAmplitudes:
    """Station amplitudes of Q [N] and M [N m] for one case of a :class:`ModalSolution` (eqs 43-49); length_m [m]."""
    from core.headon.system import mode_shape

    s = sol.system
    i = case_index
    sigma = sol.sigma_j[i]  # (J,)
    x = dist.x_over_l
    eta = (x - 0.5) * length_m  # from the CG
    z = sol.coordinate_amplitudes("heave")[i]  # (J,)
    th = sol.coordinate_amplitudes("pitch")[i]
    rigid = z[:, None] + eta[None, :] * th[:, None]  # displacement amplitude (J, n)
    accel = sigma[:, None] * rigid
    m_norm = np.sqrt(np.trapezoid(dist.mass_kg_m, eta))  # sqrt(M (1 + dz))
    for label in s.labels:
        if label.startswith("mode"):
            n = int(label[4:])
            # mass-normalised mode w_n(x') = W_n(x') / sqrt(M (1 + dz)) (uniform) or its consistent variant
            if s.mode_shapes is None:
                w_n = mode_shape(x, n) / m_norm
            else:
                w_n = np.interp(x, s.mode_grid, s.mode_shapes[i, n - 1]) / m_norm
            accel = accel + sigma[:, None] * sol.coordinate_amplitudes(label)[i][:, None] * w_n[None, :]
    load = dist.mass_kg_m[None, :] * accel + RHO_W * G * dist.breadth_m[None, :] * rigid  # [N/m]
    bow_load = s.g_mu1[i] * sol.b_j[i]  # G_mu1 F_n amplitudes (J,)
    # integrals from xi to the bow = whole-length integral minus the cumulative one from the stern
    c0 = cumulative_simpson(load, x=eta, axis=-1, initial=0.0)
    c1 = cumulative_simpson(load * eta[None, :], x=eta, axis=-1, initial=0.0)
    i0 = c0[:, -1:] - c0
    i1 = c1[:, -1:] - c1
    x_c = length_m / 2.0
    shear = i0 - bow_load[:, None]
    moment = i1 - eta[None, :] * i0 - (x_c - eta)[None, :] * bow_load[:, None]
    return GirderAmplitudes(x, shear, moment)


@dataclass(frozen=True)
class GirderEnvelope:
    """Max and min over the contact of shear [N] and moment [N m] at each station, and the stern residuals."""

    x_over_l: np.ndarray
    shear_max: np.ndarray
    shear_min: np.ndarray
    moment_max: np.ndarray
    moment_min: np.ndarray
    stern_shear_residual_n: float  # max |Q| at the free stern end over the contact
    stern_moment_residual_nm: float  # max |M| at the free stern end
    peak_shear_n: float
    peak_moment_nm: float
    x_over_l_of_peak_moment: float


#: Time points per block of :func:`envelope` (a block of Q and M at 201 stations stays in cache).
ENVELOPE_BLOCK = 64


def envelope(amps: GirderAmplitudes, omega_j: np.ndarray, t_s: np.ndarray) -> GirderEnvelope:
    """Shear [N] and moment [N m] envelopes (eqs 43-49) over the times ``t_s`` [s] (the contact period on a fine grid).

    Q(t_k, x') = sum_j Q_j(x') sin(omega_j t_k) and likewise M, for Q and M at once; the running max
    and min over blocks of times give the envelopes, and |Q|max = max(Q_max, -Q_min) the peaks and
    the stern residuals, so no (times x stations) array is kept.
    """
    amps_qm = np.concatenate([amps.shear, amps.moment], axis=1)  # (J, 2n)
    n = amps.shear.shape[1]
    hi = np.full(2 * n, -np.inf)
    lo = np.full(2 * n, np.inf)
    for k0 in range(0, len(t_s), ENVELOPE_BLOCK):
        block = np.sin(np.outer(t_s[k0:k0 + ENVELOPE_BLOCK], omega_j)) @ amps_qm  # (m, 2n)
        np.maximum(hi, block.max(axis=0), out=hi)
        np.minimum(lo, block.min(axis=0), out=lo)
    amax = np.maximum(hi, -lo)  # max over time of |Q|, |M| per station
    q_abs, m_abs = amax[:n], amax[n:]
    return GirderEnvelope(
        x_over_l=amps.x_over_l,
        shear_max=hi[:n], shear_min=lo[:n],
        moment_max=hi[n:], moment_min=lo[n:],
        stern_shear_residual_n=float(q_abs[0]),
        stern_moment_residual_nm=float(m_abs[0]),
        peak_shear_n=float(q_abs.max()),
        peak_moment_nm=float(m_abs.max()),
        x_over_l_of_peak_moment=float(amps.x_over_l[int(np.argmax(m_abs))]),
    )


# --- vectorised peak bending moment over many cases (rule synthesis, docs/theory.md §10) -------------

#: Coarse search grid of :func:`peak_moment_batch`: time points per shortest period (then Newton),
#: and every ``MOMENT_STATION_STRIDE``-th station (then all stations at the candidate times).
MOMENT_POINTS_PER_PERIOD = 8
MOMENT_STATION_STRIDE = 8


def girder_moment_amplitudes_batch(sol, x_over_l, mass_shape, breadth_shape, length_m, mass_kg,
                                   added_mass_heave, waterplane_area_m2) -> np.ndarray:
    """Moment amplitudes M_j(x') [N m] of every case of a ModalSolution: shape (n, J, G) (eqs 43-49).

    The same load and quadrature as :func:`girder_amplitudes`, batched over cases: sectional mass
    m(x') = M (1 + dz) / L * mass_shape [kg/m], breadth b(x') = Awp / L * breadth_shape [m]
    (``*_shape`` of shape (G,) or (n, G), mean 1 for the uniform and consistent families),
    M(t, xi) = int_xi^{x_c} (eta - xi) [m (z'' + eta th'' + sum w_n eta_n'') + rho_w g b (z + eta th)] d eta
    - (x_c - xi) G_mu1 F_n, and M(t, x') = sum_j amp_j(x') sin(omega_j t).
    """
    from core.headon.system import mode_shape

    s = sol.system
    x = np.asarray(x_over_l, dtype=float)
    length = np.broadcast_to(np.asarray(length_m, dtype=float), (s.n_cases,))
    if np.ndim(mass_shape) == 1 and np.ndim(breadth_shape) == 1:
        fast = _moment_amplitudes_shared_shapes(sol, x, np.asarray(mass_shape, dtype=float),
                                                np.asarray(breadth_shape, dtype=float), length, mass_kg,
                                                added_mass_heave, waterplane_area_m2)
        if fast is not None:
            return fast
    m0 = np.asarray(mass_kg, dtype=float) * (1.0 + np.asarray(added_mass_heave, dtype=float)) / length
    b0 = np.asarray(waterplane_area_m2, dtype=float) / length
    m_kg_m = np.broadcast_to(m0, (s.n_cases,))[:, None] * np.asarray(mass_shape, dtype=float)  # (n, G)
    b_m = np.broadcast_to(b0, (s.n_cases,))[:, None] * np.asarray(breadth_shape, dtype=float)
    eta = (x[None, :] - 0.5) * length[:, None]  # (n, G) from the CG
    sigma = sol.sigma_j  # (n, J)
    z = sol.coordinate_amplitudes("heave")
    th = sol.coordinate_amplitudes("pitch")
    rigid = z[:, :, None] + eta[:, None, :] * th[:, :, None]  # (n, J, G)
    accel = sigma[:, :, None] * rigid
    # sqrt(M (1 + dz)) from the quadrature, as girder_amplitudes does: int m d eta = L int m dx
    m_norm = np.sqrt(np.trapezoid(m_kg_m, x, axis=-1) * length)  # (n,)
    for label in s.labels:
        if label.startswith("mode"):
            n = int(label[4:])
            if s.mode_shapes is None:
                w_n = mode_shape(x, n)[None, :] / m_norm[:, None]
            elif s.mode_grid is not None and s.mode_grid.shape == x.shape and np.allclose(s.mode_grid, x):
                w_n = s.mode_shapes[:, n - 1, :] / m_norm[:, None]
            else:
                w_n = np.stack([np.interp(x, s.mode_grid, s.mode_shapes[i, n - 1]) for i in range(s.n_cases)]) / m_norm[:, None]
            accel = accel + sigma[:, :, None] * sol.coordinate_amplitudes(label)[:, :, None] * w_n[:, None, :]
    load = m_kg_m[:, None, :] * accel + RHO_W * G * b_m[:, None, :] * rigid  # [N/m]
    bow_load = s.g_mu1[:, None] * sol.b_j  # G_mu1 F_n amplitudes (n, J)
    # int d eta = L int dx on the uniform grid x'/L (equal-interval Simpson)
    dx = float(x[1] - x[0])
    c0 = cumulative_simpson(load, dx=dx, axis=-1, initial=0.0) * length[:, None, None]
    c1 = cumulative_simpson(load * eta[:, None, :], dx=dx, axis=-1, initial=0.0) * length[:, None, None]
    i0 = c0[..., -1:] - c0
    i1 = c1[..., -1:] - c1
    x_c = (length / 2.0)[:, None, None]
    return i1 - eta[:, None, :] * i0 - (x_c - eta[:, None, :]) * bow_load[:, :, None]


def _moment_kernels(x, phis):
    """K[phi](x_s) = int_{x_s}^1 (x - x_s) phi(x) dx for each row of phis (B, G), by the same
    cumulative Simpson rule as girder_amplitudes (equal intervals)."""
    dx = float(x[1] - x[0])
    c0 = cumulative_simpson(phis, dx=dx, axis=-1, initial=0.0)
    c1 = cumulative_simpson(phis * x[None, :], dx=dx, axis=-1, initial=0.0)
    return (c1[:, -1:] - c1) - x[None, :] * (c0[:, -1:] - c0)


def _moment_amplitudes_shared_shapes(sol, x, ms, bs, length, mass_kg, added_mass_heave, waterplane_area_m2):
    """Fast path of girder_moment_amplitudes_batch when all cases share the mass, breadth and mode
    shapes (in x'/L): the load is a per-case combination of B fixed shapes phi_b, so

        M_j(x_s) = L^2 sum_b coef_jb K[phi_b](x_s) - L (1 - x_s) G_mu1 b_j,

    phi = m/m0, (x - 1/2) m/m0, m/m0 W_n, b/b0, (x - 1/2) b/b0 with coefficients m0 sigma_j z_j,
    m0 sigma_j L th_j, m0 sigma_j q_nj / sqrt(M (1 + dz)), rho_w g b0 z_j, rho_w g b0 L th_j.
    Returns None when the mode shapes differ between cases (then the general path runs)."""
    from core.headon.system import mode_shape

    s = sol.system
    n = s.n_cases
    modes = [lab for lab in s.labels if lab.startswith("mode")]
    if modes and s.mode_shapes is not None:
        if not (s.mode_grid is not None and s.mode_grid.shape == x.shape and np.allclose(s.mode_grid, x)):
            return None
        if s.mode_shapes.shape[0] > 1 and not np.all(s.mode_shapes == s.mode_shapes[:1]):
            return None
    m0 = np.broadcast_to(np.asarray(mass_kg, dtype=float) * (1.0 + np.asarray(added_mass_heave, dtype=float)), (n,)) / length
    b0 = np.broadcast_to(np.asarray(waterplane_area_m2, dtype=float), (n,)) / length
    xc = x - 0.5
    phis = [ms, xc * ms]
    for lab in modes:
        k = int(lab[4:])
        w_shape = mode_shape(x, k) if s.mode_shapes is None else s.mode_shapes[0, k - 1]
        phis.append(ms * w_shape)
    phis += [bs, xc * bs]
    kern = _moment_kernels(x, np.stack(phis))  # (B, G)
    sigma = sol.sigma_j
    z = sol.coordinate_amplitudes("heave")
    th = sol.coordinate_amplitudes("pitch")
    m_norm = np.sqrt(m0 * length * np.trapezoid(ms, x))  # sqrt(M (1 + dz)) as the quadrature gives it
    lm = length[:, None]
    coef = [m0[:, None] * sigma * z, m0[:, None] * sigma * lm * th]
    for lab in modes:
        coef.append(m0[:, None] * sigma * sol.coordinate_amplitudes(lab) / m_norm[:, None])
    coef += [RHO_W * G * b0[:, None] * z, RHO_W * G * b0[:, None] * lm * th]
    coef = np.stack(coef, axis=-1) * (length**2)[:, None, None]  # (n, J, B)
    amp = coef @ kern  # (n, J, G)
    amp -= (length[:, None, None] * (1.0 - x)[None, None, :]) * (s.g_mu1[:, None] * sol.b_j)[:, :, None]
    return amp


def _sine_at(amp, w, t):
    """sum_j amp[n, j, g] sin(w[n, j] t[n, c]) -> (n, c, g)."""
    return np.einsum("njg,ncj->ncg", amp, np.sin(w[:, None, :] * t[:, :, None]))


def _refine_extremum(amp_s, w, t0, lo, hi, iters: int = 25):
    """Newton on dM/dt = 0 at one station per (case, candidate); amp_s (n, c, J), t0/lo/hi (n, c)."""
    t = t0.copy()
    w3 = w[:, None, :]
    aw, aw2 = amp_s * w3, amp_s * w3**2
    for _ in range(iters):
        arg = w3 * t[:, :, None]
        d1 = np.sum(aw * np.cos(arg), axis=-1)
        d2 = -np.sum(aw2 * np.sin(arg), axis=-1)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.where(d2 != 0.0, d1 / d2, 0.0)
        t_new = np.clip(t - step, lo, hi)
        if np.all(np.abs(t_new - t) <= 1e-13 * (1.0 + np.abs(t))):
            return t_new
        t = t_new
    return t


def peak_moment_batch(sol, contact_end_s, x_over_l, mass_shape, breadth_shape, length_m, mass_kg,
                      added_mass_heave, waterplane_area_m2, *, points_per_period: int = MOMENT_POINTS_PER_PERIOD,
                      candidates: int = 4, chunk: int = 512) -> tuple[np.ndarray, np.ndarray]:
    """Peak |M(t, x')| over the contact (0, t_end) and the stations, per case: (peak [N m], x'/L of it).

    The vectorised counterpart of :func:`envelope`'s ``peak_moment_nm`` (which samples 64 points per
    shortest period): amplitudes by :func:`girder_moment_amplitudes_batch`; a coarse grid of
    ``points_per_period`` per shortest period on every ``MOMENT_STATION_STRIDE``-th station picks the
    ``candidates`` largest local maxima in time of max_x |M|; each is refined by Newton on
    dM/dt = 0 at its station, then the best of all stations at that time is taken and refined once
    more; t = t_end is a candidate too. Cases are chunked in order of their grid length.
    Arguments broadcast over the n cases of ``sol``; shapes as in girder_moment_amplitudes_batch.
    """
    s = sol.system
    n = s.n_cases
    x = np.asarray(x_over_l, dtype=float)
    g_all = x.size

    t_end = np.broadcast_to(np.asarray(contact_end_s, dtype=float), (n,))
    mshape = np.asarray(mass_shape, dtype=float)
    bshape = np.asarray(breadth_shape, dtype=float)
    length = np.broadcast_to(np.asarray(length_m, dtype=float), (n,))
    mass = np.broadcast_to(np.asarray(mass_kg, dtype=float), (n,))
    dz = np.broadcast_to(np.asarray(added_mass_heave, dtype=float), (n,))
    awp = np.broadcast_to(np.asarray(waterplane_area_m2, dtype=float), (n,))
    w_all = sol.omega_j
    grid_len = t_end * w_all.max(axis=1)
    order = np.argsort(grid_len, kind="stable")
    out_m = np.empty(n)
    out_x = np.empty(n)
    coarse = np.unique(np.r_[np.arange(0, g_all, MOMENT_STATION_STRIDE), g_all - 1])
    for start in range(0, n, chunk):
        sl = order[start:start + chunk]
        sub = _subset_modal(sol, sl)
        amp = girder_moment_amplitudes_batch(
            sub, x, mshape[sl] if mshape.ndim == 2 else mshape, bshape[sl] if bshape.ndim == 2 else bshape,
            length[sl], mass[sl], dz[sl], awp[sl])
        w = w_all[sl]
        te = t_end[sl]
        m = len(sl)
        dt = (2.0 * np.pi / w.max(axis=1)) / points_per_period
        n_pts = int(np.clip(np.ceil(np.max(te / dt)), 4, 200000)) + 1
        t_grid = dt[:, None] * np.arange(n_pts)[None, :]  # (m, T)
        inside = t_grid < te[:, None]
        basis = np.sin(w[:, None, :] * t_grid[:, :, None])  # (m, T, J)
        mc = np.abs(np.matmul(basis, amp[:, :, coarse]))  # (m, T, Sc)
        arg_c = mc.argmax(axis=-1)
        gmax = np.where(inside, np.take_along_axis(mc, arg_c[..., None], axis=-1)[..., 0], -np.inf)
        sarg = coarse[arg_c]  # (m, T) station index of the coarse maximum
        local = np.zeros_like(inside)
        local[:, 1:-1] = (gmax[:, 1:-1] >= gmax[:, :-2]) & (gmax[:, 1:-1] >= gmax[:, 2:])
        masked = np.where(local & inside, gmax, -np.inf)
        rows = np.arange(m)
        cand = np.zeros((m, candidates), dtype=int)
        for c in range(candidates):
            k = np.argmax(masked, axis=1)
            cand[:, c] = k
            masked[rows, k] = -np.inf
        tc = dt[:, None] * cand
        st = sarg[rows[:, None], cand]  # (m, c)
        lo = np.maximum(tc - dt[:, None], 0.0)
        hi = np.minimum(tc + dt[:, None], te[:, None])
        for _ in range(2):
            amp_s = np.take_along_axis(amp, st[:, None, :], axis=2).transpose(0, 2, 1)  # (m, c, J)
            tc = _refine_extremum(amp_s, w, tc, lo, hi)
            full = np.abs(_sine_at(amp, w, tc))  # (m, c, G)
            st = full.argmax(axis=-1)
        # candidates plus the end of contact
        t_all = np.concatenate([tc, te[:, None]], axis=1)
        full = np.abs(_sine_at(amp, w, t_all))  # (m, c + 1, G)
        flat = full.reshape(m, -1).argmax(axis=1)
        out_m[sl] = full.reshape(m, -1)[rows, flat]
        out_x[sl] = x[flat % g_all]
    return out_m, out_x


def _subset_modal(sol, idx):
    """The cases ``idx`` of a ModalSolution (and its OscillatorSystem), for chunked post-processing."""
    from dataclasses import fields, replace

    s = sol.system
    sys_kw = {}
    for f in fields(s):
        v = getattr(s, f.name)
        if isinstance(v, np.ndarray) and v.ndim >= 1 and v.shape[0] == s.n_cases and f.name != "mode_grid":
            sys_kw[f.name] = v[idx]
    sub_sys = replace(s, **sys_kw)
    return replace(sol, system=sub_sys, sigma_j=sol.sigma_j[idx], omega_j=sol.omega_j[idx], a_j=sol.a_j[idx], b_j=sol.b_j[idx])
