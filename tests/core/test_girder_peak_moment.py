"""core.headon.girder.peak_moment_batch against a brute-force maximum of the same sine series.

peak_moment_batch returns, per case, max over 0 <= t <= t_end and the stations of
|M(t, x')| with M(t, x') = sum_j M_j(x') sin(omega_j t) (docs/theory.md §3, eqs 43-49). The reference
here takes the amplitudes M_j(x') of each case alone (a one-case girder_moment_amplitudes_batch with
1-D shapes, itself checked against the §3 integral in test_girder.py), samples |M| at 100 points per
shortest period on [0, t_end] (both ends included) at every station, and polishes every sampled
local maximum within 1 % of the largest with a bounded Brent search (scipy, xatol 1e-12 s) on the
bracketing sample interval. Sampling misses at most (pi/100)^2/2 = 5e-4 of a peak, far inside the
1 % window, so the reference is the true maximum to ~1e-15 relative. peak_moment_batch is asserted
equal to it to 1e-11 relative (observed <= 2e-15) and its station exactly, except on the one case whose
peak the fixed two station/time passes stop short of (2.4e-5, asserted <= 1e-4; see that test).

Cases are built to reach the parts of the search the interior peaks of test_girder.py do not:
contacts cut (t_end given shorter than the contact) while the moment still rises, so the peak is at
t_end; cuts just after a local maximum, inside the last coarse-grid interval; a short contact whose
peak comes at 0.76 s, within the first second; many local maxima (three bending modes); and batches
of cases with per-case 2-D mass shapes in an order that is not their order of grid length, chunked;
a batch of as many cases as stations. The last tests check girder_moment_amplitudes_batch's choice
between its shared-shape fast path and the general one (mixed 1-D/2-D shapes, shared shapes with
case-dependent modes) against each case solved alone, and the closed upper bound of the P2 family.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from core.headon.analytical import fmax_batch
from core.headon.girder import (
    MOMENT_POINTS_PER_PERIOD,
    consistent_shape,
    girder_moment_amplitudes_batch,
    peak_moment_batch,
    station_grid,
)
from tests.conftest import arctic

X = station_grid(201)
R_WP = 0.95  # waterplane gyradius of the breadth shape
REL = 1e-11  # peak_moment_batch vs the polished brute-force maximum


def solve(kappas, r_th, modes, r_wp=R_WP):
    p = arctic(kappa=np.asarray(kappas, dtype=float), pitch_gyradius=np.asarray(r_th, dtype=float),
               waterplane_gyradius=np.asarray(r_wp, dtype=float), bending_modes=modes)
    _, modal, peak = fmax_batch(p, mass_distribution="consistent")
    return p, modal, peak


@lru_cache(maxsize=None)
def one_case_amplitudes(kappa, r_th, modes, r_wp=R_WP):
    """(J, G) moment amplitudes [N m] and omega_j [rad/s] of one case, solved alone, 1-D shapes."""
    p, modal, _ = solve([kappa], [r_th], modes, [r_wp])
    amp = girder_moment_amplitudes_batch(modal, X, consistent_shape(X, r_th, "r"), consistent_shape(X, r_wp, "r"),
                                         p.length_m, p.mass_kg, p.added_mass_heave, p.waterplane_area_m2)
    return amp[0], modal.omega_j[0]


def moment_history(amp, w, t):
    """|M(t_k, x_g)| = |sum_j amp[j, g] sin(w_j t_k)|, shape (T, G)."""
    return np.abs(np.sin(np.outer(t, w)) @ amp)


@lru_cache(maxsize=None)
def reference(kappa, r_th, modes, t_end, r_wp=R_WP):
    """brute_force_peak of one case solved alone, over [0, t_end]."""
    amp, w = one_case_amplitudes(kappa, r_th, modes, r_wp)
    return brute_force_peak(amp, w, t_end)


def brute_force_peak(amp, w, t_end):
    """(max |M| over [0, t_end] x stations, station index, time of it): dense samples, then Brent."""
    t = np.linspace(0.0, t_end, int(np.ceil(t_end * w.max() / (2 * np.pi) * 100)) + 2)
    mm = moment_history(amp, w, t)
    top = mm.max()
    best = (-1.0, -1, -1.0)
    for g in np.flatnonzero(mm.max(axis=0) >= 0.99 * top):
        col = np.r_[-np.inf, mm[:, g], -np.inf]
        for k in np.flatnonzero((col[1:-1] >= col[:-2]) & (col[1:-1] >= col[2:]) & (col[1:-1] >= 0.99 * top)):
            a, b = t[max(k - 1, 0)], t[min(k + 1, t.size - 1)]
            res = minimize_scalar(lambda s: -abs(float(np.sin(w * s) @ amp[:, g])), bounds=(a, b), method="bounded",
                                  options={"xatol": 1e-12})
            for s in (res.x, a, b, t[k]):  # Brent's best, and the samples (an end of the contact is one)
                v = abs(float(np.sin(w * s) @ amp[:, g]))
                if v > best[0]:
                    best = (v, int(g), float(s))
    return best


def assert_peaks_equal_brute_force(pm, px, refs):
    for i, (ref, g, _) in enumerate(refs):
        assert abs(pm[i] - ref) <= REL * ref, (i, pm[i], ref)
        assert px[i] == X[g], (i, px[i], X[g])


def batch_peaks(kappas, r_th, modes, t_end, r_wp=None, **kw):
    """peak_moment_batch of the cases solved together; per-case 2-D shapes when r_wp (a list) is given."""
    if r_wp is None:
        p, modal, _ = solve(kappas, r_th, modes)
        ms, bs = consistent_shape(X, r_th[0], "r"), consistent_shape(X, R_WP, "r")
    else:
        p, modal, _ = solve(kappas, r_th, modes, r_wp)
        ms = np.stack([consistent_shape(X, r, "r") for r in r_th])
        bs = np.stack([consistent_shape(X, r, "r") for r in r_wp])
    return peak_moment_batch(modal, t_end, X, ms, bs, p.length_m, p.mass_kg, p.added_mass_heave,
                             p.waterplane_area_m2, **kw)


def test_peak_at_the_end_of_a_cut_contact_while_the_moment_rises():
    """kappa 3 (contact 1.55 s, peak 0.76 s) cut at 0.35, 0.5 and 0.65 s, before its first maximum: the
    brute-force maximum is at t_end itself (asserted), and peak_moment_batch equals it (1e-11) without
    looking past t_end; kappa 0.3 cut at 5 s likewise (several local maxima before, the cut on a rise)."""
    cases = [(3.0, 0.35), (3.0, 0.5), (3.0, 0.65), (0.3, 5.0)]
    refs = []
    for kappa, te in cases:
        refs.append(reference(kappa, 0.83, 1, te))
        assert refs[-1][2] == pytest.approx(te, abs=1e-9), (kappa, te)  # the case is what its name says
    pm, px = batch_peaks([k for k, _ in cases], [0.83] * 4, 1, np.array([te for _, te in cases]))
    assert_peaks_equal_brute_force(pm, px, refs)


@pytest.mark.parametrize("fraction", [0.1, 0.45, 0.8])
def test_cut_just_after_the_peak_inside_the_last_coarse_interval(fraction):
    """t_end = t_peak + fraction * dt (dt = shortest period / MOMENT_POINTS_PER_PERIOD, the coarse grid step):
    the peak is interior but in the last coarse interval of the contact. Kappas 0.3 and 1.0, one mode."""
    kappas = [0.3, 1.0]
    p, modal, peak = solve(kappas, [0.83, 0.83], 1)
    t_end, refs = [], []
    for i, k in enumerate(kappas):
        _, w = one_case_amplitudes(k, 0.83, 1)
        dt = 2 * np.pi / w.max() / MOMENT_POINTS_PER_PERIOD
        t_end.append(reference(k, 0.83, 1, float(peak.contact_end_s[i]))[2] + fraction * dt)
        refs.append(reference(k, 0.83, 1, t_end[-1]))
        assert refs[-1][2] < t_end[-1] - 1e-3 * dt  # interior
    pm, px = batch_peaks(kappas, [0.83, 0.83], 1, np.array(t_end))
    assert_peaks_equal_brute_force(pm, px, refs)


def test_full_contacts_one_mode_including_a_peak_within_the_first_second():
    """Whole contacts (t_end from fmax_batch) of kappa 0.05 .. 3: kappa 3's peak comes at 0.76 s (< 1 s,
    asserted), the others' after several local maxima of comparable height."""
    kappas = [0.05, 0.3, 1.0, 3.0]
    p, modal, peak = solve(kappas, [0.83] * 4, 1)
    refs = []
    for i, k in enumerate(kappas):
        refs.append(reference(k, 0.83, 1, float(peak.contact_end_s[i])))
    assert refs[3][2] < 1.0
    pm, px = batch_peaks(kappas, [0.83] * 4, 1, peak.contact_end_s)
    assert_peaks_equal_brute_force(pm, px, refs)


