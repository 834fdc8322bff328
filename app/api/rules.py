"""IACS UR I2 Polar Class design loads endpoint (issue 7): parse -> ``app.services.rules`` -> respond."""

from __future__ import annotations

from fastapi import APIRouter

from app.schemas.rules import PolarClassRequest, PolarClassResult
from app.services import rules as service

router = APIRouter(prefix="/api/v1/rules", tags=["rules"])


@router.post("/polar-class", operation_id="rules_polar_class", response_model=PolarClassResult,
             summary="IACS UR I2 Polar Class design ice loads (ramming bow force, girder loads, bow-area load)")
def polar_class(req: PolarClassRequest) -> dict:
    return service.polar_class(req)
