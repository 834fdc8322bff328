"""Cancel mid-run of the headon and headon_sweep job kinds (issue 13): they poll should_cancel (the
sweep between chunks of cases, reporting progress after each), so a DELETE frees the worker within
a second or two. Like tests/app/test_jobs.py::test_cancel_running_job_stops_the_worker."""

from __future__ import annotations

import time

import numpy as np
import pytest

from app.jobs.kinds import run_headon_job
from app.jobs.study_kinds import run_headon_sweep
from app.schemas.headon import ARCTIC_EXAMPLE, HeadOnRequest
from app.schemas.sweep import HeadOnSweepRequest
from app.services.headon import headon
from core.studies.sweep import MODAL_CHUNK, MODAL_SHARE
from tests.app.test_jobs import service, wait

#: 400 x 250 = 10^5 cases (7 + 25 chunks, seconds of work in a pool worker) from a small body
BIG = {"case": ARCTIC_EXAMPLE, "parameter": "speed_kn", "values": np.linspace(1.0, 12.0, 400).tolist(),
       "parameter2": "ice.kappa", "values2": np.linspace(0.05, 1.0, 250).tolist()}


class Asks:
    """A should_cancel hook that answers True from its ``k``-th call on; counts the calls."""

    def __init__(self, k: int):
        self.k, self.n = k, 0

    def __call__(self) -> bool:
        self.n += 1
        return self.n >= self.k


def test_headon_sweep_kind_reports_progress_per_chunk_and_stops_at_the_hook():
    """True at the 4th ask: three chunks (of the roots, core.studies.sweep.MODAL_CHUNK cases each)
    computed, the cancelled marker; progress 0, then after each chunk 0.95 x the sweep's fraction
    (MODAL_SHARE x cases done / cases; the last 5 % of the job are the result lists)."""
    req = HeadOnSweepRequest.model_validate(BIG)
    seen = []
    hook = Asks(4)
    assert run_headon_sweep(req, seen.append, hook) == {"cancelled": True}
    assert hook.n == 4
    n = 400 * 250
    assert seen == pytest.approx([0.0] + [0.95 * MODAL_SHARE * k * MODAL_CHUNK / n for k in (1, 2, 3)], rel=1e-15)


def test_headon_sweep_kind_with_a_hook_that_never_fires_gives_the_sync_numbers():
    small = {**BIG, "values": BIG["values"][:3], "values2": BIG["values2"][:2]}
    req = HeadOnSweepRequest.model_validate(small)
    seen = []
    out = run_headon_sweep(req, seen.append, lambda: False)
    from app.services.headon import sweep

    assert out["fmax_normal_mn"] == sweep(req, sync=False)["fmax_normal_mn"]
    assert seen[0] == 0.0 and seen[-1] == pytest.approx(0.95, rel=1e-15)


@pytest.mark.parametrize("k", [1, 2])
def test_headon_kind_stops_before_the_solve_or_before_the_result(k):
    """The hook is asked before the solve (k = 1) and before the result is built (k = 2)."""
    hook = Asks(k)
    assert run_headon_job(HeadOnRequest.model_validate(ARCTIC_EXAMPLE), lambda f: None, hook) == {"cancelled": True}
    assert hook.n == k


def test_headon_kind_with_a_hook_that_never_fires_equals_the_sync_answer():
    req = HeadOnRequest.model_validate(ARCTIC_EXAMPLE)
    hook = Asks(10**9)
    out = run_headon_job(req, lambda f: None, hook)
    assert hook.n == 2 and out["fmax_normal_mn"] == headon(req)["fmax_normal_mn"]


def test_delete_of_a_running_headon_sweep_job_frees_the_worker_within_two_seconds(tmp_path, monkeypatch):
    """A 10^5-case sweep job (three bending modes) on the process pool: once it reports progress,
    DELETE; the worker's chunk returns "stopped" within 2 s of the DELETE (a chunk is about 0.2 s;
    the stop flag is polled every 0.2 s), the progress stays where it was (< 1), no result. Progress
    is reported every 0.5 s, so any reported progress below 1 is taken: on a fast machine the
    one-mode sweep was over (2.8 s) before a report below one half arrived."""
    big = {**BIG, "case": {**BIG["case"], "ship": {**BIG["case"]["ship"], "bending_modes": 3}}}
    with service(tmp_path, monkeypatch, workers=1) as client:
        svc = client.app.state.jobs
        r = client.post("/api/v1/jobs", json={"kind": "headon_sweep", "input": big})
        assert r.status_code == 202, r.text
        loc, job_id = r.headers["location"], r.json()["id"]
        wait(client, loc, lambda j: j["status"] == "running" and 0 < j["progress"] < 1, timeout=60.0)
        run = svc.inflight[job_id]
        t0 = time.monotonic()
        c = client.delete(loc)
        assert c.status_code == 200 and c.json()["status"] == "cancelled"
        out = run.futures[0].result(timeout=10)  # a hang guard; the bound is checked next
        freed = time.monotonic() - t0
        assert out["outcome"] == "stopped", out
        assert freed < 2.0, f"the worker returned {freed:.2f} s after the DELETE"
        frozen = client.get(loc).json()
        time.sleep(1.0)
        again = client.get(loc).json()
        assert again["status"] == "cancelled" and again["progress"] == frozen["progress"] < 1
        assert "result" not in again