def test_three_bending_modes_many_local_maxima():
    """Three bending modes (omega up to 27.7 rad/s, 15-31 local maxima of max_x |M| per contact), whole
    contacts of kappa 0.3, 1 and 3."""
    kappas = [0.3, 1.0, 3.0]
    p, modal, peak = solve(kappas, [0.83] * 3, 3)
    refs = []
    for i, k in enumerate(kappas):
        refs.append(reference(k, 0.83, 3, float(peak.contact_end_s[i])))
    pm, px = batch_peaks(kappas, [0.83] * 3, 3, peak.contact_end_s)
    assert_peaks_equal_brute_force(pm, px, refs)


def test_three_modes_cut_at_2_s_two_station_passes_leave_a_small_shortfall():
    """Kappa 1 with three modes cut at 2 s: the peak (0.870 s, station x' = 0.615) lies between the coarse
    stations, and the two Newton passes (coarse station, then the best station at the refined time) end on
    the right station but at the time of the previous pass's station: 2.4e-5 below the brute force
    (observed). Asserted: never above it (1e-11) and at most 1e-4 below, on the same station. A limit of
    the fixed two-pass search (docs/testing.md), not a tolerance of the others."""
    ref, g, t_ref = reference(1.0, 0.83, 3, 2.0)
    assert t_ref < 1.0
    pm, px = batch_peaks([1.0], [0.83], 3, 2.0)
    assert ref * (1 - 1e-4) <= pm[0] <= ref * (1 + REL)
    assert px[0] == X[g]


