"""Samples of the ranged inputs for the rule synthesis (docs/theory.md section 10): ranges, the unit
cube block by block (Sobol, LHS, random) and the base case with the sampled variables set.

The result depends only on the seed, the method, n and the ranges (see the package docstring).
"""

from __future__ import annotations

import warnings
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, replace

import numpy as np
from scipy.stats import qmc

from core.constants import G, RHO_W
from core.headon.system import HeadOnParams, PhysicalInputError

#: Cases drawn, solved and kept per block (bounded memory; also the LHS stratification block).
BLOCK = 2**16
SAMPLINGS = ("sobol", "lhs", "random")
_PARAM_FIELDS = ("length_m", "mass_kg", "waterplane_area_m2", "stem_angle_rad", "waterline_angle_rad", "keq_n_m",
                 "speed_m_s", "friction", "added_mass_surge", "added_mass_heave", "pitch_gyradius",
                 "waterplane_gyradius", "hull_stiffness_lambda")
_FLOE_FIELDS = ("floe.diameter_m", "floe.thickness_m", "floe.density_kg_m3")
VARIABLES = _PARAM_FIELDS + _FLOE_FIELDS + ("kappa", "geosim_scale")


@dataclass(frozen=True)
class Range:
    """A sampled input: uniform on [min, max], or uniform in ln on it with ``log`` (min > 0)."""

    min: float
    max: float
    log: bool = False


def validate_ranges(ranges: Mapping[str, Range]) -> dict[str, Range]:
    """Check names and bounds; returns a plain dict. Raises PhysicalInputError("ranges.<name>")."""
    if not ranges:
        raise PhysicalInputError("ranges", "give at least one range to sample")
    out = {}
    for name, r in ranges.items():
        if not isinstance(r, Range):
            r = Range(**r) if isinstance(r, Mapping) else Range(*r)
        if name not in VARIABLES:
            raise PhysicalInputError(f"ranges.{name}", f"{name!r} is not a sampled input; use one of {', '.join(VARIABLES)}")
        lo, hi = float(r.min), float(r.max)
        if not (np.isfinite(lo) and np.isfinite(hi)) or lo > hi:
            raise PhysicalInputError(f"ranges.{name}", "a range needs finite min <= max")
        if r.log and lo <= 0:
            raise PhysicalInputError(f"ranges.{name}", "a log-uniform range needs min > 0")
        out[name] = Range(lo, hi, bool(r.log))
    if "kappa" in out and "keq_n_m" in out:
        raise PhysicalInputError("ranges.kappa", "range kappa or keq_n_m, not both")
    return out


def _unit_blocks(dim: int, n: int, sampling: str, seed: int | None, block: int = BLOCK) -> Iterator[np.ndarray]:
    """Unit-cube points (m, dim) block by block; the same sequence for the same (dim, n, sampling, seed)."""
    if sampling not in SAMPLINGS:
        raise PhysicalInputError("sampling", f"sampling must be one of {', '.join(SAMPLINGS)}")
    if sampling == "sobol":
        sob = qmc.Sobol(dim, scramble=True, seed=seed)
        for start in range(0, n, block):
            with warnings.catch_warnings():  # balance properties need powers of 2; fine for a fit
                warnings.simplefilter("ignore", UserWarning)
                yield sob.random(min(block, n - start))
        return
    children = np.random.SeedSequence(seed).spawn(-(-n // block))
    for b, start in enumerate(range(0, n, block)):
        m = min(block, n - start)
        if sampling == "lhs":
            yield qmc.LatinHypercube(dim, seed=np.random.default_rng(children[b])).random(m)
        else:
            yield np.random.default_rng(children[b]).random((m, dim))


def _map_unit(u: np.ndarray, ranges: dict[str, Range]) -> dict[str, np.ndarray]:
    out = {}
    for k, (name, r) in enumerate(ranges.items()):
        if r.log:
            out[name] = np.exp(np.log(r.min) + u[:, k] * (np.log(r.max) - np.log(r.min)))
        else:
            out[name] = r.min + u[:, k] * (r.max - r.min)
    return out


def sample_blocks(ranges: Mapping[str, Range], n: int, *, sampling: str = "sobol", seed: int | None = None,
                  block: int = BLOCK) -> Iterator[dict[str, np.ndarray]]:
    """Samples of the ranged variables, block by block: dicts name -> array (m,) [SI]."""
    rng = validate_ranges(ranges)
    for u in _unit_blocks(len(rng), int(n), sampling, seed, block):
        yield _map_unit(u, rng)


def draw_samples(ranges: Mapping[str, Range], n: int, *, sampling: str = "sobol", seed: int | None = None) -> dict[str, np.ndarray]:
    """All n samples at once (same values as :func:`sample_blocks`); for tests and small studies."""
    parts = list(sample_blocks(ranges, n, sampling=sampling, seed=seed))
    return {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}


def case_batch(base: HeadOnParams, sample: Mapping[str, np.ndarray]) -> HeadOnParams:
    """The base case with the sampled variables set: a batch HeadOnParams with arrays (n,) [SI].

    geosim_scale s: L s, M s^3, Awp s^2 (then ``kappa``, if sampled, gives keq = kappa rho_w g Awp).
    """
    kw = {}
    n = len(next(iter(sample.values())))
    for name in _PARAM_FIELDS:
        # sampled fields become arrays (n,); the others keep the base's value (a scalar keeps one
        # mode shape for all cases instead of n copies)
        kw[name] = np.asarray(sample[name], dtype=float) if name in sample else getattr(base, name)
    for name in ("length_m", "mass_kg", "waterplane_area_m2"):
        kw[name] = np.broadcast_to(np.asarray(kw[name], dtype=float), (n,))
    if "geosim_scale" in sample:
        s = np.asarray(sample["geosim_scale"], dtype=float)
        kw["length_m"] = kw["length_m"] * s
        kw["mass_kg"] = kw["mass_kg"] * s**3
        kw["waterplane_area_m2"] = kw["waterplane_area_m2"] * s**2
    if "kappa" in sample:
        kw["keq_n_m"] = np.asarray(sample["kappa"], dtype=float) * RHO_W * G * kw["waterplane_area_m2"]
    floe = base.floe
    floe_kw = {f.split(".")[1]: sample[f] for f in _FLOE_FIELDS if f in sample}
    if floe_kw:
        if floe is None:
            raise PhysicalInputError("ranges", "floe ranges need a floe in the base case")
        floe = replace(floe, **floe_kw)
    return replace(base, floe=floe, **kw)
