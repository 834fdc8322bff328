"""Design studies page (issue 8): ``GET /studies``, ``GET /studies/sweep``, ``GET /studies/floe-size``.

(a) an analytical sweep of one parameter over a range, through ``app.services.headon.sweep`` (the
    same function as ``POST /api/v1/headon/sweep``, so the table equals the API), with Fmax vs the
    parameter, a table, a CSV download and, for kappa, the frequencies and amplitudes A_j (Figs 6-7);
(b) a floe-size study through ``app.services.studies.floe_size`` (``POST /api/v1/headon/floe-size``):
    Fmax vs floe diameter with the infinite-ice value and the design force (Fig 27) and the
    lifetime exceedance curve.

The case is the M.V. ARCTIC example, or the case given by the same query parameters as
``GET /report`` (the report links here with its case). Study inputs have their own prefixed names
(``sw.*``, ``fs.*``). Bad entries: 422 with the message next to the field, never a 500.
"""

from __future__ import annotations

import copy
import csv
import io
import logging
import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from fastapi import APIRouter, Request
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import HTMLResponse
from pydantic import ValidationError

from app.schemas.headon import ARCTIC_EXAMPLE, ARCTIC_FLOE_EXAMPLE
from app.schemas.studies import FloeSizeRequest
from app.schemas.sweep import HeadOnSweepRequest
from app.services.headon import sweep
from app.services.studies import floe_size
from app.sweep import SweepError
from app.web.forms import FIELDS, FORM_ERROR, FormState, form_values, share_query, validate_form
from app.web.plots import Panel, Series, panels_svg
from app.web.report import _data_url, fmt
from app.web.sections import PAGE_PARAMS
from app.web.templating import render
from core.headon.system import PhysicalInputError

log = logging.getLogger(__name__)

router = APIRouter(include_in_schema=False)

MAX_POINTS = 200  #: points of a sweep on the page (the JSON API allows far more)


@dataclass(frozen=True)
class SweepParam:
    key: str
    label: str
    api: str  # the ``parameter`` of POST /api/v1/headon/sweep
    unit: str
    start: str
    stop: str
    points: str
    needs: str = ""  # "floe" | "c1"


SWEEP_PARAMS: tuple[SweepParam, ...] = (
    SweepParam("speed_kn", "ram speed v", "speed_kn", "kn", "1", "10", "19"),
    SweepParam("kappa", "non-dimensional ice stiffness κ (eq 52)", "ice.kappa", "–", "0.05", "1.5", "30"),
    SweepParam("stem_angle_deg", "stem angle β", "ship.stem_angle_deg", "deg", "15", "60", "19"),
    SweepParam("waterline_angle_deg", "half entrance angle α", "ship.waterline_angle_deg", "deg", "15", "60", "19"),
    SweepParam("friction", "friction μ", "ice.friction", "–", "0", "0.3", "16"),
    SweepParam("hull_stiffness_lambda", "hull stiffness λ (eq 29)", "ship.hull_stiffness_lambda", "–", "5", "100", "20"),
    SweepParam("floe_diameter_m", "floe diameter D", "ice.floe.diameter_m", "m", "50", "2000", "40", "floe"),
    SweepParam("floe_thickness_m", "floe thickness H", "ice.floe.thickness_m", "m", "1", "10", "19", "floe"),
    SweepParam("geosim_scale", "geosim scale s (L s, M s³, Awp s²)", "geosim_scale", "–", "0.5", "2", "16"),
    SweepParam("pressure_exponent_c2", "pressure-area exponent C2 (eq 70 correction)", "ice.pressure_exponent_c2", "–",
               "0", "0.9", "10", "c1"),
)
SWEEP_BY_KEY = {p.key: p for p in SWEEP_PARAMS}

#: the study fields: name -> (label, unit, default, help)
SWEEP_FIELDS = {
    "sw.parameter": ("Parameter", "", "kappa", ""),
    "sw.from": ("From", "", "", "blank: the parameter's default range"),
    "sw.to": ("To", "", "", ""),
    "sw.points": ("Points", "", "", f"2 to {MAX_POINTS}, evenly spaced"),
}
FLOE_KINDS = (("power_law", "power law P(D > d) = (d/d_min)^-e"), ("exponential", "exponential"),
              ("tabulated", "tabulated P(D ≤ d)"))
