"""Head-on ram endpoints (docs/theory.md §2-5): parse -> ``app.services.headon`` -> respond."""

from __future__ import annotations

from fastapi import APIRouter, Body
from fastapi.responses import Response

from app.api.deps import SettingsDep
from app.schemas.headon import (
    HEADON_EXAMPLES,
    C2CorrectionRequest,
    C2CorrectionResult,
    HeadOnRequest,
    HeadOnResult,
)
from app.schemas.sweep import SWEEP_EXAMPLE, HeadOnSweepRequest, HeadOnSweepResult
from app.services import headon as service

router = APIRouter(prefix="/api/v1", tags=["head-on"])

#: a 10^5-point sweep is about 2 MB of JSON: sweeps get a larger body limit than other requests
SWEEP_MAX_BODY_BYTES = 8 * 1024 * 1024


@router.post("/headon", operation_id="headon_analytical", response_model=HeadOnResult,
             summary="Analytical head-on ram: Fmax, histories, hull girder envelopes",
             responses={200: {"headers": {"X-Cache": {"description": "hit: the answer of an identical earlier request",
                                                      "schema": {"type": "string", "enum": ["hit", "miss"]}}}}})
def headon(req: HeadOnRequest = Body(openapi_examples=HEADON_EXAMPLES)):
    body, state = service.headon_json_bytes(req)
    return Response(body, media_type="application/json", headers={"X-Cache": state})


@router.post("/c2-correction", operation_id="c2_correction", response_model=C2CorrectionResult,
             summary="Eq 70 pressure-area correction factor r(C2) and the energy-method force")
def c2_correction(req: C2CorrectionRequest) -> dict:
    return service.c2_correction(req)


@router.post("/headon/sweep", operation_id="headon_sweep", response_model=HeadOnSweepResult,
             max_body_size=SWEEP_MAX_BODY_BYTES,
             summary="Vectorised sweep of one or two inputs of the analytical head-on ram")
def sweep(settings: SettingsDep, req: HeadOnSweepRequest = Body(openapi_examples={"speed": {"summary": "ARCTIC, 2-10 kn", "value": SWEEP_EXAMPLE}})) -> dict:
    return service.sweep(req, settings.max_sweep_points)
