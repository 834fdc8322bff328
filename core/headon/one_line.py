"""The one-line formula for the maximum bow force (docs/theory.md §4; report eq 61).

"Rule" in this code base means IACS UR I2 only (core.rules); eq 61 is "the one-line formula".
"""

from __future__ import annotations

import numpy as np

from core.constants import G, RHO_W

#: The report's stated validity range of eq 61 (section 3.5): stem angle and kappa.
STEM_ANGLE_RANGE_DEG = (20.0, 40.0)
KAPPA_RANGE = (0.1, 1.0)


def one_line_fmax_n(kappa, stem_angle_rad, mass_kg, waterplane_area_m2, speed_m_s):
    """F_n,max = 0.766 kappa^0.4 sin^0.2(beta) sqrt(M rho_w g Awp) v [N] (eq 61, the one-line formula).

    kappa the non-dimensional ice stiffness [-] (eq 52), beta the stem angle [rad], M the displacement
    mass [kg], Awp [m^2], v the ram speed [m/s]. Stated (not verified) to be
    within +-4 % of the exact solution for infinite ice, C2 = 0.5, 20 <= beta <= 40 deg, 0.1 <= kappa <= 1.
    """
    return 0.766 * kappa**0.4 * np.sin(stem_angle_rad) ** 0.2 * np.sqrt(mass_kg * RHO_W * G * waterplane_area_m2) * speed_m_s


def in_validity_range(kappa, stem_angle_rad, *, infinite_ice: bool, linear_crushing: bool):
    """Whether a case lies in the stated validity range of eq 61 (section 3.5 of the report): kappa [-], beta [rad]."""
    beta_deg = np.degrees(stem_angle_rad)
    ok = (beta_deg >= STEM_ANGLE_RANGE_DEG[0] - 1e-9) & (beta_deg <= STEM_ANGLE_RANGE_DEG[1] + 1e-9)
    ok &= (kappa >= KAPPA_RANGE[0]) & (kappa <= KAPPA_RANGE[1])
    return ok & bool(infinite_ice) & bool(linear_crushing)