FLOE_FIELDS = {
    "fs.kind": ("Distribution", "", "power_law", ""),
    "fs.min_diameter_m": ("Smallest floe diameter d_min", "m", "10", ""),
    "fs.exponent": ("Power-law exponent e", "–", "1.5", "power law only"),
    "fs.mean_diameter_m": ("Mean diameter", "m", "", "exponential only (larger than d_min)"),
    "fs.max_diameter_m": ("Largest diameter (truncation)", "m", "", "optional"),
    "fs.diameters_m": ("Table: diameters", "m", "", "tabulated only: increasing, separated by spaces"),
    "fs.cumulative_probability": ("Table: P(D ≤ d)", "–", "", "tabulated only: non-decreasing, ending at 1"),
    "fs.impacts": ("Floe impacts over the design life", "–", "1000", ""),
    "fs.exceedance_probability": ("Lifetime exceedance probability", "–", "0.01", ""),
    "fs.thickness_m": ("Floe thickness H", "m", "", "blank: the case's floe, or 5 m"),
    "fs.density_kg_m3": ("Ice density", "kg/m³", "", "blank: the case's floe, or 900"),
}
STUDY_FIELDS = {**SWEEP_FIELDS, **FLOE_FIELDS}
#: model-level messages of FloeSizeDistributionSpec (by their start) -> the field they are about
_FS_RULES = (("exponential:", "fs.mean_diameter_m"), ("power_law:", "fs.exponent"), ("tabulated: give", "fs.diameters_m"),
             ("tabulated: diameters", "fs.diameters_m"), ("tabulated: cumulative", "fs.cumulative_probability"),
             ("max_diameter_m", "fs.max_diameter_m"))
_FS_DIST = {"fs.min_diameter_m": "min_diameter_m", "fs.exponent": "exponent", "fs.mean_diameter_m": "mean_diameter_m",
            "fs.max_diameter_m": "max_diameter_m", "fs.diameters_m": "diameters_m",
            "fs.cumulative_probability": "cumulative_probability"}


StudyState = FormState  # the studies forms keep values and per-field messages like the head-on form


# ---------------------------------------------------------------- the case

@dataclass
class Case:
    payload: dict | None  # HeadOnRequest JSON, or None when the link's case is invalid
    query: str  # the case's query string ("" for the default example)
    given: bool  # True: from the query; False: the ARCTIC example
    errors: list[str] = field(default_factory=list)
    label: str = "M.V. ARCTIC example (report Table 2, 4 kn, infinite ice)"


def _case(raw: Mapping[str, str]) -> Case:
    case_raw = {k: v for k, v in raw.items() if k in FIELDS}
    unknown = sorted(k for k in raw if k not in FIELDS and k not in STUDY_FIELDS and k not in PAGE_PARAMS)
    if not case_raw:
        c = Case(copy.deepcopy(ARCTIC_EXAMPLE), "", False)
    else:
        req, state = validate_form(case_raw)
        if req is None:
            errs = [f"{FIELDS[n].label if n in FIELDS else 'case'}: {m}" for n, ms in state.errors.items() for m in ms]
            return Case(None, "", True, errs)
        values = form_values(req)
        c = Case(req.model_dump(mode="json", exclude_none=True), share_query(values), True,
                 label="the case of the report link")
    if unknown:
        c.errors.append("unknown parameter(s): " + ", ".join(unknown[:10]))
    return c


# ---------------------------------------------------------------- parsing helpers

def _num(state: StudyState, name: str, *, required: bool = False, integer: bool = False):
    text = state.values.get(name, "").strip()
    if not text:
        if required:
            state.add(name, "Field required")
        return None
    try:
        v = float(text)
    except ValueError:
        state.add(name, f"not a number (got {text[:40]!r})")
        return None
    if not math.isfinite(v):
        state.add(name, "must be a finite number")
        return None
    if integer:
        if not v.is_integer():
            state.add(name, "must be a whole number")
            return None
        return int(v)
    return v


