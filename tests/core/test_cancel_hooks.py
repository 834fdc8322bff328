"""The cooperative-cancel hooks of core (issue 13): ``should_cancel`` of the analytical sweep (between
chunks), the floe-size study (through the sweep) and the numerical ram (every CANCEL_POLL_STEPS RK4
steps or adaptive right-hand-side evaluations). Chunking must not change a number: the sweep is
compared with core.headon.analytical.fmax_batch, one vectorised call (bitwise with the default
chunks, which group the peak search as find_peak does; 1e-14 relative with other chunks: the batched
solve may round differently by batch length, by 1 ulp). A hook that never fires changes nothing
(bitwise). M.V. ARCTIC from tests.conftest."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import core.studies.sweep as core_sweep
from core.headon.analytical import CrushingLaw, fmax_batch
from core.headon.numerical import (
    PressureLaw,
    RamCancelled,
    simulate_ram,
    simulate_ram_batch,
)
from core.headon.numerical.limits import CANCEL_POLL_STEPS
from core.headon.system import FloeParams
from core.studies.floe_size import FloeSizeDistribution, floe_size_design_force
from core.studies.sweep import MODAL_SHARE, SweepCancelled, headon_sweep
from tests.conftest import arctic

RNG = np.random.default_rng(13)
N = 3 * 64 + 5  # three full chunks of 64 and a short one


def _cases():
    return {
        "speed_and_stiffness": arctic(speed_m_s=RNG.uniform(0.5, 6.0, N), keq_n_m=RNG.uniform(2e6, 5e7, N)),
        "finite_floe_diameters": arctic(floe=FloeParams(diameter_m=RNG.uniform(20.0, 500.0, N), thickness_m=2.0)),
        "three_modes_stem_angle": arctic(bending_modes=3, stem_angle_rad=np.radians(RNG.uniform(20.0, 40.0, N))),
    }


CASES = _cases()


def _reference(params, mass_distribution):
    """fmax_batch (one call): Fmax, its time, contact end, and the frequencies in ascending order."""
    system, modal, peak = fmax_batch(params, mass_distribution=mass_distribution)
    return {"fmax_n": peak.fmax_n, "time_of_max_s": peak.time_of_max_s, "contact_end_s": peak.contact_end_s,
            "fmax_vertical_n": system.g_mu1 * peak.fmax_n, "frequency_hz": np.sort(modal.omega_j, axis=1) / (2 * np.pi)}


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("mass_distribution", ["uniform", "consistent"])
def test_chunked_sweep_equals_one_fmax_batch_call(case, mass_distribution):
    ref = _reference(CASES[case], mass_distribution)
    default = headon_sweep(CASES[case], mass_distribution=mass_distribution)
    small = headon_sweep(CASES[case], mass_distribution=mass_distribution, chunk=64, modal_chunk=50)
    for k in ref:
        assert np.array_equal(default[k], ref[k]), k
        np.testing.assert_allclose(small[k], ref[k], rtol=1e-14, atol=0.0, err_msg=k)


def test_chunked_law_only_sweep_equals_one_call_to_rounding():
    """A sweep of C1 alone (the ship fixed): the law is chunked, the ship's solution broadcast."""
    law = CrushingLaw(c1_pa=RNG.uniform(1e6, 6e6, N), c2=0.3)
    params = arctic()
    one = headon_sweep(params, crushing=law, chunk=10**6)
    chunked = headon_sweep(params, crushing=law, chunk=64, modal_chunk=50)
    assert chunked["c2_factor"].shape == (N,)
    for k in one:
        np.testing.assert_allclose(chunked[k], one[k], rtol=1e-14, atol=0.0, err_msg=k)


def _counting(monkeypatch):
    computed = []
    for name in ("_modal_chunk", "_peak_chunk"):
        inner = getattr(core_sweep, name)
        monkeypatch.setattr(core_sweep, name, lambda *a, _n=name, _f=inner, **k: computed.append(_n) or _f(*a, **k))
    return computed


@pytest.mark.parametrize("k, computed_before_stop", [
    (1, []),
    (2, ["_modal_chunk"]),
    (4, ["_modal_chunk", "_peak_chunk", "_peak_chunk"]),
])
def test_sweep_polls_before_each_chunk_and_stops_at_the_first_true(monkeypatch, k, computed_before_stop):
    """One roots chunk (all 197 cases), then peak chunks of 64: the hook is asked before each chunk; True
    at the k-th ask raises SweepCancelled with only the chunks before it computed; progress after each
    computed chunk: MODAL_SHARE, then MODAL_SHARE + (1 - MODAL_SHARE) x cases done / cases."""
    computed, asked, seen = _counting(monkeypatch), [], []

    def hook():
        asked.append(1)
        return len(asked) >= k

    with pytest.raises(SweepCancelled):
        headon_sweep(CASES["speed_and_stiffness"], chunk=64, should_cancel=hook, progress=seen.append)
    assert len(asked) == k and computed == computed_before_stop
    expected = [MODAL_SHARE, MODAL_SHARE + (1 - MODAL_SHARE) * 64 / N, MODAL_SHARE + (1 - MODAL_SHARE) * 128 / N]
    assert seen == pytest.approx(expected[: len(computed)], rel=1e-15)


