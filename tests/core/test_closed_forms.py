"""Exact closed forms checked exactly (issue 18).

Every reference value here is evaluated in the test from the report's equation, typed out with
plain ``math`` and the constants of the report's conventions (rho_w 1025 kg/m3, g 9.81 m/s2,
rho_ice 900 kg/m3), never through the helper under test. Tolerance 1e-9 relative unless a line
says otherwise: a planted change of 0.3 % in a coefficient, a wrong exponent or a wrong power
fails by orders of magnitude more than that. Where the report prints a number, it is checked at
the report's own tolerance as well.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from core.constants import BEAM_ROOTS, KNOT
from core.contact import (
    contact_area_one_side_m2,
    crushing_coefficient,
    crushing_force_n,
    crushing_g1,
    equivalent_stiffness_n_m,
    friction_factors,
    kappa_from_keq,
    keq_from_kappa,
    normal_factor,
    omega_heave_rad_s,
)
from core.headon.energy import c2_correction_factor, energy_fmax_n, normal_kinetic_energy_j
from core.headon.modes import uniform_mode_shape
from core.headon.one_line import in_validity_range, one_line_fmax_n
from core.headon.system import FloeParams, build_system, lambda_from_frequency, lambda_from_inertia
from tests.conftest import arctic

RHO_W, GRAV, RHO_I = 1025.0, 9.81, 900.0
REL = 1e-9  # closed forms: exact up to rounding


def rel_err(a, b) -> float:
    return abs(float(a) / float(b) - 1.0)


# --------------------------------------------------------------------------------------
# free-free beam roots (eqs 22-29): solved here by Newton on cos x cosh x = 1
# --------------------------------------------------------------------------------------
def _newton_root(x0: float) -> float:
    x = x0
    for _ in range(60):
        f = math.cos(x) * math.cosh(x) - 1.0
        df = -math.sin(x) * math.cosh(x) + math.cos(x) * math.sinh(x)
        x -= f / df
    return x


ROOTS = [_newton_root(x0) for x0 in (4.73, 7.85, 11.0, 14.14, 17.28)]


def test_beam_roots_are_the_free_free_roots_printed_in_the_report():
    """beta_n L = 4.730041, 7.853205, 10.995608 (report, eqs 22-29) to the 6 printed decimals; the
    constants equal an independent Newton solution of cos x cosh x = 1 to 1e-12."""
    assert [round(r, 6) for r in BEAM_ROOTS[:3]] == [4.730041, 7.853205, 10.995608]
    for mine, code in zip(ROOTS, BEAM_ROOTS):
        assert abs(mine - code) < 1e-12


# --------------------------------------------------------------------------------------
# eq 61: one-line rule formula
# --------------------------------------------------------------------------------------
def eq61_hand(kappa, beta_deg, mass_kg, awp, v):
    return 0.766 * kappa**0.4 * math.sin(math.radians(beta_deg)) ** 0.2 * math.sqrt(mass_kg * RHO_W * GRAV * awp) * v


@pytest.mark.parametrize(
    "kappa, beta_deg, mass_kg, awp, v",
    [(0.2, 30.0, 38030e3, 3900.0, 4 * KNOT), (1.0, 20.0, 38030e3, 3900.0, 2.0), (0.1, 40.0, 5.0e6, 900.0, 5.0),
     (3.0, 60.0, 1.0e8, 12000.0, 0.3)],
)
def test_eq61_rule_formula_equals_hand_evaluation(kappa, beta_deg, mass_kg, awp, v):
    """Report eq 61, F = 0.766 kappa^0.4 sin^0.2(beta) sqrt(M rho_w g Awp) v, at 1e-9."""
    got = one_line_fmax_n(kappa, math.radians(beta_deg), mass_kg, awp, v)
    assert rel_err(got, eq61_hand(kappa, beta_deg, mass_kg, awp, v)) < REL


def test_eq61_arctic_number_and_exponents():
    """M.V. ARCTIC at 4 kn, kappa 0.2: eq 61 gives 27.84 MN (hand value, 4 digits); doubling kappa
    multiplies it by 2^0.4 and doubling v by 2 exactly (1e-12)."""
    beta = math.radians(30.0)
    f = one_line_fmax_n(0.2, beta, 38030e3, 3900.0, 4 * KNOT)
    assert round(float(f) / 1e6, 2) == 27.84
    assert rel_err(one_line_fmax_n(0.4, beta, 38030e3, 3900.0, 4 * KNOT) / f, 2**0.4) < 1e-12
    assert rel_err(one_line_fmax_n(0.2, beta, 38030e3, 3900.0, 8 * KNOT) / f, 2.0) < 1e-12
    assert rel_err(one_line_fmax_n(0.2, math.radians(90.0), 38030e3, 3900.0, 4 * KNOT) / f, 0.5**-0.2) < 1e-12


@pytest.mark.parametrize(
    "kappa, beta_deg, infinite, linear, expected",
    [(0.1, 20.0, True, True, True), (1.0, 40.0, True, True, True), (0.5, 30.0, True, True, True),
     (0.0999, 30.0, True, True, False), (1.0001, 30.0, True, True, False),
     (0.5, 19.99, True, True, False), (0.5, 40.01, True, True, False),
     (0.5, 30.0, False, True, False), (0.5, 30.0, True, False, False)],
)
def test_eq61_validity_range_boundaries(kappa, beta_deg, infinite, linear, expected):
    """Report section 3.5: eq 61 holds for 20 <= beta <= 40 deg, 0.1 <= kappa <= 1, infinite ice,
    C2 = 0.5 (boundaries included)."""
    got = in_validity_range(kappa, math.radians(beta_deg), infinite_ice=infinite, linear_crushing=linear)
    assert bool(got) is expected


# --------------------------------------------------------------------------------------
# eqs 7-13, 38, 52-53: contact
# --------------------------------------------------------------------------------------
ANGLES = [(30.0, 30.0), (20.0, 45.0), (60.0, 15.0), (10.0, 70.0)]  # (alpha, beta) deg


@pytest.mark.parametrize("alpha_deg, beta_deg", ANGLES)
def test_contact_geometry_eqs_7_9_11_13(alpha_deg, beta_deg):
    """Eq 7: N = sqrt(tan^2 a + sin^2 b), A = u^2 N / (2 sin^2 b cos b); eq 11: G1 =
    sqrt(2) tan a / (sin b sqrt(cos b) sqrt(N)); eq 13: G_mu1 = cos b - mu sin b, G_mu2 = sin b +
    mu cos b; eq 9 with p = C1 A^-0.5 equals eq 11's C1 G1 u (two routes, 1e-9)."""
    a, b = math.radians(alpha_deg), math.radians(beta_deg)
    n = math.sqrt(math.tan(a) ** 2 + math.sin(b) ** 2)
    u, c1, mu = 0.37, 2.5e6, 0.15
    area = u * u * n / (2 * math.sin(b) ** 2 * math.cos(b))
    g1 = math.sqrt(2) * math.tan(a) / (math.sin(b) * math.sqrt(math.cos(b)) * math.sqrt(n))
    assert rel_err(normal_factor(a, b), n) < REL
    assert rel_err(contact_area_one_side_m2(u, a, b), area) < REL
    assert rel_err(crushing_g1(a, b), g1) < REL
    gm1, gm2 = friction_factors(b, mu)
    assert rel_err(gm1, math.cos(b) - mu * math.sin(b)) < REL
    assert rel_err(gm2, math.sin(b) + mu * math.cos(b)) < REL
    fn_eq9 = c1 * area**-0.5 * area * 2 * math.tan(a) / n
    assert rel_err(fn_eq9, c1 * g1 * u) < REL  # the two printed forms agree: the test's own check
    assert rel_err(crushing_force_n(u, c1, 0.5, a, b), fn_eq9) < REL
    for c2 in (0.0, 0.2, 0.7):
        assert rel_err(crushing_force_n(u, c1, c2, a, b), c1 * area ** (-c2) * area * 2 * math.tan(a) / n) < REL
    assert float(crushing_force_n(-0.1, c1, 0.3, a, b)) == 0.0