def _numlist(state: StudyState, name: str):
    text = state.values.get(name, "").strip()
    if not text:
        return None
    out = []
    for t in text.replace(",", " ").replace(";", " ").split():
        try:
            v = float(t)
        except ValueError:
            state.add(name, f"not a number: {t[:30]!r}")
            return None
        if not math.isfinite(v):
            state.add(name, "numbers must be finite")
            return None
        out.append(v)
    return out


def _state(raw: Mapping[str, str], names) -> StudyState:
    return StudyState({n: str(raw.get(n, STUDY_FIELDS[n][2]) or "").strip() for n in names})


def _loc_field(loc: tuple, mapping: Mapping[tuple, str], default: str) -> str:
    loc = tuple(str(p) for p in loc)
    for n in range(len(loc), 0, -1):
        if loc[:n] in mapping:
            return mapping[loc[:n]]
    return default


# ---------------------------------------------------------------- (a) sweep

def run_sweep_page(raw: Mapping[str, str], case: Case) -> tuple[StudyState, dict | None]:
    state = _state(raw, SWEEP_FIELDS)
    key = state.values["sw.parameter"] or "kappa"
    p = SWEEP_BY_KEY.get(key)
    if p is None:
        state.add("sw.parameter", f"choose one of {', '.join(SWEEP_BY_KEY)}")
        return state, None
    for name, default in (("sw.from", p.start), ("sw.to", p.stop), ("sw.points", p.points)):
        if not state.values[name]:
            state.values[name] = default
    lo, hi = _num(state, "sw.from", required=True), _num(state, "sw.to", required=True)
    n = _num(state, "sw.points", required=True, integer=True)
    if n is not None and not 2 <= n <= MAX_POINTS:
        state.add("sw.points", f"give 2 to {MAX_POINTS} points")
    if lo is not None and hi is not None and lo == hi:
        state.add("sw.to", "must differ from From")
    if case.payload is None or state.errors:
        return state, None
    payload = copy.deepcopy(case.payload)
    note = ""
    if p.needs == "floe" and not payload["ice"].get("floe"):
        if case.given:
            state.add("sw.parameter", "this parameter needs a round floe: the case has infinite ice (choose a floe on the form)")
            return state, None
        payload = copy.deepcopy(ARCTIC_FLOE_EXAMPLE)
        note = "M.V. ARCTIC example with its 328 m, 5 m thick floe (a floe parameter needs a floe)"
    if p.needs == "c1" and payload["ice"].get("pressure_c1_mpa") is None:
        if case.given:
            state.add("sw.parameter", "C2 acts only with the pressure-area law: give the ice by C1 on the form")
            return state, None
        payload["ice"] = {k: v for k, v in payload["ice"].items() if k not in ("equivalent_stiffness_mn_m", "kappa")}
        payload["ice"]["pressure_c1_mpa"] = 3.0
        note = "M.V. ARCTIC example with the ice given by C1 = 3 MPa (C2 needs the pressure-area law)"
    values = np.linspace(lo, hi, n).tolist()
    body = {"case": payload, "parameter": p.api, "values": values, "include_modes": p.key == "kappa"}
    if p.key == "pressure_exponent_c2":
        # work-around: a one-parameter sweep of ice.pressure_exponent_c2 fails in core.studies.sweep (the batch
        # size is taken from the ship/scenario arrays only); a second axis of one value, the case's own speed,
        # gives the same numbers (shape [n, 1])
        speed_key = "speed_kn" if payload.get("speed_kn") is not None else "speed_m_s"
        body.update(parameter2=speed_key, values2=[float(payload[speed_key])])
    try:
        sreq = HeadOnSweepRequest.model_validate(body)
        out = sweep(sreq)
    except SweepError as exc:
        parts = exc.field.split(".")
        if parts[0] == "values":
            idx = int(parts[1]) if len(parts) > 1 and parts[1].isdigit() else None
            msg = str(exc) + (f" (point {idx + 1} of {n}: {values[idx]:.6g})" if idx is not None else "")
            if "exceed" in str(exc):
                targets = ["sw.points"]
            elif idx is None:  # the range as a whole: both ends
                targets = ["sw.from", "sw.to"]
            else:
                targets = ["sw.to" if idx == n - 1 else "sw.from"]
            for t in targets:
                state.add(t, msg)
        else:
            state.add("sw.parameter", str(exc))
        return state, None
    except ValidationError as exc:
        for err in exc.errors():
            loc = tuple(str(x) for x in err.get("loc", ()))
            name = "sw.from" if loc[:1] == ("values",) else "sw.parameter" if loc[:1] == ("parameter",) else FORM_ERROR
            state.add(name, f"{'.'.join(loc[1:]) or 'case'}: {err.get('msg', 'invalid')}")
        return state, None
    except PhysicalInputError as exc:
        state.add(FORM_ERROR, f"{exc.field}: {exc}")
        return state, None
    except (ArithmeticError, ValueError) as exc:
        log.info("sweep not solvable: %s", exc)
        state.add(FORM_ERROR, f"the sweep could not be solved: {exc}")
        return state, None
    return state, _sweep_view(p, out, sreq, note)


