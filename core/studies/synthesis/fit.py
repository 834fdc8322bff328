"""The log-space least-squares fit and its error percentiles (docs/theory.md section 10).

ln F = ln C + sum_k e_k ln t_k, accumulated block by block as the R factor of a tall-skinny QR of
[1, ln t - x_ref | ln F - y_ref] (numerically lstsq on all rows), and the exact order statistics of the
residuals r = ln F_exact - ln F_rule (np.percentile with overwrite_input: no copy).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from core.headon.system import PhysicalInputError

#: A term is refused as constant when ptp(ln t) <= TERM_SPREAD_MIN * (1 + max |ln t|).
TERM_SPREAD_MIN = 1e-9


@dataclass(frozen=True)
class ErrorPercentiles:
    """Distribution of e = 100 (F_rule / F_exact - 1) [%] over the fitted samples."""

    min: float
    p5: float
    p50: float
    p95: float
    max: float


def _percentiles_of_error(r: np.ndarray) -> ErrorPercentiles:
    """e = 100 (exp(-r) - 1) percentiles from residuals r = ln F_exact - ln F_rule (partitions r in place).

    e is decreasing in r, so e's p-th percentile is the map of r's (100 - p)-th.
    """
    q = np.percentile(r, [0.0, 5.0, 50.0, 95.0, 100.0], overwrite_input=True).astype(float)
    e = 100.0 * np.expm1(-q)
    return ErrorPercentiles(min=float(e[4]), p5=float(e[3]), p50=float(e[2]), p95=float(e[1]), max=float(e[0]))


def _check_spread(terms, log_values, lmin, lmax) -> None:
    """Refuse a term whose logarithm does not vary: ptp(ln t) <= TERM_SPREAD_MIN (1 + max |ln t|)."""
    if log_values is not None:
        lmin, lmax = np.min(log_values, axis=0), np.max(log_values, axis=0)
    for t, lo, hi in zip(terms, lmin, lmax):
        if not np.isfinite(lo) or hi - lo <= TERM_SPREAD_MIN * (1.0 + max(abs(lo), abs(hi))):
            raise PhysicalInputError("terms", f"term {t!r} does not vary over these ranges and cannot be fitted; "
                                              "drop it or widen a range it depends on")
