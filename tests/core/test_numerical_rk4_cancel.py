"""core/headon/numerical/rk4.py: should_cancel() is polled every CANCEL_POLL_STEPS RK4 steps, and True raises
RamCancelled naming the simulated time of that poll (surge-only linear ram of test_numerical_solvers.py)."""

from __future__ import annotations

import pytest

from core.headon.numerical import rk4
from core.headon.numerical.limits import RamCancelled
from core.headon.numerical.rk4 import simulate_rk4
from tests.core.test_numerical_solvers import A_LIN, DT, K_ICE, _arr, surge_dof


def test_rk4_cancel_hook_is_polled_every_cancel_poll_steps_steps(monkeypatch):
    """Poll interval set to 16 steps: polls at steps 0, 16, 32, ... of the n_steps taken, i.e.
    (n_steps - 1) // 16 + 1 of them; a hook that says True at its second poll cancels at t = 16 dt."""
    monkeypatch.setattr(rk4, "CANCEL_POLL_STEPS", 16)
    polls = []

    def count():
        polls.append(1)
        return False

    out = simulate_rk4(surge_dof(), *_arr(A_LIN, 1.0, K_ICE), "two-way", DT, 30.0, should_cancel=count)
    assert out["n_steps"] > 32
    assert len(polls) == (out["n_steps"] - 1) // 16 + 1

    def second():
        polls.append(1)
        return len(polls) == 2

    polls.clear()
    with pytest.raises(RamCancelled, match=f"t = {16 * DT:.4g} s"):
        simulate_rk4(surge_dof(), *_arr(A_LIN, 1.0, K_ICE), "irreversible", DT, 30.0, should_cancel=second)
    assert len(polls) == 2
