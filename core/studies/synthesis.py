"""Design-rule synthesis: fit a rule of eq 61's form to the exact head-on model (THEORY.md section 10).

The rule is a product of powers of dimensional SI terms t_k,

    F_rule = C prod_k t_k^e_k,   ln F_rule = ln C + sum_k e_k ln t_k,

fitted by linear least squares in log space over samples of the exact analytical model (THEORY
sections 2-3) drawn from ranges of a base case. Reported: r^2 of ln F, the rule's error
e = 100 (F_rule / F_exact - 1) [%] as min, p5, p50, p95, max, the conservative coefficient
C_q = C exp(quantile_q(r)), r = ln F_exact - ln F_rule, and eq 61's error on the same samples.

Memory is bounded: samples are drawn, solved and fitted in blocks of ``BLOCK`` cases (2^16).
Pass 1 solves each block, updates a QR factor of [1, ln t - ln t_ref | ln F - ln F_ref] (a tall-
skinny QR, so the fit is numpy.linalg.lstsq on the (K+2)-row factor, numerically the same as lstsq
on all rows) and keeps per sample only ln F_exact - ln F_ref (float32), ln F_61 - ln F_exact
(float32) and an accepted flag (bool): 9 bytes per sample, 90 MB for 10^7 samples. Pass 2 draws
the same samples again (cheap: no solver), recomputes the terms and the residuals into the first
array in place, and takes the percentiles there (np.percentile with overwrite_input, no copy;
exact order statistics, no streaming approximation). One block's working set is about 50-60 MB
(tracemalloc, ARCTIC with one mode, 2^16 cases), freed before the percentiles; with refused
samples the fitted residuals are compacted (4 bytes per fitted sample). Peak of numpy arrays for
10^7 samples: about 90 MB kept + 60 MB one block = 150 MB, independent of n beyond the 9 B/sample.
float32 of a centred log carries about 1e-7 absolute, i.e. 1e-5 % on an error percentage.

Sampling: the unit cube is drawn block by block: ``sobol`` (scrambled, scipy.stats.qmc; one
sequence continued over the blocks, identical to one draw of n), ``lhs`` (scipy.stats.qmc
LatinHypercube, stratified within each block of ``BLOCK`` samples, one child seed per block) or
``random`` (numpy Generator, one child seed per block). The result depends only on the seed, the
method, n and the ranges. Each range is uniform in the value or, with ``log``, in its logarithm.

Ranged variables (SI, core names): the float fields of HeadOnParams (``length_m``, ``mass_kg``,
``waterplane_area_m2``, ``stem_angle_rad``, ``waterline_angle_rad``, ``keq_n_m``, ``speed_m_s``,
``friction``, ``added_mass_surge``, ``added_mass_heave``, ``pitch_gyradius``,
``waterplane_gyradius``, ``hull_stiffness_lambda``), the floe's ``floe.diameter_m``,
``floe.thickness_m``, ``floe.density_kg_m3``, plus ``kappa`` (sets keq = kappa rho_w g Awp after
scaling, eq 52) and ``geosim_scale`` s (L s, M s^3, Awp s^2; as the sweep; keq and lambda kept
unless ranged, so with a given keq kappa falls as 1/s^2).

Samples the model refuses are not fitted but counted by reason: ``friction_lock`` (G_mu1 <= 0,
eq 13), ``floe_not_plate`` (D < 2 H, eqs 31-37), ``floe_edge_factor`` (G_i <= 0, eq 35),
``kappa_above_limit`` (kappa > MAX_KAPPA), ``gyradius_outside_consistent_family`` (THEORY
section 3), ``non_positive`` (a term or the target not > 0, no logarithm), and
``model:<field>`` for any other refusal the solver raises on that case alone.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field, fields, replace

import numpy as np
from scipy.stats import qmc

from core.constants import G, MAX_BENDING_MODES, RHO_W
from core.contact import friction_factors
from core.headon.analytical import fmax_batch
from core.headon.girder import P2_COEFF_RANGE, consistent_shape, p2_coefficient, peak_moment_batch, station_grid
from core.headon.one_line import in_validity_range, one_line_fmax_n
from core.headon.system import MAX_KAPPA, FloeParams, HeadOnParams, PhysicalInputError

#: Cases drawn, solved and kept per block (bounded memory; also the LHS stratification block).
BLOCK = 2**16
#: Cases per call of the moment envelope (its working set is ~ 60 kB per case).
MOMENT_CHUNK = 512
#: Stations of the hull girder grid for the moment target (as solve_headon's default).
MOMENT_STATIONS = 201
#: A term is refused as constant when ptp(ln t) <= TERM_SPREAD_MIN * (1 + max |ln t|).
TERM_SPREAD_MIN = 1e-9
#: Largest sample count accepted (API.md: up to 10^5 synchronously, up to 10^7 as a job).
MAX_SAMPLES = 10**7

TARGETS = ("fmax_normal_n", "fmax_vertical_n", "moment_peak_nm")
TERMS = ("kappa", "sin_stem_angle", "tan_stem_angle", "displacement_buoyancy", "speed_m_s", "mass_ratio",
         "floe_mass_factor", "hull_stiffness_lambda", "length_m")
SAMPLINGS = ("sobol", "lhs", "random")
#: eq 61 (core.headon.one_line.one_line_fmax_n) in the terms of this module: 0.766 kappa^0.4 sin^0.2 beta sqrt(M rho_w g Awp) v
EQ61_COEFFICIENT = 0.766
EQ61_EXPONENTS = {"kappa": 0.4, "sin_stem_angle": 0.2, "displacement_buoyancy": 0.5, "speed_m_s": 1.0}
_PARAM_FIELDS = ("length_m", "mass_kg", "waterplane_area_m2", "stem_angle_rad", "waterline_angle_rad", "keq_n_m",
                 "speed_m_s", "friction", "added_mass_surge", "added_mass_heave", "pitch_gyradius",
                 "waterplane_gyradius", "hull_stiffness_lambda")
_FLOE_FIELDS = ("floe.diameter_m", "floe.thickness_m", "floe.density_kg_m3")
VARIABLES = _PARAM_FIELDS + _FLOE_FIELDS + ("kappa", "geosim_scale")


class SynthesisCancelled(Exception):
    """Raised when the ``cancel`` hook returned True; no result."""


@dataclass(frozen=True)
class Range:
    """A sampled input: uniform on [min, max], or uniform in ln on it with ``log`` (min > 0)."""

    min: float
    max: float
    log: bool = False


@dataclass(frozen=True)
class ErrorPercentiles:
    """Distribution of e = 100 (F_rule / F_exact - 1) [%] over the fitted samples."""

    min: float
    p5: float
    p50: float
    p95: float
    max: float


@dataclass(frozen=True)
class Eq61Comparison:
    """Eq 61, the one-line formula (core.headon.one_line), on the same accepted samples; only for the normal-force target."""

    error_percent: ErrorPercentiles
    in_validity_range_fraction: float  # share of the fitted samples inside eq 61's stated range


@dataclass(frozen=True)
class SynthesisResult:
    """Fitted rule F [target unit: N or N m] = coefficient * prod(term_k ^ exponents_k), terms in SI."""

    target: str
    terms: tuple[str, ...]
    coefficient: float
    exponents: tuple[float, ...]
    coefficient_conservative: float
    conservative_quantile: float
    formula: str
    r2: float  # of ln F
    rank: int  # of the design matrix [1, ln t]; < K + 1 means collinear terms (minimum-norm exponents)
    samples: int  # requested
    fitted: int  # accepted and fitted
    refused: int
    refusals: dict[str, int]
    error_percent: ErrorPercentiles
    error_percent_conservative: ErrorPercentiles
    eq61: Eq61Comparison | None
    sampling: str
    seed: int  # the seed used (drawn fresh and reported when None was given)
    ranges: dict[str, Range]
    mass_distribution: str
    solve_seconds: float  # exact model in pass 1
    total_seconds: float
    warnings: tuple[str, ...] = ()


@dataclass(frozen=True)
class ExactBatch:
    """The exact model on one batch of samples: target values and terms of the accepted cases."""

    accepted: np.ndarray  # (n,) bool
    target: np.ndarray  # (n,) target value [N or N m], NaN where refused
    terms: np.ndarray  # (n, K) term values [SI], NaN where refused
    fmax_normal_n: np.ndarray  # (n,) normal force (for eq 61), NaN where refused
    eq61_n: np.ndarray  # (n,) eq 61 value [N]
    eq61_in_range: np.ndarray  # (n,) bool
    refusals: dict[str, int]


# --- sampling ---------------------------------------------------------------------------------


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


# --- terms and the exact model --------------------------------------------------------------


def floe_mass_kg(p: HeadOnParams):
    """Floe surge mass with its added mass, m_ix = (1 + dx_i) pi rho_i H D^2 / 4 [kg] (eq 31)."""
    f = p.floe
    dx_i = p.added_mass_surge if f.added_mass_surge is None else f.added_mass_surge
    return (1.0 + np.asarray(dx_i, dtype=float)) * np.pi * np.asarray(f.density_kg_m3, dtype=float) * f.thickness_m * np.asarray(f.diameter_m, dtype=float) ** 2 / 4.0


def term_values(p: HeadOnParams, terms: Sequence[str]) -> np.ndarray:
    """Terms of the rule for each case [SI], shape (n, K):

    kappa = keq / (rho_w g Awp) [-] (eq 52); sin_stem_angle = sin beta, tan_stem_angle = tan beta [-];
    displacement_buoyancy = M rho_w g Awp [N^2/m]; speed_m_s = v [m/s]; mass_ratio = M / m_floe [-];
    floe_mass_factor = mu / (1 + mu), mu = m_floe / M [-], m_floe the floe's surge mass with added
    mass (eq 31), M without; hull_stiffness_lambda [-] (eq 29); length_m = L [m].
    """
    n = np.broadcast(*[np.asarray(getattr(p, f)) for f in _PARAM_FIELDS if getattr(p, f) is not None]).size
    cols = []
    for t in terms:
        if t == "kappa":
            v = np.asarray(p.keq_n_m) / (RHO_W * G * np.asarray(p.waterplane_area_m2))
        elif t == "sin_stem_angle":
            v = np.sin(p.stem_angle_rad)
        elif t == "tan_stem_angle":
            v = np.tan(p.stem_angle_rad)
        elif t == "displacement_buoyancy":
            v = np.asarray(p.mass_kg) * RHO_W * G * np.asarray(p.waterplane_area_m2)
        elif t == "speed_m_s":
            v = p.speed_m_s
        elif t in ("mass_ratio", "floe_mass_factor"):
            if p.floe is None:
                raise PhysicalInputError("terms", f"term {t!r} needs a floe in the base case (infinite ice has none)")
            mu = floe_mass_kg(p) / np.asarray(p.mass_kg)
            v = 1.0 / mu if t == "mass_ratio" else mu / (1.0 + mu)
        elif t == "hull_stiffness_lambda":
            if p.hull_stiffness_lambda is None:
                raise PhysicalInputError("terms", "term 'hull_stiffness_lambda' needs a hull stiffness (the hull is rigid)")
            v = p.hull_stiffness_lambda
        elif t == "length_m":
            v = p.length_m
        else:
            raise PhysicalInputError("terms", f"unknown term {t!r}; use one of {', '.join(TERMS)}")
        cols.append(np.broadcast_to(np.asarray(v, dtype=float), (n,)))
    return np.stack(cols, axis=1) if cols else np.empty((n, 0))


def _subset(p: HeadOnParams, idx: np.ndarray) -> HeadOnParams:
    kw = {f: (getattr(p, f) if np.ndim(getattr(p, f)) == 0 else np.asarray(getattr(p, f))[idx]) for f in _PARAM_FIELDS}
    floe = p.floe
    if floe is not None:
        fkw = {}
        for f in fields(FloeParams):
            v = getattr(floe, f.name)
            if f.name != "ice_sign" and v is not None and np.ndim(v):
                fkw[f.name] = np.asarray(v)[idx]
        floe = replace(floe, **fkw)
    return replace(p, floe=floe, **kw)


def _prescreen(p: HeadOnParams, mass_distribution: str, needs_shapes: bool) -> dict[str, np.ndarray]:
    """Per-case refusals known before solving: reason -> bool mask (n,)."""
    n = np.asarray(p.length_m).size
    beta = np.asarray(p.stem_angle_rad, dtype=float)
    g_mu1, g_mu2 = friction_factors(beta, np.asarray(p.friction, dtype=float))
    out = {"friction_lock": np.broadcast_to(g_mu1 <= 0.0, (n,))}
    kappa = np.asarray(p.keq_n_m) / (RHO_W * G * np.asarray(p.waterplane_area_m2))
    out["kappa_above_limit"] = np.broadcast_to(kappa > MAX_KAPPA, (n,))
    if p.floe is not None:
        d = np.asarray(p.floe.diameter_m, dtype=float)
        h = np.asarray(p.floe.thickness_m, dtype=float)
        out["floe_not_plate"] = np.broadcast_to(d < 2.0 * h, (n,))
        g_i = 5.0 * g_mu1 + p.floe.ice_sign * 4.0 * (h / d) * g_mu2  # eq 35
        out["floe_edge_factor"] = np.broadcast_to(g_i <= 0.0, (n,))
    if mass_distribution == "consistent" and needs_shapes:
        bad = np.zeros(n, dtype=bool)
        for r in (p.pitch_gyradius, p.waterplane_gyradius):
            c = p2_coefficient(r)
            bad |= np.broadcast_to((c < P2_COEFF_RANGE[0]) | (c > P2_COEFF_RANGE[1]), (n,))
        out["gyradius_outside_consistent_family"] = bad
    return out


def _shapes(p: HeadOnParams, mass_distribution: str, table, x: np.ndarray):
    """Normalised mass and breadth shapes (mean 1) for the moment target, (G,) or (n, G)."""
    if mass_distribution == "uniform":
        return np.ones_like(x), np.ones_like(x)
    if mass_distribution == "consistent":
        return (consistent_shape(x, np.asarray(p.pitch_gyradius, dtype=float), "ship.pitch_gyradius"),
                consistent_shape(x, np.asarray(p.waterplane_gyradius, dtype=float), "ship.waterplane_gyradius"))
    if mass_distribution == "tabulated":
        tx, tm, tb = (np.asarray(a, dtype=float) for a in table)
        m = np.interp(x, tx, tm)
        b = np.interp(x, tx, tb)
        return m / np.trapezoid(m, x), b / np.trapezoid(b, x)
    raise PhysicalInputError("ship.mass_distribution", f"unknown mass distribution {mass_distribution!r}")


def _solve(p: HeadOnParams, target: str, mass_distribution: str, table):
    """(target values, normal Fmax) for a batch that the model accepts as a whole; may raise."""
    system, modal, peak = fmax_batch(p, mass_distribution=mass_distribution, table=table)
    fn = peak.fmax_n
    if target == "fmax_normal_n":
        return fn, fn
    if target == "fmax_vertical_n":
        return system.g_mu1 * fn, fn  # F_z at Fmax (eq 13), as the sweep reports it
    x = station_grid(MOMENT_STATIONS)
    ms, bs = _shapes(p, mass_distribution, table, x)
    n = system.n_cases

    def b(v):
        return np.broadcast_to(np.asarray(v, dtype=float), (n,))

    moment, _ = peak_moment_batch(modal, peak.contact_end_s, x, ms, bs, b(p.length_m), b(p.mass_kg),
                                  b(p.added_mass_heave), b(p.waterplane_area_m2), chunk=MOMENT_CHUNK)
    return moment, fn


def _solve_isolating(p: HeadOnParams, idx: np.ndarray, target, mass_distribution, table, out_t, out_f, refusals):
    """Solve cases ``idx``; when the batch is refused, bisect to find and count the refused cases."""
    try:
        t, f = _solve(_subset(p, idx), target, mass_distribution, table)
        out_t[idx], out_f[idx] = t, f
        return
    except (PhysicalInputError, ArithmeticError, FloatingPointError) as exc:
        if idx.size == 1:
            reason = f"model:{getattr(exc, 'field', type(exc).__name__)}"
            refusals[reason] = refusals.get(reason, 0) + 1
            return
    half = idx.size // 2
    _solve_isolating(p, idx[:half], target, mass_distribution, table, out_t, out_f, refusals)
    _solve_isolating(p, idx[half:], target, mass_distribution, table, out_t, out_f, refusals)


def evaluate_exact(base: HeadOnParams, sample: Mapping[str, np.ndarray], *, target: str = "fmax_normal_n",
                   terms: Sequence[str] = (), mass_distribution: str = "consistent", table=None) -> ExactBatch:
    """The exact analytical model (core.headon.analytical.fmax_batch; for the moment target
    core.headon.girder.peak_moment_batch) on the sampled cases, with per-case refusals counted.

    Targets [SI]: ``fmax_normal_n`` Fmax of F_n [N]; ``fmax_vertical_n`` G_mu1 Fmax [N] (eq 13);
    ``moment_peak_nm`` the largest |M(t, x')| over the contact and the hull [N m] (eqs 43-49).
    """
    if target not in TARGETS:
        raise PhysicalInputError("target", f"target must be one of {', '.join(TARGETS)}")
    _check_structure(base, mass_distribution, table)
    p = case_batch(base, sample)
    n = np.asarray(p.length_m).size
    needs_shapes = p.bending_modes > 0 or target == "moment_peak_nm"
    screens = _prescreen(p, mass_distribution, needs_shapes)
    refused = np.zeros(n, dtype=bool)
    refusals: dict[str, int] = {}
    for reason, mask in screens.items():
        new = mask & ~refused
        if new.any():
            refusals[reason] = int(new.sum())
            refused |= new
    tv = term_values(p, terms)
    bad_terms = ~np.all(np.isfinite(tv) & (tv > 0), axis=1) & ~refused
    if bad_terms.any():
        refusals["non_positive"] = int(bad_terms.sum())
        refused |= bad_terms
    out_t = np.full(n, np.nan)
    out_f = np.full(n, np.nan)
    idx = np.flatnonzero(~refused)
    if idx.size:
        with np.errstate(all="ignore"):
            _solve_isolating(p, idx, target, mass_distribution, table, out_t, out_f, refusals)
    ok = np.isfinite(out_t) & (out_t > 0) & ~refused
    lost = ~ok & ~refused & np.isfinite(out_t)  # solved but not positive: no logarithm
    if lost.any():
        refusals["non_positive"] = refusals.get("non_positive", 0) + int(lost.sum())
    out_t[~ok] = np.nan
    out_f[~ok] = np.nan
    tv = np.where(ok[:, None], tv, np.nan)

    def b(v):
        return np.broadcast_to(np.asarray(v, dtype=float), (n,))

    kappa = b(p.keq_n_m) / (RHO_W * G * b(p.waterplane_area_m2))
    beta = b(p.stem_angle_rad)
    eq61 = one_line_fmax_n(kappa, beta, b(p.mass_kg), b(p.waterplane_area_m2), b(p.speed_m_s))
    in_range = in_validity_range(kappa, beta, infinite_ice=p.floe is None, linear_crushing=True)
    return ExactBatch(ok, out_t, tv, out_f, eq61, np.broadcast_to(in_range, (n,)), refusals)


def _check_structure(base: HeadOnParams, mass_distribution: str, table) -> None:
    """Refusals that concern every sample alike (raised, not counted)."""
    if not 0 <= int(base.bending_modes) <= MAX_BENDING_MODES:
        raise PhysicalInputError("ship.bending_modes", f"bending_modes must be 0..{MAX_BENDING_MODES}")
    if base.bending_modes > 0 and base.hull_stiffness_lambda is None:
        raise PhysicalInputError("ship.hull_stiffness_lambda", "bending modes need a hull stiffness")
    if mass_distribution not in ("uniform", "consistent", "tabulated"):
        raise PhysicalInputError("ship.mass_distribution", f"unknown mass distribution {mass_distribution!r}")
    if mass_distribution == "tabulated" and table is None:
        raise PhysicalInputError("ship.mass_distribution", "a tabulated distribution needs its table")


def rule_value(coefficient: float, exponents: Sequence[float], term_matrix: np.ndarray) -> np.ndarray:
    """F_rule = C prod_k t_k^e_k for term values (n, K) [SI] -> (n,) [N or N m]."""
    return coefficient * np.exp(np.log(term_matrix) @ np.asarray(exponents, dtype=float))


def format_formula(target: str, terms: Sequence[str], coefficient: float, exponents: Sequence[float]) -> str:
    """Human-readable rule, e.g. 'F [N] = 0.0067 * kappa^0.4012 * ...' (SI terms)."""
    unit = "M [N m]" if target == "moment_peak_nm" else "F [N]"
    parts = [f"{coefficient:.6g}"] + [f"{t}^{e:.4f}" for t, e in zip(terms, exponents)]
    return f"{unit} = " + " * ".join(parts)


# --- the fit -----------------------------------------------------------------------------


def _percentiles_of_error(r: np.ndarray) -> ErrorPercentiles:
    """e = 100 (exp(-r) - 1) percentiles from residuals r = ln F_exact - ln F_rule (partitions r in place).

    e is decreasing in r, so e's p-th percentile is the map of r's (100 - p)-th.
    """
    q = np.percentile(r, [0.0, 5.0, 50.0, 95.0, 100.0], overwrite_input=True).astype(float)
    e = 100.0 * np.expm1(-q)
    return ErrorPercentiles(min=float(e[4]), p5=float(e[3]), p50=float(e[2]), p95=float(e[1]), max=float(e[0]))


def synthesize_rule(
    base: HeadOnParams,
    ranges: Mapping[str, Range],
    *,
    target: str = "fmax_normal_n",
    terms: Sequence[str] = ("kappa", "sin_stem_angle", "displacement_buoyancy", "speed_m_s"),
    samples: int = 100_000,
    sampling: str = "sobol",
    seed: int | None = 1,
    conservative_quantile: float = 0.95,
    mass_distribution: str = "consistent",
    table=None,
    progress: Callable[[float], None] | None = None,
    cancel: Callable[[], bool] | None = None,
    block: int = BLOCK,
) -> SynthesisResult:
    """Fit F = C prod t_k^e_k to the exact model over ``ranges`` of ``base`` (THEORY section 10).

    ln F = ln C + sum_k e_k ln t_k by least squares (numpy.linalg.lstsq on the QR factor of
    [1, ln t_1 .. ln t_K]); r^2 = 1 - SSE / SST of ln F; e = 100 (F_rule / F_exact - 1) [%];
    C_q = C exp(quantile_q(ln F_exact - ln F_rule)). ``progress(fraction)`` is called after each
    block, ``cancel()`` before each (True raises SynthesisCancelled). Peak memory: 9 bytes per
    sample plus one block's working set (see the module docstring).
    """
    t0 = time.perf_counter()
    rng = validate_ranges(ranges)
    terms = tuple(terms)
    if not terms:
        raise PhysicalInputError("terms", "give at least one term")
    if len(set(terms)) != len(terms):
        raise PhysicalInputError("terms", "a term is listed twice")
    for t in terms:
        if t not in TERMS:
            raise PhysicalInputError("terms", f"unknown term {t!r}; use one of {', '.join(TERMS)}")
    if target not in TARGETS:
        raise PhysicalInputError("target", f"target must be one of {', '.join(TARGETS)}")
    samples = int(samples)
    if not len(terms) + 2 <= samples <= MAX_SAMPLES:
        raise PhysicalInputError("samples", f"samples must be between {len(terms) + 2} and {MAX_SAMPLES}")
    if not 0.0 < conservative_quantile < 1.0:
        raise PhysicalInputError("conservative_quantile", "conservative_quantile must lie in (0, 1)")
    _check_structure(base, mass_distribution, table)
    if seed is None:  # both passes must draw the same samples: fix a fresh seed and report it
        seed = int(np.random.SeedSequence().entropy % 2**63)
    k = len(terms)
    y_store = np.empty(samples, dtype=np.float32)  # ln F - y_ref, then the residual in place
    d61_store = np.empty(samples, dtype=np.float32)  # ln F_61 - ln F_exact
    ok_store = np.zeros(samples, dtype=bool)
    in61 = 0
    refusals: dict[str, int] = {}
    r_fac = np.zeros((0, k + 2))  # running R of [1, ln t - x_ref | ln F - y_ref]
    x_ref = y_ref = None
    lmin = np.full(k, np.inf)
    lmax = np.full(k, -np.inf)
    s1 = s2 = 0.0
    n_blocks = -(-samples // block)
    solve_s = 0.0
    pos = 0
    for b, smp in enumerate(sample_blocks(rng, samples, sampling=sampling, seed=seed, block=block)):
        if cancel is not None and cancel():
            raise SynthesisCancelled("rule synthesis cancelled")
        m = len(next(iter(smp.values())))
        if b == 0:
            # a term that does not vary is refused before any solving (checked again over all samples)
            _check_spread(terms, np.log(np.abs(term_values(case_batch(base, smp), terms)) + 1e-300), None, None)
        ts = time.perf_counter()
        ex = evaluate_exact(base, smp, target=target, terms=terms, mass_distribution=mass_distribution, table=table)
        solve_s += time.perf_counter() - ts
        for key, v in ex.refusals.items():
            refusals[key] = refusals.get(key, 0) + v
        ok = ex.accepted
        sl = slice(pos, pos + m)
        ok_store[sl] = ok
        y = np.log(ex.target)
        lt = np.log(ex.terms)
        if ok.any():
            if x_ref is None:
                x_ref = np.mean(lt[ok], axis=0)
                y_ref = float(np.mean(y[ok]))
            lo, hi = np.min(lt[ok], axis=0), np.max(lt[ok], axis=0)
            lmin, lmax = np.minimum(lmin, lo), np.maximum(lmax, hi)
            a = np.column_stack([np.ones(int(ok.sum())), lt[ok] - x_ref, y[ok] - y_ref])
            r_fac = np.linalg.qr(np.vstack([r_fac, a]), mode="r")
            d = y[ok] - y_ref
            s1 += float(d.sum())
            s2 += float(d @ d)
            in61 += int(np.sum(ex.eq61_in_range & ok))
        y_store[sl] = np.where(ok, y - (y_ref or 0.0), np.nan)
        with np.errstate(invalid="ignore", divide="ignore"):
            d61_store[sl] = np.log(ex.eq61_n) - y
        pos += m
        if progress is not None:
            progress(0.95 * (b + 1) / n_blocks)
    n_fit = int(ok_store.sum())
    n_refused = samples - n_fit
    if n_fit < k + 2:
        raise PhysicalInputError("ranges", f"only {n_fit} of {samples} samples could be solved (refusals: {refusals}); "
                                           "too few to fit")
    _check_spread(terms, None, lmin, lmax)
    rx = r_fac[: k + 1, : k + 1]
    ry = r_fac[: k + 1, k + 1]
    sol, _, rank, _ = np.linalg.lstsq(rx, ry, rcond=None)
    e = sol[1:]
    ln_c = y_ref + sol[0] - float(e @ x_ref)
    # pass 2: the same samples again (no solver): residuals r = ln F_exact - ln F_rule in place
    pos = 0
    sse = 0.0
    for b, smp in enumerate(sample_blocks(rng, samples, sampling=sampling, seed=seed, block=block)):
        if cancel is not None and cancel():
            raise SynthesisCancelled("rule synthesis cancelled")
        m = len(next(iter(smp.values())))
        sl = slice(pos, pos + m)
        ok = ok_store[sl]
        lt = np.log(term_values(case_batch(base, smp), terms)[ok])
        resid = (y_store[sl][ok].astype(float) + y_ref) - (ln_c + lt @ e)
        sse += float(resid @ resid)
        y_store[sl][ok] = resid
        pos += m
        if progress is not None:
            progress(0.95 + 0.05 * (b + 1) / n_blocks)
    # the fitted residuals: y_store itself when nothing was refused, else a compact copy (4 B per fitted sample)
    r = y_store if n_fit == samples else y_store[ok_store]
    del y_store
    sst = s2 - s1 * s1 / n_fit
    r2 = 1.0 - sse / sst if sst > 0 else float("nan")
    q_r = float(np.quantile(r, conservative_quantile, overwrite_input=True))  # partitions r in place, no copy
    err = _percentiles_of_error(r)
    err_q = ErrorPercentiles(**{f.name: 100.0 * ((1.0 + getattr(err, f.name) / 100.0) * np.exp(q_r) - 1.0)
                                 for f in fields(ErrorPercentiles)})
    del r
    coefficient = float(np.exp(ln_c))
    eq61 = None
    if target == "fmax_normal_n":
        d61 = d61_store if n_fit == samples else d61_store[ok_store]
        del d61_store
        eq61 = Eq61Comparison(_percentiles_of_error(np.negative(d61, out=d61)), in61 / n_fit)
    warn = []
    if rank < k + 1:
        warn.append(f"the terms are collinear over these ranges (rank {rank} of {k + 1}): the exponents are the "
                    "minimum-norm solution and not unique")
    if n_refused:
        warn.append(f"{n_refused} of {samples} samples were refused by the model and not fitted: {refusals}")
    if progress is not None:
        progress(1.0)
    return SynthesisResult(
        target=target, terms=terms, coefficient=coefficient, exponents=tuple(float(v) for v in e),
        coefficient_conservative=float(coefficient * np.exp(q_r)), conservative_quantile=float(conservative_quantile),
        formula=format_formula(target, terms, coefficient, e), r2=float(r2), rank=int(rank), samples=samples,
        fitted=n_fit, refused=n_refused, refusals=refusals, error_percent=err, error_percent_conservative=err_q,
        eq61=eq61, sampling=sampling, seed=seed, ranges=rng, mass_distribution=mass_distribution,
        solve_seconds=solve_s, total_seconds=time.perf_counter() - t0, warnings=tuple(warn),
    )


def _check_spread(terms, log_values, lmin, lmax) -> None:
    """Refuse a term whose logarithm does not vary: ptp(ln t) <= TERM_SPREAD_MIN (1 + max |ln t|)."""
    if log_values is not None:
        lmin, lmax = np.min(log_values, axis=0), np.max(log_values, axis=0)
    for t, lo, hi in zip(terms, lmin, lmax):
        if not np.isfinite(lo) or hi - lo <= TERM_SPREAD_MIN * (1.0 + max(abs(lo), abs(hi))):
            raise PhysicalInputError("terms", f"term {t!r} does not vary over these ranges and cannot be fitted; "
                                              "drop it or widen a range it depends on")


__all__ = [
    "BLOCK", "EQ61_COEFFICIENT", "EQ61_EXPONENTS", "MAX_SAMPLES", "SAMPLINGS", "TARGETS", "TERMS", "VARIABLES", "Eq61Comparison", "ErrorPercentiles",
    "ExactBatch", "Range", "SynthesisCancelled", "SynthesisResult", "case_batch", "draw_samples", "evaluate_exact",
    "floe_mass_kg", "format_formula", "rule_value", "sample_blocks", "synthesize_rule", "term_values", "validate_ranges",
]
