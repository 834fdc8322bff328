"""Design-rule synthesis (issue 15): what ``POST /api/v1/rules/synthesis``, the ``rule_synthesis`` job
kind, the ``/rules/synthesis`` page and ``fmax synthesize`` do (docs/api.md, docs/theory.md §10).

The ranges arrive keyed by the sweep's dotted API paths in API units (deg, kn, t, MN/m); they are
resolved as the sweep resolves its parameter (app.sweep.resolve), checked against the field's own
bounds (both ends: a range that leaves the model's validity is a 422 naming ``ranges.<path>``)
and converted to the SI names of core.studies.synthesis. Every conversion is linear (a scale
factor), so a log-uniform range in API units is the same log-uniform range in SI.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Annotated

import numpy as np
from pydantic import TypeAdapter, ValidationError

from app.convert import ensure_finite, headon_inputs, provenance
from app.schemas.synthesis import SYNC_MAX_SAMPLES, RuleSynthesisRequest
from app.sweep import GEOSIM, SWEEPABLE, SweepError, resolve
from core.constants import KNOT, MN, TONNE
from core.headon.system import PhysicalInputError
from core.studies.synthesis import (
    EQ61_EXPONENTS,
    Range,
    SynthesisResult,
    draw_samples,
    evaluate_exact,
    rule_value,
    synthesize_rule,
)

#: API path -> (core name, factor to SI). The paths a synthesis can range.
RANGE_PATHS: dict[str, tuple[str, float]] = {
    "ship.length_m": ("length_m", 1.0),
    "ship.displacement_t": ("mass_kg", TONNE),
    "ship.waterplane_area_m2": ("waterplane_area_m2", 1.0),
    "ship.stem_angle_deg": ("stem_angle_rad", math.pi / 180.0),
    "ship.waterline_angle_deg": ("waterline_angle_rad", math.pi / 180.0),
    "ship.added_mass_surge": ("added_mass_surge", 1.0),
    "ship.added_mass_heave": ("added_mass_heave", 1.0),
    "ship.pitch_gyradius": ("pitch_gyradius", 1.0),
    "ship.waterplane_gyradius": ("waterplane_gyradius", 1.0),
    "ship.hull_stiffness_lambda": ("hull_stiffness_lambda", 1.0),
    "ice.equivalent_stiffness_mn_m": ("keq_n_m", MN),
    "ice.kappa": ("kappa", 1.0),
    "ice.friction": ("friction", 1.0),
    "ice.floe.diameter_m": ("floe.diameter_m", 1.0),
    "ice.floe.thickness_m": ("floe.thickness_m", 1.0),
    "ice.floe.density_kg_m3": ("floe.density_kg_m3", 1.0),
    "speed_kn": ("speed_m_s", KNOT),
    "speed_m_s": ("speed_m_s", 1.0),
    GEOSIM: ("geosim_scale", 1.0),
}
CORE_TO_PATH = {core: path for path, (core, _) in RANGE_PATHS.items() if path != "speed_m_s"}
TARGET_SI = {"fmax_normal_mn": "fmax_normal_n", "fmax_vertical_mn": "fmax_vertical_n", "moment_peak_mnm": "moment_peak_nm"}
#: terms that a range path drives (a term is refused as not varying when none of its inputs is ranged)
TERM_LABELS = {"kappa": "κ", "sin_stem_angle": "sin β", "tan_stem_angle": "tan β",
               "displacement_buoyancy": "(M ρ<sub>w</sub> g A<sub>wp</sub>)", "speed_m_s": "v",
               "mass_ratio": "(M / m<sub>floe</sub>)", "floe_mass_factor": "(μ / (1 + μ))",
               "hull_stiffness_lambda": "λ", "length_m": "L"}


def _err(field: str, message: str) -> PhysicalInputError:
    return PhysicalInputError(field, message)


def _check_end(path: str, value: float, end: str) -> None:
    field = f"ranges.{path}.{end}"
    if path == GEOSIM:
        if not 0.0 < value <= 10.0:
            raise _err(field, f"geosim_scale must lie in (0, 10] (got {value:g})")
        return
    info = SWEEPABLE[path]
    try:
        TypeAdapter(Annotated[float, *info.metadata]).validate_python(value, strict=True)
    except ValidationError as exc:
        raise _err(field, f"{path} = {value:g} leaves the model's validity: {exc.errors()[0]['msg']}") from None


@dataclass(frozen=True)
class SynthesisInputs:
    params: object  # core HeadOnParams (SI) of the base case
    mass_distribution: str
    table: tuple | None
    ranges: dict[str, Range]  # core names, SI
    paths: dict[str, str]  # API path -> core name
    target: str  # SI target name


def synthesis_inputs(req: RuleSynthesisRequest) -> SynthesisInputs:
    """Resolve, validate and convert the request (raises PhysicalInputError / SweepError naming the field)."""
    inp = headon_inputs(req.case)
    out: dict[str, Range] = {}
    paths: dict[str, str] = {}
    # in the order of the sorted keys: each range is one dimension of the sample sequence, so the samples
    # depend on the set of ranges and not on the key order of the JSON (which a job store may re-sort)
    for key, r in sorted(req.ranges.items()):
        try:
            path = resolve(key, f"ranges.{key}")
        except SweepError as exc:
            raise _err(f"ranges.{key}", str(exc)) from None
        if path not in RANGE_PATHS:
            raise _err(f"ranges.{key}", f"{path!r} cannot be ranged in a synthesis; use one of {', '.join(RANGE_PATHS)}")
        core, factor = RANGE_PATHS[path]
        if core in out:
            raise _err(f"ranges.{key}", f"{path} is ranged twice (as {CORE_TO_PATH.get(core, core)})")
        if r.min > r.max:
            raise _err(f"ranges.{key}", f"min ({r.min:g}) is larger than max ({r.max:g})")
        if r.log and r.min <= 0:
            raise _err(f"ranges.{key}", "a log-uniform range needs min > 0")
        _check_end(path, r.min, "min")
        _check_end(path, r.max, "max")
        if core.startswith("floe.") and inp.params.floe is None:
            raise _err(f"ranges.{key}", f"{path} needs a floe in the case (case.ice.floe); the case has infinite ice")
        if core == "hull_stiffness_lambda" and inp.params.bending_modes == 0:
            raise _err(f"ranges.{key}", "the case's hull is rigid (no bending modes): give a hull stiffness in case.ship")
        out[core] = Range(r.min * factor, r.max * factor, r.log)
        paths[path] = core
    if "kappa" in out and "keq_n_m" in out:
        raise _err("ranges.ice.kappa", "range ice.kappa or ice.equivalent_stiffness_mn_m, not both")
    if "floe.diameter_m" in out or "floe.thickness_m" in out:
        d = out.get("floe.diameter_m", Range(*(2 * [float(inp.params.floe.diameter_m)])))
        h = out.get("floe.thickness_m", Range(*(2 * [float(inp.params.floe.thickness_m)])))
        if d.max < 2.0 * h.min:
            raise _err("ranges.ice.floe.diameter_m", "every floe of these ranges is narrower than twice its thickness: "
                                                     "not a plate (eqs 31-37)")
    return SynthesisInputs(inp.params, inp.mass_distribution, inp.table, out, paths, TARGET_SI[req.target])


def _map_field(field: str) -> str:
    """core field names (ranges.<core name>) -> the request's (ranges.<API path>)."""
    if field.startswith("ranges."):
        core = field.removeprefix("ranges.")
        if core in CORE_TO_PATH:
            return "ranges." + CORE_TO_PATH[core]
    if field.startswith("ship.") or field.startswith("ice."):
        return "case." + field
    return field