SWEEP_COLUMNS = (("fmax_normal_mn", "F_n,max [MN]"), ("fmax_vertical_mn", "F_z [MN]"),
                 ("rule_fmax_normal_mn", "eq 61 [MN]"), ("c2_corrected_fmax_normal_mn", "r(C2) F_n,max [MN]"),
                 ("kappa", "κ"), ("time_of_max_s", "t_max [s]"), ("contact_duration_s", "t_c [s]"))


def _sweep_view(p: SweepParam, out: dict, sreq: HeadOnSweepRequest, note: str) -> dict:
    x = out["values"]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow([out["parameter"]] + [c for c, _ in SWEEP_COLUMNS])
    for i, v in enumerate(x):
        w.writerow([repr(float(v))] + [repr(float(out[c][i])) for c, _ in SWEEP_COLUMNS])
    xl = f"{p.label} [{p.unit}]"
    figs = [{"id": "fig-sweep", "caption": f"Maximum normal bow force against {p.label}: exact analytical solution, "
                                           "its vertical component and the eq 61 one-line formula.",
             "svg": panels_svg([Panel((Series(x, out["fmax_normal_mn"], "F_n,max (exact)", "o-", color="C0"),
                                       Series(x, out["fmax_vertical_mn"], "F_z vertical", "--", color="C3"),
                                       Series(x, out["rule_fmax_normal_mn"], "eq 61", ":", color="0.4"),
                                       *((Series(x, out["c2_corrected_fmax_normal_mn"], "r(C2) F_n,max (eq 70)", "-.",
                                                 color="C2"),) if p.key == "pressure_exponent_c2" else ())),
                                      xl, "force [MN]", f"Fmax vs {p.key}")], panel_height_in=3.0)}]
    modes = None
    if out.get("frequencies_hz"):
        freqs, amps = out["frequencies_hz"], out["amplitudes"]
        nm = min(len(f) for f in freqs)
        modes = {"n": nm, "frequencies_hz": freqs, "amplitudes": amps}
        figs.append({"id": "fig-kappa-modes",
                     "caption": "Frequencies f_j and amplitudes A_j (eq 60) of the coupled ship-ice system against κ "
                                "(cf. report Figs 6-7).",
                     "svg": panels_svg([
                         Panel(tuple(Series(x, [f[j] for f in freqs], f"f_{j + 1}", "-", color=f"C{j}") for j in range(nm)),
                               "κ", "frequency [Hz]", "Frequencies"),
                         Panel(tuple(Series(x, [a[j] for a in amps], f"A_{j + 1}", "-", color=f"C{j}") for j in range(nm)),
                               "κ", "amplitude A_j", "Amplitudes"),
                     ], columns=2, panel_height_in=2.8)})
    rows = [{"x": v, "cells": [out[c][i] for c, _ in SWEEP_COLUMNS]} for i, v in enumerate(x)]
    return {"param": p, "out": out, "rows": rows, "columns": SWEEP_COLUMNS, "figs": figs, "modes": modes, "note": note,
            "csv_href": _data_url(buf.getvalue(), "text/csv"), "request": sreq.model_dump(mode="json", exclude_none=True)}


