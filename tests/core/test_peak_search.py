"""docs/theory.md §2-3: the peak search of core.headon.modal.find_peak against dense sampling of eq 42.

The reference is independent of the search: F_n(t) = sum_j b_j sin(omega_j t) evaluated directly
(np.sin on every point) on a grid 50 times finer than the search's, from the roots and residues of
the same batch. Tolerances follow from that grid: the first sign change brackets the end of contact
within one fine step; the true maximum lies above the best fine sample by at most
max|F''| h^2 / 8 <= sum_j |b_j| omega_j^2 h^2 / 8, and Newton's maximum is never below a sample.
"""

from __future__ import annotations

import numpy as np

from core.constants import KNOT
from core.headon.analytical import fmax_batch
from core.studies.synthesis import Range, case_batch, draw_samples
from tests.conftest import arctic

#: The synthesis mix of issue 15 (bench/bench_synthesis.py): ARCTIC, one consistent bending mode.
SYNTHESIS_RANGES = {
    "stem_angle_rad": Range(np.radians(20.0), np.radians(40.0)),
    "kappa": Range(0.1, 1.0),
    "speed_m_s": Range(2 * KNOT, 10 * KNOT),
    "geosim_scale": Range(0.5, 2.0, log=True),
}


def _dense_reference(b, w, t_stop, fine):
    """First sign change and largest sample of F_n on t_k = k h, h = 2 pi / (fine max omega), per case."""
    ends, maxima, times, steps = [], [], [], []
    for bi, wi, ts in zip(b, w, t_stop):
        h = 2.0 * np.pi / (fine * wi.max())
        t = np.arange(1, int(np.ceil(ts / h)) + 1) * h
        f = np.sin(np.outer(t, wi)) @ bi
        k = int(np.argmax(f <= 0.0))
        assert f[k] <= 0.0, "the dense grid must reach the end of contact"
        inside = f[:k]
        ends.append((t[k - 1], t[k]))
        maxima.append(inside.max())
        times.append(t[int(np.argmax(inside))])
        steps.append(h)
    return np.array(ends), np.array(maxima), np.array(times), np.array(steps)


def test_peak_search_on_the_synthesis_mix_equals_dense_sampling():
    """256 Sobol cases of the synthesis mix: contact end inside the fine bracket (plus 1e-12 relative),
    0 <= Fmax / max(samples) - 1 <= sum |b| omega^2 h^2 / (8 max) + 1e-13, time of max within two fine steps."""
    p = case_batch(arctic(), draw_samples(SYNTHESIS_RANGES, 256, seed=11))
    _, modal, peak = fmax_batch(p, mass_distribution="consistent")
    b, w = modal.b_j, modal.omega_j
    ends, f_ref, t_ref, h = _dense_reference(b, w, 1.05 * peak.contact_end_s, fine=400)
    t_end = peak.contact_end_s
    assert np.all(t_end >= ends[:, 0] * (1 - 1e-12)) and np.all(t_end <= ends[:, 1] * (1 + 1e-12))
    gap = np.sum(np.abs(b) * w * w, axis=1) * h * h / 8.0 / f_ref
    rel = peak.fmax_n / f_ref - 1.0
    assert np.all(rel >= -1e-13)
    assert np.all(rel <= gap + 1e-13)
    assert np.all(np.abs(peak.time_of_max_s - t_ref) <= 2.0 * h)


def test_few_case_direct_grid_equals_dense_sampling_and_the_batched_recurrence():
    """The direct grid of up to 8 cases (one ram request) against the same dense sampling as above,
    and against the Chebyshev-recurrence grid of a batch of the same cases (9 or more): Fmax and the
    contact end to 1e-12 relative, time of max to 1e-9 relative (flat maxima)."""
    from core.headon.modal import _DIRECT_MAX_CASES, find_peak
    from core.headon.analytical import PEAK_POINTS_PER_PERIOD

    p = case_batch(arctic(), draw_samples(SYNTHESIS_RANGES, 4 * _DIRECT_MAX_CASES, seed=5))
    _, modal, batched = fmax_batch(p, mass_distribution="consistent")  # 32 cases: the recurrence
    ends, f_ref, _, h = _dense_reference(modal.b_j, modal.omega_j, 1.05 * batched.contact_end_s, fine=400)
    for s in range(0, 4 * _DIRECT_MAX_CASES, _DIRECT_MAX_CASES):
        sl = slice(s, s + _DIRECT_MAX_CASES)
        few = find_peak(_subset(modal, sl), points_per_period=PEAK_POINTS_PER_PERIOD)
        np.testing.assert_allclose(few.fmax_n, batched.fmax_n[sl], rtol=1e-12)
        np.testing.assert_allclose(few.contact_end_s, batched.contact_end_s[sl], rtol=1e-12)
        np.testing.assert_allclose(few.time_of_max_s, batched.time_of_max_s[sl], rtol=1e-9)
        assert np.all(few.contact_end_s >= ends[sl, 0] * (1 - 1e-12))
        assert np.all(few.contact_end_s <= ends[sl, 1] * (1 + 1e-12))
        assert np.all(few.fmax_n / f_ref[sl] - 1.0 >= -1e-13)


def _subset(modal, sl):
    """The ModalSolution of some cases of a batch (the peak search reads b_j and omega_j only)."""
    import dataclasses

    return dataclasses.replace(modal, b_j=modal.b_j[sl], omega_j=modal.omega_j[sl])
