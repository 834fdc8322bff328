"""Physical constants and unit factors (docs/theory.md §0). SI throughout.

Glossary of symbols used across ``core`` (docs/theory.md names; units in brackets):

==========  ====================================================================
L           ship length between perpendiculars [m]
M           displacement mass [kg]
Awp         waterplane area [m^2]
beta        stem angle to the horizontal (head-on); beta_n normal frame angle (3D) [rad]
alpha       half waterline entrance angle [rad]
mu          ice-hull friction coefficient [-]
dx, dz      added-mass coefficients in surge and heave [-]
R_th        pitch radius of gyration as a fraction of L/sqrt(12) [-]
R_A2        waterplane radius of gyration as a fraction of L/sqrt(12) [-]
keq         equivalent (series) bow-ice contact stiffness [N/m]
k_ice       elastic ice stiffness in series with crushing [N/m]
C1, C2      pressure-area law p = C1 A^-C2 [Pa, -]
kappa       non-dimensional ice stiffness keq/(rho_w g Awp) (eq 52) [-]
Omega       heave-stiffness frequency sqrt(rho_w g Awp / M) (eq 53) [rad/s]
lambda_     non-dimensional hull stiffness (eq 29) [-]
G_mu1/2     friction-modified force direction factors (eq 13) [-]
sigma       s^2, square of the Laplace variable [1/s^2]
x_c         contact point from the CG, L/2 [m]
xi          hull station from the CG (x' - L/2) [m]
==========  ====================================================================
"""

from __future__ import annotations

import math

RHO_W = 1025.0  # sea water density [kg/m^3]
RHO_ICE = 900.0  # ice density [kg/m^3]
G = 9.81  # gravitational acceleration [m/s^2]

# Unit factors: a value in the named unit times the factor is SI (``speed_kn * KNOT`` [m/s]).
KNOT = 1852.0 / 3600.0  # one knot [m/s]
KM_H = 1000.0 / 3600.0  # one km/h [m/s]
TONNE = 1000.0  # one tonne [kg]
KILOTONNE = 1.0e6  # one kt (1000 t) [kg]
KN = 1.0e3  # kilonewton [N]
MN = 1.0e6  # meganewton [N]
KPA = 1.0e3  # kilopascal [Pa]
MPA = 1.0e6  # megapascal [Pa]
GPA = 1.0e9  # gigapascal [Pa]
DEG = math.pi / 180.0  # one degree [rad]

# Free-free uniform beam eigenvalues beta_n L, roots of cos x cosh x = 1 (eqs 22-29).
# Computed to full precision at import time by bracketed root finding.


def _free_free_roots(n: int) -> tuple[float, ...]:
    from scipy.optimize import brentq

    roots = []
    for k in range(1, n + 1):
        # root k lies near (2k+1) pi / 2
        x0 = (2 * k + 1) * math.pi / 2
        f = lambda x: math.cos(x) * math.cosh(x) - 1.0  # noqa: E731
        roots.append(brentq(f, x0 - 0.3, x0 + 0.3, xtol=1e-14, rtol=1e-15))
    return tuple(roots)


BEAM_ROOTS = _free_free_roots(5)  # 4.730040745, 7.853204624, 10.99560784, 14.13716549, 17.27875966
MAX_BENDING_MODES = len(BEAM_ROOTS)
