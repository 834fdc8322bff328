"""The chunking of core.studies.sweep.headon_sweep on inputs the other sweep tests do not reach: a
mass shape given with the parameters (the mode grid and a (G,) or (n, G) shape must not count as
cases, and a chunk takes its own rows of a per-case shape), one case per chunk, and what a cancel
says. The reference is core.headon.analytical.fmax_batch on the whole batch in one call (1e-14
relative: a batched solve may round differently by batch length). M.V. ARCTIC from tests.conftest."""

from __future__ import annotations

import numpy as np
import pytest

import core.studies.sweep as core_sweep
from core.headon.analytical import fmax_batch
from core.headon.girder import station_grid
from core.studies.sweep import MODAL_SHARE, SweepCancelled, headon_sweep
from tests.conftest import arctic

N = 7  # cases; the mode grid has 201 stations, so a grid or shape counted as cases would show
X = station_grid(201)


def _shape_1d():
    return 1.0 + 0.4 * (1.5 * (2 * X - 1) ** 2 - 0.5)  # 1 + c P2, c = 0.4


def _shape_2d():
    c = np.linspace(-0.5, 0.8, N)[:, None]
    return 1.0 + c * (1.5 * (2 * X - 1) ** 2 - 0.5)


@pytest.mark.parametrize("shape", [_shape_1d, _shape_2d], ids=["shared (G,) shape", "per-case (n, G) shape"])
def test_a_sweep_with_a_given_mass_shape_in_chunks_equals_one_fmax_batch_call(shape):
    """7 speeds, two bending modes orthogonalised against a mass shape given with the parameters, shared (G,)
    or one per case (n, G), G = 201: the sweep in roots chunks of 3 and peak chunks of 2 gives Fmax, its time
    and the contact end of one fmax_batch call (1e-14), with 7 cases (not 201)."""
    params = arctic(speed_m_s=np.linspace(1.0, 7.0, N), bending_modes=2, mode_mass_shape=shape(), mode_grid=X)
    _, _, peak = fmax_batch(params)
    got = headon_sweep(params, modal_chunk=3, chunk=2)
    assert got["fmax_n"].shape == (N,)
    np.testing.assert_allclose(got["fmax_n"], peak.fmax_n, rtol=1e-14, atol=0)
    np.testing.assert_allclose(got["time_of_max_s"], peak.time_of_max_s, rtol=1e-14, atol=0)
    np.testing.assert_allclose(got["contact_end_s"], peak.contact_end_s, rtol=1e-14, atol=0)


def test_the_per_case_shapes_reach_their_own_cases():
    """The premise of the test above: the 7 per-case shapes give 7 different answers at one speed (a chunk that
    took the wrong rows of the shape would change them)."""
    params = arctic(speed_m_s=np.full(N, 4.0), bending_modes=2, mode_mass_shape=_shape_2d(), mode_grid=X)
    got = headon_sweep(params, modal_chunk=3, chunk=2)
    assert np.unique(got["fmax_n"]).size == N
    _, _, one = fmax_batch(arctic(speed_m_s=4.0, bending_modes=2, mode_mass_shape=_shape_2d()[5], mode_grid=X))
    np.testing.assert_allclose(got["fmax_n"][5], one.fmax_n[0], rtol=1e-14, atol=0)


def test_one_case_per_chunk_reports_progress_after_every_case():
    """Chunks of one case in both phases: progress after each of the 7 roots chunks (MODAL_SHARE k / 7) and each
    of the 7 peak chunks (MODAL_SHARE + (1 - MODAL_SHARE) k / 7), ending at exactly 1; the numbers equal one call."""
    params = arctic(speed_m_s=np.linspace(1.0, 7.0, N))
    seen = []
    got = headon_sweep(params, modal_chunk=1, chunk=1, progress=seen.append)
    expected = [MODAL_SHARE * k / N for k in range(1, N + 1)] + [MODAL_SHARE + (1 - MODAL_SHARE) * k / N for k in range(1, N + 1)]
    assert seen == pytest.approx(expected, rel=1e-15)
    assert seen[-1] == 1.0
    _, _, peak = fmax_batch(params)
    np.testing.assert_allclose(got["fmax_n"], peak.fmax_n, rtol=1e-14, atol=0)


@pytest.mark.parametrize(("asks", "message"), [
    (1, "sweep of 7 cases cancelled: roots of 0 cases done"),  # before the first roots chunk
    (3, "sweep of 7 cases cancelled: roots of 6 cases done"),
    (4, "sweep of 7 cases cancelled: roots of all cases, peak search of 0 done"),
])
def test_a_cancelled_sweep_says_how_far_it_got(asks, message):
    """Roots chunks of 3 (asks 1-3 before cases 0, 3, 6), then one peak chunk of 7 (ask 4): True at the k-th ask
    raises SweepCancelled naming the cases done in each phase."""
    params = arctic(speed_m_s=np.linspace(1.0, 7.0, N))
    calls = []

    def hook():
        calls.append(1)
        return len(calls) >= asks

    with pytest.raises(SweepCancelled) as exc:
        headon_sweep(params, modal_chunk=3, should_cancel=hook)
    assert str(exc.value) == message


def test_a_sweep_of_as_many_cases_as_grid_stations_keeps_the_shared_grid_and_shape_whole():
    """201 speeds with a shared (G,) mass shape on the 201-station grid: the grid and the shape have the batch's
    length but are not per-case arrays, so a roots chunk of 50 must not slice them; Fmax, its time and the
    contact end equal one fmax_batch call (1e-14)."""
    n = X.size
    params = arctic(speed_m_s=np.linspace(1.0, 7.0, n), bending_modes=2, mode_mass_shape=_shape_1d(), mode_grid=X)
    _, _, peak = fmax_batch(params)
    got = headon_sweep(params, modal_chunk=50)
    np.testing.assert_allclose(got["fmax_n"], peak.fmax_n, rtol=1e-14, atol=0)
    np.testing.assert_allclose(got["time_of_max_s"], peak.time_of_max_s, rtol=1e-14, atol=0)
    np.testing.assert_allclose(got["contact_end_s"], peak.contact_end_s, rtol=1e-14, atol=0)


def test_peak_chunks_partition_the_batch_in_order_of_grid_length(monkeypatch):
    """The docstring's grouping: 23 cases (shuffled speeds and stiffnesses, two bending modes) in peak chunks of 5 are
    searched in ascending order of omega_max / omega_min (the grid length a case needs; ties in input order), every
    case once, and each answer equals one fmax_batch call (1e-14)."""
    rng = np.random.default_rng(4)
    params = arctic(speed_m_s=rng.uniform(1.0, 7.0, 23), keq_n_m=rng.uniform(2e6, 5e7, 23), bending_modes=2)
    inner, seen = core_sweep._peak_chunk, []

    def spy(omega_j, b_j):
        seen.append(omega_j.copy())
        return inner(omega_j, b_j)

    monkeypatch.setattr(core_sweep, "_peak_chunk", spy)
    got = headon_sweep(params, chunk=5)
    _, modal, peak = fmax_batch(params)
    ratio = modal.omega_j.max(axis=1) / modal.omega_j.min(axis=1)
    assert [c.shape[0] for c in seen] == [5, 5, 5, 5, 3]
    searched = np.concatenate([c.max(axis=1) / c.min(axis=1) for c in seen])
    np.testing.assert_array_equal(searched, ratio[np.argsort(ratio, kind="stable")])
    np.testing.assert_allclose(got["fmax_n"], peak.fmax_n, rtol=1e-14, atol=0)
