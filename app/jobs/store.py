"""SQLite (WAL) system of record of the background jobs.

One row per job: kind, canonical input JSON, owner, status, progress, heartbeat, timings, error and
result (JSON text, zlib-compressed when large). Every statement is a short transaction; writes that
read-then-write (claim, submit with the queue limit) use ``BEGIN IMMEDIATE``. Only the service opens
the file (each thread with its own connection): workers never see it; they return results through
their futures and progress through a channel that the service drains (``app.jobs.executor``).

Attempts: the dispatcher bumps ``attempt`` every time it hands a job to the workers, and every write
of a run's progress or outcome is guarded by ``WHERE id = ? AND attempt = ? AND status = 'running'``.
A cancelled job, a job failed by the wall-time limit, or a job re-queued after a service restart
therefore cannot be overwritten by the late outcome of a stale attempt.
"""

from __future__ import annotations

import json
import sqlite3
import threading
import time
import uuid
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from app.db import migrate

STATUSES = ("queued", "running", "succeeded", "failed", "cancelled")
ACTIVE = ("queued", "running")
COMPRESS_ABOVE_BYTES = 16_384

SCHEMA = """
CREATE TABLE IF NOT EXISTS jobs (
    seq          INTEGER PRIMARY KEY AUTOINCREMENT,
    id           TEXT NOT NULL UNIQUE,              -- random UUID4
    kind         TEXT NOT NULL,
    input        TEXT NOT NULL,                     -- canonical JSON (defaults filled, sorted keys)
    owner        TEXT NOT NULL,                     -- API key id or 'anonymous'
    status       TEXT NOT NULL CHECK (status IN ('queued','running','succeeded','failed','cancelled')),
    progress     REAL NOT NULL DEFAULT 0,           -- 0..1
    attempt      INTEGER NOT NULL DEFAULT 0,        -- bumped at every dispatch
    created_at   REAL NOT NULL,                     -- unix seconds
    started_at   REAL,                              -- dispatch of the current attempt
    finished_at  REAL,
    heartbeat_at REAL,                              -- last sign of life of the current attempt
    worker       TEXT,                              -- host:pid[ dask-address] of the current attempt
    error        TEXT,                              -- why it failed
    note         TEXT,                              -- why it was re-queued (restart, worker crash)
    quota_key    TEXT,                              -- whose quota it counts against (owner, or open mode: client address)
    result       BLOB,
    result_codec TEXT                               -- 'json' | 'zlib+json'
);
CREATE INDEX IF NOT EXISTS jobs_status ON jobs (status, seq);
CREATE INDEX IF NOT EXISTS jobs_owner ON jobs (owner, seq);
CREATE TABLE IF NOT EXISTS service (
    id           INTEGER PRIMARY KEY CHECK (id = 1),
    instance     TEXT NOT NULL,
    pid          INTEGER NOT NULL,
    heartbeat_at REAL NOT NULL
);
"""


class QueueFull(Exception):
    pass


@dataclass(frozen=True)
class Job:
    id: str
    kind: str
    input: str
    owner: str
    status: str
    progress: float
    attempt: int
    created_at: float
    started_at: float | None
    finished_at: float | None
    heartbeat_at: float | None
    worker: str | None
    error: str | None
    note: str | None
    result_blob: bytes | None
    result_codec: str | None

    @property
    def input_data(self) -> dict:
        return json.loads(self.input)

    @property
    def result(self) -> Any:
        if self.result_blob is None:
            return None
        raw = self.result_blob
        if self.result_codec == "zlib+json":
            raw = zlib.decompress(raw)
        return json.loads(raw)

    @property
    def terminal(self) -> bool:
        return self.status not in ACTIVE


_COLS = ("id, kind, input, owner, status, progress, attempt, created_at, started_at, finished_at, "
         "heartbeat_at, worker, error, note, result, result_codec")
_COLS_NO_RESULT = _COLS.replace("result, result_codec", "NULL, NULL")


def encode_result(result: Any) -> tuple[bytes, str]:
    raw = json.dumps(result, separators=(",", ":"), allow_nan=False).encode()
    if len(raw) > COMPRESS_ABOVE_BYTES:
        return zlib.compress(raw, 6), "zlib+json"
    return raw, "json"


