"""Tests of the 3D shoulder-impact (Sii) model and the 1D energy (Popov) estimate.

TP 12734E section 4, docs/theory.md §7, docs/theory-shoulder.md. Run with ``pytest -s`` to see
the Table-6 comparison table.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from scipy.integrate import quad

from core.constants import RHO_W
from core.shoulder import (
    ShoulderCase,
    ShoulderInputError,
    SimulationCancelled,
    popov_estimate,
    report_hull_case,
    simulate,
    simulate_adaptive,
    simulate_batch,
    stable_dt_bound_s,
)
from core.shoulder.geometry import circular_edge_area_m2, plate_geometry, ship_derived

# Report data, TP 12734E Table 6 (p. 4-15): run, L [m], alpha [deg], beta_n [deg], h_ice [m],
# R_ice [m], v0 [m/s], p_cr [kPa], Fmax [MN]. (Appendix C prints 6.033 MN for run 10 where
# Table 6 has 6.33; Table 6 is used.)
TABLE6 = [
    (1, 100, 40, 75, 3, 50, 5, 100, 5.8),
    (2, 75, 40, 75, 3, 50, 5, 100, 8.35),
    (3, 150, 40, 75, 3, 50, 5, 100, 12.7),
    (4, 200, 40, 75, 3, 50, 5, 100, 20.0),
    (5, 100, 30, 75, 3, 50, 5, 100, 4.53),
    (6, 100, 50, 75, 3, 50, 5, 100, 7.07),
    (7, 100, 40, 65, 3, 50, 5, 100, 5.81),
    (8, 100, 40, 55, 3, 50, 5, 100, 5.81),
    (9, 100, 40, 75, 5, 50, 5, 100, 5.78),
    (10, 100, 40, 75, 10, 50, 5, 100, 6.33),
    (11, 100, 40, 75, 3, 100, 5, 100, 6.49),
    (12, 100, 40, 75, 3, 150, 5, 100, 7.08),
    (13, 100, 40, 75, 3, 50, 6, 100, 7.79),
    (14, 100, 40, 75, 3, 50, 7, 100, 17.47),
    (15, 150, 30, 55, 10, 100, 5, 50, 17.2),
    (16, 200, 30, 55, 10, 100, 5, 50, 27.1),
    (17, 100, 30, 55, 10, 50, 5, 50, 8.46),
]


def _case(row, **opts) -> ShoulderCase:
    _, L, a, b, h, R, v, p, _ = row
    return report_hull_case(L, a, b, h, R, v, p, **opts)


@pytest.fixture(scope="module")
def table6():
    """The 17 runs of Table 6 in one vectorised RK4 batch (dt 0.005 s, 15 s), defaults only."""
    cases = [_case(r) for r in TABLE6]
    return cases, simulate_batch(cases)


def _table(cases, results) -> tuple[str, list[float]]:
    lines = [
        "run  L[m] a  b_n  h   R    v  p[kPa] | report  model  ratio | t_max[s] peaks roll@Fmax roll_max[deg] | 1D[MN] 1st[MN]",
    ]
    ratios = []
    for row, c, r in zip(TABLE6, cases, results):
        ratio = r.fmax_n / 1e6 / row[8]
        ratios.append(ratio)
        pe = popov_estimate(c)
        roll_at = math.degrees(r.ship_motion[int(np.argmin(np.abs(r.time_s - r.time_of_max_s))), 3])
        lines.append(
            f"{row[0]:3d} {row[1]:5d} {row[2]:2d} {row[3]:3d} {row[4]:3d} {row[5]:4d} {row[6]:2d} {row[7]:5d} |"
            f" {row[8]:6.2f} {r.fmax_n / 1e6:6.2f} {ratio:6.2f} | {r.time_of_max_s:6.2f} {r.n_contact_peaks:5d}"
            f" {roll_at:8.1f} {math.degrees(r.max_roll_rad):8.1f} | {pe.fmax_n / 1e6:6.2f} {r.first_peak_n / 1e6:6.2f}"
        )
    lines.append(f"median ratio {np.median(ratios):.3f}, min {min(ratios):.3f}, max {max(ratios):.3f}")
    return "\n".join(lines), ratios


def test_table6_seventeen_runs_median_and_factor_two(table6):
    """Table 6 (17 runs, report hull Cb 0.8, L/B 7.5, T = L/20): median ratio model/report within
    [0.8, 1.25] and every run within a factor of 2 (0.5 <= ratio <= 2). No per-run tuning."""
    cases, results = table6
    text, ratios = _table(cases, results)
    print("\nTP 12734E Table 6 vs model (defaults of docs/theory.md §7)\n" + text)
    med = float(np.median(ratios))
    assert 0.8 <= med <= 1.25, "median out of [0.8, 1.25]\n" + text
    assert all(0.5 <= q <= 2.0 for q in ratios), "a run is outside a factor of 2\n" + text


def test_table6_hull_reproduces_appendix_c_displacements():
    """Cb 0.8, L/B 7.5, T = L/20, rho_w 1025 give Appendix C's 2310/5467/18450/43730 t within 0.2 %."""
    for L, disp_t in ((75, 2310.0), (100, 5467.0), (150, 18450.0), (200, 43730.0)):
        sd = ship_derived(L, L / 7.5, L / 20, 0.8, rho_w=RHO_W, g=9.81)
        assert abs(sd.mass_kg / 1e3 / disp_t - 1.0) < 2e-3, (L, sd.mass_kg / 1e3)


