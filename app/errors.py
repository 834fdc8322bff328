"""Errors at the HTTP edge: every bad or physically impossible input is a 422 naming the field.

One error body for every 4xx answer (``ErrorResponse``): ``{"detail": [{"loc", "msg", "type"}]}`` for
input errors, ``{"detail": "..."}`` for the others (404, 401, 413, 415, 429). Locations name the
user's fields only: pydantic's internal union branches (``function-after[...]``, ``literal[...]``,
model names) and the job-kind tag of the discriminated job union are removed.
"""

from __future__ import annotations

import math
from typing import Any

from fastapi import Request
from fastapi.responses import JSONResponse
from pydantic import BaseModel, ConfigDict, Field

from core.errors import FmaxInputError


class ErrorItem(BaseModel):
    """One input error: where (``loc``, from ``body``/``query``/``path``) and why."""

    model_config = ConfigDict(extra="allow", title="ErrorItem")
    loc: list[str | int] = Field(description="path of the offending value, e.g. [\"body\", \"ship\", \"length_m\"]")
    msg: str = Field(description="the reason, in words")
    type: str = Field(description="machine-readable error type (missing, greater_than, finite_number, physical, ...)")


class ErrorResponse(BaseModel):
    """The body of every 4xx answer: a list of input errors (422) or a message (other codes)."""

    model_config = ConfigDict(title="ErrorResponse")
    detail: list[ErrorItem] | str


def physical_error_detail(field: str, message: str, kind: str = "physical") -> list[dict]:
    return [{"loc": ["body", *field.split(".")], "msg": message, "type": kind}]


async def physical_input_handler(request: Request, exc: Exception) -> JSONResponse:
    field = getattr(exc, "field", "body")
    message = getattr(exc, "reason", None) or str(exc).removeprefix(f"{field}: ")
    kind = getattr(exc, "error_type", "physical")
    return JSONResponse(status_code=422, content={"detail": physical_error_detail(field, message, kind)})


async def arithmetic_handler(request: Request, exc: Exception) -> JSONResponse:
    return JSONResponse(
        status_code=422,
        content={"detail": physical_error_detail("body", f"the case could not be solved: {exc}", "not_solvable")},
    )


HANDLED = (FmaxInputError,)  # PhysicalInputError, ShoulderInputError, RuleInputError, SweepError, ...


def json_safe(value: Any) -> Any:
    """A value that strict JSON can carry: non-finite floats (NaN, +-Infinity, 1e309) become strings."""
    if isinstance(value, float) and not math.isfinite(value):
        return "NaN" if math.isnan(value) else ("Infinity" if value > 0 else "-Infinity")
    if isinstance(value, dict):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    if isinstance(value, (str, int, bool)) or value is None:
        return value
    return str(value)


def _model_names() -> frozenset[str]:
    """Class names of every pydantic model defined so far (pydantic names a union branch by its model)."""
    from pydantic import BaseModel

    names, todo = set(), [BaseModel]
    while todo:
        cls = todo.pop()
        for sub in cls.__subclasses__():
            names.add(sub.__name__)
            todo.append(sub)
    return frozenset(names)


def _internal(part: Any, models: frozenset[str] = frozenset()) -> bool:
    """A loc element that pydantic adds for a union branch, not a field of the user's JSON. A model's
    class name counts only when it is one of ``models``: a key of the user's own dict may be any
    word ("A" as a ``ranges`` key of a synthesis was dropped from the error's loc before)."""
    return isinstance(part, str) and (
        "[" in part or "(" in part or part in models
        or part in ("float", "int", "str", "bool", "list", "dict", "none", "function-after", "function-before"))


_NO_DATA = object()


