"""3D shoulder impact ("Sii", TP 12734E section 4) and the 1D energy (Popov) estimate.

docs/theory.md §7 and docs/theory-shoulder.md. SI units throughout.
"""

from .model import (
    MAX_DURATION_S,
    MAX_STEPS,
    ShoulderCase,
    ShoulderInputError,
    ShoulderResult,
    SimulationCancelled,
    report_hull_case,
    simulate,
    simulate_adaptive,
    simulate_batch,
    stable_dt_bound_s,
    validate_case,
)
from .popov import PopovResult, popov_estimate

__all__ = [
    "MAX_DURATION_S",
    "MAX_STEPS",
    "PopovResult",
    "ShoulderCase",
    "ShoulderInputError",
    "ShoulderResult",
    "SimulationCancelled",
    "popov_estimate",
    "report_hull_case",
    "simulate",
    "simulate_adaptive",
    "simulate_batch",
    "stable_dt_bound_s",
    "validate_case",
]
