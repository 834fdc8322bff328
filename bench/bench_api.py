"""Throughput of the head-on endpoint against GET /healthz on the same server (issue 13).

Starts the service with two uvicorn workers on 127.0.0.1 and runs Debian's ``hey`` (50 clients)
alternately on ``GET /healthz`` and ``POST /api/v1/headon`` (M.V. ARCTIC with its envelopes),
``--rounds`` times each, interleaved so both see the same machine load. Reports requests/s of
each, their ratio (the target of issue 13: headon >= 0.5 x healthz), and the single-request p50
(sequential requests, one client). Ratios, not absolute figures, are the result: the machine is
shared.

Run:  apt-get install -y hey && .venv/bin/python bench/bench_api.py [--seconds 10] [--rounds 3]
"""

from __future__ import annotations

import argparse
import http.client
import json
import os
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from load_test import free_port, parse_hey  # noqa: E402


def single_p50_ms(port: int, method: str, path: str, body: bytes | None, n: int) -> float:
    import socket

    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
    conn.connect()
    conn.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)  # no 40 ms delayed-ACK stalls
    times = []
    headers = {"Content-Type": "application/json"} if body else {}
    for _ in range(n):
        t0 = time.perf_counter()
        conn.request(method, path, body=body, headers=headers)
        r = conn.getresponse()
        r.read()
        times.append(time.perf_counter() - t0)
        assert r.status == 200, r.status
    conn.close()
    return statistics.median(times) * 1e3


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=int, default=10)
    ap.add_argument("--clients", type=int, default=50)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--single", type=int, default=200, help="sequential requests for the single-request p50")
    args = ap.parse_args()
    hey = shutil.which("hey")
    if not hey:
        print("hey is not installed: apt-get install -y hey", file=sys.stderr)
        return 2
    from app.schemas.headon import ARCTIC_EXAMPLE

    port = free_port()
    tmp = tempfile.mkdtemp(prefix="fmax-bench-api-")
    env = dict(os.environ, FMAX_DATA_DIR=tmp, FMAX_LOG_LEVEL="WARNING", PYTHONPATH=str(ROOT))
    server = subprocess.Popen(
        [sys.executable, "-m", "uvicorn", "app.main:app", "--host", "127.0.0.1", "--port", str(port), "--workers", "2",
         "--no-access-log", "--log-level", "warning"], cwd=ROOT, env=env, start_new_session=True)
    base = f"http://127.0.0.1:{port}"
    try:
        for _ in range(300):
            try:
                urllib.request.urlopen(base + "/healthz", timeout=1)
                break
            except OSError:
                time.sleep(0.1)
        else:
            raise RuntimeError("the service did not start")
        body_path = Path(tmp) / "case.json"
        body = json.dumps(ARCTIC_EXAMPLE).encode()
        body_path.write_bytes(body)
        for _ in range(20):  # warm both workers
            urllib.request.urlopen(urllib.request.Request(base + "/api/v1/headon", data=body,
                                                          headers={"Content-Type": "application/json"}), timeout=30).read()
        targets = {
            "GET /healthz": [hey, "-z", f"{args.seconds}s", "-c", str(args.clients), base + "/healthz"],
            "POST /api/v1/headon": [hey, "-z", f"{args.seconds}s", "-c", str(args.clients), "-m", "POST",
                                    "-T", "application/json", "-D", str(body_path), base + "/api/v1/headon"],
        }
        runs: dict[str, list[dict]] = {k: [] for k in targets}
        for _ in range(args.rounds):
            for name, cmd in targets.items():
                out = subprocess.run(cmd, capture_output=True, text=True, timeout=args.seconds + 60).stdout
                runs[name].append(parse_hey(out))
        p50 = {"GET /healthz": single_p50_ms(port, "GET", "/healthz", None, args.single),
               "POST /api/v1/headon": single_p50_ms(port, "POST", "/api/v1/headon", body, args.single)}
        # a cache miss every time: a distinct case per request (speed_kn varies)
        miss = []
        for i in range(args.single // 4):
            b = json.dumps({**ARCTIC_EXAMPLE, "speed_kn": 2.0 + i * 1e-3}).encode()
            miss.append(single_p50_ms(port, "POST", "/api/v1/headon", b, 1))
        p50_miss = statistics.median(miss)
        print(f"{args.clients} clients, {args.rounds} interleaved rounds x {args.seconds} s per target, "
              f"2 uvicorn workers on 127.0.0.1 (load average {os.getloadavg()[0]:.1f} at the end)")
        rps = {}
        for name, rs in runs.items():
            rps[name] = statistics.median(r["requests_per_s"] for r in rs)
            errors = sum(r["errors"] for r in rs)
            print(f"{name:22s} {rps[name]:8.1f} req/s (median of {[round(r['requests_per_s'], 1) for r in rs]})  "
                  f"p50 under load {statistics.median(r['p50_ms'] for r in rs):7.1f} ms  single-request p50 "
                  f"{p50[name]:6.2f} ms  errors {errors}")
        print(f"POST /api/v1/headon, a new case every request (no cache hit): single-request p50 {p50_miss:6.2f} ms")
        ratio = rps["POST /api/v1/headon"] / rps["GET /healthz"]
        print(f"headon / healthz throughput ratio: {ratio:.3f} (target >= 0.5)")
        return 0 if all(r["errors"] == 0 for rs in runs.values() for r in rs) else 1
    finally:
        os.killpg(server.pid, signal.SIGTERM)
        try:
            server.wait(timeout=10)
        except subprocess.TimeoutExpired:
            os.killpg(server.pid, signal.SIGKILL)
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
