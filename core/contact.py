"""Bow-ice contact of a wedge bow on a square ice edge (docs/theory.md §1; report eqs 5-13, 38, 52-53, 64-65).

All functions are pure and accept floats or numpy arrays (broadcasting). SI units: angles [rad],
lengths [m], pressures [Pa], forces [N], stiffnesses [N/m].
"""

from __future__ import annotations

import numpy as np

from core.constants import G, RHO_W


def normal_factor(alpha_rad, beta_rad):
    """N = sqrt(tan^2 alpha + sin^2 beta) [-] (eq 7)."""
    return np.sqrt(np.tan(alpha_rad) ** 2 + np.sin(beta_rad) ** 2)


def contact_area_one_side_m2(crush_depth_m, alpha_rad, beta_rad):
    """Nominal contact area of one side of the wedge, A = u_cr^2 N / (2 sin^2 beta cos beta) [m^2] (eq 7)."""
    n = normal_factor(alpha_rad, beta_rad)
    return crush_depth_m**2 * n / (2.0 * np.sin(beta_rad) ** 2 * np.cos(beta_rad))


def friction_factors(beta_rad, friction):
    """Force direction factors with friction (eq 13).

    G_mu1 = cos beta - mu sin beta (vertical), G_mu2 = sin beta + mu cos beta (longitudinal);
    F_z = G_mu1 F_n, F_x = -G_mu2 F_n. Returns (G_mu1, G_mu2) [-].
    """
    g_mu1 = np.cos(beta_rad) - friction * np.sin(beta_rad)
    g_mu2 = np.sin(beta_rad) + friction * np.cos(beta_rad)
    return g_mu1, g_mu2


def crushing_g1(alpha_rad, beta_rad):
    """Geometry factor of the linear crushing law, G1 = sqrt(2) tan alpha / (sin beta sqrt(cos beta) sqrt(N)) [m] (eq 11).

    With p = C1 A^-0.5, the normal force is F_n = C1 G1 u_cr.
    """
    n = normal_factor(alpha_rad, beta_rad)
    return np.sqrt(2.0) * np.tan(alpha_rad) / (np.sin(beta_rad) * np.sqrt(np.cos(beta_rad)) * np.sqrt(n))


def equivalent_stiffness_n_m(c1_pa, alpha_rad, beta_rad, elastic_stiffness_n_m):
    """Series stiffness of crushing (C2 = 0.5) and elastic ice, 1/keq = 1/(C1 G1) + 1/k_ice [N/m] (eqs 5, 38)."""
    k_crush = c1_pa * crushing_g1(alpha_rad, beta_rad)
    return 1.0 / (1.0 / k_crush + 1.0 / elastic_stiffness_n_m)


def heave_stiffness_n_m(waterplane_area_m2):
    """Hydrostatic heave stiffness rho_w g Awp [N/m] (eqs 16, 52); Awp [m^2]."""
    return RHO_W * G * waterplane_area_m2


def kappa_from_keq(keq_n_m, waterplane_area_m2):
    """Non-dimensional ice stiffness kappa = keq / (rho_w g Awp) [-] (eq 52); keq [N/m], Awp [m^2]."""
    return keq_n_m / heave_stiffness_n_m(waterplane_area_m2)


def keq_from_kappa(kappa, waterplane_area_m2):
    """Inverse of eq 52: keq = kappa rho_w g Awp [N/m]."""
    return kappa * heave_stiffness_n_m(waterplane_area_m2)


def omega_heave_rad_s(mass_kg, waterplane_area_m2):
    """Omega = sqrt(rho_w g Awp / M) [rad/s] (eq 53), M the displacement mass without added mass."""
    return np.sqrt(heave_stiffness_n_m(waterplane_area_m2) / mass_kg)


def crushing_coefficient(c1_pa, c2, alpha_rad, beta_rad):
    """Coefficient a of the power-law crushing force F_n = a u_cr^(2(1-C2)) (eq 65).

    a = C1 (2 tan alpha / N) (N / (2 sin^2 beta cos beta))^(1-C2)  [N / m^(2(1-C2))],
    from p = C1 A^-C2 (eq 64) acting on both sides of the wedge (eqs 7, 9).
    """
    n = normal_factor(alpha_rad, beta_rad)
    return c1_pa * (2.0 * np.tan(alpha_rad) / n) * (n / (2.0 * np.sin(beta_rad) ** 2 * np.cos(beta_rad))) ** (1.0 - c2)


def crushing_force_n(crush_depth_m, c1_pa, c2, alpha_rad, beta_rad):
    """Normal crushing force F_n = p(A) A 2 tan alpha / N = a u_cr^(2(1-C2)) [N] (eqs 9, 64, 65)."""
    u = np.maximum(crush_depth_m, 0.0)
    return crushing_coefficient(c1_pa, c2, alpha_rad, beta_rad) * u ** (2.0 * (1.0 - c2))
