"""HTML pages of the background jobs (``app.services.jobs``): the 3D shoulder form (with the instant 1D estimate) and the
job page (live progress, then the 3D report). ``GET /shoulder``, ``POST /shoulder/jobs``,
``GET /jobs/{id}``; the page polls ``GET /api/v1/jobs/{id}`` with a few lines of local JS and
falls back to ``<meta refresh>`` without JS."""

from __future__ import annotations

import types
import typing
from typing import Any, Literal

from fastapi import APIRouter, Request
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import HTMLResponse, RedirectResponse
from markupsafe import Markup
from pydantic import BaseModel

from app.convert import shoulder_case
from app.deps import Jobs, PageOwner, SettingsDep, configured_keys, key_owner
from app.session import CSRF_FIELD, SESSION_COOKIE, csrf_ok, make_session
from app.jobs.store import QueueFull
from app.schemas.shoulder import SHOULDER_EXAMPLE, ShoulderRequest
from app.services.jobs import JobInputError, JobNotFound, job_json, read_job, submit_job, validate_job_input
from app.services.rules import rule_glancing
from app.services.shoulder import estimate_dict
from app.web import plots
from app.web.forms import set_path
from app.web.templating import render
from core.errors import located
from core.rules import POLAR_CLASSES, RULE_REVISION, RULE_VERIFIED

router = APIRouter(include_in_schema=False)


# ------------------------------------------------------------------ the form, from the model

class FormField(typing.NamedTuple):
    name: str  # dotted JSON path
    label: str
    kind: str  # number | int | bool | select
    choices: tuple[str, ...]
    help: str
    optional: bool


_UNIT_SUFFIXES = {"_m": "m", "_m_s": "m/s", "_deg": "deg", "_kpa": "kPa", "_mpa": "MPa", "_kg_m3": "kg/m³", "_s": "s",
                  "_t": "t", "_kn": "kn", "_mn": "MN", "_hz": "Hz"}


def engineering_label(name: str, description: str | None) -> str:
    """The form label of an API field: its description's words (capitalised) with the unit of the
    field's name in brackets, e.g. ``floe_radius_m`` -> "Floe radius R [m]" (issue 14: no raw API names)."""
    unit = next((u for suffix, u in sorted(_UNIT_SUFFIXES.items(), key=lambda kv: -len(kv[0])) if name.endswith(suffix)), None)
    text = (description or name.replace("_", " ")).split(";")[0].split(" (")[0].strip()
    text = text.removeprefix("deprecated: ").strip()
    if unit and "[" not in text:
        text = f"{text} [{unit}]"
    return text[:1].upper() + text[1:]


def _fields(model: type[BaseModel], prefix: str = "") -> list[tuple[str, list[FormField]]]:
    groups: list[tuple[str, list[FormField]]] = []
    top: list[FormField] = []
    for name, f in model.model_fields.items():
        ann = f.annotation
        args = typing.get_args(ann)
        optional = type(None) in args
        base = next((a for a in args if a is not type(None)), ann) if typing.get_origin(ann) in (typing.Union, types.UnionType) else ann
        if isinstance(base, type) and issubclass(base, BaseModel):
            groups += [(prefix + name, sub) for _, sub in _fields(base, prefix + name + ".")]
            continue
        if typing.get_origin(base) is Literal:
            kind, choices = "select", tuple(str(c) for c in typing.get_args(base))
        elif base is bool:
            kind, choices = "bool", ("true", "false")
        elif base is int:
            kind, choices = "int", ()
        else:
            kind, choices = "number", ()
        top.append(FormField(prefix + name, engineering_label(name, f.description), kind, choices, f.description or "",
                             optional or not f.is_required()))
    return ([(prefix.rstrip(".") or "case", top)] if top else []) + groups


FORM_GROUPS = _fields(ShoulderRequest)
FIELDS = {f.name: f for _, fs in FORM_GROUPS for f in fs}

# ------------------------------------------------------------------ UR I2 beside the 3D result (issue 7)
# The class is not part of the job input (ShoulderRequest forbids unknown fields): it is a page-only
# choice carried as ``?polar_class=`` of the job page link (default none).
POLAR_FIELD = FormField("polar_class", "IACS Polar Class (page only, not part of the job input)", "select",
                        ("none",) + POLAR_CLASSES,
                        "UR I2 bow-area glancing load shown beside the 3D Fmax (default none); it is carried in the "
                        "job page link as ?polar_class= and can be changed there", False)
