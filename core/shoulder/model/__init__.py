"""The 3D shoulder-impact ("Sii") time-domain model of TP 12734E section 4.3.

docs/theory.md §7 (summary) and docs/theory-shoulder.md (full construction). 20 states (Table 5):

    y0/y1 surge x, x'      y2/y3 sway y, y'      y4/y5 heave z, z'
    y6/y7 roll phi, phi'   y8/y9 pitch theta, theta'   y10/y11 yaw psi, psi'
    y12/y13 floe u, u'     y14/y15 floe w, w'    y16/y17 floe pitch Phi, Phi'
    y18 maximum penetration into the ice (integrated from velpen, section 4.3.8)
    y19 penetration velocity (zero derivative; kept for the layout of Table 5)

plus two bookkeeping states integrated alongside (not in the report): y20 the work done by the
contact force on the bodies (crushing + elastic layer + friction) [J] and y21 the drag work [J],
so that the energy balance can be checked.

Integration: classical fixed-step RK4 (Mathcad ``rkfixed``), vectorised over a batch axis
(state array shape (22, N)); an adaptive scipy ``solve_ivp`` path is the cross-check.
Inside core everything is SI: m, s, N, kg, rad.

Modules (one idea each): ``case`` (inputs, limits), ``validation`` (input checks, stable step),
``params`` (per-case arrays), ``dynamics`` (right-hand side, energies), ``rk4`` (fixed-step batch),
``adaptive`` (solve_ivp cross-check), ``results`` (result record, peak post-processing).
"""

from __future__ import annotations

from .adaptive import simulate_adaptive
from .case import MAX_DURATION_S, MAX_STEPS, N_STATES, ShoulderCase, ShoulderInputError, SimulationCancelled, report_hull_case
from .results import ShoulderResult
from .rk4 import simulate, simulate_batch
from .validation import stable_dt_bound_s, validate_case

__all__ = [
    "ShoulderCase",
    "ShoulderResult",
    "ShoulderInputError",
    "SimulationCancelled",
    "simulate",
    "simulate_batch",
    "simulate_adaptive",
    "stable_dt_bound_s",
    "validate_case",
    "report_hull_case",
    "MAX_STEPS",
    "MAX_DURATION_S",
    "N_STATES",
]
