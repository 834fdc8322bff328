"""build_system (core/headon/system.py) against the report's equations, directly and fast (issue 18).

tests/core/test_closed_forms.py checks the ship and floe coefficients of eqs 12, 16, 29, 31-37, 39
for single cases. This file covers what the closed forms leave open, each from the report's
equations written here (or an invariant the model really has), never from the code's output:

- the mass-consistent mode path (docs/theory.md §3): the bow value and gain of mode n are the
  given shape's bow value over sqrt(M (1 + dz)), eq 30's C_n = keq G_mu1 cos b w_nc^2;
- batches: every field broadcasts, case i of a batch equals the single case i (eqs 12-39 are
  per-case algebra);
- the refusals: each names its input field, and the limits are the stated ones (0..5 modes,
  kappa <= 100, G_mu1 > 0, floe D, H > 0, G_i > 0, a physical system).

Tolerance 1e-9 relative (closed forms, exact up to rounding) unless a line says otherwise.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from core.errors import PhysicalInputError
from core.headon.modes import consistent_mode_shapes, uniform_mode_shape
from core.headon.system import MAX_KAPPA, FloeParams, build_system, mode_shape
from tests.conftest import arctic

RHO_W, GRAV, RHO_I = 1025.0, 9.81, 900.0
REL = 1e-9


def rel_err(a, b) -> float:
    return abs(float(a) / float(b) - 1.0)


def _consistent(n_modes: int, r_th: float = 1.1, n_grid: int = 41):
    x = np.linspace(0.0, 1.0, n_grid)
    u = 2 * x - 1
    shape = 1.0 + 2.5 * (r_th**2 - 1) * 0.5 * (3 * u**2 - 1)
    return x, shape


@pytest.mark.parametrize("n_modes", [1, 3])
def test_consistent_mode_bow_values_are_the_shapes_bow_values_over_sqrt_modal_mass(n_modes):
    """docs/theory.md §3, eqs 29-30: with a mass shape the modes are the given shapes w_n (unit modal
    mass); their bow value is w_n(L) / sqrt(M (1+dz)), gain_n = w_nc G_mu1, C_n = keq G_mu1 cos b w_nc^2.
    The poles stay eq 29's lambda Omega^2 (b_n/b_1)^4. The system echoes the shapes and their grid."""
    x, shape = _consistent(n_modes)
    p = arctic(bending_modes=n_modes, mode_mass_shape=shape, mode_grid=x)
    s = build_system(p)
    w = consistent_mode_shapes(x, shape, n_modes)[0]  # (modes, G)
    m_z = p.mass_kg * (1 + p.added_mass_heave)
    b = p.stem_angle_rad
    g1 = math.cos(b) - p.friction * math.sin(b)
    om2 = RHO_W * GRAV * p.waterplane_area_m2 / p.mass_kg
    assert s.mode_shapes.shape == (1, n_modes, x.size)
    assert np.array_equal(s.mode_grid, x) and np.array_equal(s.mode_shapes[0], w)
    for n in range(1, n_modes + 1):
        k = s.index(f"mode{n}")
        w_nc = w[n - 1, -1] / math.sqrt(m_z)
        # the consistent bow values differ from the uniform beam's +-2 (else this check had no teeth)
        assert abs(abs(w[n - 1, -1]) - 2.0) > 1e-3
        assert rel_err(s.mode_bow_value[0, n - 1], w_nc) < REL
        assert rel_err(s.gain[0, k], w_nc * g1) < REL
        assert rel_err(s.c[0, k], p.keq_n_m * g1 * math.cos(b) * w_nc**2) < REL
        lam = p.hull_stiffness_lambda
        assert rel_err(s.omega2[0, k], lam * om2 * _pole_ratio(n)) < REL


def _pole_ratio(n: int) -> float:
    """(b_n / b_1)^4 from the free-free roots solved here (cos x cosh x = 1, Newton)."""
    def root(x0):
        x = x0
        for _ in range(60):
            x -= (math.cos(x) * math.cosh(x) - 1) / (-math.sin(x) * math.cosh(x) + math.cos(x) * math.sinh(x))
        return x
    return (root((4.73, 7.85, 11.0, 14.14, 17.28)[n - 1]) / root(4.73)) ** 4


def test_uniform_modes_leave_no_shapes_on_the_system():
    """Without a mass shape the report's uniform-beam modes are used: no shapes or grid are carried."""
    s = build_system(arctic(bending_modes=2))
    assert s.mode_shapes is None and s.mode_grid is None
    assert s.mode_bow_value.shape == (1, 2)


