"""Load test (issue 9): the service with two uvicorn workers on 127.0.0.1, 50 concurrent clients for
30 s on POST /api/v1/headon and on the report page, with Debian's ``hey``. Bounded and self-stopping.

Run:  apt-get install -y hey && .venv/bin/python bench/load_test.py [--seconds 30] [--clients 50]
Prints requests/s, p50, p99, error count per target and the peak RSS of each worker.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def rss_mb(pid: int) -> float:
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return 0.0


def children(pid: int) -> list[int]:
    out = subprocess.run(["ps", "-o", "pid=", "--ppid", str(pid)], capture_output=True, text=True).stdout
    return [int(p) for p in out.split()]


def parse_hey(text: str) -> dict:
    def grab(pattern):
        m = re.search(pattern, text)
        return float(m.group(1)) if m else float("nan")

    codes = dict((int(c), int(n)) for c, n in re.findall(r"\[(\d{3})\]\s+(\d+) responses", text))
    return {
        "requests_per_s": grab(r"Requests/sec:\s+([\d.]+)"),
        "p50_ms": grab(r"50%+ in ([\d.]+) secs") * 1e3,
        "p99_ms": grab(r"99%+ in ([\d.]+) secs") * 1e3,
        "status_codes": codes,
        "errors": sum(n for c, n in codes.items() if c >= 400) + len(re.findall(r"Error distribution", text)),
    }


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=int, default=30)
    ap.add_argument("--clients", type=int, default=50)
    args = ap.parse_args()
    hey = shutil.which("hey")
    if not hey:
        print("hey is not installed: apt-get install -y hey", file=sys.stderr)
        return 2
    from app.schemas.headon import ARCTIC_EXAMPLE, HeadOnRequest
    from app.web.forms import form_values, share_query

    port = free_port()
    tmp = tempfile.mkdtemp(prefix="fmax-load-")
    env = dict(os.environ, FMAX_DATA_DIR=tmp, FMAX_LOG_LEVEL="WARNING")
    server = subprocess.Popen(
        [sys.executable, "-m", "app.serve", "--host", "127.0.0.1", "--port", str(port), "--workers", "2",
         "--no-access-log", "--log-level", "warning"],
        cwd=ROOT, env=env, start_new_session=True)
    base = f"http://127.0.0.1:{port}"
    try:
        for _ in range(200):
            try:
                urllib.request.urlopen(base + "/healthz", timeout=1)
                break
            except OSError:
                time.sleep(0.1)
        else:
            raise RuntimeError("the service did not start")
        body = Path(tmp) / "case.json"
        body.write_text(json.dumps(ARCTIC_EXAMPLE))
        report_url = f"{base}/report?{share_query(form_values(HeadOnRequest.model_validate(ARCTIC_EXAMPLE)))}"
        urllib.request.urlopen(report_url, timeout=10).read()
        peak = {}
        stop = threading.Event()

        def sample():
            while not stop.is_set():
                for pid in children(server.pid):
                    peak[pid] = max(peak.get(pid, 0.0), rss_mb(pid))
                time.sleep(0.2)

        threading.Thread(target=sample, daemon=True).start()
        results = {}
        for name, cmd in (
            ("POST /api/v1/headon", [hey, "-z", f"{args.seconds}s", "-c", str(args.clients), "-m", "POST",
                                     "-T", "application/json", "-D", str(body), base + "/api/v1/headon"]),
            ("GET /report", [hey, "-z", f"{args.seconds}s", "-c", str(args.clients), report_url]),
        ):
            out = subprocess.run(cmd, capture_output=True, text=True, timeout=args.seconds + 60).stdout
            results[name] = parse_hey(out)
        stop.set()
        print(f"{args.clients} clients x {args.seconds} s per target, 2 uvicorn workers on 127.0.0.1")
        for name, r in results.items():
            print(f"{name:22s} {r['requests_per_s']:8.1f} req/s  p50 {r['p50_ms']:7.1f} ms  p99 {r['p99_ms']:7.1f} ms  "
                  f"errors {r['errors']}  codes {r['status_codes']}")
        print("peak RSS per worker [MB]: " + ", ".join(f"{v:.0f}" for v in peak.values()))
        ok = all(r["errors"] == 0 for r in results.values())
        return 0 if ok else 1
    finally:
        os.killpg(server.pid, signal.SIGTERM)
        try:
            server.wait(timeout=10)
        except subprocess.TimeoutExpired:
            os.killpg(server.pid, signal.SIGKILL)
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