class JobStore:
    """Thread-safe access to the job database (one sqlite3 connection per thread)."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._local = threading.local()
        c = self._conn()
        c.execute("PRAGMA journal_mode=WAL")
        migrate(c, "jobs", MIGRATIONS)

    @staticmethod
    def _migrate(c: sqlite3.Connection) -> None:
        """Add the columns a database written by an older version lacks (nothing submitted is lost)."""
        have = {row[1] for row in c.execute("PRAGMA table_info(jobs)")}
        for line in SCHEMA.split("CREATE TABLE IF NOT EXISTS jobs (", 1)[1].split(");", 1)[0].splitlines():
            words = line.split("--")[0].strip().rstrip(",").split()
            if len(words) >= 2 and words[0].isidentifier() and words[0] not in have and words[0] != "seq":
                if "NOT NULL" in line and "DEFAULT" not in line:
                    continue  # a required column cannot be added to existing rows; none was added after v0.1
                c.execute(f"ALTER TABLE jobs ADD COLUMN {' '.join(words)}")

    def _conn(self) -> sqlite3.Connection:
        c = getattr(self._local, "conn", None)
        if c is None:
            c = sqlite3.connect(self.path, timeout=30.0, isolation_level=None, check_same_thread=False)
            c.execute("PRAGMA busy_timeout=30000")
            c.execute("PRAGMA synchronous=NORMAL")
            self._local.conn = c
        return c

    def close(self) -> None:
        c = getattr(self._local, "conn", None)
        if c is not None:
            c.close()
            self._local.conn = None

    def _tx(self):
        return _Immediate(self._conn())

    # ---------------------------------------------------------------- submission and reads

    def submit(self, kind: str, input_json: str, owner: str, max_queued: int | None = None,
               max_active_per_owner: int | None = None, quota_key: str | None = None) -> Job:
        """Queue a job. The per-owner quota counts the jobs of ``quota_key`` when given (open mode:
        the client address, so anonymous clients do not share one pool), else of ``owner``."""
        job_id = str(uuid.uuid4())
        now = time.time()
        with self._tx() as c:
            if max_queued is not None:
                (n,) = c.execute("SELECT count(*) FROM jobs WHERE status = 'queued'").fetchone()
                if n >= max_queued:
                    raise QueueFull(f"{n} jobs are queued (limit {max_queued}); retry later")
            if max_active_per_owner is not None:
                if quota_key is None:
                    (n,) = c.execute("SELECT count(*) FROM jobs WHERE owner = ? AND status IN ('queued', 'running')",
                                     (owner,)).fetchone()
                else:
                    (n,) = c.execute("SELECT count(*) FROM jobs WHERE quota_key = ? AND status IN ('queued', 'running')",
                                     (quota_key,)).fetchone()
                if n >= max_active_per_owner:
                    raise QueueFull(f"{n} of your jobs are queued or running (quota {max_active_per_owner}); retry later")
            c.execute(
                "INSERT INTO jobs (id, kind, input, owner, status, created_at, quota_key) VALUES (?, ?, ?, ?, 'queued', ?, ?)",
                (job_id, kind, input_json, owner, now, quota_key or owner),
            )
        return self.get(job_id)

    def get(self, job_id: str, owner: str | None = None) -> Job | None:
        q = f"SELECT {_COLS} FROM jobs WHERE id = ?"
        args: tuple = (job_id,)
        if owner is not None:
            q += " AND owner = ?"
            args += (owner,)
        row = self._conn().execute(q, args).fetchone()
        return Job(*row) if row else None

    def list(self, owner: str | None, limit: int, offset: int, status: str | None = None,
             kind: str | None = None) -> tuple[list[Job], int]:
        where, args = [], []
        if owner is not None:
            where.append("owner = ?")
            args.append(owner)
        if status is not None:
            where.append("status = ?")
            args.append(status)
        if kind is not None:
            where.append("kind = ?")
            args.append(kind)
        w = (" WHERE " + " AND ".join(where)) if where else ""
        c = self._conn()
        (total,) = c.execute(f"SELECT count(*) FROM jobs{w}", args).fetchone()
        rows = c.execute(f"SELECT {_COLS_NO_RESULT} FROM jobs{w} ORDER BY seq DESC LIMIT ? OFFSET ?",
                         (*args, limit, offset)).fetchall()
        return [Job(*r) for r in rows], total

    def count_by_status(self) -> dict[str, int]:
        """{status: number of jobs} (the /metrics queue depth and running gauges)."""
        rows = self._conn().execute("SELECT status, count(*) FROM jobs GROUP BY status").fetchall()
        return {st: 0 for st in STATUSES} | dict(rows)

    def count(self, status: str) -> int:
        return self._conn().execute("SELECT count(*) FROM jobs WHERE status = ?", (status,)).fetchone()[0]

    def cancel(self, job_id: str, owner: str | None = None) -> Job | None:
        q = "UPDATE jobs SET status = 'cancelled', finished_at = ? WHERE id = ? AND status IN ('queued', 'running')"
        args: tuple = (time.time(), job_id)
        if owner is not None:
            q += " AND owner = ?"
            args += (owner,)
        self._conn().execute(q, args)
        return self.get(job_id, owner)

    # ---------------------------------------------------------------- retention

    def delete(self, job_id: str, owner: str | None = None) -> bool:
        """Remove a finished job (True); a queued or running job is never removed (False)."""
        q = "DELETE FROM jobs WHERE id = ? AND status NOT IN ('queued', 'running')"
        args: tuple = (job_id,)
        if owner is not None:
            q += " AND owner = ?"
            args += (owner,)
        return self._conn().execute(q, args).rowcount == 1

    def purge_finished_before(self, cutoff: float) -> int:
        """Remove the jobs that finished before ``cutoff`` (unix s): the retention period's end."""
        return self._conn().execute(
            "DELETE FROM jobs WHERE status NOT IN ('queued', 'running') AND finished_at IS NOT NULL AND finished_at < ?",
            (cutoff,)).rowcount

    def count_active(self, quota_key: str) -> int:
        """Queued + running jobs of one quota key (an owner, or in open mode a client address)."""
        return self._conn().execute(
            "SELECT count(*) FROM jobs WHERE quota_key = ? AND status IN ('queued', 'running')", (quota_key,)).fetchone()[0]

    # ---------------------------------------------------------------- dispatcher side

    def claim_next(self) -> tuple[str, int] | None:
        """Oldest queued job -> running with a new attempt number; None when nothing is queued."""
        now = time.time()
        with self._tx() as c:
            row = c.execute("SELECT id FROM jobs WHERE status = 'queued' ORDER BY seq LIMIT 1").fetchone()
            if row is None:
                return None
            c.execute(
                "UPDATE jobs SET status = 'running', attempt = attempt + 1, started_at = ?, heartbeat_at = ?, "
                "progress = 0, worker = NULL, error = NULL WHERE id = ?",
                (now, now, row[0]),
            )
            (attempt,) = c.execute("SELECT attempt FROM jobs WHERE id = ?", (row[0],)).fetchone()
        return row[0], attempt

    def running(self) -> list[tuple[str, int, float | None, float | None]]:
        """(id, attempt, started_at, heartbeat_at) of the running jobs."""
        return self._conn().execute(
            "SELECT id, attempt, started_at, heartbeat_at FROM jobs WHERE status = 'running'").fetchall()

    def requeue(self, job_id: str, attempt: int, reason: str) -> bool:
        cur = self._conn().execute(
            "UPDATE jobs SET status = 'queued', progress = 0, worker = NULL, note = ? "
            "WHERE id = ? AND attempt = ? AND status = 'running'", (reason, job_id, attempt))
        return cur.rowcount == 1

    def fail(self, job_id: str, attempt: int, error: str) -> bool:
        cur = self._conn().execute(
            "UPDATE jobs SET status = 'failed', error = ?, finished_at = ? WHERE id = ? AND attempt = ? AND status = 'running'",
            (error, time.time(), job_id, attempt))
        return cur.rowcount == 1

    def service_beat(self, instance: str, pid: int) -> None:
        self._conn().execute(
            "INSERT INTO service (id, instance, pid, heartbeat_at) VALUES (1, ?, ?, ?) "
            "ON CONFLICT (id) DO UPDATE SET instance = excluded.instance, pid = excluded.pid, "
            "heartbeat_at = excluded.heartbeat_at", (instance, pid, time.time()))

    def service(self) -> tuple[str, int, float] | None:
        return self._conn().execute("SELECT instance, pid, heartbeat_at FROM service WHERE id = 1").fetchone()

    # ---------------------------------------------------------------- a run's record (written by the service)

    def note(self, job_id: str, attempt: int, note: str) -> bool:
        cur = self._conn().execute("UPDATE jobs SET note = ? WHERE id = ? AND attempt = ? AND status = 'running'",
                                   (note, job_id, attempt))
        return cur.rowcount == 1

    def beat(self, job_id: str, attempt: int, progress: float, worker: str | None = None) -> bool:
        """Progress (never decreasing) + heartbeat; False when the attempt is no longer the running one."""
        cur = self._conn().execute(
            "UPDATE jobs SET progress = max(progress, ?), heartbeat_at = ?, worker = coalesce(?, worker) "
            "WHERE id = ? AND attempt = ? AND status = 'running'",
            (min(1.0, float(progress)), time.time(), worker, job_id, attempt))
        return cur.rowcount == 1

    def finish(self, job_id: str, attempt: int, result: Any, worker: str | None = None) -> bool:
        blob, codec = encode_result(result)
        cur = self._conn().execute(
            "UPDATE jobs SET status = 'succeeded', progress = 1, result = ?, result_codec = ?, error = NULL, "
            "finished_at = ?, heartbeat_at = ?, worker = coalesce(?, worker) "
            "WHERE id = ? AND attempt = ? AND status = 'running'",
            (blob, codec, time.time(), time.time(), worker, job_id, attempt))
        return cur.rowcount == 1


class _Immediate:
    def __init__(self, conn: sqlite3.Connection):
        self.c = conn

    def __enter__(self) -> sqlite3.Connection:
        self.c.execute("BEGIN IMMEDIATE")
        return self.c

    def __exit__(self, et, ev, tb):
        self.c.execute("COMMIT" if et is None else "ROLLBACK")
        return False


#: versioned schema steps of the jobs tables (app.db): 1 the v0.1 tables (a no-op on a database
#: that predates the migration table), 2 the columns such an older database lacks. New changes are
#: new steps, never edits of these.
MIGRATIONS = ((1, SCHEMA), (2, JobStore._migrate))
