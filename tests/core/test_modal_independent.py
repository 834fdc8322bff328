"""core/headon/modal.py against references written here from the equations (docs/theory.md §2; eqs 39-42, 56-60).

References (none calls the code under test):
- the roots of eq 39 are the zeros of its cleared polynomial
  P(sigma) = (sigma + C_free) prod_k (sigma + omega_k^2) + sum_k C_k sigma prod_{m != k} (sigma + omega_m^2),
  found by scipy's brentq between consecutive poles (P(-omega_k^2) = -C_k omega_k^2 prod_{m != k}
  (omega_m^2 - omega_k^2) alternates in sign) and below the lowest pole (bracket found by doubling);
- the residues a_j = 1 / H'(sigma_j), H' = 1 + sum_k C_k omega_k^2 / (sigma + omega_k^2)^2 written term by term;
- F_n(t) = sum_j b_j sin(omega_j t) sampled every 1/200 of the shortest period with np.sin; its first
  zero and the zero of dF_n/dt at the largest sample refined by brentq inside the sample bracket.

Inputs are synthetic where a ship cannot reach the case (C, omega^2, b_j, omega_j chosen here; the peak
search reads b_j and omega_j only) and ARCTIC batches otherwise. Tolerances per test.
"""

from __future__ import annotations

import functools
import warnings
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.optimize import brentq

from core.headon import modal
from core.headon.modal import (
    ModalSolution,
    _end_of_contact,
    _force_grid,
    _halley_step,
    _refine_maxima,
    _series,
    find_peak,
    find_roots,
    solve_modal,
)
from core.headon.system import build_system
from tests.conftest import arctic

BRENT = {"xtol": 1e-300, "rtol": 1e-15, "maxiter": 500}


# ----------------------------------------------------------------------------------------------
# references


def cleared_polynomial(x, cf, c, w2):
    """P(sigma) = H(sigma) prod_k (sigma + omega_k^2) (eq 39 times its denominators), one case."""
    fac = x + w2
    p = (x + cf) * np.prod(fac)
    for k in range(len(c)):
        p += c[k] * x * np.prod(np.delete(fac, k))
    return p


def roots_reference(cf, c, w2):
    """The K+1 zeros of P for one case, ascending: brentq below the lowest pole and in every gap."""
    poles = np.sort(-np.asarray(w2, dtype=float))
    top = poles[0] if poles.size else 0.0
    # below the lowest pole P has the sign of H times (-1)^K and H -> -inf: double until H < 0
    low = 2.0 * top - 1.0
    sign_h_neg = -((-1.0) ** poles.size)
    while np.sign(cleared_polynomial(low, cf, c, w2)) != sign_h_neg:
        low *= 2.0
    ends = np.concatenate([[low], poles, [0.0]])
    p = lambda x: cleared_polynomial(x, cf, c, w2)
    return np.array([brentq(p, ends[j], ends[j + 1], **BRENT) for j in range(poles.size + 1)])


def force(b, w, t):
    """F_n(t) = sum_j b_j sin(omega_j t) for times t (any shape), one case."""
    t = np.asarray(t, dtype=float)
    return np.sin(t[..., None] * w) @ b


def force_rate(b, w, t):
    return np.cos(np.asarray(t, dtype=float)[..., None] * w) @ (b * w)


def end_reference(b, w):
    """The first zero of F_n after t = 0: samples every T_min / 200 until F_n <= 0, then brentq."""
    h = 2.0 * np.pi / w.max() / 200.0
    start = 0
    while True:
        t = (start + np.arange(1, 20001)) * h
        f = force(b, w, t)
        if np.any(f <= 0.0):
            k = int(np.argmax(f <= 0.0))
            break
        start += 20000
    lo = t[k - 1] if k else start * h
    return brentq(lambda x: force(b, w, x), lo, t[k], **BRENT)


def peak_reference(b, w, t_end):
    """max F_n on (0, t_end): the largest sample every T_min / 200, then brentq on dF_n/dt beside it."""
    h = 2.0 * np.pi / w.max() / 200.0
    t = np.arange(1, int(t_end / h)) * h
    k = int(np.argmax(force(b, w, t)))
    tm = brentq(lambda x: force_rate(b, w, x), t[k - 1], t[k + 1], **BRENT)
    return float(force(b, w, tm)), tm


