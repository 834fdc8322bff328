"""Shoulder-model geometry (core/shoulder/geometry.py) against the printed forms, typed here (issue 18).

Ship terms: eqs 71-79 with Morrish KB as docs/theory-shoulder.md §2 writes them; floe terms: eqs
83-87 (§3); plate and floe placement: §4; contact areas: eqs 91-93 (§5); the rotation as the
product of the three elementary rotations. Tolerance 1e-12 relative (closed forms) unless stated;
the report-hull numbers of §2 (L = 100 m) at the precision they are printed.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from core.shoulder.geometry import (
    angular_edge_area_m2,
    angular_edge_factor,
    circular_edge_area_m2,
    cross3,
    floe_derived,
    plate_geometry,
    rotation_matrix,
    ship_derived,
)

RHO_W, G_ = 1025.0, 9.81
REL = 1e-12


def close(a, b, rel=REL):
    return abs(a - b) <= rel * max(abs(a), abs(b), 1e-300)


@pytest.mark.parametrize("L, B, T, cb, cwp, kg, cd", [(100.0, 100 / 7.5, 5.0, 0.8, None, None, 1.0),
                                                     (150.0, 22.0, 8.0, 0.65, 0.78, 9.5, 0.7)])
def test_ship_terms_equal_eqs_71_to_79_with_morrish_kb(L, B, T, cb, cwp, kg, cd):
    """Vol = Cb L B T, m = rho_w Vol; C_wp = (1 + 2 Cb)/3 unless given; KB = T (5/6 - Cb/(3 C_wp));
    KG = (KB + T)/2 unless given; GM = KB + I/Vol - KG with I_T = L (C_wp B)^3/12, I_L = B (C_wp L)^3/12;
    I_phi = m (B/4)^2, I_th = I_psi = m (L/4)^2; K_z = rho_w g C_wp L B, K_phi = rho_w g Vol GM_T,
    K_th = rho_w g Vol GM_L; D_y = 1/2 rho_w C_D L T, D_psi = rho_w C_D T L^4/64."""
    s = ship_derived(L, B, T, cb, waterplane_coefficient=cwp, kg_m=kg, drag_coefficient=cd, rho_w=RHO_W, g=G_)
    c_wp = (1 + 2 * cb) / 3 if cwp is None else cwp
    vol = cb * L * B * T
    m = RHO_W * vol
    kb = T * (5 / 6 - cb / (3 * c_wp))
    kg_ = (kb + T) / 2 if kg is None else kg
    gm_t = kb + L * (c_wp * B) ** 3 / 12 / vol - kg_
    gm_l = kb + B * (c_wp * L) ** 3 / 12 / vol - kg_
    expected = dict(volume_m3=vol, mass_kg=m, block_coefficient=cb, waterplane_coefficient=c_wp, kb_m=kb, kg_m=kg_,
                    gm_t_m=gm_t, gm_l_m=gm_l, i_roll_kg_m2=m * (B / 4) ** 2, i_pitch_kg_m2=m * (L / 4) ** 2,
                    i_yaw_kg_m2=m * (L / 4) ** 2, k_heave_n_m=RHO_W * G_ * c_wp * L * B,
                    k_roll_n_m_rad=RHO_W * G_ * vol * gm_t, k_pitch_n_m_rad=RHO_W * G_ * vol * gm_l,
                    sway_drag_n_s2_m2=0.5 * RHO_W * cd * L * T, yaw_drag_n_m_s2=RHO_W * cd * T * L**4 / 64)
    for name, want in expected.items():
        assert close(getattr(s, name), want), (name, getattr(s, name), want)


def test_report_hull_l100_matches_the_numbers_printed_in_theory_shoulder_section_2():
    """docs/theory-shoulder.md §2, L = 100 m (L/B 7.5, T = L/20, Cb 0.8): m 5467 t, KB 2.63 m, KG 3.81 m,
    GM_T 1.23 m, GM_L 134 m, K_z 11.6 MN/m, K_phi 65.7 MNm/rad, K_th 7.21 GNm/rad (each to half a unit
    of its last printed digit)."""
    s = ship_derived(100.0, 100 / 7.5, 5.0, 0.8, rho_w=RHO_W, g=G_)
    for got, want, half in [(s.mass_kg / 1e3, 5467, 0.5), (s.kb_m, 2.63, 0.005), (s.kg_m, 3.81, 0.005),
                            (s.gm_t_m, 1.23, 0.005), (s.gm_l_m, 134, 0.5), (s.k_heave_n_m / 1e6, 11.6, 0.05),
                            (s.k_roll_n_m_rad / 1e6, 65.7, 0.05), (s.k_pitch_n_m_rad / 1e9, 7.21, 0.005)]:
        assert abs(got - want) <= half, (got, want)


@pytest.mark.parametrize("R, h, rho_i, ci", [(50.0, 3.0, 900.0, 1.5), (7.0, 0.4, 920.0, 1.2)])
def test_floe_terms_equal_eqs_83_to_87(R, h, rho_i, ci):
    """m = pi R^2 h rho_i; I_Phi = R^2 m Ci/4; d = h rho_i/rho_w; f = h - d; GM = d/2 + R^2/(4h) - h/2;
    K_w = rho_w g pi R^2; K_Phi = rho_w g pi R^2 h GM; drag 2 rho_w R^2."""
    f = floe_derived(R, h, rho_i, ci_pitch=ci, rho_w=RHO_W, g=G_)
    m = math.pi * R**2 * h * rho_i
    d = h * rho_i / RHO_W
    gm = d / 2 + R**2 / (4 * h) - h / 2
    expected = dict(mass_kg=m, i_pitch_kg_m2=R**2 * m * ci / 4, draught_m=d, freeboard_m=h - d, gm_m=gm,
                    k_heave_n_m=RHO_W * G_ * math.pi * R**2, k_pitch_n_m_rad=RHO_W * G_ * math.pi * R**2 * h * gm,
                    surge_drag_n_s2_m2=2 * RHO_W * R**2)
    for name, want in expected.items():
        assert close(getattr(f, name), want), (name, getattr(f, name), want)


@pytest.mark.parametrize("convention", ["vertical", "horizontal"])
@pytest.mark.parametrize("a_deg, b_deg, y_frac, gap", [(40.0, 75.0, 0.75, 0.0), (25.0, 30.0, 0.5, 0.3)])
def test_plate_and_floe_placement_follow_section_4(convention, a_deg, b_deg, y_frac, gap):
    """§4: b = beta_n (from the vertical) or 90 deg - beta_n; P = (L/2 - y_c/tan a, y_c, T - KG),
    y_c = y_frac B/2; e_f = (sin b sin a, sin b cos a, cos b); t_wl = (cos a, -sin a, 0);
    n = (sin a cos b, cos a cos b, -sin b) (unit, outward, normal to t_wl and e_f);
    C0 = P + (f / cos b) e_f; r_ice = C0 + R e_u - (h/2) z + gap n; e_u = (sin a, cos a, 0);
    e_Phi = z x e_u = (-cos a, sin a, 0); shoulder x = L/2 - (B/2)/tan a."""
    L, B, T, kg, R, h, f = 120.0, 16.0, 6.0, 4.2, 40.0, 2.5, 0.3
    a = math.radians(a_deg)
    b = math.radians(b_deg) if convention == "vertical" else math.radians(90.0 - b_deg)
    pg = plate_geometry(L, B, T, kg, a, math.radians(b_deg), R, h, f, beta_convention=convention, y_frac=y_frac,
                        initial_gap_m=gap)
    y_c = y_frac * B / 2
    P = np.array([L / 2 - y_c / math.tan(a), y_c, T - kg])
    e_f = np.array([math.sin(b) * math.sin(a), math.sin(b) * math.cos(a), math.cos(b)])
    t_wl = np.array([math.cos(a), -math.sin(a), 0.0])
    n = np.array([math.sin(a) * math.cos(b), math.cos(a) * math.cos(b), -math.sin(b)])
    e_u = np.array([math.sin(a), math.cos(a), 0.0])
    c0 = P + f / math.cos(b) * e_f
    cg = c0 + R * e_u - np.array([0.0, 0.0, h / 2]) + gap * n
    for name, want in [("normal_body", n), ("point_body_m", P), ("frame_dir_body", e_f), ("waterline_dir_body", t_wl),
                       ("touch_point_m", c0), ("floe_cg0_m", cg), ("e_u", e_u),
                       ("e_phi", np.array([-math.cos(a), math.sin(a), 0.0]))]:
        assert np.allclose(getattr(pg, name), want, rtol=0, atol=1e-12 * max(1.0, np.abs(want).max())), name
    assert abs(float(np.dot(pg.normal_body, t_wl))) < 1e-15 and abs(float(np.dot(pg.normal_body, e_f))) < 1e-15
    assert close(pg.beta_vertical_rad, b)
    assert close(pg.shoulder_x_m, L / 2 - (B / 2) / math.tan(a))
    assert close(pg.waterline_z_m, T - kg)


def test_plate_geometry_refuses_an_unknown_beta_convention():
    with pytest.raises(ValueError, match="beta_convention"):
        plate_geometry(100.0, 13.0, 5.0, 3.8, 0.7, 1.3, 50.0, 3.0, 0.3, beta_convention="normal")


def test_cross3_is_the_right_handed_cross_product():
    """x cross y = z (and cyclic), antisymmetric, equal to np.cross on general vectors (exact for these)."""
    e = np.eye(3)
    assert np.array_equal(cross3(e[0], e[1]), e[2]) and np.array_equal(cross3(e[1], e[2]), e[0])
    assert np.array_equal(cross3(e[2], e[0]), e[1])
    u, v = np.array([1.5, -2.0, 3.25]), np.array([-0.5, 4.0, 2.0])
    assert np.array_equal(cross3(u, v), np.cross(u, v)) and np.array_equal(cross3(v, u), -np.cross(u, v))


@pytest.mark.parametrize("R, sin_b", [(50.0, math.sin(math.radians(75))), (5.0, 0.5)])
def test_circular_edge_area_is_eq_91_clipped_to_0_and_r(R, sin_b):
    """Eq 91: A = (4/3) h sqrt(2 R h - h^2) / sin b_n for 0 <= h <= R; A(h < 0) = 0, A(h > R) = A(R)
    = (4/3) R^2 / sin b_n. On arrays elementwise."""
    h = np.array([-1.0, 0.0, 0.01 * R, 0.3 * R, 0.999 * R, R, 1.5 * R, 3.0 * R])
    got = circular_edge_area_m2(h, R, sin_b)
    hc = np.clip(h, 0.0, R)
    want = [(4 / 3) * x * math.sqrt(2 * R * x - x * x) / sin_b for x in hc]
    assert np.allclose(got, want, rtol=REL, atol=0.0)
    assert got[0] == 0.0 and close(got[-1], (4 / 3) * R * R / sin_b)
    assert close(float(circular_edge_area_m2(0.3 * R, R, sin_b)), want[3])


@pytest.mark.parametrize("phi_deg, app_deg", [(90.0, 0.0), (120.0, 10.0), (60.0, 25.0)])
def test_angular_edge_factor_and_area_are_eqs_92_93(phi_deg, app_deg):
    """Eq 93: A = h^2 [tan(phi/2 + a) + tan(phi/2 - a)] / (2 sin b_n); eq 92 (a = 0): h^2 tan(phi/2)/sin b_n;
    h clipped at 0."""
    phi, app, sin_b = math.radians(phi_deg), math.radians(app_deg), 0.8
    k = angular_edge_factor(phi, app)
    assert close(k, (math.tan(phi / 2 + app) + math.tan(phi / 2 - app)) / 2)
    if app_deg == 0.0:
        assert close(k, math.tan(phi / 2))
    h = np.array([-0.5, 0.0, 0.2, 1.7])
    got = angular_edge_area_m2(h, k, sin_b)
    want = [max(x, 0.0) ** 2 * (math.tan(phi / 2 + app) + math.tan(phi / 2 - app)) / (2 * sin_b) for x in h]
    assert np.allclose(got, want, rtol=REL, atol=0.0) and got[0] == 0.0


@pytest.mark.parametrize("phi, theta, psi", [(0.1, -0.2, 0.3), (-0.7, 0.4, 2.0), (0.0, 0.0, 0.0)])
def test_rotation_matrix_is_rz_ry_rx(phi, theta, psi):
    """R = R_z(psi) R_y(theta) R_x(phi) from the elementary right-handed rotations (1e-15 absolute)."""
    def rx(t):
        return np.array([[1, 0, 0], [0, math.cos(t), -math.sin(t)], [0, math.sin(t), math.cos(t)]])

    def ry(t):
        return np.array([[math.cos(t), 0, math.sin(t)], [0, 1, 0], [-math.sin(t), 0, math.cos(t)]])

    def rz(t):
        return np.array([[math.cos(t), -math.sin(t), 0], [math.sin(t), math.cos(t), 0], [0, 0, 1]])

    r = rotation_matrix(phi, theta, psi)
    assert np.allclose(r, rz(psi) @ ry(theta) @ rx(phi), rtol=0, atol=1e-15)


def test_defaults_are_drag_coefficient_1_vertical_beta_three_quarters_of_the_half_beam_and_no_gap():
    """docs/theory-shoulder.md §2 (C_D = 1) and §4 (beta_n from the vertical, y_frac 0.75, gap 0)."""
    s = ship_derived(100.0, 13.0, 5.0, 0.8, rho_w=RHO_W, g=G_)
    assert close(s.sway_drag_n_s2_m2, 0.5 * RHO_W * 1.0 * 100.0 * 5.0)
    args = (120.0, 16.0, 6.0, 4.2, math.radians(40.0), math.radians(70.0), 40.0, 2.5, 0.3)
    explicit = plate_geometry(*args, beta_convention="vertical", y_frac=0.75, initial_gap_m=0.0)
    assert plate_geometry(*args) == explicit
