"""Validation of a shoulder case and of a run (step, duration, stable-step bound) [SI]."""

from __future__ import annotations

import math

from core.errors import ShoulderInputError

from ..derived import floe_of, ship_of
from ..popov import normal_speed_m_s, popov_estimate
from .case import MAX_DURATION_S, MAX_STEPS, ShoulderCase

__all__ = ["validate_case", "stable_dt_bound_s", "check_run"]


def validate_case(case: ShoulderCase) -> None:
    """Raise ShoulderInputError for invalid inputs (angles [rad] in (0, pi/2), dimensions [m] > 0, options; Tables 3-4, eqs 71-93)."""

    def pos(name, value, field_):
        if value is None or not math.isfinite(value) or value <= 0.0:
            raise ShoulderInputError(field_, f"must be a finite number > 0, got {value!r}")

    pos("L", case.length_m, "ship.length_m")
    pos("B", case.beam_m, "ship.beam_m")
    pos("T", case.draught_m, "ship.draught_m")
    for val, f in ((case.waterline_angle_rad, "ship.waterline_angle_deg"), (case.normal_frame_angle_rad, "ship.normal_frame_angle_deg")):
        if not (math.isfinite(val) and 0.0 < val < 0.5 * math.pi):
            raise ShoulderInputError(f, f"must be in (0, 90) degrees, got {math.degrees(val) if math.isfinite(val) else val!r}")
    if (case.block_coefficient is None) == (case.displacement_kg is None):
        raise ShoulderInputError("ship.block_coefficient", "give exactly one of block_coefficient and displacement")
    if case.block_coefficient is not None:
        pos("Cb", case.block_coefficient, "ship.block_coefficient")
        if case.block_coefficient > 1.0:
            raise ShoulderInputError("ship.block_coefficient", "must be <= 1")
    else:
        pos("disp", case.displacement_kg, "ship.displacement_t")
        if case.cb > 1.0:
            raise ShoulderInputError("ship.displacement_t", f"implies C_b = {case.cb:.3f} > 1 for the given L, B, T")
    if case.waterplane_coefficient is not None:
        pos("Cwp", case.waterplane_coefficient, "ship.waterplane_coefficient")
        if case.waterplane_coefficient > 1.0:
            raise ShoulderInputError("ship.waterplane_coefficient", "must be <= 1")
    if case.kg_m is not None:
        pos("KG", case.kg_m, "ship.kg_m")
    pos("R", case.floe_radius_m, "ice.floe_radius_m")
    pos("h", case.thickness_m, "ice.thickness_m")
    pos("rho_i", case.ice_density_kg_m3, "ice.density_kg_m3")
    if case.ice_density_kg_m3 >= case.rho_w:
        raise ShoulderInputError("ice.density_kg_m3", "ice must be lighter than water")
    if case.pressure_c1_pa is None:
        pos("p", case.crushing_pressure_pa, "ice.crushing_pressure_kpa")
    else:
        pos("C1", case.pressure_c1_pa, "ice.pressure_c1_mpa")
        if not (0.0 <= case.pressure_c2 < 1.0):
            raise ShoulderInputError("ice.pressure_exponent_c2", "must be in [0, 1)")
    if not math.isfinite(case.speed_m_s) or case.speed_m_s <= 0.0:
        raise ShoulderInputError("speed_m_s", "the floe would not touch: the initial speed must be > 0")
    if case.edge not in ("circular", "angular"):
        raise ShoulderInputError("ice.edge", "must be 'circular' or 'angular'")
    if case.edge == "angular":
        if not (0.0 < case.edge_angle_rad < math.pi):
            raise ShoulderInputError("ice.edge_angle_deg", "must be in (0, 180)")
        if not (abs(case.approach_angle_rad) < 0.5 * case.edge_angle_rad):
            raise ShoulderInputError("ice.approach_angle_deg", "must be smaller than half the edge angle")
    if case.beta_convention not in ("vertical", "horizontal"):
        raise ShoulderInputError("options.beta_convention", "must be 'vertical' or 'horizontal'")
    if case.elastic_layer not in ("crushed", "onset"):
        raise ShoulderInputError("options.elastic_layer", "must be 'crushed' or 'onset'")
    if case.area_mode not in ("current", "literal"):
        raise ShoulderInputError("options.area_mode", "must be 'current' or 'literal'")
    if not (0.0 < case.y_frac <= 1.0):
        raise ShoulderInputError("options.impact_point_fraction", "impact point must lie on the bow wedge: 0 < y_frac <= 1")
    pos("elast", case.elast_m, "options.elastic_layer_m")
    if not (math.isfinite(case.friction) and 0.0 <= case.friction <= 1.0):
        raise ShoulderInputError("options.friction", "must be in [0, 1]")
    if not (math.isfinite(case.drag_coefficient) and case.drag_coefficient >= 0.0):
        raise ShoulderInputError("options.drag_coefficient", "must be >= 0")
    if not (math.isfinite(case.initial_gap_m) and case.initial_gap_m >= 0.0):
        raise ShoulderInputError("ice.initial_gap_m", "must be >= 0")
    for name in ("cx", "cy", "cz", "ci_roll", "ci_pitch", "ci_yaw", "ice_cm_u", "ice_cm_w", "ice_ci_pitch", "rho_w", "g"):
        pos(name, getattr(case, name), f"options.{name}")
    sd = ship_of(case)
    if sd.gm_t_m <= 0.0:
        raise ShoulderInputError("ship.kg_m", f"ship is unstable (GM_T = {sd.gm_t_m:.3f} m <= 0)")



