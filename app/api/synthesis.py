"""Design-rule synthesis endpoint (issue 15): parse -> ``app.services.synthesis`` -> respond."""

from __future__ import annotations

from fastapi import APIRouter, Body

from app.schemas.synthesis import RULE_SYNTHESIS_EXAMPLE, RuleSynthesisRequest, RuleSynthesisResult
from app.services import synthesis as service

router = APIRouter(prefix="/api/v1/rules", tags=["rules"])


@router.post("/synthesis", operation_id="rules_synthesis", response_model=RuleSynthesisResult,
             summary="Fit a rule of eq 61's form to the exact head-on solution over sampled ranges (up to 10^5 samples)")
def synthesis(req: RuleSynthesisRequest = Body(openapi_examples={"arctic": {
        "summary": "M.V. ARCTIC over beta 20-40 deg, kappa 0.1-1, 2-10 kn, geosims 0.5-2", "value": RULE_SYNTHESIS_EXAMPLE}})) -> dict:
    return service.synthesize_sync(req)
