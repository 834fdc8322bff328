"""Background jobs: thin router over ``app.services.jobs`` (API.md; issue 6)."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Body, HTTPException, Query, Response
from fastapi.exceptions import RequestValidationError

from app.api.deps import Jobs, Owner
from app.jobs.store import QueueFull
from app.schemas.jobs import JobCreate, JobList, JobOut
from app.schemas.shoulder import SHOULDER_EXAMPLE
from app.services.jobs import JobInputError, JobNotFound, cancel_job, job_json, list_jobs, read_job, submit_job, validate_job_input

router = APIRouter(prefix="/api/v1/jobs", tags=["jobs"])

CREATE_EXAMPLES = {
    "shoulder": {"summary": "3D shoulder impact of the 100 m ship on a 50 m floe",
                 "value": {"kind": "shoulder", "input": SHOULDER_EXAMPLE}},
}


def _not_found(exc: JobNotFound) -> HTTPException:
    return HTTPException(404, str(exc))


@router.post("", operation_id="jobs_create", status_code=202, response_model=JobOut, response_model_exclude_none=True,
             summary="Submit a background job (3D shoulder run, batch, head-on)",
             responses={202: {"description": "accepted; Location is the job"}, 401: {}, 422: {}, 429: {"description": "queue full"}})
def jobs_create(owner: Owner, jobs: Jobs, response: Response,
                body: JobCreate = Body(openapi_examples=CREATE_EXAMPLES)) -> dict:
    try:
        req = validate_job_input(body.kind, body.input)
    except JobInputError as e:  # 422 at body.input.<path>
        raise RequestValidationError([{**err, "loc": ("body", "input", *err["loc"])} for err in e.errors()]) from None
    try:
        job = submit_job(jobs, body.kind, req, owner)
    except QueueFull as e:
        raise HTTPException(429, str(e), headers={"Retry-After": "10"}) from None
    response.headers["Location"] = f"/api/v1/jobs/{job.id}"
    return job_json(job)


@router.get("", operation_id="jobs_list", response_model=JobList, response_model_exclude_none=True,
            summary="The caller's jobs, newest first (without results)")
def jobs_list(owner: Owner, jobs: Jobs, limit: Annotated[int, Query(ge=1, le=200)] = 20,
              offset: Annotated[int, Query(ge=0)] = 0,
              status: Annotated[str | None, Query(pattern="^(queued|running|succeeded|failed|cancelled)$")] = None) -> dict:
    return list_jobs(jobs, owner, limit, offset, status)


@router.get("/{job_id}", operation_id="jobs_get", response_model=JobOut, response_model_exclude_none=True,
            summary="Status, progress and (when succeeded) the result of a job", responses={404: {}})
def jobs_get(job_id: str, owner: Owner, jobs: Jobs) -> dict:
    try:
        return job_json(read_job(jobs, job_id, owner))
    except JobNotFound as e:
        raise _not_found(e) from None


@router.delete("/{job_id}", operation_id="jobs_cancel", response_model=JobOut, response_model_exclude_none=True,
               summary="Cancel a queued or running job (a finished job is returned unchanged)", responses={404: {}})
def jobs_cancel(job_id: str, owner: Owner, jobs: Jobs) -> dict:
    try:
        return job_json(cancel_job(jobs, job_id, owner))
    except JobNotFound as e:
        raise _not_found(e) from None
