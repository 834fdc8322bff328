"""Hydrostatics, bow-plate and floe geometry and contact areas of the 3D shoulder model.

TP 12734E (Daley, Hayward, Riska 1996) section 4.3; docs/theory.md §7 and
docs/theory-shoulder.md §1-5. Pure functions on floats (and numpy arrays where noted).

Coordinates (docs/theory-shoulder.md §1): right-handed, x forward, y to port, z up; ship body axes with
the origin at the ship CG (amidships, KG above the keel). The floe lies off the port bow.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "ShipDerived",
    "FloeDerived",
    "PlateGeometry",
    "ship_derived",
    "floe_derived",
    "plate_geometry",
    "circular_edge_area_m2",
    "angular_edge_area_m2",
    "angular_edge_factor",
    "cross3",
    "rotation_matrix",
]


@dataclass(frozen=True)
class ShipDerived:
    """Derived ship quantities (eqs 71-79) [SI]."""

    volume_m3: float  # displaced volume Cb L B T [m^3]
    mass_kg: float  # rho_w * volume [kg]
    block_coefficient: float
    waterplane_coefficient: float
    kb_m: float  # Morrish KB [m]
    kg_m: float  # KG above keel [m]
    gm_t_m: float  # transverse metacentric height [m]
    gm_l_m: float  # longitudinal metacentric height [m]
    i_roll_kg_m2: float  # eq 72, without added inertia [kg m^2]
    i_pitch_kg_m2: float  # eq 73 [kg m^2]
    i_yaw_kg_m2: float  # eq 74 [kg m^2]
    k_heave_n_m: float  # eq 77 [N/m]
    k_roll_n_m_rad: float  # eq 78 [N m/rad]
    k_pitch_n_m_rad: float  # eq 79 [N m/rad]
    sway_drag_n_s2_m2: float  # [G] 1/2 rho_w C_D L T (force = c |y'| y') [N s^2/m^2]
    yaw_drag_n_m_s2: float  # [G] rho_w C_D T L^4 / 64 (moment = c |psi'| psi') [N m s^2]


def ship_derived(
    length_m: float,
    beam_m: float,
    draught_m: float,
    block_coefficient: float,
    *,
    waterplane_coefficient: float | None = None,
    kg_m: float | None = None,
    drag_coefficient: float = 1.0,
    rho_w: float,
    g: float,
) -> ShipDerived:
    """Ship mass, inertia, restoring and drag terms (eqs 71-79, Morrish KB).

    C_wp defaults to (1 + 2 C_b)/3 [G]; KG defaults to (KB + T)/2 (the report's assumption).
    I_phi = m (0.25 B)^2, I_theta = I_psi = m (0.25 L)^2 (eqs 72-74, reading [T?]).
    """
    L, B, T, cb = length_m, beam_m, draught_m, block_coefficient
    cwp = (1.0 + 2.0 * cb) / 3.0 if waterplane_coefficient is None else waterplane_coefficient
    vol = cb * L * B * T
    m = rho_w * vol
    kb = T * (5.0 / 6.0 - cb / (3.0 * cwp))  # Morrish
    kg = 0.5 * (kb + T) if kg_m is None else kg_m
    i_t = L * (cwp * B) ** 3 / 12.0  # waterplane transverse second moment (approx.)
    i_l = B * (cwp * L) ** 3 / 12.0
    gm_t = kb + i_t / vol - kg
    gm_l = kb + i_l / vol - kg
    return ShipDerived(
        volume_m3=vol,
        mass_kg=m,
        block_coefficient=cb,
        waterplane_coefficient=cwp,
        kb_m=kb,
        kg_m=kg,
        gm_t_m=gm_t,
        gm_l_m=gm_l,
        i_roll_kg_m2=m * (0.25 * B) ** 2,  # eq 72
        i_pitch_kg_m2=m * (0.25 * L) ** 2,  # eq 73
        i_yaw_kg_m2=m * (0.25 * L) ** 2,  # eq 74
        k_heave_n_m=rho_w * g * cwp * L * B,  # eq 77
        k_roll_n_m_rad=rho_w * g * cb * L * B * T * gm_t,  # eq 78
        k_pitch_n_m_rad=rho_w * g * cb * L * B * T * gm_l,  # eq 79
        sway_drag_n_s2_m2=0.5 * rho_w * drag_coefficient * L * T,
        yaw_drag_n_m_s2=rho_w * drag_coefficient * T * L**4 / 64.0,
    )


@dataclass(frozen=True)
class FloeDerived:
    """Derived floe quantities (eqs 80-87) [SI]."""

    mass_kg: float  # eq 83
    i_pitch_kg_m2: float  # eq 84, added inertia included
    draught_m: float
    freeboard_m: float
    gm_m: float
    k_heave_n_m: float  # eq 86
    k_pitch_n_m_rad: float  # eq 87
    surge_drag_n_s2_m2: float  # eq 85: force = 2 rho_w R^2 |u'| u'


def floe_derived(
    radius_m: float, thickness_m: float, density_kg_m3: float, *, ci_pitch: float, rho_w: float, g: float
) -> FloeDerived:
    """Floe mass, pitch inertia, restoring and drag (eqs 83-87).

    KB = d/2, KG = h/2, BM = R^2/(4 h) as printed (eq 87) [G for KB, KG].
    """
    R, h = radius_m, thickness_m
    m = math.pi * R * R * h * density_kg_m3  # eq 83
    d = h * density_kg_m3 / rho_w
    gm = 0.5 * d + R * R / (4.0 * h) - 0.5 * h
    return FloeDerived(
        mass_kg=m,
        i_pitch_kg_m2=0.25 * R * R * m * ci_pitch,  # eq 84
        draught_m=d,
        freeboard_m=h - d,
        gm_m=gm,
        k_heave_n_m=rho_w * g * math.pi * R * R,  # eq 86
        k_pitch_n_m_rad=rho_w * g * math.pi * R * R * h * gm,  # eq 87
        surge_drag_n_s2_m2=2.0 * rho_w * R * R,  # eq 85
    )


@dataclass(frozen=True)
class PlateGeometry:
    """Bow plate and initial floe placement (docs/theory-shoulder.md §4), ship body axes [m]."""

    normal_body: tuple[float, float, float]  # outward unit normal n of the port bow plate
    point_body_m: tuple[float, float, float]  # waterline impact point P (= ref1)
    frame_dir_body: tuple[float, float, float]  # frame line e_f, up the plate
    waterline_dir_body: tuple[float, float, float]  # along the waterline, towards the stem
    touch_point_m: tuple[float, float, float]  # C0, first contact point (earth = body at t=0)
    floe_cg0_m: tuple[float, float, float]  # initial floe CG (earth)
    e_u: tuple[float, float, float]  # floe surge direction (initial horizontal normal)
    e_phi: tuple[float, float, float]  # floe pitch axis z x e_u
    beta_vertical_rad: float  # normal frame angle measured from the vertical
    shoulder_x_m: float  # x of the shoulder (end of the bow wedge) in body axes
    waterline_z_m: float  # waterline height above the CG [m]


def plate_geometry(
    length_m: float,
    beam_m: float,
    draught_m: float,
    kg_m: float,
    waterline_angle_rad: float,
    normal_frame_angle_rad: float,
    floe_radius_m: float,
    floe_thickness_m: float,
    floe_freeboard_m: float,
    *,
    beta_convention: str = "vertical",
    y_frac: float = 0.75,
    initial_gap_m: float = 0.0,
) -> PlateGeometry:
    """Bow plate from the three reference points P, Q, R (section 4.3.5, Fig. 44) and the floe start.

    [G] P on the port waterline of a wedge bow (stem at x = L/2, y = 0) at y = y_frac * B/2;
    Q = P + 1 m along the waterline, R = P + 1 m up the frame line; n = (Q-P) x (R-P) / |...|
    oriented outward. beta_convention 'vertical' (default): beta_n from the vertical, so
    n = (sin a cos b, cos a cos b, -sin b); 'horizontal': beta_n from the horizontal.
    Floe at rest, its top rim touching the plate at C0 at the floe-top level (gap 0), or moved
    out by initial_gap_m along n.
    """
    a = waterline_angle_rad
    if beta_convention == "vertical":
        bv = normal_frame_angle_rad
    elif beta_convention == "horizontal":
        bv = 0.5 * math.pi - normal_frame_angle_rad
    else:
        raise ValueError(f"unknown beta_convention {beta_convention!r}")
    sa, ca = math.sin(a), math.cos(a)
    sb, cb = math.sin(bv), math.cos(bv)
    z_wl = draught_m - kg_m
    y_c = y_frac * 0.5 * beam_m
    P = (0.5 * length_m - y_c / math.tan(a), y_c, z_wl)
    n_h = (sa, ca, 0.0)
    t_wl = (ca, -sa, 0.0)  # towards the stem; Q = P + t_wl
    e_f = (sb * sa, sb * ca, cb)  # up the frame line; R = P + e_f
    n = _cross(t_wl, e_f)  # (Q - P) x (R - P)
    norm = math.sqrt(n[0] ** 2 + n[1] ** 2 + n[2] ** 2)
    sign = -1.0 if n[1] < 0.0 else 1.0  # outward (to port)
    n = (sign * n[0] / norm, sign * n[1] / norm, sign * n[2] / norm)
    s_up = floe_freeboard_m / cb
    C0 = tuple(P[k] + s_up * e_f[k] for k in range(3))
    cg0 = (
        C0[0] + floe_radius_m * n_h[0] + initial_gap_m * n[0],
        C0[1] + floe_radius_m * n_h[1] + initial_gap_m * n[1],
        C0[2] - 0.5 * floe_thickness_m + initial_gap_m * n[2],
    )
    e_phi = _cross((0.0, 0.0, 1.0), n_h)
    return PlateGeometry(
        normal_body=n,
        point_body_m=P,
        frame_dir_body=e_f,
        waterline_dir_body=t_wl,
        touch_point_m=C0,
        floe_cg0_m=cg0,
        e_u=n_h,
        e_phi=e_phi,
        beta_vertical_rad=bv,
        shoulder_x_m=0.5 * length_m - 0.5 * beam_m / math.tan(a),
        waterline_z_m=z_wl,
    )


def _cross(a, b) -> tuple[float, float, float]:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def cross3(a, b) -> np.ndarray:
    """Cross product of two 3-vectors (cheaper than np.cross for single vectors)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def circular_edge_area_m2(h_l_m, radius_m, sin_beta):
    """Eq 91 (Popov 1969): A = (4/3) h_l sqrt(2 R h_l - h_l^2) / sin(beta_n) [m^2].

    h_l [m] is the edge indentation, clipped to [0, R] (beyond R the approximation turns down,
    which is unphysical; the report: valid while h_l is not of the order of R); radius_m R [m],
    sin_beta [-]. Works on arrays. The one implementation of eq 91 (3D right-hand side, 1D estimate).
    """
    h = np.minimum(np.maximum(h_l_m, 0.0), radius_m)
    return (4.0 / 3.0) * h * np.sqrt(np.maximum(2.0 * radius_m * h - h * h, 0.0)) * (1.0 / sin_beta)


def angular_edge_factor(edge_angle_rad, approach_angle_rad):
    """Eq 93 (eq 92 for approach angle 0) shape factor k = [tan(phi/2 + a) + tan(phi/2 - a)] / 2 [-] (angles [rad])."""
    return 0.5 * (math.tan(0.5 * edge_angle_rad + approach_angle_rad) + math.tan(0.5 * edge_angle_rad - approach_angle_rad))


def angular_edge_area_m2(h_l_m, k_ang, sin_beta):
    """Eqs 92-93: A = k h_l^2 / sin(beta_n) [m^2]; h_l [m] clipped at 0, k from :func:`angular_edge_factor` [-]."""
    h = np.maximum(h_l_m, 0.0)
    return h * h * k_ang * (1.0 / sin_beta)


def rotation_matrix(phi_rad: float, theta_rad: float, psi_rad: float) -> np.ndarray:
    """Ship rotation R = R_z(psi) R_y(theta) R_x(phi) (eqs 88-90 for roll; order [G])."""
    cf, sf = math.cos(phi_rad), math.sin(phi_rad)
    ct, st = math.cos(theta_rad), math.sin(theta_rad)
    cp, sp = math.cos(psi_rad), math.sin(psi_rad)
    return np.array(
        [
            [cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf],
            [sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf],
            [-st, ct * sf, ct * cf],
        ]
    )
