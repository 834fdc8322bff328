"""Limits of the numerical ram: step resolution, time and segment caps, crushing modes, and their checks."""

from __future__ import annotations

import numpy as np

from core.errors import PhysicalInputError

__all__ = [
    "MIN_STEPS_PER_PERIOD", "DEFAULT_STEPS_PER_PERIOD", "MAX_TIME_CAP_S", "DEFAULT_TIME_MULTIPLE", "MAX_SEGMENTS",
    "CRUSHING_MODES", "CANCEL_POLL_STEPS", "NumericalRamError", "RamCancelled", "check_crushing", "check_dt",
    "poll_cancel", "time_cap",
]

#: dt must resolve the fastest period (elastic bounce or highest oscillator) by this many steps.
MIN_STEPS_PER_PERIOD = 20
#: default RK4 step: this many steps per fastest period.
DEFAULT_STEPS_PER_PERIOD = 32
#: hard cap on simulated time [s] and default multiple of the analytical contact duration.
MAX_TIME_CAP_S = 600.0
DEFAULT_TIME_MULTIPLE = 10.0
MAX_SEGMENTS = 20_000

CRUSHING_MODES = ("irreversible", "two-way")
#: ``should_cancel()`` is polled every this many RK4 steps or adaptive right-hand-side evaluations
CANCEL_POLL_STEPS = 256


class NumericalRamError(PhysicalInputError):
    """The simulated ram did not finish (duration cap or segment cap exceeded)."""


class RamCancelled(Exception):
    """Raised when ``should_cancel()`` returned True during a numerical ram; no result."""


def poll_cancel(should_cancel, t_s: float) -> None:
    """Raise :class:`RamCancelled` when the hook ``should_cancel`` (or None) says so; ``t_s`` simulated time [s]."""
    if should_cancel is not None and should_cancel():
        raise RamCancelled(f"numerical ram cancelled at t = {t_s:.4g} s")


def check_crushing(crushing: str):
    """Raise PhysicalInputError unless ``crushing`` is one of CRUSHING_MODES."""
    if crushing not in CRUSHING_MODES:
        raise PhysicalInputError("crushing", "crushing must be 'irreversible' or 'two-way'")


def check_dt(dt_s, t_fast):
    """Raise PhysicalInputError unless 0 < dt_s <= min(t_fast) / MIN_STEPS_PER_PERIOD [s] (None: default step)."""
    if dt_s is None:
        return
    if not np.isfinite(dt_s) or dt_s <= 0.0:
        raise PhysicalInputError("dt_s", "the time step must be positive [s]")
    lim = float(np.min(t_fast)) / MIN_STEPS_PER_PERIOD
    if dt_s > lim:
        raise PhysicalInputError(
            "dt_s",
            f"dt = {dt_s:.4g} s is too coarse: the elastic bounce / fastest period is {float(np.min(t_fast)):.4g} s, "
            f"so dt must be at most period/{MIN_STEPS_PER_PERIOD} = {lim:.4g} s",
        )


def time_cap(max_time_s, analytical_end):
    """Simulated-time cap [s]: given, or DEFAULT_TIME_MULTIPLE x the analytical contact duration in [30, 600] s."""
    if max_time_s is None:
        return float(min(MAX_TIME_CAP_S, max(30.0, DEFAULT_TIME_MULTIPLE * float(np.max(analytical_end)))))
    if not np.isfinite(max_time_s) or max_time_s <= 0.0:
        raise PhysicalInputError("max_time_s", "the simulated-time cap must be positive [s]")
    return float(max_time_s)
