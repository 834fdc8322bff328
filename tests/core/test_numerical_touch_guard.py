"""The free flight between contacts of the adaptive ram sees the next touch (core/headon/numerical/adaptive.py).

M.V. ARCTIC, rigid hull, C1 = 3 MPa, C2 = 0 (constant pressure), irreversible crushing, near 8 kn:
the ship loses contact and touches again several times. At 8.0 kn exactly, on one machine, the
loss of contact left delta 4e-16 m above the touch level u_p; delta then dipped below u_p and
rose again within the first solver step, so the touch event (at u_p itself) saw no upward
crossing: the ship passed the ice edge and the ram ran to the time cap (NumericalRamError; the
Figs 38-40 test at 8 kn failed there). The touch level has the reload's 1e-12 relative guard now.
Whether a given speed lands on such a rounding depends on the machine's libm, so this test runs
21 speeds across 7.9-8.1 kn: every ram ends, and Fmax is smooth in the speed (each value within
0.5 % of the straight line through its neighbours; Fmax changes ~2.5 % per 0.1 kn here).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from core.constants import KNOT
from core.headon.numerical import PressureLaw, simulate_ram
from tests.conftest import arctic

RIGID = dict(bending_modes=0, hull_stiffness_lambda=None)


def test_irreversible_constant_pressure_rams_near_8_kn_all_end_and_fmax_is_smooth():
    law = replace(PressureLaw(c1_pa=3.0e6), c2=0.0, kind="power")
    speeds = np.linspace(7.9, 8.1, 21)
    fmax, contacts = [], []
    for kn in speeds:
        r = simulate_ram(arctic(speed_m_s=kn * KNOT, **RIGID), law, crushing="irreversible", method="adaptive",
                         n_history=2, rtol=1e-9)
        fmax.append(r.fmax_n)
        contacts.append(r.n_contacts)
    f = np.array(fmax)
    assert max(contacts) >= 2  # the regime with free flights between contacts is the one tested
    mid = 0.5 * (f[:-2] + f[2:])
    assert np.max(np.abs(f[1:-1] / mid - 1.0)) < 5e-3
