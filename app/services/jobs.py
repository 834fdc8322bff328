"""Background jobs as a request sees them (API.md; issue 6): validate an input of a kind, submit,
read, list, cancel, and the job's JSON. ``jobs`` is the running ``app.jobs.service.JobService``."""

from __future__ import annotations

import time
import uuid
from datetime import datetime, timezone

from pydantic import ValidationError

from app.convert import canonical_json
from app.errors import HANDLED
from app.jobs.registry import get_kind
from app.jobs.store import Job, QueueFull  # noqa: F401  (QueueFull: raised by submit_job)


class JobInputError(ValueError):
    """The input does not fit its kind; ``errors()`` are pydantic-style, ``loc`` relative to the input."""

    def __init__(self, errors: list[dict]):
        super().__init__("; ".join(f"{'.'.join(map(str, e['loc']))}: {e['msg']}" for e in errors))
        self._errors = errors

    def errors(self) -> list[dict]:
        return self._errors


class JobNotFound(LookupError):
    """No such job for this owner (also a malformed id)."""


def _iso(t: float | None) -> str | None:
    return None if t is None else datetime.fromtimestamp(t, timezone.utc).isoformat(timespec="milliseconds")


def job_json(job: Job, full: bool = True) -> dict:
    """The JSON of ``GET /api/v1/jobs/{id}`` (``full=False``: without input and result, as in the list)."""
    d = {
        "id": job.id, "kind": job.kind, "status": job.status, "progress": round(float(job.progress), 6),
        "created_at": _iso(job.created_at), "started_at": _iso(job.started_at), "finished_at": _iso(job.finished_at),
        "queue_wait_s": None if job.started_at is None else round(job.started_at - job.created_at, 4),
        "run_time_s": None if job.started_at is None or job.status == "queued"
        else round((job.finished_at or time.time()) - job.started_at, 4),
        "attempt": job.attempt, "worker": job.worker, "owner": job.owner,
        "links": {"self": f"/api/v1/jobs/{job.id}", "page": f"/jobs/{job.id}"},
    }
    if job.error and job.status == "failed":
        d["error"] = job.error
    if job.note:
        d["note"] = job.note
    if full:
        d["input"] = job.input_data
        if job.status == "succeeded":
            d["result"] = job.result
    return d


def valid_job_id(job_id: str) -> bool:
    try:
        return str(uuid.UUID(job_id)) == job_id.lower()
    except ValueError:
        return False


def validate_job_input(kind_name: str, data: dict):
    """The kind's request model + its physical checks -> the validated request (JobInputError if not)."""
    kind = get_kind(kind_name)
    try:
        req = kind.request_model.model_validate(data)
    except ValidationError as e:
        raise JobInputError(e.errors(include_url=False, include_context=False)) from None
    if kind.check is not None:
        try:
            kind.check(req)
        except HANDLED + (ValueError, ArithmeticError) as e:
            field = getattr(e, "field", None)
            loc = tuple(field.split(".")) if field else ()
            msg = getattr(e, "reason", None) or str(e)
            raise JobInputError([{"type": "physical", "loc": loc, "msg": msg, "input": None}]) from None
    return req


def submit_job(jobs, kind: str, req, owner: str) -> Job:
    """Queue a validated request of ``kind`` (QueueFull beyond the queue or the owner's quota)."""
    return jobs.submit(kind, canonical_json(req), owner)


def read_job(jobs, job_id: str, owner: str) -> Job:
    job = jobs.store.get(job_id.lower(), owner) if valid_job_id(job_id) else None
    if job is None:
        raise JobNotFound(f"no job {job_id!r}")
    return job


def list_jobs(jobs, owner: str, limit: int = 20, offset: int = 0, status: str | None = None) -> dict:
    """The JSON of ``GET /api/v1/jobs``: the owner's jobs, newest first, without results."""
    items, total = jobs.store.list(owner, limit, offset, status)
    nxt = offset + len(items)
    return {"items": [job_json(j, full=False) for j in items], "total": total, "limit": limit, "offset": offset,
            "next_offset": nxt if nxt < total else None}


def cancel_job(jobs, job_id: str, owner: str) -> Job:
    """Cancel a job that has not finished, remove a finished one (API.md); JobNotFound if not the owner's."""
    read_job(jobs, job_id, owner)
    return jobs.cancel(job_id.lower(), owner)
