"""The cooperative-cancel hooks of core (issue 13): ``should_cancel`` of the analytical sweep (between
chunks), the floe-size study (through the sweep) and the numerical ram (every CANCEL_POLL_STEPS RK4
steps or adaptive right-hand-side evaluations). Chunking must not change a number: chunked sweeps
are compared with one vectorised call (tolerance 1e-14 relative: the batched eigen-solve of the
consistent modes may round differently by batch length, by 1 ulp; observed <= 6e-16). A hook that
never fires changes nothing (bitwise). M.V. ARCTIC from tests.conftest."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import core.studies.sweep as core_sweep
from core.headon.analytical import CrushingLaw
from core.headon.numerical import PressureLaw, RamCancelled, simulate_ram, simulate_ram_batch
from core.headon.numerical.limits import CANCEL_POLL_STEPS
from core.headon.system import FloeParams
from core.studies.floe_size import FloeSizeDistribution, floe_size_design_force
from core.studies.sweep import SweepCancelled, headon_sweep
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


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("mass_distribution", ["uniform", "consistent"])
def test_chunked_sweep_equals_one_vectorised_call_to_rounding(case, mass_distribution):
    one = headon_sweep(CASES[case], mass_distribution=mass_distribution, chunk=10**6)
    chunked = headon_sweep(CASES[case], mass_distribution=mass_distribution, chunk=64)
    assert one.keys() == chunked.keys()
    for k in one:
        np.testing.assert_allclose(chunked[k], one[k], rtol=1e-14, atol=0.0, err_msg=k)


def test_chunked_law_only_sweep_equals_one_call_to_rounding():
    """A sweep of C1 alone (the ship fixed): the law is chunked, the ship's solution broadcast."""
    law = CrushingLaw(c1_pa=RNG.uniform(1e6, 6e6, N), c2=0.3)
    params = arctic()
    one = headon_sweep(params, crushing=law, chunk=10**6)
    chunked = headon_sweep(params, crushing=law, chunk=64)
    assert chunked["c2_factor"].shape == (N,)
    for k in one:
        np.testing.assert_allclose(chunked[k], one[k], rtol=1e-14, atol=0.0, err_msg=k)


def test_sweep_polls_before_each_chunk_and_stops_at_the_first_true(monkeypatch):
    """The hook is asked before chunk 1, 2, 3; True at the third ask: two chunks computed, SweepCancelled,
    progress reported after each computed chunk (64/197, 128/197)."""
    computed, asked, seen = [], [], []
    inner = core_sweep._sweep_chunk
    monkeypatch.setattr(core_sweep, "_sweep_chunk", lambda *a, **k: computed.append(1) or inner(*a, **k))

    def hook():
        asked.append(1)
        return len(asked) >= 3

    with pytest.raises(SweepCancelled):
        headon_sweep(CASES["speed_and_stiffness"], chunk=64, should_cancel=hook, progress=seen.append)
    assert len(asked) == 3 and len(computed) == 2
    assert seen == [64 / N, 128 / N]


def test_sweep_with_a_hook_that_never_fires_gives_the_same_numbers_and_full_progress():
    seen = []
    ref = headon_sweep(CASES["speed_and_stiffness"], chunk=64)
    got = headon_sweep(CASES["speed_and_stiffness"], chunk=64, should_cancel=lambda: False, progress=seen.append)
    assert all(np.array_equal(ref[k], got[k]) for k in ref)
    assert seen == [64 / N, 128 / N, 192 / N, 1.0]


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
