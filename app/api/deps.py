"""Annotated dependency aliases of the routers (defined in ``app.deps``, shared with the HTML pages)."""

from __future__ import annotations

from app.deps import Jobs, Owner, QuotaKey, SettingsDep, job_owner, job_service

__all__ = ["Jobs", "Owner", "QuotaKey", "SettingsDep", "job_owner", "job_service"]
