"""core/headon/modal.py on adversarial inputs: the peak search's candidate filter, a case without contact in a
batch, the chunked root finder's options and the end of contact from the rising flank.

References (none calls the code under test):
- F_n(t) = sum_j b_j sin(omega_j t) sampled every 1/400 of the shortest period with np.sin up to its first
  sample <= 0, the first zero refined by scipy's brentq; every local maximum of the samples refined by brentq
  on dF_n/dt between its neighbours, the largest of them (two near-equal humps: no sample decides);
- the search grid t_k = k dt, dt = 2 pi / (omega_max points_per_period), written here to state the premises;
- for the roots, the same find_roots call on each chunk alone (a chunked call is its chunks' calls).

Inputs are synthetic (b_j > 0 unless stated, as eq 42's b_j; the peak search reads b_j and omega_j only).
Tolerances per test.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.optimize import brentq

from core.headon import modal
from core.headon.modal import (
    _end_of_contact,
    find_peak,
    find_roots,
    solve_modal,
)
from core.headon.system import build_system
from tests.conftest import arctic
from tests.core.test_modal_independent import check_peaks, synthetic

BRENT = {"xtol": 1e-300, "rtol": 1e-15, "maxiter": 500}


def force(b, w, t):
    """F_n(t) = sum_j b_j sin(omega_j t), one case, times of any shape."""
    return np.sin(np.asarray(t, dtype=float)[..., None] * w) @ b


def force_rate(b, w, t):
    return np.cos(np.asarray(t, dtype=float)[..., None] * w) @ (b * w)


def end_reference(b, w):
    """The first zero of F_n after t = 0: samples every T_min / 400 until F_n <= 0, then brentq."""
    h = 2.0 * np.pi / w.max() / 400.0
    t = np.arange(1, 400_001) * h
    f = force(b, w, t)
    k = int(np.argmax(f <= 0.0))
    assert k > 0 and f[k] <= 0.0
    return brentq(lambda x: force(b, w, x), t[k - 1], t[k], **BRENT)


def peak_reference(b, w, t_end):
    """max F_n on (0, t_end): every local maximum of the samples (T_min / 400) refined by brentq on F', the largest."""
    h = 2.0 * np.pi / w.max() / 400.0
    t = np.arange(1, int(t_end / h) + 1) * h
    f = force(b, w, t)
    best = (-np.inf, np.nan)
    for k in np.flatnonzero((f[1:-1] >= f[:-2]) & (f[1:-1] >= f[2:])) + 1:
        tm = brentq(lambda x: force_rate(b, w, x), t[k - 1], t[k + 1], **BRENT)
        best = max(best, (float(force(b, w, tm)), tm))
    return best


def grid(b, w, ppp, t_end):
    """The search grid's times k dt (k = 0 .. up to t_end) and F_n on them, dt = 2 pi / (omega_max ppp)."""
    dt = 2.0 * np.pi / w.max() / ppp
    k = np.arange(int(t_end / dt) + 1)
    return k, dt, force(b, w, k * dt)


def check_against_reference(pk, b, w):
    """check_peaks of test_modal_independent with this module's references (every sampled local maximum refined)."""
    check_peaks(pk, b, w, references=(end_reference, peak_reference))


# ----------------------------------------------------------------------------------------------
# the candidate filter: only grid local maxima compete, and no true maximum is dropped


SHARP_AND_FLAT = (np.array([1.0, 0.235, 0.418]), np.array([1.0, 5.214, 3.536]))


