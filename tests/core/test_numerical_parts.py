"""docs/theory.md §6, the parts of the numerical 2D ram one at a time (fast: no time integration).

contact (the split a u^n + k u = k delta, eqs 5, 38, 65), law (eqs 38, 64-66, 70), dof (the table of
docs/theory.md §6), limits (step, time cap) and history (eqs 13, 30). Every expected value is written
out from the equation in the test; each test states its tolerance. M.V. ARCTIC from tests.conftest.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from core.constants import RHO_W, G
from core.errors import PhysicalInputError
from core.headon.numerical.contact import (
    crushed_depth_m,
    irreversible_force_n,
    load_force_n,
    load_force_scalar_n,
    load_force_warm_n,
)
from core.headon.numerical.dof import Dof, bounce_period_s, build_dof, fastest_period_s
from core.headon.numerical.history import cos_stem, history_dict
from core.headon.numerical.law import PressureLaw, analytical_reference, law_arrays
from core.headon.numerical.limits import (
    CRUSHING_MODES,
    DEFAULT_STEPS_PER_PERIOD,
    DEFAULT_TIME_MULTIPLE,
    MAX_TIME_CAP_S,
    MIN_STEPS_PER_PERIOD,
    check_crushing,
    check_dt,
    time_cap,
)
from core.headon.system import FloeParams
from tests.conftest import arctic

RIGID = dict(bending_modes=0, hull_stiffness_lambda=None)
K_ICE = 20.0e9


def _psi_residual(f, d, a, n, k):
    """Relative residual of the split F + k (F/a)^(1/n) = k delta (eq 5 with eq 65)."""
    return abs(f + k * (f / a) ** (1.0 / n) - k * d) / (k * d)


# ---------------------------------------------------------------- contact (eqs 5, 38, 65)

SPLIT_CASES = [(a, n, d) for a in (3.0e6, 4.0e8) for n in (0.2, 0.6, 1.0, 1.4, 1.9, 2.0)
               for d in (1e-8, 1e-4, 1e-2, 0.5, 4.0)]


def test_load_force_solves_the_series_split_to_rounding():
    """a u^n + k u = k delta (eq 5, eq 65), F = a u^n: the vectorised, warm-started and scalar solvers
    all satisfy it to 1e-13 relative, for soft and stiff crushing and 9 decades of delta."""
    a, n, d = (np.array(x) for x in zip(*SPLIT_CASES))
    f = load_force_n(d, a, n, K_ICE)
    fw, e = load_force_warm_n(d, a, n, np.full(d.shape, K_ICE), np.zeros(d.shape))
    for i in range(d.size):
        fs = load_force_scalar_n(float(d[i]), float(a[i]), float(n[i]), K_ICE)
        for val in (f[i], fw[i], fs):
            assert _psi_residual(val, d[i], a[i], n[i], K_ICE) < 1e-13, (SPLIT_CASES[i], val)
            assert 0.0 < val <= min(K_ICE * d[i], a[i] * d[i] ** n[i])
    np.testing.assert_allclose(e, fw / K_ICE, rtol=1e-15)  # second output: the elastic part F / k_ice


def test_load_force_closed_forms_n1_eq38_and_n2():
    """n = 1: F = keq delta, 1/keq = 1/a + 1/k (eq 38), 1e-13; n = 2: F = a u^2 with u the positive root of
    a u^2 + k u - k delta = 0, taken here by the textbook formula in extended precision (1e-13), every solver."""
    from decimal import Decimal, getcontext

    getcontext().prec = 40
    a, k = 3.0e7, 2.0e9
    for d in (1e-5, 0.01, 0.3):
        f1 = d / (1.0 / a + 1.0 / k)
        A, K, D = Decimal(a), Decimal(k), Decimal(d)
        u2 = (-K + (K * K + 4 * A * K * D).sqrt()) / (2 * A)
        for n, ref in ((1.0, f1), (2.0, float(A * u2 * u2))):
            assert float(load_force_n(d, a, n, k)) == pytest.approx(ref, rel=1e-13)
            assert load_force_scalar_n(d, a, n, k) == pytest.approx(ref, rel=1e-13)
            fw, e = load_force_warm_n(np.array([d]), np.array([a]), np.array([n]), np.array([k]), np.array([0.0]))
            assert float(fw[0]) == pytest.approx(ref, rel=1e-13)
            assert float(e[0]) == pytest.approx(ref / k, rel=1e-13)


def test_load_force_is_zero_without_indentation():
    """delta <= 0: no contact force (every solver, every exponent)."""
    for n in (1.0, 2.0, 1.4):
        for d in (0.0, -1e-3, -2.0):
            assert float(load_force_n(d, 3e6, n, K_ICE)) == 0.0
            assert load_force_scalar_n(d, 3e6, n, K_ICE) == 0.0
            f, e = load_force_warm_n(np.array([d]), np.array([3e6]), np.array([n]), np.array([K_ICE]), np.array([1e-4]))
            assert float(f[0]) == 0.0 and float(e[0]) == 0.0


def test_load_force_batch_equals_single_evaluations_bit_for_bit():
    """Each element depends on its own inputs only (converged elements are frozen): a batch of mixed
    exponents and depths equals the single evaluations (to 2 ulp: numpy's array and scalar power may
    differ in the last bit), for the vectorised and warm solvers."""
    a, n, d = (np.array(x) for x in zip(*SPLIT_CASES))
    k = np.full(d.shape, K_ICE)
    e0 = np.where(np.arange(d.size) % 2 == 0, 0.0, 0.5 * d)  # some cold, some (badly) warm starts
    f = load_force_n(d, a, n, k)
    fw, _ = load_force_warm_n(d, a, n, k, e0)
    for i in range(d.size):
        assert float(load_force_n(d[i], a[i], n[i], K_ICE)) == pytest.approx(f[i], rel=5e-16, abs=0)
        fi, _ = load_force_warm_n(d[i:i + 1], a[i:i + 1], n[i:i + 1], k[i:i + 1], e0[i:i + 1])
        assert fi[0] == pytest.approx(fw[i], rel=5e-16, abs=0)


@pytest.mark.parametrize("n", [0.2, 0.6, 1.4, 1.9])
def test_load_force_warm_start_gives_the_same_root_from_any_start(n):
    """The warm start u0 = delta - e_prev only changes the iteration, not the root: good, poor, absent
    and out-of-range starts agree with the cold solver to 1e-14 relative."""
    a = 3.0e6
    for d in (1e-6, 1e-3, 0.2, 3.0):
        ref = float(load_force_n(d, a, n, K_ICE))
        for e_prev in (0.0, ref / K_ICE, 0.9 * ref / K_ICE, 1.5 * ref / K_ICE, 0.5 * d, 2.0 * d, -1.0):
            f, e = load_force_warm_n(*(np.array([x], dtype=float) for x in (d, a, n, K_ICE, e_prev)))
            assert f[0] == pytest.approx(ref, rel=1e-14), (d, e_prev)
            assert e[0] == pytest.approx(ref / K_ICE, rel=1e-14)


def test_load_force_newton_converges_in_the_documented_few_iterations(monkeypatch):
    """The bracketed Newton on F starts from the small-elastic-part series solution and needs 2-4
    iterations (docs of core/headon/numerical/contact.py): with its budget cut to 6 iterations the
    vectorised and scalar solvers still solve the split to 1e-13, over soft to very stiff crushing
    (a = 3e6 .. 1e10) and 9 decades of delta."""
    from core.headon.numerical import contact

    monkeypatch.setattr(contact, "NEWTON_MAX_ITER", 6)
    k = 2.0e10
    for a in (3.0e6, 4.0e8, 1.0e10):
        for n in (0.2, 0.6, 1.4, 1.9):
            d = np.array([1e-8, 1e-4, 1e-2, 0.5, 4.0])
            f = load_force_n(d, a, n, k)
            for i in range(d.size):
                assert _psi_residual(f[i], d[i], a, n, k) < 1e-13, (a, n, d[i])
                fs = load_force_scalar_n(float(d[i]), a, n, k)
                assert _psi_residual(fs, d[i], a, n, k) < 1e-13, (a, n, d[i])


def test_load_force_warm_newton_needs_no_fallback_in_the_ram_regime(monkeypatch):
    """The warm-started Newton on u converges by itself (no fall back to the Newton on F) when k_ice is
    stiffer than the crushing, C2 <= 0.7 (n >= 0.6), a <= 4e8: from a cold start, from the exact elastic
    part and from the previous stage's one (delta 1 % further); the result solves the split to 1e-13."""
    from core.headon.numerical import contact

    def no_fallback(*args):
        raise AssertionError("fell back to the Newton on F")

    monkeypatch.setattr(contact, "_newton_force", no_fallback)
    k = 2.0e10
    d = np.array([1e-8, 1e-4, 1e-2, 0.5, 4.0])
    for a in (3.0e6, 4.0e8):
        for n in (0.6, 1.4, 1.9):
            full = [np.full(5, x) for x in (a, n, k)]
            f0, e0 = load_force_warm_n(d, *full, np.zeros(5))
            for e_prev, dd in ((np.zeros(5), d), (e0, d), (e0, 1.01 * d)):
                f, _ = load_force_warm_n(dd, *full, e_prev)
                for i in range(5):
                    assert _psi_residual(f[i], dd[i], a, n, k) < 1e-13, (a, n, dd[i])


