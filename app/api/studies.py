"""Design studies endpoint: Fmax over a floe-size distribution (issue 8)."""

from __future__ import annotations

from fastapi import APIRouter, Body

from app.schemas.studies import FLOE_SIZE_EXAMPLE, FloeSizeRequest, FloeSizeResult
from app.services import studies as service

router = APIRouter(prefix="/api/v1/headon", tags=["studies"])


@router.post("/floe-size", operation_id="headon_floe_size", response_model=FloeSizeResult,
             summary="Design bow force over a floe-size distribution and a number of impacts")
def floe_size(req: FloeSizeRequest = Body(openapi_examples={"power_law": {"summary": "ARCTIC, 5 m floes, Pareto 1.5", "value": FLOE_SIZE_EXAMPLE}})) -> dict:
    return service.floe_size(req)
