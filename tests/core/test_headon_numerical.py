"""docs/theory.md §6: the numerical 2D head-on ram (report section 3.7, Figs 31, 38-40).

Each test names the case it reproduces and states its tolerance. M.V. ARCTIC from tests.conftest.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from core.constants import G, KNOT, RHO_W
from core.headon.analytical import solve_headon
from core.headon.numerical import (
    NumericalRamError,
    PressureLaw,
    build_dof,
    bounce_period_s,
    c2_study,
    fastest_period_s,
    simulate_ram,
    simulate_ram_batch,
)
from core.headon.numerical.contact import load_force_n
from core.headon.system import FloeParams, PhysicalInputError
from tests.conftest import arctic

C1 = 3.0e6
RIGID = dict(bending_modes=0, hull_stiffness_lambda=None)


def _analytical(params, keq):
    """Residue solution of the same system: 'uniform' keeps the params' own mode shapes."""
    return solve_headon(replace(params, keq_n_m=keq), mass_distribution="uniform")


CASES = {
    "infinite_ice_rigid": lambda: arctic(**RIGID),
    "one_mode": lambda: arctic(),
    "three_modes": lambda: arctic(bending_modes=3),
    "three_consistent_modes": lambda: solve_headon(arctic(bending_modes=3)).params,  # mode_mass_shape set
    "finite_floe": lambda: arctic(**RIGID, floe=FloeParams(diameter_m=150.0, thickness_m=5.0)),
    "finite_floe_one_mode": lambda: arctic(floe=FloeParams(diameter_m=300.0, thickness_m=5.0)),
}


@pytest.mark.parametrize("case", list(CASES))
def test_two_way_c2_05_equals_analytical_history_fig31(case):
    """C2 = 0.5, two-way: the split is linear (F = keq delta), so the history equals the residue
    solution of eqs 39-42; tolerance 1e-6 of Fmax over the whole analytical contact (force, heave,
    pitch, surge velocity scaled by their own range)."""
    params = CASES[case]()
    r = simulate_ram(params, PressureLaw(c1_pa=C1), crushing="two-way", rtol=1e-11)
    sol = _analytical(params, r.analytical_keq_n_m)
    t = np.linspace(0.0, sol.contact_duration_s, 801)
    ref = sol.history_at(t)
    num = r.history_at(t)
    fmax = sol.fmax_n
    assert np.max(np.abs(num["normal_force_n"] - ref["normal_force_n"])) <= 1e-6 * fmax
    for key in ("heave_m", "pitch_rad", "surge_velocity_m_s", "bow_heave_m"):
        scale = np.max(np.abs(ref[key]))
        assert np.max(np.abs(num[key] - ref[key])) <= 1e-6 * scale, key
    assert r.analytical_fmax_n == pytest.approx(fmax, rel=1e-12)
    assert r.fmax_n >= fmax * (1 - 1e-6)  # re-contacts after the analytical end can only add


def test_irreversible_equals_two_way_before_first_maximum():
    """Irreversible crushing changes nothing before the first maximum of delta (1e-9 of Fmax), for a
    non-linear law (C2 = 0.2) and one bending mode; adaptive and RK4."""
    params, law = arctic(), PressureLaw(c1_pa=C1, c2=0.2)
    irr = simulate_ram(params, law, crushing="irreversible")
    two = simulate_ram(params, law, crushing="two-way")
    t_first = irr._evaluator.segments[0][1]  # end of the first loading segment = first maximum of delta
    assert 0.5 < t_first < two.contact_end_s
    t = np.linspace(0.0, t_first, 400)
    f_i, f_t = irr.history_at(t)["normal_force_n"], two.history_at(t)["normal_force_n"]
    assert np.max(np.abs(f_i - f_t)) <= 1e-9 * two.fmax_n
    dt = float(fastest_period_s(build_dof(params), law.elastic_stiffness_n_m)[0]) / 32
    irr4 = simulate_ram(params, law, crushing="irreversible", method="rk4", dt_s=dt)
    two4 = simulate_ram(params, law, crushing="two-way", method="rk4", dt_s=dt)
    t = np.arange(0.0, t_first - 2 * dt, dt)
    assert np.max(np.abs(irr4.history_at(t)["normal_force_n"] - two4.history_at(t)["normal_force_n"])) <= 1e-9 * two.fmax_n


