"""The worker side: ``run_chunk(spec, channel)``, one top-level picklable function for both backends.

It runs in a ProcessPoolExecutor worker (default) or in a Dask worker thread, on this host or on
another one. It never touches the job database (this module imports neither ``app.jobs.store``
nor ``sqlite3``): the service is the only writer of its SQLite file. A chunk gets everything it
needs in ``spec`` (kind, canonical input JSON of the chunk, wall time) and

* returns its outcome through its future: ``{"outcome": "succeeded", "result": ...}``,
  ``{"outcome": "failed", "error": ...}`` or ``{"outcome": "stopped", ...}``;
* reports progress through ``channel.report(msg)`` (a multiprocessing queue for the process pool,
  Dask worker events for a cluster), which the service drains and records;
* learns that it must stop from ``channel.stopped()`` (a shared-memory flag for the pool, a
  ``distributed.Event`` for a cluster), which the service sets on DELETE, on the wall-time limit,
  or when the attempt is superseded.

A monitor thread polls the stop flag every ``POLL_S`` and reports progress every ``REPORT_S``;
``should_cancel()`` only reads a flag, so the simulation may call it as often as it likes and
stops at its next check (every 100 steps, or at a chunk boundary).

Process-pool workers additionally run ``watch_parent`` (in the pool initializer), which ends the
whole process with ``os._exit`` a moment after the service is gone, idle or busy: no orphans.
"""

from __future__ import annotations

import json
import math
import os
import socket
import threading
import time
import traceback

POLL_S = 0.2  # stop-flag poll interval (cancellation frees a worker within about this)
REPORT_S = 0.5  # progress report interval
HEARTBEAT_S = REPORT_S  # kept for importers of the old name

# ------------------------------------------------------------------ channels


_POOL: dict = {}


def init_pool_worker(parent_pid: int, queue, stops) -> None:
    """Process-pool initializer: keep the progress queue and the stop flags, watch the service."""
    _POOL.update(queue=queue, stops=stops)
    watch_parent(parent_pid)


class PoolChannel:
    """Progress and stop flag of one run on the local process pool (slot in a shared array)."""

    def __init__(self, slot: int):
        self.slot = slot

    def open(self) -> None:
        pass

    def report(self, msg: dict) -> None:
        q = _POOL.get("queue")
        if q is not None:
            q.put(msg)

    def stopped(self) -> bool:
        stops = _POOL.get("stops")
        return stops is not None and stops[self.slot] != 0


class DaskChannel:
    """Progress as Dask worker events on ``topic``; stop flag: the ``distributed.Event`` ``stop_name``."""

    def __init__(self, topic: str, stop_name: str):
        self.topic, self.stop_name = topic, stop_name
        self._worker = self._event = None

    def __getstate__(self):
        return {"topic": self.topic, "stop_name": self.stop_name}

    def __setstate__(self, state):
        self.__init__(state["topic"], state["stop_name"])

    def open(self) -> None:  # in the task thread
        from distributed import Event, get_client, get_worker

        self._worker = get_worker()
        self._event = Event(self.stop_name, client=get_client())

    def report(self, msg: dict) -> None:
        self._worker.log_event(self.topic, msg)

    def stopped(self) -> bool:
        return bool(self._event.is_set())


class LocalChannel:
    """In-process channel (bench, tests): records reports, a settable stop flag."""

    def __init__(self):
        self.reports: list[dict] = []
        self.stop = threading.Event()

    def open(self) -> None:
        pass

    def report(self, msg: dict) -> None:
        self.reports.append(msg)

    def stopped(self) -> bool:
        return self.stop.is_set()


# ------------------------------------------------------------------ helpers


def watch_parent(parent_pid: int, interval_s: float = 0.25) -> None:
    """Exit this worker process as soon as the service process is gone."""

    def loop():
        while True:
            if os.getppid() != parent_pid:
                os._exit(3)
            time.sleep(interval_s)

    threading.Thread(target=loop, name="fmax-watch-parent", daemon=True).start()


def warm_up() -> int:
    """Import the kinds and the numerical core in a fresh worker (pre-spawned pools start fast)."""
    from app.jobs import kinds  # noqa: F401
    import core.shoulder  # noqa: F401

    return os.getpid()


