"""docs/theory.md §6: simulate_ram, simulate_ram_batch and c2_study on a fast case (report section 3.7).

M.V. ARCTIC with a rigid hull and soft elastic ice (k_ice = 0.2 GN/m, so the bounce period is long and
a ram takes a few hundred steps). With C2 = 0.5 and two-way crushing the contact is linear
(F = keq delta, eq 38), so the ram must equal the residue solution of eqs 39-42 (an independent
method); the result's bookkeeping (analytical keq, eq 70 factor, bounce period, history span) is
written out from its equation. Each test states its tolerance.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from core.headon.analytical import solve_headon
from core.headon.numerical import (
    NumericalRamError,
    PressureLaw,
    build_dof,
    c2_study,
    fastest_period_s,
    simulate_ram,
    simulate_ram_batch,
)
from core.headon.numerical.ram import broadcast_params
from core.headon.system import PhysicalInputError
from tests.conftest import arctic

RIGID = dict(bending_modes=0, hull_stiffness_lambda=None)
C1, K_SOFT = 3.0e6, 2.0e8
LAW = PressureLaw(c1_pa=C1, elastic_stiffness_n_m=K_SOFT)


def _g1(p):
    al, be = float(p.waterline_angle_rad), float(p.stem_angle_rad)
    nn = math.sqrt(math.tan(al) ** 2 + math.sin(be) ** 2)
    return math.sqrt(2.0) * math.tan(al) / (math.sin(be) * math.sqrt(math.cos(be)) * math.sqrt(nn))  # eq 11


def _keq(p, c1=C1, k=K_SOFT):
    return 1.0 / (1.0 / (c1 * _g1(p)) + 1.0 / k)  # eq 38


def _energy_ratio(p, c1, c2):
    """eq 70: F_max(C2) / F_max(0.5) of eqs 65-69 written out."""
    al, be = float(p.waterline_angle_rad), float(p.stem_angle_rad)
    nn = math.sqrt(math.tan(al) ** 2 + math.sin(be) ** 2)
    t_n = 0.5 * float(p.mass_kg) * (1.0 + float(p.added_mass_surge)) * (float(p.speed_m_s) * math.sin(be)) ** 2

    def f(c):
        a = 2.0 * c1 * math.tan(al) / nn * (nn / (2.0 * math.sin(be) ** 2 * math.cos(be))) ** (1.0 - c)
        e = 3.0 - 2.0 * c
        return a * (e * t_n / a) ** ((2.0 - 2.0 * c) / e)

    return f(c2) / f(0.5)


@pytest.mark.parametrize("method, tol", [("adaptive", 1e-7), ("rk4", 1e-4)])
def test_simulate_ram_c2_05_two_way_equals_the_residue_solution(method, tol):
    """Rigid ARCTIC, soft ice, C2 = 0.5, two-way: Fmax, time of max, contact end and the force history equal
    the residue solution with keq of eq 38 (adaptive 1e-7, RK4 at the default dt = fastest period / 32
    1e-4; times to 1e-3 of a step or 1e-6 s); the result carries keq (1e-12), the analytical values, eq 70's
    r(0.5) = 1, the bounce period 2 pi / sqrt(k_ice sum(-f g / m)) (1e-12) and F_z = G_mu1 Fmax (eq 13)."""
    p = arctic(**RIGID)
    r = simulate_ram(p, LAW, crushing="two-way", method=method, n_history=37)
    keq = _keq(p)
    sol = solve_headon(replace(p, keq_n_m=keq), mass_distribution="uniform")
    dof = build_dof(p)
    t_fast = float(fastest_period_s(dof, K_SOFT)[0])
    step = t_fast / 32 if method == "rk4" else 1e-3
    assert r.fmax_n == pytest.approx(sol.fmax_n, rel=tol)
    assert r.max_indentation_m == pytest.approx(sol.fmax_n / keq, rel=tol)
    assert abs(r.contact_end_s - sol.contact_duration_s) < 1e-3 * step
    assert r.n_contacts == 1
    assert r.analytical_keq_n_m == pytest.approx(keq, rel=1e-12)
    assert r.analytical_fmax_n == pytest.approx(sol.fmax_n, rel=1e-9)
    assert r.analytical_contact_end_s == pytest.approx(sol.contact_duration_s, rel=1e-9)
    assert r.c2_factor == pytest.approx(1.0, rel=1e-12) and r.eq70_fmax_n == pytest.approx(sol.fmax_n, rel=1e-9)
    assert r.bounce_period_s == pytest.approx(2 * math.pi / math.sqrt(K_SOFT * float(dof.stiffness_sum[0])), rel=1e-12)
    assert r.fmax_vertical_n == pytest.approx(r.fmax_n * float(dof.g_mu1[0]), rel=1e-15)
    assert (r.law, r.crushing, r.method, r.bow_dof, r.warnings) == (LAW, "two-way", method, "separate", ())
    assert r.dt_s == (pytest.approx(t_fast / 32, rel=1e-15) if method == "rk4" else None)
    assert r.n_steps > 10
    h = r.history
    np.testing.assert_allclose(h["time_s"], np.linspace(0.0, r.contact_end_s, 37), rtol=1e-15)
    t = np.linspace(0.0, sol.contact_duration_s, 53)
    ref = sol.history_at(t)["normal_force_n"]
    assert np.max(np.abs(r.history_at(t)["normal_force_n"] - ref)) < tol * sol.fmax_n
    np.testing.assert_allclose(h["normal_force_n"], r.history_at(h["time_s"])["normal_force_n"], rtol=0, atol=1e-9 * sol.fmax_n)


def test_simulate_ram_irreversible_with_a_given_dt_and_an_nonlinear_law_agrees_between_solvers():
    """C2 = 0.3, irreversible: RK4 at a given dt (fastest period / 40) and the adaptive solver (independent
    methods) agree on Fmax (1e-4), time of max and contact end (1e-2 of a step) and the contact count;
    eq 70's factor is r(0.3) of eqs 65-69 (1e-12); Fmax = F_load(D)."""
    from core.headon.numerical.contact import load_force_n
    from core.headon.numerical.law import law_arrays

    p = arctic(**RIGID)
    law = replace(LAW, c2=0.3)
    dt = float(fastest_period_s(build_dof(p), K_SOFT)[0]) / 40
    ad = simulate_ram(p, law)  # defaults: rtol 1e-10, 401 history points
    assert ad.history["time_s"].size == 401
    assert simulate_ram(p, law, n_history=2, rtol=1e-10).fmax_n == ad.fmax_n
    rk = simulate_ram(p, law, method="rk4", dt_s=dt, n_history=2)
    assert rk.dt_s == dt
    assert rk.fmax_n == pytest.approx(ad.fmax_n, rel=1e-4)
    assert abs(rk.time_of_max_s - ad.time_of_max_s) < 1e-2 * dt
    assert abs(rk.contact_end_s - ad.contact_end_s) < 1e-2 * dt
    assert rk.n_contacts == ad.n_contacts
    a, expo, k, *_ = law_arrays(law, p, 1)
    for r in (ad, rk):
        assert r.fmax_n == pytest.approx(float(load_force_n(r.max_indentation_m, a[0], expo[0], k[0])), rel=1e-15)
        assert r.c2_factor == pytest.approx(_energy_ratio(p, C1, 0.3), rel=1e-12)
        assert r.eq70_fmax_n == pytest.approx(r.analytical_fmax_n * r.c2_factor, rel=1e-15)