def test_series_stiffness_kappa_and_omega_eqs_5_38_52_53():
    """Eqs 5/38: 1/keq = 1/(C1 G1) + 1/k_ice; eq 52: kappa = keq/(rho_w g Awp); eq 53: Omega =
    sqrt(rho_w g Awp / M). Table 2: Omega = 1.015 1/s (0.1 %)."""
    a = b = math.radians(30.0)
    n = math.sqrt(math.tan(a) ** 2 + math.sin(b) ** 2)
    g1 = math.sqrt(2) * math.tan(a) / (math.sin(b) * math.sqrt(math.cos(b)) * math.sqrt(n))
    keq = 1.0 / (1.0 / (3e6 * g1) + 1.0 / 20e9)
    assert rel_err(equivalent_stiffness_n_m(3e6, a, b, 20e9), keq) < REL
    assert rel_err(kappa_from_keq(8e6, 3900.0), 8e6 / (RHO_W * GRAV * 3900.0)) < REL
    assert rel_err(keq_from_kappa(0.2, 3900.0), 0.2 * RHO_W * GRAV * 3900.0) < REL
    om = math.sqrt(RHO_W * GRAV * 3900.0 / 38030e3)
    assert rel_err(omega_heave_rad_s(38030e3, 3900.0), om) < REL
    assert abs(om / 1.015 - 1) < 1e-3


