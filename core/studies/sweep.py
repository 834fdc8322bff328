"""Parametric sweeps of the analytical head-on ram (issue 8; report Figs 6-9, 21-27, 28).

Vectorised calls over the points: roots, residues and Fmax (core.headon.modal, as
core.headon.analytical.fmax_batch), the eq 61 rule value and the eq 70 C2 correction, for a batch of
cases that share one structure. A large batch runs in chunks (a case's numbers do not depend on its
chunk, up to rounding); between two chunks ``should_cancel()`` is polled (True raises
:class:`SweepCancelled`) and ``progress`` reported.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np

from core.headon.analytical import (
    PEAK_POINTS_PER_PERIOD,
    CrushingLaw,
    with_mode_mass_shape,
)
from core.headon.energy import c2_correction_factor, normal_kinetic_energy_j
from core.headon.modal import ModalSolution, find_peak, solve_modal
from core.headon.one_line import one_line_fmax_n
from core.headon.system import HeadOnParams, build_system

#: cases per chunk of the peak search (find_peak's own chunk; about 0.1-0.2 s of work): the cancel poll
#: and progress cadence of a sweep
SWEEP_CHUNK = 4096
#: cases per chunk of the roots and residues (about 0.2 s of work)
MODAL_CHUNK = 16384
#: share of a sweep's work in the roots and residues (the rest is the peak search), for progress
MODAL_SHARE = 0.25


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
                 progress: Callable[[float], None] | None = None, chunk: int = SWEEP_CHUNK,
                 modal_chunk: int = MODAL_CHUNK) -> dict[str, np.ndarray]:
    """Fmax [N] and its companions for every case of ``params`` (array fields), SI units (eqs 39-42, 52, 60, 61, 66, 70).

    Returns arrays (n,): fmax_n, fmax_vertical_n, time_of_max_s, contact_end_s, kappa, one_line_fmax_n,
    c2_factor, c2_corrected_fmax_n; and (n, J) arrays frequency_hz, amplitude_report (eq 60), residue.

    Two phases, each in chunks with ``should_cancel()`` polled before every chunk (True raises
    :class:`SweepCancelled`) and ``progress(fraction done)`` after it: the roots and residues
    (eqs 39-41, 56-60) in input order, ``modal_chunk`` cases at a time; then the peak search (eq 42,
    about 3/4 of the work) ``chunk`` cases at a time in the order of the grid length the cases need,
    the grouping of :func:`core.headon.modal.find_peak` (short contacts do not pay for long ones).
    """
    n_sys = _batch_len(params)
    modal_chunk, chunk = max(1, int(modal_chunk)), max(1, int(chunk))

    def poll(step: str) -> None:
        if should_cancel is not None and should_cancel():
            raise SweepCancelled(f"sweep of {n_sys} cases cancelled: {step} done")

    def report(fraction: float) -> None:
        if progress is not None:
            progress(fraction)

    parts = []
    for s in range(0, n_sys, modal_chunk):
        poll(f"roots of {s} cases")
        p = params if n_sys <= modal_chunk else take_cases(params, slice(s, min(n_sys, s + modal_chunk)), n_sys)
        parts.append(_modal_chunk(p, mass_distribution, table))
        report(MODAL_SHARE * min(n_sys, s + modal_chunk) / n_sys)
    m = parts[0] if len(parts) == 1 else {k: np.concatenate([part[k] for part in parts], axis=0) for k in parts[0]}

    fmax, t_max, t_end = np.empty(n_sys), np.empty(n_sys), np.empty(n_sys)
    grid_len = m["omega_j"].max(axis=1) / m["omega_j"].min(axis=1)  # as find_peak: horizon / dt up to a constant
    order = np.argsort(grid_len, kind="stable") if n_sys > chunk else np.arange(n_sys)
    for s in range(0, n_sys, chunk):
        poll(f"roots of all cases, peak search of {s}")
        sl = order[s:s + chunk]
        fmax[sl], t_max[sl], t_end[sl] = _peak_chunk(m["omega_j"][sl], m["b_j"][sl])
        report(MODAL_SHARE + (1.0 - MODAL_SHARE) * min(n_sys, s + chunk) / n_sys)

    # a sweep of the crushing law alone (C1 or C2) varies no oscillator: broadcast the ship's solution
    law_sizes = [] if crushing is None else [np.size(v) for v in (crushing.c1_pa, crushing.c2) if v is not None]
    n = max([n_sys, *law_sizes])

    def b(v):
        return np.broadcast_to(np.asarray(v, dtype=float), (n,))

    factor = np.ones(n)
    if crushing is not None and crushing.c1_pa is not None:
        t_n = normal_kinetic_energy_j(b(params.mass_kg), b(params.added_mass_surge), b(params.speed_m_s), b(params.stem_angle_rad))
        factor = b(c2_correction_factor(crushing.c1_pa, crushing.c2, b(params.waterline_angle_rad), b(params.stem_angle_rad), t_n))

    def rows(a):
        return np.broadcast_to(a, (n, a.shape[1]))

    f = b(fmax)
    return {
        "fmax_n": f,
        "fmax_vertical_n": b(m["g_mu1"] * fmax),
        "time_of_max_s": b(t_max),
        "contact_end_s": b(t_end),
        "kappa": b(m["kappa"]),
        "one_line_fmax_n": b(one_line_fmax_n(m["kappa"], b(params.stem_angle_rad), b(params.mass_kg), b(params.waterplane_area_m2), b(params.speed_m_s))),
        "c2_factor": factor,
        "c2_corrected_fmax_n": f * factor,
        "frequency_hz": rows(m["frequency_hz"]),
        "amplitude_report": rows(m["amplitude_report"]),
        "residue": rows(m["residue"]),
    }


def _modal_chunk(params: HeadOnParams, mass_distribution: str, table) -> dict[str, np.ndarray]:
    """Roots and residues of the cases of ``params`` (one vectorised call, eqs 39-41, 56-60): the arrays
    the peak search and the result need, (n,) and (n, J); the per-root ones sorted by frequency."""
    system = build_system(with_mode_mass_shape(params, mass_distribution, table))
    modal = solve_modal(system)
    n = system.n_cases
    order = np.argsort(modal.omega_j, axis=1)

    def take(a):
        return np.take_along_axis(np.broadcast_to(a, (n, a.shape[1])), order, axis=1)

    def b(v):
        return np.broadcast_to(np.asarray(v, dtype=float), (n,))

    return {
        "omega_j": modal.omega_j, "b_j": modal.b_j, "g_mu1": b(system.g_mu1), "kappa": b(system.kappa),
        "frequency_hz": take(modal.omega_j) / (2.0 * np.pi), "amplitude_report": take(modal.amplitude_report),
        "residue": take(modal.a_j),
    }


def _peak_chunk(omega_j: np.ndarray, b_j: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fmax [N], its time [s] and the contact end [s] of one chunk of cases (eq 42; core.headon.modal.find_peak,
    which reads only the roots and the residues b_j of the solution)."""
    peak = find_peak(ModalSolution(system=None, sigma_j=None, omega_j=omega_j, a_j=None, b_j=b_j),
                     points_per_period=PEAK_POINTS_PER_PERIOD)
    return peak.fmax_n, peak.time_of_max_s, peak.contact_end_s