def test_simulate_ram_constant_pressure_warns_and_combined_bow_dof_is_recorded():
    """Constant pressure: the result says that the analytical and eq 70 values treat p0 as C1 of the C2 = 0.5
    law; bow_dof is echoed."""
    r = simulate_ram(arctic(**RIGID), PressureLaw(c1_pa=1e6, elastic_stiffness_n_m=K_SOFT, kind="constant"),
                     bow_dof="combined", n_history=2)
    assert len(r.warnings) == 1 and "constant pressure" in r.warnings[0]
    assert r.bow_dof == "combined" and r.history["time_s"].size == 2
    assert "bow_rigid_heave_m" in r.history and "heave_m" not in r.history  # one bow-heave coordinate (Fig 30)


@pytest.mark.parametrize(
    "kw, field",
    [({"method": "euler"}, "method"), ({"n_history": 1}, "n_history"), ({"crushing": "plastic"}, "crushing"),
     ({"dt_s": 10.0, "method": "rk4"}, "dt_s"), ({"max_time_s": -1.0}, "max_time_s")],
)
def test_simulate_ram_invalid_inputs_name_their_field(kw, field):
    with pytest.raises(PhysicalInputError) as e:
        simulate_ram(arctic(**RIGID), LAW, **kw)
    assert e.value.field == field