# --------------------------------------------------------------------------------------
# eqs 65-70: energy method and C2 correction
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("c2", [0.0, 0.2, 0.5, 0.7])
def test_energy_method_eqs_65_to_69_equal_hand_evaluation(c2):
    """Eq 65: a = C1 (2 tan a/N) (N/(2 sin^2 b cos b))^(1-C2); eq 66: T_n = 1/2 M (1+dx) (v sin b)^2;
    eq 68: u_max = ((3-2C2) T_n / a)^(1/(3-2C2)); eq 69: F_max = a u_max^(2-2C2). 1e-9. The work
    int_0^u_max a u^(2-2C2) du equals T_n (scipy quad, 1e-9): the exponent of eq 68 is the one that
    spends the kinetic energy."""
    alpha, beta = math.radians(30.0), math.radians(30.0)
    M, dx, v, c1 = 38030e3, 0.05, 6 * KNOT, 3e6
    n = math.sqrt(math.tan(alpha) ** 2 + math.sin(beta) ** 2)
    a = c1 * (2 * math.tan(alpha) / n) * (n / (2 * math.sin(beta) ** 2 * math.cos(beta))) ** (1 - c2)
    t_n = 0.5 * M * (1 + dx) * (v * math.sin(beta)) ** 2
    e = 3 - 2 * c2
    u_max = (e * t_n / a) ** (1 / e)
    f_max = a * u_max ** (2 - 2 * c2)
    assert rel_err(crushing_coefficient(c1, c2, alpha, beta), a) < REL
    assert rel_err(normal_kinetic_energy_j(M, dx, v, beta), t_n) < REL
    assert rel_err(energy_fmax_n(c1, c2, alpha, beta, t_n), f_max) < REL
    work, _ = quad(lambda u: float(crushing_force_n(u, c1, c2, alpha, beta)), 0.0, u_max, epsabs=0, epsrel=1e-13)
    assert rel_err(work, t_n) < 1e-9


def test_c2_correction_eq70_equals_hand_ratio_and_is_one_at_c2_half():
    """Eq 70: r(C2) = F_max(C2)/F_max(0.5) at the same C1 and T_n (hand, 1e-9); r(0.5) = 1 exactly;
    F_max ~ T_n^((2-2C2)/(3-2C2)), so r(0, 4 T_n)/r(0, T_n) = 4^(2/3 - 1/2) (the growth with T_n)."""
    alpha = beta = math.radians(30.0)
    t_n = normal_kinetic_energy_j(38030e3, 0.05, 4 * KNOT, beta)

    def fmax(c2, tn):
        n = math.sqrt(math.tan(alpha) ** 2 + math.sin(beta) ** 2)
        a = 3e6 * (2 * math.tan(alpha) / n) * (n / (2 * math.sin(beta) ** 2 * math.cos(beta))) ** (1 - c2)
        e = 3 - 2 * c2
        return a * ((e * tn / a) ** (1 / e)) ** (2 - 2 * c2)

    for c2 in (0.0, 0.25, 0.6):
        assert rel_err(c2_correction_factor(3e6, c2, alpha, beta, t_n), fmax(c2, t_n) / fmax(0.5, t_n)) < REL
    assert float(c2_correction_factor(3e6, 0.5, alpha, beta, t_n)) == pytest.approx(1.0, abs=1e-15)
    # F_max ~ T_n^((2-2C2)/(3-2C2)): 2/3 for C2 = 0, 1/2 for C2 = 0.5
    ratio = c2_correction_factor(3e6, 0.0, alpha, beta, 4 * t_n) / c2_correction_factor(3e6, 0.0, alpha, beta, t_n)
    assert rel_err(ratio, 4 ** (2 / 3 - 1 / 2)) < REL


