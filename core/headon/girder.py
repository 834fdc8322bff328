"""Hull girder vertical shear force and bending moment during the ram (THEORY.md section 3; eqs 43-49).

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
    0.775..1.342 where the P2 family would turn negative (THEORY section 3).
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
    """Build the mass [kg/m] and breadth [m] distribution of ``kind`` ("uniform", "consistent", "tabulated"; THEORY section 3).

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


def envelope(amps: GirderAmplitudes, omega_j: np.ndarray, t_s: np.ndarray) -> GirderEnvelope:
    """Shear [N] and moment [N m] envelopes (eqs 43-49) over the times ``t_s`` [s] (the contact period on a fine grid)."""
    basis = np.sin(np.outer(t_s, omega_j))  # (m, J)
    q = basis @ amps.shear
    mo = basis @ amps.moment
    q_abs = np.abs(q)
    m_abs = np.abs(mo)
    k = int(np.argmax(m_abs.max(axis=0)))
    return GirderEnvelope(
        x_over_l=amps.x_over_l,
        shear_max=q.max(axis=0), shear_min=q.min(axis=0),
        moment_max=mo.max(axis=0), moment_min=mo.min(axis=0),
        stern_shear_residual_n=float(q_abs[:, 0].max()),
        stern_moment_residual_nm=float(m_abs[:, 0].max()),
        peak_shear_n=float(q_abs.max()),
        peak_moment_nm=float(m_abs.max()),
        x_over_l_of_peak_moment=float(amps.x_over_l[k]),
    )