def check_peaks(pk, b, w, fmax_rel=1e-14, time_rel=1e-12, end_rel=2e-14, references=None):
    """find_peak's Fmax, time of max and contact end against the dense references, case by case
    (``references``: another (end, peak) pair of reference functions)."""
    end_ref, peak_ref = references or (end_reference, peak_reference)
    for i in range(b.shape[0]):
        te = end_ref(b[i], w[i])
        fm, tm = peak_ref(b[i], w[i], te)
        assert pk.contact_end_s[i] == pytest.approx(te, rel=end_rel, abs=0)
        assert pk.fmax_n[i] == pytest.approx(fm, rel=fmax_rel, abs=0)
        assert pk.time_of_max_s[i] == pytest.approx(tm, rel=time_rel, abs=0)


def synthetic(b, w):
    """A ModalSolution carrying only b_j and omega_j (all the peak search reads)."""
    b, w = np.atleast_2d(np.asarray(b, float)), np.atleast_2d(np.asarray(w, float))
    return ModalSolution(system=None, sigma_j=-w * w, omega_j=w, a_j=None, b_j=b)


def random_poles(n, k, seed):
    """n cases of K oscillators: C_free, C_k in 1e-3..1e2, omega_k^2 in 1e-1..1e4 [1/s^2] (log-uniform)."""
    rng = np.random.default_rng(seed)
    return (10 ** rng.uniform(-3, 2, n), 10 ** rng.uniform(-3, 2, (n, k)), 10 ** rng.uniform(-1, 4, (n, k)))


# ----------------------------------------------------------------------------------------------
# roots and residues


@pytest.mark.parametrize("k", [0, 1, 3])
def test_roots_equal_the_zeros_of_the_cleared_polynomial(k):
    """12 synthetic cases of K = 0, 1, 3 oscillators (C over five decades, omega^2 over five, some with
    C_free + 2 sum C below omega_1^2, some above): every root equals brentq's zero of P to 1e-13 relative."""
    cf, c, w2 = random_poles(12, k, seed=10 + k)
    sig = find_roots(cf, c, w2)
    assert sig.shape == (12, k + 1)
    for i in range(12):
        np.testing.assert_allclose(sig[i], roots_reference(cf[i], c[i], w2[i]), rtol=1e-13, atol=0)
    if k:
        small = cf + 2 * c.sum(axis=1) + 1 < w2.min(axis=1)
        assert small.any() and not small.all()


def test_a_lone_free_mass_has_the_root_minus_c_free():
    """No oscillator (K = 0): H = sigma + C_free, one root -C_free (exact to 1e-15), residue 1."""
    cf = np.array([0.3, 2.0, 50.0])
    sig = find_roots(cf, np.zeros((3, 0)), np.zeros((3, 0)))
    np.testing.assert_allclose(sig[:, 0], -cf, rtol=1e-15)


@pytest.mark.parametrize("chunk", [1, 3, 7, 8])
def test_roots_in_chunks_equal_the_reference(chunk):
    """7 cases in chunks of 1, 3 (uneven), 7 (exactly the batch) and 8: the roots equal P's zeros (1e-13)."""
    cf, c, w2 = random_poles(7, 2, seed=4)
    sig = find_roots(cf, c, w2, chunk=chunk)
    for i in range(7):
        np.testing.assert_allclose(sig[i], roots_reference(cf[i], c[i], w2[i]), rtol=1e-13, atol=0)


def test_newton_converges_within_fourteen_iterations():
    """Safeguarded Newton from the bracket midpoints reaches P's zeros to 1e-13 within 14 iterations
    for 12 cases of 3 oscillators (about 9 are needed; bisection alone would need ~50 to reach 1e-13)."""
    cf, c, w2 = random_poles(12, 3, seed=13)
    sig = find_roots(cf, c, w2, max_iter=14)
    for i in range(12):
        np.testing.assert_allclose(sig[i], roots_reference(cf[i], c[i], w2[i]), rtol=1e-13, atol=0)


