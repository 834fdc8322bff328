"""Inputs of one shoulder impact (docs/theory.md §7, report Tables 3-4) and the run limits [SI].

Inside core everything is SI: m, s, N, kg, rad, Pa.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from core.constants import G, KPA, RHO_ICE, RHO_W
from core.errors import ShoulderInputError

__all__ = [
    "N_STATES", "N_ALL", "MAX_STEPS", "MAX_DURATION_S",
    "ShoulderCase", "ShoulderInputError", "SimulationCancelled", "report_hull_case",
]

N_STATES = 20  # Table 5
N_ALL = 22  # + contact work, drag work
MAX_STEPS = 2_000_000
MAX_DURATION_S = 600.0


class SimulationCancelled(Exception):
    """Raised when ``should_cancel()`` returned True during a simulation."""


@dataclass(frozen=True)
class ShoulderCase:
    """Inputs of one shoulder impact, SI units. Option fields carry the docs/theory.md §7 defaults.

    Give exactly one of ``block_coefficient`` and ``displacement_kg`` (then
    C_b = displacement / (rho_w L B T)).
    """

    # ship (Table 3)
    length_m: float
    beam_m: float
    draught_m: float
    waterline_angle_rad: float  # alpha, waterline entrance angle
    normal_frame_angle_rad: float  # beta_n
    # ice (Table 4)
    floe_radius_m: float
    thickness_m: float
    # scenario
    speed_m_s: float  # initial ship surge speed v0
    crushing_pressure_pa: float = 100.0e3  # constant p_cr (section 4.1)
    block_coefficient: float | None = None
    displacement_kg: float | None = None
    ice_density_kg_m3: float = RHO_ICE  # [G] 900
    # pressure-area law p = C1 A^-C2 (used instead of p_cr when C1 is given)
    pressure_c1_pa: float | None = None
    pressure_c2: float = 0.0
    # contact options
    edge: str = "circular"  # 'circular' (eq 91) or 'angular' (eqs 92-93)
    edge_angle_rad: float = 0.5 * math.pi  # opening angle phi of an angular edge
    approach_angle_rad: float = 0.0  # eq 93 approach angle to OC
    beta_convention: str = "vertical"  # [G1] beta_n from the vertical; 'horizontal'
    y_frac: float = 0.75  # [G3] impact point at this fraction of the half-beam from the stem
    plate_aft_limit: bool = False  # [G9] unbounded plate; True: no contact aft of the shoulder
    elast_m: float = 0.10  # [G8] elastic layer thickness
    elastic_layer: str = "crushed"  # [G8] 'crushed' (unloading from y18) or 'onset'
    area_mode: str = "current"  # sin(beta_n) of eq 91 -> its current value ('current') or the input ('literal')
    thickness_cap: bool = False  # limit the patch to the floe thickness (plane-through-cylinder strip)
    project_zmax: bool = False  # y18 := max(y18, zeta) after each RK4 step
    friction: float = 0.0  # [G6] mu, Coulomb friction opposing the slip at the contact
    drag_coefficient: float = 1.0  # [G12] C_D of the cross-flow sway/yaw drag
    ship_drag: bool = True
    ice_drag: bool = True  # eq 85
    waterplane_coefficient: float | None = None  # [G11] (1 + 2 Cb)/3
    kg_m: float | None = None  # (KB + T)/2
    initial_gap_m: float = 0.0  # floe start distance along n (0: touching)
    # added mass / inertia coefficients (eq 71, section 4.3.4)
    cx: float = 1.1
    cy: float = 2.0
    cz: float = 1.5
    ci_roll: float = 1.2
    ci_pitch: float = 1.5
    ci_yaw: float = 2.0
    ice_cm_u: float = 1.5
    ice_cm_w: float = 2.0
    ice_ci_pitch: float = 1.5
    rho_w: float = RHO_W
    g: float = G

    @property
    def cb(self) -> float:
        """Block coefficient [-] (given, or from the displacement)."""
        if self.block_coefficient is not None:
            return float(self.block_coefficient)
        return float(self.displacement_kg) / (self.rho_w * self.length_m * self.beam_m * self.draught_m)


def report_hull_case(
    length_m: float,
    waterline_angle_deg: float,
    normal_frame_angle_deg: float,
    thickness_m: float,
    floe_radius_m: float,
    speed_m_s: float,
    crushing_pressure_kpa: float,
    **options,
) -> ShoulderCase:
    """A case with the report's Table-6 hull proportions: C_b 0.8, L/B 7.5, T = L/20 [T]."""
    return ShoulderCase(
        length_m=length_m,
        beam_m=length_m / 7.5,
        draught_m=length_m / 20.0,
        block_coefficient=0.8,
        waterline_angle_rad=math.radians(waterline_angle_deg),
        normal_frame_angle_rad=math.radians(normal_frame_angle_deg),
        floe_radius_m=floe_radius_m,
        thickness_m=thickness_m,
        speed_m_s=speed_m_s,
        crushing_pressure_pa=crushing_pressure_kpa * KPA,
        **options,
    )