# --------------------------------------------------------------------------------------
# eq 29: lambda from EI and from f1
# --------------------------------------------------------------------------------------
def test_lambda_from_ei_equals_eq29_and_the_beam_frequency():
    """Eq 29: lambda = (beta_1 L)^4 EI / ((1+dz) rho_w g Awp L^3) (hand, 1e-9). Independently, the
    first free-free frequency of a uniform Euler-Bernoulli beam of mass per length M(1+dz)/L is
    omega_1^2 = (beta_1 L)^4 EI / (M (1+dz) L^3): with that lambda the builder's first bending pole
    equals it (1e-9). A wrong power of (beta_1 L) is off by a factor 4.73^k."""
    L, M, awp, dz, E, I = 196.6, 38030e3, 3900.0, 0.85, 2.07e11, 70.0
    lam_hand = ROOTS[0] ** 4 * E * I / ((1 + dz) * RHO_W * GRAV * awp * L**3)
    lam = lambda_from_inertia(I, E, L, awp, dz)
    assert rel_err(lam, lam_hand) < REL
    sys = build_system(arctic(hull_stiffness_lambda=float(lam), bending_modes=1))
    omega1_sq_beam = ROOTS[0] ** 4 * E * I / (M * (1 + dz) * L**3)
    assert rel_err(sys.omega2[0, sys.index("mode1")], omega1_sq_beam) < REL


def test_lambda_from_f1_round_trips_to_the_uncoupled_first_mode_frequency():
    """docs/theory.md's f1 = sqrt(lambda) Omega / (2 pi): lambda from f1 = 0.93 Hz (Table 1) is
    (2 pi 0.93 / Omega)^2 (hand, 1e-9), and the builder's first pole is then (2 pi f1)^2 (1e-9);
    Table 2's lambda = 25 gives f1 = 0.81 Hz (2 printed digits)."""
    om = math.sqrt(RHO_W * GRAV * 3900.0 / 38030e3)
    lam = lambda_from_frequency(0.93, 38030e3, 3900.0)
    assert rel_err(lam, (2 * math.pi * 0.93 / om) ** 2) < REL
    sys = build_system(arctic(hull_stiffness_lambda=float(lam), bending_modes=1))
    assert rel_err(sys.omega2[0, sys.index("mode1")], (2 * math.pi * 0.93) ** 2) < REL
    assert round(math.sqrt(25.0) * om / (2 * math.pi), 2) == 0.81


# --------------------------------------------------------------------------------------
# uniform-beam modes (eqs 22-28)
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("mode", [1, 2, 3])
def test_uniform_mode_shapes_eqs_22_28(mode):
    """W_n = cos(bx) + cosh(bx) - s_n (sin(bx) + sinh(bx)), s_n = (cosh bL - cos bL)/(sinh bL - sin bL):
    hand evaluation at 1e-9; |W_n| = 2 at both ends (bow sign (-1)^(n+1)); unit mean square and
    orthogonal to rigid heave and pitch (quad, 1e-9)."""
    bl = ROOTS[mode - 1]
    s_n = (math.cosh(bl) - math.cos(bl)) / (math.sinh(bl) - math.sin(bl))

    def w(x):
        return math.cos(bl * x) + math.cosh(bl * x) - s_n * (math.sin(bl * x) + math.sinh(bl * x))

    for x in (0.0, 0.13, 0.5, 0.77, 1.0):
        assert abs(float(uniform_mode_shape(x, mode)) - w(x)) < 1e-9 * 2
    assert abs(w(0.0) - 2.0) < 1e-9 and abs(w(1.0) - 2.0 * (-1) ** (mode + 1)) < 1e-9
    opts = dict(epsabs=1e-13, epsrel=1e-13, limit=200)
    assert abs(quad(lambda x: float(uniform_mode_shape(x, mode)) ** 2, 0, 1, **opts)[0] - 1.0) < 1e-9
    assert abs(quad(lambda x: float(uniform_mode_shape(x, mode)), 0, 1, **opts)[0]) < 1e-9
    assert abs(quad(lambda x: float(uniform_mode_shape(x, mode)) * (x - 0.5), 0, 1, **opts)[0]) < 1e-9


