"""Head-on ram (docs/theory.md §2-5): solve, the result dict of ``POST /api/v1/headon``, the eq 70
correction and the vectorised sweep."""

from __future__ import annotations

import hashlib
import threading
from collections import OrderedDict

import numpy as np

from app import deadline
from app.convert import ensure_finite, headon_inputs, headon_result, provenance, speed_m_s
from app.schemas.headon import C2CorrectionRequest, HeadOnRequest, HeadOnResult
from app.schemas.sweep import HeadOnSweepRequest
from app.services import budget
from app.sweep import sweep_inputs
from core.constants import MN, TONNE
from core.headon.analytical import HeadOnSolution, solve_headon
from core.headon.energy import c2_correction_factor, energy_fmax_n, max_crush_depth_m, normal_kinetic_energy_j
from core.studies.sweep import headon_sweep


def run_headon(req: HeadOnRequest) -> HeadOnSolution:
    """Solve one head-on case (the JSON endpoint, the report page, jobs and the CLI)."""
    inp = headon_inputs(req)
    return solve_headon(inp.params, crushing=inp.crushing, mass_distribution=inp.mass_distribution, table=inp.table)


#: bow rise [m] and pitch [deg] beyond which the linear model (constant waterplane, small angles) is stretched
LINEAR_BOW_RISE_M = 3.0
LINEAR_PITCH_DEG = 3.0


def motion_warnings(out: dict) -> list[str]:
    """Warnings an engineer must see about the ship motions of a solved case (issue 14)."""
    th = out["time_history"]
    rise = max(abs(v) for v in th["bow_heave_m"]) if th["bow_heave_m"] else 0.0
    pitch = max(abs(v) for v in th["pitch_deg"]) if th["pitch_deg"] else 0.0
    if rise > LINEAR_BOW_RISE_M or pitch > LINEAR_PITCH_DEG:
        return [f"the bow rises {rise:.2f} m and the ship pitches {pitch:.2f} deg during the contact: beyond about "
                f"{LINEAR_BOW_RISE_M:g} m / {LINEAR_PITCH_DEG:g} deg the linear model (constant waterplane, small "
                "angles, contact on the same bow section, docs/theory.md §2) no longer covers the motion; treat the "
                "loads as indicative"]
    return []


def headon(req: HeadOnRequest, sync: bool = True, should_cancel=None) -> dict | None:
    """The result dict of ``POST /api/v1/headon`` (before its response model). ``sync``: a request
    answered while the caller waits, held to the work budget (a job of kind headon is not).
    ``should_cancel`` (a job's hook) is asked before the solve and before the result is built: None
    when it said True."""
    if sync:
        budget.check_headon(req)
    if should_cancel is not None and should_cancel():
        return None
    sol = run_headon(req)
    if should_cancel is not None and should_cancel():
        return None
    out = headon_result(req, sol)
    out["warnings"] = list(out["warnings"]) + motion_warnings(out)
    return out


def headon_json(req: HeadOnRequest) -> dict:
    """Exactly the JSON that ``POST /api/v1/headon`` answers: the result through ``HeadOnResult``."""
    return HeadOnResult.model_validate(headon(req)).model_dump(mode="json")


class ResultCache:
    """The JSON answers of the last ``size`` distinct head-on cases (per worker process), keyed by the
    SHA-256 of the canonical input. The analytical solution is deterministic, so a design loop that
    asks again for a case it asked before gets the same bytes without the solve and the envelope
    (about 90 % of the request's work); the provenance says when it was computed."""

    def __init__(self, size: int = 256):
        self.size = size
        self._d: OrderedDict[str, bytes] = OrderedDict()
        self._lock = threading.Lock()

    def get(self, key: str) -> bytes | None:
        with self._lock:
            v = self._d.get(key)
            if v is not None:
                self._d.move_to_end(key)
            return v

    def put(self, key: str, value: bytes) -> None:
        with self._lock:
            self._d[key] = value
            self._d.move_to_end(key)
            while len(self._d) > self.size:
                self._d.popitem(last=False)

    def clear(self) -> None:
        with self._lock:
            self._d.clear()