def test_hydrostatics_of_the_100m_ship_match_theory_values():
    """docs/theory-shoulder.md §2, L = 100 m: m 5467 t, KB 2.63 m, KG 3.81 m, GM_T 1.23 m, GM_L 134 m,
    K_z 11.6 MN/m, K_phi 65.7 MNm/rad, K_theta 7.21 GNm/rad, roll period 6.6 s (to 1 %)."""
    sd = ship_derived(100, 100 / 7.5, 5, 0.8, rho_w=RHO_W, g=9.81)
    roll_t = 2 * math.pi * math.sqrt(sd.i_roll_kg_m2 * 1.2 / sd.k_roll_n_m_rad)
    got = dict(m=sd.mass_kg / 1e6, kb=sd.kb_m, kg=sd.kg_m, gmt=sd.gm_t_m, gml=sd.gm_l_m, kz=sd.k_heave_n_m / 1e6,
               kphi=sd.k_roll_n_m_rad / 1e6, kth=sd.k_pitch_n_m_rad / 1e9, t=roll_t)
    want = dict(m=5.467, kb=2.63, kg=3.81, gmt=1.23, gml=134, kz=11.6, kphi=65.7, kth=7.21, t=6.6)
    for k in want:
        assert abs(got[k] / want[k] - 1) < 0.01, (k, got[k], want[k])


def test_plate_normal_from_three_reference_points_equals_closed_form():
    """n = (Q-P) x (R-P) (section 4.3.5) equals (sin a cos b, cos a cos b, -sin b) to 1e-14;
    the floe starts just touching (zeta = 0) at the floe-top level."""
    for a_deg, b_deg in ((40, 75), (30, 55), (50, 65), (10, 20)):
        a, b = math.radians(a_deg), math.radians(b_deg)
        pg = plate_geometry(100, 13.33, 5, 3.81, a, b, 50, 3, 0.37)
        want = (math.sin(a) * math.cos(b), math.cos(a) * math.cos(b), -math.sin(b))
        assert np.allclose(pg.normal_body, want, atol=1e-14, rtol=0)
        # C0 on the plate, floe-top level 0.37 m above the waterline
        c0, p = np.array(pg.touch_point_m), np.array(pg.point_body_m)
        assert abs(np.dot(np.array(pg.normal_body), c0 - p)) < 1e-12
        assert abs(c0[2] - p[2] - 0.37) < 1e-12
    r = simulate(_case(TABLE6[0]), duration_s=0.01)
    assert abs(r.penetration_m[0]) < 1e-12 and r.force_n[0] == 0.0