def test_load_force_integer_inputs_do_not_overflow():
    """Integer inputs (as JSON gives them) are floats inside: k_ice = 20_000_000_000 N/m squared (4e20) would
    overflow int64 in the n = 2 closed form; the result equals the float inputs' exactly."""
    for n in (1, 2):
        ref = float(load_force_n(0.01, 3.0e6, float(n), 2.0e10))
        assert float(load_force_n(0.01, 3_000_000, n, 20_000_000_000)) == ref
        f, _ = load_force_warm_n(np.array([0.01]), np.array([3_000_000]), np.array([n]), np.array([20_000_000_000]),
                                 np.array([0]))
        assert f[0] == ref


def test_load_force_warm_broadcasts_scalars_against_arrays():
    """Scalar a, n, k_ice and e_prev broadcast against an array of delta (and an array of e_prev against
    scalars): the same values as the full arrays (exact)."""
    d = np.array([1e-4, 1e-2, 0.5])
    full = [np.full(3, x) for x in (3.0e6, 1.4, 2.0e10)]
    ref, eref = load_force_warm_n(d, *full, np.zeros(3))
    for args in ((d, 3.0e6, 1.4, 2.0e10, 0.0), (d, *full, 0.0), (0.01, 3.0e6, 1.4, 2.0e10, np.zeros(3)),
                 (d, np.array([3.0e6]), 1.4, full[2], np.zeros(3))):
        f, e = load_force_warm_n(*args)
        np.testing.assert_allclose(f, ref if np.ndim(args[0]) else np.full(3, ref[1]), rtol=1e-14)
        np.testing.assert_allclose(e, f / 2.0e10, rtol=1e-15)


