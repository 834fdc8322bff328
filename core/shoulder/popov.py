"""1D energy (Popov) estimate of a shoulder impact (docs/theory.md §7, docs/theory-shoulder.md §7).

Popov et al. (1969) mass reduction, as used by Daley (1999) and in the IACS Polar Class
background: the collision is reduced to one dimension along the plate normal n at the first
contact point C0, with the effective masses of ship and floe there; the normal kinetic energy
1/2 M_e v_n^2 is absorbed by crushing, F = p A(zeta) with A from eqs 91-93 (the same contact
law and the same masses as the 3D model, so it equals the 3D model's first impact peak when that
impact is short). Runs in about 0.1-0.3 ms (a few ms with the thickness strip): the instant answer while a 3D job runs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import quad
from scipy.optimize import brentq, minimize_scalar

from .derived import case_geometry
from .geometry import (
    angular_edge_area_m2,
    angular_edge_factor,
    circular_edge_area_m2,
    cross3,
)

__all__ = ["PopovResult", "crushing_work_j", "normal_speed_m_s", "popov_estimate"]

# 24-point Gauss-Legendre rule on [0, 1], mapped per piece of the work integral (see _contact_law)
# in w = zeta^(1/4) by w = w_a + (w_b - w_a) u(s): F ~ zeta^q at zeta = 0 (q = 1.5 or 2, times 1 - C2
# for C1 A^(1-C2)) gives F dzeta ~ w^(4q+3) dw, and eq 91's h_l^1.5 is smooth in w also on the
# pieces after a kink, whose start is near zeta = 0 when the floe is thin (h sin b_n << R cos b_n).
# Row 0, the piece from zeta = 0: u = s. Rows 1-3, the pieces from a kink: u = s^4 (35 - 84 s +
# 70 s^2 - 20 s^3), u' = 140 s^3 (1-s)^3, which smooths both ends: the strip start (F ~ c0 - c (z -
# a)^1.5) and the end of eq 91's strip under C1 A^(1-C2) (F ~ (b - z)^(1-C2)). The circular edge
# with the strip has 3 kinks, so at most 4 pieces.
_GL_X, _GL_W = np.polynomial.legendre.leggauss(24)
_GL_S = 0.5 * (_GL_X + 1.0)
_GL_W01 = 0.5 * _GL_W
_U = np.vstack([_GL_S] + 3 * [_GL_S**4 * (35.0 - 84.0 * _GL_S + 70.0 * _GL_S**2 - 20.0 * _GL_S**3)])
_DU = np.vstack([_GL_W01] + 3 * [_GL_W01 * 140.0 * (_GL_S * (1.0 - _GL_S)) ** 3])


@dataclass(frozen=True)
class PopovResult:
    """1D energy estimate. SI units."""

    fmax_n: float  # Fmax = p A(zeta_m), or the strip force's earlier peak (see popov_estimate) [N]
    effective_mass_kg: float  # M_e = 1/(1/M_ship + 1/M_ice) [kg]
    ship_effective_mass_kg: float
    ice_effective_mass_kg: float
    normal_speed_m_s: float  # v_n = v0 * l (= v0 sin a cos b_n) [m/s]
    energy_j: float  # 1/2 M_e v_n^2 [J]
    penetration_m: float  # zeta, normal to the plate, at Fmax (zeta_m unless the strip peaked first) [m]
    edge_indentation_m: float  # h_l at Fmax [m]
    area_m2: float  # contact area at Fmax [m^2]
    time_of_max_s: float | None  # time from first contact to Fmax (see popov_estimate)


def normal_speed_m_s(case) -> float:
    """v_n = v0 n_x: the closing speed along the plate normal (v0 sin a cos b_n) [m/s]."""
    _, _, pg = case_geometry(case)
    return case.speed_m_s * pg.normal_body[0]


def _contact_law(case, pg):
    """(force, work, zeta_end) of the 1D estimate: force(zeta) = (F, A) on arrays, F = p A or C1 A^(1-C2),
    A from eq 91 or eq 93 at h_l = zeta / cos(beta_n), less the strip below the floe bottom
    (h_b = (zeta - h sin(beta_n)) / cos(beta_n)) with thickness_cap; work(zeta) = int_0^zeta F dz [J];
    zeta_end [m]: where F = 0 for good (the circular edge's strip is gone at h_b = R), else None.

    F has kinks where an area formula changes piece: eq 91 clips h_l at R (zeta = R cos b_n), the
    strip starts at h_b = 0 (zeta = h sin b_n) and, for eq 91, vanishes at h_b = R (h sin b_n + R cos b_n).
    work splits its Gauss rule there (rule rows _U, _DU), all pieces in one force call.
    """
    bv = pg.beta_vertical_rad
    cosb = math.cos(bv)
    sin_b = math.sin(case.normal_frame_angle_rad)  # eq 91's sin(beta_n): 'current' equals the input at t = 0
    sin_na = math.sin(bv)  # |n.a| at t = 0
    R = case.floe_radius_m
    use_pa = case.pressure_c1_pa is not None
    angular = case.edge == "angular"
    k_ang = angular_edge_factor(case.edge_angle_rad, case.approach_angle_rad)
    kinks = [] if angular else [R * cosb]
    zeta_end = None
    if case.thickness_cap:
        z_s = case.thickness_m * sin_na
        kinks += [z_s] if angular else [z_s, z_s + R * cosb]
        zeta_end = None if angular else z_s + R * cosb
    kinks.sort()

    def force(zeta):
        h_l = zeta / cosb
        if angular:
            a = angular_edge_area_m2(h_l, k_ang, sin_b)
        else:
            a = circular_edge_area_m2(h_l, R, sin_b)
        if case.thickness_cap:  # strip between the top and bottom chords (see model.dynamics.rhs)
            h_b = np.maximum(zeta - case.thickness_m * sin_na, 0.0) / cosb
            if angular:
                a = a - angular_edge_area_m2(h_b, k_ang, sin_b)
            else:
                a = a - circular_edge_area_m2(h_b, R, sin_b)
        if use_pa:
            return case.pressure_c1_pa * np.power(a, 1.0 - case.pressure_c2), a
        return case.crushing_pressure_pa * a, a

    def work(zeta):
        # pieces [0, k1], [k1, k2], ..., [k_last, zeta] at the kinks inside (0, zeta), zeta = w^4
        w_edges = np.sqrt(np.sqrt(np.array([0.0, *[k for k in kinks if k < zeta], zeta])))[:, None]
        n = w_edges.size - 1
        dw = w_edges[1:] - w_edges[:-1]
        w = w_edges[:-1] + dw * _U[:n]
        w2 = w * w
        f, _ = force(w2 * w2)
        return float((dw * _DU[:n] * 4.0 * w2 * w * f).sum())

    return force, work, zeta_end


def crushing_work_j(case, zeta_m: float) -> float:
    """W(zeta) = int_0^zeta F dzeta of the 1D estimate's contact law (eqs 91-93, thickness strip) [J]; zeta [m]."""
    _, _, pg = case_geometry(case)
    return _contact_law(case, pg)[1](zeta_m)


def popov_estimate(case) -> PopovResult:
    """Popov 1D energy estimate for a ShoulderCase (docs/theory-shoulder.md §7; eqs 71-74, 91-93) [SI: N, kg, m/s, J, m, s].

    1/M_ship = l^2/(m Cx) + m_^2/(m Cy) + n_^2/(m Cz) + sum lambda_k^2 / (I_k CI_k),
    lambda = r x n at the first contact point C0 (from the ship CG);
    1/M_ice = (n.e_u)^2/(m_ice Cm_u) + n_z^2/(m_ice Cm_w) + lambda_Phi^2 / I_Phi;
    1/2 M_e v_n^2 = int_0^zeta_m F(zeta) dzeta, F = p A(zeta), h_l = zeta / cos(beta_n).
    time_of_max_s: t = (zeta_m / v_n) sqrt(pi) Gamma(1 + 1/k) / Gamma(1/2 + 1/k), k = q + 1,
    exact for a power-law force F ~ zeta^q; q is taken from the actual law at zeta_m as
    q = zeta_m F(zeta_m) / W(zeta_m) - 1 (for the circular edge at small h_l/R, q = 1.5 (1 - C2)).
    zeta_m is the bracketed root of W = E. The circular edge with the thickness strip is the one
    law whose W is bounded: F = 0 once h_b = R, at zeta_end = h sin(beta_n) + R cos(beta_n). If
    W(zeta_end) < E the strip is crushed through before the energy is spent (the floe is not
    stopped in 1D): Fmax is then the largest F on [0, zeta_end]. The strip force is not monotonic
    (it rises, then falls as the strip's area A(h_l) - A(h_b) shrinks), so also when the floe is
    stopped at zeta_m the force may have peaked on the way: Fmax is then that peak. In both cases
    penetration_m, edge_indentation_m and area_m2 are at the peak, and time_of_max_s is the 1D
    time to it, t = int_0^zeta dz / sqrt(v_n^2 - 2 W(z) / M_e).
    """
    sd, fd, pg = case_geometry(case)
    n = np.array(pg.normal_body)
    c0 = np.array(pg.touch_point_m)
    ri = np.array(pg.floe_cg0_m)
    e_u = np.array(pg.e_u)
    e_phi = np.array(pg.e_phi)
    m = sd.mass_kg
    lam = cross3(c0, n)  # (n y - m z, l z - n x, m x - l y)
    inv_ship = (
        n[0] ** 2 / (m * case.cx)
        + n[1] ** 2 / (m * case.cy)
        + n[2] ** 2 / (m * case.cz)
        + lam[0] ** 2 / (sd.i_roll_kg_m2 * case.ci_roll)
        + lam[1] ** 2 / (sd.i_pitch_kg_m2 * case.ci_pitch)
        + lam[2] ** 2 / (sd.i_yaw_kg_m2 * case.ci_yaw)
    )
    lam_phi = float(np.dot(cross3(c0 - ri, n), e_phi))
    inv_ice = (
        float(np.dot(n, e_u)) ** 2 / (fd.mass_kg * case.ice_cm_u)
        + n[2] ** 2 / (fd.mass_kg * case.ice_cm_w)
        + lam_phi**2 / fd.i_pitch_kg_m2
    )
    me = 1.0 / (inv_ship + inv_ice)
    vn = case.speed_m_s * n[0]
    energy = 0.5 * me * vn * vn
    force, work, zeta_end = _contact_law(case, pg)
    cosb = math.cos(pg.beta_vertical_rad)

    # zeta_m: the root of W(zeta) = E, bracketed in (0, hi]. W(0) = 0 < E (E > 0 and F > 0 for
    # zeta > 0 on a validated case). F never vanishes but for the circular edge with the
    # thickness strip: once h_b reaches R the strip is gone (F = 0), so W is bounded there.
    if zeta_end is not None:
        hi = zeta_end  # zeta where h_b = R
    else:
        hi = 1.0
        while work(hi) < energy:
            hi *= 2.0

    def largest_force(z_hi):
        # the strip force of the circular edge rises, then falls (its area A(h_l) - A(h_b) shrinks
        # once eq 91's A' decreases, and after h_l = R); unimodal on [0, z_hi]
        zp = float(minimize_scalar(lambda x: -float(force(x)[0]), bounds=(0.0, z_hi), options={"xatol": 1e-12}).x)
        return (zp, *force(zp))

    def time_to(z_p):
        # 1D motion: zeta' = sqrt(v_n^2 - 2 W(zeta) / M_e); finite on [0, z_p] since W(z_p) < E
        return float(quad(lambda x: 1.0 / math.sqrt(max(vn * vn - 2.0 * work(x) / me, 1e-300)), 0.0, z_p,
                          epsabs=0.0, epsrel=1e-10, limit=200)[0])

    if work(hi) < energy:
        # the whole strip is crushed before the normal energy is spent: the floe is not stopped
        # in 1D; Fmax is the largest force on the way, reached at time_to(its zeta)
        z, f, a = largest_force(hi)
        t_max = time_to(z)
    else:
        # W^0.4 is nearly linear in zeta for the laws here (W ~ zeta^2.5 for eq 91 at small h_l/R):
        # the same root, found in fewer steps
        z = brentq(lambda x: work(x) ** 0.4 - energy ** 0.4, 0.0, hi)
        f, a = force(z)
        k = z * f / energy  # k = q + 1 of the local power law F ~ zeta^q (W(zeta_m) = E)
        t_max = float(z / vn) * math.sqrt(math.pi) * math.gamma(1.0 + 1.0 / k) / math.gamma(0.5 + 1.0 / k)
        if zeta_end is not None:
            zp, fp, ap = largest_force(z)
            if fp > f:  # the strip force peaked before the floe stopped: that peak is Fmax
                z, f, a, t_max = zp, fp, ap, time_to(zp)
    return PopovResult(
        fmax_n=float(f),
        effective_mass_kg=float(me),
        ship_effective_mass_kg=float(1.0 / inv_ship),
        ice_effective_mass_kg=float(1.0 / inv_ice),
        normal_speed_m_s=float(vn),
        energy_j=float(energy),
        penetration_m=float(z),
        edge_indentation_m=float(z / cosb),
        area_m2=float(a),
        time_of_max_s=t_max,
    )