@pytest.mark.parametrize("c2, min_ratio", [(0.5, 12.0), (0.3, 4.0)])
def test_rk4_converges_to_adaptive(c2, min_ratio):
    """RK4 against the adaptive solution (rtol 1e-12): M.V. ARCTIC, one mode, two-way. The error in
    F(t) over the contact falls monotonically with dt and is below 1e-4 of Fmax at the finest dt (the
    Fmax error too). C2 = 0.5 (smooth): about 16x per halving (fourth order); C2 = 0.3: F ~ delta^1.4
    is not smooth at the first touch, so the observed order drops to about 2.5 (ratio ~6). The time
    of max and the contact end agree with the adaptive solver's events to 1e-2 of a step.
    (Irreversible crushing is not used: its several near-equal humps let the time of max jump.)"""
    params, law = arctic(), PressureLaw(c1_pa=C1, c2=c2)
    ref = simulate_ram(params, law, crushing="two-way", rtol=1e-12)
    t_fast = float(fastest_period_s(build_dof(params), law.elastic_stiffness_n_m)[0])
    t = np.linspace(0.0, 0.98 * ref.contact_end_s, 600)
    f_ref = ref.history_at(t)["normal_force_n"]
    errs, ferrs = [], []
    for m in (20, 40, 80):
        dt = t_fast / m
        r = simulate_ram(params, law, crushing="two-way", method="rk4", dt_s=dt)
        errs.append(np.max(np.abs(r.history_at(t)["normal_force_n"] - f_ref)) / ref.fmax_n)
        ferrs.append(abs(r.fmax_n - ref.fmax_n) / ref.fmax_n)
        # the clock of the steps: time of max and contact end (Hermite-refined inside a step) agree
        # with the adaptive events to 1e-2 of a step (observed <= 3e-6 dt); one step late fails.
        assert abs(r.time_of_max_s - ref.time_of_max_s) < 1e-2 * dt, (m, r.time_of_max_s, ref.time_of_max_s)
        assert abs(r.contact_end_s - ref.contact_end_s) < 1e-2 * dt, (m, r.contact_end_s, ref.contact_end_s)
    print(f"RK4 convergence C2 = {c2} (steps per period, F(t) error, Fmax error):",
          [(m, f"{e:.3g}", f"{fe:.3g}") for m, e, fe in zip((20, 40, 80), errs, ferrs)])
    assert all(e1 < e0 for e0, e1 in zip(errs, errs[1:]))
    assert errs[0] / errs[1] > min_ratio and errs[1] / errs[2] > min_ratio
    assert errs[-1] < 1e-4 and ferrs[-1] < 1e-4


@pytest.mark.parametrize("speed_kn", [2.0, 4.0, 6.0, 8.0, 10.0])
def test_c2_ratio_figs_38_40(speed_kn):
    """docs/theory.md §6 with C1 = 3 MPa, M.V. ARCTIC with a rigid hull (the report's numerical model,
    section 3.7: "only rigid body motions"): Fmax(C2 = 0)/Fmax(C2 = 0.5) about 1.4-1.5 for irreversible
    crushing, 1.45-2.1 for two-way and 1.6-2.7 for eq 70 (2-10 kn); 5 %."""
    d = c2_study(arctic(speed_m_s=speed_kn * KNOT, **RIGID), PressureLaw(c1_pa=C1), [0.0, 0.5])
    r_irr, r_two, r70 = d["ratio_irreversible"][0], d["ratio_two_way"][0], d["ratio_eq70"][0]
    print(f"{speed_kn} kn: irreversible {r_irr:.3f}, two-way {r_two:.3f}, eq 70 {r70:.3f}")
    assert d["ratio_irreversible"][1] == pytest.approx(1.0) and d["ratio_two_way"][1] == pytest.approx(1.0)
    assert 1.4 / 1.05 <= r_irr <= 1.5 * 1.05
    assert 1.45 / 1.05 <= r_two <= 2.1 * 1.05
    assert 1.6 / 1.05 <= r70 <= 2.7 * 1.05
    assert r_irr <= r_two <= r70


def test_c2_ratio_irreversible_nearly_speed_independent():
    """Fig 39: the irreversible ratio varies by under 10 % over 2-10 kn, the two-way one by over 30 %."""
    ri, rt = [], []
    for kn in (2.0, 10.0):
        d = c2_study(arctic(speed_m_s=kn * KNOT, **RIGID), PressureLaw(c1_pa=C1), [0.0])
        ri.append(d["ratio_irreversible"][0])
        rt.append(d["ratio_two_way"][0])
    assert max(ri) / min(ri) < 1.10
    assert max(rt) / min(rt) > 1.30


def test_arctic_kappa_05_two_way_vs_irreversible():
    """M.V. ARCTIC (rigid hull, as the report's numerical model), kappa 0.5, 4 kn, keq-linear contact
    (C2 = 0.5 law with C1 chosen so that keq in series with k_ice = 20 GN/m is 0.5 rho_w g Awp):
    docs/theory.md about 39.5 MN two-way, 35.4 MN irreversible; 5 % allowed, 1 % asserted (observed 39.51 /
    35.43 MN). Irreversible is lower. With one bending mode (lambda 25): 38.99 / 34.44 MN."""
    params = arctic(kappa=0.5, **RIGID)
    keq = 0.5 * RHO_W * G * 3900.0
    law = PressureLaw.linear_from_keq(keq, params.waterline_angle_rad, params.stem_angle_rad)
    two = simulate_ram(params, law, crushing="two-way")
    irr = simulate_ram(params, law, crushing="irreversible")
    print(f"kappa 0.5, 4 kn: two-way {two.fmax_n / 1e6:.2f} MN, irreversible {irr.fmax_n / 1e6:.2f} MN")
    assert two.analytical_keq_n_m == pytest.approx(keq, rel=1e-12)
    assert two.fmax_n / 1e6 == pytest.approx(39.5, rel=0.01)
    assert irr.fmax_n / 1e6 == pytest.approx(35.4, rel=0.01)
    assert irr.fmax_n < two.fmax_n


