"""Parametric sweeps of the analytical head-on ram (issue 8; report Figs 6-9, 21-27, 28).

One vectorised call over all points: roots, residues and Fmax (core.headon.modal), the eq 61 rule
value and the eq 70 C2 correction, for a batch of cases that share one structure.
"""

from __future__ import annotations

import numpy as np

from core.headon.analytical import CrushingLaw, fmax_batch
from core.headon.energy import c2_correction_factor, normal_kinetic_energy_j
from core.headon.one_line import one_line_fmax_n
from core.headon.system import HeadOnParams


def headon_sweep(params: HeadOnParams, *, crushing: CrushingLaw | None = None, mass_distribution: str = "uniform",
                 table=None) -> dict[str, np.ndarray]:
    """Fmax [N] and its companions for every case of ``params`` (array fields), SI units (eqs 39-42, 52, 60, 61, 66, 70).

    Returns arrays (n,): fmax_n, fmax_vertical_n, time_of_max_s, contact_end_s, kappa, one_line_fmax_n,
    c2_factor, c2_corrected_fmax_n; and (n, J) arrays frequency_hz, amplitude_report (eq 60), residue.
    """
    system, modal, peak = fmax_batch(params, mass_distribution=mass_distribution, table=table)
    # a sweep of the crushing law alone (C1 or C2) varies no oscillator: broadcast the ship's solution
    law_sizes = [] if crushing is None else [np.size(v) for v in (crushing.c1_pa, crushing.c2) if v is not None]
    n = max([system.n_cases, *law_sizes])

    def b(v):
        return np.broadcast_to(np.asarray(v, dtype=float), (n,))

    factor = np.ones(n)
    if crushing is not None and crushing.c1_pa is not None:
        t_n = normal_kinetic_energy_j(b(params.mass_kg), b(params.added_mass_surge), b(params.speed_m_s), b(params.stem_angle_rad))
        factor = b(c2_correction_factor(crushing.c1_pa, crushing.c2, b(params.waterline_angle_rad), b(params.stem_angle_rad), t_n))
    order = np.argsort(modal.omega_j, axis=1)

    def take(a):
        return np.broadcast_to(np.take_along_axis(a, order, axis=1), (n, a.shape[1]))

    fmax = b(peak.fmax_n)
    return {
        "fmax_n": fmax,
        "fmax_vertical_n": b(system.g_mu1 * peak.fmax_n),
        "time_of_max_s": b(peak.time_of_max_s),
        "contact_end_s": b(peak.contact_end_s),
        "kappa": b(system.kappa),
        "one_line_fmax_n": b(one_line_fmax_n(system.kappa, b(params.stem_angle_rad), b(params.mass_kg), b(params.waterplane_area_m2), b(params.speed_m_s))),
        "c2_factor": factor,
        "c2_corrected_fmax_n": fmax * factor,
        "frequency_hz": take(modal.omega_j) / (2.0 * np.pi),
        "amplitude_report": take(modal.amplitude_report),
        "residue": take(modal.a_j),
    }
