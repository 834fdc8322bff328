"""Design force over a floe-size distribution (issue 8; the report's recommendation to account for
the floe sizes a ship meets, Figs 26-27).

The finite-floe Fmax(D) of the analytical solution is evaluated on a fine diameter grid in one
vectorised call. With the per-impact diameter CDF F_D, the per-impact exceedance of a force f is

    P1(F > f) = int 1[Fmax(D) > f] dF_D(D),

computed exactly (to the grid) as the probability mass of the grid cells where Fmax exceeds f.
Over N independent impacts the lifetime maximum has P(max > f) = 1 - (1 - P1(F > f))^N, and the
design force at a lifetime exceedance probability p is the f where that equals p. When Fmax(D) is
increasing (the usual case, Figs 26-27) this is Fmax(D*) with F_D(D*) = (1 - p)^(1/N).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from core.headon.system import HeadOnParams, PhysicalInputError
from core.studies.sweep import headon_sweep


@dataclass(frozen=True)
class FloeSizeDistribution:
    """Per-impact distribution of floe diameters [m].

    kind "exponential": P(D > d) = exp(-(d - d_min)/(mean - d_min)), d >= d_min;
    kind "power_law": P(D > d) = (d/d_min)^-exponent, d >= d_min (Pareto);
    kind "tabulated": diameters with cumulative probabilities (increasing, ending at 1).
    ``d_max`` truncates (renormalised); by default the grid runs to the 1 - 1e-9 quantile.
    """

    kind: str
    d_min_m: float
    mean_m: float | None = None
    exponent: float | None = None
    d_max_m: float | None = None
    diameters_m: tuple[float, ...] = ()
    cumulative: tuple[float, ...] = ()

    def cdf(self, d):
        d = np.asarray(d, dtype=float)
        if self.kind == "exponential":
            c = 1.0 - np.exp(-(np.maximum(d, self.d_min_m) - self.d_min_m) / (self.mean_m - self.d_min_m))
        elif self.kind == "power_law":
            c = 1.0 - (np.maximum(d, self.d_min_m) / self.d_min_m) ** (-self.exponent)
        elif self.kind == "tabulated":
            c = np.interp(d, self.diameters_m, self.cumulative, left=0.0, right=1.0)
        else:
            raise PhysicalInputError("distribution.kind", f"unknown floe-size distribution {self.kind!r}")
        if self.d_max_m is not None and self.kind != "tabulated":
            c = np.where(d >= self.d_max_m, 1.0, c / self.cdf_untruncated(self.d_max_m))
        return c

    def cdf_untruncated(self, d):
        return replace(self, d_max_m=None).cdf(d)

    def upper_m(self) -> float:
        if self.kind == "tabulated":
            return float(self.diameters_m[-1])
        if self.d_max_m is not None:
            return float(self.d_max_m)
        if self.kind == "exponential":
            return float(self.d_min_m + (self.mean_m - self.d_min_m) * np.log(1e9))
        return float(self.d_min_m * 1e9 ** (1.0 / self.exponent))


@dataclass(frozen=True)
class FloeSizeResult:
    diameter_m: np.ndarray  # grid [m]
    fmax_n: np.ndarray  # Fmax(D) [N]
    cdf: np.ndarray  # F_D on the grid
    force_n: np.ndarray  # force levels of the exceedance curves [N]
    exceedance_per_impact: np.ndarray
    exceedance_lifetime: np.ndarray
    design_force_n: float
    design_diameter_m: float | None  # D* when Fmax(D) is monotone
    infinite_ice_fmax_n: float
    smallest_floe_fmax_n: float
    monotone: bool


def floe_size_design_force(params: HeadOnParams, dist: FloeSizeDistribution, *, impacts: int,
                           exceedance_probability: float, n_grid: int = 2001, mass_distribution: str = "uniform",
                           table=None, should_cancel: Callable[[], bool] | None = None) -> FloeSizeResult:
    """Distribution of Fmax [N] over floe sizes [m] and the lifetime design force [N] (eqs 31-42 per size; module docstring).

    ``should_cancel()`` is polled between the chunks of the diameter sweep (True raises
    :class:`core.studies.sweep.SweepCancelled`).
    """
    if params.floe is None:
        raise PhysicalInputError("case.ice.floe", "give the floe thickness (and density) in case.ice.floe")
    if not 0.0 < exceedance_probability < 1.0:
        raise PhysicalInputError("exceedance_probability", "must lie in (0, 1)")
    if impacts < 1:
        raise PhysicalInputError("impacts", "must be at least 1")
    h = float(np.asarray(params.floe.thickness_m))
    lo = max(dist.d_min_m, 2.0 * h)  # a floe must be a plate (eqs 31-37)
    hi = dist.upper_m()
    if hi <= lo:
        raise PhysicalInputError("distribution", f"the distribution has no floes wider than twice the thickness ({2 * h:g} m)")
    d = np.geomspace(lo, hi, n_grid)
    floe = replace(params.floe, diameter_m=d)
    sweep = headon_sweep(replace(params, floe=floe), mass_distribution=mass_distribution, table=table,
                         should_cancel=should_cancel)
    f = sweep["fmax_n"]
    inf = headon_sweep(replace(params, floe=None), mass_distribution=mass_distribution, table=table,
                       should_cancel=should_cancel)["fmax_n"][0]
    cdf = dist.cdf(d)
    # probability of floes below the grid start (too small to be plates) goes to the smallest floe
    mass = np.diff(np.concatenate([[0.0], cdf]))
    mass[-1] += 1.0 - cdf[-1]
    monotone = bool(np.all(np.diff(f) >= -1e-9 * f.max()))
    order = np.argsort(f, kind="stable")
    f_sorted, m_sorted = f[order], mass[order]
    levels = f_sorted  # the exceedance curves at every grid force: exact to the grid, dense where F saturates
    p1 = np.clip(1.0 - np.cumsum(m_sorted), 0.0, 1.0)  # P(F > f_sorted[k]) per impact
    p_life = 1.0 - (1.0 - p1) ** impacts
    q = (1.0 - exceedance_probability) ** (1.0 / impacts)  # per-impact non-exceedance quantile
    if monotone:
        k = np.searchsorted(cdf, q)
        if k >= d.size:
            d_star, f_star = float(d[-1]), float(f[-1])
        elif k == 0:
            d_star, f_star = float(d[0]), float(f[0])
        else:
            w = (q - cdf[k - 1]) / (cdf[k] - cdf[k - 1])
            d_star = float(np.exp(np.log(d[k - 1]) + w * (np.log(d[k]) - np.log(d[k - 1]))))
            f_star = float(f[k - 1] + w * (f[k] - f[k - 1]))
    else:
        cum = np.cumsum(m_sorted)
        k = min(int(np.searchsorted(cum, q)), f.size - 1)
        d_star, f_star = None, float(f_sorted[k])
    return FloeSizeResult(
        diameter_m=d, fmax_n=f, cdf=cdf, force_n=levels, exceedance_per_impact=p1, exceedance_lifetime=p_life,
        design_force_n=f_star, design_diameter_m=d_star, infinite_ice_fmax_n=float(inf),
        smallest_floe_fmax_n=float(f[0]), monotone=monotone,
    )
