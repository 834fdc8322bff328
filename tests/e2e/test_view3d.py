"""Real-browser test of the 3D view of a shoulder job (issue 16): Playwright (sync) driving Debian's
chromium with WebGL by SwiftShader against uvicorn on 127.0.0.1.

A short shoulder run (3 s simulated, R = 15 m, h = 1 m, 3 m/s) is submitted, its page opened; the
canvas must draw (pixel spread of its screenshot), the slider must change the picture and the force
plot's cursor, and every request of the page must go to 127.0.0.1. Screenshots at three times go to
test-artifacts/ (or $FMAX_VIEW3D_SHOTS); the page's load time is printed, not asserted.
"""

from __future__ import annotations

import copy
import io
import os
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from urllib.parse import urlparse

import httpx
import numpy as np
import pytest

from app.schemas.shoulder import SHOULDER_EXAMPLE

CHROMIUM = "/usr/bin/chromium"
ROOT = Path(__file__).resolve().parents[2]
SHOTS = Path(os.environ.get("FMAX_VIEW3D_SHOTS", ROOT / "test-artifacts"))
ARGS = ["--headless=new", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
        "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run"]

pytestmark = pytest.mark.e2e


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def short_case() -> dict:
    d = copy.deepcopy(SHOULDER_EXAMPLE)
    d["ice"].update(floe_radius_m=15, thickness_m=1)
    d["speed_m_s"] = 3
    d["simulation"] = {"dt_s": 0.005, "duration_s": 3.0}
    return d


@pytest.fixture(scope="module")
def server():
    port = _free_port()
    env = dict(os.environ, PYTHONPATH=str(ROOT), FMAX_DATA_DIR=tempfile.mkdtemp(prefix="fmax-e2e-view3d-"), FMAX_WORKERS="1")
    env.pop("FMAX_API_KEYS", None)
    proc = subprocess.Popen(
        [sys.executable, "-m", "uvicorn", "app.main:app", "--host", "127.0.0.1", "--port", str(port), "--log-level", "warning"],
        cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
    )
    base = f"http://127.0.0.1:{port}"
    try:
        t_end = time.monotonic() + 60
        while True:
            if proc.poll() is not None:
                pytest.fail("uvicorn exited: " + proc.stdout.read().decode(errors="replace")[-2000:])
            try:
                if httpx.get(base + "/healthz", timeout=0.5).status_code == 200:
                    break
            except httpx.HTTPError:
                pass
            assert time.monotonic() < t_end, "uvicorn did not start"
            time.sleep(0.05)
        yield base
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()


@pytest.fixture(scope="module")
def finished_job(server):
    r = httpx.post(server + "/api/v1/jobs", json={"kind": "shoulder", "input": short_case()}, timeout=30)
    assert r.status_code == 202, r.text
    loc = server + r.headers["location"]
    t_end = time.monotonic() + 300
    while True:
        j = httpx.get(loc, timeout=30).json()
        if j["status"] not in ("queued", "running"):
            break
        assert time.monotonic() < t_end, j
        time.sleep(0.2)
    assert j["status"] == "succeeded", j
    return j


@pytest.fixture(scope="module")
def browser():
    if not Path(CHROMIUM).exists():
        pytest.skip(f"{CHROMIUM} is not installed")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        try:
            yield b
        finally:
            b.close()


def _pixels(png: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("L"), dtype=float)