def test_iteration_limit_holds_in_every_chunk():
    """Stopped after 3 iterations (no root has converged yet), 12 cases in chunks of 5 give the same
    unconverged roots as in one chunk (1e-15; the iteration is elementwise until roots converge), and those
    differ from P's zeros by more than 1e-9: the chunks use the limit they are given."""
    cf, c, w2 = random_poles(12, 3, seed=13)
    ref = np.array([roots_reference(cf[i], c[i], w2[i]) for i in range(12)])
    whole, parts = find_roots(cf, c, w2, max_iter=3), find_roots(cf, c, w2, max_iter=3, chunk=5)
    np.testing.assert_allclose(parts, whole, rtol=1e-15)
    assert np.max(np.abs(parts - ref) / np.abs(ref)) > 1e-9


def test_residues_are_one_over_h_prime_and_sum_to_one():
    """solve_modal on 12 synthetic cases: a_j = 1 / H'(sigma_j) with H' written here at P's zeros (1e-12
    relative or 1e-15 absolute: a root close to its pole has a tiny, sensitive residue), sum_j a_j = 1 (1e-12),
    omega_j = sqrt(-sigma_j) (1e-13) and b_j = keq v sin(beta) a_j / omega_j (as a_j, over keq v sin(beta))."""
    cf, c, w2 = random_poles(12, 3, seed=21)
    scale = np.linspace(1e6, 3e6, 12)
    sol = solve_modal(SimpleNamespace(c_free=cf, c=c, omega2=w2, force_scale=scale))
    for i in range(12):
        sig = roots_reference(cf[i], c[i], w2[i])
        hp = 1.0 + np.array([np.sum(c[i] * w2[i] / (s + w2[i]) ** 2) for s in sig])
        np.testing.assert_allclose(sol.a_j[i], 1.0 / hp, rtol=1e-12, atol=1e-15)
        assert sol.a_j[i].sum() == pytest.approx(1.0, abs=1e-12)
        np.testing.assert_allclose(sol.omega_j[i], np.sqrt(-sig), rtol=1e-13)
        np.testing.assert_allclose(sol.b_j[i] / scale[i], (1.0 / hp) / np.sqrt(-sig), rtol=1e-12, atol=1e-15)


def test_exactly_coincident_poles_give_a_root_on_the_pole_without_warnings():
    """omega_1^2 = omega_2^2 = 4 exactly with C = 1, 2: one root is the pole itself with residue 0, the others
    are those of one oscillator with C = 3 (1e-13); no floating-point warning is raised, and numpy's error
    state is left as it was."""
    cf = np.array([1.5])
    c, w2 = np.array([[1.0, 2.0]]), np.array([[4.0, 4.0]])
    before = np.geterr()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sig = find_roots(cf, c, w2)
        sol = solve_modal(SimpleNamespace(c_free=cf, c=c, omega2=w2, force_scale=np.array([1.0])))
    assert np.geterr() == before
    assert sig[0, 1] == -4.0
    assert sol.a_j[0, 1] == 0.0
    merged = roots_reference(1.5, np.array([3.0]), np.array([4.0]))
    np.testing.assert_allclose(sig[0, [0, 2]], merged, rtol=1e-13)
    assert sol.a_j[0].sum() == pytest.approx(1.0, abs=1e-13)


def test_find_roots_leaves_the_numpy_error_state_unchanged():
    """find_roots silences floating-point warnings for its iteration only: np.geterr() is the same after."""
    old = np.seterr(all="warn")
    try:
        find_roots(*random_poles(3, 2, seed=1))
        assert np.geterr() == {"divide": "warn", "over": "warn", "under": "warn", "invalid": "warn"}
    finally:
        np.seterr(**old)


# ----------------------------------------------------------------------------------------------
# the peak search


@pytest.mark.parametrize("n", [3, 12], ids=["direct grid", "recurrence"])
def test_a_single_sine_peaks_at_a_quarter_period_and_ends_at_half(n):
    """F_n = b sin(omega t) (one root): Fmax = b (1e-15), at pi / (2 omega) (1e-12), contact end pi / omega (1e-14)."""
    omega = np.linspace(0.5, 7.0, n)
    amp = np.linspace(1e6, 4e6, n)
    pk = find_peak(synthetic(amp[:, None], omega[:, None]))
    np.testing.assert_allclose(pk.fmax_n, amp, rtol=1e-15)
    np.testing.assert_allclose(pk.time_of_max_s, np.pi / (2 * omega), rtol=1e-12)
    np.testing.assert_allclose(pk.contact_end_s, np.pi / omega, rtol=1e-14)


