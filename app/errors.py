"""Errors at the HTTP edge: every bad or physically impossible input is a 422 naming the field."""

from __future__ import annotations

from fastapi import Request
from fastapi.responses import JSONResponse

from core.errors import FmaxInputError


def physical_error_detail(field: str, message: str, kind: str = "physical") -> list[dict]:
    return [{"loc": ["body", *field.split(".")], "msg": message, "type": kind}]


async def physical_input_handler(request: Request, exc: Exception) -> JSONResponse:
    field = getattr(exc, "field", "body")
    message = getattr(exc, "reason", None) or str(exc).removeprefix(f"{field}: ")
    return JSONResponse(status_code=422, content={"detail": physical_error_detail(field, message)})


async def arithmetic_handler(request: Request, exc: Exception) -> JSONResponse:
    return JSONResponse(
        status_code=422,
        content={"detail": physical_error_detail("body", f"the case could not be solved: {exc}", "not_solvable")},
    )


HANDLED = (FmaxInputError,)  # PhysicalInputError, ShoulderInputError, RuleInputError, SweepError, ...


async def http_exception_handler(request: Request, exc) -> JSONResponse:
    """A body that is not even text (undecodable bytes) is bad input like any other: 422, not 400."""
    from fastapi.exception_handlers import http_exception_handler as default

    if exc.status_code == 400 and str(exc.detail).startswith("There was an error parsing the body"):
        return JSONResponse(status_code=422, content={"detail": physical_error_detail("body", "the body is not valid UTF-8 JSON", "json_invalid")})
    return await default(request, exc)


COMMON_RESPONSES = {
    413: {"description": "request body too large"},
    422: {"description": "invalid input: the field path and the reason"},
    503: {"description": "the request did not finish within the service's request timeout"},
}