def test_simulate_ram_takes_one_case():
    with pytest.raises(PhysicalInputError) as e:
        simulate_ram(arctic(**RIGID, speed_m_s=np.array([1.0, 2.0])), LAW)
    assert e.value.field == "params"


def test_simulate_ram_rk4_step_budget_and_time_cap():
    """max_steps below the ram's steps: NumericalRamError 'body' (RK4 and adaptive); a time cap below the
    contact: 'max_time_s'; a budget that suffices changes nothing (same Fmax bit for bit)."""
    p = arctic(**RIGID)
    for method in ("rk4", "adaptive"):
        with pytest.raises(NumericalRamError) as e:
            simulate_ram(p, LAW, method=method, max_steps=20, n_history=2)
        assert e.value.field == "body"
    with pytest.raises(NumericalRamError) as e:
        simulate_ram(p, LAW, method="rk4", max_time_s=3.0, max_steps=10**6, n_history=2)
    assert e.value.field == "max_time_s"
    free = simulate_ram(p, LAW, method="rk4", n_history=2)
    assert simulate_ram(p, LAW, method="rk4", n_history=2, max_steps=free.n_steps + 1).fmax_n == free.fmax_n


@pytest.mark.parametrize("bow_dof, tol", [("separate", 1e-4), ("combined", 0.15)])
def test_simulate_ram_batch_equals_single_rk4_runs(bow_dof, tol):
    """A batch over speed (params) equals single simulate_ram RK4 runs with the same dt (1e-13), each case
    near the analytical Fmax of its speed (1e-4, C2 = 0.5 two-way; 15 % with the combined bow DOF); default dt = min fastest period / 32;
    the analytical and eq 70 arrays are per case."""
    speeds = np.array([1.5, 3.0])
    p = arctic(**RIGID, speed_m_s=speeds)
    b = simulate_ram_batch(p, LAW, crushing="two-way", bow_dof=bow_dof)
    t_fast = fastest_period_s(build_dof(p, bow_dof), K_SOFT)
    assert b.dt_s == pytest.approx(float(np.min(t_fast)) / 32, rel=1e-15)
    assert b.finished.all() and b.n_steps > 10
    for i, v in enumerate(speeds):
        r = simulate_ram(arctic(**RIGID, speed_m_s=float(v)), LAW, crushing="two-way", method="rk4", dt_s=b.dt_s,
                         n_history=2, bow_dof=bow_dof)
        assert b.fmax_n[i] == pytest.approx(r.fmax_n, rel=1e-13)
        assert b.time_of_max_s[i] == pytest.approx(r.time_of_max_s, rel=1e-13)
        assert b.contact_end_s[i] == pytest.approx(r.contact_end_s, rel=1e-13)
        assert b.max_indentation_m[i] == pytest.approx(r.max_indentation_m, rel=1e-13)
        assert b.n_contacts[i] == r.n_contacts
        assert b.analytical_fmax_n[i] == pytest.approx(r.analytical_fmax_n, rel=1e-12)
        assert b.eq70_fmax_n[i] == pytest.approx(r.eq70_fmax_n, rel=1e-12)
        # the residue solution has heave and pitch; the combined bow heave (Fig 30) is within 15 % of it
        assert b.fmax_n[i] == pytest.approx(r.analytical_fmax_n, rel=tol)


