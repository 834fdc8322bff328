"""Hull bending mode shapes (docs/theory.md §2, eqs 22-29) and their mass-consistent variant.

The report uses the free-free modes of a uniform beam, W_n(x') = cos(b x') + cosh(b x') - s_n (sin(b x') + sinh(b x')),
normalised so that int_0^1 W_n^2 d(x'/L) = 1 and |W_n| = 2 at both ends. With a non-uniform mass
distribution these shapes are no longer orthogonal to rigid heave and pitch, and the hull girder
shear and moment do not vanish at the stern (docs/theory.md §3). For the "consistent" and tabulated
distributions the product therefore Gram-Schmidt-orthogonalises the uniform-beam shapes, in the
mass-weighted inner product, against rigid heave, rigid pitch and the lower modes, and renormalises
them to unit modal mass. The frequencies omega_n stay those of eq 29 (a Ritz-type choice, stated in
the report page). For the uniform distribution the shapes are the report's unchanged.
"""

from __future__ import annotations

import numpy as np

from core.constants import BEAM_ROOTS


def uniform_mode_shape(x_over_l, mode: int):
    """W_n(x'/L) of the free-free uniform beam, |W_n| = 2 at both ends (eqs 22-27) [-]."""
    bl = BEAM_ROOTS[mode - 1]
    x = bl * np.asarray(x_over_l, dtype=float)
    s_n = (np.cosh(bl) - np.cos(bl)) / (np.sinh(bl) - np.sin(bl))
    return np.cos(x) + np.cosh(x) - s_n * (np.sin(x) + np.sinh(x))


def simpson_weights(n: int) -> np.ndarray:
    """Composite Simpson weights on a uniform grid of n (odd) points over [0, 1]."""
    if n % 2 == 0:
        raise ValueError("Simpson needs an odd number of points")
    w = np.ones(n)
    w[1:-1:2] = 4.0
    w[2:-1:2] = 2.0
    return w / (3.0 * (n - 1))


def consistent_mode_shapes(x_over_l: np.ndarray, mass_shape: np.ndarray, n_modes: int) -> np.ndarray:
    """Mode shapes [-] orthogonal to rigid heave and pitch under the mass ``mass_shape`` = m(x)/m0 [-] (eqs 22-30 generalised).

    ``mass_shape`` has shape (n_grid,) or (n_cases, n_grid); returns (n_cases, n_modes, n_grid),
    normalised to int_0^1 (m/m0) w^2 dx = 1 (unit modal mass after division by sqrt(M (1 + dz))).
    """
    ms = np.atleast_2d(np.asarray(mass_shape, dtype=float))
    wq = simpson_weights(x_over_l.size)[None, :] * ms  # (N, G) mass-weighted quadrature

    def dot(a, b):
        return np.sum(wq * a * b, axis=-1)

    basis = []
    for f in (np.ones_like(x_over_l), x_over_l - 0.5):
        v = np.broadcast_to(f, ms.shape).copy()
        for u in basis:
            v -= dot(v, u)[:, None] * u
        basis.append(v / np.sqrt(dot(v, v))[:, None])
    out = np.empty((ms.shape[0], n_modes, x_over_l.size))
    for n in range(1, n_modes + 1):
        v = np.broadcast_to(uniform_mode_shape(x_over_l, n), ms.shape).copy()
        for u in basis:
            v -= dot(v, u)[:, None] * u
        v /= np.sqrt(dot(v, v))[:, None]
        basis.append(v)
        out[:, n - 1, :] = v
    return out
