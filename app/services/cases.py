"""Cases (docs/api.md "Cases"): saved, revisioned head-on inputs with their options, owned by an API key.

Stored in the service's SQLite database (the job store's file, ``Settings.job_db``) in two tables
brought up by ``app.db.migrate``: ``cases`` (id, owner, created_at) and ``case_revisions`` (one
immutable row per revision: the body as stored, its ``input_sha256`` and time). ``PUT`` adds a
revision; nothing ever updates or deletes a revision row.
"""

from __future__ import annotations

import hashlib
import json
import os
import secrets
import sqlite3
import subprocess
import threading
from datetime import datetime, timezone
from functools import lru_cache
from pathlib import Path

from app.db import migrate
from app.schemas.cases import CaseRequest

SCHEMA_V1 = """
CREATE TABLE cases (
    seq        INTEGER PRIMARY KEY AUTOINCREMENT,
    id         TEXT NOT NULL UNIQUE,
    owner      TEXT NOT NULL,                 -- API key id or 'anonymous' (app.deps.job_owner)
    created_at TEXT NOT NULL                  -- UTC ISO 8601
);
CREATE INDEX cases_owner ON cases (owner, seq);
CREATE TABLE case_revisions (
    case_id      TEXT NOT NULL REFERENCES cases (id),
    revision     INTEGER NOT NULL CHECK (revision >= 1),
    created_at   TEXT NOT NULL,               -- when this revision was saved
    body         TEXT NOT NULL,               -- CaseRequest JSON, defaults filled
    input_sha256 TEXT NOT NULL,
    PRIMARY KEY (case_id, revision)
);
CREATE TRIGGER case_revisions_immutable BEFORE UPDATE ON case_revisions
BEGIN SELECT RAISE(ABORT, 'case revisions are immutable'); END;
"""
MIGRATIONS = ((1, SCHEMA_V1),)


class CaseNotFound(LookupError):
    pass


def _now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


def stored_body(req: CaseRequest) -> dict:
    """The body as stored and answered: every default filled."""
    return req.model_dump(mode="json")


