"""Jobs on a real Dask cluster (issue 17): a ``dask scheduler`` and two ``dask worker`` processes
started from the CLI entry points, in a temporary working directory, with an environment that
names neither the service nor its data directory. The workers get everything through their tasks;
an audit hook (``dask_guard.py`` preload) records any sqlite3 connection, import of the job store
or open of a file in the service's data directory, and there must be none.

Order matters (one cluster for the module, to keep the machine's CPUs free): cancel, service
restart while the cluster computes, then a worker killed with SIGKILL mid-job, then the
scheduler going away and coming back.
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import httpx
import pytest
from fastapi.testclient import TestClient

from app.schemas.shoulder import SHOULDER_EXAMPLE
from app.settings import get_settings

distributed = pytest.importorskip("distributed")
pytestmark = pytest.mark.e2e

ROOT = Path(__file__).resolve().parents[2]
GUARD = Path(__file__).with_name("dask_guard.py")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def shoulder(duration_s: float, **over) -> dict:
    return {**SHOULDER_EXAMPLE, "simulation": {"dt_s": 0.005, "duration_s": duration_s}, **over}


def until(pred, timeout=90.0, what="condition", interval=0.1):
    t_end = time.monotonic() + timeout
    while True:
        v = pred()
        if v:
            return v
        assert time.monotonic() < t_end, f"timed out waiting for {what}"
        time.sleep(interval)


class Cluster:
    """Scheduler + workers as subprocesses (CLI entry points), workers in their own directory."""

    def __init__(self, tmp: Path, forbidden: Path):
        self.tmp, self.forbidden = tmp, forbidden
        self.port = _free_port()
        self.address = f"tcp://127.0.0.1:{self.port}"
        self.scheduler: subprocess.Popen | None = None
        self.workers: list[subprocess.Popen] = []
        self.env = {k: v for k, v in os.environ.items() if not k.startswith("FMAX_")}
        # the package "installed" for the workers: the source tree on PYTHONPATH, nothing else
        self.env.update(PYTHONPATH=str(ROOT), FMAX_TEST_FORBIDDEN_DIR=str(forbidden))

    def start_scheduler(self):
        self.scheduler = subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", str(self.port),
             "--no-dashboard"], cwd=self.tmp, env=self.env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)

    def start_worker(self, name: str):
        wdir = self.tmp / f"worker-{name}"
        wdir.mkdir(exist_ok=True)
        self.workers.append(subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_worker", self.address, "--nthreads", "1", "--no-nanny",
             "--no-dashboard", "--name", name, "--preload", str(GUARD), "--local-directory", str(wdir)],
            cwd=wdir, env=self.env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))

    def client(self):
        return distributed.Client(self.address, timeout=60, set_as_default=False)

    def wait_workers(self, n: int):
        with self.client() as c:
            c.wait_for_workers(n, timeout=120)

    def stop(self):
        for p in [*self.workers, self.scheduler]:
            if p is not None and p.poll() is None:
                p.kill()
                p.wait(timeout=10)


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("cluster")
    data = tmp_path_factory.mktemp("service-data")
    cl = Cluster(tmp, data)
    cl.data = data
    cl.start_scheduler()
    cl.start_worker("a")
    cl.start_worker("b")
    try:
        cl.wait_workers(2)
        yield cl
    finally:
        cl.stop()


@contextmanager
def service(monkeypatch, data: Path, **env):
    monkeypatch.setenv("FMAX_DATA_DIR", str(data))
    monkeypatch.delenv("FMAX_DASK_SCHEDULER", raising=False)
    for k, v in env.items():
        monkeypatch.setenv(f"FMAX_{k.upper()}", str(v))
    get_settings.cache_clear()
    from app.main import create_app

    try:
        with TestClient(create_app()) as c:
            yield c
    finally:
        get_settings.cache_clear()


def done(j):
    return j["status"] not in ("queued", "running")


def no_store_access(cl: Cluster):
    with cl.client() as c:
        seen = c.run(lambda dask_worker: list(getattr(dask_worker, "fmax_violations", ["guard not loaded"])))
        mods = c.run(lambda: [m for m in ("app.jobs.store", "app.jobs.service") if m in sys.modules])
    assert seen and all(v == [] for v in seen.values()), seen
    assert all(v == [] for v in mods.values()), mods


def strip(result):
    """A result without its provenance time stamp (computed_at differs between two runs)."""
    r = json.loads(json.dumps(result))
    r.get("provenance", {}).pop("computed_at_utc", None)
    return r


def test_cancel_on_the_cluster_stops_every_chunk_and_frees_the_workers(cluster, monkeypatch):
    with service(monkeypatch, cluster.data / "cancel", dask_scheduler=cluster.address, job_chunk_cases=1) as c:
        body = {"kind": "shoulder_batch", "input": {"cases": [shoulder(200.0, speed_m_s=v) for v in (3.0, 4.0, 5.0)]}}
        loc = c.post("/api/v1/jobs", json=body).headers["location"]
        until(lambda: (lambda j: j["status"] == "running" and j["progress"] > 0)(c.get(loc).json()), what="running")
        with cluster.client() as dc:
            until(lambda: sum(dc.run(lambda dask_worker: len(dask_worker.state.executing)).values()) == 2,
                  what="both workers busy")
            assert c.delete(loc).json()["status"] == "cancelled"
            # cooperative stop: both running chunks end, the queued one never starts
            until(lambda: sum(dc.run(lambda dask_worker: len(dask_worker.state.executing)).values()) == 0,
                  timeout=30, what="the workers to be free")
        j = c.get(loc).json()
        assert j["status"] == "cancelled" and j["progress"] < 1
    no_store_access(cluster)


def _start_uvicorn(data: Path, port: int, scheduler: str) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(ROOT), FMAX_DATA_DIR=str(data), FMAX_DASK_SCHEDULER=scheduler)
    proc = subprocess.Popen([sys.executable, "-m", "uvicorn", "app.main:app", "--host", "127.0.0.1", "--port", str(port),
                             "--log-level", "warning"], cwd=ROOT, env=env, stderr=subprocess.DEVNULL)
    until(lambda: proc.poll() is not None or _healthy(port), timeout=60, what="service start")
    assert proc.poll() is None, "service exited"
    return proc


def _healthy(port):
    try:
        return httpx.get(f"http://127.0.0.1:{port}/healthz", timeout=1).status_code == 200
    except httpx.HTTPError:
        return False


def test_service_restart_while_the_cluster_computes_reattaches(cluster, tmp_path):
    """SIGKILL the service mid-run; the restarted one reattaches to the published run: attempt 1, same numbers."""
    from app.convert import canonical_json
    from app.jobs.registry import get_kind
    from app.jobs.tasks import LocalChannel, run_chunk

    inp = shoulder(30.0)
    data = cluster.data / "restart"
    port = _free_port()
    base = f"http://127.0.0.1:{port}"
    svc = _start_uvicorn(data, port, cluster.address)
    try:
        r = httpx.post(f"{base}/api/v1/jobs", json={"kind": "shoulder", "input": inp}, timeout=10)
        assert r.status_code == 202, r.text
        url = base + r.headers["location"]
        j = until(lambda: (lambda j: j if j["status"] == "running" and j["progress"] > 0.05 else None)(
            httpx.get(url, timeout=5).json()), what="running")
        assert " dask:" in j["worker"]
        svc.send_signal(signal.SIGKILL)
        svc.wait(timeout=10)
        svc = _start_uvicorn(data, port, cluster.address)
        j2 = until(lambda: (lambda j: j if done(j) else None)(httpx.get(url, timeout=5).json()), what="the job to end")
    finally:
        if svc.poll() is None:
            svc.send_signal(signal.SIGTERM)
            try:
                svc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                svc.kill()
    assert j2["status"] == "succeeded", j2
    assert j2["attempt"] == 1 and "reattached" in j2.get("note", ""), j2  # not run twice
    assert j2["progress"] == 1.0
    kind = get_kind("shoulder")
    spec = {"job_id": "ref", "attempt": 1, "kind": "shoulder", "wall_time_s": 600,
            "input": canonical_json(kind.request_model.model_validate(inp))}
    ref = run_chunk(spec, LocalChannel())  # the same task function, in this process
    assert strip(j2["result"]) == strip(ref["result"])


def test_sigkilled_worker_mid_job_every_job_succeeds_as_on_the_local_pool(cluster, monkeypatch, tmp_path):
    jobs_in = [
        {"kind": "shoulder", "input": shoulder(16.0)},
        {"kind": "shoulder_batch", "input": {"cases": [shoulder(6.0, speed_m_s=v) for v in (3.0, 4.0, 5.0, 6.0)]}},
    ]
    with service(monkeypatch, cluster.data / "kill", dask_scheduler=cluster.address, job_chunk_cases=2) as c:
        assert c.app.state.jobs.backend.name == "dask"
        locs = [c.post("/api/v1/jobs", json=b).headers["location"] for b in jobs_in]
        seen = {loc: [] for loc in locs}

        def poll():
            out = []
            for loc in locs:
                j = c.get(loc).json()
                seen[loc].append(j["progress"])
                out.append(j)
            return out

        busy = until(lambda: next((j for j in poll() if j["status"] == "running" and j["progress"] > 0.1
                                   and " dask:" in (j.get("worker") or "")), None), what="a job mid-run")
        pid = int(busy["worker"].split(" dask:")[0].rsplit(":", 1)[1])
        victim = next(p for p in cluster.workers if p.pid == pid)
        os.kill(pid, signal.SIGKILL)
        victim.wait(timeout=10)
        final = until(lambda: (lambda js: js if all(done(j) for j in js) else None)(poll()), timeout=180,
                      what="every job to end")
        for j in final:
            assert j["status"] == "succeeded", j
            assert j["attempt"] == 1, j  # Dask re-ran the lost task; the service did not re-queue
        for loc, ps in seen.items():
            assert ps == sorted(ps), f"progress went backwards: {ps}"
        assert final[1]["result"]["n_cases"] == 4
        cluster_results = [strip(j["result"]) for j in final]
    no_store_access(cluster)

    with service(monkeypatch, tmp_path / "pool", workers=1, job_chunk_cases=2) as c:
        assert c.app.state.jobs.backend.name == "process-pool"
        locs = [c.post("/api/v1/jobs", json=b).headers["location"] for b in jobs_in]
        final = [until(lambda loc=loc: (lambda j: j if done(j) else None)(c.get(loc).json()), timeout=120) for loc in locs]
        assert [strip(j["result"]) for j in final] == cluster_results  # identical numbers


def test_scheduler_gone_jobs_wait_queued_and_resume(cluster, monkeypatch):
    with service(monkeypatch, cluster.data / "gone", dask_scheduler=cluster.address) as c:
        loc = c.post("/api/v1/jobs", json={"kind": "shoulder", "input": shoulder(60.0)}).headers["location"]
        until(lambda: c.get(loc).json()["status"] == "running", what="running")
        cluster.scheduler.kill()
        cluster.scheduler.wait(timeout=10)
        j = until(lambda: (lambda j: j if j["status"] == "queued" else None)(c.get(loc).json()), timeout=60,
                  what="the job to fall back to queued")
        assert "scheduler" in j["note"] and "unreachable" in j["note"], j
        for w in cluster.workers:  # workers without a nanny stop with their scheduler, or are stopped here
            if w.poll() is None:
                w.kill()
                w.wait(timeout=10)
        cluster.workers.clear()
        cluster.start_scheduler()
        cluster.start_worker("c")
        cluster.wait_workers(1)
        j = until(lambda: (lambda j: j if j["status"] == "running" else None)(c.get(loc).json()), timeout=120,
                  what="the job to resume")
        assert j["attempt"] == 2
        assert c.delete(loc).json()["status"] == "cancelled"
