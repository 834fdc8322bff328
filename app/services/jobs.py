"""Background jobs as a request sees them (docs/api.md; issue 6): validate an input of a kind, submit,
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


def _retention_s() -> float:
    from app.settings import get_settings

    return get_settings().job_retention_days * 86400.0


def expired(job: Job, now: float | None = None) -> bool:
    """A finished job older than FMAX_JOB_RETENTION_DAYS (it reads as removed)."""
    return job.terminal and job.finished_at is not None and job.finished_at < (now or time.time()) - _retention_s()


_last_purge = [0.0]
PURGE_EVERY_S = 60.0


def purge_expired(jobs, force: bool = False) -> int:
    """Remove the jobs whose retention period is over (at most once a minute unless ``force``)."""
    now = time.time()
    if not force and now - _last_purge[0] < PURGE_EVERY_S:
        return 0
    _last_purge[0] = now
    return jobs.store.purge_finished_before(now - _retention_s())


def job_json(job: Job, full: bool = True) -> dict:
    """The JSON of ``GET /api/v1/jobs/{id}`` (``full=False``: without input and result, as in the list)."""
    d = {
        "id": job.id, "kind": job.kind, "status": job.status, "progress": round(float(job.progress), 6),
        "created_at": _iso(job.created_at), "started_at": _iso(job.started_at), "finished_at": _iso(job.finished_at),
        "expires_at": _iso(job.finished_at + _retention_s()) if job.terminal and job.finished_at else None,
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


def validate_job_input(kind_name: str, data):
    """The kind's request model + its physical checks -> the validated request (JobInputError if not).
    ``data`` is the input JSON, or an already validated request of the kind's model."""
    kind = get_kind(kind_name)
    if isinstance(data, kind.request_model):
        req = data
    else:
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


def submit_job(jobs, kind: str, req, owner: str, quota_key: str | None = None) -> Job:
    """Queue a validated request of ``kind`` (QueueFull beyond the queue or the quota of ``quota_key``,
    by default the owner's)."""
    purge_expired(jobs)
    if quota_key is None or quota_key == owner:
        return jobs.submit(kind, canonical_json(req), owner)
    return jobs.submit(kind, canonical_json(req), owner, quota_key)


def read_job(jobs, job_id: str, owner: str) -> Job:
    job = jobs.store.get(job_id.lower(), owner) if valid_job_id(job_id) else None
    if job is not None and expired(job):
        jobs.store.delete(job.id, owner)
        job = None
    if job is None:
        raise JobNotFound(f"no job {job_id!r}")
    return job


def list_jobs(jobs, owner: str, limit: int = 20, offset: int = 0, status: str | None = None,
              kind: str | None = None) -> dict:
    """The JSON of ``GET /api/v1/jobs``: the owner's jobs, newest first, without results; filtered by
    status and kind."""
    purge_expired(jobs)
    items, total = jobs.store.list(owner, limit, offset, status, kind)
    nxt = offset + len(items)
    return {"items": [job_json(j, full=False) for j in items], "total": total, "limit": limit, "offset": offset,
            "next_offset": nxt if nxt < total else None}


def cancel_job(jobs, job_id: str, owner: str) -> Job:
    """Cancel a job that has not finished, remove a finished one (docs/api.md): the answer is the job as it
    was cancelled or removed (404 afterwards for a removed one); JobNotFound if not the owner's."""
    job = read_job(jobs, job_id, owner)
    if job.terminal:
        jobs.store.delete(job.id, owner)
        return job
    return jobs.cancel(job_id.lower(), owner)
