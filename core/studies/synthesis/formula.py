"""The rule's formula F = C prod_k t_k^e_k [SI] (docs/theory.md section 10) and eq 61 in its terms."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

#: eq 61 (core.headon.one_line.one_line_fmax_n) in the terms of this module: 0.766 kappa^0.4 sin^0.2 beta sqrt(M rho_w g Awp) v
EQ61_COEFFICIENT = 0.766
EQ61_EXPONENTS = {"kappa": 0.4, "sin_stem_angle": 0.2, "displacement_buoyancy": 0.5, "speed_m_s": 1.0}


def rule_value(coefficient: float, exponents: Sequence[float], term_matrix: np.ndarray) -> np.ndarray:
    """F_rule = C prod_k t_k^e_k for term values (n, K) [SI] -> (n,) [N or N m]."""
    return coefficient * np.exp(np.log(term_matrix) @ np.asarray(exponents, dtype=float))


def format_formula(target: str, terms: Sequence[str], coefficient: float, exponents: Sequence[float]) -> str:
    """Human-readable rule, e.g. 'F [N] = 0.0067 * kappa^0.4012 * ...' (SI terms)."""
    unit = "M [N m]" if target == "moment_peak_nm" else "F [N]"
    parts = [f"{coefficient:.6g}"] + [f"{t}^{e:.4f}" for t, e in zip(terms, exponents)]
    return f"{unit} = " + " * ".join(parts)
