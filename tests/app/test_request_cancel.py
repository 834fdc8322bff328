"""Cooperative cancel of synchronous requests (issue 13): a request that overruns FMAX_REQUEST_TIMEOUT_S
gets 503 at the timeout AND its computation stops (app.deadline), counted in
fmax_requests_cancelled_total; the server answers afterwards, nothing is a 500.

The service runs under uvicorn in a thread of this process (a real HTTP server: the 503 is timed as a
client sees it, and the chunk hook below sees the computation thread)."""

from __future__ import annotations

import logging
import socket
import threading
import time

import httpx
import numpy as np
import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient

import core.studies.sweep as core_sweep
from app import deadline
from app.observability import REGISTRY, ObservabilityMiddleware
from app.schemas.headon import ARCTIC_EXAMPLE
from app.settings import get_settings

TIMEOUT_S = 2.0  # the 10^5-value body alone takes 0.4-1 s to parse and expand on this loaded machine
#: a 10^5-point ARCTIC sweep: inside the synchronous work budget (10^5 x 3 coordinates x 16 < 5e6)
BIG_SWEEP = {"case": ARCTIC_EXAMPLE, "parameter": "speed_kn", "values": np.linspace(1.0, 12.0, 100_000).tolist()}


def cancelled_count(route: str) -> float:
    return REGISTRY.get_sample_value("fmax_requests_cancelled_total", {"route": route}) or 0.0


def requests_count(route: str, status: str) -> float:
    return REGISTRY.get_sample_value("fmax_http_requests_total", {"method": "POST", "route": route, "status": status}) or 0.0


def test_sync_endpoint_thread_sees_the_request_deadline():
    """Starlette/anyio copy the middleware's context into the thread-pool thread of a sync endpoint:
    the endpoint finds the Deadline that the middleware set (its timeout, expiring about then)."""
    app = FastAPI()
    seen = {}

    @app.get("/probe")
    def probe():  # a sync endpoint: runs in anyio's thread pool
        d = deadline.current()
        seen.update(thread=threading.current_thread().name, deadline=d,
                    left=None if d is None else d.t_end - time.monotonic(), hook=deadline.should_cancel())
        return {"ok": True}

    app.add_middleware(ObservabilityMiddleware, timeout_s=7.5)
    assert TestClient(app).get("/probe").status_code == 200
    assert seen["thread"] != threading.main_thread().name
    assert seen["deadline"] is not None and seen["deadline"].timeout_s == 7.5
    assert 0.0 < seen["left"] <= 7.5  # set just before the call
    assert seen["hook"] is not None and seen["hook"]() is False
    assert deadline.current() is None and deadline.should_cancel() is None  # outside a request: nothing to poll


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    import uvicorn

    mp = pytest.MonkeyPatch()
    mp.setenv("FMAX_DATA_DIR", str(tmp_path_factory.mktemp("cancel")))
    mp.setenv("FMAX_REQUEST_TIMEOUT_S", str(TIMEOUT_S))
    mp.delenv("FMAX_DASK_SCHEDULER", raising=False)
    get_settings.cache_clear()
    from app.main import create_app

    port = _free_port()
    srv = uvicorn.Server(uvicorn.Config(create_app(), host="127.0.0.1", port=port, lifespan="off", log_config=None,
                                        log_level="warning"))
    th = threading.Thread(target=srv.run, name="uvicorn-test", daemon=True)
    th.start()
    t_end = time.monotonic() + 30  # a hang guard
    while not srv.started:
        assert th.is_alive() and time.monotonic() < t_end, "uvicorn did not start"
        time.sleep(0.05)
    try:
        with httpx.Client(base_url=f"http://127.0.0.1:{port}", timeout=60.0) as client:
            yield client
    finally:
        srv.should_exit = True
        th.join(timeout=10)
        mp.undo()
        get_settings.cache_clear()


#: added to every sweep chunk in the test below, so the 32 chunks take at least 32 x this on any machine
CHUNK_DELAY_S = 0.15


@pytest.fixture
def chunk_log(monkeypatch):
    """(start, end) monotonic times of every sweep chunk (roots or peak search) computed in this process;
    each chunk is slowed by CHUNK_DELAY_S (the sweep outlasts the timeout however fast the machine)."""
    log: list[tuple[float, float]] = []

    def recorder(inner):
        def recorded(*a, **k):
            t0 = time.monotonic()
            out = inner(*a, **k)
            time.sleep(CHUNK_DELAY_S)
            log.append((t0, time.monotonic()))
            return out
        return recorded

    for name in ("_modal_chunk", "_peak_chunk"):
        monkeypatch.setattr(core_sweep, name, recorder(getattr(core_sweep, name)))
    return log


