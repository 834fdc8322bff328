"""Energy method for a power-law crushing pressure and the C2 correction (docs/theory.md §5; eqs 64-70).

The ship's kinetic energy normal to the stem, T_n = 1/2 M (1 + dx) (v sin beta)^2 (eq 66), is spent
crushing the ice, F_n = a u^(2(1-C2)) (eq 65). Then (eqs 67-69)

    u_max = ((3 - 2 C2) T_n / a)^(1/(3 - 2 C2)),   F_max = a u_max^(2 - 2 C2),

and the correction factor of eq 70 is r(C2) = F_max(C2) / F_max(C2 = 0.5) for the same C1 and T_n.
"""

from __future__ import annotations

import numpy as np

from core.contact import crushing_coefficient

__all__ = ["normal_kinetic_energy_j", "max_crush_depth_m", "energy_fmax_n", "c2_correction_factor"]


def normal_kinetic_energy_j(mass_kg, added_mass_surge, speed_m_s, stem_angle_rad):
    """T_n = 1/2 M (1 + dx) (v sin beta)^2 [J] (eq 66)."""
    return 0.5 * mass_kg * (1.0 + added_mass_surge) * (speed_m_s * np.sin(stem_angle_rad)) ** 2


def max_crush_depth_m(c1_pa, c2, alpha_rad, beta_rad, kinetic_energy_j):
    """Energy-method maximum crushing depth u_max = ((3 - 2 C2) T_n / a)^(1/(3 - 2 C2)) [m] (eqs 65, 67-68).

    c1_pa C1 [Pa], c2 C2 [-], alpha_rad / beta_rad waterline and stem angles [rad], kinetic_energy_j T_n [J].
    """
    a = crushing_coefficient(c1_pa, c2, alpha_rad, beta_rad)
    e = 3.0 - 2.0 * c2
    return (e * kinetic_energy_j / a) ** (1.0 / e)  # eq 68


def energy_fmax_n(c1_pa, c2, alpha_rad, beta_rad, kinetic_energy_j):
    """Energy-method maximum normal force F_max = a u_max^(2-2C2) [N] (eqs 65, 67-69).

    Arguments as :func:`max_crush_depth_m` (C1 [Pa], C2 [-], angles [rad], T_n [J]).
    """
    a = crushing_coefficient(c1_pa, c2, alpha_rad, beta_rad)
    u_max = max_crush_depth_m(c1_pa, c2, alpha_rad, beta_rad, kinetic_energy_j)  # eq 68
    return a * u_max ** (2.0 - 2.0 * c2)  # eq 69


def c2_correction_factor(c1_pa, c2, alpha_rad, beta_rad, kinetic_energy_j):
    """r(C2) = F_max(C2) / F_max(C2 = 0.5), same C1 [Pa] and T_n [J]; angles [rad] (eq 70) [-]."""
    return energy_fmax_n(c1_pa, c2, alpha_rad, beta_rad, kinetic_energy_j) / energy_fmax_n(
        c1_pa, 0.5, alpha_rad, beta_rad, kinetic_energy_j
    )