@pytest.mark.parametrize("n_roots", [2, 3, 4])
@pytest.mark.parametrize("n", [5, 11], ids=["direct grid", "recurrence"])
def test_synthetic_sine_sums_equal_the_dense_reference(n, n_roots):
    """n cases of 2-4 positive terms, omega_j in 1..40 rad/s and b_j decreasing as 1/omega_j (as eq 42's
    b_j): Fmax (1e-14), its time (1e-12) and the contact end (2e-14) equal the dense references."""
    rng = np.random.default_rng(100 * n + n_roots)
    w = np.sort(rng.uniform(1.0, 40.0, (n, n_roots)), axis=1)
    b = rng.uniform(0.2, 1.0, (n, n_roots)) / w * 1e6
    check_peaks(find_peak(synthetic(b, w)), b, w)


@pytest.mark.parametrize("chunk", [4096, 7, 3])
def test_arctic_batch_peaks_equal_the_dense_reference_for_every_chunk(chunk):
    """20 ARCTIC cases (kappa 0.05-5, three bending modes) searched whole (recurrence), in chunks of 7
    (direct grid, cases sorted by grid length) and of 3: Fmax, time of max and contact end equal the
    dense references (1e-14, 1e-12, 2e-14)."""
    s = build_system(arctic(kappa=np.geomspace(0.05, 5.0, 20)[::-1], bending_modes=3))
    sol = solve_modal(s)
    check_peaks(find_peak(sol, chunk=chunk), sol.b_j, sol.omega_j)


@pytest.mark.parametrize("copies", [1, 10], ids=["direct grid", "recurrence"])
def test_the_higher_hump_wins_although_its_grid_value_is_lower(copies):
    """F_n = sin wt + 0.002 sin 2wt + 0.2 sin 3wt (w = 100 rad/s) has two humps; the left is higher (0.87282 >
    0.86904) but on the grid of 5 points per shortest period its best sample is lower than the right hump's
    (by 0.0016, more than sum_j |b_j| dt^2 = 2e-5: the band must scale with omega_j^2): find_peak must refine
    both and return the left one (Fmax 1e-14, time 1e-12 against the dense reference)."""
    b1, w1 = np.array([1.0, 0.002, 0.2]), 100.0 * np.array([1.0, 2.0, 3.0])
    dt = 2 * np.pi / 300.0 / 5
    grid_t = np.arange(1, int(0.028 / dt)) * dt
    g = force(b1, w1, grid_t)
    te = end_reference(b1, w1)
    fm, tm = peak_reference(b1, w1, te)
    left, right = grid_t < np.pi / 200, grid_t > np.pi / 200
    assert tm < np.pi / 200 and g[left].max() < g[right].max() - np.abs(b1).sum() * dt**2  # the premise
    b, w = np.tile(b1, (copies, 1)), np.tile(w1, (copies, 1))
    pk = find_peak(synthetic(b, w), points_per_period=5)
    np.testing.assert_allclose(pk.fmax_n, fm, rtol=1e-14)
    np.testing.assert_allclose(pk.time_of_max_s, tm, rtol=1e-12)


@pytest.mark.parametrize("copies", [1, 10], ids=["direct grid", "recurrence"])
def test_a_ripple_on_a_slow_hump_gives_the_largest_ripple_crest(copies):
    """F_n = sin t + 0.01 sin 200 t: about five ripple crests lie within the grid's error band of the top;
    the largest of the refined candidates is the dense maximum (1e-14, time 1e-12), the end is F's first zero (2e-14)."""
    b, w = np.tile([1.0, 0.01], (copies, 1)), np.tile([1.0, 200.0], (copies, 1))
    check_peaks(find_peak(synthetic(b, w)), b, w)