def test_mode_shape_is_the_uniform_free_free_beam_mode_eqs_22_27():
    """mode_shape(x, n) is W_n of eqs 22-27 (the same function as core.headon.modes'), |W_n(0)| = 2."""
    for n in (1, 2, 3):
        for x in (0.0, 0.3, 1.0):
            assert float(mode_shape(x, n)) == float(uniform_mode_shape(x, n))
        assert abs(float(mode_shape(0.0, n)) - 2.0) < 1e-9


def test_rigid_hull_has_heave_and_pitch_only():
    """bending_modes = 0: two oscillators (eq 16), no bow mode values, lambda ignored (None, or an array
    of another length that would otherwise broadcast the batch); infinite ice: no floe, C_ix = 0 and the
    floe surge gain is 0 for every case."""
    s = build_system(arctic(bending_modes=0, hull_stiffness_lambda=None))
    assert s.labels == ("heave", "pitch") and s.omega2.shape == (1, 2) and s.mode_bow_value.shape == (1, 0)
    assert s.n_cases == 1 and s.index("pitch") == 1
    assert s.floe_surge_gain.shape == (1,) and s.floe_surge_gain[0] == 0.0 and s.c_ix[0] == 0.0
    s3 = build_system(arctic(bending_modes=0, hull_stiffness_lambda=np.array([5.0, 25.0, 60.0])))
    assert s3.n_cases == 1 and s3.omega2.shape == (1, 2)


def test_batch_case_i_equals_single_case_i():
    """Eqs 12-39 are per-case algebra: a batch over keq, speed, friction, beta, dz, R_th and a floe
    thickness gives, for every case, the single-case system bit for bit up to 1e-12."""
    keq = np.array([4e6, 8e6, 1.6e7])
    v = np.array([1.0, 2.0, 3.0])
    mu = np.array([0.0, 0.1, 0.2])
    beta = np.radians([20.0, 30.0, 45.0])
    dz = np.array([0.5, 0.85, 1.0])
    r_th = np.array([0.8, 0.83, 1.1])
    h = np.array([2.0, 5.0, 8.0])
    batch = build_system(arctic(keq_n_m=keq, speed_m_s=v, friction=mu, stem_angle_rad=beta, added_mass_heave=dz,
                                pitch_gyradius=r_th, bending_modes=2,
                                floe=FloeParams(diameter_m=100.0, thickness_m=h)))
    assert batch.n_cases == 3
    for i in range(3):
        one = build_system(arctic(keq_n_m=keq[i], speed_m_s=v[i], friction=mu[i], stem_angle_rad=beta[i],
                                  added_mass_heave=dz[i], pitch_gyradius=r_th[i], bending_modes=2,
                                  floe=FloeParams(diameter_m=100.0, thickness_m=h[i])))
        for name in ("omega2", "c", "gain", "c_free", "c_x", "c_ix", "force_scale", "keq_n_m", "g_mu1", "g_mu2",
                     "omega_rad_s", "kappa", "surge_gain", "floe_surge_gain", "mode_bow_value"):
            np.testing.assert_allclose(getattr(batch, name)[i], getattr(one, name)[0], rtol=1e-12, err_msg=name)


def test_kappa_is_keq_over_the_heave_stiffness_eq52():
    """kappa = keq / (rho_w g Awp) (eq 52)."""
    s = build_system(arctic(keq_n_m=1.234e7))
    assert rel_err(s.kappa[0], 1.234e7 / (RHO_W * GRAV * 3900.0)) < REL


@pytest.mark.parametrize("modes", [-1, 6])
def test_bending_modes_outside_0_to_5_refused_with_its_field(modes):
    with pytest.raises(PhysicalInputError) as e:
        build_system(arctic(bending_modes=modes))
    assert e.value.field == "ship.bending_modes"


def test_five_bending_modes_accepted():
    """The upper limit is inclusive: 5 modes (the 5 tabulated free-free roots)."""
    s = build_system(arctic(bending_modes=5))
    assert s.labels[-1] == "mode5" and s.omega2.shape == (1, 7)


def test_bending_modes_without_hull_stiffness_refused():
    with pytest.raises(PhysicalInputError) as e:
        build_system(arctic(bending_modes=1, hull_stiffness_lambda=None))
    assert e.value.field == "ship.hull_stiffness_lambda"


def test_kappa_above_100_refused_and_100_accepted():
    """eq 52's kappa is accepted up to MAX_KAPPA = 100 inclusive; 1 % more is refused (field "ice")."""
    assert MAX_KAPPA == 100.0
    k100 = 100.0 * RHO_W * GRAV * 3900.0
    assert build_system(arctic(keq_n_m=k100)).kappa[0] == pytest.approx(100.0, rel=1e-12)
    with pytest.raises(PhysicalInputError) as e:
        build_system(arctic(keq_n_m=np.array([8e6, 1.01 * k100])))
    assert e.value.field == "ice"


