"""FastAPI dependencies shared by the REST routers (``app.api``) and the HTML pages (``app.web``),
as ``Annotated`` aliases: the settings, the caller's job owner (API key) and the running job service."""

from __future__ import annotations

import hashlib
import hmac
from typing import Annotated

from fastapi import Depends, Header, HTTPException, Request

from app.jobs.service import JobService
from app.services.cases import CaseStore, case_store_for
from app.settings import Settings, get_settings

SettingsDep = Annotated[Settings, Depends(get_settings)]


def job_owner(settings: SettingsDep, x_api_key: Annotated[str | None, Header(description="API key (when the service has FMAX_API_KEYS)")] = None) -> str:
    """'anonymous' when the service is open; else the id of the caller's key (401 without a valid one)."""
    keys = [k.strip() for k in (settings.api_keys or "").split(",") if k.strip()]
    if not keys:
        return "anonymous"
    if x_api_key:
        for k in keys:
            if hmac.compare_digest(k.encode(), x_api_key.encode()):
                return "key:" + hashlib.sha256(k.encode()).hexdigest()[:16]
    raise HTTPException(401, "a valid X-API-Key header is required", headers={"WWW-Authenticate": "X-API-Key"})


def job_service(request: Request) -> JobService:
    svc = getattr(request.app.state, "jobs", None)
    if svc is None:
        raise HTTPException(503, "the job service is not running")
    return svc


Owner = Annotated[str, Depends(job_owner)]
Jobs = Annotated[JobService, Depends(job_service)]


def case_store(settings: SettingsDep):
    """The case store (app.services.cases) in the job database's file."""
    return case_store_for(settings.job_db)


Cases = Annotated[CaseStore, Depends(case_store)]
