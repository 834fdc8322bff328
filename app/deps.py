"""FastAPI dependencies shared by the REST routers (``app.api``) and the HTML pages (``app.web``),
as ``Annotated`` aliases: the settings, the caller's job owner (API key) and the running job service.

The API key is the ``ApiKey`` security scheme of the OpenAPI document (header ``X-API-Key``). The
HTML job pages may carry it instead in a signed session cookie (``app.web.jobs``: entered once,
HttpOnly, SameSite=Strict, expiring). Without keys (open mode) every caller is ``anonymous``, but
quotas count per client address (``quota_key``), so one client cannot use up everyone's share."""

from __future__ import annotations

import hashlib
import hmac
from typing import Annotated

from fastapi import Depends, HTTPException, Request, Security
from fastapi.security import APIKeyHeader

from app.jobs.service import JobService
from app.services.cases import CaseStore, case_store_for
from app.settings import Settings, get_settings

SettingsDep = Annotated[Settings, Depends(get_settings)]

#: the OpenAPI security scheme of the jobs API (named ApiKey in components.securitySchemes)
api_key_scheme = APIKeyHeader(name="X-API-Key", scheme_name="ApiKey", auto_error=False,
                              description="API key, required when the service has FMAX_API_KEYS")

from app.session import SESSION_COOKIE  # noqa: E402


def configured_keys(settings: Settings) -> list[str]:
    return [k.strip() for k in (settings.api_keys or "").split(",") if k.strip()]


def key_owner(settings: Settings, key: str | None) -> str | None:
    """The owner id of a valid key ('anonymous' in open mode), None for a missing or wrong key."""
    keys = configured_keys(settings)
    if not keys:
        return "anonymous"
    if key:
        for k in keys:
            if hmac.compare_digest(k.encode(), key.encode()):
                return "key:" + hashlib.sha256(k.encode()).hexdigest()[:16]
    return None


SAFE_METHODS = ("GET", "HEAD", "OPTIONS")


def session_owner(request: Request, settings: Settings) -> str | None:
    """The owner of a valid session cookie of the HTML pages (None without one).

    CSRF: a request that changes something (POST, DELETE) on the strength of the cookie must carry
    the session's token, in the ``X-CSRF-Token`` header (the pages' scripts) or, for an HTML form,
    in its ``csrf_token`` field (checked by the page's handler, told by ``request.state.csrf_token``)."""
    from app.session import CSRF_HEADER, csrf_ok, read_session

    raw = request.cookies.get(SESSION_COOKIE)
    data = read_session(settings, raw) if raw else None
    if not data:
        return None
    if request.method not in SAFE_METHODS:
        media = (request.headers.get("content-type") or "").split(";", 1)[0].strip().lower()
        if media in ("application/x-www-form-urlencoded", "multipart/form-data"):
            request.state.csrf_token = data.get("csrf")  # the form handler compares its field
        elif not csrf_ok(data, request.headers.get(CSRF_HEADER)):
            raise HTTPException(403, "the X-CSRF-Token header does not match the session")
    request.state.session = data
    return data["owner"]


def job_owner(request: Request, settings: SettingsDep,
              x_api_key: Annotated[str | None, Security(api_key_scheme)] = None) -> str:
    """'anonymous' when the service is open; else the id of the caller's key (401 without a valid one).
    A signed session cookie of the HTML pages counts as the key it was made from."""
    owner = key_owner(settings, x_api_key)
    if owner is not None:
        return owner
    owner = session_owner(request, settings)
    if owner is not None:
        return owner
    raise HTTPException(401, "a valid X-API-Key header is required", headers={"WWW-Authenticate": "X-API-Key"})


def page_owner(request: Request, settings: SettingsDep) -> str | None:
    """The owner of an HTML page request (key header, or session cookie), None when a key is needed."""
    try:
        return job_owner(request, settings, request.headers.get("x-api-key"))
    except HTTPException as e:
        if e.status_code == 401:
            return None
        raise


def quota_key(request: Request, owner: Annotated[str, Depends(job_owner)]) -> str:
    """Whose quota a submission counts against: the key, or (open mode) the client address."""
    if owner != "anonymous":
        return owner
    host = request.client.host if request.client else "unknown"
    return "addr:" + hashlib.sha256(host.encode()).hexdigest()[:16]


def job_service(request: Request) -> JobService:
    svc = getattr(request.app.state, "jobs", None)
    if svc is None:
        raise HTTPException(503, "the job service is not running")
    return svc


Owner = Annotated[str, Depends(job_owner)]
PageOwner = Annotated[str | None, Depends(page_owner)]
QuotaKey = Annotated[str, Depends(quota_key)]
Jobs = Annotated[JobService, Depends(job_service)]


def case_store(settings: SettingsDep):
    """The case store (app.services.cases) in the job database's file."""
    return case_store_for(settings.job_db)


Cases = Annotated[CaseStore, Depends(case_store)]