def check_sync(req: RuleSynthesisRequest) -> None:
    if req.samples > SYNC_MAX_SAMPLES:
        raise _err("samples", f"{req.samples} samples exceed the synchronous limit of {SYNC_MAX_SAMPLES}; submit a job "
                              "of kind rule_synthesis (POST /api/v1/jobs) for up to 10^7")


def check(req: RuleSynthesisRequest) -> SynthesisInputs:
    """All validation that needs no solving (the job kind's check at submission)."""
    si = synthesis_inputs(req)
    # a term that no ranged input drives does not vary: refused before any work (core checks it again on the samples)
    try:
        probe = evaluate_exact(si.params, draw_samples(si.ranges, 16, sampling="sobol", seed=0), target="fmax_normal_n",
                               terms=(), mass_distribution=si.mass_distribution, table=si.table)
        del probe
        from core.studies.synthesis import case_batch, term_values

        tv = term_values(case_batch(si.params, draw_samples(si.ranges, 64, sampling="random", seed=0)), req.terms)
    except PhysicalInputError as exc:
        raise _err(_map_field(exc.field), str(exc)) from None
    with np.errstate(all="ignore"):
        lt = np.log(np.abs(tv))
    for k, t in enumerate(req.terms):
        col = lt[:, k]
        col = col[np.isfinite(col)]
        if col.size == 0 or np.ptp(col) <= 1e-9 * (1.0 + np.max(np.abs(col))):
            raise _err(f"terms.{k}", f"term {t!r} does not vary over these ranges and cannot be fitted; drop it or "
                                     "range an input it depends on")
    return si


def _errors(e) -> dict:
    return {"min": e.min, "p5": e.p5, "p50": e.p50, "p95": e.p95, "max": e.max}


def formula_html(target: str, terms, coefficient: float, exponents) -> str:
    """The rule typeset: 'F<sub>n,max</sub> [N] = 0.81 κ<sup>0.357</sup> ...' (HTML, SI terms)."""
    lhs = {"fmax_normal_mn": "F<sub>n,max</sub> [N]", "fmax_vertical_mn": "F<sub>z</sub> [N]",
           "moment_peak_mnm": "M<sub>peak</sub> [N m]"}[target]
    parts = [f"{coefficient:.4g}"] + [f"{TERM_LABELS[t]}<sup>{e:.3f}</sup>" for t, e in zip(terms, exponents)]
    return f"{lhs} = " + " · ".join(parts)


