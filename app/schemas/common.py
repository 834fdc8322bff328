"""Shared pydantic building blocks: strict, closed models and the provenance block."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, model_serializer


class Strict(BaseModel):
    """Strict request model: JSON numbers only (``true`` is not a number; NaN, Infinity and 1e309 are
    not finite numbers), unknown fields rejected."""

    model_config = ConfigDict(strict=True, extra="forbid", populate_by_name=False, allow_inf_nan=False)


class Out(BaseModel):
    """Response model."""

    model_config = ConfigDict(extra="forbid")


class SparseOut(Out):
    """Response model of an object whose keys are a known set of which only some are present (e.g. the
    bending modes of a case): every field optional, an absent one left out of the JSON (not null), so
    the object keeps the shape of the former string-keyed map while a generated client gets named,
    typed attributes instead of a dict."""

    @model_serializer(mode="wrap")
    def _drop_absent(self, handler):
        return {k: v for k, v in handler(self).items() if v is not None}


class HealthOut(Out):
    """``GET /healthz`` (for app.main's route: ``response_model=HealthOut``)."""

    status: str = "ok"


class Provenance(Out):
    software: str
    version: str
    input_sha256: str
    computed_at_utc: str
    method: str
