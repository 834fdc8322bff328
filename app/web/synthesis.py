"""Design-rule synthesis page (issue 15): ``GET``/``POST /rules/synthesis``.

A server-rendered form (works without JavaScript): the base case (the M.V. ARCTIC example, with
or without its floe, or a JSON case pasted or uploaded), the ranges of the inputs (in API units,
the dotted paths of POST /api/v1/rules/synthesis), the terms and the target. With ``run`` the page
calls ``app.services.synthesis`` (the same function as the REST endpoint) and shows the formula
typeset, the exponents beside eq 61's, the error percentiles, plots (rule against exact with
+-5 % lines, the error histogram, the error against each input) and a CSV of the samples.

Every entry can come from the query string, so a link prefills the form (the floe-size study of
``/studies`` links here with its design floe as the floe-diameter range). Bad entries: 422 with
the message next to the field, never a 500.
"""

from __future__ import annotations

import copy
import csv
import io
import json
import logging
import math

import numpy as np
from fastapi import APIRouter, Request
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import HTMLResponse
from pydantic import ValidationError

from app.schemas.headon import ARCTIC_EXAMPLE, ARCTIC_FLOE_EXAMPLE
from app.schemas.synthesis import EQ61_TERMS, RuleSynthesisRequest
from app.services.synthesis import TERM_LABELS, result_dict, run, sample_table
from app.web.plots import Panel, Series, panels_svg
from app.web.report import _data_url
from app.web.templating import render
from app.sweep import SweepError
from core.headon.system import PhysicalInputError

log = logging.getLogger(__name__)
router = APIRouter(include_in_schema=False)

PAGE_MAX_SAMPLES = 20000  #: the page answers synchronously; the REST call allows 10^5, a job 10^7
PLOT_POINTS = 400  #: points drawn per scatter plot (the CSV has all samples)
FORM_ERROR = "_form"

CASES = {"arctic": ("M.V. ARCTIC example (report Table 2, 4 kn, infinite ice)", ARCTIC_EXAMPLE),
         "arctic_floe": ("M.V. ARCTIC example with its 328 m, 5 m thick floe", ARCTIC_FLOE_EXAMPLE),
         "json": ("a JSON case (pasted below or uploaded)", None)}
#: rows of the ranges table: (API path, label, unit, default min, default max, default log)
RANGE_ROWS = (
    ("ship.stem_angle_deg", "stem angle β", "deg", "20", "40", False),
    ("ice.kappa", "non-dimensional ice strength κ (eq 52)", "–", "0.1", "1", False),
    ("speed_kn", "ram speed v", "kn", "2", "10", False),
    ("geosim_scale", "geosim scale s (L s, M s³, Awp s²)", "–", "0.5", "2", True),
    ("ship.waterline_angle_deg", "half entrance angle α", "deg", "", "", False),
    ("ice.friction", "friction μ", "–", "", "", False),
    ("ship.displacement_t", "displacement M", "t", "", "", False),
    ("ship.length_m", "length L", "m", "", "", False),
    ("ship.hull_stiffness_lambda", "hull stiffness λ (eq 29)", "–", "", "", False),
    ("ice.floe.diameter_m", "floe diameter D", "m", "", "", True),
    ("ice.floe.thickness_m", "floe thickness H", "m", "", "", False),
)
RANGE_PATHS = {r[0] for r in RANGE_ROWS}
TERMS = ("kappa", "sin_stem_angle", "tan_stem_angle", "displacement_buoyancy", "speed_m_s", "mass_ratio",
         "floe_mass_factor", "hull_stiffness_lambda", "length_m")
TARGETS = (("fmax_normal_mn", "F_n,max: maximum normal bow force"), ("fmax_vertical_mn", "F_z: its vertical component"),
           ("moment_peak_mnm", "M_peak: peak hull girder bending moment"))
SAMPLINGS = (("sobol", "Sobol (scrambled)"), ("lhs", "Latin hypercube"), ("random", "random"))


