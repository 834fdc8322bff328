"""Parametric sweeps of the analytical head-on ram (issue 8; report Figs 6-9, 21-27, 28).

Vectorised calls over the points: roots, residues and Fmax (core.headon.modal), the eq 61 rule
value and the eq 70 C2 correction, for a batch of cases that share one structure. A large batch runs
in chunks of ``SWEEP_CHUNK`` cases (each case's numbers do not depend on its chunk); between two
chunks ``should_cancel()`` is polled (True raises :class:`SweepCancelled`) and ``progress`` reported.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np

from core.headon.analytical import CrushingLaw, fmax_batch
from core.headon.energy import c2_correction_factor, normal_kinetic_energy_j
from core.headon.one_line import one_line_fmax_n
from core.headon.system import HeadOnParams

#: cases per chunk of a sweep (about 0.1-0.2 s of work): the cancel poll and progress cadence
SWEEP_CHUNK = 4096


class SweepCancelled(Exception):
    """Raised when ``should_cancel()`` returned True between two chunks of a sweep; no result."""


def _batch_len(obj) -> int:
    """Largest leading length of the array fields of a (nested) frozen dataclass (1 if all scalar)."""
    n = 1
    for f in dataclasses.fields(obj):
        v = getattr(obj, f.name)
        if dataclasses.is_dataclass(v):
            n = max(n, _batch_len(v))
        elif f.name in ("mode_grid", "mode_mass_shape"):
            continue  # (G,) grids; an (n, G) mass shape follows the other fields
        elif np.ndim(v) >= 1:
            n = max(n, np.shape(v)[0])
    return n


def batch_len(params: HeadOnParams, crushing: CrushingLaw | None = None) -> int:
    """Number of cases of a sweep: the longest array field of ``params`` and ``crushing``."""
    return max(_batch_len(params), 1 if crushing is None else _batch_len(crushing))


def take_cases(obj, sl: slice, n: int):
    """The cases ``sl`` of a (nested) frozen dataclass: every array field of leading length ``n`` sliced."""
    changes = {}
    for f in dataclasses.fields(obj):
        v = getattr(obj, f.name)
        if dataclasses.is_dataclass(v):
            changes[f.name] = take_cases(v, sl, n)
        elif f.name == "mode_grid" or (f.name == "mode_mass_shape" and np.ndim(v) < 2):
            continue
        elif np.ndim(v) >= 1 and np.shape(v)[0] == n:
            changes[f.name] = np.asarray(v)[sl]
    return dataclasses.replace(obj, **changes)


def headon_sweep(params: HeadOnParams, *, crushing: CrushingLaw | None = None, mass_distribution: str = "uniform",
                 table=None, should_cancel: Callable[[], bool] | None = None,
                 progress: Callable[[float], None] | None = None, chunk: int = SWEEP_CHUNK) -> dict[str, np.ndarray]:
    """Fmax [N] and its companions for every case of ``params`` (array fields), SI units (eqs 39-42, 52, 60, 61, 66, 70).

    Returns arrays (n,): fmax_n, fmax_vertical_n, time_of_max_s, contact_end_s, kappa, one_line_fmax_n,
    c2_factor, c2_corrected_fmax_n; and (n, J) arrays frequency_hz, amplitude_report (eq 60), residue.
    Runs ``chunk`` cases at a time; ``should_cancel()`` is polled before each chunk (True raises
    :class:`SweepCancelled`), ``progress(fraction done)`` is called after each.
    """
    n = batch_len(params, crushing)
    chunk = max(1, int(chunk))
    parts = []
    for s in range(0, n, chunk):
        if should_cancel is not None and should_cancel():
            raise SweepCancelled(f"sweep cancelled after {s} of {n} cases")
        if n <= chunk:
            p, c = params, crushing
        else:
            sl = slice(s, min(n, s + chunk))
            p, c = take_cases(params, sl, n), (None if crushing is None else take_cases(crushing, sl, n))
        parts.append(_sweep_chunk(p, c, mass_distribution, table))
        if progress is not None:
            progress(min(n, s + chunk) / n)
    if len(parts) == 1:
        return parts[0]
    return {k: np.concatenate([np.asarray(part[k]) for part in parts], axis=0) for k in parts[0]}


def _sweep_chunk(params: HeadOnParams, crushing: CrushingLaw | None, mass_distribution: str, table) -> dict[str, np.ndarray]:
    """One vectorised call of :func:`headon_sweep` over all the cases of ``params`` and ``crushing``."""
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
