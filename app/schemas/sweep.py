"""Analytical head-on sweep request and result (docs/api.md: POST /api/v1/headon/sweep)."""

from __future__ import annotations

from pydantic import Field, model_validator

from app.schemas.common import Out, Provenance, Strict
from app.schemas.headon import ARCTIC_EXAMPLE, HeadOnRequest


class HeadOnSweepRequest(Strict):
    """Sweep one or two inputs of a head-on case; ``parameter`` is a dotted path (``ice.kappa``) or a
    bare field name where unique (``kappa``, ``stem_angle_deg``), or ``geosim_scale`` (L x s, M x s^3,
    Awp x s^2, same ice and lambda). Two parameters make a grid (values x values2, row-major)."""

    case: HeadOnRequest
    parameter: str = Field(min_length=1, max_length=64)
    values: list[float] = Field(min_length=1, max_length=100_000)
    parameter2: str | None = Field(None, min_length=1, max_length=64)
    values2: list[float] | None = Field(None, min_length=1, max_length=100_000)
    include_modes: bool = Field(False, description="also return frequencies, amplitudes A_j and residues per point")

    @model_validator(mode="after")
    def _pair(self):
        if (self.parameter2 is None) != (self.values2 is None):
            raise ValueError("parameter2 and values2 go together")
        return self


SWEEP_EXAMPLE = {"case": ARCTIC_EXAMPLE, "parameter": "speed_kn", "values": [2, 4, 6, 8, 10]}


class HeadOnSweepResult(Out):
    parameter: str = Field(description="the resolved dotted path")
    values: list[float]
    parameter2: str | None = None
    values2: list[float] | None = None
    shape: list[int]
    fmax_normal_mn: list[float]
    fmax_vertical_mn: list[float]
    time_of_max_s: list[float]
    contact_duration_s: list[float]
    kappa: list[float]
    rule_fmax_normal_mn: list[float]
    c2_factor: list[float]
    c2_corrected_fmax_normal_mn: list[float]
    frequencies_hz: list[list[float]] | None = None
    amplitudes: list[list[float]] | None = None
    residues: list[list[float]] | None = None
    provenance: Provenance