@pytest.mark.parametrize("chunk", [512, 3, 1])
def test_per_case_shapes_out_of_grid_length_order(chunk):
    """Per-case 2-D mass and breadth shapes (R_th 0.8, 0.9, 1.0, 1.2: the modes differ too; R_A2 0.9, 1.0,
    1.1, 0.95) for cases whose grid length
    t_end max(omega) is not in their order (kappas 0.3, 3, 0.05, 1: order 1, 3, 0, 2), in one chunk,
    chunks of 3 and of 1: each case's peak equals the brute force on its own amplitudes (1e-11)."""
    kappas, r_th, r_wp = [0.3, 3.0, 0.05, 1.0], [0.8, 0.9, 1.0, 1.2], [0.9, 1.0, 1.1, 0.95]
    p, modal, peak = solve(kappas, r_th, 1, r_wp)
    grid_len = peak.contact_end_s * modal.omega_j.max(axis=1)
    assert list(np.argsort(grid_len)) == [1, 3, 0, 2]
    refs = []
    for i, (k, r, ra) in enumerate(zip(kappas, r_th, r_wp)):
        refs.append(reference(k, r, 1, float(peak.contact_end_s[i]), ra))
    pm, px = batch_peaks(kappas, r_th, 1, peak.contact_end_s, r_wp, chunk=chunk)
    assert_peaks_equal_brute_force(pm, px, refs)


def test_mixed_1d_and_2d_shapes_equal_each_single_case():
    """girder_moment_amplitudes_batch with a shared 1-D mass shape and per-case 2-D breadth shapes (R_A2 0.9
    and 1.1), per-case 2-D mass shapes (R_th 0.85, 1.15, or twice 0.83 so that the modes are shared) with a
    1-D breadth: each case's amplitudes equal those of the case solved alone with 1-D shapes (1e-9 of its
    largest)."""
    kappas = [0.3, 1.0]
    for r_th, r_wp, mass_2d in (([0.83, 0.83], [0.9, 1.1], False), ([0.85, 1.15], [0.95, 0.95], True),
                                ([0.83, 0.83], [0.95, 0.95], True)):
        p, modal, _ = solve(kappas, r_th, 1, r_wp)
        ms_2d = np.stack([consistent_shape(X, r, "r") for r in r_th])
        bs_2d = np.stack([consistent_shape(X, r, "r") for r in r_wp])
        ms, bs = (ms_2d, bs_2d[0]) if mass_2d else (ms_2d[0], bs_2d)
        amp = girder_moment_amplitudes_batch(modal, X, ms, bs, p.length_m, p.mass_kg, p.added_mass_heave,
                                             p.waterplane_area_m2)
        for i, k in enumerate(kappas):
            one, _ = one_case_amplitudes(k, r_th[i], 1, r_wp[i])
            assert np.max(np.abs(amp[i] - one)) < 1e-9 * np.max(np.abs(one)), (r_th, r_wp, i)