def test_crushed_depth_and_irreversible_force():
    """u = delta - F / k_ice (eq 5); irreversible crushing F = 0 for delta <= u_p, else
    min(k_ice (delta - u_p), F_load) (docs/theory.md §6); exact."""
    assert float(crushed_depth_m(0.3, 2.0e8, 1.0e9)) == pytest.approx(0.3 - 0.2, rel=1e-15)
    np.testing.assert_array_equal(crushed_depth_m(np.array([0.1, 0.2]), np.array([0.0, 1e8]), 1e9), [0.1, 0.1])
    delta = np.array([0.05, 0.1, 0.1 + 1e-4, 0.2, 0.3])
    load = np.array([9.0, 9.0, 5.0e5, 2.0e7, 3.0e7])
    f = irreversible_force_n(delta, 0.1, load, 1.0e9)
    np.testing.assert_allclose(f, [0.0, 0.0, 1.0e5, 2.0e7, 3.0e7], rtol=1e-12)


# ---------------------------------------------------------------- law (eqs 38, 64-66, 70)

def _eq65_a(c1, c2, alpha, beta):
    """a of F = a u^(2 (1 - C2)) written from eqs 7, 9, 64: F = 2 C1 A^(1-C2) tan(alpha) / N, A = u^2 N / (2 sin^2 b cos b)."""
    nn = math.sqrt(math.tan(alpha) ** 2 + math.sin(beta) ** 2)
    return 2.0 * c1 * math.tan(alpha) / nn * (nn / (2.0 * math.sin(beta) ** 2 * math.cos(beta))) ** (1.0 - c2)


def test_pressure_law_effective_c2_constant_is_zero():
    """Constant pressure is the C2 = 0 law (c2 ignored); a power law keeps its C2."""
    assert PressureLaw(c1_pa=1e6, c2=0.4, kind="constant").effective_c2 == 0.0
    assert PressureLaw(c1_pa=1e6, c2=0.4).effective_c2 == 0.4
    assert PressureLaw(c1_pa=1e6).c2 == 0.5 and PressureLaw(c1_pa=1e6).elastic_stiffness_n_m == 20.0e9


def test_law_arrays_eq65_coefficient_and_exponent():
    """a from eqs 7, 9, 64 written out (1e-12), expo = 2 (1 - C2), broadcast to the batch size; constant
    pressure takes C2 = 0."""
    p = arctic()
    alpha, beta = float(p.waterline_angle_rad), float(p.stem_angle_rad)
    law = PressureLaw(c1_pa=np.array([1e6, 3e6, 5e6]), c2=np.array([0.0, 0.3, 0.5]), elastic_stiffness_n_m=7e9)
    a, expo, k, c1, c2, al, be = law_arrays(law, p, 3)
    for i, (cc1, cc2) in enumerate(((1e6, 0.0), (3e6, 0.3), (5e6, 0.5))):
        assert a[i] == pytest.approx(_eq65_a(cc1, cc2, alpha, beta), rel=1e-12)
        assert expo[i] == pytest.approx(2.0 * (1.0 - cc2), abs=1e-15)
    np.testing.assert_array_equal(k, [7e9] * 3)
    np.testing.assert_array_equal(c1, [1e6, 3e6, 5e6])
    np.testing.assert_array_equal(al, [alpha] * 3)
    np.testing.assert_array_equal(be, [beta] * 3)
    a0, e0, *_ = law_arrays(PressureLaw(c1_pa=2e6, c2=0.7, kind="constant"), p, 2)
    np.testing.assert_allclose(a0, [_eq65_a(2e6, 0.0, alpha, beta)] * 2, rtol=1e-12)
    np.testing.assert_array_equal(e0, [2.0, 2.0])


