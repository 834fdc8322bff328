"""HTML pages of the saved cases (docs/api.md "Cases"): list, report (HTML and PDF), form, compare, downloads,
and the method documents the reports cite (``/docs/methods/<name>``, read-only, from the wheel)."""

from __future__ import annotations

import json
import logging
from importlib import resources

from fastapi import APIRouter, Request
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import HTMLResponse, PlainTextResponse, RedirectResponse, Response
from markupsafe import escape
from pydantic import ValidationError

from app import __version__
from app.deps import Cases, Owner
from app.schemas.cases import NAME_MAX, NOTES_MAX, POLAR_CLASS_CHOICES, CaseRequest
from app.services.cases import CaseNotFound, build_commit, case_file, case_request, create_case, update_case
from app.web.forms import FORM_ERROR, FormState, add_validation_errors, default_state, form_values, validate_form
from app.web.pdf import PdfUnavailable, render_pdf
from app.web.report import METHOD_DOCS, RESULT_ROWS, case_options, fmt, render_report, report_data, results_csv
from app.web.templating import render
from core.headon.system import PhysicalInputError

log = logging.getLogger(__name__)
router = APIRouter(include_in_schema=False)

IDENTITY = (("title", "Title (required)"), ("ship_name", "Ship name"), ("project", "Project"),
            ("class_notation", "Class notation"), ("author", "Author"), ("checker", "Checker"))
NUMERICAL_CHOICES = (("none", "none"), ("irreversible", "irreversible crushing"), ("two-way", "two-way crushing"),
                     ("both", "both crushing modes"))


def build() -> dict:
    return {"version": __version__, "commit": build_commit()}


def _case(store, case_id: str, owner: str, revision: int | None = None) -> dict | None:
    try:
        return store.get(case_id, owner, revision)
    except CaseNotFound:
        return None


def _missing(what: str) -> HTMLResponse:
    return render("cases/missing.html", 404, what=what)


def _revision(raw: str | None) -> tuple[int | None, str | None]:
    if raw in (None, ""):
        return None, None
    try:
        n = int(raw)
    except ValueError:
        return None, "revision must be a whole number >= 1"
    return (n, None) if n >= 1 else (None, "revision must be a whole number >= 1")


def _report_html(store, case: dict, owner: str, pdf: bool = False) -> str:
    req = case_request(case).input
    history = store.history(case["id"], owner)
    return render_report(req, "", case_options(case["options"]), case=case, history=history, build=build(), pdf=pdf)


# ---------------------------------------------------------------- list and report

@router.get("/cases", response_class=HTMLResponse)
def cases_page(owner: Owner, store: Cases, offset: int = 0) -> HTMLResponse:
    items, total = store.list(owner, 50, max(0, offset))
    return render("cases/list.html", cases=items, total=total, offset=max(0, offset))


def _get_case(store, case_id, owner, revision_raw):
    n, err = _revision(revision_raw)
    if err:
        return None, PlainTextResponse(f"revision: {err}", status_code=422)
    case = _case(store, case_id, owner, n)
    if case is None:
        return None, _missing(f"case {case_id}" + (f" revision {n}" if n else ""))
    return case, None


def _solve_error(case: dict, exc: Exception) -> HTMLResponse:
    return render("cases/missing.html", 422, what=None,
                  message=f"the case {case['id']} revision {case['revision']} could not be solved: {exc}")


@router.get("/cases/new", response_class=HTMLResponse, name="case_new")
def case_new(example: str | None = None) -> HTMLResponse:
    from app.web.forms import EXAMPLES

    state, ident = _form_state(None)
    if example in EXAMPLES:
        state = FormState(form_values(EXAMPLES[example]))
    return _render_form(state, ident, None)


@router.get("/cases/{case_id}", response_class=HTMLResponse)
def case_page(case_id: str, owner: Owner, store: Cases, revision: str | None = None) -> Response:
    case, bad = _get_case(store, case_id, owner, revision)
    if bad:
        return bad
    try:
        return HTMLResponse(_report_html(store, case, owner))
    except (PhysicalInputError, ArithmeticError, ValueError) as exc:
        return _solve_error(case, exc)