@pytest.mark.parametrize(("case", "end_iterations"), [("arctic", 2), ("synthetic", 4)])
def test_find_peak_starts_are_within_two_halley_iterations_of_the_answer(monkeypatch, case, end_iterations):
    """The refinements start close: the maxima at the vertex of the parabola through the three grid points
    around each candidate (error O(dt^3)), the end of contact at the chord's zero between the last positive
    and the first non-positive grid point (O(dt^2)). With _refine_maxima limited to 2 Halley iterations and
    _end_of_contact to 2 (20 ARCTIC cases, kappa 0.05-5, three bending modes) or 4 (20 synthetic sums of
    three terms, omega 1-40 rad/s), Fmax (1e-14), its time (1e-12) and the contact end (2e-14) still equal
    the dense references; one iteration fewer misses them (time by ~1e-9 or worse, end by ~1e-12 or worse)."""
    if case == "arctic":
        sol = solve_modal(build_system(arctic(kappa=np.geomspace(0.05, 5.0, 20), bending_modes=3)))
    else:
        rng = np.random.default_rng(5)
        w = np.sort(rng.uniform(1.0, 40.0, (20, 3)), axis=1)
        sol = synthetic(rng.uniform(0.2, 1.0, (20, 3)) / w * 1e6, w)
    monkeypatch.setattr(modal, "_refine_maxima", functools.partial(modal._refine_maxima, max_iter=2))
    monkeypatch.setattr(modal, "_end_of_contact", functools.partial(modal._end_of_contact, max_iter=end_iterations))
    check_peaks(find_peak(sol), sol.b_j, sol.omega_j)


@pytest.mark.parametrize("offset", [-0.01, 0.003])
def test_end_of_contact_converges_cubically_within_three_iterations(offset):
    """_end_of_contact on 4 ARCTIC cases (three bending modes), bracket [0.8, 1.02] t_end, started at
    (1 + offset) t_end: Halley's cubic steps reach the first zero of F_n to 1e-14 within 3 iterations
    (1e-16 reached; Newton's quadratic steps are still 2e-7 and 4e-10 off after 3)."""
    sol = solve_modal(build_system(arctic(kappa=np.array([0.05, 0.3, 1.0, 4.0]), bending_modes=3)))
    b, w = sol.b_j, sol.omega_j
    te = np.array([end_reference(b[i], w[i]) for i in range(4)])
    got = _end_of_contact(b, w, 0.8 * te, 1.02 * te, (1.0 + offset) * te, max_iter=3)
    np.testing.assert_allclose(got, te, rtol=1e-14)


@pytest.mark.parametrize("offset", [-0.1, 0.1, 0.3])
def test_refined_maxima_converge_cubically_within_three_iterations(offset):
    """_refine_maxima on 4 ARCTIC cases (three bending modes) from t_max + offset T_min, bracket t_max -+ T_min:
    Halley's cubic steps on dF_n/dt = 0 reach the time of max to 1e-14 within 3 iterations (5e-15 reached)."""
    sol = solve_modal(build_system(arctic(kappa=np.array([0.05, 0.3, 1.0, 4.0]), bending_modes=3)))
    b, w = sol.b_j, sol.omega_j
    te = [end_reference(b[i], w[i]) for i in range(4)]
    tm = np.array([peak_reference(b[i], w[i], te[i])[1] for i in range(4)])
    period = 2.0 * np.pi / w.max(axis=1)
    got = _refine_maxima(b, w, tm + offset * period, tm - period, tm + period, max_iter=3)
    np.testing.assert_allclose(got, tm, rtol=1e-14)


def test_end_of_contact_from_either_bracket_end_within_eight_iterations():
    """_end_of_contact on 4 ARCTIC cases, bracket [0.8, 1.02] t_end, started at either end or the middle:
    the first zero of F_n to 1e-14 relative within 8 Halley iterations (5 to 7 needed; bisection
    would need ~45)."""
    sol = solve_modal(build_system(arctic(kappa=np.array([0.05, 0.3, 1.0, 4.0]), bending_modes=3)))
    b, w = sol.b_j, sol.omega_j
    te = np.array([end_reference(b[i], w[i]) for i in range(4)])
    lo, hi = 0.8 * te, 1.02 * te
    assert all(force(b[i], w[i], lo[i]) > 0 >= force(b[i], w[i], hi[i]) for i in range(4))
    for x0 in (lo, hi, 0.5 * (lo + hi)):
        got = _end_of_contact(b, w, lo.copy(), hi.copy(), x0.copy(), max_iter=8)
        np.testing.assert_allclose(got, te, rtol=1e-14)