@pytest.mark.parametrize(
    "law, field",
    [
        (PressureLaw(c1_pa=3e6, kind="linear"), "law.kind"),
        (PressureLaw(c1_pa=0.0), "law.c1_pa"),
        (PressureLaw(c1_pa=float("inf")), "law.c1_pa"),
        (PressureLaw(c1_pa=float("nan")), "law.c1_pa"),
        (PressureLaw(c1_pa=-1.0, kind="constant"), "law.pressure_pa"),
        (PressureLaw(c1_pa=3e6, c2=1.0), "law.c2"),
        (PressureLaw(c1_pa=3e6, c2=-1e-9), "law.c2"),
        (PressureLaw(c1_pa=3e6, c2=float("nan")), "law.c2"),
        (PressureLaw(c1_pa=np.array([3e6, 3e6]), c2=np.array([0.5, float("inf")])), "law.c2"),
        (PressureLaw(c1_pa=3e6, elastic_stiffness_n_m=0.0), "law.elastic_stiffness_n_m"),
        (PressureLaw(c1_pa=3e6, elastic_stiffness_n_m=float("inf")), "law.elastic_stiffness_n_m"),
    ],
)
def test_law_arrays_invalid_inputs_name_their_field(law, field):
    with pytest.raises(PhysicalInputError) as e:
        law_arrays(law, arctic(), 2)
    assert e.value.field == field


def test_law_arrays_accepts_the_limits_c2_zero_and_finite_values():
    """C2 = 0 is inside [0, 1); a tiny positive C1 and k_ice are accepted."""
    a, expo, *_ = law_arrays(PressureLaw(c1_pa=1e-3, c2=0.0, elastic_stiffness_n_m=1e-3), arctic(), 1)
    assert expo[0] == 2.0 and a[0] > 0.0


def test_law_arrays_are_float_for_integer_inputs():
    """Integers (as JSON gives them) become float64 arrays: k_ice = 20 GN/m as an int64 would overflow in
    the n = 2 closed form's k^2 = 4e20 (beyond 9.2e18). Every returned array is float64."""
    p = replace(arctic(), waterline_angle_rad=1, stem_angle_rad=1)
    out = law_arrays(PressureLaw(c1_pa=3_000_000, c2=0, elastic_stiffness_n_m=20_000_000_000), p, 2)
    assert all(x.dtype == np.float64 for x in out)
    k = out[2]
    assert k[0] * k[0] == 4e20


def test_linear_from_keq_has_series_stiffness_keq_eq38():
    """C1 G1 = 1 / (1/keq - 1/k_ice) (eqs 11, 38): in series with k_ice the law's stiffness is keq again
    (1e-12); C2 = 0.5; scalar in, float out; arrays in, arrays out."""
    p = arctic()
    al, be = p.waterline_angle_rad, p.stem_angle_rad
    nn = math.sqrt(math.tan(al) ** 2 + math.sin(be) ** 2)
    g1 = math.sqrt(2.0) * math.tan(al) / (math.sin(be) * math.sqrt(math.cos(be)) * math.sqrt(nn))  # eq 11
    law = PressureLaw.linear_from_keq(8.0e6, al, be, elastic_stiffness_n_m=2.0e8)
    assert isinstance(law.c1_pa, float) and law.c2 == 0.5 and law.elastic_stiffness_n_m == 2.0e8
    k_crush = law.c1_pa * g1
    assert 1.0 / (1.0 / k_crush + 1.0 / 2.0e8) == pytest.approx(8.0e6, rel=1e-12)
    arr = PressureLaw.linear_from_keq(np.array([8e6, 2e7]), al, be)
    assert np.shape(arr.c1_pa) == (2,)
    np.testing.assert_allclose(1.0 / (1.0 / (arr.c1_pa * g1) + 1.0 / 20e9), [8e6, 2e7], rtol=1e-12)
    assert arr.elastic_stiffness_n_m == 20.0e9


@pytest.mark.parametrize("keq", [20.0e9, 3.0e10])
def test_linear_from_keq_refuses_keq_not_below_k_ice(keq):
    with pytest.raises(PhysicalInputError) as e:
        PressureLaw.linear_from_keq(keq, 0.5, 0.5)
    assert e.value.field == "law.keq_n_m"


