"""Numerical 2D ram request and result (docs/api.md: POST /api/v1/headon/numerical; docs/theory.md §6)."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from app.schemas.common import Out, Provenance
from app.schemas.headon import ARCTIC_EXAMPLE, HeadOnRequest


class NumericalRequest(HeadOnRequest):
    """The head-on case plus the time-domain options. The contact law is the ice's C1/C2 (any C2 in
    [0, 1)) or, when the ice is given by keq or kappa, the linear (C2 = 0.5) law of that stiffness."""

    crushing: Literal["irreversible", "two-way"] = Field("irreversible", description="irreversible crushing (default) or the analytical model's two-way spring")
    pressure_law: Literal["power", "constant"] = Field("power", description="p = C1 A^-C2, or constant pressure p = C1")
    method: Literal["adaptive", "rk4"] = Field("adaptive", description="adaptive solver with events, or fixed-step RK4")
    dt_s: float | None = Field(None, ge=1e-5, le=1.0, description="RK4 step [s]; default the fastest period / 32")
    max_time_s: float | None = Field(None, gt=0, le=600, description="cap on simulated time [s]; default 10 x the analytical contact")
    bow_dof: Literal["separate", "combined"] = Field("separate", description="heave and pitch, or the combined bow heave of Fig 30")


NUMERICAL_EXAMPLE = {
    **ARCTIC_EXAMPLE,
    "ice": {"pressure_c1_mpa": 3.0, "pressure_exponent_c2": 0.0, "friction": 0.1},
    "crushing": "irreversible",
}


class PressureLawOut(Out):
    kind: str
    c1_mpa: float
    c2: float
    elastic_stiffness_mn_m: float


class NumericalHistoryOut(Out):
    time_s: list[float]
    normal_force_mn: list[float]
    vertical_force_mn: list[float]
    indentation_m: list[float]
    crush_depth_m: list[float]
    surge_velocity_m_s: list[float]
    heave_m: list[float]
    pitch_deg: list[float]
    analytical_normal_force_mn: list[float] = Field(description="the analytical (C2 = 0.5, two-way) force at the same times (Fig 31)")


class NumericalResult(Out):
    fmax_normal_mn: float
    fmax_vertical_mn: float
    time_of_max_s: float
    contact_duration_s: float
    n_contacts: int = Field(description="separate contact intervals before the ship backs away")
    max_indentation_m: float
    crushing: str
    method: str
    bow_dof: str
    law: PressureLawOut
    analytical_fmax_normal_mn: float = Field(description="analytical Fmax with keq of the law at C2 = 0.5 (eq 38)")
    eq70_fmax_normal_mn: float = Field(description="analytical Fmax x r(C2) of eq 70")
    c2_factor: float
    bounce_period_s: float
    n_steps: int
    time_history: NumericalHistoryOut
    warnings: list[str]
    provenance: Provenance


class NumericalSweepResult(Out):
    """Result of a job of kind ``numerical_sweep``."""

    parameter: str
    values: list[float]
    crushing: str
    fmax_normal_mn: list[float]
    time_of_max_s: list[float]
    contact_duration_s: list[float]
    n_contacts: list[int]
    analytical_fmax_normal_mn: list[float]
    eq70_fmax_normal_mn: list[float]
    provenance: Provenance