@pytest.mark.parametrize("copies", [1, 10], ids=["direct grid", "recurrence"])
def test_a_sharp_early_hump_beats_a_flat_one_with_five_higher_grid_values(copies):
    """F_n = sin t + 0.235 sin 5.214 t + 0.418 sin 3.536 t (default grid, 12 points per shortest period): the
    highest maximum (1.02069 at 4.49 dt) is a sharp early hump whose grid local maximum (1.00805 at 5 dt) is
    below five grid values of a later, flat hump (up to 1.01938, 1.01734, 1.01712 at 23, 18 and 22 dt), but
    it is one of the three largest grid *local maxima*. The search must take its candidates among the local
    maxima, not among all grid values (the three largest grid values lie on the flat hump): Fmax (1e-14),
    its time (1e-12) and the contact end (2e-14) equal the dense references."""
    b1, w1 = SHARP_AND_FLAT
    te = end_reference(b1, w1)
    _fm, tm = peak_reference(b1, w1, te)
    k, dt, g = grid(b1, w1, 12, te)
    inside = (k >= 1) & (k * dt < te)
    local_max = k[1:-1][inside[1:-1] & (g[1:-1] >= g[:-2]) & (g[1:-1] >= g[2:])]
    ka = local_max[np.argmin(np.abs(local_max * dt - tm))]  # the grid local maximum of the winning hump
    above = k[inside & (g > g[ka])]
    assert above.size >= 5 and np.all(above - ka > 10)  # premise: five grid values of a later hump are higher
    assert np.count_nonzero(g[local_max] > g[ka]) <= 2  # premise: among the three largest grid local maxima
    b, w = np.tile(b1, (copies, 1)), np.tile(w1, (copies, 1))
    check_against_reference(find_peak(synthetic(b, w)), b, w)


@pytest.mark.parametrize("copies", [1, 10], ids=["direct grid", "recurrence"])
def test_a_peak_at_the_first_grid_point_is_refined(copies):
    """F_n = sin t + 0.5 sin 17 t on 5 points per shortest period: a short contact (its end 2.6 dt) whose
    maximum lies at 1.34 dt, so the largest grid value is at the first grid point k = 1 (the grid start
    k = 0, F = 0, is not a candidate): that point must be refined. Fmax (1e-14), time (1e-12) and contact
    end (2e-14) equal the dense references."""
    b1, w1 = np.array([1.0, 0.5]), np.array([1.0, 17.0])
    te = end_reference(b1, w1)
    _fm, tm = peak_reference(b1, w1, te)
    _k, dt, g = grid(b1, w1, 5, te)
    assert 1.0 < tm / dt < 1.5 and int(np.argmax(g)) == 1  # premise
    b, w = np.tile(b1, (copies, 1)), np.tile(w1, (copies, 1))
    check_against_reference(find_peak(synthetic(b, w), points_per_period=5), b, w)


def test_the_number_of_candidates_is_the_number_refined():
    """F_n = sin wt + 0.002 sin 2wt + 0.2 sin 3wt (w = 100 rad/s, 5 points per shortest period): the left hump
    is the higher (0.87282 > 0.86904) but its best grid value is the lower. With candidates = 1 only the
    largest grid maximum is refined: Fmax is the right hump's maximum (brentq on dF_n/dt beside the largest
    grid value, 1e-14), not the global one; with candidates = 2 both are refined and Fmax is the global
    maximum (1e-14, time 1e-12)."""
    b1, w1 = np.array([1.0, 0.002, 0.2]), 100.0 * np.array([1.0, 2.0, 3.0])
    te = end_reference(b1, w1)
    fm, tm = peak_reference(b1, w1, te)
    k, dt, g = grid(b1, w1, 5, te)
    kb = int(np.argmax(np.where(k * dt < te, g, -np.inf)))
    t_right = brentq(lambda x: force_rate(b1, w1, x), (kb - 1) * dt, (kb + 1) * dt, **BRENT)
    f_right = float(force(b1, w1, t_right))
    assert tm < np.pi / 200 < kb * dt and f_right < fm * (1 - 1e-3)  # premise: the grid's best is the lower hump
    one = find_peak(synthetic(b1, w1), points_per_period=5, candidates=1)
    two = find_peak(synthetic(b1, w1), points_per_period=5, candidates=2)
    assert one.fmax_n[0] == pytest.approx(f_right, rel=1e-14)
    assert one.time_of_max_s[0] == pytest.approx(t_right, rel=1e-12)
    assert two.fmax_n[0] == pytest.approx(fm, rel=1e-14)
    assert two.time_of_max_s[0] == pytest.approx(tm, rel=1e-12)


# ----------------------------------------------------------------------------------------------
# a case without contact in a batch


NORMAL = [(np.array([1.0, 0.2, 0.05]), np.array([1.0, 3.0, 7.0])), (np.array([2.0, 0.1, 0.3]), np.array([1.0, 3.0, 7.0]))]
NO_CONTACT = (np.array([1.0, 0.2, -0.5]), np.array([1.0, 3.0, 7.0]))  # dF_n/dt (0) = sum b_j omega_j = -1.9 < 0


