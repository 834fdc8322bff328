"""The job kinds: shoulder (3D run + 1D estimate), shoulder_batch, headon. Add more here."""

from __future__ import annotations

import math

from pydantic import Field, model_validator

from app.convert import headon_inputs, provenance, shoulder_case, shoulder_motion_block, shoulder_result
from app.jobs.registry import register_kind
from app.schemas.common import Strict
from app.schemas.headon import HeadOnRequest, HeadOnResult
from app.schemas.shoulder import ShoulderBatchResult, ShoulderRequest, ShoulderRunResult
from app.services.shoulder import estimate_dict

_HISTORY_KEYS = ("time_history", "ship_motion", "floe_motion", "contact_track_hull_m")


def _check_run(case, dt_s: float, duration_s: float, method: str) -> None:
    from core.shoulder import MAX_DURATION_S, MAX_STEPS, ShoulderInputError, stable_dt_bound_s

    if duration_s > MAX_DURATION_S:
        raise ShoulderInputError("simulation.duration_s", f"must be <= {MAX_DURATION_S:g} s")
    n = math.ceil(duration_s / dt_s - 1e-9)
    if n > MAX_STEPS:
        raise ShoulderInputError("simulation.duration_s", f"{n} steps of dt_s exceed the cap of {MAX_STEPS}")
    if method == "rk4":
        bound = stable_dt_bound_s(case)
        if dt_s > bound:
            raise ShoulderInputError("simulation.dt_s", f"{dt_s:g} s is above the stable bound {bound:.4g} s for this case")


def check_shoulder(req: ShoulderRequest) -> None:
    from core.shoulder import validate_case

    case = shoulder_case(req)
    validate_case(case)
    _check_run(case, req.simulation.dt_s, req.simulation.duration_s, req.simulation.method)


def run_shoulder(req: ShoulderRequest, progress, should_cancel) -> dict:
    from core.shoulder import simulate, simulate_adaptive

    case = shoulder_case(req)
    sim = req.simulation
    if sim.method == "adaptive":
        res = simulate_adaptive(case, duration_s=sim.duration_s, sample_dt_s=sim.dt_s, progress=progress,
                                should_cancel=should_cancel, max_points=sim.max_points)
        method = "3D shoulder impact, scipy solve_ivp DOP853 (docs/theory.md §7)"
    else:
        res = simulate(case, dt_s=sim.dt_s, duration_s=sim.duration_s, progress=progress, should_cancel=should_cancel,
                       max_points=sim.max_points)
        method = "3D shoulder impact, fixed-step RK4 (docs/theory.md §7)"
    out = shoulder_result(res)
    out["estimate"] = estimate_dict(case)
    out["provenance"] = provenance(req, method).model_dump(mode="json")
    return out


class ShoulderBatchRequest(Strict):
    """Many shoulder cases run as one vectorised RK4 batch (shared dt_s, duration_s, max_points)."""

    cases: list[ShoulderRequest] = Field(min_length=1, max_length=1000, description="1 to 1000 shoulder cases")
    include_histories: bool = Field(False, description="also return each case's force/motion histories")

    @model_validator(mode="after")
    def _shared_simulation(self):
        first = self.cases[0].simulation
        if first.method != "rk4":
            raise ValueError("a batch runs fixed-step RK4: cases[0].simulation.method must be 'rk4'")
        for k, c in enumerate(self.cases[1:], 1):
            if c.simulation != first:
                raise ValueError(f"cases[{k}].simulation differs from cases[0].simulation: a batch shares dt_s, duration_s, max_points")
        return self


def _prefix_case(k: int, e):
    from core.shoulder import ShoulderInputError

    return ShoulderInputError(f"cases.{k}.{e.field}", e.reason)


def check_shoulder_batch(req: ShoulderBatchRequest) -> None:
    from core.shoulder import ShoulderInputError

    for k, c in enumerate(req.cases):
        try:
            check_shoulder(c)
        except ShoulderInputError as e:
            raise _prefix_case(k, e) from None


def run_shoulder_batch(req: ShoulderBatchRequest, progress, should_cancel) -> dict:
    from core.shoulder import simulate_batch

    sim = req.cases[0].simulation
    cases = [shoulder_case(c) for c in req.cases]
    results = simulate_batch(cases, dt_s=sim.dt_s, duration_s=sim.duration_s, progress=progress,
                             should_cancel=should_cancel, max_points=sim.max_points)
    out_cases = []
    for case, res in zip(cases, results):
        d = shoulder_result(res)
        if not req.include_histories:
            for key in _HISTORY_KEYS:
                d.pop(key, None)
            d["motion"] = shoulder_motion_block(res)  # compact poses for GET /api/v1/jobs/{id}/motion?run=i
        d["estimate"] = estimate_dict(case)
        out_cases.append(d)
    return _batch_result(req, out_cases)


def _batch_result(req: ShoulderBatchRequest, out_cases: list[dict]) -> dict:
    return {
        "n_cases": len(out_cases),
        "fmax_mn": [c["fmax_mn"] for c in out_cases],
        "time_of_max_s": [c["time_of_max_s"] for c in out_cases],
        "estimate_fmax_mn": [c["estimate"]["fmax_mn"] for c in out_cases],
        "cases": out_cases,
        "provenance": provenance(req, "3D shoulder impacts, vectorised fixed-step RK4 batch").model_dump(mode="json"),
    }


def split_shoulder_batch(req: ShoulderBatchRequest, n: int) -> list[tuple[ShoulderBatchRequest, float]]:
    """Chunks of at most n cases (each case's result is independent of its batch: same numbers)."""
    n = max(1, int(n))
    return [(req.model_copy(update={"cases": req.cases[s:s + n]}), len(req.cases[s:s + n]) / len(req.cases))
            for s in range(0, len(req.cases), n)]


def merge_shoulder_batch(req: ShoulderBatchRequest, results: list[dict]) -> dict:
    return _batch_result(req, [c for r in results for c in r["cases"]])


def check_headon(req: HeadOnRequest) -> None:
    headon_inputs(req)


def run_headon_job(req: HeadOnRequest, progress, should_cancel) -> dict:
    """One analytical ram (well under a second even at the output limits): the stop flag is polled
    before the solve and before the result is built (the service's stages)."""
    from app.services.headon import headon

    progress(0.0)
    out = headon(req, sync=False, should_cancel=should_cancel)
    return {"cancelled": True} if out is None else out


register_kind("shoulder", ShoulderRequest, run_shoulder, check_shoulder, "3D shoulder impact (and the 1D estimate)",
              result_model=ShoulderRunResult)
register_kind("shoulder_batch", ShoulderBatchRequest, run_shoulder_batch, check_shoulder_batch,
              "up to 1000 shoulder cases sharing dt_s and duration_s", split=split_shoulder_batch,
              merge=merge_shoulder_batch, result_model=ShoulderBatchResult)
register_kind("headon", HeadOnRequest, run_headon_job, check_headon, "analytical head-on ram (as POST /api/v1/headon)",
              result_model=HeadOnResult)
from app.jobs import study_kinds  # noqa: E402,F401  (sweep kinds register on import)
from app.jobs import synthesis_kind  # noqa: E402,F401  (rule_synthesis registers on import)
