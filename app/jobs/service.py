"""The job service: the store, the execution backend(s) and the dispatcher thread.

The service is the only writer of its SQLite database. Workers get a chunk's input in the task
spec, return the outcome through their future and report progress through the backend's channel
(``app.jobs.executor``); the dispatcher records all of it.

The dispatcher (one daemon thread, started in the FastAPI lifespan) loops every POLL_S, or at
once when a job is submitted or a future finishes:

1. drains the progress channel(s): a run's progress is the weighted sum of its chunks' progress
   (each chunk's the maximum it reported, so the record never goes backwards, also when Dask
   re-runs a chunk of a killed worker); writes progress + heartbeat of every run in flight;
2. if the Dask scheduler went away: re-queues the runs on it, with a status note; nothing new is
   submitted to it until it answers again (or to the local pool with FMAX_DASK_FALLBACK=local);
3. reaps finished chunk futures: a succeeded run (all its chunks) is merged and recorded; a
   chunk that failed fails the job (the other chunks are stopped); a future that raised (worker
   process killed, pool broken, Dask gave up after its allowed failures) re-queues the job, up to
   MAX_ATTEMPTS, then fails it;
4. stops runs whose row is no longer theirs (DELETE, wall time, re-queued): stop flag + cancel of
   every chunk future; enforces the wall time (``started_at + job_wall_time_s``) as a backstop;
5. re-queues 'running' jobs that are not in flight here and whose heartbeat is older than STALE_S;
6. claims the oldest queued jobs while the backend has free capacity, splits each into its
   chunks (``JobKind.split``) and submits ``run_chunk`` for every chunk.

On start, the rows left 'running' by an earlier service are reattached (Dask: the run's tasks are
published on the scheduler and still there) or re-queued (its input is in SQLite and the run is
deterministic). On stop, pool runs are re-queued; cluster runs are left computing for the next
start to collect.
"""

from __future__ import annotations

import logging
import os
import threading
import time
import uuid
from contextlib import asynccontextmanager
from dataclasses import dataclass, field
from typing import Any

from app.jobs.executor import ProcessPoolBackend, make_backend
from app.jobs.store import JobStore, QueueFull  # noqa: F401  (QueueFull re-exported)
from app.jobs.tasks import REPORT_S

log = logging.getLogger("fmax.jobs")

POLL_S = 0.25
HEARTBEAT_S = REPORT_S  # the service writes progress + heartbeat of its runs this often
STALE_S = 4 * HEARTBEAT_S
MAX_ATTEMPTS = 3


@dataclass
class Run:
    """One attempt of a job in flight: its chunks' futures, weights and progress."""

    job_id: str
    attempt: int
    kind: Any
    req: Any
    backend: Any
    token: Any
    futures: list = field(default_factory=list)
    weights: list = field(default_factory=list)
    progress: list = field(default_factory=list)
    results: dict = field(default_factory=dict)
    worker: str | None = None
    written: float = -1.0

    @property
    def value(self) -> float:
        return float(sum(w * p for w, p in zip(self.weights, self.progress)))

    def pending(self) -> list:
        return [f for i, f in enumerate(self.futures) if i not in self.results and not f.done()]


def chunk_plan(kind, req, chunk_cases: int) -> list[tuple[Any, float]]:
    """[(chunk request, weight)]: the kind's split, or the whole request as one chunk."""
    if kind.split is None:
        return [(req, 1.0)]
    return kind.split(req, chunk_cases) or [(req, 1.0)]