def test_analytical_reference_keq_eq38_energy_eq66_and_eq70():
    """keq = 1/(1/(C1 G1) + 1/k_ice) (eq 38); the eq 70 factor r = F(C2)/F(C2 = 0.5) of the energy method
    (eqs 66-69 written out: u_max = ((3 - 2 C2) T_n / a)^(1/(3 - 2 C2)), F = a u_max^(2 - 2 C2)); the analytical
    Fmax and contact end of the same system with that keq (a 1-element batch, C2 = 0.5 gives r = 1). 1e-12."""
    from core.headon.analytical import solve_headon

    p = arctic(speed_m_s=np.array([2.5]))
    al, be = float(p.waterline_angle_rad), float(p.stem_angle_rad)
    c1, k = 3.0e6, 5.0e9
    res = []
    for c2 in (0.2, 0.5):
        res.append(analytical_reference(p, np.array([c1]), np.array([c2]), np.array([al]), np.array([be]), np.array([k])))
    nn = math.sqrt(math.tan(al) ** 2 + math.sin(be) ** 2)
    g1 = math.sqrt(2.0) * math.tan(al) / (math.sin(be) * math.sqrt(math.cos(be)) * math.sqrt(nn))
    keq = 1.0 / (1.0 / (c1 * g1) + 1.0 / k)
    t_n = 0.5 * float(p.mass_kg) * (1.0 + float(p.added_mass_surge)) * (2.5 * math.sin(be)) ** 2  # eq 66

    def f_energy(c2):
        e = 3.0 - 2.0 * c2
        a = _eq65_a(c1, c2, al, be)
        return a * (e * t_n / a) ** ((2.0 - 2.0 * c2) / e)

    ref = solve_headon(replace(arctic(speed_m_s=2.5), keq_n_m=keq), mass_distribution="uniform")
    for (kq, fmax, end, r), c2 in zip(res, (0.2, 0.5)):
        assert kq[0] == pytest.approx(keq, rel=1e-12)
        assert fmax[0] == pytest.approx(ref.fmax_n, rel=1e-9)
        assert end[0] == pytest.approx(ref.contact_duration_s, rel=1e-9)
        assert r[0] == pytest.approx(f_energy(c2) / f_energy(0.5), rel=1e-12)
    assert res[0][3][0] != pytest.approx(1.0, rel=1e-3)


# ---------------------------------------------------------------- dof (docs/theory.md §6 table)

def _hand_rigid(p):
    """Heave, pitch and surge coefficients of the §6 table written out (eqs 12, 13, 16, 53)."""
    m, L, b, mu = float(p.mass_kg), float(p.length_m), float(p.stem_angle_rad), float(p.friction)
    dz, dx = float(p.added_mass_heave), float(p.added_mass_surge)
    g1, g2 = math.cos(b) - mu * math.sin(b), math.sin(b) + mu * math.cos(b)  # eq 13
    i_th = m * (1.0 + dz) * (float(p.pitch_gyradius) * L) ** 2 / 12.0
    a2 = float(p.waterplane_area_m2) * (float(p.waterplane_gyradius) * L) ** 2 / 12.0
    k_h, k_th = RHO_W * G * float(p.waterplane_area_m2), RHO_W * G * a2
    return dict(m_h=m * (1.0 + dz), k_h=k_h, f_h=g1, i_th=i_th, k_th=k_th, f_th=g1 * L / 2.0,
                m_x=m * (1.0 + dx), f_x=-g2, g1=g1, g2=g2, cos=math.cos(b), sin=math.sin(b), L=L)


def test_build_dof_rigid_hull_is_the_section6_table():
    """Rigid M.V. ARCTIC: heave, pitch, surge with omega^2 = k/m, gain = f/m and s = g_k of the table
    (1e-12); initial state zero but the surge velocity v; stiffness_sum = sum(-gain s)."""
    p = arctic(**RIGID)
    h = _hand_rigid(p)
    d = build_dof(p)
    assert d.labels == ("heave", "pitch", "surge") and d.surge == 2 and d.floe_surge is None
    np.testing.assert_allclose(d.omega2[0], [h["k_h"] / h["m_h"], h["k_th"] / h["i_th"], 0.0], rtol=1e-12, atol=0)
    np.testing.assert_allclose(d.gain[0], [h["f_h"] / h["m_h"], h["f_th"] / h["i_th"], h["f_x"] / h["m_x"]], rtol=1e-12)
    np.testing.assert_allclose(d.s[0], [-h["cos"], -h["L"] / 2.0 * h["cos"], h["sin"]], rtol=1e-12)
    np.testing.assert_array_equal(d.v0[0], [0.0, 0.0, float(p.speed_m_s)])
    np.testing.assert_allclose(d.g_mu1, [h["g1"]], rtol=1e-12)
    np.testing.assert_allclose(d.g_mu2, [h["g2"]], rtol=1e-12)
    np.testing.assert_array_equal(d.length_m, [h["L"]])
    np.testing.assert_allclose(d.stiffness_sum, [-np.sum(d.gain[0] * d.s[0])], rtol=1e-15)
    assert d.stiffness_sum[0] > 0.0


