"""``GET /api/v1/jobs/{id}/motion``: a shoulder run's earth-frame poses for the 3D view (issue 16);
thin router over ``app.services.motion``."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, HTTPException, Query
from fastapi.concurrency import run_in_threadpool
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse

from app.api.deps import Jobs, Owner
from app.schemas.motion import MotionResult
from app.services.jobs import JobNotFound
from app.services.motion import MotionRunError, MotionUnavailable, job_motion

router = APIRouter(prefix="/api/v1/jobs", tags=["jobs"])


@router.get("/{job_id}/motion", operation_id="jobs_motion", response_model=MotionResult,
            summary="Ship and floe poses, contact point and force of a finished shoulder run (3D view)",
            responses={404: {"description": "no such job"},
                       409: {"description": "another kind of job, or not finished, or no stored motion"},
                       422: {"description": "bad run index"}})
async def jobs_motion(job_id: str, owner: Owner, jobs: Jobs,
                      run: Annotated[int | None, Query(ge=0, description="run index of a shoulder_batch or shoulder_sweep job")] = None):
    try:
        return await run_in_threadpool(job_motion, jobs, job_id, owner, run)
    except JobNotFound as e:
        raise HTTPException(404, str(e)) from None
    except MotionUnavailable as e:
        return JSONResponse({"detail": str(e), "error": "motion_unavailable"}, status_code=409)
    except MotionRunError as e:
        raise RequestValidationError([{"type": "value_error", "loc": ("query", e.field), "msg": e.reason,
                                       "input": run}]) from None
