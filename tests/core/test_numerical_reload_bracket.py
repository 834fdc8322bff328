"""core.headon.numerical.adaptive._first_crossing when the batched dense output (that finds the first
sample above the reload level) and the scalar one (that brentq refines with) differ by rounding.

Found by the API fuzz run: a 10 m, 2.5 t ship with C2 = 0.0025 answered 500 (brentq: f(a) and f(b)
must have different signs) because delta at the first sample above D was 1e-17 m below D when
evaluated alone. The crossing is then that sample (to rounding), and a bracket whose low end is
already above D puts the crossing there.
"""

from __future__ import annotations

import numpy as np
import pytest

from core.headon.numerical.adaptive import RELOAD_SAMPLES_PER_STEP, _first_crossing

LEVEL = 0.08


class _Sol:
    """Dense output of one state (delta = q0) rising linearly through LEVEL at t = 0.5; the scalar
    evaluation is shifted by ``scalar_shift`` against the batched one (rounding)."""

    t = np.array([0.0, 1.0])

    def __init__(self, scalar_shift: float, slope: float = 1e-3):
        self.shift, self.slope = scalar_shift, slope

    def sol(self, t):
        q = LEVEL + self.slope * (np.asarray(t, dtype=float) - 0.5)
        if np.ndim(t) == 0:
            q = q + self.shift
        return np.atleast_1d(q)[None, ...] if np.ndim(t) else np.array([q])


def _crossing(shift: float, slope: float = 1e-3):
    return _first_crossing(_Sol(shift, slope), np.array([1.0]), 1, 0.0, LEVEL)


def test_crossing_is_refined_by_brentq_when_both_evaluations_agree():
    assert _crossing(0.0) == pytest.approx(0.5, abs=1e-12)


def test_first_sample_just_above_in_batch_but_not_alone_is_the_crossing():
    # batched: first sample above the level is t = 0.5 + 1/16 ... scalar: every value 1 m below (an extreme shift)
    step = 1.0 / RELOAD_SAMPLES_PER_STEP
    t = _crossing(-1.0)
    first_above = step * (np.floor(0.5 / step) + 1)
    assert t == pytest.approx(first_above, abs=1e-15)


def test_low_end_already_above_alone_puts_the_crossing_at_the_low_end():
    step = 1.0 / RELOAD_SAMPLES_PER_STEP
    t = _crossing(+1.0)
    assert t == pytest.approx(step * np.floor(0.5 / step), abs=1e-15)


def test_segment_starting_above_the_level_alone_has_no_crossing_after_its_start():
    # every batched sample is above a lower level, so the bracket's low end is the segment start t0,
    # where delta alone is above it too
    assert _first_crossing(_Sol(+1.0), np.array([1.0]), 1, 0.0, LEVEL - 0.1) is None