def test_rk4_matches_adaptive_solver_within_one_percent():
    """Fmax of the fixed-step RK4 (dt 0.005 s) and of solve_ivp DOP853 (rtol 1e-8) agree within
    1 % for runs 1, 8 and 17; the first peaks too."""
    msgs = []
    for row in (TABLE6[0], TABLE6[7], TABLE6[16]):
        c = _case(row)
        r4, ra = simulate(c), simulate_adaptive(c)
        d = ra.fmax_n / r4.fmax_n - 1.0
        d1 = ra.first_peak_n / r4.first_peak_n - 1.0
        msgs.append(f"run {row[0]}: RK4 {r4.fmax_n / 1e6:.4f} MN, adaptive {ra.fmax_n / 1e6:.4f} MN, diff {d:+.2e}, first-peak diff {d1:+.2e}")
        assert abs(d) < 0.01 and abs(d1) < 0.01, msgs[-1]
    print("\n" + "\n".join(msgs))


def test_energy_balance_closes_within_1e_3(table6):
    """E0 = kinetic + hydrostatic + contact (crushing + elastic layer) work + drag work, to 1e-3 of
    the initial kinetic energy, for all 17 runs (RK4, dt 0.005 s)."""
    _, results = table6
    res = [abs(r.energy_residual) for r in results]
    print(f"\nenergy residual: max {max(res):.2e} over the 17 runs")
    assert max(res) < 1e-3, res
    # E0 is mostly the ship's surge energy that it keeps; check against the transferred energy too
    rel = [abs(r.energy_residual * r.initial_energy_j) / r.contact_work_j for r in results]
    print(f"energy residual / contact work: max {max(rel):.2e}")
    assert max(rel) < 1e-3, rel
    r = results[0]
    assert r.contact_work_j > popov_estimate(_case(TABLE6[0])).energy_j


def test_energy_balance_with_friction_and_other_options():
    """The balance (1e-3) also closes with friction, the 'onset' layer, an angular edge, C1/C2."""
    base = TABLE6[0]
    cases = [
        _case(base, friction=0.15),
        _case(base, elastic_layer="onset"),
        _case(base, edge="angular", edge_angle_rad=math.radians(120)),
        _case(base, pressure_c1_pa=1.0e6, pressure_c2=0.4),
    ]
    for r in simulate_batch(cases, duration_s=8.0):
        assert abs(r.energy_residual) < 1e-3, r.energy_residual
        assert r.fmax_n > 0


def test_first_impact_peak_equals_1d_popov_estimate_within_10_percent(table6):
    """Where the first impact is a separate peak (the force falls below half of it before rising
    above it, and it is not the overall maximum), it equals the 1D energy estimate within 10 %.
    The Popov time of max (power-law estimate) is within 25 % of the first peak's time."""
    cases, results = table6
    lines, checked = [], 0
    for row, c, r in zip(TABLE6, cases, results):
        pe = popov_estimate(c)
        sep = r.first_peak_separate and r.first_peak_time_s < r.time_of_max_s
        d = r.first_peak_n / pe.fmax_n - 1.0
        dt = r.first_peak_time_s / pe.time_of_max_s - 1.0
        lines.append(f"run {row[0]:2d}: first {r.first_peak_n / 1e6:6.3f} MN at {r.first_peak_time_s:5.2f} s, 1D {pe.fmax_n / 1e6:6.3f} MN at {pe.time_of_max_s:5.2f} s, diff {d:+.3f}, time diff {dt:+.3f}, separate {sep}")
        if sep:
            checked += 1
            assert abs(d) < 0.10, lines[-1]
            assert abs(dt) < 0.25, lines[-1]
    print("\n" + "\n".join(lines))
    assert checked >= 10, "\n".join(lines)


