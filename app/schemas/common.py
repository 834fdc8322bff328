"""Shared pydantic building blocks: strict, closed models and the provenance block."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict


class Strict(BaseModel):
    """Strict request model: JSON numbers only (``true`` is not a number; NaN, Infinity and 1e309 are
    not finite numbers), unknown fields rejected."""

    model_config = ConfigDict(strict=True, extra="forbid", populate_by_name=False, allow_inf_nan=False)


class Out(BaseModel):
    """Response model."""

    model_config = ConfigDict(extra="forbid")


class Provenance(Out):
    software: str
    version: str
    input_sha256: str
    computed_at_utc: str
    method: str