def result_dict(req: RuleSynthesisRequest, res: SynthesisResult) -> dict:
    """SynthesisResult (SI) -> the RuleSynthesisResult fields."""
    eq61 = None
    if res.eq61 is not None:
        eq61 = {"error_percent": _errors(res.eq61.error_percent),
                "in_validity_range_fraction": res.eq61.in_validity_range_fraction,
                "exponents": {t: EQ61_EXPONENTS[t] for t in res.terms if t in EQ61_EXPONENTS}}
    return ensure_finite({
        "target": req.target, "terms": list(res.terms), "coefficient": res.coefficient, "exponents": list(res.exponents),
        "coefficient_conservative": res.coefficient_conservative, "conservative_quantile": res.conservative_quantile,
        "formula": res.formula, "formula_html": formula_html(req.target, res.terms, res.coefficient, res.exponents),
        "fit": {"r2": res.r2, "samples": res.samples, "fitted": res.fitted, "refused": res.refused,
                "refusals": [{"reason": k, "count": int(v)} for k, v in sorted(res.refusals.items())],
                "rank": res.rank, "error_percent": _errors(res.error_percent),
                "error_percent_conservative": _errors(res.error_percent_conservative)},
        "comparison": {"eq61": eq61}, "sampling": res.sampling, "seed": res.seed,
        "ranges": {k: v.model_dump() for k, v in req.ranges.items()}, "warnings": list(res.warnings),
        "timing": {"solve_s": res.solve_seconds, "total_s": res.total_seconds},
        "provenance": provenance(req, "rule of eq 61's form fitted by least squares in log space to the exact analytical "
                                      "head-on solution over sampled ranges (docs/theory.md §10)"),
    })


def run(req: RuleSynthesisRequest, progress: Callable[[float], None] | None = None,
        cancel: Callable[[], bool] | None = None) -> tuple[SynthesisInputs, SynthesisResult]:
    si = check(req)
    try:
        res = synthesize_rule(si.params, si.ranges, target=si.target, terms=tuple(req.terms), samples=req.samples,
                              sampling=req.sampling, seed=req.seed, conservative_quantile=req.conservative_quantile,
                              mass_distribution=si.mass_distribution, table=si.table, progress=progress, cancel=cancel)
    except PhysicalInputError as exc:
        raise _err(_map_field(exc.field), str(exc)) from None
    return si, res


def synthesize(req: RuleSynthesisRequest, progress=None, cancel=None) -> dict:
    """The answer of the REST call, the job and the CLI (no synchronous limit here: callers check it)."""
    return result_dict(req, run(req, progress, cancel)[1])


def synthesize_sync(req: RuleSynthesisRequest) -> dict:
    """The synchronous endpoint: held to the sample limit, stopped at the request deadline (app.deadline)."""
    from app import deadline

    check_sync(req)
    return synthesize(req, cancel=deadline.should_cancel())


def sample_table(req: RuleSynthesisRequest, si: SynthesisInputs, res: SynthesisResult, *, max_rows: int = 20000) -> dict:
    """The samples of a synthesis (the first ``max_rows``) with exact, rule and eq 61 values in API units:
    columns name -> list, for the page's plots and CSV. Draws the same samples as the fit (same seed)."""
    n = min(req.samples, max_rows)
    smp = draw_samples(si.ranges, req.samples, sampling=req.sampling, seed=res.seed) if n == req.samples else \
        {k: v[:n] for k, v in draw_samples(si.ranges, req.samples, sampling=req.sampling, seed=res.seed).items()}
    ex = evaluate_exact(si.params, smp, target=si.target, terms=res.terms, mass_distribution=si.mass_distribution,
                        table=si.table)
    ok = ex.accepted
    rule = np.full(n, np.nan)
    rule[ok] = rule_value(res.coefficient, res.exponents, ex.terms[ok])
    cols = {}
    for path, core in si.paths.items():
        cols[path] = (np.asarray(smp[core]) / RANGE_PATHS[path][1]).tolist()
    scale = MN
    cols[f"exact_{req.target}"] = (ex.target / scale).tolist()
    cols[f"rule_{req.target}"] = (rule / scale).tolist()
    cols["rule_error_percent"] = (100.0 * (rule / ex.target - 1.0)).tolist()
    if req.target == "fmax_normal_mn":
        cols["eq61_fmax_normal_mn"] = np.where(ok, ex.eq61_n / MN, np.nan).tolist()
        cols["eq61_error_percent"] = np.where(ok, 100.0 * (ex.eq61_n / ex.fmax_normal_n - 1.0), np.nan).tolist()
    cols["accepted"] = ok.tolist()
    return cols


__all__ = ["RANGE_PATHS", "check", "check_sync", "formula_html", "result_dict", "run", "sample_table", "synthesis_inputs",
           "synthesize", "synthesize_sync"]