def test_popov_estimate_solves_its_energy_equation_and_is_fast():
    """int_0^zeta_m p A dzeta = 1/2 M_e v_n^2 to 1e-6 (scipy quad); F ~ v^1.2 at small h_l/R
    (power law A ~ zeta^1.5) within 1 %; one estimate takes < 2 ms."""
    c = _case(TABLE6[0])
    pe = popov_estimate(c)
    b = c.normal_frame_angle_rad
    w, _ = quad(lambda z: c.crushing_pressure_pa * circular_edge_area_m2(z / math.cos(b), c.floe_radius_m, math.sin(b)), 0, pe.penetration_m, epsabs=0, epsrel=1e-12)
    assert abs(w / pe.energy_j - 1) < 1e-6
    assert abs(pe.normal_speed_m_s - 5 * math.sin(math.radians(40)) * math.cos(math.radians(75))) < 1e-12
    big = report_hull_case(100, 40, 75, 3, 5000, 5, 100)  # h_l << R
    f1 = popov_estimate(big).fmax_n
    f2 = popov_estimate(report_hull_case(100, 40, 75, 3, 5000, 10, 100)).fmax_n
    assert abs(math.log(f2 / f1) / math.log(2) - 1.2) < 0.012
    n = 200
    t0 = time.perf_counter()
    for _ in range(n):
        popov_estimate(c)
    assert (time.perf_counter() - t0) / n < 2e-3


def test_batch_and_single_runs_give_identical_results():
    """A batch with mixed options gives bit-identical histories and scalars to single runs."""
    cases = [
        _case(TABLE6[0]),
        _case(TABLE6[14], friction=0.1),
        _case(TABLE6[4], edge="angular"),
        _case(TABLE6[7], pressure_c1_pa=1.5e6, pressure_c2=0.5, elastic_layer="onset"),
    ]
    batch = simulate_batch(cases, duration_s=6.0)
    for c, rb in zip(cases, batch):
        rs = simulate(c, duration_s=6.0)
        for name in ("time_s", "force_n", "ship_motion", "floe_motion", "contact_point_hull_m", "penetration_m", "final_state"):
            assert np.array_equal(getattr(rb, name), getattr(rs, name), equal_nan=True), name
        for name in ("fmax_n", "time_of_max_s", "n_contact_peaks", "max_penetration_m", "first_peak_n", "energy_residual"):
            assert getattr(rb, name) == getattr(rs, name), name


def test_options_run_and_move_fmax_the_expected_way():
    """Every docs/theory.md option runs; C1 = p_cr with C2 = 0 is the constant-pressure law exactly; the
    plate cut at the shoulder lowers Fmax (docs/theory.md: about 3x)."""
    row = TABLE6[0]
    names = ["base", "horizontal", "onset", "literal", "angular", "c1c2_equiv", "aft_limit", "mu0.1", "tcap", "project", "y_frac0.5", "no_drag"]
    cases = [
        _case(row),
        _case(row, beta_convention="horizontal"),
        _case(row, elastic_layer="onset"),
        _case(row, area_mode="literal"),
        _case(row, edge="angular"),
        _case(row, pressure_c1_pa=100e3, pressure_c2=0.0),
        _case(row, plate_aft_limit=True),
        _case(row, friction=0.1),
        _case(row, thickness_cap=True),
        _case(row, project_zmax=True),
        _case(row, y_frac=0.5),
        _case(row, ship_drag=False, ice_drag=False),
    ]
    res = dict(zip(names, simulate_batch(cases)))
    f = {k: v.fmax_n for k, v in res.items()}
    print("\n" + "  ".join(f"{k} {v / 1e6:.2f}" for k, v in f.items()))
    assert all(np.isfinite(v) and v > 0 for v in f.values()), f
    assert np.array_equal(res["c1c2_equiv"].force_n, res["base"].force_n)
    assert f["aft_limit"] < 0.7 * f["base"]
    assert abs(f["project"] / f["base"] - 1) < 0.01
    assert abs(f["no_drag"] / f["base"] - 1) < 0.05


