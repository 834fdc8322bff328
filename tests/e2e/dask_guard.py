"""Dask worker preload for the scale-out tests: records any access of the worker to a job database.

``dask worker --preload tests/e2e/dask_guard.py`` installs an audit hook in the worker process that
records every ``sqlite3.connect``, every import of ``app.jobs.store`` and every ``open`` of a path
under ``FMAX_TEST_FORBIDDEN_DIR`` (the service's data directory); ``dask_setup`` exposes the list
as ``dask_worker.fmax_violations`` for ``client.run``.
"""

from __future__ import annotations

import os
import sys

FORBIDDEN = os.environ.get("FMAX_TEST_FORBIDDEN_DIR") or "\0"
VIOLATIONS: list[str] = []


def _hook(event, args):
    if event == "sqlite3.connect":
        VIOLATIONS.append(f"sqlite3.connect({args[0]!r})")
    elif event == "import" and args and args[0] == "app.jobs.store":
        VIOLATIONS.append("import app.jobs.store")
    elif event == "open" and args and isinstance(args[0], (str, bytes, os.PathLike)):
        p = os.fsdecode(args[0])
        if p.startswith(FORBIDDEN):
            VIOLATIONS.append(f"open({p!r})")


sys.addaudithook(_hook)


def dask_setup(worker):
    worker.fmax_violations = VIOLATIONS