class Form:
    """Entered values (strings), the ticked terms and per-field messages."""

    def __init__(self, raw: dict, terms: list[str] | None, prefilled: bool):
        self.values = raw
        self.errors: dict[str, list[str]] = {}
        self.terms = terms if terms is not None else list(EQ61_TERMS)
        self.prefilled = prefilled

    def add(self, name: str, msg: str) -> None:
        self.errors.setdefault(name, []).append(msg)

    def get(self, name: str, default: str = "") -> str:
        return self.values.get(name, default)


def _defaults(raw: dict) -> dict:
    """Fill the default ranges when the form has no range at all (first visit)."""
    has_range = any(k.startswith("r.") for k in raw)
    out = dict(raw)
    out.setdefault("case_source", "arctic")
    out.setdefault("target", "fmax_normal_mn")
    out.setdefault("samples", "4096")
    out.setdefault("sampling", "sobol")
    out.setdefault("seed", "1")
    out.setdefault("conservative_quantile", "0.95")
    if not has_range:
        for path, _, _, lo, hi, lg in RANGE_ROWS:
            if lo:
                out[f"r.{path}.min"], out[f"r.{path}.max"] = lo, hi
                if lg:
                    out[f"r.{path}.log"] = "on"
    return out


def _num(form: Form, name: str, *, integer: bool = False):
    text = form.get(name).strip()
    if not text:
        form.add(name, "Field required")
        return None
    try:
        v = float(text)
    except ValueError:
        form.add(name, f"not a number (got {text[:40]!r})")
        return None
    if not math.isfinite(v):
        form.add(name, "must be a finite number")
        return None
    if integer:
        if not v.is_integer():
            form.add(name, "must be a whole number")
            return None
        return int(v)
    return v


def _case(form: Form, upload: str | None):
    src = form.get("case_source")
    if src not in CASES:
        form.add("case_source", f"choose one of {', '.join(CASES)}")
        return None
    if src != "json":
        return copy.deepcopy(CASES[src][1])
    text = upload if upload else form.get("case_json")
    if not text.strip():
        form.add("case_json", "paste a JSON case (the body of POST /api/v1/headon) or upload a file")
        return None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        form.add("case_json", f"not valid JSON: {exc}")
        return None
    if isinstance(data, dict) and "case" in data and isinstance(data["case"], dict):
        data = data["case"]  # a synthesis or sweep body: its case
    if not isinstance(data, dict):
        form.add("case_json", "the case must be a JSON object")
        return None
    return data


def _field_of(loc: tuple) -> str:
    loc = tuple(str(p) for p in loc)
    if loc[:1] == ("case",):
        return "case_json"
    if loc[:1] == ("ranges",):
        rest = ".".join(loc[1:])
        for path in RANGE_PATHS:
            if rest == path or rest.startswith(path + "."):
                end = rest[len(path) + 1:]
                return f"r.{path}.{end}" if end in ("min", "max") else f"r.{path}.min"
        return FORM_ERROR
    if loc[:1] == ("terms",):
        return "terms"
    if loc and loc[0] in ("target", "samples", "sampling", "seed", "conservative_quantile"):
        return loc[0]
    return FORM_ERROR


def build_request(form: Form, upload: str | None) -> RuleSynthesisRequest | None:
    case = _case(form, upload)
    ranges = {}
    for path, *_ in RANGE_ROWS:
        lo_t, hi_t = form.get(f"r.{path}.min").strip(), form.get(f"r.{path}.max").strip()
        if not lo_t and not hi_t:
            continue
        lo, hi = _num(form, f"r.{path}.min"), _num(form, f"r.{path}.max")
        if lo is not None and hi is not None:
            ranges[path] = {"min": lo, "max": hi, "log": bool(form.get(f"r.{path}.log"))}
    if not ranges and not form.errors:
        form.add(FORM_ERROR, "give at least one range (min and max)")
    samples = _num(form, "samples", integer=True)
    if samples is not None and samples > PAGE_MAX_SAMPLES:
        form.add("samples", f"the page answers up to {PAGE_MAX_SAMPLES} samples; up to 10^5 by POST /api/v1/rules/synthesis, "
                            "10^7 as a job of kind rule_synthesis")
    seed = _num(form, "seed", integer=True)
    q = _num(form, "conservative_quantile")
    if not form.terms:
        form.add("terms", "tick at least one term")
    if form.errors or case is None:
        return None
    body = {"case": case, "ranges": ranges, "target": form.get("target"), "terms": form.terms, "samples": samples,
            "sampling": form.get("sampling"), "seed": seed, "conservative_quantile": q}
    try:
        return RuleSynthesisRequest.model_validate(body)
    except ValidationError as exc:
        for err in exc.errors():
            loc = tuple(err.get("loc", ()))
            msg = str(err.get("msg", "invalid")).removeprefix("Value error, ")
            name = _field_of(loc)
            where = ".".join(str(p) for p in loc[1:]) if name == "case_json" else ""
            form.add(name, f"{where}: {msg}" if where else msg)
        return None


