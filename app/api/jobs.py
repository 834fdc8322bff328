"""Background jobs: thin router over ``app.services.jobs`` (docs/api.md; issue 6, typed in issue 13).

The OpenAPI document types the jobs by kind, from the registry (``app.jobs.registry.job_models``):
the submission body is a union discriminated by ``kind`` with each kind's input model, and a job
read back types ``result`` by kind. A kind registered later joins the union automatically.
"""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Body, HTTPException, Query
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from pydantic import Field, create_model

from app.api.deps import Jobs, Owner, QuotaKey
from app.jobs.registry import job_models
from app.jobs.store import QueueFull
from app.schemas.common import Out
from app.schemas.headon import ARCTIC_EXAMPLE
from app.schemas.shoulder import SHOULDER_EXAMPLE
from app.services.jobs import JobInputError, JobNotFound, cancel_job, job_json, list_jobs, read_job, submit_job, validate_job_input

router = APIRouter(prefix="/api/v1/jobs", tags=["jobs"])

_M = job_models()
JobCreateBody = _M["create"]
TypedJob = _M["job"]
JobKindName = _M["kind"]
JobListOut = create_model("JobList", __base__=Out, __doc__="A page of the caller's jobs, newest first",
                          items=(list[_M["summary"]], ...), total=(int, ...), limit=(int, ...), offset=(int, ...),
                          next_offset=(int | None, Field(None, description="offset of the next page; absent on the last page")))

CREATE_EXAMPLES = {
    "shoulder": {"summary": "3D shoulder impact of the 100 m ship on a 50 m floe",
                 "value": {"kind": "shoulder", "input": SHOULDER_EXAMPLE}},
    "headon": {"summary": "M.V. ARCTIC head-on ram, 4 kn", "value": {"kind": "headon", "input": ARCTIC_EXAMPLE}},
}


def _not_found(exc: JobNotFound) -> HTTPException:
    return HTTPException(404, str(exc))


def _answer(d: dict, status_code: int = 200, headers: dict | None = None) -> JSONResponse:
    return JSONResponse({k: v for k, v in d.items() if v is not None}, status_code=status_code, headers=headers)


@router.post("", operation_id="jobs_create", status_code=202, response_model=TypedJob,
             summary="Submit a background job (3D shoulder run, batch, head-on, sweeps)",
             responses={202: {"description": "accepted; Location is the job"}, 429: {"description": "queue full or over the quota"}})
def jobs_create(owner: Owner, quota: QuotaKey, jobs: Jobs,
                body: Annotated[JobCreateBody, Body(discriminator="kind", openapi_examples=CREATE_EXAMPLES)]):
    try:
        req = validate_job_input(body.kind, body.input)
    except JobInputError as e:  # 422 at body.input.<path>
        raise RequestValidationError([{**err, "loc": ("body", "input", *err["loc"])} for err in e.errors()]) from None
    try:
        job = submit_job(jobs, body.kind, req, owner, quota)
    except QueueFull as e:
        raise HTTPException(429, str(e), headers={"Retry-After": "10"}) from None
    return _answer(job_json(job), 202, {"Location": f"/api/v1/jobs/{job.id}"})


@router.get("", operation_id="jobs_list", response_model=JobListOut,
            summary="The caller's jobs, newest first (without inputs and results), by status and kind")
def jobs_list(owner: Owner, jobs: Jobs, limit: Annotated[int, Query(ge=1, le=200)] = 20,
              offset: Annotated[int, Query(ge=0, le=10**9)] = 0,
              status: Annotated[str | None, Query(pattern="^(queued|running|succeeded|failed|cancelled)$")] = None,
              kind: Annotated[JobKindName | None, Query(description="only jobs of this kind")] = None):
    d = list_jobs(jobs, owner, limit, offset, status, kind)
    d["items"] = [{k: v for k, v in it.items() if v is not None} for it in d["items"]]
    return _answer(d)


@router.get("/{job_id}", operation_id="jobs_get", response_model=TypedJob,
            summary="Status, progress and (when succeeded) the result of a job")
def jobs_get(job_id: str, owner: Owner, jobs: Jobs):
    try:
        return _answer(job_json(read_job(jobs, job_id, owner)))
    except JobNotFound as e:
        raise _not_found(e) from None


@router.delete("/{job_id}", operation_id="jobs_cancel", response_model=TypedJob,
               summary="Cancel a queued or running job; remove a finished one (404 afterwards)")
def jobs_cancel(job_id: str, owner: Owner, jobs: Jobs):
    try:
        return _answer(job_json(cancel_job(jobs, job_id, owner)))
    except JobNotFound as e:
        raise _not_found(e) from None
