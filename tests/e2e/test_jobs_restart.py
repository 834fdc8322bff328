"""A killed service loses no job (issue 6): uvicorn subprocess, SIGKILL mid-run, restart, same Fmax.

Also checks that no worker process of the killed service is left running the old attempt.
"""

from __future__ import annotations

import os
import signal
import socket
import sqlite3
import subprocess
import sys
import threading
import time
from pathlib import Path

import httpx
import psutil
import pytest

from app.convert import shoulder_case
from app.schemas.shoulder import SHOULDER_EXAMPLE, ShoulderRequest
from core.constants import MN
from core.shoulder import simulate

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.e2e

INPUT = {**SHOULDER_EXAMPLE, "simulation": {"dt_s": 0.005, "duration_s": 40.0}}


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _start(data_dir: Path, port: int) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(ROOT), FMAX_DATA_DIR=str(data_dir), FMAX_WORKERS="1")
    env.pop("FMAX_DASK_SCHEDULER", None)
    proc = subprocess.Popen([sys.executable, "-m", "uvicorn", "app.main:app", "--host", "127.0.0.1", "--port", str(port),
                             "--log-level", "warning"], cwd=ROOT, env=env)
    t_end = time.monotonic() + 600  # a hang guard, not a speed check
    while time.monotonic() < t_end:
        try:
            if httpx.get(f"http://127.0.0.1:{port}/healthz", timeout=1).status_code == 200:
                return proc
        except httpx.HTTPError:
            pass
        assert proc.poll() is None, "service exited"
        time.sleep(0.1)
    proc.kill()
    raise AssertionError("service did not start")


def _alive(pid: int) -> bool:
    try:
        return psutil.Process(pid).status() != psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return False


def _stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        proc.send_signal(signal.SIGTERM)
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def test_sigkill_mid_run_then_restart_finishes_with_the_same_result(tmp_path):
    ref: dict = {}
    req = ShoulderRequest.model_validate(INPUT)
    th = threading.Thread(target=lambda: ref.setdefault("res", simulate(shoulder_case(req), dt_s=0.005, duration_s=40.0)))
    th.start()  # the uninterrupted in-process run, meanwhile

    port = _free_port()
    base = f"http://127.0.0.1:{port}"
    svc = _start(tmp_path, port)
    try:
        r = httpx.post(f"{base}/api/v1/jobs", json={"kind": "shoulder", "input": INPUT}, timeout=10)
        assert r.status_code == 202, r.text
        url = base + r.headers["location"]
        t_end = time.monotonic() + 600  # hang guard
        while True:
            j = httpx.get(url, timeout=5).json()
            if j["status"] == "running" and j["progress"] > 0.05:
                break
            assert j["status"] in ("queued", "running") and time.monotonic() < t_end, j
            time.sleep(0.1)
        worker_pid = int(j["worker"].split(":")[1].split()[0])
        children = [p.pid for p in psutil.Process(svc.pid).children(recursive=True)]
        assert worker_pid in children and _alive(worker_pid)

        svc.send_signal(signal.SIGKILL)  # no shutdown hook runs
        svc.wait(timeout=10)
        t_end = time.monotonic() + 30  # processes exit on their parent watch (about 1 s when idle)
        while any(_alive(p) for p in children) and time.monotonic() < t_end:
            time.sleep(0.1)
        orphans = [p for p in children if _alive(p)]
        assert not orphans, f"worker processes of the killed service still run: {orphans}"

        con = sqlite3.connect(tmp_path / "jobs.sqlite")
        status, progress, attempt = con.execute("SELECT status, progress, attempt FROM jobs WHERE id = ?", (j["id"],)).fetchone()
        con.close()
        assert (status, attempt) == ("running", 1) and 0 < progress < 1  # the row as the kill left it

        svc = _start(tmp_path, port)
        t_end = time.monotonic() + 600  # hang guard
        while True:
            j2 = httpx.get(url, timeout=5).json()
            if j2["status"] not in ("queued", "running"):
                break
            assert time.monotonic() < t_end, j2
            time.sleep(0.2)
        assert j2["status"] == "succeeded", j2
        assert j2["attempt"] == 2 and "re-queued" in j2.get("note", "")
        assert not _alive(worker_pid)
        th.join(timeout=60)
        res = ref["res"]
        assert j2["result"]["fmax_mn"] == res.fmax_n / MN  # identical: deterministic re-run from the stored input
        assert j2["result"]["time_of_max_s"] == res.time_of_max_s
        assert j2["result"]["time_history"]["force_mn"] == (res.force_n / MN).tolist()
    finally:
        pids = []
        if svc.poll() is None:
            pids = [p.pid for p in psutil.Process(svc.pid).children(recursive=True)]
        _stop(svc)
        t_end = time.monotonic() + 30  # processes exit on their parent watch (about 1 s when idle)
        while any(_alive(p) for p in pids) and time.monotonic() < t_end:
            time.sleep(0.1)
        th.join(timeout=60)