def test_sweep_with_a_hook_that_never_fires_gives_the_same_numbers_and_full_progress(monkeypatch):
    seen = []
    ref = headon_sweep(CASES["speed_and_stiffness"], chunk=64)
    computed = _counting(monkeypatch)
    got = headon_sweep(CASES["speed_and_stiffness"], chunk=64, should_cancel=lambda: False, progress=seen.append)
    assert all(np.array_equal(ref[k], got[k]) for k in ref)
    assert computed == ["_modal_chunk"] + ["_peak_chunk"] * 4
    assert seen == pytest.approx([MODAL_SHARE] + [MODAL_SHARE + (1 - MODAL_SHARE) * c / N for c in (64, 128, 192, N)],
                                 rel=1e-15)
    assert seen[-1] == 1.0


def test_floe_size_study_stops_at_its_hook():
    params = replace(arctic(), floe=FloeParams(diameter_m=100.0, thickness_m=2.0))
    dist = FloeSizeDistribution(kind="power_law", d_min_m=5.0, exponent=1.5)
    with pytest.raises(SweepCancelled):
        floe_size_design_force(params, dist, impacts=1000, exceedance_probability=0.01, should_cancel=lambda: True)
    ref = floe_size_design_force(params, dist, impacts=1000, exceedance_probability=0.01)
    got = floe_size_design_force(params, dist, impacts=1000, exceedance_probability=0.01, should_cancel=lambda: False)
    assert got.design_force_n == ref.design_force_n


LAW = PressureLaw(c1_pa=3.0e6, c2=0.0)


@pytest.mark.parametrize("method", ["rk4", "adaptive"])
def test_numerical_ram_stops_at_its_hook(method):
    with pytest.raises(RamCancelled):
        simulate_ram(arctic(), LAW, method=method, should_cancel=lambda: True)


def test_rk4_ram_polls_every_cancel_poll_steps_and_keeps_its_numbers():
    """A hook that never fires: same Fmax as without it (bitwise), asked once per CANCEL_POLL_STEPS
    steps (ceil(n_steps / CANCEL_POLL_STEPS) times; the last step may end the ram)."""
    asked = []
    ref = simulate_ram(arctic(), LAW, method="rk4")
    got = simulate_ram(arctic(), LAW, method="rk4", should_cancel=lambda: asked.append(1) or False)
    assert got.fmax_n == ref.fmax_n and got.n_steps == ref.n_steps
    assert len(asked) == -(-ref.n_steps // CANCEL_POLL_STEPS)


def test_adaptive_ram_is_asked_during_the_integration_and_keeps_its_numbers():
    asked = []
    ref = simulate_ram(arctic(), LAW, method="adaptive", rtol=1e-8)
    got = simulate_ram(arctic(), LAW, method="adaptive", rtol=1e-8, should_cancel=lambda: asked.append(1) or False)
    assert got.fmax_n == ref.fmax_n
    assert len(asked) >= 1


def test_numerical_batch_stops_at_its_hook_after_the_first_poll():
    params = arctic(speed_m_s=np.array([1.0, 2.0, 3.0]))
    asked = []
    with pytest.raises(RamCancelled):
        simulate_ram_batch(params, LAW, should_cancel=lambda: asked.append(1) or len(asked) >= 2)
    assert len(asked) == 2


@pytest.mark.parametrize(("ask", "message"), [
    (1, "sweep of 2001 cases cancelled: roots of 0 cases done"),  # the sweep over the diameter grid
    (3, "sweep of 1 cases cancelled: roots of 0 cases done"),  # the infinite-ice sweep after it (2 asks before)
])
def test_floe_size_study_passes_its_hook_to_both_sweeps(ask, message):
    """The study runs two sweeps, over its 2001 diameters (one roots and one peak chunk: asks 1 and 2) and for
    infinite ice (ask 3): a hook that fires at the k-th ask stops the sweep it was asked by."""
    params = replace(arctic(), floe=FloeParams(diameter_m=100.0, thickness_m=2.0))
    dist = FloeSizeDistribution(kind="power_law", d_min_m=5.0, exponent=1.5)
    asked = []

    def hook():
        asked.append(1)
        return len(asked) == ask

    with pytest.raises(SweepCancelled) as exc:
        floe_size_design_force(params, dist, impacts=1000, exceedance_probability=0.01, should_cancel=hook)
    assert str(exc.value) == message
