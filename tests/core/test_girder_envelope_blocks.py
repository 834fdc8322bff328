"""core.headon.girder.envelope against a direct evaluation of eqs 43-49's sine series on the whole
time grid (every time and station at once, written here), for grids that do and do not fill the
last block: max/min at 1e-12 relative, the peaks, the stern residuals and the peak station exactly."""

from __future__ import annotations

import numpy as np
import pytest

from core.headon.girder import ENVELOPE_BLOCK, GirderAmplitudes, envelope


@pytest.mark.parametrize("n_times", [1, ENVELOPE_BLOCK - 1, ENVELOPE_BLOCK, 3 * ENVELOPE_BLOCK + 5, 848])
def test_blocked_envelope_equals_the_direct_sine_series_on_the_whole_grid(n_times):
    rng = np.random.default_rng(n_times)
    j, n = 4, 37
    x = np.linspace(0.0, 1.0, n)
    amps = GirderAmplitudes(x, rng.normal(size=(j, n)) * 1e6, rng.normal(size=(j, n)) * 1e8)
    omega = rng.uniform(0.2, 6.0, size=j)
    t = np.linspace(0.0, 16.0, n_times)
    q = np.array([[sum(amps.shear[i, s] * np.sin(omega[i] * tk) for i in range(j)) for s in range(n)] for tk in t])
    m = np.array([[sum(amps.moment[i, s] * np.sin(omega[i] * tk) for i in range(j)) for s in range(n)] for tk in t])
    env = envelope(amps, omega, t)
    scale_q, scale_m = np.abs(q).max(), np.abs(m).max()
    np.testing.assert_allclose(env.shear_max, q.max(axis=0), rtol=0, atol=1e-12 * scale_q)
    np.testing.assert_allclose(env.shear_min, q.min(axis=0), rtol=0, atol=1e-12 * scale_q)
    np.testing.assert_allclose(env.moment_max, m.max(axis=0), rtol=0, atol=1e-12 * scale_m)
    np.testing.assert_allclose(env.moment_min, m.min(axis=0), rtol=0, atol=1e-12 * scale_m)
    assert env.peak_shear_n == pytest.approx(scale_q, rel=1e-12)
    assert env.peak_moment_nm == pytest.approx(scale_m, rel=1e-12)
    assert env.stern_shear_residual_n == pytest.approx(np.abs(q[:, 0]).max(), rel=1e-12)
    assert env.stern_moment_residual_nm == pytest.approx(np.abs(m[:, 0]).max(), rel=1e-12)
    assert env.x_over_l_of_peak_moment == x[np.argmax(np.abs(m).max(axis=0))]