@pytest.mark.parametrize("modes", [1, 2])
def test_shared_1d_shapes_with_case_dependent_modes_equal_each_single_case(modes):
    """1-D (shared) mass and breadth shapes but consistent modes that differ between the two cases (R_th
    0.85 and 1.15 in the solution): the shared-shape fast path must not use case 0's modes for case 1; each
    case equals the case solved alone with the same 1-D shapes (1e-9 of its largest amplitude)."""
    x = X
    ms, bs = consistent_shape(x, 1.0, "r"), consistent_shape(x, R_WP, "r")
    p, modal, _ = solve([0.3, 1.0], [0.85, 1.15], modes)
    assert not np.allclose(modal.system.mode_shapes[0], modal.system.mode_shapes[1], rtol=1e-3)
    amp = girder_moment_amplitudes_batch(modal, x, ms, bs, p.length_m, p.mass_kg, p.added_mass_heave,
                                         p.waterplane_area_m2)
    for i, (k, r) in enumerate(((0.3, 0.85), (1.0, 1.15))):
        p1, m1, _ = solve([k], [r], modes)
        one = girder_moment_amplitudes_batch(m1, x, ms, bs, p1.length_m, p1.mass_kg, p1.added_mass_heave,
                                             p1.waterplane_area_m2)[0]
        assert np.max(np.abs(amp[i] - one)) < 1e-9 * np.max(np.abs(one)), i


def test_consistent_shape_accepts_the_upper_coefficient_bound_itself():
    """R = 1.3416407864998738 gives c = 5 (R^2 - 1)/2 = 2.0 exactly in floating point (checked here): the
    closed limit of P2_COEFF_RANGE is accepted and the shape 1 + 2 P2 touches 0 at mid-length (1e-15)."""
    r = 1.3416407864998738
    assert 2.5 * (r * r - 1.0) == 2.0
    shape = consistent_shape(X, r, "f")
    assert abs(shape.min()) < 1e-15 and shape[100] == pytest.approx(0.0, abs=1e-15)


def test_the_peak_is_not_the_highest_coarse_sample():
    """Kappa 0.8605, one mode: two local maxima of max_x |M| of nearly equal height, and on the coarse grid
    the lower one has the higher sample (refining only the best sample ends 2.5e-3 low). peak_moment_batch
    refines several local maxima and equals the brute force (1e-11), on the right station."""
    p, modal, peak = solve([0.8605], [0.83], 1)
    ref = reference(0.8605, 0.83, 1, float(peak.contact_end_s[0]))
    pm, px = batch_peaks([0.8605], [0.83], 1, peak.contact_end_s)
    assert_peaks_equal_brute_force(pm, px, [ref])


def test_a_batch_with_as_many_cases_as_stations():
    """201 cases (kappa 2 .. 4, as many as the 201 stations of the modes' grid; grid length falls with kappa,
    so the cases are taken in reverse order): the stations are not subset with the cases. Cases 0, 100
    and 200 equal the brute force (1e-11), and all equal the run in chunks of 100 (1e-12)."""
    kappas = np.linspace(2.0, 4.0, X.size)
    p, modal, peak = solve(kappas, [0.83] * X.size, 1)
    assert modal.system.mode_grid.shape == (X.size,) and modal.system.n_cases == X.size
    ms, bs = consistent_shape(X, 0.83, "r"), consistent_shape(X, R_WP, "r")
    args = (modal, peak.contact_end_s, X, ms, bs, p.length_m, p.mass_kg, p.added_mass_heave, p.waterplane_area_m2)
    pm, px = peak_moment_batch(*args)
    pm100, px100 = peak_moment_batch(*args, chunk=100)
    np.testing.assert_allclose(pm, pm100, rtol=1e-12)
    np.testing.assert_array_equal(px, px100)
    idx = [0, 100, 200]
    refs = [reference(float(kappas[i]), 0.83, 1, float(peak.contact_end_s[i])) for i in idx]
    assert_peaks_equal_brute_force(pm[idx], px[idx], refs)