def wait_until(pred, timeout_s: float = 10.0):  # a hang guard, not a speed check
    t_end = time.monotonic() + timeout_s
    while not pred():
        assert time.monotonic() < t_end, "condition not reached"
        time.sleep(0.02)


def test_sweep_over_the_timeout_answers_503_and_stops_computing(server, chunk_log, caplog):
    """A 10^5-point sweep (7 + 25 chunks, seconds of work, at least 32 x CHUNK_DELAY_S = 4.8 s) with
    FMAX_REQUEST_TIMEOUT_S = 2 s: the client gets 503 within timeout + 1.5 s (tolerance: a loaded
    2-core machine); the computation thread starts no chunk after the 503 + 1 s and computes fewer
    than all chunks; the counter goes up by exactly one; no 500, no error logged; the server then
    answers a small sweep with 200."""
    route = "/api/v1/headon/sweep"
    n = len(BIG_SWEEP["values"])
    n_chunks = -(-n // core_sweep.MODAL_CHUNK) + -(-n // core_sweep.SWEEP_CHUNK)
    before, errors_before = cancelled_count(route), requests_count(route, "500")
    body = httpx.Request("POST", "/", json=BIG_SWEEP).content  # encoded before the clock starts
    with caplog.at_level(logging.ERROR):
        t0 = time.monotonic()
        r = server.post(route, content=body, headers={"content-type": "application/json"})
        t_503 = time.monotonic()
        assert r.status_code == 503, r.text[:300]
        assert r.headers["retry-after"] == "5" and "jobs" in r.json()["detail"]
        assert t_503 - t0 < TIMEOUT_S + 1.5, f"503 after {t_503 - t0:.2f} s"
        wait_until(lambda: cancelled_count(route) == before + 1)
        time.sleep(0.5)  # a chunk still in flight would show here
    assert chunk_log, "the sweep never started computing"
    assert all(start < t_503 + 1.0 for start, _ in chunk_log), [round(s - t_503, 2) for s, _ in chunk_log]
    assert len(chunk_log) < n_chunks
    assert cancelled_count(route) == before + 1
    assert requests_count(route, "500") == errors_before
    assert not [rec for rec in caplog.records if rec.levelno >= logging.ERROR], [rec.getMessage() for rec in caplog.records]
    small = server.post(route, json={**BIG_SWEEP, "values": [2.0, 4.0]})
    assert small.status_code == 200 and len(small.json()["fmax_normal_mn"]) == 2
    assert server.get("/healthz").status_code == 200


@pytest.mark.parametrize("endpoint", ["sweep", "floe_size", "numerical_rk4", "numerical_adaptive", "synthesis"])
def test_each_long_sync_service_stops_at_an_expired_request_deadline(endpoint):
    """The wiring service -> core hook of every long synchronous endpoint: under an already expired
    deadline the computation raises one of app.deadline.CANCELLED at its first poll (the middleware's
    503); outside a request the same call finishes."""
    from app.schemas.numerical import NUMERICAL_EXAMPLE, NumericalRequest
    from app.schemas.studies import FLOE_SIZE_EXAMPLE, FloeSizeRequest
    from app.schemas.sweep import HeadOnSweepRequest
    from app.schemas.synthesis import RULE_SYNTHESIS_EXAMPLE, RuleSynthesisRequest
    from app.services import headon, numerical, studies, synthesis

    calls = {
        "sweep": lambda: headon.sweep(HeadOnSweepRequest.model_validate({**BIG_SWEEP, "values": [2.0, 4.0, 6.0]})),
        "floe_size": lambda: studies.floe_size(FloeSizeRequest.model_validate(FLOE_SIZE_EXAMPLE)),
        "numerical_rk4": lambda: numerical.numerical(NumericalRequest.model_validate({**NUMERICAL_EXAMPLE, "method": "rk4"})),
        "numerical_adaptive": lambda: numerical.numerical(NumericalRequest.model_validate(NUMERICAL_EXAMPLE)),
        "synthesis": lambda: synthesis.synthesize_sync(RuleSynthesisRequest.model_validate({**RULE_SYNTHESIS_EXAMPLE, "samples": 64})),
    }
    with deadline.deadline(0.0) as d, pytest.raises(deadline.CANCELLED):
        calls[endpoint]()
    assert d.polls >= 1
    assert isinstance(calls[endpoint](), dict)
