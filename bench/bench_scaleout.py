"""Scale-out benchmark (issue 17): a 1000-run shoulder batch through the job service, on the local
process pool and on a 2-worker Dask cluster on this machine; and the scheduling overhead per chunk.

    PYTHONPATH=. python bench/bench_scaleout.py [--runs 1000] [--duration 2.0] [--chunk 100]

The cluster is a ``dask scheduler`` and two ``dask worker --nthreads 1`` subprocesses on 127.0.0.1
(free ports). Both backends run the same chunks (FMAX_JOB_CHUNK_CASES) and the results are checked
identical. The overhead per chunk is measured with near-empty chunks (one RK4 step each): the
job's wall time divided by the number of chunks, times the number of workers.
"""

from __future__ import annotations

import argparse
import os
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def run_job(settings, kind: str, inp: dict) -> tuple[float, dict]:
    from app.convert import canonical_json
    from app.jobs.registry import get_kind
    from app.jobs.service import JobService

    svc = JobService(settings).start()
    try:
        req = get_kind(kind).request_model.model_validate(inp)
        time.sleep(3.0 if settings.dask_scheduler is None else 0.5)  # let the pool's workers spawn (not timed)
        t0 = time.perf_counter()
        job = svc.submit(kind, canonical_json(req), "bench")
        while True:
            j = svc.store.get(job.id)
            if j.terminal:
                break
            time.sleep(0.02)
        dt = time.perf_counter() - t0
        assert j.status == "succeeded", (j.status, j.error)
        return dt, j.result
    finally:
        svc.stop()


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--duration", type=float, default=2.0, help="simulated seconds per run (dt 0.005 s)")
    ap.add_argument("--chunk", type=int, default=100, help="cases per chunk")
    ap.add_argument("--overhead-chunks", type=int, default=100)
    a = ap.parse_args()

    from app.schemas.shoulder import SHOULDER_EXAMPLE
    from app.settings import Settings

    def batch(n, duration):
        return {"cases": [{**SHOULDER_EXAMPLE, "speed_m_s": 3.0 + 3.0 * k / max(1, n - 1),
                           "simulation": {"dt_s": 0.005, "duration_s": duration}} for k in range(n)]}

    big, tiny = batch(a.runs, a.duration), batch(a.overhead_chunks, 0.005)
    tmp = Path(tempfile.mkdtemp(prefix="fmax-bench-"))
    res = {}
    common = dict(workers=2, job_wall_time_s=3600, max_queued_jobs=10)

    s = Settings(data_dir=tmp / "pool", job_chunk_cases=a.chunk, **common)
    res["pool"], pool_result = run_job(s, "shoulder_batch", big)
    s = Settings(data_dir=tmp / "pool-o", job_chunk_cases=1, **common)
    res["pool_o"], _ = run_job(s, "shoulder_batch", tiny)

    port = free_port()
    addr = f"tcp://127.0.0.1:{port}"
    env = {k: v for k, v in os.environ.items() if not k.startswith("FMAX_")} | {"PYTHONPATH": str(ROOT)}
    procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                               "--port", str(port), "--no-dashboard"], cwd=tmp, env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        for i in range(2):
            procs.append(subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", addr, "--nthreads", "1",
                                           "--no-dashboard", "--local-directory", str(tmp / f"w{i}")], cwd=tmp, env=env,
                                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        from distributed import Client

        with Client(addr, timeout=60, set_as_default=False) as c:
            c.wait_for_workers(2, timeout=120)
            c.run(lambda: __import__("app.jobs.kinds") and __import__("core.shoulder"))  # warm imports (not timed)
        s = Settings(data_dir=tmp / "dask", dask_scheduler=addr, job_chunk_cases=a.chunk, **common)
        res["dask"], dask_result = run_job(s, "shoulder_batch", big)
        s = Settings(data_dir=tmp / "dask-o", dask_scheduler=addr, job_chunk_cases=1, **common)
        res["dask_o"], _ = run_job(s, "shoulder_batch", tiny)
    finally:
        for p in procs[::-1]:
            p.kill()
            p.wait()

    same = pool_result["fmax_mn"] == dask_result["fmax_mn"] and pool_result["cases"] == dask_result["cases"]
    n_chunks = -(-a.runs // a.chunk)
    print(f"[scaleout] {a.runs}-run shoulder batch ({a.duration:g} s simulated each, {n_chunks} chunks of {a.chunk}), "
          f"2 workers, {os.cpu_count()} CPUs")
    print(f"[scaleout] local process pool : {res['pool']:7.2f} s  {a.runs / res['pool']:8.1f} runs/s")
    print(f"[scaleout] Dask cluster (2 w) : {res['dask']:7.2f} s  {a.runs / res['dask']:8.1f} runs/s")
    print(f"[scaleout] results identical  : {same}")
    print(f"[scaleout] scheduling overhead per chunk ({a.overhead_chunks} one-step chunks, x2 workers): "
          f"pool {2e3 * res['pool_o'] / a.overhead_chunks:.1f} ms, dask {2e3 * res['dask_o'] / a.overhead_chunks:.1f} ms")


if __name__ == "__main__":
    main()
