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