# --------------------------------------------------------------------------------------
# build_system against the report's equations (eqs 12, 16, 29, 31-37, 39, 55)
# --------------------------------------------------------------------------------------
def _ship_terms(L=196.6, M=38030e3, awp=3900.0, beta_deg=30.0, keq=8e6, v=4 * KNOT, mu=0.1, dx=0.05, dz=0.85,
                r_th=0.83, r_a2=0.95, lam=25.0):
    b = math.radians(beta_deg)
    g1, g2 = math.cos(b) - mu * math.sin(b), math.sin(b) + mu * math.cos(b)
    m_z = M * (1 + dz)
    i_th = m_z * (r_th * L) ** 2 / 12  # eq 16
    a2 = (1 / 3) * (r_a2 * L / 2) ** 2 * awp  # eq 55
    Om2 = RHO_W * GRAV * awp / M  # eq 53
    w_nc = 2 / math.sqrt(m_z)
    return dict(
        b=b, g1=g1, g2=g2, m_z=m_z, i_th=i_th, a2=a2, Om2=Om2, w_nc=w_nc, keq=keq, v=v, dx=dx, dz=dz, M=M, L=L, lam=lam,
        heave=(RHO_W * GRAV * awp / m_z, keq * g1 * math.cos(b) / m_z, g1 / m_z),  # (omega^2, C, gain)
        pitch=(RHO_W * GRAV * a2 / i_th, keq * g1 * math.cos(b) * (L / 2) ** 2 / i_th, g1 * (L / 2) / i_th),
        c_x=keq * g2 * math.sin(b) / (M * (1 + dx)),
    )


@pytest.mark.parametrize("over", [{}, dict(mu=0.0, beta_deg=45.0, r_th=1.2, r_a2=0.8, dz=0.5, dx=0.1, lam=60.0)])
def test_build_system_ship_coefficients_equal_the_report_equations(over):
    """Heave (eq 16): omega_z^2 = rho_w g Awp/(M(1+dz)), C_z = keq G_mu1 cos b/(M(1+dz)); pitch (eqs 16,
    55): omega_th^2 = rho_w g A2 / I_th with A2 = (1/3)(R_A2 L/2)^2 Awp, I_th = M(1+dz)(R_th L)^2/12,
    C_th = keq G_mu1 cos b (L/2)^2 / I_th; modes (eqs 22-29): omega_n^2 = lambda Omega^2 (b_n/b_1)^4,
    C_n = keq G_mu1 cos b w_nc^2, w_nc = +-2/sqrt(M(1+dz)); surge (eq 12): C_x = keq G_mu2 sin b /(M(1+dx));
    eq 39: force scale keq v sin b. All at 1e-9, from the printed forms (not the code's simplified ones)."""
    h = _ship_terms(**over)
    keys = dict(L="length_m", M="mass_kg", awp="waterplane_area_m2", keq="keq_n_m", v="speed_m_s", mu="friction",
                dx="added_mass_surge", dz="added_mass_heave", r_th="pitch_gyradius", r_a2="waterplane_gyradius",
                lam="hull_stiffness_lambda")
    kw = {keys[k]: val for k, val in over.items() if k in keys}
    if "beta_deg" in over:
        kw["stem_angle_rad"] = math.radians(over["beta_deg"])
    s = build_system(arctic(bending_modes=3, **kw))
    assert s.labels == ("heave", "pitch", "mode1", "mode2", "mode3")
    for k, label in ((0, "heave"), (1, "pitch")):
        om2, c, gain = h[label]
        assert rel_err(s.omega2[0, k], om2) < REL, label
        assert rel_err(s.c[0, k], c) < REL, label
        assert rel_err(s.gain[0, k], gain) < REL, label
    for n in (1, 2, 3):
        k = 1 + n
        assert rel_err(s.omega2[0, k], h["lam"] * h["Om2"] * (ROOTS[n - 1] / ROOTS[0]) ** 4) < REL
        assert rel_err(s.c[0, k], h["keq"] * h["g1"] * math.cos(h["b"]) * h["w_nc"] ** 2) < REL
        assert rel_err(s.mode_bow_value[0, n - 1], (-1) ** (n + 1) * h["w_nc"]) < REL
        assert rel_err(s.gain[0, k], (-1) ** (n + 1) * h["w_nc"] * h["g1"]) < REL
    assert rel_err(s.c_x[0], h["c_x"]) < REL and float(s.c_ix[0]) == 0.0 and rel_err(s.c_free[0], h["c_x"]) < REL
    assert rel_err(s.force_scale[0], h["keq"] * h["v"] * math.sin(h["b"])) < REL
    assert rel_err(s.surge_gain[0], h["g2"] / (h["M"] * (1 + h["dx"]))) < REL
    assert rel_err(s.omega_rad_s[0], math.sqrt(h["Om2"])) < REL
    assert rel_err(s.g_mu1[0], h["g1"]) < REL and rel_err(s.g_mu2[0], h["g2"]) < REL


