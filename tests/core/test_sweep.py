"""core.studies.sweep.headon_sweep against single-case solutions and the printed formulas (issue 18).

A sweep is one vectorised call; each point must equal the single-case analytical solution
(core.headon.analytical.solve_headon, uniform modes: a separate code path) at 1e-9 relative, the
eq 61 value typed here, eq 13's vertical force G_mu1 F_n, and the eq 70 correction from eqs 65-69
typed here. Frequencies come sorted ascending with their amplitudes and residues in the same order.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from core.constants import G, RHO_W
from core.headon.analytical import CrushingLaw, solve_headon
from core.studies.sweep import headon_sweep
from tests.conftest import arctic

REL = 1e-9
SPEEDS = np.array([2.0, 3.5, 6.0])
STEMS = np.radians([22.0, 30.0, 38.0])


def eq61(kappa, beta, m, awp, v):
    """Eq 61: 0.766 kappa^0.4 sin^0.2 beta sqrt(M rho_w g Awp) v."""
    return 0.766 * kappa**0.4 * math.sin(beta) ** 0.2 * math.sqrt(m * RHO_W * G * awp) * v


def eq70_factor(c1, c2, alpha, beta, m, dx, v):
    """Eqs 7, 64-70 typed: T_n = 1/2 M (1 + dx)(v sin b)^2, N = sqrt(tan^2 a + sin^2 b),
    a(C2) = C1 (2 tan a / N) (N / (2 sin^2 b cos b))^(1 - C2), u = ((3 - 2C2) T_n / a)^(1/(3 - 2C2)),
    F = a u^(2 - 2C2); r = F(C2) / F(0.5)."""
    t_n = 0.5 * m * (1 + dx) * (v * math.sin(beta)) ** 2
    n = math.sqrt(math.tan(alpha) ** 2 + math.sin(beta) ** 2)

    def fmax(c):
        a = c1 * (2 * math.tan(alpha) / n) * (n / (2 * math.sin(beta) ** 2 * math.cos(beta))) ** (1 - c)
        e = 3 - 2 * c
        return a * ((e * t_n / a) ** (1 / e)) ** (2 - 2 * c)

    return fmax(c2) / fmax(0.5)


def rel(a, b):
    return abs(a / b - 1)


@pytest.mark.parametrize("field, values", [("speed_m_s", SPEEDS), ("stem_angle_rad", STEMS)])
def test_sweep_points_equal_single_case_solutions_and_eq61(field, values):
    base = arctic()
    s = headon_sweep(replace(base, **{field: values}))
    assert s["fmax_n"].shape == (values.size,)
    for i, v in enumerate(values):
        p = replace(base, **{field: float(v)})
        one = solve_headon(p, mass_distribution="uniform")
        assert rel(s["fmax_n"][i], one.fmax_n) < REL
        assert rel(s["fmax_vertical_n"][i], one.fmax_vertical_n) < REL
        assert rel(s["time_of_max_s"][i], one.time_of_max_s) < REL
        assert rel(s["contact_end_s"][i], float(one.peak.contact_end_s[0])) < REL
        assert rel(s["kappa"][i], float(one.system.kappa[0])) < REL
        kappa = p.keq_n_m / (RHO_W * G * p.waterplane_area_m2)  # eq 52
        assert rel(s["kappa"][i], kappa) < REL
        assert rel(s["one_line_fmax_n"][i], eq61(kappa, p.stem_angle_rad, p.mass_kg, p.waterplane_area_m2,
                                                 p.speed_m_s)) < REL
        assert s["c2_factor"][i] == 1.0 and s["c2_corrected_fmax_n"][i] == s["fmax_n"][i]
        f_sorted = np.sort(np.asarray(one.modal.omega_j[0])) / (2 * np.pi)
        assert np.allclose(s["frequency_hz"][i], f_sorted, rtol=REL, atol=0)


def test_sweep_frequencies_ascend_with_their_residues_and_amplitudes_in_the_same_order():
    """The (n, J) arrays are reordered together: each residue and amplitude stays with its frequency."""
    base = arctic()
    s = headon_sweep(replace(base, speed_m_s=SPEEDS))
    one = solve_headon(replace(base, speed_m_s=float(SPEEDS[1])), mass_distribution="uniform")
    om = np.asarray(one.modal.omega_j[0])
    order = np.argsort(om)
    assert np.all(np.diff(s["frequency_hz"][1]) > 0)
    assert np.allclose(s["residue"][1], np.asarray(one.modal.a_j[0])[order], rtol=REL, atol=0)
    assert np.allclose(s["amplitude_report"][1], np.asarray(one.modal.amplitude_report[0])[order], rtol=REL, atol=0)
    assert s["frequency_hz"].shape == s["residue"].shape == s["amplitude_report"].shape == (SPEEDS.size, om.size)


@pytest.mark.parametrize("c2", [0.3, 0.5, 0.7])
def test_sweep_c2_correction_is_eq70_for_a_pressure_area_law(c2):
    """C1 = 3 MPa: c2_factor = eq 70 typed here at each speed, c2_corrected = factor x Fmax."""
    base = arctic()
    c1 = 3.0e6
    s = headon_sweep(replace(base, speed_m_s=SPEEDS), crushing=CrushingLaw(c1_pa=c1, c2=c2))
    for i, v in enumerate(SPEEDS):
        r = eq70_factor(c1, c2, base.waterline_angle_rad, base.stem_angle_rad, base.mass_kg, base.added_mass_surge, v)
        assert rel(s["c2_factor"][i], r) < REL
        assert rel(s["c2_corrected_fmax_n"][i], r * s["fmax_n"][i]) < REL
    assert (abs(s["c2_factor"] - 1) < 1e-12).all() == (c2 == 0.5)


def test_sweep_of_c2_alone_broadcasts_the_one_ship_solution():
    """A sweep of the crushing law only (C2 array, scalar ship): n = len(C2) points, the same Fmax at each,
    the factor of eq 70 per C2."""
    base = arctic()
    c2s = np.array([0.2, 0.5, 0.8, 0.9])
    s = headon_sweep(base, crushing=CrushingLaw(c1_pa=2.0e6, c2=c2s))
    one = solve_headon(base, mass_distribution="uniform")
    assert s["fmax_n"].shape == (c2s.size,) and s["frequency_hz"].shape[0] == c2s.size
    assert all(rel(f, one.fmax_n) < REL for f in s["fmax_n"])
    for i, c2 in enumerate(c2s):
        r = eq70_factor(2.0e6, c2, base.waterline_angle_rad, base.stem_angle_rad, base.mass_kg, base.added_mass_surge,
                        base.speed_m_s)
        assert rel(s["c2_factor"][i], r) < REL


def _table():
    """A tabulated mass distribution (x/L, mass [kg/m], breadth [m]): heavier amidships."""
    x = np.linspace(0.0, 1.0, 11)
    return (x, 1.0 + 0.8 * np.sin(np.pi * x), np.full_like(x, 30.0))


@pytest.mark.parametrize("mass_distribution", ["consistent", "tabulated"])
def test_sweep_passes_the_mass_distribution_and_table_to_the_modes(mass_distribution):
    """The consistent and tabulated distributions change the bending modes (docs/theory.md §3): the sweep's
    points equal solve_headon with the same distribution and table (1e-9), and differ from uniform modes."""
    base = arctic()
    table = _table() if mass_distribution == "tabulated" else None
    s = headon_sweep(replace(base, speed_m_s=SPEEDS[:2]), mass_distribution=mass_distribution, table=table)
    u = headon_sweep(replace(base, speed_m_s=SPEEDS[:2]))
    for i, v in enumerate(SPEEDS[:2]):
        one = solve_headon(replace(base, speed_m_s=float(v)), mass_distribution=mass_distribution, table=table)
        assert rel(s["fmax_n"][i], one.fmax_n) < REL
        assert np.allclose(s["frequency_hz"][i], np.sort(np.asarray(one.modal.omega_j[0])) / (2 * np.pi), rtol=REL, atol=0)
    assert not np.allclose(s["frequency_hz"], u["frequency_hz"], rtol=1e-6, atol=0)
