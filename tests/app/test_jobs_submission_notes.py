"""The note of a job re-queued because its submission failed (app/jobs/service.py, app/jobs/executor.py).

Found in a CI run of tests/e2e/test_jobs_dask.py: when the scheduler died between the availability
check and the submission, the note said only "submission failed (CommClosedError ...)", not that the
scheduler was unreachable, as the loss noticed by available() says."""

from __future__ import annotations

from types import SimpleNamespace

from distributed.comm.core import CommClosedError

from app.jobs.executor import DaskBackend, ProcessPoolBackend


def test_lost_connection_at_submission_names_the_unreachable_scheduler():
    be = SimpleNamespace(address="tcp://127.0.0.1:8786", last_error=None)
    note = DaskBackend.submission_failed(be, CommClosedError("Stream is closed"))
    assert note == "Dask scheduler tcp://127.0.0.1:8786 unreachable (CommClosedError: Stream is closed)"
    assert be.last_error == "CommClosedError: Stream is closed"  # status() reports the same error


def test_other_submission_errors_name_the_scheduler_and_the_error():
    be = SimpleNamespace(address="tcp://127.0.0.1:8786", last_error=None)
    note = DaskBackend.submission_failed(be, ValueError("bad spec"))
    assert note == "submission to the Dask scheduler tcp://127.0.0.1:8786 failed (ValueError: bad spec)"
    assert be.last_error is None


def test_local_pool_submission_failure_note():
    assert ProcessPoolBackend.submission_failed(None, RuntimeError("pool broken")) == \
        "submission failed (RuntimeError: pool broken)"