# ---------------------------------------------------------------- (b) floe-size study

def run_floe_page(raw: Mapping[str, str], case: Case) -> tuple[StudyState, dict | None]:
    state = _state(raw, FLOE_FIELDS)
    kind = state.values["fs.kind"] or "power_law"
    if kind not in dict(FLOE_KINDS):
        state.add("fs.kind", f"choose one of {', '.join(dict(FLOE_KINDS))}")
    dist: dict = {"kind": kind}
    for name, key in _FS_DIST.items():
        v = _numlist(state, name) if key in ("diameters_m", "cumulative_probability") else _num(state, name)
        if v is not None:
            dist[key] = v
    impacts = _num(state, "fs.impacts", required=True, integer=True)
    pexc = _num(state, "fs.exceedance_probability", required=True)
    thick, dens = _num(state, "fs.thickness_m"), _num(state, "fs.density_kg_m3")
    if case.payload is None or state.errors:
        return state, None
    payload = copy.deepcopy(case.payload)
    floe = dict(payload["ice"].get("floe") or {"thickness_m": 5.0})
    if thick is not None:
        floe["thickness_m"] = thick
    if dens is not None:
        floe["density_kg_m3"] = dens
    # the study replaces the diameter; a valid placeholder keeps the case valid
    h = floe.get("thickness_m")
    floe["diameter_m"] = max(100.0, 2.0 * float(h) + 1.0) if isinstance(h, (int, float)) and math.isfinite(h) else 100.0
    payload["ice"]["floe"] = floe
    body = {"case": payload, "distribution": dist, "impacts": impacts, "exceedance_probability": pexc}
    mapping = {("impacts",): "fs.impacts", ("exceedance_probability",): "fs.exceedance_probability",
               ("case", "ice", "floe", "thickness_m"): "fs.thickness_m",
               ("case", "ice", "floe", "density_kg_m3"): "fs.density_kg_m3",
               **{("distribution", key): name for name, key in _FS_DIST.items()}, ("distribution", "kind"): "fs.kind"}
    try:
        freq = FloeSizeRequest.model_validate(body)
        out = floe_size(freq)
    except ValidationError as exc:
        for err in exc.errors():
            loc = tuple(str(x) for x in err.get("loc", ()))
            msg = str(err.get("msg", "invalid value")).removeprefix("Value error, ")
            name = _loc_field(loc, mapping, "")
            if not name:  # a model-level rule of the distribution: the field it is about
                name = next((n for prefix, n in _FS_RULES if msg.startswith(prefix)),
                            "fs.kind" if loc[:1] == ("distribution",) else FORM_ERROR)
            state.add(name, msg)
        return state, None
    except PhysicalInputError as exc:
        f = exc.field.split(".")
        name = _loc_field(tuple(f), {("ice", "floe", "thickness_m"): "fs.thickness_m",
                                     ("ice", "floe", "density_kg_m3"): "fs.density_kg_m3",
                                     **{(k,): n for n, k in _FS_DIST.items()}}, FORM_ERROR)
        state.add(name, str(exc))
        return state, None
    except (ArithmeticError, ValueError) as exc:
        log.info("floe-size study not solvable: %s", exc)
        state.add(FORM_ERROR, f"the floe-size study could not be solved: {exc}")
        return state, None
    return state, _floe_view(out, freq)


