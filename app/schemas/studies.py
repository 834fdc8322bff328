"""Design studies: floe-size distribution of Fmax (issue 8)."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from app.schemas.common import Out, Provenance, Strict
from app.schemas.headon import ARCTIC_EXAMPLE, HeadOnRequest


class FloeSizeDistributionSpec(Strict):
    """Per-impact distribution of floe diameters."""

    kind: Literal["exponential", "power_law", "tabulated"]
    min_diameter_m: float = Field(10.0, gt=0, le=1e5, description="smallest floe diameter d_min [m]")
    mean_diameter_m: float | None = Field(None, gt=0, le=1e6, description="exponential: mean diameter [m]")
    exponent: float | None = Field(None, gt=0.1, le=10, description="power law: P(D > d) = (d/d_min)^-exponent")
    max_diameter_m: float | None = Field(None, gt=0, le=1e7, description="truncation (renormalised) [m]")
    diameters_m: list[float] | None = Field(None, min_length=2, max_length=1000, description="tabulated diameters [m]")
    cumulative_probability: list[float] | None = Field(None, min_length=2, max_length=1000,
                                                       description="tabulated P(D <= d), increasing to 1")

    @model_validator(mode="after")
    def _check(self):
        if self.kind == "exponential" and (self.mean_diameter_m is None or self.mean_diameter_m <= self.min_diameter_m):
            raise ValueError("exponential: give mean_diameter_m larger than min_diameter_m")
        if self.kind == "power_law" and self.exponent is None:
            raise ValueError("power_law: give exponent")
        if self.kind == "tabulated":
            d, c = self.diameters_m, self.cumulative_probability
            if d is None or c is None or len(d) != len(c):
                raise ValueError("tabulated: give diameters_m and cumulative_probability of the same length")
            if any(b <= a for a, b in zip(d, d[1:])) or any(b < a for a, b in zip(c, c[1:])):
                raise ValueError("tabulated: diameters must increase strictly and probabilities must not decrease")
            if not (0.0 <= c[0] and abs(c[-1] - 1.0) < 1e-9):
                raise ValueError("tabulated: cumulative_probability must lie in [0, 1] and end at 1")
        if self.max_diameter_m is not None and self.max_diameter_m <= self.min_diameter_m:
            raise ValueError("max_diameter_m must exceed min_diameter_m")
        return self


class FloeSizeRequest(Strict):
    case: HeadOnRequest = Field(description="the head-on case; its ice.floe gives thickness and density (diameter ignored)")
    distribution: FloeSizeDistributionSpec
    impacts: int = Field(ge=1, le=10**9, description="number of floe impacts over the design life")
    exceedance_probability: float = Field(0.01, gt=0, lt=1, description="lifetime probability that the design force is exceeded")
    grid_points: int = Field(2001, ge=101, le=20001, description="diameter grid of the quadrature")


FLOE_SIZE_EXAMPLE = {
    "case": {**ARCTIC_EXAMPLE, "ice": {"equivalent_stiffness_mn_m": 8.0, "floe": {"diameter_m": 100, "thickness_m": 5}}},
    "distribution": {"kind": "power_law", "min_diameter_m": 10, "exponent": 1.5},
    "impacts": 1000, "exceedance_probability": 0.01,
}


class FloeSizeResult(Out):
    design_force_mn: float = Field(description="normal force exceeded with the given lifetime probability")
    design_diameter_m: float | None = Field(description="the floe diameter that gives it (Fmax monotone in D)")
    infinite_ice_fmax_mn: float
    smallest_floe_fmax_mn: float
    monotone_in_diameter: bool
    diameter_m: list[float]
    fmax_normal_mn: list[float]
    cumulative_probability: list[float]
    force_mn: list[float]
    exceedance_per_impact: list[float]
    exceedance_lifetime: list[float]
    warnings: list[str] = Field(default_factory=list, description="results outside what the study's inputs can "
                                "support, e.g. a design floe larger than any physical floe field")
    provenance: Provenance