HEADON_CACHE = ResultCache()


def headon_json_bytes(req: HeadOnRequest) -> tuple[bytes, str]:
    """(the JSON bytes of ``POST /api/v1/headon``, "hit" | "miss"): budget first, then the cache."""
    budget.check_headon(req)
    key = hashlib.sha256(req.model_dump_json().encode()).hexdigest()
    body = HEADON_CACHE.get(key)
    if body is not None:
        return body, "hit"
    body = HeadOnResult.model_validate(headon(req, sync=False)).model_dump_json().encode()
    HEADON_CACHE.put(key, body)
    return body, "miss"


def c2_correction(req: C2CorrectionRequest) -> dict:
    """Eq 70 pressure-area correction factor r(C2) and the energy-method force (eqs 64-70)."""
    ship = req.ship
    alpha, beta = np.radians(ship.waterline_angle_deg), np.radians(ship.stem_angle_deg)
    c1 = req.pressure_c1_mpa * MN
    t_n = float(normal_kinetic_energy_j(ship.displacement_t * TONNE, ship.added_mass_surge, speed_m_s(req), beta))
    f = float(energy_fmax_n(c1, req.pressure_exponent_c2, alpha, beta, t_n))
    u_max = float(max_crush_depth_m(c1, req.pressure_exponent_c2, alpha, beta, t_n))  # eq 68
    return ensure_finite({
        "factor": float(c2_correction_factor(c1, req.pressure_exponent_c2, alpha, beta, t_n)),
        "energy_fmax_normal_mn": f / MN,
        "energy_fmax_c2_05_mn": float(energy_fmax_n(c1, 0.5, alpha, beta, t_n)) / MN,
        "normal_kinetic_energy_mj": t_n / MN,
        "max_crush_depth_m": u_max,
    })


def sweep(req: HeadOnSweepRequest, max_points: int | None = None, sync: bool = True, *, should_cancel=None,
          progress=None) -> dict:
    """The result dict of ``POST /api/v1/headon/sweep``; ``max_points`` defaults to FMAX_MAX_SWEEP_POINTS.
    ``sync``: held to the work budget (a job of kind headon_sweep is not). ``should_cancel`` (a job's
    hook; default: the request deadline, app.deadline) is polled between chunks of cases
    (core.studies.sweep.SweepCancelled), ``progress(fraction)`` called after each."""
    if max_points is None:
        from app.settings import get_settings

        max_points = get_settings().max_sweep_points
    paths, axes, inp = sweep_inputs(req, max_points)
    if sync:
        budget.check_sweep(req, int(np.prod([a.size for a in axes])))
    r = headon_sweep(inp.params, crushing=inp.crushing, mass_distribution=inp.mass_distribution, table=inp.table,
                     should_cancel=deadline.hook(should_cancel), progress=progress)
    out = {
        "parameter": paths[0], "values": axes[0].tolist(),
        "parameter2": paths[1] if len(paths) > 1 else None, "values2": axes[1].tolist() if len(paths) > 1 else None,
        "shape": [a.size for a in axes],
        "fmax_normal_mn": (r["fmax_n"] / MN).tolist(), "fmax_vertical_mn": (r["fmax_vertical_n"] / MN).tolist(),
        "time_of_max_s": r["time_of_max_s"].tolist(), "contact_duration_s": r["contact_end_s"].tolist(),
        "kappa": r["kappa"].tolist(), "rule_fmax_normal_mn": (r["one_line_fmax_n"] / MN).tolist(),
        "c2_factor": r["c2_factor"].tolist(), "c2_corrected_fmax_normal_mn": (r["c2_corrected_fmax_n"] / MN).tolist(),
        "provenance": provenance(req, "vectorised analytical residue solution, TP 12734E eqs 39-42, 61, 70"),
    }
    if req.include_modes:
        out.update(frequencies_hz=r["frequency_hz"].tolist(), amplitudes=r["amplitude_report"].tolist(),
                   residues=r["residue"].tolist())
    return ensure_finite(out)
