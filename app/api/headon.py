"""Head-on ram endpoints (THEORY sections 2-5): parse -> ``app.services.headon`` -> respond."""

from __future__ import annotations

import hashlib
import threading
from collections import OrderedDict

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


class ResultCache:
    """The JSON answers of the last ``size`` distinct head-on cases (per worker process), keyed by the
    SHA-256 of the canonical input. The analytical solution is deterministic, so a design loop that
    asks again for a case it asked before gets the same bytes without the solve and the envelope
    (about 90 % of the request's work); the provenance says when it was computed."""

    def __init__(self, size: int = 256):
        self.size = size
        self._d: OrderedDict[str, bytes] = OrderedDict()
        self._lock = threading.Lock()

    def get(self, key: str) -> bytes | None:
        with self._lock:
            v = self._d.get(key)
            if v is not None:
                self._d.move_to_end(key)
            return v

    def put(self, key: str, value: bytes) -> None:
        with self._lock:
            self._d[key] = value
            self._d.move_to_end(key)
            while len(self._d) > self.size:
                self._d.popitem(last=False)

    def clear(self) -> None:
        with self._lock:
            self._d.clear()


HEADON_CACHE = ResultCache()


@router.post("/headon", operation_id="headon_analytical", response_model=HeadOnResult,
             summary="Analytical head-on ram: Fmax, histories, hull girder envelopes",
             responses={200: {"headers": {"X-Cache": {"description": "hit: the answer of an identical earlier request",
                                                      "schema": {"type": "string", "enum": ["hit", "miss"]}}}}})
def headon(req: HeadOnRequest = Body(openapi_examples=HEADON_EXAMPLES)):
    key = hashlib.sha256(req.model_dump_json().encode()).hexdigest()
    body = HEADON_CACHE.get(key)
    state = "hit"
    if body is None:
        state = "miss"
        body = HeadOnResult.model_validate(service.headon(req)).model_dump_json().encode()
        HEADON_CACHE.put(key, body)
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
