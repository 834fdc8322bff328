"""The execution backends: where ``run_chunk`` runs, and the two channels of every run.

Both backends run the same task function, ``app.jobs.tasks.run_chunk(spec, channel)``, on the
same chunk specs. Neither gives a worker the database: the result comes back through the future,
progress through the backend's channel (``drain()`` on the service side), and the service stops a
run with ``stop()``.

* ``ProcessPoolBackend`` (default): a ProcessPoolExecutor of ``FMAX_WORKERS`` spawned processes.
  Progress: one ``multiprocessing.Queue``; stop flags: a shared byte array, one slot per run.
  The workers run ``watch_parent`` and exit when the service dies.
* ``DaskBackend`` (``FMAX_DASK_SCHEDULER=tcp://host:port``): a ``distributed.Client``. Progress:
  worker events (``Worker.log_event``) on the topic ``<namespace>-progress``, to which the service
  subscribes; stop flags: one ``distributed.Event`` per run. Task keys are deterministic,
  ``<ns>-<job>-<attempt>-<chunk>``, and the futures of every run are published as the dataset
  ``<ns>:<job>:<attempt>:<n_chunks>`` so that they outlive the service: a restarted service finds
  them (``reattach``) and collects the results the cluster computed meanwhile. Workers need only
  the package installed (``pip install fmax``; ``dask worker tcp://scheduler:8786``): no shared
  disk, no database. When the scheduler goes away the client is re-created in the background
  until it answers again (``available()``).
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import queue as _queue
import threading
import time
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool

from app.jobs.tasks import DaskChannel, PoolChannel, init_pool_worker, run_chunk, warm_up

log = logging.getLogger("fmax.jobs")

POOL_SLOTS = 4096  # stop flags of the process pool (runs in flight + runs still draining)


class ProcessPoolBackend:
    name = "process-pool"
    remote = False

    def __init__(self, workers: int):
        self.workers = workers
        self.parent_pid = os.getpid()
        self._ctx = multiprocessing.get_context("spawn")
        self._stops = self._ctx.Array("b", POOL_SLOTS, lock=False)
        self._free = list(range(POOL_SLOTS - 1, -1, -1))
        self._queue = self._ctx.Queue()
        self._pool: ProcessPoolExecutor | None = None

    @property
    def executor(self) -> ProcessPoolExecutor:
        if self._pool is None:
            self._pool = ProcessPoolExecutor(
                max_workers=self.workers, mp_context=self._ctx,
                initializer=init_pool_worker, initargs=(self.parent_pid, self._queue, self._stops),
            )
        return self._pool

    def capacity(self) -> int:
        return self.workers

    def available(self) -> bool:
        return True

    def status(self) -> str:
        return f"local process pool ({self.workers} workers)"

    def submission_failed(self, exc: BaseException) -> str:
        """The job note's reason when a submission raised ``exc``."""
        return f"submission failed ({type(exc).__name__}: {exc})"

    def warm(self) -> None:
        """Spawn the worker processes now (a spawned worker takes ~1-2 s to import numpy/scipy)."""
        for _ in range(self.workers):
            self.executor.submit(warm_up)

    # runs: a token (stop-flag slot) per attempt
    def open_run(self, job_id: str, attempt: int, n_chunks: int) -> int:
        slot = self._free.pop()
        self._stops[slot] = 0
        return slot

    def channel(self, token: int) -> PoolChannel:
        return PoolChannel(token)

    def submit(self, spec: dict, channel, key: str) -> Future:
        try:
            return self.executor.submit(run_chunk, spec, channel)
        except BrokenProcessPool:
            self.reset()
            return self.executor.submit(run_chunk, spec, channel)

    def publish(self, token, futures) -> None:
        pass

    def stop(self, token: int, futures) -> None:
        self._stops[token] = 1
        for f in futures:
            f.cancel()  # the ones not started yet

    def close_run(self, token: int) -> None:
        """All the run's futures are done: its slot may be reused."""
        self._stops[token] = 0
        self._free.append(token)

    def drain(self) -> list[dict]:
        out = []
        while True:
            try:
                out.append(self._queue.get_nowait())
            except (_queue.Empty, OSError, ValueError):
                return out

    def is_broken(self, exc: BaseException) -> bool:
        return isinstance(exc, BrokenProcessPool)

    def reset(self) -> None:
        pool, self._pool = self._pool, None
        if pool is not None:
            pool.shutdown(wait=False, cancel_futures=True)
        # a worker killed while writing may leave the queue's lock held: use a fresh queue
        self._queue = self._ctx.Queue()

    def worker_pids(self) -> list[int]:
        pool = self._pool
        return list(getattr(pool, "_processes", None) or {}) if pool is not None else []

    def reattach(self, job_id: str, attempt: int):
        return None  # the pool died with the previous service

    def orphans(self, keep) -> None:
        pass

    def shutdown(self) -> None:
        pool, self._pool = self._pool, None
        if pool is None:
            return
        procs = list((getattr(pool, "_processes", None) or {}).values())
        for i in range(POOL_SLOTS):
            self._stops[i] = 1
        pool.shutdown(wait=False, cancel_futures=True)
        deadline = time.monotonic() + 1.0
        for p in procs:  # the workers stop cooperatively (their rows were re-queued); then terminate
            p.join(timeout=max(0.0, deadline - time.monotonic()))
            if p.is_alive():
                p.terminate()


