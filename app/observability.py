"""Request ids, structured (JSON) access logs, Prometheus metrics, security headers, and the request
deadline (cooperative cancel, app.deadline).

Metrics are per process (with several uvicorn workers each worker answers for itself; scrape each
worker or run one): request counts and latencies by route template and status, synchronous
computations stopped at their deadline, and the job queue depth read from the job store when the
job service is running.
"""

from __future__ import annotations

import asyncio
import json
import logging
import time
import uuid

from prometheus_client import CONTENT_TYPE_LATEST, CollectorRegistry, Counter, Gauge, Histogram, generate_latest
from starlette.middleware.base import BaseHTTPMiddleware
from starlette.requests import Request
from starlette.responses import JSONResponse, Response

from app import deadline as request_deadline

REGISTRY = CollectorRegistry(auto_describe=True)
REQUESTS = Counter("fmax_http_requests_total", "HTTP requests", ["method", "route", "status"], registry=REGISTRY)
LATENCY = Histogram(
    "fmax_http_request_duration_seconds", "HTTP request latency", ["method", "route"], registry=REGISTRY,
    buckets=(0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 5.0, 10.0, 30.0),
)
QUEUE_DEPTH = Gauge("fmax_job_queue_depth", "jobs waiting (queued) in the job store", registry=REGISTRY)
RUNNING_JOBS = Gauge("fmax_jobs_running", "jobs running", registry=REGISTRY)
REQUESTS_CANCELLED = Counter(
    "fmax_requests_cancelled_total", "synchronous computations stopped at their request deadline (FMAX_REQUEST_TIMEOUT_S)",
    ["route"], registry=REGISTRY)

log = logging.getLogger("fmax.access")

SECURITY_HEADERS = {
    "X-Content-Type-Options": "nosniff",
    "X-Frame-Options": "DENY",
    "Referrer-Policy": "no-referrer",
    "Cross-Origin-Opener-Policy": "same-origin",
    "Permissions-Policy": "camera=(), microphone=(), geolocation=()",
    # the pages use only local scripts and styles; inline SVG plots need no external source
    "Content-Security-Policy": (
        "default-src 'self'; img-src 'self' data:; style-src 'self' 'unsafe-inline'; script-src 'self'; "
        "object-src 'none'; base-uri 'none'; frame-ancestors 'none'; form-action 'self'"
    ),
}
# Swagger UI (served locally, app.docs) starts from an inline script
DOCS_CSP = "default-src 'self'; img-src 'self' data:; style-src 'self' 'unsafe-inline'; script-src 'self' 'unsafe-inline'"


class JsonFormatter(logging.Formatter):
    def format(self, record: logging.LogRecord) -> str:
        out = {"ts": round(record.created, 3), "level": record.levelname, "logger": record.name, "msg": record.getMessage()}
        extra = getattr(record, "fields", None)
        if extra:
            out.update(extra)
        return json.dumps(out, separators=(",", ":"))


def configure_logging(level: str = "INFO") -> None:
    root = logging.getLogger("fmax")
    if not any(isinstance(h.formatter, JsonFormatter) for h in root.handlers):
        h = logging.StreamHandler()
        h.setFormatter(JsonFormatter())
        root.addHandler(h)
    root.setLevel(level)
    root.propagate = False


def allowed_methods(request: Request) -> str:
    """Every method that some route serves on this path (Starlette lists only the first route's).
    Asks each route whether it fully matches the path with each method (also routes of included
    routers, which FastAPI resolves lazily)."""
    from starlette.routing import Match

    methods = set()
    scope = {k: v for k, v in request.scope.items() if k not in ("route", "endpoint", "path_params")}
    for method in ("GET", "HEAD", "POST", "PUT", "PATCH", "DELETE"):
        probe = {**scope, "method": method}
        for route in request.app.router.routes:
            try:
                match, _ = route.matches(probe)
            except Exception:  # noqa: BLE001  (a route that cannot judge this scope does not serve it)
                continue
            if match == Match.FULL:
                methods.add(method)
                break
    return ", ".join(sorted(methods))


