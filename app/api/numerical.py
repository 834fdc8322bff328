"""Numerical 2D time-domain ram endpoint (docs/theory.md §6): parse -> ``app.services.numerical`` -> respond."""

from __future__ import annotations

from fastapi import APIRouter, Body

from app.schemas.numerical import NUMERICAL_EXAMPLE, NumericalRequest, NumericalResult
from app.services import numerical as service

router = APIRouter(prefix="/api/v1/headon", tags=["head-on"])


@router.post("/numerical", operation_id="headon_numerical", response_model=NumericalResult,
             summary="Numerical 2D time-domain ram for any pressure-area law (irreversible or two-way crushing)")
def numerical(req: NumericalRequest = Body(openapi_examples={"c2_0": {"summary": "ARCTIC, C1 3 MPa, C2 0, 4 kn", "value": NUMERICAL_EXAMPLE}})) -> dict:
    return service.numerical(req)