@pytest.mark.parametrize("frac", [0.2, 0.5])
def test_end_of_contact_from_far_below_the_zero_within_fourteen_iterations(frac):
    """_end_of_contact on 4 ARCTIC cases started at the bracket's low end frac t_max, far from the zero
    (Halley's and Newton's steps can leave the bracket there: bisection must take over): the first zero of
    F_n to 1e-14 relative within 14 iterations (8 to 10 needed; bisection alone would need ~45)."""
    sol = solve_modal(build_system(arctic(kappa=np.array([0.05, 0.3, 1.0, 4.0]), bending_modes=3)))
    b, w = sol.b_j, sol.omega_j
    te = np.array([end_reference(b[i], w[i]) for i in range(4)])
    tm = np.array([peak_reference(b[i], w[i], te[i])[1] for i in range(4)])
    lo, hi = frac * tm, 1.02 * te
    assert all(force(b[i], w[i], lo[i]) > 0 >= force(b[i], w[i], hi[i]) for i in range(4))
    got = _end_of_contact(b, w, lo.copy(), hi.copy(), lo.copy(), max_iter=14)
    np.testing.assert_allclose(got, te, rtol=1e-14)


@pytest.mark.parametrize("offset", [-0.9, -0.5, 0.5, 0.9])
def test_refined_maxima_from_within_a_grid_step_within_four_iterations(offset):
    """_refine_maxima on 4 ARCTIC cases from t_max + offset dt (dt = T_min / 12), bracket t_max -+ dt:
    the zero of dF_n/dt to 1e-13 (1 + t) within 4 Halley iterations (2 to 3 needed)."""
    sol = solve_modal(build_system(arctic(kappa=np.array([0.05, 0.3, 1.0, 4.0]), bending_modes=3)))
    b, w = sol.b_j, sol.omega_j
    tm = np.array([peak_reference(b[i], w[i], end_reference(b[i], w[i]))[1] for i in range(4)])
    dt = 2 * np.pi / w.max(axis=1) / 12
    got = _refine_maxima(b, w, tm + offset * dt, tm - dt, tm + dt, max_iter=4)
    assert np.all(np.abs(got - tm) <= 1e-13 * (1 + tm))


def test_refined_maxima_stay_where_the_force_is_not_concave_and_respect_the_bracket():
    """F_n = sin t: from t = 4 (F'' = -sin 4 > 0, not near a maximum) and from the inflection t = 0 (F'' = 0
    exactly: Halley's step divides by zero) the candidate stays, without a floating-point warning; from
    t = 1.2 with the bracket [1.0, 1.4] the maximum pi/2 is outside and the result is clipped to 1.4."""
    b, w = np.ones((3, 1)), np.ones((3, 1))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = _refine_maxima(b, w, np.array([4.0, 0.0, 1.2]), np.array([3.5, 0.0, 1.0]), np.array([4.5, 0.5, 1.4]))
    np.testing.assert_array_equal(got, [4.0, 0.0, 1.4])


@pytest.mark.parametrize(("n", "block", "rest"), [(8, 128, 0), (9, 16, 1)], ids=["8 cases: direct", "9 cases: recurrence"])
def test_grid_path_and_length_follow_the_number_of_cases(n, block, rest):
    """Up to 8 cases the grid is evaluated in blocks of 128 points (its length a multiple of 128), from 9 on
    by the recurrence in blocks of 16 (length 16 m + 1); both equal the direct sine sum (1e-12 of sum |b|) and
    give k_end, the first k >= 1 with F_n <= 0, for all of 9 different contact lengths."""
    rng = np.random.default_rng(n)
    w = np.sort(rng.uniform(1.0, 30.0, (n, 3)), axis=1)
    b = rng.uniform(0.2, 1.0, (n, 3)) / w
    dt = 2 * np.pi / w.max(axis=1) / 12
    rows, k_end = _force_grid(b, w, dt)
    m = rows.shape[0]
    assert m % block == rest
    k = np.arange(m)
    for i in range(n):
        direct = np.sin(np.outer(k * dt[i], w[i])) @ b[i]
        assert np.max(np.abs(rows[:, i] - direct)) < 1e-12 * np.abs(b[i]).sum()
        assert k_end[i] == int(np.argmax(direct[1:] <= 0.0)) + 1