@router.get("/cases/{case_id}/report.pdf")
def case_pdf(case_id: str, owner: Owner, store: Cases, revision: str | None = None) -> Response:
    case, bad = _get_case(store, case_id, owner, revision)
    if bad:
        return bad
    try:
        pdf = render_pdf(_report_html(store, case, owner, pdf=True), case)
    except (PhysicalInputError, ArithmeticError, ValueError) as exc:
        return _solve_error(case, exc)
    except PdfUnavailable as exc:
        return PlainTextResponse(str(exc), status_code=503)
    name = f"{case['id']}-r{case['revision']}-report.pdf"
    return Response(pdf, media_type="application/pdf", headers={"Content-Disposition": f'attachment; filename="{name}"'})


@router.get("/cases/{case_id}/input.json")
def case_input(case_id: str, owner: Owner, store: Cases, revision: str | None = None) -> Response:
    case, bad = _get_case(store, case_id, owner, revision)
    if bad:
        return bad
    name = f"{case['id']}-r{case['revision']}-input.json"
    return Response(json.dumps(case_file(case), indent=1, sort_keys=True), media_type="application/json",
                    headers={"Content-Disposition": f'attachment; filename="{name}"'})


@router.get("/cases/{case_id}/result.csv")
def case_result_csv(case_id: str, owner: Owner, store: Cases, revision: str | None = None) -> Response:
    case, bad = _get_case(store, case_id, owner, revision)
    if bad:
        return bad
    try:
        data = report_data(case_request(case).input)
    except (PhysicalInputError, ArithmeticError, ValueError) as exc:
        return _solve_error(case, exc)
    name = f"{case['id']}-r{case['revision']}-result.csv"
    return Response(results_csv(data.result), media_type="text/csv",
                    headers={"Content-Disposition": f'attachment; filename="{name}"'})


# ---------------------------------------------------------------- compare

def _flat(d, prefix=""):
    out = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(_flat(v, key + "."))
        else:
            out[key] = v
    return out


@router.get("/cases/{case_id}/compare", response_class=HTMLResponse)
def case_compare(case_id: str, owner: Owner, store: Cases, a: str = "1", b: str = "2") -> Response:
    (na, ea), (nb, eb) = _revision(a), _revision(b)
    if ea or eb or na is None or nb is None:
        return PlainTextResponse(f"{'a' if ea or na is None else 'b'}: revision must be a whole number >= 1", status_code=422)
    ca, cb = _case(store, case_id, owner, na), _case(store, case_id, owner, nb)
    if ca is None or cb is None:
        return _missing(f"case {case_id} revision {na if ca is None else nb}")
    fa, fb = _flat({k: ca[k] for k in CaseRequest.model_fields}), _flat({k: cb[k] for k in CaseRequest.model_fields})
    inputs = [{"name": k, "a": fa.get(k, "–"), "b": fb.get(k, "–"), "changed": fa.get(k) != fb.get(k)}
              for k in sorted(set(fa) | set(fb), key=lambda k: (k.split(".")[0] != "title", k))]
    results = []
    try:
        ra = report_data(case_request(ca).input).result
        rb = report_data(case_request(cb).input).result
        for key, label, _s, unit, get in RESULT_ROWS:
            va, vb = get(ra), get(rb)
            results.append({"label": label, "unit": unit, "a": fmt(va), "b": fmt(vb), "changed": fmt(va) != fmt(vb)})
    except (PhysicalInputError, ArithmeticError, ValueError) as exc:
        results = [{"label": f"not solvable: {exc}", "unit": "", "a": "", "b": "", "changed": True}]
    return render("cases/compare.html", case=cb, a=ca, b=cb, inputs=inputs, results=results)


# ---------------------------------------------------------------- form: create, new revision, upload

def _form_state(case: dict | None) -> tuple[FormState, dict]:
    if case is None:
        return default_state(), {"title": "", "ship_name": "", "project": "", "class_notation": "", "author": "",
                                 "checker": "", "notes": "", "polar_class": "none", "numerical": "none", "c2_study": ""}
    ident = {k: case[k] for k, _ in IDENTITY} | {"notes": case["notes"]}
    o = case["options"]
    ident |= {"polar_class": o["polar_class"], "numerical": o["numerical"], "c2_study": "1" if o["c2_study"] else ""}
    return FormState(form_values(case["input"])), ident


