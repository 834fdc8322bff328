"""Design-rule synthesis (issue 15, docs/api.md "Design-rule synthesis", docs/theory.md §10)."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from app.schemas.common import Out, Provenance, SparseOut, Strict
from app.schemas.headon import ARCTIC_EXAMPLE, HeadOnRequest

#: largest sample count answered synchronously by POST /api/v1/rules/synthesis (more: job kind rule_synthesis)
SYNC_MAX_SAMPLES = 10**5
#: largest sample count of a rule_synthesis job (core.studies.synthesis.MAX_SAMPLES)
JOB_MAX_SAMPLES = 10**7

SynthesisTarget = Literal["fmax_normal_mn", "fmax_vertical_mn", "moment_peak_mnm"]
SynthesisTerm = Literal["kappa", "sin_stem_angle", "tan_stem_angle", "displacement_buoyancy", "speed_m_s", "mass_ratio",
                        "floe_mass_factor", "hull_stiffness_lambda", "length_m"]
EQ61_TERMS = ["kappa", "sin_stem_angle", "displacement_buoyancy", "speed_m_s"]


class RangeSpec(Strict):
    """One sampled input, in the unit of its API path: uniform on [min, max], or uniform in its
    logarithm with ``log`` (min > 0)."""

    min: float = Field(allow_inf_nan=False)
    max: float = Field(allow_inf_nan=False)
    log: bool = False


class RuleSynthesisRequest(Strict):
    """Fit F = C prod(term_k ^ e_k) to the exact head-on solution sampled over ranges of a base case."""

    case: HeadOnRequest = Field(description="the base case; every input not ranged keeps its value")
    ranges: dict[str, RangeSpec] = Field(
        min_length=1, max_length=16,
        description="sampled inputs keyed by the sweep's dotted API paths (ship.stem_angle_deg, ice.kappa, speed_kn, "
                    "ice.floe.diameter_m, ...) or geosim_scale (L x s, M x s^3, Awp x s^2)")
    target: SynthesisTarget = Field("fmax_normal_mn", description="the fitted quantity")
    terms: list[SynthesisTerm] = Field(default_factory=lambda: list(EQ61_TERMS), min_length=1, max_length=9,
                                       description="SI terms of the rule (docs/api.md)")
    samples: int = Field(4096, ge=16, le=JOB_MAX_SAMPLES,
                         description=f"samples of the exact model; synchronously at most {SYNC_MAX_SAMPLES}")
    sampling: Literal["sobol", "lhs", "random"] = "sobol"
    seed: int | None = Field(1, ge=0, le=2**63 - 1, description="null: a fresh seed, reported in the answer")
    conservative_quantile: float = Field(0.95, gt=0, lt=1, allow_inf_nan=False)


RULE_SYNTHESIS_EXAMPLE = {
    "case": ARCTIC_EXAMPLE,
    "ranges": {"ship.stem_angle_deg": {"min": 20, "max": 40}, "ice.kappa": {"min": 0.1, "max": 1},
               "speed_kn": {"min": 2, "max": 10}, "geosim_scale": {"min": 0.5, "max": 2, "log": True}},
    "target": "fmax_normal_mn", "terms": EQ61_TERMS, "samples": 4096, "sampling": "sobol", "seed": 1,
    "conservative_quantile": 0.95,
}


class ErrorPercentOut(Out):
    """e = 100 (rule / exact - 1) [%] over the fitted samples."""

    min: float
    p5: float
    p50: float
    p95: float
    max: float


class RefusalOut(Out):
    """Samples the exact model refused for one reason (docs/theory.md §10)."""

    reason: str = Field(description="e.g. non_positive, or model:<input> for an input the model cannot represent")
    count: int


class FitOut(Out):
    r2: float = Field(description="r^2 of ln F")
    samples: int = Field(description="samples requested")
    fitted: int = Field(description="samples the model accepted and the fit used")
    refused: int
    refusals: list[RefusalOut] = Field(description="refused samples, one item per reason (sorted by reason; docs/theory.md §10)")
    rank: int = Field(description="rank of [1, ln t]; below len(terms) + 1 the terms are collinear")
    error_percent: ErrorPercentOut
    error_percent_conservative: ErrorPercentOut = Field(description="the same with coefficient_conservative")


class Eq61ExponentsOut(SparseOut):
    """Eq 61's exponents of the rule's terms that eq 61 has (the others absent)."""

    kappa: float | None = None
    sin_stem_angle: float | None = None
    displacement_buoyancy: float | None = None
    speed_m_s: float | None = None


class Eq61ComparisonOut(Out):
    error_percent: ErrorPercentOut = Field(description="eq 61 (one-line formula) against the exact model, same samples")
    in_validity_range_fraction: float = Field(description="share of the samples inside eq 61's stated range")
    exponents: Eq61ExponentsOut = Field(description="eq 61's exponents of the same terms, where it has them")


class ComparisonOut(Out):
    eq61: Eq61ComparisonOut | None = Field(description="for the normal-force target only")


class TimingOut(Out):
    solve_s: float
    total_s: float


class RuleSynthesisResult(Out):
    target: SynthesisTarget
    terms: list[str]
    coefficient: float = Field(description="C in SI: the rule gives N (forces) or N m (moment) with the terms in SI")
    exponents: list[float]
    coefficient_conservative: float = Field(description="C for which conservative_quantile of samples have rule >= exact")
    conservative_quantile: float
    formula: str
    formula_html: str = Field(description="the formula with <sup> exponents")
    fit: FitOut
    comparison: ComparisonOut
    sampling: str
    seed: int
    ranges: dict[str, RangeSpec]
    warnings: list[str]
    timing: TimingOut
    provenance: Provenance