def input_sha256(body: dict) -> str:
    """SHA-256 of the canonical JSON (sorted keys, no spaces) of {"analysis", "input", "options"}."""
    hashed = {"analysis": body["analysis"], "input": body["input"], "options": body["options"]}
    return hashlib.sha256(json.dumps(hashed, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


class CaseStore:
    """Thread-safe access to the case tables (one sqlite3 connection per thread)."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._local = threading.local()
        c = self._conn()
        c.execute("PRAGMA journal_mode=WAL")
        migrate(c, "cases", MIGRATIONS)

    def _conn(self) -> sqlite3.Connection:
        c = getattr(self._local, "conn", None)
        if c is None:
            c = sqlite3.connect(self.path, timeout=30.0, isolation_level=None, check_same_thread=False)
            c.execute("PRAGMA busy_timeout=30000")
            c.execute("PRAGMA foreign_keys=ON")
            self._local.conn = c
        return c

    def _row(self, case_id: str, owner: str, revision: int | None) -> dict:
        c = self._conn()
        head = c.execute("SELECT created_at, (SELECT MAX(revision) FROM case_revisions WHERE case_id = cases.id) "
                         "FROM cases WHERE id = ? AND owner = ?", (case_id, owner)).fetchone()
        if head is None:
            raise CaseNotFound(f"no case {case_id!r}")
        created_at, latest = head
        n = latest if revision is None else revision
        row = c.execute("SELECT created_at, body, input_sha256 FROM case_revisions WHERE case_id = ? AND revision = ?",
                        (case_id, n)).fetchone()
        if row is None:
            raise CaseNotFound(f"case {case_id!r} has no revision {revision} (it has 1..{latest})")
        return {"id": case_id, "revision": n, "created_at": created_at, "updated_at": row[0],
                "input_sha256": row[2], "revisions": latest, **json.loads(row[1])}

    def create(self, body: dict, owner: str) -> dict:
        case_id = "case-" + secrets.token_hex(6)
        now = _now()
        c = self._conn()
        c.execute("BEGIN IMMEDIATE")
        try:
            c.execute("INSERT INTO cases (id, owner, created_at) VALUES (?, ?, ?)", (case_id, owner, now))
            c.execute("INSERT INTO case_revisions (case_id, revision, created_at, body, input_sha256) VALUES (?, 1, ?, ?, ?)",
                      (case_id, now, json.dumps(body, sort_keys=True), input_sha256(body)))
            c.execute("COMMIT")
        except BaseException:
            c.execute("ROLLBACK")
            raise
        return self._row(case_id, owner, 1)

    def add_revision(self, case_id: str, body: dict, owner: str) -> dict:
        c = self._conn()
        c.execute("BEGIN IMMEDIATE")
        try:
            head = c.execute("SELECT (SELECT MAX(revision) FROM case_revisions WHERE case_id = cases.id) FROM cases "
                             "WHERE id = ? AND owner = ?", (case_id, owner)).fetchone()
            if head is None:
                raise CaseNotFound(f"no case {case_id!r}")
            n = int(head[0]) + 1
            c.execute("INSERT INTO case_revisions (case_id, revision, created_at, body, input_sha256) VALUES (?, ?, ?, ?, ?)",
                      (case_id, n, _now(), json.dumps(body, sort_keys=True), input_sha256(body)))
            c.execute("COMMIT")
        except BaseException:
            c.execute("ROLLBACK")
            raise
        return self._row(case_id, owner, n)

    def get(self, case_id: str, owner: str, revision: int | None = None) -> dict:
        return self._row(case_id, owner, revision)

    def history(self, case_id: str, owner: str) -> list[dict]:
        """Every revision, oldest first: revision, saved at, input_sha256, title, author, checker."""
        self._row(case_id, owner, None)  # 404 for others
        rows = self._conn().execute("SELECT revision, created_at, input_sha256, body FROM case_revisions "
                                    "WHERE case_id = ? ORDER BY revision", (case_id,)).fetchall()
        out = []
        for n, at, sha, body in rows:
            b = json.loads(body)
            out.append({"revision": n, "updated_at": at, "input_sha256": sha, "title": b["title"],
                        "author": b.get("author", ""), "checker": b.get("checker", "")})
        return out

    def list(self, owner: str, limit: int, offset: int) -> tuple[list[dict], int]:
        c = self._conn()
        total = c.execute("SELECT COUNT(*) FROM cases WHERE owner = ?", (owner,)).fetchone()[0]
        ids = [r[0] for r in c.execute("SELECT id FROM cases WHERE owner = ? ORDER BY seq DESC LIMIT ? OFFSET ?",
                                       (owner, limit, offset))]
        return [self._row(i, owner, None) for i in ids], int(total)


_stores: dict[str, CaseStore] = {}
_lock = threading.Lock()


def case_store_for(path: str | Path) -> CaseStore:
    """One store per database file in this process."""
    key = str(Path(path).resolve())
    with _lock:
        if key not in _stores:
            _stores[key] = CaseStore(path)
        return _stores[key]


# ---------------------------------------------------------------- what a request does

def create_case(store: CaseStore, req: CaseRequest, owner: str) -> dict:
    return store.create(stored_body(req), owner)


def update_case(store: CaseStore, case_id: str, req: CaseRequest, owner: str) -> dict:
    return store.add_revision(case_id, stored_body(req), owner)


def case_file(case: dict) -> dict:
    """The downloadable case file: the whole body (identity, input, options), which POST accepts back."""
    return {k: case[k] for k in CaseRequest.model_fields}


def case_request(case: dict) -> CaseRequest:
    return CaseRequest.model_validate_json(json.dumps(case_file(case)))


# ---------------------------------------------------------------- build identity

@lru_cache
def build_commit() -> str:
    """The commit id of this build: env FMAX_BUILD_COMMIT, else the file app/BUILD_COMMIT written at build
    time (Dockerfile), else ``git rev-parse HEAD`` of a checkout, else "unknown"."""
    env = os.environ.get("FMAX_BUILD_COMMIT", "").strip()
    if env:
        return env
    pkg = Path(__file__).resolve().parent.parent
    f = pkg / "BUILD_COMMIT"
    if f.is_file() and f.read_text().strip():
        return f.read_text().strip()
    if (pkg.parent / ".git").exists():
        try:
            out = subprocess.run(["git", "-C", str(pkg.parent), "rev-parse", "HEAD"], capture_output=True, text=True,
                                 timeout=5, check=True).stdout.strip()
            if out:
                return out
        except (OSError, subprocess.SubprocessError):
            pass
    return "unknown"


__all__ = ["CaseNotFound", "CaseStore", "build_commit", "case_file", "case_request", "case_store_for",
           "create_case", "input_sha256", "update_case"]