def _render_form(state: FormState, ident: dict, case: dict | None, status: int = 200) -> HTMLResponse:
    return render("cases/form.html", status, state=state, ident=ident, case=case, identity=IDENTITY,
                  numerical_choices=NUMERICAL_CHOICES, polar_class_choices=POLAR_CLASS_CHOICES,
                  name_max=NAME_MAX, notes_max=NOTES_MAX)


@router.get("/cases/{case_id}/edit", response_class=HTMLResponse)
def case_edit(case_id: str, owner: Owner, store: Cases) -> Response:
    case = _case(store, case_id, owner)
    if case is None:
        return _missing(f"case {case_id}")
    state, ident = _form_state(case)
    return _render_form(state, ident, case)


async def _submitted(request: Request) -> tuple[CaseRequest | None, FormState, dict]:
    form = await request.form()
    raw = {k: v for k, v in form.items() if isinstance(v, str)}
    upload = form.get("case_file")
    ident = {k: raw.get(k, "") for k, _ in IDENTITY} | {
        "notes": raw.get("notes", ""), "polar_class": raw.get("polar_class", "none"),
        "numerical": raw.get("numerical", "none"), "c2_study": raw.get("c2_study", "")}
    if upload is not None and not isinstance(upload, str) and upload.filename:
        text = (await upload.read()).decode("utf-8", errors="replace")
        try:
            req = CaseRequest.model_validate_json(text)
        except ValidationError as exc:
            state = default_state()
            for e in exc.errors()[:8]:
                state.add(FORM_ERROR, f"case file: {'.'.join(str(p) for p in e['loc']) or 'body'}: {e['msg']}")
            return None, state, ident
        return req, FormState(form_values(req.input)), ident
    case_values = {k: v for k, v in raw.items() if k not in ident and k != "case_file"}
    hreq, state = validate_form(case_values)
    body = {k: ident[k] for k, _ in IDENTITY} | {"notes": ident["notes"], "analysis": "headon",
                                                 "input": hreq.model_dump(mode="json") if hreq else {},
                                                 "options": {"polar_class": ident["polar_class"], "numerical": ident["numerical"],
                                                             "c2_study": ident["c2_study"] in ("1", "on", "true")}}
    try:
        req = CaseRequest.model_validate_json(json.dumps(body))
    except ValidationError as exc:
        for e in exc.errors():
            loc = tuple(str(p) for p in e["loc"])
            if loc and loc[0] == "input":
                continue  # reported by validate_form at the field
            name = loc[-1] if loc and loc[0] == "options" else (loc[0] if loc else FORM_ERROR)
            state.add(name if name in ident else FORM_ERROR, e["msg"])
        return None, state, ident
    if hreq is None:
        return None, state, ident
    return req, state, ident


@router.post("/cases", response_class=HTMLResponse)
async def case_create(request: Request, owner: Owner, store: Cases) -> Response:
    req, state, ident = await _submitted(request)
    if req is None:
        return _render_form(state, ident, None, 422)
    case = await run_in_threadpool(create_case, store, req, owner)
    return RedirectResponse(f"/cases/{case['id']}", status_code=303)


@router.post("/cases/{case_id}/edit", response_class=HTMLResponse)
async def case_update(case_id: str, request: Request, owner: Owner, store: Cases) -> Response:
    current = _case(store, case_id, owner)
    if current is None:
        return _missing(f"case {case_id}")
    req, state, ident = await _submitted(request)
    if req is None:
        return _render_form(state, ident, current, 422)
    case = await run_in_threadpool(update_case, store, case_id, req, owner)
    return RedirectResponse(f"/cases/{case['id']}?revision={case['revision']}", status_code=303)


# ---------------------------------------------------------------- method documents

@router.get("/docs/methods/{name}", response_class=HTMLResponse)
def method_doc(name: str) -> HTMLResponse:
    names = dict(METHOD_DOCS)
    if name not in names:
        return _missing(f"document {name}")
    text = (resources.files("app.web") / "methods" / name).read_text(encoding="utf-8")
    return render("cases/doc.html", title=names[name], text=text)


__all__ = ["router"]