def test_recurrence_grid_gives_the_first_sign_change_for_every_block_offset():
    """48 cases whose contact ends fall on all 16 positions of a recurrence check block: k_end equals the
    first k >= 1 with sum_j b_j sin(k omega_j dt) <= 0 for every case."""
    w = np.column_stack([np.ones(48), np.linspace(6.05, 9.05, 48)])
    b = np.column_stack([np.ones(48), 0.05 / w[:, 1]])
    dt = 2 * np.pi / w.max(axis=1) / 12
    _, k_end = _force_grid(b, w, dt)
    ref = []
    for i in range(48):
        f = np.sin(np.outer(np.arange(1, 400) * dt[i], w[i])) @ b[i]
        ref.append(int(np.argmax(f <= 0.0)) + 1)
    np.testing.assert_array_equal(k_end, ref)
    assert len(set(np.mod(ref, 16))) == 16  # the premise: every offset within a block occurs


def test_a_large_batch_with_a_long_contact_keeps_every_grid_row():
    """300 cases of F_n = sin t + 0.01 sin(omega t), omega 200-220 rad/s (about 1200 grid points, so the
    recurrence's row buffer grows several times with more cases than its first 129 rows): every row of
    cases 0, 150 and 299 equals the direct sine sum (1e-12) and every k_end is the first k >= 1 with F <= 0."""
    w = np.column_stack([np.ones(300), np.linspace(200.0, 220.0, 300)])
    b = np.column_stack([np.ones(300), np.full(300, 0.01)])
    dt = 2 * np.pi / w.max(axis=1) / 12
    rows, k_end = _force_grid(b, w, dt)
    k = np.arange(rows.shape[0])
    assert rows.shape[0] > 1000
    for i in (0, 150, 299):
        direct = np.sin(np.outer(k * dt[i], w[i])) @ b[i]
        assert np.max(np.abs(rows[:, i] - direct)) < 1e-12 * np.abs(b[i]).sum()
    ref = [int(np.argmax(np.sin(np.outer(k[1:] * dt[i], w[i])) @ b[i] <= 0.0)) + 1 for i in range(300)]
    np.testing.assert_array_equal(k_end, ref)


def test_the_grid_cap_refuses_a_zero_beyond_it_and_finds_one_before_it():
    """F_n = sin t + 1e-9 sin(omega t), 12 grid points per 2 pi / omega: the first zero pi lies at grid point
    6 omega. omega = 33330 puts it at 199980, beyond the last point the direct grid evaluates below its
    200001-point cap (blocks of 128: 199935): refused; omega = 33000 (198000) is found."""
    with pytest.raises(ArithmeticError):
        find_peak(synthetic([[1.0, 1e-9]], [[1.0, 33330.0]]))
    pk = find_peak(synthetic([[1.0, 1e-9]], [[1.0, 33000.0]]))
    assert pk.contact_end_s[0] == pytest.approx(np.pi, rel=1e-12)


# ----------------------------------------------------------------------------------------------
# Halley's step and its predicted error


