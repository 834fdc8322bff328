"""Background job resources (docs/api.md: POST/GET/DELETE /api/v1/jobs).

The typed models of the OpenAPI document (a union discriminated by ``kind``, each kind with its
input and result model) are built from the job registry by ``app.jobs.registry.job_models`` on the
bases defined here; ``JobCreate`` and ``JobOut`` (input and result as objects) stay for callers
that handle any kind generically.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import Field

from app.schemas.common import Out, Strict

JobStatus = Literal["queued", "running", "succeeded", "failed", "cancelled"]


class JobCreateBase(Strict):
    """Base of the per-kind submission bodies ``<Kind>JobCreate`` (fields kind and input)."""


class JobCreate(Strict):
    kind: str = Field(description="job kind: shoulder, shoulder_batch, headon (more may be registered)",
                      examples=["shoulder"])
    input: dict[str, Any] = Field(description="the kind's request body (shoulder: as /api/v1/shoulder/estimate); "
                                   "the kind is checked against the registry by the job service")


class JobLinks(Out):
    self: str
    page: str


class JobOutBase(Out):
    """The fields of every job (the per-kind models add kind, input and result)."""

    id: str = Field(description="random UUID4")
    status: JobStatus
    progress: float = Field(ge=0, le=1)
    created_at: str = Field(description="UTC, ISO 8601")
    started_at: str | None = Field(None, description="dispatch of the current attempt, UTC")
    finished_at: str | None = None
    expires_at: str | None = Field(None, description="when a finished job is removed (FMAX_JOB_RETENTION_DAYS), UTC")
    queue_wait_s: float | None = Field(None, description="started_at - created_at [s]")
    run_time_s: float | None = Field(None, description="finished_at (or now) - started_at [s]")
    attempt: int = Field(description="number of dispatches (> 1 after a restart or a worker crash)")
    worker: str | None = Field(None, description="host:pid (and dask worker address) of the current attempt")
    owner: str
    note: str | None = Field(None, description="why the job was re-queued, if it was")
    links: JobLinks
    error: str | None = Field(None, description="when failed")


class JobOut(JobOutBase):
    kind: str
    input: dict[str, Any] | None = Field(None, description="the canonical input (GET of one job)")
    result: dict[str, Any] | None = Field(None, description="when succeeded")


class JobList(Out):
    items: list[JobOut]
    total: int
    limit: int
    offset: int
    next_offset: int | None = Field(None, description="offset of the next page; absent on the last page")
