"""Derived ship, floe and plate quantities of a shoulder case (eqs 71-79, 81-82, section 4.3.5) [SI].

The one place that turns a :class:`core.shoulder.ShoulderCase` into the geometry of
:mod:`core.shoulder.geometry`; shared by the 3D model, the 1D (Popov) estimate and the edges.
"""

from __future__ import annotations

from .geometry import FloeDerived, PlateGeometry, ShipDerived, floe_derived, plate_geometry, ship_derived

__all__ = ["ship_of", "floe_of", "plate_of", "case_geometry"]


def ship_of(case) -> ShipDerived:
    """Ship hydrostatics, inertias and drag of a case (eqs 71-79, [G11], [G12]) [SI]."""
    return ship_derived(
        case.length_m,
        case.beam_m,
        case.draught_m,
        case.cb,
        waterplane_coefficient=case.waterplane_coefficient,
        kg_m=case.kg_m,
        drag_coefficient=case.drag_coefficient,
        rho_w=case.rho_w,
        g=case.g,
    )


def floe_of(case) -> FloeDerived:
    """Floe mass, inertia, restoring and drag of a case (eqs 80-82, 85) [SI]."""
    return floe_derived(case.floe_radius_m, case.thickness_m, case.ice_density_kg_m3, ci_pitch=case.ice_ci_pitch, rho_w=case.rho_w, g=case.g)


def plate_of(case, sd: ShipDerived, fd: FloeDerived) -> PlateGeometry:
    """Bow plate, its normal and the floe's initial position of a case (section 4.3.5, [G1], [G3]) [SI]."""
    return plate_geometry(
        case.length_m,
        case.beam_m,
        case.draught_m,
        sd.kg_m,
        case.waterline_angle_rad,
        case.normal_frame_angle_rad,
        case.floe_radius_m,
        case.thickness_m,
        fd.freeboard_m,
        beta_convention=case.beta_convention,
        y_frac=case.y_frac,
        initial_gap_m=case.initial_gap_m,
    )


def case_geometry(case) -> tuple[ShipDerived, FloeDerived, PlateGeometry]:
    """(ship_of, floe_of, plate_of) of a case [SI]."""
    sd, fd = ship_of(case), floe_of(case)
    return sd, fd, plate_of(case, sd, fd)
