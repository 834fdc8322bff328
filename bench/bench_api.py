"""Throughput of the head-on endpoint against GET /healthz on the same server (issue 13).

Starts the service with two uvicorn workers on 127.0.0.1 (``fmax serve``, app/serve.py) and, as the
baseline of the same run, plain ``uvicorn --workers 2`` (whose listener leaves Nagle on), and runs Debian's ``hey`` (50 clients)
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

from load_test import children, free_port, parse_hey  # noqa: E402


def single_p50_ms(port: int, method: str, path: str, body: bytes | list[bytes] | None, n: int) -> float:
    """Median latency of ``n`` sequential requests on one kept-alive connection (``body``: one body, or
    one per request)."""
    import socket

    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
    conn.connect()
    conn.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)  # no 40 ms delayed-ACK stalls
    times = []
    headers = {"Content-Type": "application/json"} if body else {}
    for i in range(n):
        t0 = time.perf_counter()
        conn.request(method, path, body=body[i] if isinstance(body, list) else body, headers=headers)
        r = conn.getresponse()
        r.read()
        times.append(time.perf_counter() - t0)
        assert r.status == 200, r.status
    conn.close()
    return statistics.median(times) * 1e3


def tree_cpu_s(pid: int) -> float:
    """User + system CPU seconds of a server's worker processes (the supervisor's children)."""
    total = 0.0
    for child in children(pid):
        try:
            fields = Path(f"/proc/{child}/stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        total += (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    return total


def cpu_ms_per_request(server_pid: int, port: int, method: str, path: str, bodies: list[bytes | None]) -> float:
    """Server CPU per request [ms] over sequential requests (one per body): independent of how busy
    the machine is, unlike req/s."""
    t0 = tree_cpu_s(server_pid)
    single_p50_ms(port, method, path, bodies, len(bodies))
    return (tree_cpu_s(server_pid) - t0) / len(bodies) * 1e3


def start_server(cmd: list[str], env: dict) -> subprocess.Popen:
    return subprocess.Popen(cmd, cwd=ROOT, env=env, start_new_session=True)


def wait_up(base: str) -> None:
    for _ in range(600):
        try:
            urllib.request.urlopen(base + "/healthz", timeout=1)
            return
        except OSError:
            time.sleep(0.1)
    raise RuntimeError("the service did not start")


def stop_server(server: subprocess.Popen) -> None:
    os.killpg(server.pid, signal.SIGTERM)
    try:
        server.wait(timeout=10)
    except subprocess.TimeoutExpired:
        os.killpg(server.pid, signal.SIGKILL)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=int, default=10)
    ap.add_argument("--clients", type=int, default=50)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--single", type=int, default=200, help="sequential requests for the single-request p50")
    ap.add_argument("--no-baseline", action="store_true", help="skip the plain `uvicorn --workers 2` baseline server")
    args = ap.parse_args()
    hey = shutil.which("hey")
    if not hey:
        print("hey is not installed: apt-get install -y hey", file=sys.stderr)
        return 2
    from app.schemas.headon import ARCTIC_EXAMPLE

    tmp = tempfile.mkdtemp(prefix="fmax-bench-api-")
    env = dict(os.environ, FMAX_DATA_DIR=tmp, FMAX_LOG_LEVEL="WARNING", PYTHONPATH=str(ROOT))
    common = ["--workers", "2", "--no-access-log", "--log-level", "warning"]
    servers = {"fmax serve": [sys.executable, "-m", "app.serve"]}
    if not args.no_baseline:  # the baseline: plain uvicorn, whose multi-worker listener leaves Nagle on (app/serve.py)
        servers["uvicorn (baseline)"] = [sys.executable, "-m", "uvicorn", "app.main:app"]
    ports = {name: free_port() for name in servers}
    procs = {name: start_server([*cmd, "--host", "127.0.0.1", "--port", str(ports[name]), *common], env)
             for name, cmd in servers.items()}
    body_path = Path(tmp) / "case.json"
    body = json.dumps(ARCTIC_EXAMPLE).encode()
    body_path.write_bytes(body)
    try:
        for name, port in ports.items():
            base = f"http://127.0.0.1:{port}"
            wait_up(base)
            for _ in range(20):  # warm both workers
                urllib.request.urlopen(urllib.request.Request(base + "/api/v1/headon", data=body,
                                                              headers={"Content-Type": "application/json"}), timeout=30).read()
        targets = {}
        for name, port in ports.items():
            base = f"http://127.0.0.1:{port}"
            targets[(name, "GET /healthz")] = [hey, "-z", f"{args.seconds}s", "-c", str(args.clients), base + "/healthz"]
            targets[(name, "POST /api/v1/headon")] = [
                hey, "-z", f"{args.seconds}s", "-c", str(args.clients), "-m", "POST", "-T", "application/json",
                "-D", str(body_path), base + "/api/v1/headon"]
        runs: dict[tuple, list[dict]] = {k: [] for k in targets}
        for _ in range(args.rounds):  # interleaved: every target sees the same machine load
            for key, cmd in targets.items():
                out = subprocess.run(cmd, capture_output=True, text=True, timeout=args.seconds + 60).stdout
                runs[key].append(parse_hey(out))
        p50 = {}
        for name, port in ports.items():
            p50[(name, "GET /healthz")] = single_p50_ms(port, "GET", "/healthz", None, args.single)
            p50[(name, "POST /api/v1/headon")] = single_p50_ms(port, "POST", "/api/v1/headon", body, args.single)
        # a cache miss every time: a distinct case per request (speed_kn varies), on a kept-alive connection
        miss_port = ports["fmax serve"]
        miss_bodies = [json.dumps({**ARCTIC_EXAMPLE, "speed_kn": 2.0 + i * 1e-3}).encode() for i in range(args.single // 2)]
        p50_miss = single_p50_ms(miss_port, "POST", "/api/v1/headon", miss_bodies, len(miss_bodies))
        pid = procs["fmax serve"].pid
        cpu = {"GET /healthz": cpu_ms_per_request(pid, miss_port, "GET", "/healthz", [None] * 1000),
               "POST /api/v1/headon (cache hit)": cpu_ms_per_request(pid, miss_port, "POST", "/api/v1/headon", [body] * 1000),
               "POST /api/v1/headon (new case)": cpu_ms_per_request(
                   pid, miss_port, "POST", "/api/v1/headon",
                   [json.dumps({**ARCTIC_EXAMPLE, "speed_kn": 11.0 + i * 1e-3}).encode() for i in range(200)])}
        print(f"{args.clients} clients, {args.rounds} interleaved rounds x {args.seconds} s per target, "
              f"2 uvicorn workers per server on 127.0.0.1 (load average {os.getloadavg()[0]:.1f} at the end)")
        rps = {}
        for key, rs in runs.items():
            rps[key] = statistics.median(r["requests_per_s"] for r in rs)
            errors = sum(r["errors"] for r in rs)
            print(f"{key[0]:20s} {key[1]:22s} {rps[key]:8.1f} req/s (median of {[round(r['requests_per_s'], 1) for r in rs]})  "
                  f"p50 under load {statistics.median(r['p50_ms'] for r in rs):7.1f} ms  single-request p50 "
                  f"{p50[key]:6.2f} ms  errors {errors}")
        print(f"fmax serve           POST /api/v1/headon, a new case every request (no cache hit): "
              f"single-request p50 {p50_miss:6.2f} ms")
        for name in ports:
            ratio = rps[(name, "POST /api/v1/headon")] / rps[(name, "GET /healthz")]
            print(f"{name:20s} headon / healthz throughput ratio: {ratio:.3f} (target >= 0.5)")
        for name, ms in cpu.items():
            print(f"fmax serve           server CPU per request {name:32s} {ms:7.3f} ms  "
                  f"(healthz / this: {cpu['GET /healthz'] / ms:.3f})")
        if "uvicorn (baseline)" in ports:
            for target in ("GET /healthz", "POST /api/v1/headon"):
                print(f"{target:22s} fmax serve / uvicorn baseline: {rps[('fmax serve', target)] / rps[('uvicorn (baseline)', target)]:.2f}x "
                      "req/s")
        return 0 if all(r["errors"] == 0 for rs in runs.values() for r in rs) else 1
    finally:
        for proc in procs.values():
            stop_server(proc)
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