def test_contact_point_starts_at_the_impact_point_and_moves_aft(table6):
    """The contact track starts at C0 (0.75 of the half-beam, x = L/2 - y/tan a) and moves aft
    ("repeated force peaks at locations successively aft", section 4.5)."""
    _, results = table6
    r = results[0]
    i = np.nonzero(np.isfinite(r.contact_point_hull_m[:, 0]))[0]
    x0 = 50 - 0.75 * (100 / 7.5 / 2) / math.tan(math.radians(40))
    assert abs(r.contact_point_hull_m[i[0], 0] - x0) < 1.5  # C0 is offset outward by f tan(b_n)
    assert r.contact_point_hull_m[i[-1], 0] < x0 - 10
    assert r.time_s.size <= 2001 and r.ship_motion.shape == (r.time_s.size, 6) and r.floe_motion.shape == (r.time_s.size, 3)


@pytest.mark.parametrize(
    "changes, field",
    [
        (dict(waterline_angle_rad=0.0), "ship.waterline_angle_deg"),
        (dict(waterline_angle_rad=math.radians(90)), "ship.waterline_angle_deg"),
        (dict(normal_frame_angle_rad=math.radians(95)), "ship.normal_frame_angle_deg"),
        (dict(normal_frame_angle_rad=-0.1), "ship.normal_frame_angle_deg"),
        (dict(speed_m_s=0.0), "speed_m_s"),
        (dict(floe_radius_m=-1.0), "ice.floe_radius_m"),
        (dict(thickness_m=0.0), "ice.thickness_m"),
        (dict(displacement_kg=5.0e6), "ship.block_coefficient"),
        (dict(initial_gap_m=100.0), "ice.initial_gap_m"),
        (dict(y_frac=1.5), "options.impact_point_fraction"),
        (dict(elastic_layer="soft"), "options.elastic_layer"),
        (dict(pressure_c1_pa=1e6, pressure_c2=1.0), "ice.pressure_exponent_c2"),
    ],
)
def test_invalid_inputs_raise_shoulder_input_error_naming_the_field(changes, field):
    """ShoulderInputError (a ValueError) with .field naming the input."""
    from dataclasses import replace

    c = replace(_case(TABLE6[0]), **changes)
    with pytest.raises(ShoulderInputError) as ei:
        simulate(c)
    assert ei.value.field == field
    assert isinstance(ei.value, ValueError)


def test_run_limits_dt_bound_and_caps():
    """dt above the stable bound, duration > 600 s and > 2e6 steps are refused."""
    c = _case(TABLE6[0])
    bound = stable_dt_bound_s(c)
    assert 0.005 < bound < 1.0
    with pytest.raises(ShoulderInputError) as e1:
        simulate(c, dt_s=1.5 * bound)
    assert e1.value.field == "simulation.dt_s"
    with pytest.raises(ShoulderInputError) as e2:
        simulate(c, duration_s=601.0)
    assert e2.value.field == "simulation.duration_s"
    with pytest.raises(ShoulderInputError) as e3:
        simulate(c, dt_s=1e-4, duration_s=300.0)  # 3e6 steps
    assert e3.value.field == "simulation.duration_s"
    with pytest.raises(ShoulderInputError) as e4:
        simulate_batch([c, replace_angle(c)])
    assert e4.value.field == "ship.waterline_angle_deg" and "case 1" in str(e4.value)


def replace_angle(c):
    from dataclasses import replace

    return replace(c, waterline_angle_rad=2.0)


def test_progress_callback_and_cooperative_cancellation():
    """progress() gets increasing fractions ending at 1.0; should_cancel() -> True raises
    SimulationCancelled (RK4 and adaptive)."""
    c = _case(TABLE6[0])
    seen = []
    simulate(c, duration_s=1.0, progress=seen.append, progress_every=20)
    assert seen[-1] == 1.0 and all(b >= a for a, b in zip(seen, seen[1:])) and len(seen) >= 10
    calls = []

    def cancel():
        calls.append(1)
        return len(calls) >= 3

    with pytest.raises(SimulationCancelled):
        simulate(c, duration_s=5.0, should_cancel=cancel, progress_every=50)
    assert len(calls) == 3
    with pytest.raises(SimulationCancelled):
        simulate_adaptive(c, duration_s=5.0, should_cancel=lambda: True)