def jsonable(x):
    """numpy scalars/arrays, pydantic models -> JSON types; non-finite floats -> None."""
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if isinstance(x, bool) or x is None or isinstance(x, str):
        return x
    if isinstance(x, int):
        return int(x)
    if isinstance(x, float):
        return float(x) if math.isfinite(x) else None
    if hasattr(x, "model_dump"):
        return jsonable(x.model_dump(mode="json"))
    if hasattr(x, "tolist"):
        return jsonable(x.tolist())
    if hasattr(x, "item"):
        return jsonable(x.item())
    return str(x)


def worker_name() -> str:
    name = f"{socket.gethostname()}:{os.getpid()}"
    try:
        from distributed import get_worker

        name += f" dask:{get_worker().address}"
    except Exception:  # not in a Dask worker
        pass
    return name


class _Monitor:
    """Reports progress and polls the stop flag of one chunk (a daemon thread)."""

    def __init__(self, channel, spec: dict, worker: str):
        self.channel, self.worker = channel, worker
        self.head = {"job": spec["job_id"], "attempt": spec["attempt"], "chunk": spec.get("chunk", 0)}
        self.wall_time_s = spec.get("wall_time_s")
        self.t0 = time.monotonic()
        self.value = 0.0
        self._sent = -1.0
        self.stop_reason: str | None = None
        self._done = threading.Event()
        self._thread = threading.Thread(target=self._loop, name=f"fmax-mon-{spec['job_id'][:8]}", daemon=True)

    def start(self):
        self._send()
        self._thread.start()
        return self

    def close(self):
        self._done.set()
        self._thread.join(timeout=5)

    def progress(self, fraction: float) -> None:
        self.value = max(self.value, min(1.0, max(0.0, float(fraction))))

    def should_cancel(self) -> bool:
        if self.stop_reason is None and self.wall_time_s is not None and time.monotonic() - self.t0 > self.wall_time_s:
            self.stop_reason = "wall"
        return self.stop_reason is not None

    def _send(self):
        try:
            self.channel.report({**self.head, "progress": self.value, "by": self.worker})
            self._sent = self.value
        except Exception:  # a lost channel: keep computing, the result still goes back via the future
            pass

    def _loop(self):
        last = time.monotonic()
        while not self._done.wait(POLL_S):
            try:
                if self.channel.stopped():
                    self.stop_reason = self.stop_reason or "stopped by the service"
            except Exception:
                pass
            if self.stop_reason is not None:
                return
            if time.monotonic() - last >= REPORT_S and self.value != self._sent:
                self._send()
                last = time.monotonic()


def run_chunk(spec: dict, channel) -> dict:
    """Run one chunk of one attempt of a job; the outcome (and result) is the return value."""
    from app.jobs.registry import get_kind
    from core.shoulder import SimulationCancelled

    channel.open()
    worker = worker_name()
    mon = _Monitor(channel, spec, worker).start()
    out = {"job_id": spec["job_id"], "attempt": spec["attempt"], "chunk": spec.get("chunk", 0), "worker": worker}
    wall = spec.get("wall_time_s")
    try:
        kind = get_kind(spec["kind"])
        if kind is None:
            raise LookupError(f"unknown job kind {spec['kind']!r}")
        req = kind.request_model.model_validate(json.loads(spec["input"]))
        result = jsonable(kind.run_fn(req, mon.progress, mon.should_cancel))
        if mon.stop_reason is None:
            return {**out, "outcome": "succeeded", "result": result}
        raise SimulationCancelled()
    except SimulationCancelled:
        if mon.stop_reason == "wall":
            return {**out, "outcome": "failed", "error": f"wall-time limit exceeded: the job ran longer than {wall:g} s "
                                                         "(FMAX_JOB_WALL_TIME_S)"}
        return {**out, "outcome": "stopped", "reason": mon.stop_reason}
    except Exception as e:  # noqa: BLE001 - every failure of a run is the job's error, not a crash
        field = getattr(e, "field", None)
        reason = getattr(e, "reason", None) or str(e)
        msg = f"input.{field}: {reason}" if field else f"{type(e).__name__}: {reason}"
        if mon.stop_reason == "wall":
            msg = f"wall-time limit exceeded: the job ran longer than {wall:g} s"
        if not field:
            traceback.print_exc()
        return {**out, "outcome": "failed", "error": msg}
    finally:
        mon.close()