def test_batch_rk4_equals_single_rk4_exactly():
    """A batch over speed and C2 reproduces single RK4 runs with the same dt bit for bit."""
    speeds = np.array([2.0, 5.0, 9.0]) * KNOT
    c2 = np.array([0.5, 0.0, 0.3])
    law = PressureLaw(c1_pa=C1, c2=c2)
    dt = 0.004
    for crushing in ("irreversible", "two-way"):
        b = simulate_ram_batch(arctic(speed_m_s=speeds), law, crushing=crushing, dt_s=dt)
        for i in range(3):
            r = simulate_ram(arctic(speed_m_s=speeds[i]), PressureLaw(c1_pa=C1, c2=float(c2[i])),
                             crushing=crushing, method="rk4", dt_s=dt)
            assert b.fmax_n[i] == r.fmax_n
            assert b.time_of_max_s[i] == r.time_of_max_s
            assert b.contact_end_s[i] == r.contact_end_s
            assert b.n_contacts[i] == r.n_contacts


def test_contact_split_closed_forms_and_newton():
    """a u^n + k u = k delta: closed forms (n = 1, 2) and Newton (other n) solve it to rounding."""
    a, k = 3.0e6, 20.0e9
    for n in (1.0, 2.0, 1.4, 0.6, 0.2):
        for d in (1e-8, 1e-3, 0.5, 4.0):
            f = float(load_force_n(d, a, n, k))
            assert f + k * (f / a) ** (1.0 / n) == pytest.approx(k * d, rel=1e-14)
    assert float(load_force_n(-1.0, a, 1.0, k)) == 0.0


def test_constant_pressure_is_c2_zero():
    """Constant pressure p0 on the nominal area (eq 9) is the C2 = 0 power law."""
    p = arctic(**RIGID)
    f0 = simulate_ram(p, PressureLaw(c1_pa=1e6, kind="constant")).fmax_n
    f1 = simulate_ram(p, PressureLaw(c1_pa=1e6, c2=0.0)).fmax_n
    assert f0 == f1


def test_combined_bow_heave_option_fig30():
    """The combined bow-heave DOF (Fig 30) is an approximation: within 15 % of heave + pitch."""
    p = arctic(**RIGID)
    sep = simulate_ram(p, PressureLaw(c1_pa=C1), crushing="two-way")
    comb = simulate_ram(p, PressureLaw(c1_pa=C1), crushing="two-way", bow_dof="combined")
    assert comb.fmax_n == pytest.approx(sep.fmax_n, rel=0.15)


def test_bounce_period_arctic():
    """Elastic bounce period 2 pi / sqrt(k_ice sum(-f g / m)): docs/theory.md's 0.18 s for M.V. ARCTIC with a
    rigid hull (2 %); the first bending mode adds bow compliance, 0.14 s."""
    t1 = float(bounce_period_s(build_dof(arctic()), 20e9)[0])
    t0 = float(bounce_period_s(build_dof(arctic(**RIGID)), 20e9)[0])
    assert t0 == pytest.approx(0.18, rel=0.02)
    assert t1 == pytest.approx(0.1396, rel=0.01)


@pytest.mark.parametrize(
    "law, kw, field",
    [
        (PressureLaw(c1_pa=C1, c2=1.0), {}, "law.c2"),
        (PressureLaw(c1_pa=C1, c2=-0.1), {}, "law.c2"),
        (PressureLaw(c1_pa=-1.0), {}, "law.c1_pa"),
        (PressureLaw(c1_pa=0.0, kind="constant"), {}, "law.pressure_pa"),
        (PressureLaw(c1_pa=C1), {"method": "rk4", "dt_s": 0.05}, "dt_s"),
        (PressureLaw(c1_pa=C1), {"crushing": "elastic"}, "crushing"),
    ],
)
def test_validation_errors(law, kw, field):
    with pytest.raises(PhysicalInputError) as e:
        simulate_ram(arctic(), law, **kw)
    assert e.value.field == field


@pytest.mark.parametrize("method", ["adaptive", "rk4"])
def test_duration_cap_raises(method):
    """A ram that cannot end within max_time_s raises NumericalRamError (a PhysicalInputError)."""
    with pytest.raises(NumericalRamError) as e:
        simulate_ram(arctic(), PressureLaw(c1_pa=C1), method=method, max_time_s=2.0)
    assert e.value.field == "max_time_s"