# ---------------------------------------------------------------- the answer

def _csv(cols: dict) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(list(cols))
    for row in zip(*cols.values()):
        w.writerow([("" if (isinstance(v, float) and not math.isfinite(v)) else f"{v:.8g}" if isinstance(v, float) else v)
                    for v in row])
    return buf.getvalue()


def _histogram(e: np.ndarray, bins: int = 40) -> tuple[list[float], list[float]]:
    """Step outline of a histogram of e: (x, y) with y the share of samples per bin [%]."""
    counts, edges = np.histogram(e, bins=bins)
    share = 100.0 * counts / max(1, e.size)
    x = np.repeat(edges, 2)[1:-1]
    y = np.repeat(share, 2)
    x = np.concatenate([[edges[0]], x, [edges[-1]]])
    y = np.concatenate([[0.0], y, [0.0]])
    return x.tolist(), y.tolist()


def _view(req: RuleSynthesisRequest, si, res) -> dict:
    out = result_dict(req, res)
    cols = sample_table(req, si, res, max_rows=PAGE_MAX_SAMPLES)
    ok = np.asarray(cols["accepted"], dtype=bool)
    exact = np.asarray(cols[f"exact_{req.target}"], dtype=float)[ok]
    rule = np.asarray(cols[f"rule_{req.target}"], dtype=float)[ok]
    err = np.asarray(cols["rule_error_percent"], dtype=float)[ok]
    # a random subset for the scatter plots (a strided subset of a Sobol sequence is itself structured)
    pick = np.sort(np.random.default_rng(0).choice(exact.size, min(exact.size, PLOT_POINTS), replace=False))
    unit = "MN m" if req.target == "moment_peak_mnm" else "MN"
    lo, hi = float(np.min(exact)), float(np.max(exact))
    line = [lo, hi]
    figs = [{"id": "fig-rule-vs-exact",
             "caption": f"The fitted rule against the exact solution ({exact[pick].size} of {exact.size} samples); "
                        "solid: rule = exact, dashed: ±5 %.",
             "svg": panels_svg([Panel((Series(exact[pick], rule[pick], "samples", ".", color="C0"),
                                       Series(line, line, "rule = exact", "-", color="0.2"),
                                       Series(line, [v * 1.05 for v in line], "+5 %", "--", color="C3"),
                                       Series(line, [v * 0.95 for v in line], "-5 %", "--", color="C3")),
                                      f"exact [{unit}]", f"rule [{unit}]", "Rule against exact", hlines=())],
                               panel_height_in=3.4, width_in=5.0)}]
    hist = [Series(*_histogram(err), "fitted rule", "-", color="C0")]
    e61 = None
    if "eq61_error_percent" in cols:
        e61 = np.asarray(cols["eq61_error_percent"], dtype=float)[ok]
        hist.append(Series(*_histogram(e61), "eq 61", "-", color="C3"))
    figs.append({"id": "fig-error-histogram",
                 "caption": "Distribution of the error 100 (rule / exact − 1) over the samples"
                            + (", beside eq 61's on the same samples." if e61 is not None else "."),
                 "svg": panels_svg([Panel(tuple(hist), "error [%]", "share of samples [%]", "Error histogram",
                                          hlines=(), vlines=(-5.0, 0.0, 5.0))], panel_height_in=2.8)})
    inputs = [p for p in cols if p in RANGE_PATHS]
    panels = []
    labels = {r[0]: (r[1], r[2]) for r in RANGE_ROWS}
    for p in inputs:
        x = np.asarray(cols[p], dtype=float)[ok]
        ser = [Series(x[pick], err[pick], "rule", ".", color="C0")]
        if e61 is not None:
            ser.append(Series(x[pick], e61[pick], "eq 61", ".", color="C3"))
        name, u = labels[p]
        panels.append(Panel(tuple(ser), f"{name} [{u}]", "error [%]", p, hlines=(0.0, -5.0, 5.0)))
    figs.append({"id": "fig-error-vs-inputs", "caption": "The error against each sampled input (rule, and eq 61).",
                 "svg": panels_svg(panels, columns=2 if len(panels) > 1 else 1, panel_height_in=2.5)})
    eq61 = out["comparison"]["eq61"]
    rows = [{"term": t, "label": TERM_LABELS[t], "exponent": e,
             "eq61": None if eq61 is None else eq61["exponents"].get(t)} for t, e in zip(out["terms"], out["exponents"])]
    return {"out": out, "rows": rows, "figs": figs, "csv_href": _data_url(_csv(cols), "text/csv"),
            "csv_rows": len(cols["accepted"]), "request_json": json.dumps(req.model_dump(mode="json", exclude_none=True))}


