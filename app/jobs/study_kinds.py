"""Sweep job kinds (issue 8): analytical, numerical (batched RK4) and 3D shoulder sweeps.

Registered on import by ``app.jobs.kinds``. Every sweep is validated at submission (the swept
values by the field's own constraints), so a bad value is a 422 naming ``input.values.<i>``.
"""

from __future__ import annotations

import numpy as np
from pydantic import Field, ValidationError, model_validator

from app.convert import ensure_finite, provenance, shoulder_case, shoulder_motion_block
from app.jobs.registry import register_kind
from app.schemas.common import Strict
from app.schemas.numerical import NumericalRequest, NumericalSweepResult
from app.schemas.shoulder import ShoulderRequest, ShoulderSweepResult
from app.schemas.sweep import HeadOnSweepRequest, HeadOnSweepResult
from app.sweep import SweepError, sweep_inputs
from core.constants import MN

CHUNK = 100  # cases per batch between progress reports and cancellation polls


def _settings():
    from app.settings import get_settings

    return get_settings()


# --- analytical --------------------------------------------------------------------------------

def check_headon_sweep(req: HeadOnSweepRequest) -> None:
    sweep_inputs(req, _settings().max_sweep_points)


def run_headon_sweep(req: HeadOnSweepRequest, progress, should_cancel) -> dict:
    """The sweep in chunks (core.studies.sweep: roots 16384 cases, peak search 4096 cases at a time):
    progress after each, the stop flag polled before each (a DELETE frees the worker within a chunk
    and a stop-flag poll, well under a second)."""
    from app.services.headon import sweep
    from core.studies.sweep import SweepCancelled

    progress(0.0)
    try:
        out = sweep(req, _settings().max_sweep_points, sync=False, should_cancel=should_cancel,
                    progress=lambda f: progress(0.95 * f))  # the last 5 %: lists and the response model
    except SweepCancelled:
        return {"cancelled": True}
    return HeadOnSweepResult.model_validate(out).model_dump(mode="json")


# --- numerical ---------------------------------------------------------------------------------

class NumericalSweepRequest(Strict):
    """A numerical (2D time-domain) ram swept over one input, batched RK4 with one common dt."""

    case: NumericalRequest
    parameter: str = Field(min_length=1, max_length=64)
    values: list[float] = Field(min_length=1, max_length=5000)


def _numerical_batch(req: NumericalSweepRequest):
    """-> (paths, axes, params, law): the swept cases in SI and their pressure-area law (arrays)."""
    from core.headon.analytical import with_mode_mass_shape
    from core.headon.numerical import PressureLaw

    class _Req:  # the fields sweep_inputs reads
        case, parameter, values, parameter2, values2 = req.case, req.parameter, req.values, None, None

    paths, axes, inp = sweep_inputs(_Req, _settings().max_sweep_points)
    params = with_mode_mass_shape(inp.params, inp.mass_distribution, inp.table)
    k_ice = req.case.ice.elastic_stiffness_mn_m * MN
    if inp.crushing.c1_pa is not None:
        law = PressureLaw(c1_pa=inp.crushing.c1_pa, c2=inp.crushing.c2, elastic_stiffness_n_m=inp.crushing.elastic_stiffness_n_m,
                          kind=req.case.pressure_law)
    else:  # keq or kappa: the linear C2 = 0.5 law of that stiffness (eq 38), as the single-ram endpoint
        law = PressureLaw.linear_from_keq(params.keq_n_m, params.waterline_angle_rad, params.stem_angle_rad, k_ice)
    return paths, axes, params, law


def _take(obj, sl, n):
    """Slice every array field of a (nested) frozen dataclass that has the batch length n."""
    import dataclasses

    changes = {}
    for f in dataclasses.fields(obj):
        v = getattr(obj, f.name)
        if dataclasses.is_dataclass(v):
            changes[f.name] = _take(v, sl, n)
        elif isinstance(v, np.ndarray) and v.ndim >= 1 and v.shape[0] == n and f.name not in ("mode_grid",):
            changes[f.name] = v[sl]
    return dataclasses.replace(obj, **changes)


def check_numerical_sweep(req: NumericalSweepRequest) -> None:
    _numerical_batch(req)