def test_view3d_draws_moves_with_the_slider_and_stays_on_127_0_0_1(server, finished_job, browser):
    page = browser.new_page(viewport={"width": 1400, "height": 1000})
    hosts: list[str] = []
    errors: list[str] = []
    page.on("request", lambda req: hosts.append(urlparse(req.url).hostname or req.url))
    page.on("pageerror", lambda e: errors.append(str(e)))
    t0 = time.perf_counter()
    page.goto(f"{server}/jobs/{finished_job['id']}")
    html_s = time.perf_counter() - t0
    page.wait_for_function("() => { const e = document.getElementById('view3d-live');"
                           " return e && (e.dataset.ready || document.getElementById('view3d-section').dataset.webgl); }",
                           timeout=120_000)
    load_s = time.perf_counter() - t0
    print(f"\njob page loaded (load event) after {html_s:.2f} s, 3D view ready (first frame drawn, SwiftShader) "
          f"after {load_s:.2f} s")
    assert page.get_attribute("#view3d-live", "data-ready") == "true", errors
    assert not errors, errors

    canvas, plot = page.locator("#view3d-canvas"), page.locator("#view3d-plot")
    canvas.scroll_into_view_if_needed()
    SHOTS.mkdir(parents=True, exist_ok=True)
    n = int(page.get_attribute("#view3d-time", "max"))
    assert n > 100

    def at(index: int | None, name: str):
        if index is None:
            page.click("#view3d-peak")
        else:
            page.fill("#view3d-time", str(index))
            page.dispatch_event("#view3d-time", "input")
        page.wait_for_function("(i) => document.getElementById('view3d-live').dataset.index === String(i)",
                               arg=index if index is not None else int(page.input_value("#view3d-time")))
        page.locator(".v3d-grid").screenshot(path=str(SHOTS / f"view3d-{name}.png"))
        return (_pixels(canvas.screenshot()), _pixels(plot.screenshot()), float(plot.get_attribute("data-cursor-t")),
                page.text_content("#view3d-readout"))

    c0, p0, t0_cursor, r0 = at(0, "start")
    # not blank: a uniform canvas has spread 0; the hull, floe, water and grid give tens of grey levels
    assert c0.std() > 8.0, c0.std()
    c1, p1, t1_cursor, r1 = at(None, "peak")
    c2, p2, t2_cursor, _ = at(n, "end")
    fmax = finished_job["result"]["fmax_mn"]
    assert t0_cursor == 0.0 and t1_cursor == finished_job["result"]["time_of_max_s"] and t2_cursor == 3.0
    assert f"F = {fmax:.3f} MN" in r1 and "F = 0.000 MN" in r0
    # the picture changes with the slider (the ship surges ~8 m to the peak, ~1 m more to the end;
    # the arrow appears): more than 0.2 % of the canvas pixels change by more than 10 grey levels
    def changed(a, b):
        return float((np.abs(a - b) > 10).mean())

    print(f"canvas grey-level spread {c0.std():.1f}; changed pixels start->peak {changed(c0, c1):.4f}, "
          f"peak->end {changed(c1, c2):.4f}; plot {changed(p0, p1):.4f}, {changed(p1, p2):.4f}")
    for a, b in ((c0, c1), (c1, c2)):
        assert changed(a, b) > 0.002, changed(a, b)
    # and the plot's cursor line moves (a 2-px line over the plot's height: > 0.1 % of its pixels)
    assert changed(p0, p1) > 0.001 and changed(p1, p2) > 0.001, (changed(p0, p1), changed(p1, p2))

    # play advances the time (wait on the condition, no sleep)
    page.fill("#view3d-time", "0")
    page.dispatch_event("#view3d-time", "input")
    page.select_option("#view3d-speed", "4")
    page.click("#view3d-play")
    page.wait_for_function("() => Number(document.getElementById('view3d-live').dataset.index) > 0", timeout=60_000)
    page.click("#view3d-play")  # pause

    assert hosts and set(hosts) == {"127.0.0.1"}, sorted(set(hosts))
    page.close()


def test_view3d_print_shows_the_svg_plan_and_profile(server, finished_job, browser):
    page = browser.new_page()
    page.emulate_media(media="print")
    page.goto(f"{server}/jobs/{finished_job['id']}")
    assert page.locator("#plot-peak-geometry svg").is_visible()
    assert not page.locator("#view3d-live").is_visible()
    page.close()