def test_table6_hull_displacement_input_equals_block_coefficient_input():
    """Giving the displacement instead of Cb gives the same run."""
    from dataclasses import replace

    c = _case(TABLE6[0])
    m = 0.8 * 100 * (100 / 7.5) * 5 * RHO_W
    c2 = replace(c, block_coefficient=None, displacement_kg=m)
    a, b = simulate(c, duration_s=2.0), simulate(c2, duration_s=2.0)
    assert abs(a.fmax_n / b.fmax_n - 1) < 1e-12


def test_table6_trends_of_figs_49_to_53(table6):
    """Figs 49-53 directions (docs/theory.md 8): Fmax rises with L (>= 100 m), alpha and speed; the
    thickness effect is weak (runs 1, 9, 10 within 25 % of each other)."""
    _, results = table6
    f = {row[0]: r.fmax_n for row, r in zip(TABLE6, results)}
    assert f[1] < f[3] < f[4]  # L 100, 150, 200 m
    assert f[5] < f[1] < f[6]  # alpha 30, 40, 50 deg
    assert f[1] < f[13] < f[14]  # v0 5, 6, 7 m/s
    h = [f[1], f[9], f[10]]
    assert max(h) / min(h) < 1.25


from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


# The speed property of the 1D estimate (non-decreasing, strict until the area saturates at
# h_l = R) is in test_popov_closed_forms.py.


@settings(max_examples=40, deadline=None)
@given(a=st.one_of(st.floats(-180, 0), st.floats(90, 400)), which=st.sampled_from(["waterline", "frame"]))
def test_any_angle_outside_0_90_is_refused(a, which):
    """Angles outside (0, 90) deg raise ShoulderInputError naming the field."""
    kw = dict(waterline_angle_deg=40, normal_frame_angle_deg=75)
    kw["waterline_angle_deg" if which == "waterline" else "normal_frame_angle_deg"] = a
    c = report_hull_case(100, kw["waterline_angle_deg"], kw["normal_frame_angle_deg"], 3, 50, 5, 100)
    with pytest.raises(ShoulderInputError) as ei:
        simulate(c, duration_s=0.1)
    assert ei.value.field == f"ship.{'waterline_angle_deg' if which == 'waterline' else 'normal_frame_angle_deg'}"


def test_thickness_cap_is_exact_strip_area_and_inactive_in_table6(table6):
    """thickness_cap: where the crushed depth down the floe side exceeds h the patch is the strip
    between the top and bottom chords. In Table 6 (default convention) the crush reaches the floe
    bottom only in runs 8 and 14 and away from Fmax: the option moves no Fmax by more than 1 %;
    for a near-vertical side (beta_n 10 deg) the uncapped eq 91 gives several times the capped
    force."""
    cases, results = table6
    capped = simulate_batch([replace_cap(c) for c in cases])
    chg = [b.fmax_n / a.fmax_n - 1 for a, b in zip(results, capped)]
    print("\nthickness cap, Fmax change per run:", " ".join(f"{x:+.4f}" for x in chg))
    print("max side depth / h per run:", " ".join(f"{r.max_side_depth_ratio:.2f}" for r in results))
    assert max(abs(x) for x in chg) < 0.01
    c = report_hull_case(100, 60, 10, 3, 50, 5, 100)
    a = simulate(c, duration_s=6.0)
    b = simulate(replace_cap(c), duration_s=6.0)
    assert a.max_side_depth_ratio > 1.0
    assert b.fmax_n < 0.5 * a.fmax_n
    assert abs(b.energy_residual) < 1e-3


def replace_cap(c):
    from dataclasses import replace

    return replace(c, thickness_cap=True)
