"""core/headon/modes.py: Simpson weights and the mass-consistent bending modes (docs/theory.md §3, eqs 22-30).

References are independent of the module: the Simpson rule is checked on polynomials whose
integrals are known exactly; the consistent modes against a Gram-Schmidt done here as a Cholesky
factorisation of the Gram matrix of {1, x, W_1..W_n} (W_n of eqs 22-27 written out), computed by
64-point Gauss-Legendre quadrature (exact to rounding for these smooth functions) instead of the
module's Simpson sums. Tolerances are stated per assertion.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from core.headon.modes import (
    consistent_mode_shapes,
    simpson_weights,
    uniform_mode_shape,
)


def _roots():
    out = []
    for x0 in (4.73, 7.85, 11.0, 14.14, 17.28):
        x = x0
        for _ in range(60):
            x -= (math.cos(x) * math.cosh(x) - 1) / (-math.sin(x) * math.cosh(x) + math.cos(x) * math.sinh(x))
        out.append(x)
    return out


ROOTS = _roots()


def beam_mode(n, x):
    """W_n(x') of the free-free uniform beam (eqs 22-27), written out."""
    bl = ROOTS[n - 1]
    s_n = (math.cosh(bl) - math.cos(bl)) / (math.sinh(bl) - math.sin(bl))
    x = bl * np.asarray(x, dtype=float)
    return np.cos(x) + np.cosh(x) - s_n * (np.sin(x) + np.sinh(x))


def p2_mass(c, x):
    u = 2 * np.asarray(x, dtype=float) - 1
    return 1 + c * 0.5 * (3 * u**2 - 1)


def reference_modes(mass, n_modes, x_eval):
    """Mass-orthonormal modes: Gram-Schmidt of {1, x - 1/2, W_1..W_n} under int_0^1 m f g dx,
    as L^-1 F with G = L L^T (Cholesky, positive diagonal = Gram-Schmidt's sign convention)."""
    t, wt = np.polynomial.legendre.leggauss(64)
    xq, wq = 0.5 * (t + 1), 0.5 * wt

    def funcs(x):
        return np.stack([np.ones_like(x), x - 0.5] + [beam_mode(n, x) for n in range(1, n_modes + 1)])

    fq = funcs(xq)
    gram = (fq * wq * mass(xq)) @ fq.T
    chol = np.linalg.cholesky(gram)
    return np.linalg.solve(chol, funcs(np.asarray(x_eval, dtype=float)))[2:]


@pytest.mark.parametrize("n", [3, 5, 11, 201])
def test_simpson_weights_integrate_cubics_exactly(n):
    """Composite Simpson is exact for cubics: int_0^1 x^k dx = 1/(k+1), k = 0..3 (1e-14)."""
    x = np.linspace(0.0, 1.0, n)
    w = simpson_weights(n)
    for k in range(4):
        assert abs(np.sum(w * x**k) - 1.0 / (k + 1)) < 1e-14


def test_simpson_weights_on_3_points_are_1_4_1_over_6():
    x = np.linspace(0.0, 1.0, 3)
    w = simpson_weights(3)
    np.testing.assert_allclose(w, np.array([1.0, 4.0, 1.0]) / 6.0, rtol=1e-15)
    assert abs(np.sum(w * x**4) - 0.2) > 1e-3  # a quartic is not integrated exactly: the test has teeth


def test_simpson_weights_on_an_even_count_refused():
    with pytest.raises(ValueError):
        simpson_weights(4)


@pytest.mark.parametrize("c, n_modes", [(0.0, 2), (-0.78, 3), (1.1, 2)])
def test_consistent_modes_equal_an_independent_gram_schmidt(c, n_modes):
    """docs/theory.md §3: the consistent modes are W_n Gram-Schmidt-orthonormalised under the mass
    m/m0 = 1 + c P2 against rigid heave, pitch and the lower modes. Against the Gauss-Legendre/Cholesky
    reference on a 401-point grid: 1e-7 absolute (|W| <= 2; observed <= 4e-8, from Simpson on this grid)."""
    x = np.linspace(0.0, 1.0, 401)
    got = consistent_mode_shapes(x, p2_mass(c, x), n_modes)
    assert got.shape == (1, n_modes, x.size)
    want = reference_modes(lambda xx: p2_mass(c, xx), n_modes, x)
    assert np.max(np.abs(got[0] - want)) < 1e-7


def test_consistent_modes_of_the_uniform_mass_are_the_reports():
    """c = 0 (uniform mass): the uniform-beam shapes are already mass-orthonormal, so unchanged (1e-7)."""
    x = np.linspace(0.0, 1.0, 401)
    got = consistent_mode_shapes(x, np.ones_like(x), 3)
    for n in (1, 2, 3):
        assert np.max(np.abs(got[0, n - 1] - uniform_mode_shape(x, n))) < 1e-7


def test_a_p2_mass_changes_the_first_mode_by_more_than_the_tolerance():
    """c = 1.1: the first consistent mode differs from the uniform one by > 1e-2 (so the 1e-7 checks have teeth)."""
    x = np.linspace(0.0, 1.0, 401)
    assert np.max(np.abs(consistent_mode_shapes(x, p2_mass(1.1, x), 1)[0, 0] - uniform_mode_shape(x, 1))) > 1e-2


def test_consistent_modes_of_a_batch_are_each_cases_modes():
    """mass_shape (n_cases, G): case i is the single-shape result for shape i (1e-13)."""
    x = np.linspace(0.0, 1.0, 101)
    shapes = np.stack([p2_mass(-0.5, x), p2_mass(0.9, x)])
    batch = consistent_mode_shapes(x, shapes, 2)
    assert batch.shape == (2, 2, x.size)
    for i in range(2):
        np.testing.assert_allclose(batch[i], consistent_mode_shapes(x, shapes[i], 2)[0], rtol=0, atol=1e-13)
    assert np.max(np.abs(batch[0] - batch[1])) > 1e-2


def test_consistent_modes_of_an_asymmetric_mass_equal_an_independent_gram_schmidt():
    """A tabulated-style mass m/m0 = 0.5 + x' (heavier forward): the pitch function x - 1/2 is no longer
    orthogonal to heave under this mass, so the rigid basis itself needs the Gram-Schmidt step. Against
    the Gauss-Legendre/Cholesky reference on 401 points: 1e-7 absolute."""
    x = np.linspace(0.0, 1.0, 401)
    got = consistent_mode_shapes(x, 0.5 + x, 3)
    want = reference_modes(lambda xx: 0.5 + xx, 3, x)
    assert np.max(np.abs(got[0] - want)) < 1e-7


def test_consistent_modes_scale_with_the_mass_as_one_over_its_square_root():
    """Orthonormal under int m w^2 = 1: doubling the mass (mean 2 instead of 1, m/m0 = 1 + 2 x') divides every
    mode by sqrt(2) (Gauss-Legendre/Cholesky reference with the same mass, 1e-7 absolute)."""
    x = np.linspace(0.0, 1.0, 401)
    got = consistent_mode_shapes(x, 1.0 + 2.0 * x, 3)
    want = reference_modes(lambda xx: 1.0 + 2.0 * xx, 3, x)
    assert np.max(np.abs(got[0] - want)) < 1e-7
    np.testing.assert_allclose(got[0] * np.sqrt(2.0), consistent_mode_shapes(x, 0.5 + x, 3)[0], rtol=0, atol=1e-12)