def json_content_type(value: str) -> bool:
    """application/json, application/<x>+json (charset and other parameters allowed)."""
    media = value.split(";", 1)[0].strip().lower()
    return media == "application/json" or (media.startswith("application/") and media.endswith("+json"))


def unsupported_media(request: Request) -> Response | None:
    """415 for a body of the JSON API (``/api/``) sent with a Content-Type that is not JSON."""
    if request.method not in ("POST", "PUT", "PATCH") or not request.url.path.startswith("/api/"):
        return None
    ct = request.headers.get("content-type")
    if ct is None or json_content_type(ct):
        return None
    return JSONResponse(status_code=415, headers={"Accept-Post": "application/json"}, content={
        "detail": f"unsupported Content-Type {ct.split(';', 1)[0].strip()!r}: the API takes application/json bodies"})


def _route(request: Request) -> str:
    route = request.scope.get("route")
    return getattr(route, "path", None) or "unmatched"


def _timeout_response(timeout_s: float) -> Response:
    return JSONResponse(status_code=503, headers={"Retry-After": "5"}, content={"detail": (
        f"the request did not finish within {timeout_s:g} s; submit long computations as jobs")})


class ObservabilityMiddleware(BaseHTTPMiddleware):
    """Request id (X-Request-ID in and out), access log line, metrics, security headers, and a
    request timeout: 503 after ``timeout_s``, and the computation stops too (cooperative cancel:
    the request runs under an app.deadline.Deadline that the long computations poll between chunks;
    the one that stops raises one of app.deadline.CANCELLED, counted in fmax_requests_cancelled_total)."""

    def __init__(self, app, timeout_s: float = 60.0):
        super().__init__(app)
        self.timeout_s = timeout_s

    async def __call__(self, scope, receive, send) -> None:
        try:
            await super().__call__(scope, receive, send)
        except request_deadline.CANCELLED:
            # the computation stopped at its deadline after the 503 had been sent (Starlette re-raises the
            # endpoint's exception once the response is out): counted, not an error of the server
            self._count_cancel(scope)

    @staticmethod
    def _count_cancel(scope) -> None:
        route = getattr(scope.get("route"), "path", None) or "unmatched"
        REQUESTS_CANCELLED.labels(route).inc()
        log.info("request cancelled", extra={"fields": {"route": route, "event": "computation stopped at the deadline"}})

    async def dispatch(self, request: Request, call_next) -> Response:
        rid = request.headers.get("x-request-id", "")
        if not (0 < len(rid) <= 64 and rid.replace("-", "").isalnum()):
            rid = uuid.uuid4().hex
        request.state.request_id = rid
        t0 = time.perf_counter()
        try:
            # the deadline is set in this task's context: call_next starts the app task (and Starlette its
            # thread-pool call of a synchronous endpoint) with a copy of it
            with request_deadline.deadline(self.timeout_s):
                response = unsupported_media(request) or await asyncio.wait_for(call_next(request), timeout=self.timeout_s)
        except asyncio.TimeoutError:
            response = _timeout_response(self.timeout_s)
        except request_deadline.CANCELLED:  # the computation saw its deadline before the wait did
            self._count_cancel(request.scope)
            response = _timeout_response(self.timeout_s)
        dt = time.perf_counter() - t0
        route = _route(request)
        REQUESTS.labels(request.method, route, str(response.status_code)).inc()
        LATENCY.labels(request.method, route).observe(dt)
        if response.status_code == 405:
            response.headers["Allow"] = allowed_methods(request)
        response.headers["X-Request-ID"] = rid
        for k, v in SECURITY_HEADERS.items():
            response.headers.setdefault(k, v)
        if route == "/docs":
            response.headers["Content-Security-Policy"] = DOCS_CSP
        log.info("request", extra={"fields": {
            "request_id": rid, "method": request.method, "path": request.url.path, "route": route,
            "status": response.status_code, "duration_ms": round(dt * 1e3, 2),
        }})
        return response


def metrics_response(queue_depth: int | None = None, running: int | None = None) -> Response:
    if queue_depth is not None:
        QUEUE_DEPTH.set(queue_depth)
    if running is not None:
        RUNNING_JOBS.set(running)
    return Response(generate_latest(REGISTRY), media_type=CONTENT_TYPE_LATEST)