@pytest.mark.parametrize("position", ["middle", "last"])
@pytest.mark.parametrize("copies", [1, 4], ids=["direct grid", "recurrence"])
def test_a_case_without_contact_gives_zero_and_leaves_the_others_alone(copies, position):
    """A synthetic case with one negative b_j and dF_n/dt (0) = sum_j b_j omega_j < 0 (F_n < 0 right after t = 0:
    the first contact interval is empty, its end within the first grid step) in a batch with two normal
    cases, in the middle or last: its Fmax, time of max and contact end are exactly 0 (F_n(0) = 0, no
    contact), and the normal cases' answers equal the dense references (1e-14, 1e-12, 2e-14), as alone."""
    order = [NORMAL[0], NO_CONTACT, NORMAL[1]] if position == "middle" else [NORMAL[0], NORMAL[1], NO_CONTACT]
    b = np.tile(np.array([o[0] for o in order]), (copies, 1))
    w = np.tile(np.array([o[1] for o in order]), (copies, 1))
    zero = np.array([o is NO_CONTACT for o in order] * copies)
    assert np.all(np.sum(b[zero] * w[zero], axis=1) < 0)  # premise
    pk = find_peak(synthetic(b, w))
    np.testing.assert_array_equal(pk.fmax_n[zero], 0.0)
    np.testing.assert_array_equal(pk.time_of_max_s[zero], 0.0)
    np.testing.assert_array_equal(pk.contact_end_s[zero], 0.0)
    check_against_reference(type(pk)(pk.fmax_n[~zero], pk.time_of_max_s[~zero], pk.contact_end_s[~zero]), b[~zero], w[~zero])


# ----------------------------------------------------------------------------------------------
# chunks of the root finder and of the peak search


def test_chunks_of_the_root_finder_get_its_tolerance_and_chunk_size():
    """10000 one-oscillator cases, two halves of 2100 quickly converging cases (C_free 2.6, C 7.4, omega^2 0.74)
    then 2900 slow ones (0.0027, 0.008, 5441) [1/s^2], solved with rtol = 1e-3 in chunks of 5000 (more than
    the default 4096): the result equals each half solved alone with the same rtol and chunk (exact), and
    every root is within 1e-5 relative of the zeros of the cleared polynomial sigma^2 + (C_free + C + omega^2)
    sigma + C_free omega^2 (quadratic formula; a Newton step below 1e-3 leaves an error of about its square).
    With this rtol the stored roots depend on when the quick ones leave the iteration (they are stored when
    half of a chunk's roots have converged): solved to the default rtol, or in chunks of 4096, they differ
    by ~1e-8, so the equality shows that every chunk is solved with the rtol and chunk size given."""
    cf = np.tile(np.repeat([2.6, 0.0027], [2100, 2900]), 2)
    c = np.tile(np.repeat([7.4, 0.008], [2100, 2900]), 2)[:, None]
    w2 = np.tile(np.repeat([0.74, 5441.0], [2100, 2900]), 2)[:, None]
    got = find_roots(cf, c, w2, rtol=1e-3, chunk=5000)
    halves = [find_roots(cf[s:s + 5000], c[s:s + 5000], w2[s:s + 5000], rtol=1e-3, chunk=5000) for s in (0, 5000)]
    np.testing.assert_array_equal(got, np.concatenate(halves))
    p = cf + c[:, 0] + w2[:, 0]
    q = np.sqrt(p * p - 4.0 * cf * w2[:, 0])
    exact = np.column_stack([-(p + q) / 2.0, -2.0 * cf * w2[:, 0] / (p + q)])  # ascending; the small root without cancellation
    np.testing.assert_allclose(got, exact, rtol=1e-5)