def test_friction_that_makes_g_mu1_exactly_zero_refused_eq13():
    """The limit G_mu1 > 0 is strict: a vertical stem (beta = pi/2) with mu = cos(b)/sin(b) gives
    G_mu1 = cos b - mu sin b = 0.0 exactly in floating point, refused."""
    b = np.pi / 2
    mu = np.cos(b) / np.sin(b)
    assert np.cos(b) - mu * np.sin(b) == 0.0
    with pytest.raises(PhysicalInputError) as e:
        build_system(arctic(stem_angle_rad=b, friction=mu))
    assert e.value.field == "ice.friction"


def test_friction_that_stops_the_ride_up_refused_eq13():
    """G_mu1 = cos b - mu sin b must be > 0 (eq 13): at beta 30 deg, mu = cot(30 deg) + 1e-6 is refused
    (and only one case of a batch needs to fail); mu just below cot b is accepted."""
    cot = 1.0 / math.tan(math.radians(30.0))
    build_system(arctic(friction=cot - 1e-3))
    with pytest.raises(PhysicalInputError) as e:
        build_system(arctic(friction=np.array([0.1, cot + 1e-6])))
    assert e.value.field == "ice.friction"


def test_small_thin_floe_accepted():
    """Positive D and H are the only size limits (eqs 31-37): a 0.9 m floe 0.5 m thick is a valid case."""
    s = build_system(arctic(floe=FloeParams(diameter_m=0.9, thickness_m=0.5)))
    assert rel_err(s.omega2[0, s.index("floe")], RHO_W * GRAV / (1.85 * RHO_I * 0.5)) < REL


@pytest.mark.parametrize("d, h", [(0.0, 5.0), (100.0, 0.0), (-1.0, 5.0), (100.0, -1.0)])
def test_floe_without_size_refused(d, h):
    with pytest.raises(PhysicalInputError) as e:
        build_system(arctic(floe=FloeParams(diameter_m=d, thickness_m=h)))
    assert e.value.field == "ice.floe"


def test_floe_edge_factor_not_positive_refused_eq35():
    """G_i = 5 G_mu1 - 4 (H/D) G_mu2 with eq 32's sign turns negative for a thick small floe:
    H/D = 2 at beta 30 deg gives 5*0.816 - 8*0.587 < 0, refused; the printed '+' sign is accepted."""
    build_system(arctic(floe=FloeParams(diameter_m=5.0, thickness_m=10.0, ice_sign=1.0)))
    # H/D = 1.5: G_i = 5*0.816 - 6*0.587 = 0.56, small but positive: accepted, C_iz = keq G_i cos b / m_iz
    s = build_system(arctic(floe=FloeParams(diameter_m=4.0, thickness_m=6.0, ice_sign=-1.0)))
    b = math.radians(30)
    g_i = 5 * (math.cos(b) - 0.1 * math.sin(b)) - 6 * (math.sin(b) + 0.1 * math.cos(b))
    assert 0 < g_i < 1
    assert rel_err(s.gain[0, s.index("floe")], g_i / (1.85 * math.pi * RHO_I * 6.0 * 4.0**2 / 4)) < REL
    with pytest.raises(PhysicalInputError) as e:
        build_system(arctic(floe=FloeParams(diameter_m=5.0, thickness_m=10.0, ice_sign=-1.0)))
    assert e.value.field == "ice.floe"


@pytest.mark.parametrize("over", [dict(mass_kg=-38030e3), dict(added_mass_heave=float("nan")),
                                  dict(waterplane_area_m2=-3900.0), dict(keq_n_m=-8e6),
                                  dict(hull_stiffness_lambda=0.0, bending_modes=2)])
@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_non_physical_oscillator_system_refused(over):
    """A negative mass or waterplane area (negative poles), a negative ice stiffness (negative C_k), a
    hull of zero stiffness (a zero bending pole, eq 29) or a NaN coefficient is refused (field "ship")."""
    with pytest.raises(PhysicalInputError) as e:
        build_system(arctic(**over))
    assert e.value.field == "ship"


def test_floe_uses_the_ships_added_masses_when_its_own_are_none():
    """FloeParams' added masses default to the ship's dx, dz (eqs 31, 37): m_ix = (1+dx) pi rho_i H D^2/4."""
    s = build_system(arctic(added_mass_surge=0.3, added_mass_heave=0.6,
                            floe=FloeParams(diameter_m=80.0, thickness_m=3.0, density_kg_m3=920.0)))
    disc = math.pi * 920.0 * 3.0 * 80.0**2 / 4
    g2 = math.sin(math.radians(30)) + 0.1 * math.cos(math.radians(30))
    assert rel_err(s.floe_surge_gain[0], g2 / (1.3 * disc)) < REL
    assert rel_err(s.omega2[0, s.index("floe")], RHO_W * GRAV * math.pi * 80.0**2 / 4 / (1.6 * disc)) < REL