def test_simulate_ram_batch_spanned_by_the_law_alone():
    """One ship, three C1 values: the batch is spanned by the law (the params are broadcast), each case
    equals its single run (1e-13); Fmax grows with C1 (stiffer ice, eq 38)."""
    c1 = np.array([2e6, 3e6, 5e6])
    law = PressureLaw(c1_pa=c1, elastic_stiffness_n_m=K_SOFT)
    b = simulate_ram_batch(arctic(**RIGID), law, crushing="two-way", dt_s=0.02)
    assert b.fmax_n.shape == (3,) and b.dt_s == 0.02
    for i in range(3):
        r = simulate_ram(arctic(**RIGID), replace(law, c1_pa=float(c1[i])), crushing="two-way", method="rk4",
                         dt_s=0.02, n_history=2)
        assert b.fmax_n[i] == pytest.approx(r.fmax_n, rel=1e-13)
        assert b.analytical_fmax_n[i] == pytest.approx(r.analytical_fmax_n, rel=1e-12)
    assert np.all(np.diff(b.fmax_n) > 0)


def test_simulate_ram_batch_spanned_by_c2_or_k_ice_irreversible_and_combined():
    """A batch spanned by C2 alone, or by k_ice alone (two values), irreversible crushing, the combined bow
    DOF: each case equals its single simulate_ram RK4 run (1e-13), eq 70 values included."""
    p = arctic(**RIGID)
    for law, one in ((PressureLaw(c1_pa=C1, c2=np.array([0.5, 0.0]), elastic_stiffness_n_m=K_SOFT),
                      lambda i: PressureLaw(c1_pa=C1, c2=[0.5, 0.0][i], elastic_stiffness_n_m=K_SOFT)),
                     (PressureLaw(c1_pa=C1, c2=0.0, elastic_stiffness_n_m=np.array([K_SOFT, 2 * K_SOFT])),
                      lambda i: PressureLaw(c1_pa=C1, c2=0.0, elastic_stiffness_n_m=[K_SOFT, 2 * K_SOFT][i]))):
        b = simulate_ram_batch(p, law, dt_s=0.02, bow_dof="combined")
        assert b.fmax_n.shape == (2,)
        for i in range(2):
            r = simulate_ram(p, one(i), method="rk4", dt_s=0.02, n_history=2, bow_dof="combined")
            assert b.fmax_n[i] == pytest.approx(r.fmax_n, rel=1e-13)
            assert b.contact_end_s[i] == pytest.approx(r.contact_end_s, rel=1e-13)
            assert b.eq70_fmax_n[i] == pytest.approx(r.eq70_fmax_n, rel=1e-12)
        assert b.eq70_fmax_n[1] != pytest.approx(b.analytical_fmax_n[1], rel=1e-3)  # C2 = 0: r(C2) != 1


def test_simulate_ram_batch_unfinished_raises_or_gives_nan():
    """A time cap below the contact: NumericalRamError 'max_time_s', or NaN with allow_unfinished."""
    p = arctic(**RIGID, speed_m_s=np.array([1.5, 3.0]))
    with pytest.raises(NumericalRamError) as e:
        simulate_ram_batch(p, LAW, max_time_s=3.0)
    assert e.value.field == "max_time_s"
    b = simulate_ram_batch(p, LAW, max_time_s=3.0, allow_unfinished=True)
    assert not b.finished.any() and np.isnan(b.fmax_n).all()
    with pytest.raises(PhysicalInputError) as e:
        simulate_ram_batch(p, LAW, crushing="plastic")
    assert e.value.field == "crushing"
    with pytest.raises(PhysicalInputError) as e:
        simulate_ram_batch(p, LAW, dt_s=10.0)
    assert e.value.field == "dt_s"


def test_broadcast_params_broadcasts_every_numeric_field():
    """Every numeric field to shape (n,), values unchanged; lambda too when set, None stays None."""
    p = arctic(speed_m_s=np.array([1.0, 2.0, 3.0]))
    b = broadcast_params(replace(p, speed_m_s=2.0, length_m=196, hull_stiffness_lambda=25), 3)  # ints become floats
    for nm in ("length_m", "mass_kg", "waterplane_area_m2", "stem_angle_rad", "waterline_angle_rad", "keq_n_m",
               "speed_m_s", "friction", "added_mass_surge", "added_mass_heave", "pitch_gyradius",
               "waterplane_gyradius", "hull_stiffness_lambda"):
        val = getattr(b, nm)
        assert val.shape == (3,) and val.dtype == np.float64, nm
        np.testing.assert_array_equal(val, float(getattr(arctic(speed_m_s=2.0, length_m=196.0), nm)))
    val.fill(0.0)  # a writable copy
    assert broadcast_params(arctic(**RIGID), 2).hull_stiffness_lambda is None