PAGE_GROUPS = FORM_GROUPS + [("rule comparison", [POLAR_FIELD])]


def _polar_class(text) -> tuple[str | None, str | None]:
    """(class or None, error message or None) of a ``polar_class`` query/form value."""
    t = (text or "").strip().upper()
    if t in ("", "NONE"):
        return None, None
    if t in POLAR_CLASSES:
        return t, None
    return None, f"unknown Polar Class; choose none or one of {', '.join(POLAR_CLASSES)}"


def _flatten(d: dict, prefix: str = "") -> dict[str, Any]:
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flatten(v, prefix + k + "."))
        else:
            out[prefix + k] = v
    return out


def _text(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    return f"{v:g}" if isinstance(v, float) else str(v)


def parse_form(raw) -> tuple[dict, dict[str, str]]:
    """Form strings -> the JSON input of a shoulder job (empty boxes: the default)."""
    data: dict = {}
    errors: dict[str, str] = {}
    for name, f in FIELDS.items():
        s = (raw.get(name) or "").strip()
        if not s:
            continue
        try:
            if f.kind == "number":
                v: Any = float(s)
            elif f.kind == "int":
                v = int(s)
            elif f.kind == "bool":
                v = s == "true"
            else:
                v = s
        except ValueError:
            errors[name] = "not a number"
            continue
        set_path(data, name, v)
    return data, errors


def _validate(data: dict, errors: dict[str, str]):
    if errors:
        return None
    try:
        return validate_job_input("shoulder", data)
    except JobInputError as e:
        for err in e.errors():
            loc = [str(x) for x in err["loc"]]
            name = ".".join(loc)
            while loc and name not in FIELDS:
                loc = loc[:-1]
                name = ".".join(loc)
            errors[name or "_form"] = err["msg"]
        return None


def _csrf(request: Request) -> str:
    session = getattr(request.state, "session", None)
    return (session or {}).get("csrf", "")


def _form(request: Request, values: dict[str, str], errors: dict[str, str], estimate=None, status_code=200):
    values = {**values, "polar_class": values.get("polar_class") or "none"}
    return render("jobs/form.html", status_code, groups=PAGE_GROUPS, values=values, errors=errors, estimate=estimate,
                  csrf=_csrf(request))


# ------------------------------------------------------------------ the session (API keys on)

def _local(path: str | None) -> str:
    """Only a path of this service is a redirect target (no open redirect)."""
    p = (path or "").strip()
    return p if p.startswith("/") and not p.startswith("//") and "\\" not in p else "/shoulder"


def _login(next_path: str, error: str | None = None, status_code: int = 401) -> HTMLResponse:
    return render("jobs/login.html", status_code, next=_local(next_path), error=error)


@router.get("/session", response_class=HTMLResponse)
def session_form(next: str = "/shoulder") -> HTMLResponse:
    """The API-key form of the HTML pages (shown instead of a page that needs a key)."""
    return _login(next, status_code=200)


@router.post("/session")
async def session_create(request: Request, settings: SettingsDep):
    """A valid API key, entered once -> a signed session cookie (HttpOnly, SameSite=Strict, expiring)."""
    raw = await request.form()
    nxt = _local(str(raw.get("next", "")))
    owner = key_owner(settings, str(raw.get("api_key", "")).strip()) if configured_keys(settings) else None
    if owner is None:
        return _login(nxt, "this API key is not valid" if configured_keys(settings) else "the service has no API keys")
    value, _csrf_token = make_session(settings, owner)
    resp = RedirectResponse(nxt, status_code=303)
    resp.set_cookie(SESSION_COOKIE, value, max_age=settings.session_max_age_s, httponly=True, samesite="strict",
                    secure=request.url.scheme == "https", path="/")
    return resp


@router.post("/session/end")
async def session_end(request: Request):
    resp = RedirectResponse("/session", status_code=303)
    resp.delete_cookie(SESSION_COOKIE, path="/")
    return resp


@router.get("/shoulder", response_class=HTMLResponse)
def shoulder_form(request: Request, owner: PageOwner) -> HTMLResponse:  # owner: reads the session (CSRF token)
    """The 3D shoulder form; with query values it also shows the instant 1D estimate."""
    q = request.query_params
    pc, pc_error = _polar_class(q.get("polar_class"))
    if not any(k in FIELDS for k in q):
        values = {k: _text(v) for k, v in _flatten(SHOULDER_EXAMPLE).items()}
        values["polar_class"] = pc or "none"
        return _form(request, values, {"polar_class": pc_error} if pc_error else {}, status_code=422 if pc_error else 200)
    values = {k: q.get(k, "") for k in FIELDS}
    values["polar_class"] = pc or "none"
    data, errors = parse_form(q)
    if pc_error:
        errors["polar_class"] = pc_error
    req = _validate(data, errors)
    if req is None:
        return _form(request, values, errors, status_code=422)
    return _form(request, values, {}, estimate=estimate_dict(shoulder_case(req)))


@router.post("/shoulder/jobs", response_class=HTMLResponse)
async def shoulder_submit(request: Request, owner: PageOwner, jobs: Jobs):
    if owner is None:
        return _login("/shoulder")
    raw = await request.form()
    expected = getattr(request.state, "csrf_token", None)
    if expected is not None and not csrf_ok({"csrf": expected}, str(raw.get(CSRF_FIELD, ""))):
        return HTMLResponse("the form's CSRF token does not match your session; reload the form", status_code=403)
    values = {k: str(raw.get(k, "")) for k in FIELDS}
    pc, pc_error = _polar_class(str(raw.get("polar_class", "")))
    values["polar_class"] = pc or "none"
    data, errors = parse_form(raw)
    if pc_error:
        errors["polar_class"] = pc_error
    req = await run_in_threadpool(_validate, data, errors)
    if req is None:
        return _form(request, values, errors, status_code=422)
    try:
        job = await run_in_threadpool(submit_job, jobs, "shoulder", req, owner)
    except QueueFull as e:
        errors["_form"] = str(e)
        return _form(request, values, errors, status_code=429)
    return RedirectResponse(f"/jobs/{job.id}" + (f"?polar_class={pc}" if pc else ""), status_code=303)


# ------------------------------------------------------------------ the job page

def _report(job: dict, polar_class: str | None = None) -> dict:
    res, inp = job.get("result"), job["input"]
    ctx: dict[str, Any] = {"inputs": _flatten(inp), "polar_classes": POLAR_CLASSES, "polar_class": polar_class or "none",
                           "rule": None, "force_svg": None, "motion_url": None, "motion_svg": None, "motion_warnings": []}
    if job["status"] != "succeeded" or job["kind"] != "shoulder" or not res:
        return ctx
    if polar_class:
        try:
            ctx["rule"] = rule_glancing(inp, polar_class)
        except (ValueError, ArithmeticError) as exc:  # a stored input that no longer validates: no rule value
            ctx["rule"] = {"polar_class": polar_class, "error": located(exc), "rule_revision": RULE_REVISION,
                           "rule_verified": RULE_VERIFIED}
    est = res.get("estimate") or {}
    ctx.update(
        force_svg=Markup(plots.force_svg(res)),
        motions_svg=Markup(plots.motions_svg(res)),
        track_svg=Markup(plots.bow_track_svg(res, inp["ship"])),
        ratio=(res["fmax_mn"] / est["fmax_mn"]) if est.get("fmax_mn") else None,
        peaks=plots.local_peaks(res["time_history"]["time_s"], res["time_history"]["force_mn"], 0.05 * res["fmax_mn"]),
    )
    ctx.update(_view3d(job))  # issue 16: the 3D view's data URL, its SVG fallback and warnings
    return ctx


def _view3d(job: dict) -> dict:
    from app.services.motion import peak_geometry, result_motion

    try:
        m = result_motion(job["input"], job["result"])
    except (ValueError, ArithmeticError, KeyError):  # a stored result the view cannot read: no 3D section
        return {}
    if m is None:
        return {}
    return {"motion_url": f"/api/v1/jobs/{job['id']}/motion", "motion_warnings": m["warnings"],
            "motion_svg": Markup(plots.motion_peak_svg(peak_geometry(m)))}


@router.get("/jobs/{job_id}", response_class=HTMLResponse)
def job_page(request: Request, job_id: str, owner: PageOwner, jobs: Jobs, polar_class: str | None = None) -> HTMLResponse:
    if owner is None:
        return _login(f"/jobs/{job_id}")
    try:
        job = read_job(jobs, job_id, owner)
    except JobNotFound:
        return render("jobs/missing.html", 404, job_id=job_id)
    j = job_json(job)
    for optional in ("note", "error", "result"):  # the page's template is strict about undefined names
        j.setdefault(optional, None)
    pc, pc_error = _polar_class(polar_class)
    return render("jobs/job.html", job=j, active=j["status"] in ("queued", "running"), polar_error=pc_error,
                  csrf=_csrf(request), **_report(j, pc))