def run_numerical_sweep(req: NumericalSweepRequest, progress, should_cancel) -> dict:
    from core.headon.numerical import RamCancelled, simulate_ram_batch

    paths, axes, params, law = _numerical_batch(req)
    n = axes[0].size
    out = {k: np.empty(n) for k in ("fmax_n", "time_of_max_s", "contact_end_s", "analytical_fmax_n", "eq70_fmax_n")}
    n_contacts = np.empty(n, dtype=int)
    dt = req.case.dt_s
    for s in range(0, n, CHUNK):
        if should_cancel():
            return {"cancelled": True}
        sl = slice(s, min(n, s + CHUNK))
        p = _take(params, sl, n) if n > 1 else params
        lw = _take(law, sl, n) if n > 1 else law
        try:
            r = simulate_ram_batch(p, lw, crushing=req.case.crushing, dt_s=dt, max_time_s=req.case.max_time_s,
                                   bow_dof=req.case.bow_dof, allow_unfinished=True, should_cancel=should_cancel)
        except RamCancelled:  # polled inside the chunk's RK4 loop too
            return {"cancelled": True}
        for k in out:
            out[k][sl] = getattr(r, k)
        n_contacts[sl] = r.n_contacts
        progress(sl.stop / n)
    return ensure_finite({
        "parameter": paths[0], "values": axes[0].tolist(), "crushing": req.case.crushing,
        "fmax_normal_mn": (out["fmax_n"] / MN).tolist(), "time_of_max_s": out["time_of_max_s"].tolist(),
        "contact_duration_s": out["contact_end_s"].tolist(), "n_contacts": n_contacts.tolist(),
        "analytical_fmax_normal_mn": (out["analytical_fmax_n"] / MN).tolist(),
        "eq70_fmax_normal_mn": (out["eq70_fmax_n"] / MN).tolist(),
        "provenance": provenance(req, "numerical 2D rams, batched fixed-step RK4 (docs/theory.md §6)").model_dump(mode="json"),
    }) if np.all(np.isfinite(out["fmax_n"])) else _unfinished(paths, axes, out)


def _unfinished(paths, axes, out):
    bad = [float(v) for v, f in zip(axes[0], out["fmax_n"]) if not np.isfinite(f)]
    raise ArithmeticError(f"{len(bad)} ram(s) did not end within the simulated-time cap ({paths[0]} = {bad[:5]})")


# --- 3D shoulder -------------------------------------------------------------------------------

SHOULDER_SWEEPABLE = {
    "ship.length_m": ("ship", "length_m"), "ship.waterline_angle_deg": ("ship", "waterline_angle_deg"),
    "ship.normal_frame_angle_deg": ("ship", "normal_frame_angle_deg"), "ice.thickness_m": ("ice", "thickness_m"),
    "ice.floe_radius_m": ("ice", "floe_radius_m"), "ice.crushing_pressure_kpa": ("ice", "crushing_pressure_kpa"),
    "ice.floe_diameter_m": ("ice", "floe_diameter_m"), "ice.crushing_pressure_mpa": ("ice", "crushing_pressure_mpa"),
    "speed_m_s": (None, "speed_m_s"),
}


class ShoulderSweepRequest(Strict):
    """3D shoulder impacts swept over one input (L, alpha, beta_n, h, R, v0 or p_cr), one RK4 batch."""

    case: ShoulderRequest
    parameter: str = Field(description="one of " + ", ".join(SHOULDER_SWEEPABLE))
    values: list[float] = Field(min_length=1, max_length=1000)
    scale_hull_with_length: bool = Field(True, description="sweeping ship.length_m keeps L/B and L/T (geosims)")

    @model_validator(mode="after")
    def _param(self):
        if self.parameter not in SHOULDER_SWEEPABLE:
            raise ValueError(f"parameter must be one of {', '.join(SHOULDER_SWEEPABLE)}")
        return self


_ALIAS_OF = {"floe_radius_m": "floe_diameter_m", "floe_diameter_m": "floe_radius_m",
             "crushing_pressure_kpa": "crushing_pressure_mpa", "crushing_pressure_mpa": "crushing_pressure_kpa"}


