"""Shoulder (glancing) impact input and results (docs/api.md; docs/theory.md §7, docs/theory-shoulder.md).

Every [choice] of docs/theory.md §7 is an option with the stated default.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from app.schemas.common import Out, Provenance, Strict
from core.constants import RHO_W


class ShoulderShip(Strict):
    length_m: float = Field(gt=5, le=500, description="length L [m]")
    beam_m: float = Field(gt=1, le=100, description="beam B [m]")
    draught_m: float = Field(gt=0.5, le=40, description="draught T [m]")
    block_coefficient: float | None = Field(None, gt=0.3, le=1.0, description="C_b; or give displacement_t")
    displacement_t: float | None = Field(None, gt=1, le=1e6, description="displacement [t]; or give block_coefficient")
    waterline_angle_deg: float = Field(gt=0, lt=90, description="waterline angle alpha at the impact point [deg]")
    normal_frame_angle_deg: float = Field(gt=0, lt=90, description="normal frame angle beta_n [deg]")
    waterplane_coefficient: float | None = Field(None, gt=0.3, le=1.0, description="C_wp; default (1 + 2 C_b)/3")
    kg_m: float | None = Field(None, gt=0, le=100, description="KG [m]; default (KB + T)/2")

    @model_validator(mode="after")
    def _one(self):
        if (self.block_coefficient is None) == (self.displacement_t is None):
            raise ValueError("give exactly one of block_coefficient, displacement_t")
        return self


DEPRECATED = {"deprecated": True}


class ShoulderIce(Strict):
    """Floe and ice. Names consistent with the head-on API: ``floe_diameter_m`` (as ``floe.diameter_m``)
    and ``crushing_pressure_mpa`` (MPa, as ``pressure_c1_mpa``); ``floe_radius_m`` and
    ``crushing_pressure_kpa`` are deprecated aliases that keep working."""

    floe_diameter_m: float | None = Field(None, gt=1.0, le=20000, description="floe diameter 2R [m] (or the deprecated floe_radius_m)")
    floe_radius_m: float | None = Field(None, gt=0.5, le=10000, description="deprecated: floe radius R [m]; use floe_diameter_m",
                                        json_schema_extra=DEPRECATED)
    thickness_m: float = Field(gt=0.05, le=30, description="floe thickness h [m]")
    density_kg_m3: float = Field(900.0, ge=700, lt=RHO_W, description="ice density [kg/m3]")
    crushing_pressure_mpa: float | None = Field(None, ge=1e-3, le=100, description="constant crushing pressure p_cr [MPa]")
    crushing_pressure_kpa: float | None = Field(None, ge=1.0, le=1e5, description="deprecated: p_cr [kPa]; use crushing_pressure_mpa",
                                                json_schema_extra=DEPRECATED)
    pressure_c1_mpa: float | None = Field(None, ge=1e-3, le=100, description="C1 of p = C1 A^-C2 [MPa] (instead of p_cr)")
    pressure_exponent_c2: float = Field(0.0, ge=0, lt=1, description="C2 of p = C1 A^-C2 [-]")
    edge: Literal["circular", "angular"] = Field("circular", description="floe edge shape (eq 91 or eqs 92-93)")
    edge_angle_deg: float = Field(90.0, gt=0, lt=180, description="opening angle of an angular edge [deg]")
    approach_angle_deg: float = Field(0.0, gt=-90, lt=90, description="approach angle of an angular edge (eq 93) [deg]")
    initial_gap_m: float = Field(0.0, ge=0, le=100, description="start distance along the plate normal [m]")

    @model_validator(mode="after")
    def _one(self):
        if self.floe_diameter_m is not None:
            if self.floe_radius_m is not None and abs(self.floe_radius_m - self.floe_diameter_m / 2) > 1e-9 * self.floe_diameter_m:
                raise ValueError("give one of floe_diameter_m, floe_radius_m (deprecated), or both consistent")
            self.floe_radius_m = self.floe_diameter_m / 2.0
        elif self.floe_radius_m is None:
            raise ValueError("give floe_diameter_m (or the deprecated floe_radius_m)")
        if self.crushing_pressure_mpa is not None:
            if self.crushing_pressure_kpa is not None and abs(self.crushing_pressure_kpa - 1e3 * self.crushing_pressure_mpa) > 1e-9 * self.crushing_pressure_kpa:
                raise ValueError("give one of crushing_pressure_mpa, crushing_pressure_kpa (deprecated), or both consistent")
            self.crushing_pressure_kpa = 1e3 * self.crushing_pressure_mpa
        if self.crushing_pressure_kpa is not None and self.pressure_c1_mpa is not None:
            raise ValueError("give one of crushing_pressure_mpa (or crushing_pressure_kpa), pressure_c1_mpa")
        return self


class ShoulderOptions(Strict):
    """docs/theory.md §7 [choice] options; defaults as stated there."""

    beta_convention: Literal["vertical", "horizontal"] = Field("vertical", description="beta_n measured from the vertical (Popov/IACS) or the horizontal")
    impact_point_fraction: float = Field(0.75, gt=0, le=1, description="impact point at this fraction of the half-beam from the stem")
    plate_aft_limit: bool = Field(False, description="True: no contact aft of the shoulder (plate cut at the half-beam)")
    elastic_layer_m: float = Field(0.10, gt=0, le=2, description="elastic layer thickness elast [m]")
    elastic_layer: Literal["crushed", "onset"] = "crushed"
    area_mode: Literal["current", "literal"] = "current"
    thickness_cap: bool = False
    friction: float = Field(0.0, ge=0, le=1, description="Coulomb friction at the contact (the text names none)")
    drag_coefficient: float = Field(1.0, ge=0, le=10, description="cross-flow drag C_D of sway and yaw")
    ship_drag: bool = True
    ice_drag: bool = True
    cx: float = Field(1.1, gt=0, le=5)
    cy: float = Field(2.0, gt=0, le=5)
    cz: float = Field(1.5, gt=0, le=5)
    ci_roll: float = Field(1.2, gt=0, le=5)
    ci_pitch: float = Field(1.5, gt=0, le=5)
    ci_yaw: float = Field(2.0, gt=0, le=5)


class ShoulderSimulation(Strict):
    dt_s: float = Field(0.005, gt=1e-5, le=0.1, description="RK4 time step [s]")
    duration_s: float = Field(15.0, gt=0, le=600, description="simulated time [s]")
    method: Literal["rk4", "adaptive"] = "rk4"
    max_points: int = Field(2000, ge=10, le=20000, description="points of the returned histories")


class ShoulderRequest(Strict):
    ship: ShoulderShip
    ice: ShoulderIce
    speed_m_s: float | None = Field(None, ge=0.025, le=15.5, description="initial ship speed v0 [m/s]")
    speed_kn: float | None = Field(None, ge=0.05, le=30, description="initial ship speed v0 [kn]")
    options: ShoulderOptions = Field(default_factory=ShoulderOptions)
    simulation: ShoulderSimulation = Field(default_factory=ShoulderSimulation)

    @model_validator(mode="after")
    def _one_speed(self):
        if (self.speed_kn is None) == (self.speed_m_s is None):
            raise ValueError("give exactly one of speed_m_s, speed_kn")
        return self


SHOULDER_EXAMPLE = {
    "ship": {"length_m": 100, "beam_m": 13.33, "draught_m": 5, "block_coefficient": 0.8,
             "waterline_angle_deg": 40, "normal_frame_angle_deg": 75},
    "ice": {"floe_radius_m": 50, "thickness_m": 3, "crushing_pressure_kpa": 100},
    "speed_m_s": 5,
}


class ShoulderEstimateResult(Out):
    fmax_normal_mn: float = Field(description="1D energy (Popov) estimate of the normal force")
    fmax_mn: float = Field(description="deprecated: the same as fmax_normal_mn", json_schema_extra=DEPRECATED)
    time_of_max_s: float | None
    effective_mass_t: float
    ship_effective_mass_t: float
    ice_effective_mass_t: float
    normal_speed_m_s: float
    energy_mj: float = Field(description="normal kinetic energy absorbed [MJ]")
    energy_kj: float = Field(description="deprecated: energy_mj in kJ", json_schema_extra=DEPRECATED)
    penetration_m: float
    contact_area_m2: float
    provenance: Provenance


# --------------------------------------------------------------------- results of the shoulder job kinds

class ShoulderEstimateOut(Out):
    """The 1D energy (Popov) estimate beside a 3D run."""

    fmax_normal_mn: float | None = Field(None, description="absent in results computed before this name existed")
    fmax_mn: float = Field(description="deprecated: the same as fmax_normal_mn", json_schema_extra=DEPRECATED)
    time_of_max_s: float | None
    effective_mass_t: float
    ship_effective_mass_t: float
    ice_effective_mass_t: float
    normal_speed_m_s: float
    energy_mj: float | None = Field(None, description="normal kinetic energy absorbed [MJ]")
    energy_kj: float = Field(description="deprecated: energy_mj in kJ", json_schema_extra=DEPRECATED)
    penetration_m: float
    contact_area_m2: float


class ShoulderForceHistoryOut(Out):
    time_s: list[float]
    force_mn: list[float]


class ShoulderShipMotionOut(Out):
    surge_m: list[float]
    sway_m: list[float]
    heave_m: list[float]
    roll_deg: list[float]
    pitch_deg: list[float]
    yaw_deg: list[float]


class ShoulderFloeMotionOut(Out):
    u_m: list[float]
    w_m: list[float]
    pitch_deg: list[float]


class ContactTrackOut(Out):
    """Contact point in the hull frame [m]; null while there is no contact."""

    x: list[float | None]
    y: list[float | None]
    z: list[float | None]


class ShoulderRunResult(Out):
    """Result of a job of kind ``shoulder`` (and each case of a ``shoulder_batch``)."""

    fmax_mn: float = Field(description="peak normal contact force of the 3D run")
    time_of_max_s: float
    n_contact_peaks: int
    max_penetration_m: float
    first_peak_mn: float | None
    first_peak_time_s: float | None
    max_roll_deg: float
    energy_residual: float
    solver: str
    dt_s: float | None
    n_steps: int
    warnings: list[str]
    time_history: ShoulderForceHistoryOut | None = Field(None, description="absent in a batch without include_histories")
    ship_motion: ShoulderShipMotionOut | None = None
    floe_motion: ShoulderFloeMotionOut | None = None
    contact_track_hull_m: ContactTrackOut | None = None
    estimate: ShoulderEstimateOut
    provenance: Provenance | None = Field(None, description="absent on the cases of a batch (the batch has one)")


class ShoulderBatchResult(Out):
    """Result of a job of kind ``shoulder_batch``."""

    n_cases: int
    fmax_mn: list[float]
    time_of_max_s: list[float]
    estimate_fmax_mn: list[float]
    cases: list[ShoulderRunResult]
    provenance: Provenance


class ShoulderSweepResult(Out):
    """Result of a job of kind ``shoulder_sweep``."""

    parameter: str
    values: list[float]
    fmax_mn: list[float]
    time_of_max_s: list[float]
    n_contact_peaks: list[int]
    max_roll_deg: list[float]
    estimate_fmax_mn: list[float]
    provenance: Provenance