def test_build_dof_combined_bow_heave_fig30():
    """Fig 30: one bow-heave oscillator, 1/M_y = 1/(M (1 + dz)) + (L/2)^2 / I_th,
    1/K_y = 1/(rho_w g Awp) + (L/2)^2 / (rho_w g A2), f = G_mu1, s = -cos(beta); 1e-12."""
    p = arctic(**RIGID)
    h = _hand_rigid(p)
    d = build_dof(p, "combined")
    inv_my = 1.0 / h["m_h"] + (h["L"] / 2.0) ** 2 / h["i_th"]
    inv_ky = 1.0 / h["k_h"] + (h["L"] / 2.0) ** 2 / h["k_th"]
    assert d.labels == ("bow_heave", "surge") and d.surge == 1
    np.testing.assert_allclose(d.omega2[0], [inv_my / inv_ky, 0.0], rtol=1e-12, atol=0)
    np.testing.assert_allclose(d.gain[0], [h["g1"] * inv_my, -h["g2"] / h["m_x"]], rtol=1e-12)
    np.testing.assert_allclose(d.s[0], [-h["cos"], h["sin"]], rtol=1e-12)
    np.testing.assert_array_equal(d.v0[0], [0.0, float(p.speed_m_s)])


def test_build_dof_modes_and_floe_rows():
    """Bending mode n: omega_n^2 and gain w_nc G_mu1 from build_system, s = -w_nc cos(beta); floe edge
    heave: s = -cos(beta); floe surge: omega^2 = 0, gain +G_mu2 / m_ix (eq 31, m_ix = (1 + dx_i) pi rho_i
    h D^2 / 4), s = -sin(beta). 1e-12. Combined option with modes keeps the modes after bow_heave."""
    from core.headon.system import build_system

    floe = FloeParams(diameter_m=150.0, thickness_m=5.0)
    p = arctic(bending_modes=2, floe=floe)
    h = _hand_rigid(p)
    sys_ = build_system(p)
    d = build_dof(p)
    assert d.labels == ("heave", "pitch", "mode1", "mode2", "floe", "surge", "floe_surge")
    assert d.surge == 5 and d.floe_surge == 6
    w = sys_.mode_bow_value[0]
    np.testing.assert_allclose(d.s[0, 2:4], -h["cos"] * w, rtol=1e-12)
    np.testing.assert_allclose(d.gain[0, 2:4], h["g1"] * w, rtol=1e-12)
    np.testing.assert_allclose(d.omega2[0, :5], sys_.omega2[0], rtol=1e-15)
    assert d.s[0, 4] == pytest.approx(-h["cos"], rel=1e-12)
    m_ix = (1.0 + float(p.added_mass_surge)) * math.pi * floe.density_kg_m3 * 5.0 * 150.0**2 / 4.0
    assert d.gain[0, 6] == pytest.approx(h["g2"] / m_ix, rel=1e-12)
    assert d.omega2[0, 6] == 0.0 and d.s[0, 6] == pytest.approx(-h["sin"], rel=1e-12)
    np.testing.assert_array_equal(d.v0[0], [0, 0, 0, 0, 0, float(p.speed_m_s), 0])
    c = build_dof(p, "combined")
    assert c.labels == ("bow_heave", "mode1", "mode2", "floe", "surge", "floe_surge") and c.floe_surge == 5
    inv_my = 1.0 / h["m_h"] + (h["L"] / 2.0) ** 2 / h["i_th"]
    inv_ky = 1.0 / h["k_h"] + (h["L"] / 2.0) ** 2 / h["k_th"]
    np.testing.assert_allclose(c.omega2[0, :4], [inv_my / inv_ky, *sys_.omega2[0, 2:5]], rtol=1e-12)
    np.testing.assert_allclose(c.gain[0, :3], [h["g1"] * inv_my, *(h["g1"] * w)], rtol=1e-12)
    np.testing.assert_allclose(c.s[0, :3], [-h["cos"], *(-h["cos"] * w)], rtol=1e-12)


def test_build_dof_rejects_an_unknown_bow_dof():
    with pytest.raises(PhysicalInputError) as e:
        build_dof(arctic(), "merged")
    assert e.value.field == "bow_dof"


def test_bounce_and_fastest_periods():
    """Bounce period 2 pi / sqrt(k_ice sum(-f g / m)) (1e-12, per case); the fastest period is the shorter
    of it and 2 pi / max(omega_k): stiff ice -> the bounce, soft ice -> the highest oscillator."""
    d = build_dof(arctic(speed_m_s=np.array([1.0, 2.0])))
    ks = d.stiffness_sum
    for k_ice in (20e9, 1e3):
        np.testing.assert_allclose(bounce_period_s(d, k_ice), 2.0 * np.pi / np.sqrt(k_ice * ks), rtol=1e-12)
    w_max = np.sqrt(np.max(d.omega2, axis=-1))
    np.testing.assert_allclose(fastest_period_s(d, 20e9), 2.0 * np.pi / np.sqrt(20e9 * ks), rtol=1e-12)
    np.testing.assert_allclose(fastest_period_s(d, 1e3), 2.0 * np.pi / w_max, rtol=1e-12)
    assert np.all(2.0 * np.pi / w_max < 2.0 * np.pi / np.sqrt(1e3 * ks))
    # per case: two hull stiffnesses lambda, the highest oscillator is each case's own bending mode
    d2 = build_dof(arctic(hull_stiffness_lambda=np.array([25.0, 100.0])))
    w2 = np.sqrt(d2.omega2[:, 2])
    assert w2[1] == pytest.approx(2.0 * w2[0], rel=1e-12)  # omega_1^2 proportional to lambda (eq 29)
    np.testing.assert_allclose(fastest_period_s(d2, 1e3), 2.0 * np.pi / w2, rtol=1e-12)
    # rigid hull: heave and pitch are slower than 1 rad/s, and with soft ice they set the fastest period
    dr = build_dof(arctic(**RIGID))
    wr = math.sqrt(float(np.max(dr.omega2[0])))
    assert wr < 1.0
    assert float(fastest_period_s(dr, 1e3)[0]) == pytest.approx(2.0 * math.pi / wr, rel=1e-12)