def _run_page(raw: dict, terms: list[str] | None, upload: str | None) -> HTMLResponse:
    prefilled = bool(raw)
    raw = _defaults(raw)
    form = Form(raw, terms, prefilled)
    view = None
    if "run" in raw:
        req = build_request(form, upload)
        if req is not None:
            try:
                si, res = run(req)
                view = _view(req, si, res)
            except (PhysicalInputError, SweepError) as exc:
                name = _field_of(tuple(exc.field.split(".")))
                form.add(name, str(exc) if name != "case_json" else f"{exc.field}: {exc}")
            except (ArithmeticError, ValueError) as exc:
                log.info("synthesis not solvable: %s", exc)
                form.add(FORM_ERROR, f"the synthesis could not be solved: {exc}")
    return render("synthesis.html", 422 if form.errors else 200, form=form, view=view, cases=CASES,
                  range_rows=RANGE_ROWS, terms=TERMS, term_labels=TERM_LABELS, targets=TARGETS, samplings=SAMPLINGS,
                  FORM_ERROR=FORM_ERROR, page_max=PAGE_MAX_SAMPLES)


@router.get("/rules/synthesis", response_class=HTMLResponse, operation_id="web_rules_synthesis")
async def synthesis_page(request: Request) -> HTMLResponse:
    q = request.query_params
    raw = {k: v for k, v in q.items() if k != "terms"}
    terms = q.getlist("terms") if "terms" in q else None
    return await run_in_threadpool(_run_page, raw, terms, None)


@router.post("/rules/synthesis", response_class=HTMLResponse, operation_id="web_rules_synthesis_post")
async def synthesis_post(request: Request) -> HTMLResponse:
    data = await request.form()
    raw, upload = {}, None
    for k, v in data.multi_items():
        if k == "case_file":
            if hasattr(v, "read"):
                content = await v.read()
                if content:
                    upload = content.decode("utf-8", errors="replace")
            continue
        if k != "terms" and isinstance(v, str):
            raw[k] = v
    raw["run"] = "1"
    terms = [v for v in data.getlist("terms") if isinstance(v, str)]
    return await run_in_threadpool(_run_page, raw, terms, upload)


def design_floe_link(case: dict, d_min_m: float, design_diameter_m: float) -> str:
    """/rules/synthesis prefilled with the study's case and the design floe as the floe range
    [d_min, D*] (log-uniform): the floes up to the one that governs the design force."""
    from urllib.parse import urlencode

    params = {"case_source": "json", "case_json": json.dumps(case, separators=(",", ":")),
              "r.ice.floe.diameter_m.min": f"{d_min_m:.6g}", "r.ice.floe.diameter_m.max": f"{design_diameter_m:.6g}",
              "r.ice.floe.diameter_m.log": "on", "r.speed_kn.min": "2", "r.speed_kn.max": "10"}
    return "/rules/synthesis?" + urlencode(params) + "&terms=speed_m_s&terms=floe_mass_factor"


__all__ = ["design_floe_link", "router"]