class JobService:
    def __init__(self, settings):
        self.settings = settings
        self.db_path = str(settings.job_db)
        self.store = JobStore(self.db_path)
        self.instance = uuid.uuid4().hex
        self.backend = None  # the primary backend (process pool, or Dask)
        self.fallback = None  # the local pool while the scheduler is away (FMAX_DASK_FALLBACK=local)
        self.inflight: dict[str, Run] = {}
        self.draining: list[Run] = []  # stopped runs whose futures have not ended yet
        self._wake = threading.Event()
        self._stopping = threading.Event()
        self._thread: threading.Thread | None = None
        self._was_available = True
        self.started_at = time.time()

    # ------------------------------------------------------------------ lifecycle

    def start(self) -> "JobService":
        self.backend = make_backend(self.settings)
        self.backend.warm()
        self.store.service_beat(self.instance, os.getpid())
        self._recover()
        self._thread = threading.Thread(target=self._loop, name="fmax-job-dispatcher", daemon=True)
        self._thread.start()
        log.info("job service started: %s, db %s", self.backend.status(), self.db_path)
        return self

    def stop(self) -> None:
        self._stopping.set()
        self._wake.set()
        if self._thread is not None:
            self._thread.join(timeout=10)
        for run in list(self.inflight.values()):
            if run.backend.remote:
                continue  # the cluster keeps computing; the next start reattaches (published futures)
            if run.pending():
                self.store.requeue(run.job_id, run.attempt, "re-queued: the service shut down during the run")
            run.backend.stop(run.token, run.futures)
        for be in {id(b): b for b in (self.backend, self.fallback) if b is not None}.values():
            be.shutdown()

    def wake(self) -> None:
        self._wake.set()

    def _recover(self) -> None:
        """Rows left 'running' by an earlier service: reattach to their cluster run, or re-queue."""
        be = self.backend
        ok = be.available()
        keep = set()
        for job_id, attempt, _started, _beat in self.store.running():
            found = None
            if be.remote and ok:
                try:
                    found = be.reattach(job_id, attempt)
                except Exception:  # noqa: BLE001
                    log.exception("reattaching job %s failed", job_id)
            job = self.store.get(job_id)
            if found is not None and job is not None:
                token, futs = found
                kind, req = self._request(job)
                plan = chunk_plan(kind, req, self.settings.job_chunk_cases)
                if len(plan) == len(futs):
                    run = Run(job_id, attempt, kind, req, be, token, futs, [w for _, w in plan], [0.0] * len(futs))
                    run.progress = [job.progress] * len(futs)  # never below the recorded value
                    self.inflight[job_id] = run
                    for f in futs:
                        f.add_done_callback(lambda _f: self._wake.set())
                    keep.add((job_id, attempt))
                    self.store.note(job_id, attempt, f"reattached to attempt {attempt} on the cluster after a service restart")
                    continue
            self.store.requeue(job_id, attempt, f"re-queued: the service restarted during attempt {attempt}")
        if be.remote and ok:
            try:
                be.orphans(keep)
            except Exception:  # noqa: BLE001
                log.exception("cleaning the cluster's orphan runs failed")

    # ------------------------------------------------------------------ API side

    def submit(self, kind: str, input_json: str, owner: str, quota_key: str | None = None):
        job = self.store.submit(kind, input_json, owner, self.settings.max_queued_jobs,
                                self.settings.max_active_jobs_per_owner, quota_key)
        self.wake()
        return job

    def cancel(self, job_id: str, owner: str | None):
        job = self.store.cancel(job_id, owner)
        run = self.inflight.get(job_id)
        if run is not None and job is not None and job.status == "cancelled":
            run.backend.stop(run.token, run.futures)  # at once: the worker sees its flag within POLL_S
        self.wake()
        return job

    # ------------------------------------------------------------------ dispatcher

    def _loop(self) -> None:
        last_beat = 0.0
        while not self._stopping.is_set():
            self._wake.wait(POLL_S)
            self._wake.clear()
            if self._stopping.is_set():
                break
            try:
                if time.monotonic() - last_beat >= HEARTBEAT_S:
                    self.store.service_beat(self.instance, os.getpid())
                    last_beat = time.monotonic()
                self.tick()
            except Exception:  # keep dispatching whatever happens to one tick
                log.exception("job dispatcher tick failed")

    def _backends(self):
        return [b for b in (self.backend, self.fallback) if b is not None]

    def _request(self, job):
        from app.jobs.registry import get_kind

        kind = get_kind(job.kind)
        if kind is None:
            raise LookupError(f"unknown job kind {job.kind!r}")
        return kind, kind.request_model.model_validate(job.input_data)

    def _drop(self, run: Run, stop: bool) -> None:
        """The run is over for the record: stop what still computes, free its token when all ended."""
        self.inflight.pop(run.job_id, None)
        if stop:
            run.backend.stop(run.token, run.futures)
        if any(not f.done() for f in run.futures):
            self.draining.append(run)
        else:
            run.backend.close_run(run.token)

    def _died(self, run: Run, why: str) -> None:
        self._drop(run, stop=True)
        if run.attempt < MAX_ATTEMPTS:
            self.store.requeue(run.job_id, run.attempt, f"re-queued: {why}")
        else:
            self.store.fail(run.job_id, run.attempt, f"{why}; giving up after {run.attempt} attempts")

    def _drain(self) -> None:
        for be in self._backends():
            for msg in be.drain():
                run = self.inflight.get(msg.get("job"))
                if run is None or run.attempt != msg.get("attempt"):
                    continue
                c = int(msg.get("chunk", 0))
                if 0 <= c < len(run.progress):
                    run.progress[c] = max(run.progress[c], float(msg.get("progress", 0.0)))
                run.worker = msg.get("by") or run.worker
        for run in self.inflight.values():
            self.store.beat(run.job_id, run.attempt, run.value, run.worker)

    def _reap(self) -> None:
        for run in list(self.inflight.values()):
            for i, fut in enumerate(run.futures):
                if i in run.results or not fut.done() or run.job_id not in self.inflight:
                    continue
                if fut.cancelled():
                    self._died(run, f"the executor cancelled chunk {i} of attempt {run.attempt}")
                    break
                exc = fut.exception()
                if exc is not None:
                    if run.backend.is_broken(exc):
                        run.backend.reset()
                    self._died(run, f"the worker of attempt {run.attempt} died ({type(exc).__name__}: {exc})")
                    break
                out = fut.result()
                run.worker = out.get("worker") or run.worker
                if out["outcome"] == "succeeded":
                    run.results[i] = out["result"]
                    run.progress[i] = 1.0
                elif out["outcome"] == "failed":
                    self._drop(run, stop=True)
                    self.store.fail(run.job_id, run.attempt, out["error"])
                    break
                else:  # stopped: cancelled or superseded; the row already says so
                    self._drop(run, stop=True)
                    break
            else:
                if len(run.results) == len(run.futures):
                    self._finish(run)

    def _finish(self, run: Run) -> None:
        from app.jobs.tasks import jsonable

        results = [run.results[i] for i in range(len(run.futures))]
        try:
            result = results[0] if len(results) == 1 else jsonable(run.kind.merge(run.req, results))
        except Exception as e:  # noqa: BLE001
            self._drop(run, stop=False)
            self.store.fail(run.job_id, run.attempt, f"{type(e).__name__}: {e}")
            return
        self._drop(run, stop=False)
        if not self.store.finish(run.job_id, run.attempt, result, run.worker):
            log.info("result of job %s attempt %s discarded (no longer running)", run.job_id, run.attempt)

    def tick(self) -> None:
        now = time.time()
        self._drain()
        # 2. the scheduler went away: its runs are lost with it
        avail = self.backend.available()
        if not avail:
            for run in [r for r in self.inflight.values() if r.backend is self.backend]:
                self.inflight.pop(run.job_id, None)
                self.store.requeue(run.job_id, run.attempt, f"re-queued: {self.backend.status()}; the job waits for it"
                                   + (" (or runs on the local pool)" if self.fallback or self.settings.dask_fallback == "local"
                                      else ""))
        elif not self._was_available and self.backend.remote:
            log.info("%s is back", self.backend.status())
            try:
                self.backend.orphans({(r.job_id, r.attempt) for r in self.inflight.values()})
            except Exception:  # noqa: BLE001
                log.exception("cleaning the cluster's orphan runs failed")
        self._was_available = avail
        self._reap()
        # 4. rows no longer ours; wall time
        running = {jid: (att, started, beat) for jid, att, started, beat in self.store.running()}
        wall = self.settings.job_wall_time_s
        for run in list(self.inflight.values()):
            row = running.get(run.job_id)
            if row is None or row[0] != run.attempt:
                self._drop(run, stop=True)
        for job_id, (attempt, started, beat) in running.items():
            if started is not None and now - started > wall + 2 * HEARTBEAT_S + 1.0:
                if self.store.fail(job_id, attempt, f"wall-time limit exceeded: the job ran longer than {wall:g} s "
                                                    "(FMAX_JOB_WALL_TIME_S)") and job_id in self.inflight:
                    self._drop(self.inflight[job_id], stop=True)
            elif job_id not in self.inflight and (beat is None or now - beat > STALE_S):
                self.store.requeue(job_id, attempt, f"re-queued: attempt {attempt} stopped sending heartbeats "
                                                    "(its service or worker died)")
        for run in list(self.draining):
            if all(f.done() for f in run.futures):
                self.draining.remove(run)
                run.backend.close_run(run.token)
        # 6. claim and submit
        be = self.backend if avail else self._fallback()
        if be is None:
            return
        busy = sum(len(r.pending()) for r in self.inflight.values() if r.backend is be)
        free = be.capacity() - busy
        while free > 0 and not self._stopping.is_set():
            claimed = self.store.claim_next()
            if claimed is None:
                break
            job_id, attempt = claimed
            try:
                n = self._submit(be, job_id, attempt, wall)
            except Exception as e:  # noqa: BLE001
                log.exception("submission of job %s failed", job_id)
                self.store.requeue(job_id, attempt, f"re-queued: {be.submission_failed(e)}")
                break
            free -= n

    def _fallback(self):
        if self.settings.dask_fallback != "local" or not self.backend.remote:
            return None
        if self.fallback is None:
            self.fallback = ProcessPoolBackend(self.settings.workers)
        return self.fallback

    def _submit(self, be, job_id: str, attempt: int, wall: float) -> int:
        from app.convert import canonical_json

        job = self.store.get(job_id)
        kind, req = self._request(job)
        plan = chunk_plan(kind, req, self.settings.job_chunk_cases)
        token = be.open_run(job_id, attempt, len(plan))
        run = Run(job_id, attempt, kind, req, be, token, [], [w for _, w in plan], [0.0] * len(plan))
        channel = be.channel(token)
        for i, (sub, _w) in enumerate(plan):
            spec = {"job_id": job_id, "attempt": attempt, "chunk": i, "n_chunks": len(plan), "kind": job.kind,
                    "input": job.input if len(plan) == 1 else canonical_json(sub), "wall_time_s": wall}
            run.futures.append(be.submit(spec, channel, f"{self.settings.dask_namespace}-{job_id}-{attempt}-{i}"))
        be.publish(token, run.futures)
        self.inflight[job_id] = run
        for f in run.futures:
            f.add_done_callback(lambda _f: self._wake.set())
        if be is self.fallback:
            self.store.note(job_id, attempt, f"running on the local pool: {self.backend.status()}")
        return len(plan)


@asynccontextmanager
async def job_service_lifespan(app):
    """Start the job service with the application, stop it (re-queueing pool runs in flight) after."""
    import asyncio

    from app.settings import get_settings

    service = JobService(get_settings())
    await asyncio.to_thread(service.start)
    app.state.jobs = service
    app.state.job_store = service.store  # read by /metrics (count_by_status)
    try:
        yield service
    finally:
        await asyncio.to_thread(service.stop)