# ---------------------------------------------------------------- limits

def test_limits_constants_of_docs_theory_section6():
    """dt at most fastest period / 20, default / 32; time cap 10 x analytical contact, at most 600 s."""
    assert (MIN_STEPS_PER_PERIOD, DEFAULT_STEPS_PER_PERIOD, DEFAULT_TIME_MULTIPLE, MAX_TIME_CAP_S) == (20, 32, 10.0, 600.0)
    assert CRUSHING_MODES == ("irreversible", "two-way")


def test_check_crushing_accepts_the_two_modes_only():
    for m in ("irreversible", "two-way"):
        check_crushing(m)
    with pytest.raises(PhysicalInputError) as e:
        check_crushing("elastic")
    assert e.value.field == "crushing"


def test_check_dt_limit_is_min_fastest_period_over_20():
    """dt <= min(t_fast) / 20 accepted (the limit itself included), above refused; None is the default."""
    t_fast = np.array([0.4, 0.2, 0.3])
    check_dt(None, t_fast)
    check_dt(0.01, t_fast)
    check_dt(0.2 / 20, t_fast)
    for bad in (0.2 / 20 * (1 + 1e-12), 0.0, -0.001, float("nan"), float("inf")):
        with pytest.raises(PhysicalInputError) as e:
            check_dt(bad, t_fast)
        assert e.value.field == "dt_s"


def test_time_cap_default_is_ten_contacts_within_30_to_600_s():
    """Default cap 10 x max(analytical end), at least 30 s, at most 600 s; a given cap is returned (float)."""
    assert time_cap(None, np.array([1.0, 2.0])) == 30.0
    assert time_cap(None, np.array([4.5, 2.0])) == 45.0
    assert time_cap(None, np.array([3.0, 7.0])) == 70.0
    assert time_cap(None, 100.0) == 600.0
    assert time_cap(12, None) == 12.0 and isinstance(time_cap(12, None), float)
    assert time_cap(0.5, 100.0) == 0.5  # any positive cap, even below 1 s
    for bad in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(PhysicalInputError) as e:
            time_cap(bad, 1.0)
        assert e.value.field == "max_time_s"


# ---------------------------------------------------------------- history (eqs 5, 13, 30)

def _hist_dof(labels, s, surge, floe_surge=None, length=100.0, g1=0.8, g2=0.6):
    kk = len(labels)
    z = np.zeros((1, kk))
    return Dof(labels=tuple(labels), omega2=z, gain=z, s=np.array([s], dtype=float), v0=z,
               g_mu1=np.array([g1]), g_mu2=np.array([g2]), length_m=np.array([length]), surge=surge,
               floe_surge=floe_surge, stiffness_sum=np.zeros(1))


def test_history_two_way_forces_eq13_and_bow_motion_eq30():
    """Two-way: F = F_load(delta), delta = sum s_k q_k (eq 3), crush u = delta - F/k (0 out of contact),
    F_z = G_mu1 F, F_x = -G_mu2 F (eq 13), u_z = heave + L/2 pitch + w_nc eta (eq 30, w_nc = -s/cos(beta));
    written out, 1e-12."""
    cb = 0.8
    s = [-cb, -50.0 * cb, -0.3 * cb, 0.6]
    dof = _hist_dof(["heave", "pitch", "mode1", "surge"], s, 3, length=100.0)
    rng = np.random.default_rng(1)
    q = rng.normal(0.0, 0.1, (7, 4))
    q[:, 3] = np.linspace(-0.3, 1.2, 7)
    qd = rng.normal(0.0, 1.0, (7, 4))
    t = np.linspace(0.0, 1.0, 7)
    a, n, k = 2e6, 1.4, 1e9
    # two-way crushing has no crushed depth: a u_p passed in is ignored
    h = history_dict(dof, q, qd, t, np.zeros(7), np.full(7, 0.05), a, n, k, "two-way")
    delta = q @ np.array(s)
    f = np.array([load_force_scalar_n(x, a, n, k) for x in delta])
    assert np.any(delta <= 0) and np.any(delta > 0)
    np.testing.assert_allclose(h["indentation_m"], delta, rtol=1e-12)
    np.testing.assert_allclose(h["normal_force_n"], f, rtol=1e-12)
    np.testing.assert_allclose(h["crush_depth_m"], np.where(delta > 0, delta - f / k, 0.0), rtol=1e-12)
    np.testing.assert_allclose(h["vertical_force_n"], 0.8 * f, rtol=1e-12)
    np.testing.assert_allclose(h["longitudinal_force_n"], -0.6 * f, rtol=1e-12)
    np.testing.assert_array_equal(h["time_s"], t)
    np.testing.assert_array_equal(h["surge_velocity_m_s"], qd[:, 3])
    np.testing.assert_array_equal(h["surge_m"], q[:, 3])
    np.testing.assert_array_equal(h["heave_m"], q[:, 0])
    np.testing.assert_array_equal(h["pitch_rad"], q[:, 1])
    np.testing.assert_array_equal(h["mode1_coordinate"], q[:, 2])
    np.testing.assert_allclose(h["bow_rigid_heave_m"], q[:, 0] + 50.0 * q[:, 1], rtol=1e-12)
    np.testing.assert_allclose(h["bow_heave_m"], q[:, 0] + 50.0 * q[:, 1] + 0.3 * q[:, 2], rtol=1e-12)
    assert "floe_edge_heave_m" not in h
    assert cos_stem(dof) == pytest.approx(cb, rel=1e-15)