class DaskBackend:
    name = "dask"
    remote = True
    parent_pid = None

    def __init__(self, address: str, namespace: str = "fmax", connect_timeout_s: float = 5.0):
        self.address, self.ns, self.connect_timeout_s = address, namespace, connect_timeout_s
        self.topic = f"{namespace}-progress"
        self.client = None
        self._msgs: list[dict] = []
        self._lock = threading.Lock()
        self._connecting: threading.Thread | None = None
        self._cap, self._cap_at = 1, 0.0
        self.last_error: str | None = None
        self._connect()  # unreachable now: the service starts all the same, jobs wait queued (available())

    # -------------------------------------------------------------- connection
    def _connect(self) -> None:
        from distributed import Client

        try:
            c = Client(self.address, timeout=self.connect_timeout_s, set_as_default=False)
            c.subscribe_topic(self.topic, self._on_event)
            self.client, self.last_error = c, None
            self._cap_at = 0.0
            log.info("connected to the Dask scheduler %s", self.address)
        except Exception as e:  # noqa: BLE001
            self.last_error = f"{type(e).__name__}: {e}"

    def _on_event(self, event) -> None:
        _, msg = event
        with self._lock:
            self._msgs.append(msg)

    def available(self) -> bool:
        c = self.client
        if c is not None and c.status == "running":
            return True
        if c is not None and c.status in ("connecting", "newly-created"):
            return False  # the client is reconnecting by itself for a while
        if self._connecting is None or not self._connecting.is_alive():
            if c is not None:
                self.client = None
                try:
                    c.close(timeout=1)
                except Exception:  # noqa: BLE001
                    pass
            self._connecting = threading.Thread(target=self._connect, name="fmax-dask-connect", daemon=True)
            self._connecting.start()
        return False

    def status(self) -> str:
        return f"Dask scheduler {self.address}" + ("" if self.client is not None and self.client.status == "running"
                                                   else f" unreachable ({self.last_error or 'connection lost'})")

    def submission_failed(self, exc: BaseException) -> str:
        """The job note's reason when a submission raised ``exc``: a lost connection (the scheduler
        went away between the availability check and the submission) is reported as the scheduler
        being unreachable, like the loss noticed by :meth:`available`."""
        if isinstance(exc, (OSError, TimeoutError)):  # distributed's CommClosedError is an OSError
            self.last_error = f"{type(exc).__name__}: {exc}"
            return f"Dask scheduler {self.address} unreachable ({self.last_error})"
        return f"submission to the Dask scheduler {self.address} failed ({type(exc).__name__}: {exc})"

    def capacity(self) -> int:
        if time.monotonic() - self._cap_at > 5.0:
            try:
                self._cap = max(1, sum(self.client.nthreads().values()))
            except Exception:  # noqa: BLE001
                pass
            self._cap_at = time.monotonic()
        return self._cap

    def warm(self) -> None:
        pass

    # -------------------------------------------------------------- runs
    def _key(self, job_id: str, attempt: int, chunk: int) -> str:
        return f"{self.ns}-{job_id}-{attempt}-{chunk}"

    def open_run(self, job_id: str, attempt: int, n_chunks: int) -> tuple:
        return (job_id, attempt, n_chunks)

    def _stop_name(self, token) -> str:
        return f"{self.ns}-stop-{token[0]}-{token[1]}"

    def _dataset(self, token) -> str:
        return f"{self.ns}:{token[0]}:{token[1]}:{token[2]}"

    def channel(self, token) -> DaskChannel:
        return DaskChannel(self.topic, self._stop_name(token))

    def submit(self, spec: dict, channel, key: str):
        return self.client.submit(run_chunk, spec, channel, key=key, pure=False)

    def publish(self, token, futures) -> None:
        """Keep the run's tasks (and results) on the scheduler even if this service goes away."""
        self.client.publish_dataset(**{self._dataset(token): list(futures)}, override=True)

    def stop(self, token, futures) -> None:
        from distributed import Event

        try:
            Event(self._stop_name(token), client=self.client).set()
            self.client.cancel(list(futures))
        except Exception:  # noqa: BLE001 - scheduler gone: nothing runs for us there any more
            pass

    def close_run(self, token) -> None:
        # A stop Event that was set stays set: a cancelled Dask future is 'done' at once, while its
        # task may still be computing on a worker until it sees the flag (names are never reused).
        try:
            self.client.unpublish_dataset(self._dataset(token))
        except Exception:  # noqa: BLE001
            pass

    def reattach(self, job_id: str, attempt: int):
        """(token, futures) of a run published by an earlier service, or None."""
        from distributed import Future

        prefix = f"{self.ns}:{job_id}:{attempt}:"
        for name in self.client.list_datasets():
            if isinstance(name, str) and name.startswith(prefix):
                n = int(name[len(prefix):])
                token = (job_id, attempt, n)
                futs = [Future(self._key(job_id, attempt, c), client=self.client) for c in range(n)]
                # (get_dataset's own futures come back unbound; new ones by key, then tell the scheduler)
                self.client._inform_scheduler_of_futures()
                return token, futs
        return None

    def orphans(self, keep) -> None:
        """Stop and forget the published runs of this namespace that the service no longer tracks."""
        from distributed import Future

        for name in self.client.list_datasets():
            if not (isinstance(name, str) and name.startswith(f"{self.ns}:")):
                continue
            _, job_id, attempt, n = name.split(":")
            token = (job_id, int(attempt), int(n))
            if (job_id, int(attempt)) in keep:
                continue
            futs = [Future(self._key(job_id, int(attempt), c), client=self.client) for c in range(int(n))]
            self.stop(token, futs)
            self.close_run(token)

    def drain(self) -> list[dict]:
        with self._lock:
            out, self._msgs = self._msgs, []
        return out

    def is_broken(self, exc: BaseException) -> bool:
        return False

    def reset(self) -> None:
        pass

    def worker_pids(self) -> list[int]:
        return []

    def shutdown(self) -> None:
        c, self.client = self.client, None
        if c is not None:
            try:
                c.close(timeout=2)
            except Exception:  # noqa: BLE001
                pass


def make_backend(settings):
    if settings.dask_scheduler:
        return DaskBackend(settings.dask_scheduler, settings.dask_namespace)
    return ProcessPoolBackend(settings.workers)