def _floe_view(out: dict, freq: FloeSizeRequest) -> dict:
    d, f = out["diameter_m"], out["fmax_normal_mn"]
    fd, dd, finf = out["design_force_mn"], out["design_diameter_m"], out["infinite_ice_fmax_mn"]
    design = (Series([dd], [fd], f"design {fd:.4g} MN at D = {dd:.4g} m", "o", color="C3"),) if dd is not None else ()
    pos = [(a, b) for a, b in zip(out["force_mn"], out["exceedance_lifetime"]) if b > 0]
    figs = [{"id": "fig-floe-size",
             "caption": "Maximum normal bow force against the floe diameter (cf. report Fig 27); horizontal lines: "
                        "the infinite-ice value (dashed) and the design force (dotted), dot: the design floe.",
             "svg": panels_svg([Panel((Series(d, f, "F_n,max(D)", color="C0"),
                                       Series([d[0], d[-1]], [finf, finf], f"infinite ice {finf:.4g} MN", "--", color="0.3"),
                                       Series([d[0], d[-1]], [fd, fd], "design force", ":", color="C3"),
                                       *design),
                                      "floe diameter D [m]", "F_n,max [MN]", "Fmax vs floe diameter", hlines=(),
                                      xscale="log")], panel_height_in=3.0)},
            {"id": "fig-exceedance",
             "caption": f"Lifetime exceedance probability of the bow force over {freq.impacts} impacts; horizontal line: "
                        f"the target {freq.exceedance_probability:g}, vertical line: the design force.",
             "svg": panels_svg([Panel((Series([a for a, _ in pos], [b for _, b in pos], "P(F exceeds f) over the life", color="C0"),
                                       Series([a for a, _ in pos][:1] + [a for a, _ in pos][-1:],
                                              [freq.exceedance_probability] * 2, "target probability", ":", color="C3")),
                                      "force f [MN]", "lifetime exceedance probability", "Lifetime exceedance",
                                      hlines=(), vlines=(fd,), yscale="log")], panel_height_in=3.0)}]
    synthesis_href = None
    if dd is not None and dd > d[0]:  # the design floe as the floe range of a rule synthesis (issue 15)
        from app.web.synthesis import design_floe_link

        synthesis_href = design_floe_link(freq.case.model_dump(mode="json", exclude_defaults=True), d[0], dd)
    return {"out": out, "figs": figs, "request": freq.model_dump(mode="json", exclude_none=True),
            "synthesis_href": synthesis_href}


# ---------------------------------------------------------------- pages

def _page(raw: Mapping[str, str], which: str | None) -> HTMLResponse:
    case = _case(raw)
    sweep_state, sweep_view = (run_sweep_page(raw, case) if which == "sweep" else (_state(raw, SWEEP_FIELDS), None))
    floe_state, floe_view = (run_floe_page(raw, case) if which == "floe" else (_state(raw, FLOE_FIELDS), None))
    if case.payload is not None and not floe_state.values["fs.thickness_m"]:
        fl = case.payload["ice"].get("floe")
        floe_state.values["fs.thickness_m"] = f"{fl['thickness_m']:g}" if fl else "5"
    bad = bool(case.errors) or bool(sweep_state.errors if which == "sweep" else floe_state.errors if which == "floe" else False)
    hidden = [(k, v) for k, v in raw.items() if k in FIELDS] if case.given else []
    return render("studies.html", 422 if bad else 200, case=case, hidden=hidden, which=which,
                  sweep_params=SWEEP_PARAMS, sweep_fields=SWEEP_FIELDS, floe_fields=FLOE_FIELDS, floe_kinds=FLOE_KINDS,
                  sweep_state=sweep_state, sweep_view=sweep_view, floe_state=floe_state, floe_view=floe_view,
                  fmt=fmt, FORM_ERROR=FORM_ERROR, max_points=MAX_POINTS,
                  report_path="/report?" + case.query if case.given else "/report?" + share_query(form_values(ARCTIC_EXAMPLE)))


def _raw(request: Request) -> dict[str, str]:
    return {k: v for k, v in request.query_params.items()}


@router.get("/studies", response_class=HTMLResponse, operation_id="web_studies")
def studies_page(request: Request) -> HTMLResponse:
    """The design-studies forms (for the ARCTIC example or the case of the query)."""
    return _page(_raw(request), None)


@router.get("/studies/sweep", response_class=HTMLResponse, operation_id="web_studies_sweep")
async def studies_sweep(request: Request) -> HTMLResponse:
    return await run_in_threadpool(_page, _raw(request), "sweep")


@router.get("/studies/floe-size", response_class=HTMLResponse, operation_id="web_studies_floe_size")
async def studies_floe_size(request: Request) -> HTMLResponse:
    return await run_in_threadpool(_page, _raw(request), "floe")


__all__ = ["SWEEP_PARAMS", "router", "run_floe_page", "run_sweep_page"]
