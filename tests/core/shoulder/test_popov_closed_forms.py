"""The 1D energy (Popov) estimate and the RK4 clock, checked against closed forms (issue 18).

Effective masses are evaluated here from docs/theory-shoulder.md §7 and the geometry description
of docs/theory.md §7 (plate normal, floe placed touching at its top rim, ship and floe masses and
inertias of eqs 71-74, 83-84), typed with plain numpy; tolerance 1e-9 relative.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from core.shoulder import popov_estimate, report_hull_case, simulate
from core.shoulder.popov import crushing_work_j, normal_speed_m_s

RHO_W, RHO_I = 1025.0, 900.0


def hand_effective_masses(L, a_deg, b_deg, h, R, cb=0.8):
    """(1/M_ship, 1/M_ice, v_n / v0) for the report hull (L/B 7.5, T = L/20), default options."""
    a, b = math.radians(a_deg), math.radians(b_deg)
    B, T = L / 7.5, L / 20.0
    cwp = (1 + 2 * cb) / 3
    kb = T * (5 / 6 - cb / (3 * cwp))  # Morrish
    kg = (kb + T) / 2
    m = RHO_W * cb * L * B * T
    i_roll, i_pitch, i_yaw = m * (0.25 * B) ** 2, m * (0.25 * L) ** 2, m * (0.25 * L) ** 2  # eqs 72-74
    n = np.array([math.sin(a) * math.cos(b), math.cos(a) * math.cos(b), -math.sin(b)])
    # impact point: port waterline, 0.75 of the half-beam from the stem; contact at the floe top
    y_c = 0.75 * B / 2
    p = np.array([L / 2 - y_c / math.tan(a), y_c, T - kg])
    e_f = np.array([math.sin(b) * math.sin(a), math.sin(b) * math.cos(a), math.cos(b)])  # up the frame line
    freeboard = h * (1 - RHO_I / RHO_W)
    c0 = p + freeboard / math.cos(b) * e_f
    lam = np.cross(c0, n)
    inv_ship = (n[0] ** 2 / (1.1 * m) + n[1] ** 2 / (2.0 * m) + n[2] ** 2 / (1.5 * m)
                + lam[0] ** 2 / (1.2 * i_roll) + lam[1] ** 2 / (1.5 * i_pitch) + lam[2] ** 2 / (2.0 * i_yaw))
    m_ice = math.pi * R * R * h * RHO_I  # eq 83
    i_phi = 0.25 * R * R * m_ice * 1.5  # eq 84
    e_u = np.array([math.sin(a), math.cos(a), 0.0])  # horizontal plate normal
    e_phi = np.cross([0.0, 0.0, 1.0], e_u)
    r_ice = c0 + R * e_u - np.array([0.0, 0.0, h / 2])  # floe CG: R inward, h/2 below its top
    lam_phi = float(np.dot(np.cross(c0 - r_ice, n), e_phi))
    inv_ice = float(np.dot(n, e_u)) ** 2 / (1.5 * m_ice) + n[2] ** 2 / (2.0 * m_ice) + lam_phi**2 / i_phi
    return inv_ship, inv_ice, math.sin(a) * math.cos(b)


@pytest.mark.parametrize("L, a, b, h, R, v", [(100, 40, 75, 3, 50, 5), (150, 30, 55, 10, 100, 5),
                                             (75, 20, 30, 1, 10, 2), (200, 60, 80, 0.5, 400, 8)])
def test_popov_effective_masses_and_energy_equal_hand_evaluation(L, a, b, h, R, v):
    """docs/theory-shoulder.md §7: 1/M_ship = l^2/(m Cx) + m_^2/(m Cy) + n_^2/(m Cz) + sum lambda^2/(I CI);
    1/M_ice = (n.e_u)^2/(m_ice Cm_u) + n_z^2/(m_ice Cm_w) + lambda_Phi^2/I_Phi; M_e = 1/(sum);
    E = 1/2 M_e v_n^2, v_n = v0 sin a cos b_n. Each at 1e-9 (ship and ice terms separately, so a
    wrong ice term cannot hide behind the much smaller ship inverse mass)."""
    inv_ship, inv_ice, vn_over_v = hand_effective_masses(L, a, b, h, R)
    case = report_hull_case(L, a, b, h, R, v, 100)
    pe = popov_estimate(case)
    assert abs(normal_speed_m_s(case) / (v * vn_over_v) - 1) < 1e-12
    assert abs(pe.ship_effective_mass_kg * inv_ship - 1) < 1e-9
    assert abs(pe.ice_effective_mass_kg * inv_ice - 1) < 1e-9
    me = 1 / (inv_ship + inv_ice)
    assert abs(pe.effective_mass_kg / me - 1) < 1e-9
    assert abs(pe.normal_speed_m_s / (v * vn_over_v) - 1) < 1e-12
    assert abs(pe.energy_j / (0.5 * me * (v * vn_over_v) ** 2) - 1) < 1e-9


def test_popov_fmax_for_the_power_law_limit_h_l_much_smaller_than_r():
    """For h_l << R, eq 91 gives A ~ (4/3) sqrt(2R) h_l^1.5 / sin b_n, h_l = zeta / cos b_n, so the
    energy integral closes: E = p k zeta^2.5 / 2.5, F = p k zeta^1.5 (k the area coefficient in
    zeta). Fmax from that closed form and the hand effective mass agree with the estimate to 1e-4
    (R = 5000 m; the neglected h_l/R term is ~1e-5)."""
    L, a, b, h, R, v, p = 100, 40, 75, 3, 5000, 5, 100e3
    inv_ship, inv_ice, vn_over_v = hand_effective_masses(L, a, b, h, R)
    e = 0.5 / (inv_ship + inv_ice) * (v * vn_over_v) ** 2
    cb, sb = math.cos(math.radians(b)), math.sin(math.radians(b))
    k = (4 / 3) * math.sqrt(2 * R) / (cb**1.5 * sb)
    zeta = (2.5 * e / (p * k)) ** (1 / 2.5)
    pe = popov_estimate(report_hull_case(L, a, b, h, R, v, 100))
    assert abs(pe.penetration_m / zeta - 1) < 1e-4
    assert abs(pe.fmax_n / (p * k * zeta**1.5) - 1) < 1e-4


@settings(max_examples=60, deadline=None)
@given(
    L=st.floats(50, 300),
    a=st.floats(5, 85),
    b=st.floats(5, 85),
    h=st.floats(0.3, 10),
    R=st.floats(5, 500),
    v=st.floats(0.5, 10),
    p=st.floats(20, 3000),
)
def test_popov_fmax_never_falls_with_speed_and_rises_until_the_area_saturates(L, a, b, h, R, v, p):
    """The property the model really has: the energy is 1/2 M_e v_n^2 (exactly x1.21 for 1.1 v, the
    masses do not depend on speed), and Fmax = p A(h_l) is non-decreasing in speed; it rises
    strictly while the edge indentation at Fmax is below the floe radius, where eq 91's area is
    clipped (A(h_l >= R) = (4/3) R^2 / sin b_n), so Fmax stops rising there (within 1e-12)."""
    c1 = report_hull_case(L, a, b, h, R, v, p)
    e1, e2 = popov_estimate(c1), popov_estimate(report_hull_case(L, a, b, h, R, 1.1 * v, p))
    assert math.isfinite(e1.fmax_n) and e1.fmax_n > 0 and e1.time_of_max_s > 0
    assert abs(e2.energy_j / e1.energy_j - 1.21) < 1e-9
    assert e2.fmax_n >= e1.fmax_n * (1 - 1e-12)
    a_cap = (4 / 3) * R * R / math.sin(math.radians(b))
    assert e2.area_m2 <= a_cap * (1 + 1e-12)
    assert (e2.fmax_n > e1.fmax_n) or (e1.edge_indentation_m >= R * (1 - 1e-9))
    assert 0 < e1.effective_mass_kg < e1.ship_effective_mass_kg


def test_rk4_clock_penetration_grows_as_v_n_t_from_the_first_step():
    """RK4 time stamps: time_s is exactly k dt from 0; before the contact force matters the
    penetration is the closing distance v_n t (run 1 of Table 6: zeta/(v_n t) = 1 within 1e-4 at
    the first four steps; a clock one step off gives 0.5 at the first step). Fmax's time is the
    time of the largest recorded force (short run, not decimated)."""
    c = report_hull_case(100, 40, 75, 3, 50, 5, 100)
    r = simulate(c, duration_s=0.5)
    dt = 0.005
    assert np.array_equal(r.time_s, np.arange(r.time_s.size) * dt)
    vn = 5 * math.sin(math.radians(40)) * math.cos(math.radians(75))
    ratio = r.penetration_m[1:5] / (vn * r.time_s[1:5])
    assert np.all(np.abs(ratio - 1) < 1e-4), ratio
    i = int(np.argmax(r.force_n))
    assert r.time_of_max_s == r.time_s[i] and r.fmax_n == r.force_n[i]


def _eq91_area(h_l, R, sin_b):
    """Eq 91 typed here: A = (4/3) h_l sqrt(2 R h_l - h_l^2) / sin b_n, h_l clipped to [0, R]."""
    h = min(max(h_l, 0.0), R)
    return (4 / 3) * h * math.sqrt(max(2 * R * h - h * h, 0.0)) / sin_b


def _eq93_area(h_l, phi, approach, sin_b):
    """Eq 93 typed here: A = h_l^2 [tan(phi/2 + a) + tan(phi/2 - a)] / (2 sin b_n)."""
    h = max(h_l, 0.0)
    return h * h * (math.tan(phi / 2 + approach) + math.tan(phi / 2 - approach)) / (2 * sin_b)


def _time_to_max_by_ode(me, vn, force):
    """Integrate M_e zeta'' = -F(zeta), zeta(0) = 0, zeta'(0) = v_n to zeta' = 0 (solve_ivp)."""
    from scipy.integrate import solve_ivp

    ev = lambda t, y: y[1]  # noqa: E731
    ev.terminal, ev.direction = True, -1
    sol = solve_ivp(lambda t, y: [y[1], -force(y[0]) / me], (0, 100.0), [0.0, vn], events=ev, rtol=1e-12, atol=1e-14,
                    method="DOP853")
    return float(sol.t_events[0][0]), float(sol.y_events[0][0][0])


@pytest.mark.parametrize(
    "opts, label",
    [(dict(), "circular, constant pressure"),
     (dict(pressure_c1_pa=1.2e6, pressure_c2=0.3), "circular, C1 A^-C2"),
     (dict(edge="angular", edge_angle_rad=math.radians(120), approach_angle_rad=math.radians(10)), "angular eq 93"),
     (dict(edge="angular", pressure_c1_pa=1.0e6, pressure_c2=0.5), "angular, C2 = 0.5 (linear spring)"),
     (dict(thickness_cap=True), "thickness cap strip"),
     (dict(edge="angular", edge_angle_rad=math.radians(120), approach_angle_rad=math.radians(10), thickness_cap=True),
      "angular eq 93, thickness cap strip")],
)
def test_popov_solves_its_energy_equation_for_every_contact_law(opts, label):
    """For each contact law the estimate's zeta_m spends the energy, int_0^zeta_m F dzeta = E (quad
    of the law typed here: eq 91 / eq 93 areas, p = p_cr or C1 A^-C2, the thickness strip A(h_l) -
    A(h_b), h_b = (zeta - h sin b_n)/cos b_n), to 1e-8 (observed <= 1e-12, the root's tolerance; the
    strip's was 4.4e-5 before the estimate's Gauss rule was split at the strip start); Fmax = F(zeta_m)
    (1e-9); the direct 1D integration M_e zeta'' = -F(zeta) stops at zeta_m (1e-7, observed <= 6e-12) and its time to
    the maximum equals the estimate's to 1e-6
    where the law is a power law (angular edge without the strip), to 3 % otherwise (the estimate's
    local power law). The strip is checked for both edges (eq 91 and eq 93 areas subtracted)."""
    from scipy.integrate import quad

    c = report_hull_case(100, 60, 10, 3, 50, 5, 100, **opts) if opts.get("thickness_cap") else \
        report_hull_case(100, 40, 75, 3, 50, 5, 100, **opts)
    pe = popov_estimate(c)
    b = c.normal_frame_angle_rad
    sb, cb = math.sin(b), math.cos(b)

    def area(z):
        h_l = z / cb
        if c.edge == "angular":
            a = _eq93_area(h_l, c.edge_angle_rad, c.approach_angle_rad, sb)
        else:
            a = _eq91_area(h_l, c.floe_radius_m, sb)
        if c.thickness_cap:
            h_b = max(z - c.thickness_m * math.sin(b), 0.0) / cb
            if c.edge == "angular":
                a -= _eq93_area(h_b, c.edge_angle_rad, c.approach_angle_rad, sb)
            else:
                a -= _eq91_area(h_b, c.floe_radius_m, sb)
        return a

    def force(z):
        a = area(max(z, 0.0))
        return c.pressure_c1_pa * a ** (1 - c.pressure_c2) if c.pressure_c1_pa is not None else c.crushing_pressure_pa * a

    brk = [c.thickness_m * math.sin(b)] if c.thickness_cap and pe.penetration_m > c.thickness_m * math.sin(b) else None
    w, _ = quad(force, 0.0, pe.penetration_m, epsabs=0, epsrel=1e-12, limit=200, points=brk)
    assert abs(w / pe.energy_j - 1) < 1e-8, label
    assert abs(pe.fmax_n / force(pe.penetration_m) - 1) < 1e-9, label
    assert abs(pe.area_m2 / area(pe.penetration_m) - 1) < 1e-9, label
    assert abs(pe.edge_indentation_m / (pe.penetration_m / cb) - 1) < 1e-12, label
    t_ode, z_ode = _time_to_max_by_ode(pe.effective_mass_kg, pe.normal_speed_m_s, force)
    assert abs(z_ode / pe.penetration_m - 1) < 1e-7, label
    tol = 1e-6 if c.edge == "angular" and not c.thickness_cap else 0.03
    assert abs(pe.time_of_max_s / t_ode - 1) < tol, (label, pe.time_of_max_s, t_ode)


def test_popov_circular_strip_crushed_through_reports_the_largest_force_on_the_way():
    """Circular edge with the thickness strip, a thin small floe hit fast (R 0.51 m, h 0.06 m,
    p 1 kPa, 15 m/s: inside the API's bounds). The strip vanishes once h_b = R, at
    zeta_end = h sin b_n + R cos b_n, and its whole work int_0^zeta_end F (quad of eq 91 typed here,
    ~21 J) is below E = 1/2 M_e v_n^2 (~47 J): the floe is not stopped in 1D. The estimate then
    gives the largest force on [0, zeta_end]: not below any of 200 001 sampled forces of the typed
    law (1e-12), F and A at its penetration (1e-9), the peak inside (0, zeta_end), and the 1D time
    to it, int dz / sqrt(v_n^2 - 2 W(z) / M_e) with W by quad of the typed law (1e-8, observed 3e-10)."""
    from scipy.integrate import quad

    from core.shoulder import validate_case

    c = report_hull_case(100, 40, 75, 0.06, 0.51, 15, 1, thickness_cap=True)
    validate_case(c)
    pe = popov_estimate(c)
    area, z_end = _strip_area(c)
    sb, cb = math.sin(c.normal_frame_angle_rad), math.cos(c.normal_frame_angle_rad)
    w_strip, _ = quad(lambda z: c.crushing_pressure_pa * area(z), 0.0, z_end,
                      points=[c.thickness_m * sb, c.floe_radius_m * cb], epsrel=1e-12)
    assert w_strip < 0.6 * pe.energy_j  # the case is crushed through (about 21 J of 47 J)
    f_grid = c.crushing_pressure_pa * np.array([area(z) for z in np.linspace(0.0, z_end, 200_001)])
    assert pe.fmax_n >= f_grid.max() * (1 - 1e-12)
    assert abs(pe.fmax_n / (c.crushing_pressure_pa * area(pe.penetration_m)) - 1) < 1e-9
    assert abs(pe.area_m2 / area(pe.penetration_m) - 1) < 1e-9
    assert 0 < pe.penetration_m < z_end
    assert abs(pe.time_of_max_s / _strip_time(c, area, pe.penetration_m, pe) - 1) < 1e-8


def _strip_area(c):
    """Eq 91's thickness strip A(zeta) = A(h_l) - A(h_b), h_l = zeta / cos b_n, h_b = (zeta - h sin b_n) / cos b_n,
    typed here, and zeta_end = h sin b_n + R cos b_n where it vanishes (h_b = R)."""
    sb, cb = math.sin(c.normal_frame_angle_rad), math.cos(c.normal_frame_angle_rad)
    R, h = c.floe_radius_m, c.thickness_m

    def area(z):
        return _eq91_area(z / cb, R, sb) - _eq91_area(max(z - h * sb, 0.0) / cb, R, sb)

    return area, h * sb + R * cb


def _strip_time(c, area, z_p, pe):
    """t = int_0^z_p dz / sqrt(v_n^2 - 2 W(z) / M_e), W(z) = int_0^z p A (quad; 1D motion)."""
    from scipy.integrate import quad

    def work(z):
        return quad(lambda x: c.crushing_pressure_pa * area(x), 0.0, z, epsrel=1e-12, limit=200)[0]

    vn, me = pe.normal_speed_m_s, pe.effective_mass_kg
    return quad(lambda z: 1.0 / math.sqrt(vn * vn - 2.0 * work(z) / me), 0.0, z_p, epsrel=1e-10, limit=200)[0]


def test_popov_circular_strip_that_peaks_before_the_floe_stops_reports_the_peak():
    """Same thin small floe at 9 m/s: the strip's work (~21 J) exceeds E (~17 J), so the floe is
    stopped at zeta_m (W(zeta_m) = E, brentq on quad of the typed eq 91 strip), but the strip force
    peaked before: its area A(h_l) - A(h_b) shrinks as eq 91's slope falls. Fmax is that peak, not
    F(zeta_m) (40 % lower at 9.5 m/s before this was fixed): not below any of 200 001 sampled forces
    on [0, zeta_m] (1e-12) and above F(zeta_m) by > 5 %; the time is the 1D time to the peak (1e-8,
    observed 9e-10; 4e-6 before the estimate's Gauss rule for W was split at the strip's kink h_b = 0)."""
    from scipy.integrate import quad
    from scipy.optimize import brentq

    c = report_hull_case(100, 40, 75, 0.06, 0.51, 9, 1, thickness_cap=True)
    pe = popov_estimate(c)
    area, z_end = _strip_area(c)

    def work(z):
        return quad(lambda x: c.crushing_pressure_pa * area(x), 0.0, z, epsrel=1e-12, limit=200)[0]

    assert work(z_end) > pe.energy_j  # the floe is stopped
    z_m = brentq(lambda z: work(z) - pe.energy_j, 1e-9, z_end, xtol=1e-14)
    f_grid = c.crushing_pressure_pa * np.array([area(z) for z in np.linspace(0.0, z_m, 200_001)])
    assert pe.fmax_n >= f_grid.max() * (1 - 1e-12)
    assert pe.fmax_n > 1.05 * c.crushing_pressure_pa * area(z_m)
    assert 0 < pe.penetration_m < z_m
    assert abs(pe.fmax_n / (c.crushing_pressure_pa * area(pe.penetration_m)) - 1) < 1e-9
    assert abs(pe.time_of_max_s / _strip_time(c, area, pe.penetration_m, pe) - 1) < 1e-8


def test_popov_circular_edge_past_the_floe_radius_spends_the_rest_at_the_clipped_area():
    """Circular edge, no strip, a 1 m floe at 1 kPa and 10 m/s: h_l at Fmax is far beyond R, where
    eq 91's area is clipped at A_R = (4/3) R^2 / sin b_n. The energy integral closes:
    int_0^{R cos b_n} p A dzeta = p (4/3) R^3 (pi/4 - 1/3) cos b_n / sin b_n, and the rest of
    E (hand effective mass) is spent at the constant force p A_R, so
    zeta_m = R cos b_n + (E - W_R) / (p A_R) and Fmax = p A_R; the time of max is the docstring's
    local power law with k = zeta_m Fmax / E. zeta_m, the time and Fmax to 1e-12 (observed 3e-16: the
    estimate's Gauss rule is split at the kink h_l = R; 4.1e-4 off for zeta_m before)."""
    L, a, b, h, R, v, p = 100, 40, 75, 3, 1, 10, 1e3
    inv_ship, inv_ice, vn_over_v = hand_effective_masses(L, a, b, h, R)
    vn = v * vn_over_v
    e = 0.5 / (inv_ship + inv_ice) * vn**2
    cb, sb = math.cos(math.radians(b)), math.sin(math.radians(b))
    a_r = (4 / 3) * R * R / sb
    w_r = p * (4 / 3) * R**3 * (math.pi / 4 - 1 / 3) * cb / sb
    zeta = R * cb + (e - w_r) / (p * a_r)
    k = zeta * p * a_r / e
    t = (zeta / vn) * math.sqrt(math.pi) * math.gamma(1 + 1 / k) / math.gamma(0.5 + 1 / k)
    pe = popov_estimate(report_hull_case(L, a, b, h, R, v, 1))
    assert pe.edge_indentation_m > 10 * R
    assert abs(pe.penetration_m / zeta - 1) < 1e-12
    assert abs(pe.fmax_n / (p * a_r) - 1) < 1e-12
    assert abs(pe.time_of_max_s / t - 1) < 1e-12


_ANGULAR = {"edge": "angular", "edge_angle_rad": math.radians(120), "approach_angle_rad": math.radians(10)}


@pytest.mark.parametrize("h, R", [(3.0, 2.0), (3.0, 0.3), (0.3, 500.0)])
@pytest.mark.parametrize("strip", [False, True])
@pytest.mark.parametrize("edge", ["circular", "angular"])
@pytest.mark.parametrize("law", ["p_cr", "C1 A^-C2"])
def test_popov_work_integral_equals_quad_across_every_kink_of_the_contact_law(law, edge, strip, h, R):
    """W(zeta) = int_0^zeta F dzeta of the estimate (crushing_work_j) against quad of the law typed
    here (eq 91 / eq 93 areas, F = p A or C1 A^(1-C2) with C1 1.2 MPa, C2 0.3, the strip A(h_l) - A(h_b)),
    epsrel 1e-12 with points= at the law's kinks: eq 91 clips h_l at R (zeta = R cos b_n), the strip
    starts at h_b = 0 (zeta = h sin b_n) and eq 91's strip vanishes at h_b = R (h sin b_n + R cos b_n).
    b_n 10 deg; a 3 m floe of R 2 m (strip start before h_l = R) and 0.3 m (after), and a thin large
    one (0.3 m, R 500 m: the strip's piece [h sin b_n, R cos b_n] starts near eq 91's h_l^1.5 at
    zeta = 0, which the rule's w = zeta^(1/4) makes smooth): at the middle of every piece between
    kinks and at 1.2 times the last kink, to 1e-12 (observed <= 6e-13), 1e-11 for eq 91's strip under
    C1 A^-C2 on the thin large floe (observed 3.1e-12: its long piece from h sin b_n to R cos b_n is
    the hardest for 24 points). The former unsplit 24-point rule was off by up to 2.8e-3 with eq 91's
    strip, 4.8e-4 past h_l = R and 7e-6 with eq 93's strip."""
    from scipy.integrate import quad

    opts = {"thickness_cap": strip, **(_ANGULAR if edge == "angular" else {})}
    if law != "p_cr":
        opts.update(pressure_c1_pa=1.2e6, pressure_c2=0.3)
    c = report_hull_case(100, 60, 10, h, R, 5, 100, **opts)
    b = c.normal_frame_angle_rad
    sb, cb = math.sin(b), math.cos(b)
    z_s = c.thickness_m * sb

    def area(z):
        if edge == "angular":
            a = _eq93_area(z / cb, c.edge_angle_rad, c.approach_angle_rad, sb)
            return a - _eq93_area((z - z_s) / cb, c.edge_angle_rad, c.approach_angle_rad, sb) if strip else a
        a = _eq91_area(z / cb, R, sb)
        return a - _eq91_area((z - z_s) / cb, R, sb) if strip else a

    def force(z):
        return c.pressure_c1_pa * area(z) ** 0.7 if law != "p_cr" else c.crushing_pressure_pa * area(z)

    kinks = sorted(([] if edge == "angular" else [R * cb]) + ([z_s] if strip else [])
                   + ([z_s + R * cb] if strip and edge == "circular" else []))
    edges = [0.0, *kinks]
    zetas = [0.5 * (z0 + z1) for z0, z1 in itertools.pairwise(edges)] + [1.2 * edges[-1] if kinks else 1.0]
    for zeta in zetas:
        ref, _ = quad(force, 0.0, zeta, epsabs=0.0, epsrel=1e-12, limit=200, points=[k for k in kinks if k < zeta] or None)
        tol = 1e-11 if strip and edge == "circular" and law != "p_cr" and R > 100 else 1e-12
        assert abs(crushing_work_j(c, zeta) / ref - 1) < tol, (zeta, crushing_work_j(c, zeta) / ref - 1)


def test_popov_angular_strip_goes_past_where_an_eq91_strip_would_end_and_spends_the_energy():
    """Angular edge (eq 93) with the thickness strip: the strip's area k (h_l^2 - h_b^2) / sin b_n
    grows linearly in zeta once h_b > 0, so its work is unbounded and the floe is always stopped
    (eq 91's strip ends at h_b = R). The thin small floe of the strip tests (R 0.51 m, h 0.06 m,
    p 1 kPa) at 15 m/s (inside the API bounds) is stopped beyond h sin b_n + R cos b_n, where an
    eq 91 strip would be gone: int_0^zeta_m F = E (quad of the typed eq 93 strip, the strip start
    as a break point, 1e-8) and Fmax = F(zeta_m) (1e-9)."""
    from scipy.integrate import quad

    c = report_hull_case(100, 40, 75, 0.06, 0.51, 15, 1, thickness_cap=True, **_ANGULAR)
    pe = popov_estimate(c)
    b = c.normal_frame_angle_rad
    sb, cb = math.sin(b), math.cos(b)
    z_s = c.thickness_m * sb

    def force(z):
        return c.crushing_pressure_pa * (_eq93_area(z / cb, c.edge_angle_rad, c.approach_angle_rad, sb)
                                         - _eq93_area((z - z_s) / cb, c.edge_angle_rad, c.approach_angle_rad, sb))

    assert pe.penetration_m > z_s + c.floe_radius_m * cb
    w, _ = quad(force, 0.0, pe.penetration_m, epsabs=0.0, epsrel=1e-12, points=[z_s])
    assert abs(w / pe.energy_j - 1) < 1e-8
    assert abs(pe.fmax_n / force(pe.penetration_m) - 1) < 1e-9