def test_peak_search_chunks_partition_the_batch_in_order_of_grid_length(monkeypatch):
    """11 cases F_n = sin(omega_1 t) + 1e-3 sin(omega_2 t) with omega_2 / omega_1 (the grid length a case needs,
    contact end ~ pi / omega_1 over dt = 2 pi / (12 omega_2)) in shuffled order, chunk = 3: _peak_chunk is
    called on 4 chunks of at most 3 cases that together hold every case once, the chunks follow the grid
    length (every case of a chunk needs no longer a grid than any case of the next), and every answer equals
    the dense reference (1e-14, 1e-12, 2e-14)."""
    ratio = np.array([7.0, 2.0, 11.0, 3.0, 5.0, 13.0, 4.0, 9.0, 6.0, 12.0, 8.0])
    omega_1 = np.array([2.0, 0.5, 1.0, 3.0, 0.7, 1.5, 4.0, 0.9, 2.5, 1.2, 0.6])  # not in the order of the ratio
    w = np.column_stack([omega_1, omega_1 * ratio])
    b = np.column_stack([np.ones(11), np.full(11, 1e-3)])
    seen = []
    real = modal._peak_chunk

    def spy(bc, wc, ppp, candidates):
        seen.append(wc[:, 1] / wc[:, 0])
        return real(bc, wc, ppp, candidates)

    monkeypatch.setattr(modal, "_peak_chunk", spy)
    pk = find_peak(synthetic(b, w), chunk=3)
    assert [s.size for s in seen] == [3, 3, 3, 2]
    np.testing.assert_array_equal(np.sort(np.concatenate(seen)), np.sort(ratio))
    assert all(seen[i].max() <= seen[i + 1].min() for i in range(len(seen) - 1))
    check_against_reference(pk, b, w)


# ----------------------------------------------------------------------------------------------
# the end of contact


@pytest.mark.parametrize(("b1", "w1"), [([1.0, 0.2, 0.05], [1.0, 3.0, 7.0]), ([1.0, 0.01], [1.0, 200.0]), ([1.0, 0.3], [1.0, 2.5])],
                         ids=["three terms", "ripple", "two terms"])
def test_end_of_contact_from_before_the_maximum(b1, w1):
    """_end_of_contact started before the maximum t_max (at 0.3 and 0.6 t_max, F_n > 0: Halley's and Newton's
    steps can point back towards t = 0, out of the bracket once its lower end has been raised to an iterate),
    with the bracket's lower end far below (0.01 and 0.3 t_max) and its upper end a quarter of the shortest
    period after the first zero t_end (F_n < 0 on (t_end, hi]: the bracket holds that zero only): the first
    zero of F_n to 1e-14 relative (brentq), for every combination in one batch."""
    b1, w1 = np.array(b1), np.array(w1)
    te = end_reference(b1, w1)
    tm = peak_reference(b1, w1, te)[1]
    lo = np.array([0.01, 0.01, 0.3, 0.3]) * tm
    x0 = np.array([0.3, 0.6, 0.3, 0.6]) * tm
    hi = np.full(4, te + 0.5 * np.pi / w1.max())
    after = np.linspace(te, hi[0], 2001)[1:]
    assert np.all(force(b1, w1, lo) > 0) and np.all(force(b1, w1, x0) > 0) and np.all(force(b1, w1, after) < 0)  # premise
    b, w = np.tile(b1, (4, 1)), np.tile(w1, (4, 1))
    got = _end_of_contact(b, w, lo.copy(), hi.copy(), x0.copy())
    np.testing.assert_allclose(got, te, rtol=1e-14)


@pytest.mark.parametrize("copies", [1, 4], ids=["direct grid", "recurrence"])
def test_a_zero_speed_case_gives_no_contact_without_warnings(copies):
    """ARCTIC at 0, 3 and 6 m/s in one batch (three bending modes): at zero speed every b_j = 0 (F_n = 0
    identically), so Fmax, its time and the contact end are exactly 0, with no floating-point warning
    (the end's chord start would be 0 / 0); the other cases' answers equal the dense references (1e-14,
    1e-12, 2e-14). Before the fix the zero case gave NaN for all three."""
    speed = np.tile([3.0, 0.0, 6.0], copies)
    sol = solve_modal(build_system(arctic(speed_m_s=speed, bending_modes=3)))
    zero = speed == 0.0
    assert np.all(sol.b_j[zero] == 0.0) and np.all(sol.b_j[~zero] > 0.0)  # premise
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        pk = find_peak(sol)
    np.testing.assert_array_equal(pk.fmax_n[zero], 0.0)
    np.testing.assert_array_equal(pk.time_of_max_s[zero], 0.0)
    np.testing.assert_array_equal(pk.contact_end_s[zero], 0.0)
    check_against_reference(type(pk)(pk.fmax_n[~zero], pk.time_of_max_s[~zero], pk.contact_end_s[~zero]),
                            sol.b_j[~zero], sol.omega_j[~zero])
