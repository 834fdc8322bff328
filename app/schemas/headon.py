"""Head-on ram request and result models (docs/api.md: ship, ice, scenario; docs/theory.md §1-5).

Engineers' units at this edge (t, kn, deg, MN, MPa); ``app.convert`` turns them into SI for ``core``.
Defaults of the optional ship coefficients are the report's Table 2 values (M.V. ARCTIC).
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from app.schemas.common import Out, Provenance, SparseOut, Strict
from core.constants import RHO_W, TONNE

Positive = Annotated[float, Field(gt=0)]


class TabulatedDistribution(Strict):
    """Sectional mass and waterline breadth tabulated from the stern (x'/L = 0) to the bow (1)."""

    x_over_l: list[Annotated[float, Field(ge=0, le=1)]] = Field(min_length=2, max_length=1001)
    mass_t_per_m: list[Annotated[float, Field(ge=0, le=1e6)]] = Field(min_length=2, max_length=1001)
    breadth_m: list[Annotated[float, Field(ge=0, le=1e3)]] = Field(min_length=2, max_length=1001)

    @model_validator(mode="after")
    def _check(self):
        n = len(self.x_over_l)
        if len(self.mass_t_per_m) != n or len(self.breadth_m) != n:
            raise ValueError("x_over_l, mass_t_per_m and breadth_m must have the same length")
        if any(b <= a for a, b in zip(self.x_over_l, self.x_over_l[1:])):
            raise ValueError("x_over_l must increase strictly from the stern to the bow")
        if self.x_over_l[0] > 0.05 or self.x_over_l[-1] < 0.95:
            raise ValueError("the table must cover the hull from x'/L <= 0.05 to >= 0.95")
        if sum(self.mass_t_per_m) <= 0 or sum(self.breadth_m) <= 0:
            raise ValueError("mass_t_per_m and breadth_m must not be all zero")
        return self


class ShipSpec(Strict):
    """Ship particulars (report Tables 1-2; docs/theory.md §1-3)."""

    length_m: float = Field(gt=5, le=500, description="length between perpendiculars L [m]")
    displacement_t: float = Field(gt=1, le=1e6, description="displacement M [t]")
    waterplane_area_m2: float = Field(gt=1, le=2e5, description="waterplane area Awp [m2]")
    stem_angle_deg: float = Field(gt=5, lt=85, description="stem angle beta to the horizontal [deg]")
    waterline_angle_deg: float = Field(gt=5, lt=85, description="half waterline entrance angle alpha [deg]")
    added_mass_surge: float = Field(0.05, ge=0, le=2, description="surge added-mass coefficient dx [-]")
    added_mass_heave: float = Field(0.85, ge=0, le=5, description="heave added-mass coefficient dz [-]")
    pitch_gyradius: float = Field(0.83, gt=0.3, le=2, description="R_th: pitch radius of gyration / (L/sqrt(12)) [-]")
    waterplane_gyradius: float = Field(0.95, gt=0.3, le=2, description="R_A2: waterplane radius of gyration / (L/sqrt(12)) [-]")
    hull_stiffness_lambda: float | None = Field(None, ge=0.01, le=1e5, description="non-dimensional hull stiffness lambda (eq 29) [-]")
    midship_inertia_m4: float | None = Field(None, ge=1e-3, le=1e4, description="midship section moment of inertia I [m4]")
    youngs_modulus_gpa: float = Field(207.0, gt=1, le=1000, description="Young's modulus E for midship_inertia_m4 [GPa]")
    first_bending_frequency_hz: float | None = Field(None, ge=0.01, le=50, description="uncoupled 2-node frequency f1 [Hz]")
    bending_modes: int | None = Field(None, ge=0, le=5, description="number of hull bending modes; default 1 with a stiffness, else 0")
    mass_distribution: Literal["uniform", "consistent"] | TabulatedDistribution = Field(
        "consistent",
        description='"uniform" (the report eqs 43-48 as printed), "consistent" (honours the gyradii) or a table',
    )

    @model_validator(mode="after")
    def _plausible_hull(self):
        """A ship whose displacement, length and waterplane cannot belong together is refused, not solved."""
        area_ratio = self.waterplane_area_m2 / self.length_m**2
        if not 0.02 <= area_ratio <= 0.5:
            raise ValueError(
                f"waterplane_area_m2 / length_m^2 = {area_ratio:.3g} is outside 0.02-0.5: no ship hull has this "
                "waterplane for its length (a beam above L/2 or below about L/50)"
            )
        mean_draught_m = self.displacement_t * TONNE / (RHO_W * self.waterplane_area_m2)
        if not 0.01 * self.length_m <= mean_draught_m <= 0.3 * self.length_m:
            raise ValueError(
                f"displacement_t / (rho_w waterplane_area_m2) gives a mean draught of {mean_draught_m:.3g} m, outside "
                f"1-30 % of the length: the displacement does not fit the hull"
            )
        return self

    @model_validator(mode="after")
    def _stiffness(self):
        given = [n for n in ("hull_stiffness_lambda", "midship_inertia_m4", "first_bending_frequency_hz") if getattr(self, n) is not None]
        if len(given) > 1:
            raise ValueError(f"give at most one hull stiffness, not {', '.join(given)}")
        if self.bending_modes and not given:
            raise ValueError("bending_modes > 0 needs a hull stiffness (hull_stiffness_lambda, midship_inertia_m4 or first_bending_frequency_hz)")
        return self


class FloeSpec(Strict):
    """Round floe (eqs 31-37); ice added masses default to the ship's."""

    diameter_m: float = Field(ge=0.5, le=1e5, description="floe diameter D [m]")
    thickness_m: float = Field(ge=0.05, le=50, description="floe thickness H [m]")
    density_kg_m3: float = Field(900.0, ge=700, lt=RHO_W, description="ice density [kg/m3] (must float)")
    added_mass_surge: float | None = Field(None, ge=0, le=2)
    added_mass_heave: float | None = Field(None, ge=0, le=5)
    edge_term_sign: Literal["printed", "derived"] = Field(
        "printed", description="sign of the 4(H/D) G_mu2 term in G_i: eq 35 as printed (+) or eq 32 (-)"
    )

    @model_validator(mode="after")
    def _plate(self):
        if self.diameter_m < 2.0 * self.thickness_m:
            raise ValueError(
                "the floe must be a plate: diameter at least twice the thickness (the rigid-disc floe model "
                "of eqs 31-37 does not hold for a block)"
            )
        return self


class IceSpec(Strict):
    """Ice: exactly one of equivalent_stiffness_mn_m, kappa, pressure_c1_mpa (docs/theory.md §1)."""

    equivalent_stiffness_mn_m: float | None = Field(None, ge=1e-3, le=1e5, description="keq [MN/m]")
    kappa: float | None = Field(None, ge=1e-4, le=100, description="non-dimensional ice stiffness (eq 52) [-]")
    pressure_c1_mpa: float | None = Field(None, ge=1e-3, le=100, description="C1 of p = C1 A^-C2 [MPa]")
    pressure_exponent_c2: float = Field(0.5, ge=0, lt=1, description="C2 of p = C1 A^-C2 [-]")
    elastic_stiffness_mn_m: float = Field(20000.0, ge=1.0, le=1e7, description="k_ice in series with crushing [MN/m]")
    friction: float = Field(0.1, ge=0, lt=1, description="ice-hull friction mu [-]")
    floe: FloeSpec | None = Field(None, description="absent or null: infinite ice")

    @model_validator(mode="after")
    def _one_stiffness(self):
        given = [n for n in ("equivalent_stiffness_mn_m", "kappa", "pressure_c1_mpa") if getattr(self, n) is not None]
        if len(given) != 1:
            raise ValueError(
                "give exactly one of equivalent_stiffness_mn_m, kappa, pressure_c1_mpa"
                + (f" (got {', '.join(given)})" if given else "")
            )
        if self.pressure_exponent_c2 != 0.5 and self.pressure_c1_mpa is None:
            raise ValueError("pressure_exponent_c2 needs pressure_c1_mpa")
        return self


class OutputOptions(Strict):
    history_points: int = Field(201, ge=11, le=5001, description="points of the time histories")
    girder_stations: int = Field(51, ge=11, le=401, description="stations of the hull girder envelopes")
    station_histories_x_over_l: list[Annotated[float, Field(ge=0, le=1)]] = Field(
        default_factory=list, max_length=10, description="stations x'/L whose shear and moment histories are returned"
    )


class HeadOnRequest(Strict):
    """A head-on ram: ship, ice and speed (exactly one of speed_kn, speed_m_s)."""

    ship: ShipSpec
    ice: IceSpec
    speed_kn: float | None = Field(None, ge=0.05, le=30, description="ram speed [kn]")
    speed_m_s: float | None = Field(None, ge=0.025, le=15.5, description="ram speed [m/s]")
    output: OutputOptions = Field(default_factory=OutputOptions)

    @model_validator(mode="after")
    def _one_speed(self):
        if (self.speed_kn is None) == (self.speed_m_s is None):
            raise ValueError("give exactly one of speed_kn, speed_m_s")
        return self


ARCTIC_EXAMPLE = {
    "ship": {
        "length_m": 196.6, "displacement_t": 38030, "waterplane_area_m2": 3900,
        "stem_angle_deg": 30, "waterline_angle_deg": 30,
        "added_mass_surge": 0.05, "added_mass_heave": 0.85,
        "pitch_gyradius": 0.83, "waterplane_gyradius": 0.95,
        "hull_stiffness_lambda": 25, "bending_modes": 1, "mass_distribution": "consistent",
    },
    "ice": {"equivalent_stiffness_mn_m": 8.0, "friction": 0.1},
    "speed_kn": 4,
}

ARCTIC_FLOE_EXAMPLE = {
    **ARCTIC_EXAMPLE,
    "ice": {"equivalent_stiffness_mn_m": 8.0, "friction": 0.1, "floe": {"diameter_m": 328, "thickness_m": 5, "density_kg_m3": 900}},
}

#: OpenAPI examples of the head-on bodies (``/api/v1/headon``, ``/api/v1/headon/report``)
HEADON_EXAMPLES = {
    "arctic": {"summary": "M.V. ARCTIC, 4 kn, infinite ice (report Table 2)", "value": ARCTIC_EXAMPLE},
    "arctic_floe": {"summary": "M.V. ARCTIC, 4 kn, 328 m floe 5 m thick", "value": ARCTIC_FLOE_EXAMPLE},
}


class ModeOut(Out):
    frequency_hz: float
    amplitude: float = Field(description="the report's A_j = a_j / (2 q_j) (eq 60)")
    residue: float = Field(description="a_j = 1/H'(sigma_j); the residues sum to 1")


class RuleFormulaOut(Out):
    fmax_normal_mn: float
    deviation_percent: float = Field(description="(eq 61 - exact) / exact")
    in_validity_range: bool


class C2CorrectionOut(Out):
    factor: float = Field(description="r(C2) of eq 70; 1 when C2 = 0.5 or the ice is given by keq/kappa")
    fmax_normal_mn: float
    pressure_exponent_c2: float | None = None
    energy_fmax_normal_mn: float | None = Field(None, description="energy-method force at C2 (eq 69)")
    energy_fmax_c2_05_mn: float | None = None


class ModalCoordinatesOut(SparseOut):
    """Histories of the bending-mode coordinates q_n (eqs 22-30), one list per mode of the case (mode1 to
    mode5; the modes the case does not have are absent). Same times as ``time_s``."""

    mode1: list[float] | None = None
    mode2: list[float] | None = None
    mode3: list[float] | None = None
    mode4: list[float] | None = None
    mode5: list[float] | None = None


class TimeHistoryOut(Out):
    time_s: list[float]
    normal_force_mn: list[float]
    vertical_force_mn: list[float]
    heave_m: list[float]
    pitch_deg: list[float]
    bow_heave_m: list[float]
    surge_velocity_m_s: list[float]
    modal_coordinates: ModalCoordinatesOut = Field(default_factory=ModalCoordinatesOut,
                                                   description="bending-mode coordinates by mode (none for a rigid hull)")
    floe_edge_heave_m: list[float] | None = None
    floe_surge_velocity_m_s: list[float] | None = None


class StationHistoryOut(Out):
    x_over_l: float
    shear_mn: list[float]
    moment_mnm: list[float]


class DistributionGyradiiOut(Out):
    """Gyradii (non-dimensional, as ship.pitch_gyradius and ship.waterplane_gyradius) and centroids (x'/L) that the
    mass and breadth distributions imply (docs/theory.md §3)."""

    mass_gyradius: float
    mass_centroid_x_over_l: float
    breadth_gyradius: float
    breadth_centroid_x_over_l: float


class HullGirderOut(Out):
    mass_distribution: str
    x_over_l: list[float]
    shear_max_mn: list[float]
    shear_min_mn: list[float]
    moment_max_mnm: list[float]
    moment_min_mnm: list[float]
    end_moment_residual_mnm: float = Field(description="max |M| at the free stern end over the contact")
    end_shear_residual_mn: float = Field(description="max |Q| at the free stern end over the contact")
    peak_moment_mnm: float
    peak_moment_x_over_l: float
    peak_shear_mn: float
    distribution_gyradii: DistributionGyradiiOut = Field(description="gyradii and centroids the distribution implies")
    station_histories: list[StationHistoryOut] = Field(default_factory=list)


class HeadOnResult(Out):
    fmax_normal_mn: float
    fmax_vertical_mn: float
    time_of_max_s: float
    contact_duration_s: float
    kappa: float
    equivalent_stiffness_mn_m: float
    principal_frequency_rad_s: float = Field(description="Omega = sqrt(rho_w g Awp / M) (eq 53)")
    hull_stiffness_lambda: float | None
    bending_modes: int
    modes: list[ModeOut]
    rule_formula: RuleFormulaOut
    c2_correction: C2CorrectionOut
    time_history: TimeHistoryOut
    hull_girder: HullGirderOut
    warnings: list[str]
    provenance: Provenance


class C2CorrectionRequest(Strict):
    """Eq 70 factor for a ship, speed and pressure-area law (docs/theory.md §5)."""

    ship: ShipSpec
    pressure_c1_mpa: float = Field(ge=1e-3, le=100)
    pressure_exponent_c2: float = Field(ge=0, lt=1)
    speed_kn: float | None = Field(None, ge=0.05, le=30)
    speed_m_s: float | None = Field(None, ge=0.025, le=15.5)

    @model_validator(mode="after")
    def _one_speed(self):
        if (self.speed_kn is None) == (self.speed_m_s is None):
            raise ValueError("give exactly one of speed_kn, speed_m_s")
        return self


class C2CorrectionResult(Out):
    factor: float = Field(description="r(C2) = F_max(C2) / F_max(0.5) (eq 70)")
    energy_fmax_normal_mn: float = Field(description="energy-method force at C2 (eq 69)")
    energy_fmax_c2_05_mn: float
    normal_kinetic_energy_mj: float = Field(description="T_n = 1/2 M (1+dx) (v sin beta)^2 (eq 66)")
    max_crush_depth_m: float = Field(description="u_max of eq 68 at C2")
