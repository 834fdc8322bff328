"""HTML form and printable report (issue 3): ``GET /``, ``GET|POST /report``, ``POST /api/v1/headon/report``.

The form fills a ``HeadOnRequest`` (``app.web.forms``); the report renders exactly the dict that
``POST /api/v1/headon`` returns (``app.services.report.headon_report`` through
``app.web.report.render_report``). Invalid or physically impossible entries re-render the form with
status 422 and the message next to the field; the user's entries are kept.
"""

from __future__ import annotations

import logging

from fastapi import APIRouter, Body, Request
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import HTMLResponse

from app.schemas.headon import HEADON_EXAMPLES, HeadOnRequest
from app.web.forms import EXAMPLES, FORM_ERROR, FormState, default_state, field_for_loc, form_values, validate_form
from app.web.report import render_report
from app.web.sections import PageOptions, split_page_options
from app.web.templating import render
from core.headon.system import PhysicalInputError

log = logging.getLogger(__name__)

router = APIRouter()


def render_form(state: FormState, status_code: int = 200, example: str | None = None,
                options: PageOptions | None = None) -> HTMLResponse:
    options = options or PageOptions()
    for name, msg in options.errors.items():
        state.add(name, msg)
    return render("form.html", status_code, state=state, example=example, options=options.form_values())


def solve_report(req: HeadOnRequest, base_url: str, options: PageOptions | None = None) -> HTMLResponse:
    """Solve and render (PhysicalInputError and ArithmeticError propagate to the caller)."""
    return HTMLResponse(render_report(req, base_url, options))


def _report_from_values(raw: dict[str, str], base_url: str) -> HTMLResponse:
    case, options = split_page_options(raw)
    req, state = validate_form(case)
    if req is None or options.errors:
        return render_form(state, 422, options=options)
    try:
        return solve_report(req, base_url, options)
    except PhysicalInputError as exc:
        state.add(field_for_loc(tuple(exc.field.split(".")), str(exc), state), str(exc))
    except (ArithmeticError, ValueError) as exc:  # never a 500 page for an input
        log.info("head-on case not solvable: %s", exc)
        state.add(FORM_ERROR, f"the case could not be solved: {exc}")
    return render_form(state, 422, options=options)


@router.get("/", operation_id="web_form", response_class=HTMLResponse, include_in_schema=False)
def form_page(request: Request, example: str | None = None) -> HTMLResponse:
    """The input form; ``?example=arctic`` (or ``arctic_floe``) fills it with the report's M.V. ARCTIC case."""
    params, options = split_page_options(dict(request.query_params.items()))
    if example is not None:
        if example not in EXAMPLES:
            state = default_state()
            state.add(FORM_ERROR, f"unknown example; choose one of {', '.join(EXAMPLES)}")
            return render_form(state, 422)
        return render_form(FormState(form_values(EXAMPLES[example])), example=example, options=options)
    if params:  # "edit this case" link from a report: the same names as the form
        _, state = validate_form(params)
        return render_form(state, 422 if state.errors or options.errors else 200, options=options)
    return render_form(default_state(), 422 if options.errors else 200, options=options)


@router.get("/report", operation_id="web_report_get", response_class=HTMLResponse, include_in_schema=False)
def report_get(request: Request) -> HTMLResponse:
    """Shareable report link: the form's field names as query parameters."""
    return _report_from_values(dict(request.query_params.items()), str(request.base_url))


@router.post("/report", operation_id="web_report_post", response_class=HTMLResponse, include_in_schema=False)
async def report_post(request: Request) -> HTMLResponse:
    """The form's submission (application/x-www-form-urlencoded)."""
    form = await request.form()
    raw = {k: v for k, v in form.items() if isinstance(v, str)}
    return await run_in_threadpool(_report_from_values, raw, str(request.base_url))


@router.post("/api/v1/headon/report", operation_id="headon_report", tags=["head-on"], response_class=HTMLResponse,
             summary="Printable HTML report of an analytical head-on ram (same body as /api/v1/headon)",
             responses={200: {"content": {"text/html": {}}, "description": "the HTML report"}})
def headon_report(request: Request, req: HeadOnRequest = Body(openapi_examples=HEADON_EXAMPLES)) -> HTMLResponse:
    return solve_report(req, str(request.base_url))