def clean_loc(loc, kinds: frozenset[str] = frozenset(), tagged: bool = False, body: Any = _NO_DATA) -> list:
    """The user's path: without pydantic's union-branch names and the job-kind tag after ``body``.

    With the submitted ``body``, a ``body`` loc is followed through it: a part that is a key (or an
    index) of the user's JSON at that point is theirs and stays, whatever it looks like ("A", "2(",
    "list[int]"); only a part that is not in the data is judged by its form (a missing field's name
    stays, a union branch's name goes)."""
    models = _model_names()
    node = body if loc[:1] in (["body"], ("body",)) else _NO_DATA
    out = []
    for i, p in enumerate(loc):
        if tagged and i == 1 and p in kinds:
            out.append(p)  # the job union's tag (removed below): the data goes on at the same node
            continue
        if i and node is not _NO_DATA:
            if isinstance(node, dict) and isinstance(p, str) and p in node:
                out.append(p)
                node = node[p]
                continue
            if isinstance(node, list) and isinstance(p, int) and 0 <= p < len(node):
                out.append(p)
                node = node[p]
                continue
        if not _internal(p, models):
            out.append(p)
            if i:
                node = _NO_DATA  # beyond the user's data (a missing field): judge the rest by form
    if tagged and len(out) >= 2 and out[0] == "body" and out[1] in kinds:
        out.pop(1)
    return out


def clean_errors(errors, path: str = "", kinds=frozenset(), body: Any = _NO_DATA) -> list[dict]:
    """``kinds``: the job-kind tags of the discriminated job union (removed from POST /api/v1/jobs locs);
    ``body``: the submitted JSON, when it parsed (see clean_loc)."""
    tagged = path.rstrip("/") == "/api/v1/jobs"
    kinds = frozenset(kinds() if callable(kinds) else kinds) if tagged else frozenset()
    out, seen = [], set()
    for e in errors:
        loc = clean_loc(e.get("loc", ()), kinds, tagged, body)
        typ = e.get("type", "value_error")
        if typ in ("union_tag_invalid", "union_tag_not_found") and loc[-1:] != ["kind"]:
            loc.append("kind")
        msg = e.get("msg", "")
        if typ == "finite_number":
            msg = "must be a finite number (NaN, Infinity and overflowing literals such as 1e309 are not numbers)"
        item = {"loc": loc, "msg": msg, "type": typ}
        if "input" in e:
            item["input"] = json_safe(e["input"])
        if e.get("ctx"):
            item["ctx"] = json_safe(e["ctx"])
        key = (tuple(map(str, loc)), msg)
        if key not in seen:
            seen.add(key)
            out.append(item)
    return out


def make_validation_handler(kinds=frozenset()):
    """The 422 handler of RequestValidationError: user paths, JSON-safe inputs (a NaN input is not
    a 500). ``kinds`` (a callable -> names) are the job-kind tags to drop from job-submission locs."""

    async def validation_handler(request: Request, exc) -> JSONResponse:
        body = exc.body if isinstance(getattr(exc, "body", None), (dict, list)) else _NO_DATA
        return JSONResponse(status_code=422, content={"detail": clean_errors(exc.errors(), request.url.path, kinds, body)})

    return validation_handler


async def http_exception_handler(request: Request, exc) -> JSONResponse:
    """A body that is not even text (undecodable bytes) is bad input like any other: 422, not 400."""
    from fastapi.exception_handlers import http_exception_handler as default

    if exc.status_code == 400 and str(exc.detail).startswith("There was an error parsing the body"):
        return JSONResponse(status_code=422, content={"detail": physical_error_detail("body", "the body is not valid UTF-8 JSON", "json_invalid")})
    return await default(request, exc)


_ERR = {"application/json": {"schema": {"$ref": "#/components/schemas/ErrorResponse"}}}

ERROR_DESCRIPTIONS = {
    401: "a valid X-API-Key header is required (when the service has FMAX_API_KEYS)",
    404: "no such resource for this caller",
    413: "request body too large",
    415: "the body is not JSON (Content-Type must be application/json)",
    422: "invalid input: the field path and the reason",
    429: "over a quota or the queue is full; retry after Retry-After seconds",
    503: "the request did not finish within the service's request timeout, or the job service is not running",
}

COMMON_RESPONSES = {
    413: {"description": ERROR_DESCRIPTIONS[413], "model": ErrorResponse},
    422: {"description": ERROR_DESCRIPTIONS[422], "model": ErrorResponse},
    503: {"description": ERROR_DESCRIPTIONS[503], "model": ErrorResponse},
}
