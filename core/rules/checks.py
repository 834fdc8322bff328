"""Argument checks shared by the UR I2 formulas (raise :class:`core.errors.RuleInputError`)."""

from __future__ import annotations

import math
from typing import Any

from core.constants import DEG
from core.errors import RuleInputError


def finite(field: str, value: Any) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise RuleInputError(field, f"must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise RuleInputError(field, f"must be finite, got {value!r}")
    return v


def positive(field: str, value: Any) -> float:
    v = finite(field, value)
    if v <= 0.0:
        raise RuleInputError(field, f"must be > 0, got {v!r}")
    return v


def angle_open(field: str, value: Any, hi_rad: float = 0.5 * math.pi, hi_inclusive: bool = False) -> float:
    """An angle [rad] in (0, hi_rad) (or (0, hi_rad]); messages quote degrees."""
    v = finite(field, value)
    ok = 0.0 < v <= hi_rad if hi_inclusive else 0.0 < v < hi_rad
    if not ok:
        bracket = "]" if hi_inclusive else ")"
        raise RuleInputError(field, f"must be in (0, {round(hi_rad / DEG, 10):g}{bracket} deg, got {round(v / DEG, 10)!r} deg")
    return v
