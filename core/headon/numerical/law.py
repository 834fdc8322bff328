"""Ice pressure law of the numerical ram (eqs 5, 11, 38, 64-65) and the analytical reference (eqs 38-42, 66, 70)."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from core.contact import crushing_coefficient, equivalent_stiffness_n_m
from core.errors import PhysicalInputError
from core.headon.analytical import fmax_batch
from core.headon.energy import c2_correction_factor, normal_kinetic_energy_j
from core.headon.system import HeadOnParams

__all__ = ["PressureLaw", "law_arrays", "analytical_reference"]


@dataclass(frozen=True)
class PressureLaw:
    """Ice pressure law of the numerical ram (eqs 64-65) with the elastic ice in series (eq 5).

    ``kind='power'``: p = C1 A^-C2, F = a u^(2 (1 - C2)) (eq 65); ``kind='constant'``: p = p0 = c1_pa on
    the nominal area, which is the power law with C2 = 0 (c2 is then ignored). Fields may be arrays
    (batch use). ``elastic_stiffness_n_m`` is k_ice [N/m] (docs/theory.md §1: about 20 GN/m).
    """

    c1_pa: float | np.ndarray
    c2: float | np.ndarray = 0.5
    elastic_stiffness_n_m: float | np.ndarray = 20.0e9
    kind: str = "power"

    @property
    def effective_c2(self):
        return 0.0 if self.kind == "constant" else self.c2

    @classmethod
    def linear_from_keq(cls, keq_n_m, waterline_angle_rad, stem_angle_rad, elastic_stiffness_n_m=20.0e9):
        """C2 = 0.5 law whose series stiffness equals keq [N/m]: C1 G1 = 1 / (1/keq - 1/k_ice) (eqs 11, 38); angles [rad], k_ice [N/m]."""
        from core.contact import crushing_g1

        if np.any(np.asarray(keq_n_m) >= np.asarray(elastic_stiffness_n_m)):
            raise PhysicalInputError("law.keq_n_m", "keq must be below the elastic ice stiffness k_ice")
        k_crush = 1.0 / (1.0 / np.asarray(keq_n_m, dtype=float) - 1.0 / np.asarray(elastic_stiffness_n_m, dtype=float))
        c1 = k_crush / crushing_g1(waterline_angle_rad, stem_angle_rad)
        return cls(c1_pa=c1 if np.ndim(c1) else float(c1), c2=0.5, elastic_stiffness_n_m=elastic_stiffness_n_m)



def law_arrays(law: PressureLaw, params: HeadOnParams, n: int):
    """Validated law arrays (n,): crushing coefficient a (eq 65) [N/m^expo], expo = 2 (1 - C2), k_ice [N/m],
    C1 [Pa], C2, alpha, beta [rad]."""
    if law.kind not in ("power", "constant"):
        raise PhysicalInputError("law.kind", "law kind must be 'power' or 'constant'")
    c1 = np.broadcast_to(np.atleast_1d(np.asarray(law.c1_pa, dtype=float)), (n,))
    c2 = np.broadcast_to(np.atleast_1d(np.asarray(law.effective_c2, dtype=float)), (n,))
    k = np.broadcast_to(np.atleast_1d(np.asarray(law.elastic_stiffness_n_m, dtype=float)), (n,))
    name = "law.c1_pa" if law.kind == "power" else "law.pressure_pa"
    if np.any(~np.isfinite(c1)) or np.any(c1 <= 0.0):
        raise PhysicalInputError(name, "the ice pressure (C1 or p0) must be positive and finite [Pa]")
    if np.any(~np.isfinite(c2)) or np.any(c2 < 0.0) or np.any(c2 >= 1.0):
        raise PhysicalInputError("law.c2", "the pressure-area exponent C2 must lie in [0, 1) (eq 64)")
    if np.any(~np.isfinite(k)) or np.any(k <= 0.0):
        raise PhysicalInputError("law.elastic_stiffness_n_m", "the elastic ice stiffness must be positive and finite [N/m]")
    alpha = np.broadcast_to(np.atleast_1d(np.asarray(params.waterline_angle_rad, dtype=float)), (n,))
    beta = np.broadcast_to(np.atleast_1d(np.asarray(params.stem_angle_rad, dtype=float)), (n,))
    a = crushing_coefficient(c1, c2, alpha, beta)  # eq 65
    expo = 2.0 * (1.0 - c2)
    return a, expo, k, c1, c2, alpha, beta


def analytical_reference(params: HeadOnParams, c1, c2, alpha, beta, k):
    """Analytical Fmax [N] with keq [N/m] of the law at C2 = 0.5 (eq 38), contact end [s] and the eq 70 factor [-]."""
    keq = equivalent_stiffness_n_m(c1, alpha, beta, k)
    _, _, peak = fmax_batch(replace(params, keq_n_m=keq))
    n = keq.size
    mass = np.broadcast_to(np.atleast_1d(np.asarray(params.mass_kg, dtype=float)), (n,))
    dx = np.broadcast_to(np.atleast_1d(np.asarray(params.added_mass_surge, dtype=float)), (n,))
    v = np.broadcast_to(np.atleast_1d(np.asarray(params.speed_m_s, dtype=float)), (n,))
    t_n = normal_kinetic_energy_j(mass, dx, v, beta)  # eq 66
    r = c2_correction_factor(c1, c2, alpha, beta, t_n)  # eq 70
    return keq, peak.fmax_n, peak.contact_end_s, r
