"""FastAPI application ``app.main:app``: middleware, routers, error handlers, lifespan."""

from __future__ import annotations

from contextlib import asynccontextmanager

from fastapi import FastAPI
from fastapi.exceptions import RequestValidationError
from fastapi.middleware.cors import CORSMiddleware
from fastapi.responses import PlainTextResponse
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.middleware.trustedhost import TrustedHostMiddleware

from app import __version__
from app.api import headon, numerical, rules, shoulder, studies
from app.api import jobs as jobs_api
from app.api import synthesis as synthesis_api
from app.api import cases as cases_api
from app.api import motion as motion_api
from app.jobs.service import job_service_lifespan
from app.docs import build_openapi, mount_docs
from app.errors import (COMMON_RESPONSES, HANDLED, arithmetic_handler, http_exception_handler, make_validation_handler,
                        physical_input_handler)
from app.jobs.registry import kind_names
from app.observability import ObservabilityMiddleware, configure_logging, metrics_response
from app.schemas.common import HealthOut
from app.settings import get_settings
from app.web import jobs as web_jobs
from app.web import routes as web_routes
from app.web import studies as web_studies
from app.web import synthesis as web_synthesis
from app.web import cases as web_cases
from app.web.templating import STATIC_URL, static_files

DESCRIPTION = """
Ship-ice ramming loads by the methods of Transport Canada report TP 12734E (Daley, Hayward, Riska,
1996): the maximum bow force of a head-on ram, the ship motions and the hull girder vertical shear
force and bending moment, and shoulder impacts on floes. Units are in the field names.
"""


@asynccontextmanager
async def lifespan(app: FastAPI):
    async with job_service_lifespan(app):  # background jobs: dispatcher + executor
        yield


def create_app() -> FastAPI:
    settings = get_settings()
    configure_logging(settings.log_level)
    app = FastAPI(
        title="fmax: ship-ice ramming loads (TP 12734E)", version=__version__, description=DESCRIPTION,
        lifespan=lifespan, max_body_size=settings.max_body_bytes, docs_url=None, redoc_url=None,
        responses=COMMON_RESPONSES,
    )
    app.add_middleware(ObservabilityMiddleware, timeout_s=settings.request_timeout_s)
    if settings.cors_origins:
        app.add_middleware(CORSMiddleware, allow_origins=settings.split(settings.cors_origins),
                           allow_methods=["GET", "POST", "PUT", "DELETE"], allow_headers=["content-type", "x-api-key", "x-request-id"],
                           expose_headers=["Location", "Retry-After", "X-Request-ID", "Allow"])
    app.add_middleware(TrustedHostMiddleware, allowed_hosts=settings.split(settings.allowed_hosts) or ["*"])
    mount_docs(app)
    for exc in HANDLED:
        app.add_exception_handler(exc, physical_input_handler)
    app.add_exception_handler(ArithmeticError, arithmetic_handler)
    app.add_exception_handler(StarletteHTTPException, http_exception_handler)
    app.add_exception_handler(RequestValidationError, make_validation_handler(kind_names))
    app.openapi = lambda: build_openapi(app)
    app.include_router(headon.router)
    app.include_router(numerical.router)
    app.include_router(web_routes.router)
    app.include_router(web_studies.router)
    app.include_router(shoulder.router)
    app.include_router(jobs_api.router)
    app.include_router(motion_api.router)  # GET /api/v1/jobs/{id}/motion (issue 16)
    app.include_router(web_jobs.router)
    app.include_router(rules.router)
    app.include_router(studies.router)
    app.include_router(synthesis_api.router)
    app.include_router(web_synthesis.router)
    app.include_router(cases_api.router)
    app.include_router(web_cases.router)
    app.mount(STATIC_URL, static_files(), name="web_static")  # the pages' CSS and JS (app/web/static)

    @app.get("/healthz", operation_id="healthz", tags=["service"], response_model=HealthOut)
    def healthz() -> dict:
        return {"status": "ok"}

    @app.get("/metrics", operation_id="metrics", tags=["service"], include_in_schema=True,
             response_class=PlainTextResponse, responses={200: {"content": {"text/plain": {}}}})
    def metrics():
        depth = running = None
        store = getattr(app.state, "job_store", None)
        if store is not None and hasattr(store, "count_by_status"):
            counts = store.count_by_status()
            depth, running = counts.get("queued", 0), counts.get("running", 0)
        return metrics_response(depth, running)

    return app


app = create_app()
