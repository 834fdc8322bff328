"""Response model of ``GET /api/v1/jobs/{id}/motion`` (issue 16): a shoulder run's poses in the
earth frame for the 3D view (app/services/motion.py; docs/theory-shoulder.md sections 1, 3, 4)."""

from __future__ import annotations

from pydantic import Field

from app.schemas.common import Out

_F = list[float]
_FN = list[float | None]


class ShipPoses(Out):
    """Ship CG and attitude at each time: earth axes from the CG at t = 0 (x forward, y to port,
    z up); attitude R = R_z(yaw) R_y(pitch) R_x(roll), roll > 0 lifts port, pitch > 0 bow down."""

    x_m: _F = Field(description="surge of the CG [m]")
    y_m: _F = Field(description="sway of the CG [m]")
    z_m: _F = Field(description="heave of the CG [m]")
    roll_deg: _F
    pitch_deg: _F
    yaw_deg: _F


class FloePoses(Out):
    """Floe CG and attitude, earth axes. The floe has 3 DOF (u, w, Phi): CG = r_ice(0) + u e_u + w z
    (e_u = floe_axis_u, the plate's initial horizontal normal), attitude = rotation by Phi about
    e_Phi = z x e_u (floe_pitch_axis); roll/pitch/yaw are that rotation as R_z(yaw) R_y(pitch) R_x(roll),
    the ship's convention. u_m, w_m, pitch_dof_deg are the model's own coordinates."""

    x_m: _F
    y_m: _F
    z_m: _F
    roll_deg: _F
    pitch_deg: _F
    yaw_deg: _F
    u_m: _F = Field(description="floe surge u along e_u [m]")
    w_m: _F = Field(description="floe heave w, up [m]")
    pitch_dof_deg: _F = Field(description="floe pitch Phi about e_Phi [deg]")


class ContactTrack(Out):
    """Contact point (earth axes; null without contact) and the normal contact force."""

    x_m: _FN
    y_m: _FN
    z_m: _FN
    force_mn: _F = Field(description="normal contact force [MN]; the peak sample equals the result's fmax_mn")
    x_hull_m: _FN = Field(description="contact point in hull axes (from the CG, x fwd, y port, z up) [m]")
    y_hull_m: _FN
    z_hull_m: _FN


class HullSection(Out):
    name: str = Field(description="keel | waterline | deck (deck height display only)")
    z_m: float = Field(description="height in hull axes [m]")
    points_m: list[list[float]] = Field(description="port half-outline [[x, y], ...] stern to stem [m]")


class HullGeometry(Out):
    """The hull the model used: wedge bow (stem at x = L/2, entrance angle alpha, sides = the bow plate
    of normal frame angle beta_n) and a wall-sided parallel body to a square stern (hull axes)."""

    length_m: float
    beam_m: float
    draught_m: float
    kg_m: float
    waterline_z_m: float = Field(description="waterline height above the CG [m]")
    waterline_angle_deg: float
    normal_frame_angle_deg: float = Field(description="as input (beta_convention)")
    normal_frame_angle_from_vertical_deg: float
    beta_convention: str
    stem_x_m: float
    shoulder_x_m: float = Field(description="aft end of the bow wedge at the waterline [m]")
    impact_point_m: list[float] = Field(description="waterline impact point P [m]")
    plate_normal: list[float] = Field(description="outward unit normal of the port bow plate")
    sections: list[HullSection]


class MotionResult(Out):
    """A shoulder run's motion for the 3D view, at most 2000 samples (the peak-force sample kept)."""

    job_id: str
    kind: str
    run: int = Field(description="run index (0 for a shoulder job)")
    time_s: _F
    ship: ShipPoses
    floe: FloePoses
    contact: ContactTrack
    hull: HullGeometry
    floe_radius_m: float
    floe_thickness_m: float
    floe_draught_m: float
    floe_axis_u: list[float] = Field(description="e_u, earth axes")
    floe_pitch_axis: list[float] = Field(description="e_Phi = z x e_u, earth axes")
    water_z_m: float = Field(description="still-water plane height in earth axes [m]")
    fmax_mn: float | None = Field(description="the run's stored Fmax [MN]")
    time_of_max_s: float | None
    peak_index: int | None = Field(description="index of the Fmax sample (None without contact)")
    n_samples: int
    max_roll_deg: float
    warnings: list[str] = Field(description="the run's warnings and where it leaves the model's assumptions "
                                            "(peak aft of the shoulder, roll beyond 15 deg)")
