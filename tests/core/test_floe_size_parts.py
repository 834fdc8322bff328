"""core.studies.floe_size: the distributions, the input checks and the exceedance algebra (issue 18).

The CDFs and quantile ends are the module docstring's formulas typed here (1e-12). The design-force
algebra is checked with a stand-in Fmax(D) (headon_sweep replaced by a typed function, so the
expected numbers follow from the docstring: P1(F > f) = probability of the sizes whose Fmax exceeds f,
P(max > f) = 1 - (1 - P1)^N) -- including a non-monotone Fmax(D), which the head-on model does not
produce for these cases -- and the real model once for the grid and the infinite-ice value.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import core.studies.floe_size as fs
from core.headon.analytical import solve_headon
from core.headon.system import FloeParams, PhysicalInputError
from core.studies.floe_size import FloeSizeDistribution, floe_size_design_force
from tests.conftest import arctic

H = 5.0
BASE = arctic(floe=FloeParams(diameter_m=100.0, thickness_m=H))
D = np.array([5.0, 10.0, 37.0, 150.0, 800.0, 5000.0])


def test_exponential_and_power_law_cdfs_are_the_docstring_formulas():
    """exponential: 1 - exp(-(d - d_min)/(mean - d_min)); power law: 1 - (d/d_min)^-a; 0 below d_min."""
    e = FloeSizeDistribution("exponential", d_min_m=10.0, mean_m=150.0)
    p = FloeSizeDistribution("power_law", d_min_m=10.0, exponent=1.5)
    want_e = [0.0 if d < 10 else 1 - math.exp(-(d - 10) / 140) for d in D]
    want_p = [0.0 if d < 10 else 1 - (d / 10) ** -1.5 for d in D]
    assert np.allclose(e.cdf(D), want_e, rtol=1e-12, atol=1e-15)
    assert np.allclose(p.cdf(D), want_p, rtol=1e-12, atol=1e-15)
    assert e.upper_m() == pytest.approx(10 + 140 * math.log(1e9), rel=1e-12)
    assert p.upper_m() == pytest.approx(10 * 1e9 ** (1 / 1.5), rel=1e-12)


def test_truncated_cdf_is_renormalised_and_one_from_d_max():
    """d_max: F(d)/F(d_max) below d_max, 1 at and above it; the grid ends at d_max."""
    e = FloeSizeDistribution("exponential", d_min_m=10.0, mean_m=150.0, d_max_m=800.0)
    f = lambda d: 1 - math.exp(-(max(d, 10) - 10) / 140)  # noqa: E731
    want = [1.0 if d >= 800 else f(d) / f(800) for d in D]
    assert np.allclose(e.cdf(D), want, rtol=1e-12, atol=1e-15)
    assert e.cdf(800.0) == 1.0 and e.upper_m() == 800.0
    assert e.cdf_untruncated(150.0) == pytest.approx(f(150), rel=1e-12)


def test_tabulated_cdf_interpolates_and_ignores_d_max():
    t = FloeSizeDistribution("tabulated", d_min_m=10.0, diameters_m=(10.0, 50.0, 200.0, 1000.0),
                             cumulative=(0.0, 0.5, 0.9, 1.0), d_max_m=100.0)
    assert np.allclose(t.cdf([5.0, 30.0, 125.0, 600.0, 2000.0]), [0.0, 0.25, 0.7, 0.95, 1.0], rtol=1e-12)
    assert t.upper_m() == 1000.0


def test_unknown_distribution_kind_is_refused_naming_the_field():
    with pytest.raises(PhysicalInputError) as e:
        FloeSizeDistribution("lognormal", d_min_m=10.0).cdf(20.0)
    assert e.value.field == "distribution.kind"


@pytest.mark.parametrize("kw, field", [
    (dict(params=arctic()), "case.ice.floe"),
    (dict(exceedance_probability=0.0), "exceedance_probability"),
    (dict(exceedance_probability=1.0), "exceedance_probability"),
    (dict(impacts=0), "impacts"),
    (dict(dist=FloeSizeDistribution("tabulated", d_min_m=1.0, diameters_m=(1.0, 10.0), cumulative=(0.0, 1.0))),
     "distribution"),
])
def test_bad_study_inputs_are_refused_naming_their_field(kw, field):
    """No floe in the case; p outside (0, 1); fewer than 1 impact; no floe wider than 2 h (10 m here)."""
    args = dict(params=BASE, dist=FloeSizeDistribution("power_law", d_min_m=10.0, exponent=1.5), impacts=10,
                exceedance_probability=0.1)
    args.update(kw)
    with pytest.raises(PhysicalInputError) as e:
        floe_size_design_force(args.pop("params"), args.pop("dist"), **args)
    assert e.value.field == field


def test_edge_of_impacts_and_probability_are_accepted():
    """impacts = 1 and p just inside (0, 1) are valid."""
    dist = FloeSizeDistribution("power_law", d_min_m=10.0, exponent=1.5)
    r = floe_size_design_force(BASE, dist, impacts=1, exceedance_probability=1e-6, n_grid=11)
    assert r.design_force_n > 0


def test_grid_starts_at_twice_the_thickness_and_reports_the_real_model_ends():
    """d_min 4 m < 2 h = 10 m: the grid runs geometrically from 10 m to d_max; cdf on the grid is the
    distribution's; the smallest-floe Fmax is Fmax(10 m) and the infinite-ice value is solve_headon's
    (uniform modes), 1e-9."""
    dist = FloeSizeDistribution("exponential", d_min_m=4.0, mean_m=60.0, d_max_m=400.0)
    r = floe_size_design_force(BASE, dist, impacts=10, exceedance_probability=0.1, n_grid=5)
    assert np.allclose(r.diameter_m, np.geomspace(10.0, 400.0, 5), rtol=1e-12)
    assert np.allclose(r.cdf, dist.cdf(r.diameter_m), rtol=1e-12)
    small = solve_headon(arctic(floe=FloeParams(diameter_m=10.0, thickness_m=H)), mass_distribution="uniform").fmax_n
    inf = solve_headon(arctic(), mass_distribution="uniform").fmax_n
    assert r.smallest_floe_fmax_n == pytest.approx(small, rel=1e-9)
    assert r.infinite_ice_fmax_n == pytest.approx(inf, rel=1e-9)
    assert r.fmax_n[0] == r.smallest_floe_fmax_n


def _stand_in(monkeypatch, fmax_of_d):
    """headon_sweep replaced: Fmax(D) = fmax_of_d(D) for a floe, 1e9 N for infinite ice."""
    def sweep(params, **_):
        if params.floe is None:
            return {"fmax_n": np.array([1e9])}
        return {"fmax_n": fmax_of_d(np.asarray(params.floe.diameter_m, dtype=float))}

    monkeypatch.setattr(fs, "headon_sweep", sweep)


TAB = FloeSizeDistribution("tabulated", d_min_m=10.0, diameters_m=(10.0, 20.0, 40.0, 80.0),
                           cumulative=(0.0, 0.2, 0.7, 1.0))


def test_monotone_design_force_interpolates_at_the_quantile(monkeypatch):
    """Fmax = 1e6 D (linear), grid 10, 20, 40, 80 m (n_grid 4, a geometric grid on the table's nodes):
    per impact P1(F > Fmax(d_k)) = 1 - F_D(d_k); lifetime 1 - (1 - P1)^N; the design force at
    q = (1 - p)^(1/N) is interpolated linearly in F_D between the nodes (log-linearly in D)."""
    _stand_in(monkeypatch, lambda d: 1e6 * d)
    n, p = 3, 0.5
    r = floe_size_design_force(BASE, TAB, impacts=n, exceedance_probability=p, n_grid=4)
    assert np.allclose(r.diameter_m, [10.0, 20.0, 40.0, 80.0], rtol=1e-12) and r.monotone
    assert np.allclose(r.exceedance_per_impact, [1.0, 0.8, 0.3, 0.0], rtol=1e-12, atol=1e-15)
    assert np.allclose(r.exceedance_lifetime, 1 - (1 - np.array([1.0, 0.8, 0.3, 0.0])) ** n, rtol=1e-12, atol=1e-15)
    assert np.allclose(r.force_n, 1e6 * np.array([10.0, 20.0, 40.0, 80.0]), rtol=1e-12)
    q = 0.5 ** (1 / 3)  # 0.7937: between F_D(40) = 0.7 and F_D(80) = 1.0
    w = (q - 0.7) / 0.3
    assert r.design_diameter_m == pytest.approx(math.exp(math.log(40) + w * (math.log(80) - math.log(40))), rel=1e-12)
    assert r.design_force_n == pytest.approx(1e6 * (40 + w * 40), rel=1e-12)
    assert r.infinite_ice_fmax_n == 1e9 and r.smallest_floe_fmax_n == 1e7


def test_design_force_at_the_grid_ends(monkeypatch):
    """q at or below F_D of the first node (floes of 5-10 m, 10 % of them, are below the plate limit
    2 h = 10 m; their probability goes to the smallest floe, P1 = 0.9 there): the smallest floe; q above
    F_D at the last node (an untruncated power law ends at the 1 - 1e-9 quantile): the largest grid floe."""
    _stand_in(monkeypatch, lambda d: 1e6 * d)
    small = FloeSizeDistribution("tabulated", d_min_m=5.0, diameters_m=(5.0, 10.0, 20.0, 40.0, 80.0),
                                 cumulative=(0.0, 0.1, 0.3, 0.7, 1.0))
    low = floe_size_design_force(BASE, small, impacts=1, exceedance_probability=0.95, n_grid=4)  # q = 0.05
    assert low.design_diameter_m == 10.0 and low.design_force_n == 1e7
    assert np.allclose(low.exceedance_per_impact, [0.9, 0.7, 0.3, 0.0], rtol=1e-12, atol=1e-15)
    pl = FloeSizeDistribution("power_law", d_min_m=10.0, exponent=1.5)
    high = floe_size_design_force(BASE, pl, impacts=10**9, exceedance_probability=1e-3, n_grid=7)
    assert high.design_diameter_m == pytest.approx(pl.upper_m(), rel=1e-12)
    assert high.design_force_n == pytest.approx(1e6 * pl.upper_m(), rel=1e-12)
    # the 1e-9 of probability beyond the grid goes to the largest floe: nothing exceeds its force
    assert np.allclose(high.exceedance_per_impact[:-1], 1 - high.cdf[:-1], rtol=1e-12, atol=0)
    assert abs(high.exceedance_per_impact[-1]) < 1e-15


def test_non_monotone_fmax_uses_the_mass_of_sizes_above_each_force(monkeypatch):
    """Fmax(D) = 10, 40, 30, 20 MN on the nodes 10, 20, 40, 80 m (probability masses 0, 0.2, 0.5, 0.3):
    sorted forces 10, 20, 30, 40 with masses 0, 0.3, 0.5, 0.2, so P1(F > f) = 1, 0.7, 0.2, 0; the design
    force is the smallest grid force whose cumulative mass reaches q; no design diameter."""
    _stand_in(monkeypatch, lambda d: np.interp(d, [10.0, 20.0, 40.0, 80.0], [1e7, 4e7, 3e7, 2e7]))
    r = floe_size_design_force(BASE, TAB, impacts=1, exceedance_probability=0.5, n_grid=4)  # q = 0.5
    assert r.monotone is False and r.design_diameter_m is None
    assert np.allclose(r.force_n, [1e7, 2e7, 3e7, 4e7], rtol=1e-12)
    assert np.allclose(r.exceedance_per_impact, [1.0, 0.7, 0.2, 0.0], rtol=1e-12, atol=1e-15)
    assert r.design_force_n == 3e7  # cumulative 0, 0.3, 0.8, 1.0 -> first >= 0.5 is 30 MN
    r = floe_size_design_force(BASE, TAB, impacts=1, exceedance_probability=1e-12, n_grid=4)  # q ~ 1
    assert r.design_force_n == 4e7


def test_fmax_falling_by_round_off_counts_as_monotone_and_the_default_grid_has_2001_points(monkeypatch):
    """A decrease below 1e-9 of max Fmax (a saturated Fmax(D)) keeps the monotone branch (and its design
    diameter); n_grid defaults to 2001 (the signature)."""
    _stand_in(monkeypatch, lambda d: 1e7 - 1e-3 * np.arange(d.size))
    r = floe_size_design_force(BASE, TAB, impacts=3, exceedance_probability=0.5)
    assert r.monotone is True and r.design_diameter_m is not None and r.diameter_m.size == 2001


def test_tabulated_cdf_is_zero_below_its_first_diameter():
    """A table starting with an atom (10 % at 10 m): F_D is 0 below 10 m, not 0.1."""
    t = FloeSizeDistribution("tabulated", d_min_m=10.0, diameters_m=(10.0, 40.0), cumulative=(0.1, 1.0))
    assert np.array_equal(t.cdf([5.0, 9.999]), [0.0, 0.0]) and t.cdf(10.0) == pytest.approx(0.1, rel=1e-12)


def test_mass_distribution_and_table_reach_the_head_on_solutions():
    """A tabulated mass distribution: the smallest-floe and infinite-ice Fmax equal solve_headon with the
    same distribution and table (1e-9)."""
    x = np.linspace(0.0, 1.0, 11)
    table = (x, 1.0 + 0.8 * np.sin(np.pi * x), np.full_like(x, 30.0))
    dist = FloeSizeDistribution("exponential", d_min_m=10.0, mean_m=60.0, d_max_m=400.0)
    r = floe_size_design_force(BASE, dist, impacts=10, exceedance_probability=0.1, n_grid=3,
                               mass_distribution="tabulated", table=table)
    small = solve_headon(arctic(floe=FloeParams(diameter_m=10.0, thickness_m=H)), mass_distribution="tabulated",
                         table=table).fmax_n
    inf = solve_headon(arctic(), mass_distribution="tabulated", table=table).fmax_n
    assert r.smallest_floe_fmax_n == pytest.approx(small, rel=1e-9)
    assert r.infinite_ice_fmax_n == pytest.approx(inf, rel=1e-9)