@pytest.mark.parametrize("e0", [3e-2, 1e-2, 3e-3])
def test_halley_step_and_its_predicted_error_on_3_sin_2x_minus_1(e0):
    """f(x) = 3 sin(2x) - 1 (root r = asin(1/3) / 2, where f'' / f' and f''' / f' are both O(1) and of
    different size) from x0 = r (1 + e0): the step is h = 2 f f' / (2 f'^2 - f f'') written here (1e-15),
    and the predicted error equals the true error |x0 - h - r| of Halley's cubic convergence,
    |f''^2 / (4 f'^2) - f''' / (6 f')| |h|^3, to O(e0) (1 % relative; the true error is >= 5e-10 r, far
    above rounding). The constant is 0.79 here; dropping either term, flipping its sign or changing a
    coefficient moves it by >= 12 %."""
    r = 0.5 * np.arcsin(1.0 / 3.0)
    x0 = r * (1.0 + e0)
    f, f1, f2, f3 = (3 * np.sin(2 * x0) - 1, 6 * np.cos(2 * x0), -12 * np.sin(2 * x0), -24 * np.cos(2 * x0))
    h, err = _halley_step(np.array([f]), np.array([f1]), np.array([f2]), np.array([f3]))
    np.testing.assert_allclose(h, 2 * f * f1 / (2 * f1**2 - f * f2), rtol=1e-15)
    true_err = abs(x0 - h[0] - r)
    assert true_err > 5e-10 * r
    np.testing.assert_allclose(err[0], true_err, rtol=1e-2)


# ----------------------------------------------------------------------------------------------
# series helpers and ModalSolution methods


def test_series_and_its_derivatives_for_flat_and_per_candidate_times():
    """_series(b, w, t, m) = sum_j b_j d^m/dt^m sin(omega_j t) written here (1e-13), for times of shape (n,)
    and (n, C) with n != C; derivative 0 is the default."""
    b = np.array([[2.0, -0.5, 0.25], [1.0, 0.3, 0.1]])
    w = np.array([[1.0, 3.0, 7.0], [0.5, 2.0, 11.0]])
    t1 = np.array([0.3, 1.7])
    t2 = np.array([[0.1, 0.9, 2.0, 3.1], [0.4, 1.3, 2.2, 5.0]])
    for t in (t1, t2):
        tt = t[..., None]
        bb, ww = b[:, None, :] if t.ndim == 2 else b, w[:, None, :] if t.ndim == 2 else w
        ref = [np.sum(bb * np.sin(ww * tt), -1), np.sum(bb * ww * np.cos(ww * tt), -1),
               np.sum(-bb * ww**2 * np.sin(ww * tt), -1)]
        np.testing.assert_allclose(_series(b, w, t), ref[0], rtol=1e-13)
        for m in range(3):
            np.testing.assert_allclose(_series(b, w, t, m), ref[m], rtol=1e-13)


def test_force_of_a_batch_on_shared_times_and_the_default_free_mass_displacement():
    """force_n on times (m,) shared by 5 cases (4 roots each) equals sum_j b_j sin(omega_j t) per case (1e-13);
    force_rate_n_s on (n, m) times, and on the same times (m,) shared by the batch, equals sum_j b_j omega_j cos(omega_j t) (1e-13); free_mass_displacement
    without a derivative is u(t) = -gain sum_j b_j (t / omega_j - sin(omega_j t) / omega_j^2) (eqs 12, 31; 1e-13)."""
    sol = solve_modal(build_system(arctic(kappa=np.array([0.1, 0.5, 1.0, 2.0, 3.0]), bending_modes=1)))
    t = np.linspace(0.0, 1.5, 7)
    f = sol.force_n(t)
    fr = sol.force_rate_n_s(np.tile(t, (5, 1)))
    np.testing.assert_array_equal(sol.force_rate_n_s(t), fr)  # times (m,) shared by the batch, as force_n
    gain = np.array([1e-8, 2e-8, 3e-8, 4e-8, 5e-8])
    u = sol.free_mass_displacement(gain, t)
    assert sol.b_j.shape == (5, 4) and f.shape == (5, 7)
    for i in range(5):
        b, w = sol.b_j[i], sol.omega_j[i]
        np.testing.assert_allclose(f[i], force(b, w, t), rtol=1e-13, atol=1e-13 * np.abs(b).sum())
        np.testing.assert_allclose(fr[i], force_rate(b, w, t), rtol=1e-13, atol=1e-13 * np.abs(b * w).sum())
        u_ref = -gain[i] * (np.outer(t, 1 / w) - np.sin(np.outer(t, w)) / w**2) @ b
        np.testing.assert_allclose(u[i], u_ref, rtol=1e-13, atol=1e-13 * np.abs(u_ref).max())

