"""Shoulder impact: the synchronous 1D energy estimate (the 3D run is a background job)."""

from __future__ import annotations

from fastapi import APIRouter, Body

from app.schemas.shoulder import SHOULDER_EXAMPLE, ShoulderEstimateResult, ShoulderRequest
from app.services import shoulder as service

router = APIRouter(prefix="/api/v1/shoulder", tags=["shoulder"])


@router.post("/estimate", operation_id="shoulder_estimate", response_model=ShoulderEstimateResult,
             summary="1D energy (Popov) estimate of a shoulder impact on a floe")
def estimate(req: ShoulderRequest = Body(openapi_examples={"report_run": {"summary": "100 m ship, 50 m floe", "value": SHOULDER_EXAMPLE}})) -> dict:
    return service.estimate(req)