def test_c2_study_wiring():
    """c2_study: each Fmax equals simulate_ram at that C2 with the same C1 (exact), ratios to C2 = 0.5 (1 at
    0.5), eq 70 ratio of eqs 65-69 written out (1e-12) times the analytical Fmax; a constant-pressure law is
    run as the power law; one mode as a string."""
    p = arctic(**RIGID)
    law = PressureLaw(c1_pa=C1, c2=0.2, elastic_stiffness_n_m=K_SOFT, kind="constant")
    d = c2_study(p, law, [0.0, 0.5], crushing="two-way", rtol=1e-8)
    f0 = simulate_ram(p, replace(law, c2=0.0, kind="power"), crushing="two-way", n_history=2, rtol=1e-8)
    f5 = simulate_ram(p, replace(law, c2=0.5, kind="power"), crushing="two-way", n_history=2, rtol=1e-8)
    np.testing.assert_array_equal(d["c2"], [0.0, 0.5])
    assert d["c1_pa"] == C1 and d["elastic_stiffness_n_m"] == K_SOFT
    np.testing.assert_array_equal(d["fmax_two_way_n"], [f0.fmax_n, f5.fmax_n])
    np.testing.assert_allclose(d["ratio_two_way"], [f0.fmax_n / f5.fmax_n, 1.0], rtol=1e-15)
    assert "fmax_irreversible_n" not in d
    assert d["analytical_fmax_n"] == f5.analytical_fmax_n
    np.testing.assert_allclose(d["ratio_eq70"], [_energy_ratio(p, C1, 0.0), 1.0], rtol=1e-12)
    np.testing.assert_allclose(d["fmax_eq70_n"], d["ratio_eq70"] * f5.analytical_fmax_n, rtol=1e-15)
    assert d["ratio_two_way"][0] > 1.2  # C2 = 0 is the harder law at the same C1 (Figs 38-40)


def test_c2_study_both_modes_by_default_and_rtol_is_used():
    """Default modes: irreversible and two-way, each equal to simulate_ram at the given rtol (exact), and
    irreversible below two-way at C2 = 0 (docs/theory.md §6); an unknown mode is refused."""
    p = arctic(**RIGID)
    d = c2_study(p, LAW, [0.0], rtol=1e-7)
    for mode in ("irreversible", "two-way"):
        r = simulate_ram(p, replace(LAW, c2=0.0), crushing=mode, n_history=2, rtol=1e-7)
        assert d[f"fmax_{mode.replace('-', '_')}_n"][0] == r.fmax_n
    assert d["fmax_irreversible_n"][0] < d["fmax_two_way_n"][0]
    with pytest.raises(PhysicalInputError) as e:
        c2_study(p, LAW, [0.0], crushing="plastic")
    assert e.value.field == "crushing"


def test_c2_study_default_rtol_is_1e_9_and_no_mode_gives_eq70_only():
    """Default rtol 1e-9 (the same Fmax as simulate_ram at rtol 1e-9, exact); integer C2 values are floats;
    no crushing mode: only the eq 70 ratio (of eqs 65-69 written out, 1e-12), the analytical Fmax NaN."""
    p = arctic(**RIGID)
    d = c2_study(p, LAW, [0], crushing="two-way")
    r = simulate_ram(p, replace(LAW, c2=0.0), crushing="two-way", n_history=2, rtol=1e-9)
    assert d["fmax_two_way_n"][0] == r.fmax_n
    assert d["c2"].dtype == np.float64
    e = c2_study(p, LAW, [0.0, 0.3], crushing=())
    assert math.isnan(e["analytical_fmax_n"]) and not any(key.startswith("fmax_two") for key in e)
    np.testing.assert_allclose(e["ratio_eq70"], [_energy_ratio(p, C1, 0.0), _energy_ratio(p, C1, 0.3)], rtol=1e-12)