def stable_dt_bound_s(case: ShoulderCase) -> float:
    """Largest accepted RK4 step [s]: 1 / omega_max (RK4 is stable to 2.83 / omega).

    omega_max is the highest of the rigid-body restoring frequencies and the contact frequency
    sqrt(k_ref / M_e), k_ref = 4 F_1D * max(1/elast, 1.5/zeta_1D) (4 x the 1D energy-estimate
    force, stiffness of the elastic layer or of the crushing law), M_e the 1D effective mass.
    """
    sd, fd = ship_of(case), floe_of(case)
    pe = popov_estimate(case)
    om2 = [
        sd.k_heave_n_m / (sd.mass_kg * case.cz),
        sd.k_roll_n_m_rad / (sd.i_roll_kg_m2 * case.ci_roll),
        sd.k_pitch_n_m_rad / (sd.i_pitch_kg_m2 * case.ci_pitch),
        fd.k_heave_n_m / (fd.mass_kg * case.ice_cm_w),
        fd.k_pitch_n_m_rad / fd.i_pitch_kg_m2,
    ]
    if pe.fmax_n > 0 and pe.penetration_m > 0:
        k_ref = 4.0 * pe.fmax_n * max(1.0 / case.elast_m, 1.5 / pe.penetration_m)
        om2.append(k_ref / pe.effective_mass_kg)
    return 1.0 / math.sqrt(max(om2))


def check_run(case: ShoulderCase, dt_s: float, duration_s: float) -> int:
    """Validate a case and a fixed-step run [s]; return the number of steps ceil(duration / dt)."""
    validate_case(case)
    if not (math.isfinite(dt_s) and dt_s > 0):
        raise ShoulderInputError("simulation.dt_s", "must be > 0")
    if not (math.isfinite(duration_s) and duration_s > 0):
        raise ShoulderInputError("simulation.duration_s", "must be > 0")
    if duration_s > MAX_DURATION_S:
        raise ShoulderInputError("simulation.duration_s", f"must be <= {MAX_DURATION_S:g} s")
    n = max(1, math.ceil(duration_s / dt_s - 1e-9))
    if n > MAX_STEPS:
        raise ShoulderInputError("simulation.duration_s", f"{n} steps exceed the cap of {MAX_STEPS}")
    bound = stable_dt_bound_s(case)
    if dt_s > bound:
        raise ShoulderInputError("simulation.dt_s", f"{dt_s:g} s is above the stable bound {bound:.4g} s for this case")
    if case.initial_gap_m > 0.0:
        vn = normal_speed_m_s(case)
        if case.initial_gap_m / vn > duration_s:
            raise ShoulderInputError("ice.initial_gap_m", "the floe would not touch within the simulated time")
    return n