def test_history_irreversible_force_and_crush_depth():
    """Irreversible: F = 0 for delta <= u_p, else min(k (delta - u_p), F_load); crush = max(delta - F/k, u_p)
    in contact, u_p out of it; the adaptive segments' regime overrides (free: 0 even above u_p, elastic: max(k (delta - u_p), 0)
    even where it exceeds F_load); max indentation passed through. 1e-12."""
    dof = _hist_dof(["bow_heave", "surge", "floe", "floe_surge"], [-0.9, 1.0, -0.9, -0.5], 1, floe_surge=3)
    m = 6
    q = np.zeros((m, 4))
    q[:, 1] = [0.05, 0.1, 0.1 + 1e-5, 0.15, 0.3, 0.5]
    q[:, 0] = np.linspace(0.0, 1e-6, m)
    q[:, 2] = np.linspace(-1e-6, 1e-6, m)
    qd = np.arange(4 * m, dtype=float).reshape(m, 4)
    a, n, k, up = 5e7, 1.0, 1e9, 0.1
    delta = q @ dof.s[0]
    load = a * k * delta / (a + k)
    el = k * (delta - up)
    dmax = np.full(m, 0.4)
    h = history_dict(dof, q, qd, np.arange(m, dtype=float), dmax, np.full(m, up), a, n, k, "irreversible")
    f = np.where(delta > up, np.minimum(el, load), 0.0)
    assert np.any(f == 0.0) and np.any((f > 0) & (el < load)) and np.any((f > 0) & (load < el))
    np.testing.assert_allclose(h["normal_force_n"], f, rtol=1e-12, atol=1e-6)
    np.testing.assert_allclose(h["crush_depth_m"], np.where(f > 0, np.maximum(delta - f / k, up), up), rtol=1e-12)
    np.testing.assert_array_equal(h["max_indentation_m"], dmax)
    np.testing.assert_array_equal(h["bow_rigid_heave_m"], q[:, 0])
    np.testing.assert_array_equal(h["bow_heave_m"], q[:, 0])
    np.testing.assert_array_equal(h["floe_edge_heave_m"], q[:, 2])
    np.testing.assert_array_equal(h["floe_surge_velocity_m_s"], qd[:, 3])
    assert "heave_m" not in h and cos_stem(dof) == pytest.approx(0.9, rel=1e-15)
    regime = np.array(["elastic", "elastic", "elastic", "elastic", "free", "load"], dtype=object)
    hr = history_dict(dof, q, qd, np.arange(m, dtype=float), dmax, np.full(m, up), a, n, k, "irreversible", regime=regime)
    ref = np.where(regime == "free", 0.0, np.where(regime == "elastic", np.maximum(el, 0.0), f))
    assert np.any((regime == "elastic") & (el > load)) and np.any((regime == "elastic") & (el < 0))
    assert np.any((regime == "free") & (delta > up))
    np.testing.assert_allclose(hr["normal_force_n"], ref, rtol=1e-12, atol=1e-6)
    # first touch (u_p = 0): a force far below 1 N still leaves its elastic part out of the crushed depth
    qs = np.zeros((2, 4))
    qs[:, 1] = [1e-9, 2e-9]
    hs = history_dict(dof, qs, qs, np.arange(2.0), np.zeros(2), np.zeros(2), a, n, k, "irreversible")
    fs = a * k * qs[:, 1] / (a + k)
    assert np.all(fs < 1.0)
    np.testing.assert_allclose(hs["normal_force_n"], fs, rtol=1e-12)
    np.testing.assert_allclose(hs["crush_depth_m"], qs[:, 1] - fs / k, rtol=1e-12)
