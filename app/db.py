"""Versioned schema migrations of the service's SQLite database (jobs and cases share one file).

Each component (``"jobs"``, ``"cases"``) has an ordered list of steps ``(version, step)``; a step is
an SQL script or a callable taking the connection. ``migrate`` applies, inside one ``BEGIN IMMEDIATE``
transaction per step, the steps whose version is above the component's recorded version and records
each in ``schema_migrations``. Steps are never edited once released: a schema change is a new step
with the next version, so a database written by any earlier version is brought forward and nothing
stored in it is lost.
"""

from __future__ import annotations

import sqlite3
import time
from collections.abc import Callable, Sequence

Step = str | Callable[[sqlite3.Connection], None]

MIGRATIONS_TABLE = """
CREATE TABLE IF NOT EXISTS schema_migrations (
    component  TEXT NOT NULL,
    version    INTEGER NOT NULL,
    applied_at REAL NOT NULL,
    PRIMARY KEY (component, version)
)
"""


def schema_version(conn: sqlite3.Connection, component: str) -> int:
    conn.execute(MIGRATIONS_TABLE)
    row = conn.execute("SELECT MAX(version) FROM schema_migrations WHERE component = ?", (component,)).fetchone()
    return int(row[0] or 0)


def _statements(script: str) -> list[str]:
    out, buf = [], ""
    for line in script.splitlines(keepends=True):
        buf += line
        if sqlite3.complete_statement(buf):
            out.append(buf.strip())
            buf = ""
    if buf.strip():
        out.append(buf.strip())
    return out


def migrate(conn: sqlite3.Connection, component: str, steps: Sequence[tuple[int, Step]]) -> int:
    """Bring ``component`` to the last version of ``steps``; returns that version. The connection
    must be in autocommit mode (``isolation_level=None``), as the stores open theirs."""
    versions = [v for v, _ in steps]
    if versions != sorted(set(versions)) or (versions and versions[0] < 1):
        raise ValueError(f"{component}: migration versions must be increasing from 1, got {versions}")
    conn.execute(MIGRATIONS_TABLE)
    for version, step in steps:
        conn.execute("BEGIN IMMEDIATE")
        try:
            done = conn.execute("SELECT 1 FROM schema_migrations WHERE component = ? AND version = ?",
                                (component, version)).fetchone()
            if not done:
                if callable(step):
                    step(conn)
                else:
                    for stmt in _statements(step):
                        conn.execute(stmt)
                conn.execute("INSERT INTO schema_migrations (component, version, applied_at) VALUES (?, ?, ?)",
                             (component, version, time.time()))
            conn.execute("COMMIT")
        except BaseException:
            conn.execute("ROLLBACK")
            raise
    return schema_version(conn, component)


__all__ = ["migrate", "schema_version"]