def test_c_n_equals_the_printed_4_kappa_form():
    """C_n = 4 kappa Omega^2 G_mu1 cos b / (1 + dz) (docs/theory.md's restatement of eq 51) for every mode."""
    s = build_system(arctic(bending_modes=2, kappa=0.37))
    g1 = math.cos(math.radians(30)) - 0.1 * math.sin(math.radians(30))
    want = 4 * 0.37 * RHO_W * GRAV * 3900.0 / 38030e3 * g1 * math.cos(math.radians(30)) / 1.85
    assert rel_err(s.c[0, 2], want) < REL and rel_err(s.c[0, 3], want) < REL


@pytest.mark.parametrize("sign", [1.0, -1.0])
@pytest.mark.parametrize("d, h, own_added_mass", [(150.0, 5.0, False), (40.0, 2.0, True)])
def test_build_system_floe_terms_eqs_31_to_37(d, h, own_added_mass, sign):
    """Round floe (eqs 31-37): m_ix = (1+dx) pi rho_i H D^2/4, m_iz = (1+dz) pi rho_i H D^2/4,
    C_ix = keq G_mu2 sin b / m_ix (eq 31), the floe pole omega_i^2 = rho_w g / ((1+dz) rho_i H)
    (eq 37, its printed form), C_iz = keq G_i cos b / m_iz with G_i = 5 G_mu1 +- 4 (H/D) G_mu2
    (eq 35, printed '+'; eq 32's '-' via ice_sign). 1e-9."""
    dx_i, dz_i = (0.2, 1.1) if own_added_mass else (0.05, 0.85)
    floe = FloeParams(diameter_m=d, thickness_m=h, ice_sign=sign,
                      added_mass_surge=dx_i if own_added_mass else None, added_mass_heave=dz_i if own_added_mass else None)
    s = build_system(arctic(floe=floe, bending_modes=0, hull_stiffness_lambda=None))
    t = _ship_terms()
    disc = math.pi * RHO_I * h * d**2 / 4
    m_ix, m_iz = (1 + dx_i) * disc, (1 + dz_i) * disc
    g_i = 5 * t["g1"] + sign * 4 * (h / d) * t["g2"]
    k = s.index("floe")
    assert rel_err(s.omega2[0, k], RHO_W * GRAV / ((1 + dz_i) * RHO_I * h)) < REL
    assert rel_err(s.c[0, k], t["keq"] * g_i * math.cos(t["b"]) / m_iz) < REL
    assert rel_err(s.gain[0, k], g_i / m_iz) < REL
    assert rel_err(s.c_ix[0], t["keq"] * t["g2"] * math.sin(t["b"]) / m_ix) < REL
    assert rel_err(s.floe_surge_gain[0], t["g2"] / m_ix) < REL
    assert rel_err(s.c_free[0], t["c_x"] + t["keq"] * t["g2"] * math.sin(t["b"]) / m_ix) < REL