def shoulder_sweep_requests(req: ShoulderSweepRequest) -> list[ShoulderRequest]:
    group, key = SHOULDER_SWEEPABLE[req.parameter]
    base = req.case.model_dump()
    out = []
    for i, v in enumerate(req.values):
        d = {**base, "ship": dict(base["ship"]), "ice": dict(base["ice"])}
        if group is None:
            d[key] = v
            d["speed_kn"] = None
        else:
            d[group][key] = v
            if key in _ALIAS_OF:  # the swept name wins over its other spelling (deprecated alias or new name)
                d[group][_ALIAS_OF[key]] = None
        if req.parameter == "ship.length_m" and req.scale_hull_with_length:
            s = v / base["ship"]["length_m"]
            d["ship"]["beam_m"] = base["ship"]["beam_m"] * s
            d["ship"]["draught_m"] = base["ship"]["draught_m"] * s
            if base["ship"]["displacement_t"] is not None:
                d["ship"]["displacement_t"] = base["ship"]["displacement_t"] * s**3
        try:
            out.append(ShoulderRequest.model_validate(d))
        except ValidationError as exc:
            err = exc.errors()[0]
            raise SweepError(f"values.{i}", f"{req.parameter} = {v}: {'.'.join(map(str, err['loc']))}: {err['msg']}") from None
    return out


def check_shoulder_sweep(req: ShoulderSweepRequest) -> None:
    from app.jobs.kinds import check_shoulder

    for r in shoulder_sweep_requests(req):
        check_shoulder(r)


def run_shoulder_sweep(req: ShoulderSweepRequest, progress, should_cancel) -> dict:
    from app.services.shoulder import estimate_dict
    from core.shoulder import simulate_batch

    cases = [shoulder_case(r) for r in shoulder_sweep_requests(req)]
    sim = req.case.simulation
    res = simulate_batch(cases, dt_s=sim.dt_s, duration_s=sim.duration_s, progress=progress,
                         should_cancel=should_cancel, max_points=400)  # recording only: no number changes
    est = [estimate_dict(c) for c in cases]
    return _shoulder_sweep_result(req, {
        "motion": [shoulder_motion_block(r) for r in res],  # compact poses for GET /api/v1/jobs/{id}/motion?run=i
        "fmax_mn": [r.fmax_n / MN for r in res], "time_of_max_s": [r.time_of_max_s for r in res],
        "n_contact_peaks": [r.n_contact_peaks for r in res], "max_roll_deg": [float(np.degrees(r.max_roll_rad)) for r in res],
        "estimate_fmax_mn": [e["fmax_mn"] for e in est],
    })


_SWEEP_LISTS = ("fmax_mn", "time_of_max_s", "n_contact_peaks", "max_roll_deg", "estimate_fmax_mn", "motion")


def _shoulder_sweep_result(req: ShoulderSweepRequest, lists: dict) -> dict:
    lists = dict(lists)
    motion = lists.pop("motion", None)  # holds None (no contact) in the contact track: not checked
    out = ensure_finite({
        "parameter": req.parameter, "values": list(req.values), **lists,
        "provenance": provenance(req, "3D shoulder impacts swept, vectorised fixed-step RK4").model_dump(mode="json"),
    })
    if motion is not None:
        out["motion"] = motion
    return out


def split_shoulder_sweep(req: ShoulderSweepRequest, n: int) -> list[tuple[ShoulderSweepRequest, float]]:
    """Chunks of at most n swept values (the base case, and so the hull scaling, is unchanged)."""
    n = max(1, int(n))
    return [(req.model_copy(update={"values": req.values[s:s + n]}), len(req.values[s:s + n]) / len(req.values))
            for s in range(0, len(req.values), n)]


def merge_shoulder_sweep(req: ShoulderSweepRequest, results: list[dict]) -> dict:
    keys = [k for k in _SWEEP_LISTS if k != "motion" or all("motion" in r for r in results)]
    return _shoulder_sweep_result(req, {k: [v for r in results for v in r[k]] for k in keys})


register_kind("headon_sweep", HeadOnSweepRequest, run_headon_sweep, check_headon_sweep,
              "analytical head-on sweep (as POST /api/v1/headon/sweep)", result_model=HeadOnSweepResult)
register_kind("numerical_sweep", NumericalSweepRequest, run_numerical_sweep, check_numerical_sweep,
              "numerical 2D rams swept over one input (batched RK4)", result_model=NumericalSweepResult)
register_kind("shoulder_sweep", ShoulderSweepRequest, run_shoulder_sweep, check_shoulder_sweep,
              "3D shoulder impacts swept over one input (RK4 batches, chunked over the workers)",
              split=split_shoulder_sweep, merge=merge_shoulder_sweep, result_model=ShoulderSweepResult)
