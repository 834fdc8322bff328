"""The exact analytical model on a block of samples (docs/theory.md sections 2-3, 10): the rule's terms,
the target values and the per-case refusals, counted by reason (see the package docstring)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields, replace

import numpy as np

from core.constants import G, MAX_BENDING_MODES, RHO_W
from core.contact import friction_factors
from core.headon.analytical import fmax_batch
from core.headon.girder import P2_COEFF_RANGE, consistent_shape, p2_coefficient, peak_moment_batch, station_grid
from core.headon.one_line import in_validity_range, one_line_fmax_n
from core.headon.system import MAX_KAPPA, FloeParams, HeadOnParams, PhysicalInputError
from core.studies.synthesis.sampling import _PARAM_FIELDS, case_batch

#: Cases per call of the moment envelope (its working set is ~ 60 kB per case).
MOMENT_CHUNK = 512
#: Stations of the hull girder grid for the moment target (as solve_headon's default).
MOMENT_STATIONS = 201
TARGETS = ("fmax_normal_n", "fmax_vertical_n", "moment_peak_nm")
TERMS = ("kappa", "sin_stem_angle", "tan_stem_angle", "displacement_buoyancy", "speed_m_s", "mass_ratio",
         "floe_mass_factor", "hull_stiffness_lambda", "length_m")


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


def _solve_isolating(p: HeadOnParams, idx: np.ndarray, target, mass_distribution, table, out_t, out_f, refusals,
                     raised=None):
    """Solve cases ``idx``; when the batch is refused, bisect to find and count the refused cases
    (marked in the bool array ``raised`` when given)."""
    try:
        t, f = _solve(_subset(p, idx), target, mass_distribution, table)
        out_t[idx], out_f[idx] = t, f
        return
    except (PhysicalInputError, ArithmeticError, FloatingPointError) as exc:
        if idx.size == 1:
            reason = f"model:{getattr(exc, 'field', type(exc).__name__)}"
            refusals[reason] = refusals.get(reason, 0) + 1
            if raised is not None:
                raised[idx] = True
            return
    half = idx.size // 2
    _solve_isolating(p, idx[:half], target, mass_distribution, table, out_t, out_f, refusals, raised)
    _solve_isolating(p, idx[half:], target, mass_distribution, table, out_t, out_f, refusals, raised)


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
    raised = np.zeros(n, dtype=bool)
    if idx.size:
        with np.errstate(all="ignore"):
            _solve_isolating(p, idx, target, mass_distribution, table, out_t, out_f, refusals, raised)
    ok = np.isfinite(out_t) & (out_t > 0) & ~refused
    lost = ~ok & ~refused & np.isfinite(out_t)  # solved but not positive: no logarithm
    if lost.any():
        refusals["non_positive"] = refusals.get("non_positive", 0) + int(lost.sum())
    no_value = ~refused & ~raised & ~np.isfinite(out_t)  # solved without an error, but no finite value
    if no_value.any():
        refusals["non_finite"] = int(no_value.sum())  # no other step counts this reason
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
