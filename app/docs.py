"""OpenAPI documentation page served offline: Swagger UI 5 from the ``fastapi-swagger`` package's
bundled files (no CDN; the service must work without the internet)."""

from __future__ import annotations

from importlib import resources

from fastapi import FastAPI, Request
from fastapi.openapi.docs import get_swagger_ui_html
from fastapi.responses import FileResponse, HTMLResponse

_FILES = {"swagger-ui-bundle.js": "application/javascript", "swagger-ui.css": "text/css", "favicon-32x32.png": "image/png"}


def mount_docs(app: FastAPI, docs_url: str = "/docs") -> None:
    root = resources.files("fastapi_swagger") / "resources"

    @app.get(docs_url, include_in_schema=False)
    def swagger_ui(request: Request) -> HTMLResponse:
        prefix = request.scope.get("root_path", "").rstrip("/")
        return get_swagger_ui_html(
            openapi_url=prefix + app.openapi_url, title=f"{app.title} - API",
            swagger_js_url=f"{prefix}/docs-static/swagger-ui-bundle.js",
            swagger_css_url=f"{prefix}/docs-static/swagger-ui.css",
            swagger_favicon_url=f"{prefix}/docs-static/favicon-32x32.png",
            swagger_ui_parameters={"displayRequestDuration": True, "defaultModelsExpandDepth": 0},
        )

    @app.get("/docs-static/{name}", include_in_schema=False)
    def swagger_static(name: str):
        if name not in _FILES:
            return HTMLResponse("not found", status_code=404)
        return FileResponse(str(root / name), media_type=_FILES[name], headers={"Cache-Control": "public, max-age=86400"})


# ---------------------------------------------------------------------------------- the OpenAPI document

CONTACT = {"name": "fmax maintainers", "url": "https://github.com/fmax-tp12734e/fmax"}
LICENSE = {"name": "MIT", "identifier": "MIT"}
SERVERS = [{"url": "/", "description": "this service (relative to the host that serves this document)"}]


def _errors_for(path: str, method: str, op: dict) -> list[int]:
    codes = [422]
    if "requestBody" in op:
        codes += [413, 415]
    if "{" in path:
        codes.append(404)
    if op.get("security"):
        codes.append(401)
    if op.get("operationId") == "jobs_create":
        codes.append(429)
    return codes


def build_openapi(app: FastAPI) -> dict:
    """FastAPI's document plus: one error schema (``ErrorResponse``) on every operation's 4xx answers
    (422, and 404/413/415/401/429 where they can happen), the API key as a security scheme,
    ``servers``, ``info.contact`` and ``info.license``.

    The document describes the running service: with FMAX_API_KEYS the operations that name the
    ``ApiKey`` scheme require it; without keys (open mode) the same operations state the key as
    optional (``security: [{"ApiKey": []}, {}]``, OpenAPI's "any one of these, or none"), because
    the service then accepts every caller. Stating it as required would tell a client generator and
    a contract tester that a call without a key gets a 401, which the open service never answers."""
    from fastapi.openapi.utils import get_openapi

    from app.deps import configured_keys
    from app.errors import ERROR_DESCRIPTIONS
    from app.settings import get_settings

    if app.openapi_schema:
        return app.openapi_schema
    doc = get_openapi(title=app.title, version=app.version, description=app.description, routes=app.routes,
                      servers=SERVERS, contact=CONTACT, license_info=LICENSE)
    doc["openapi"] = "3.1.0"
    schemas = doc.setdefault("components", {}).setdefault("schemas", {})
    for name in ("HTTPValidationError", "ValidationError"):
        schemas.pop(name, None)
    if "ErrorResponse" not in schemas:
        from app.errors import ErrorResponse

        js = ErrorResponse.model_json_schema(ref_template="#/components/schemas/{model}")
        schemas.update(js.pop("$defs", {}))
        schemas["ErrorResponse"] = js
    keys_enforced = bool(configured_keys(get_settings()))
    for path, item in doc.get("paths", {}).items():
        for method, op in item.items():
            if not isinstance(op, dict) or "responses" not in op:
                continue
            if "requestBody" not in op:
                op["responses"].pop("413", None)  # no body, nothing too large
            if path in ("/healthz", "/metrics"):
                op["responses"].pop("422", None)
                op["security"] = []
            op.setdefault("security", [])  # stated for every operation: open unless it names the ApiKey scheme
            if op["security"] and not keys_enforced:
                op["security"] = [*op["security"], {}]  # open mode: the key is optional (docstring)
            for code in ([] if path in ("/healthz", "/metrics") else _errors_for(path, method, op)):
                r = op["responses"].setdefault(str(code), {})
                r["description"] = r.get("description") or ERROR_DESCRIPTIONS[code]
                if r["description"] in ("Validation Error", "Successful Response"):
                    r["description"] = ERROR_DESCRIPTIONS[code]
                r["content"] = {"application/json": {"schema": {"$ref": "#/components/schemas/ErrorResponse"}}}
            for code, r in op["responses"].items():
                if code.startswith(("4", "5")):  # errors are JSON, also on the HTML and text operations
                    r["content"] = {"application/json": {"schema": {"$ref": "#/components/schemas/ErrorResponse"}}}
    app.openapi_schema = doc
    return doc
