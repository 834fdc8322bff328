"""Background jobs through the API (issue 6): progress, cancel, limits, validation, pagination, keys."""

from __future__ import annotations

import time
from contextlib import contextmanager

import pytest
from fastapi.testclient import TestClient

from app.schemas.headon import ARCTIC_EXAMPLE
from app.schemas.shoulder import SHOULDER_EXAMPLE
from app.settings import get_settings


def shoulder(duration_s: float = 10.0, dt_s: float = 0.005, **over) -> dict:
    return {**SHOULDER_EXAMPLE, "simulation": {"dt_s": dt_s, "duration_s": duration_s}, **over}


@contextmanager
def service(tmp_path, monkeypatch, **env):
    monkeypatch.setenv("FMAX_DATA_DIR", str(tmp_path))
    monkeypatch.delenv("FMAX_DASK_SCHEDULER", raising=False)
    for k, v in env.items():
        monkeypatch.setenv(f"FMAX_{k.upper()}", str(v))
    get_settings.cache_clear()
    from app.main import create_app

    try:
        with TestClient(create_app()) as client:
            yield client
    finally:
        get_settings.cache_clear()


def wait(client, url, pred, timeout=300.0, headers=None):  # the timeout is a hang guard
    t_end = time.monotonic() + timeout
    while True:
        j = client.get(url, headers=headers).json()
        if pred(j):
            return j
        assert time.monotonic() < t_end, f"timed out waiting; last {j}"
        time.sleep(0.1)


def done(j):
    return j["status"] not in ("queued", "running")


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    mp = pytest.MonkeyPatch()
    with service(tmp_path_factory.mktemp("jobs"), mp, workers=2) as c:
        yield c
    mp.undo()


def test_shoulder_progress_grows_to_one_and_result(client):
    r = client.post("/api/v1/jobs", json={"kind": "shoulder", "input": shoulder(20.0)})
    assert r.status_code == 202, r.text
    loc = r.headers["location"]
    job = r.json()
    assert loc == f"/api/v1/jobs/{job['id']}" and job["status"] == "queued" and job["kind"] == "shoulder"
    seen = []
    t_end = time.monotonic() + 600  # a hang guard, not a speed check
    while True:
        j = client.get(loc).json()
        seen.append(j["progress"])
        if done(j):
            break
        assert time.monotonic() < t_end
        time.sleep(0.1)
    assert j["status"] == "succeeded", j
    assert seen == sorted(seen), "progress never decreases"
    assert any(0 < p < 1 for p in seen), seen
    assert j["progress"] == 1.0
    res = j["result"]
    assert {"fmax_mn", "time_of_max_s", "time_history", "ship_motion", "contact_track_hull_m"} <= set(res)
    assert res["fmax_mn"] > 0 and res["estimate"]["fmax_mn"] > 0
    assert res["provenance"]["input_sha256"]
    assert j["queue_wait_s"] >= 0 and j["run_time_s"] > 0 and j["attempt"] == 1


def test_cancel_running_job_stops_the_worker(client):
    svc = client.app.state.jobs
    r = client.post("/api/v1/jobs", json={"kind": "shoulder", "input": shoulder(120.0)})
    loc = r.headers["location"]
    job_id = r.json()["id"]
    wait(client, loc, lambda j: j["status"] == "running" and j["progress"] > 0)
    c = client.delete(loc)
    assert c.status_code == 200 and c.json()["status"] == "cancelled"
    run = svc.inflight.get(job_id) or next((r for r in svc.draining if r.job_id == job_id), None)
    fut = run.futures[0] if run is not None else None
    if fut is not None:  # the worker returns within a stop-flag poll or two
        out = fut.result(timeout=5)
        assert out["outcome"].startswith("stopped"), out
    frozen = client.get(loc).json()
    time.sleep(1.2)
    again = client.get(loc).json()
    assert again["status"] == "cancelled" and again["progress"] == frozen["progress"] < 1
    assert "result" not in again
    # cancelling again returns the job unchanged
    assert client.delete(loc).json()["status"] == "cancelled"


def test_unknown_and_malformed_ids_are_404(client):
    assert client.get("/api/v1/jobs/0b7c2f9e-3f37-4d43-9d0c-2a3b0c6b1f00").status_code == 404
    assert client.get("/api/v1/jobs/not-a-uuid").status_code == 404
    assert client.delete("/api/v1/jobs/0b7c2f9e-3f37-4d43-9d0c-2a3b0c6b1f00").status_code == 404
    assert client.delete("/api/v1/jobs/%27%3B--").status_code == 404


@pytest.mark.parametrize("body, loc", [
    ({"kind": "nope", "input": {}}, ["body", "kind"]),
    ({"kind": "shoulder", "input": {**SHOULDER_EXAMPLE, "ship": {**SHOULDER_EXAMPLE["ship"], "beam_m": -3}}},
     ["body", "input", "ship", "beam_m"]),
    ({"kind": "shoulder", "input": {**SHOULDER_EXAMPLE, "ice": {**SHOULDER_EXAMPLE["ice"], "colour": "blue"}}},
     ["body", "input", "ice", "colour"]),
    ({"kind": "shoulder", "input": shoulder(30.0, dt_s=0.000011)}, ["body", "input", "simulation", "duration_s"]),
    ({"kind": "shoulder", "input": {**SHOULDER_EXAMPLE, "ship": {**SHOULDER_EXAMPLE["ship"], "displacement_t": 9e5,
                                                                  "block_coefficient": None}}},
     ["body", "input", "ship", "displacement_t"]),
    ({"kind": "shoulder_batch", "input": {"cases": [shoulder(2.0), shoulder(3.0)]}}, ["body", "input"]),
    ({"kind": "headon", "input": {"ship": {}}}, ["body", "input", "ship", "length_m"]),
    ({"kind": "shoulder"}, ["body", "input"]),
])
def test_bad_job_input_is_422_naming_the_field(client, body, loc):
    r = client.post("/api/v1/jobs", json=body)
    assert r.status_code == 422, r.text
    locs = [e["loc"] for e in r.json()["detail"]]
    assert any(l[: len(loc)] == loc for l in locs), locs


def test_headon_job_equals_the_synchronous_endpoint(client):
    r = client.post("/api/v1/jobs", json={"kind": "headon", "input": ARCTIC_EXAMPLE})
    j = wait(client, r.headers["location"], done)
    assert j["status"] == "succeeded", j
    sync = client.post("/api/v1/headon", json=ARCTIC_EXAMPLE).json()
    assert j["result"]["fmax_normal_mn"] == pytest.approx(sync["fmax_normal_mn"], rel=1e-12)


def test_shoulder_batch(client):
    cases = [shoulder(4.0, speed_m_s=v) for v in (3.0, 4.0, 5.0)]
    r = client.post("/api/v1/jobs", json={"kind": "shoulder_batch", "input": {"cases": cases}})
    j = wait(client, r.headers["location"], done)
    assert j["status"] == "succeeded", j
    res = j["result"]
    assert res["n_cases"] == 3 and len(res["fmax_mn"]) == 3
    assert res["fmax_mn"][0] < res["fmax_mn"][2]  # faster, harder
    assert "time_history" not in res["cases"][0]


def test_pagination(client):
    ids = [client.post("/api/v1/jobs", json={"kind": "headon", "input": ARCTIC_EXAMPLE}).json()["id"] for _ in range(5)]
    first = client.get("/api/v1/jobs", params={"limit": 2}).json()
    total = first["total"]
    assert total >= 5 and len(first["items"]) == 2 and first["next_offset"] == 2
    assert [it["id"] for it in first["items"]] == ids[::-1][:2]  # newest first
    assert "result" not in first["items"][0]
    pages, offset = [], 0
    while offset is not None:
        p = client.get("/api/v1/jobs", params={"limit": 3, "offset": offset}).json()
        pages += [it["id"] for it in p["items"]]
        offset = p.get("next_offset")
    assert len(pages) == total == len(set(pages))
    assert client.get("/api/v1/jobs", params={"limit": 0}).status_code == 422
    assert client.get("/api/v1/jobs", params={"status": "bogus"}).status_code == 422
    for i in ids:
        wait(client, f"/api/v1/jobs/{i}", done)


def test_concurrency_and_queue_wait_six_jobs_two_workers(client, capsys):
    """The measurement of the issue: 6 jobs on 2 workers; concurrent runs and queue waits."""
    time.sleep(0.5)
    ids = [client.post("/api/v1/jobs", json={"kind": "shoulder", "input": shoulder(8.0)}).json()["id"] for _ in range(6)]
    jobs = [wait(client, f"/api/v1/jobs/{i}", done) for i in ids]
    assert all(j["status"] == "succeeded" for j in jobs)
    st = client.app.state.jobs.store
    rows = [st.get(i) for i in ids]
    events = sorted([(r.started_at, 1) for r in rows] + [(r.finished_at, -1) for r in rows])
    conc = peak = 0
    for _, d in events:
        conc += d
        peak = max(peak, conc)
    waits = [r.started_at - r.created_at for r in rows]
    runs = [r.finished_at - r.started_at for r in rows]
    with capsys.disabled():
        print(f"\n[jobs] 6 jobs, workers=2: peak concurrent {peak}; queue wait s "
              f"{', '.join(f'{w:.2f}' for w in waits)}; run s {', '.join(f'{r:.2f}' for r in runs)}; "
              f"makespan {max(r.finished_at for r in rows) - min(r.created_at for r in rows):.2f} s")
    # Two pool processes ran all six jobs, two at a time. The recorded intervals can overlap by 3 for a few
    # milliseconds: the service records a job's finished_at when it drains the result, which may come just
    # after it dispatched the next job to the freed process, so the count of records is not the measure.
    assert len({r.worker for r in rows}) == 2, [r.worker for r in rows]
    assert peak >= 2
    assert max(waits) > min(runs)  # the last ones waited for a free worker


def test_queue_limit_429_and_wall_time(tmp_path, monkeypatch):
    with service(tmp_path, monkeypatch, workers=1, max_queued_jobs=2, job_wall_time_s=1.5) as c:
        codes = [c.post("/api/v1/jobs", json={"kind": "shoulder", "input": shoulder(60.0)}) for _ in range(4)]
        statuses = [r.status_code for r in codes]
        assert statuses[-1] == 429, statuses
        assert statuses[:2] == [202, 202]
        assert "queue" in codes[-1].json()["detail"] and codes[-1].headers.get("retry-after")
        first = c.get(codes[0].headers["location"]).json()
        j = wait(c, codes[0].headers["location"], done, timeout=20)
        assert j["status"] == "failed" and "wall-time limit" in j["error"], (first, j)
        assert j["run_time_s"] < 6


def test_api_keys_scope_jobs_to_their_owner(tmp_path, monkeypatch):
    with service(tmp_path, monkeypatch, api_keys="alpha-key, beta-key", workers=1) as c:
        body = {"kind": "headon", "input": ARCTIC_EXAMPLE}
        assert c.post("/api/v1/jobs", json=body).status_code == 401
        assert c.post("/api/v1/jobs", json=body, headers={"X-API-Key": "wrong"}).status_code == 401
        a = {"X-API-Key": "alpha-key"}
        b = {"X-API-Key": "beta-key"}
        r = c.post("/api/v1/jobs", json=body, headers=a)
        assert r.status_code == 202
        url = r.headers["location"]
        assert c.get(url).status_code == 401
        assert c.get(url, headers=b).status_code == 404
        assert c.delete(url, headers=b).status_code == 404
        assert c.get("/api/v1/jobs", headers=b).json()["total"] == 0
        assert c.get("/api/v1/jobs", headers=a).json()["total"] == 1
        j = wait(c, url, done, headers=a)
        assert j["status"] == "succeeded" and "alpha" not in j["owner"]


def test_html_form_estimate_job_page_and_report(client):
    form = client.get("/shoulder")
    assert form.status_code == 200 and 'name="ship.length_m"' in form.text and 'name="simulation.method"' in form.text
    est = client.get("/shoulder", params={"ship.length_m": "100", "ship.beam_m": "13.33", "ship.draught_m": "5",
                                          "ship.block_coefficient": "0.8", "ship.waterline_angle_deg": "40",
                                          "ship.normal_frame_angle_deg": "75", "ice.floe_radius_m": "50",
                                          "ice.thickness_m": "3", "ice.crushing_pressure_kpa": "100", "speed_m_s": "5"})
    assert est.status_code == 200 and 'id="estimate-fmax"' in est.text
    bad = client.post("/shoulder/jobs", data={"ship.length_m": "abc"})
    assert bad.status_code == 422 and "not a number" in bad.text
    fields = {"ship.length_m": "100", "ship.beam_m": "13.33", "ship.draught_m": "5", "ship.block_coefficient": "0.8",
              "ship.waterline_angle_deg": "40", "ship.normal_frame_angle_deg": "75", "ice.floe_radius_m": "50",
              "ice.thickness_m": "3", "ice.crushing_pressure_kpa": "100", "speed_m_s": "5", "simulation.duration_s": "6"}
    r = client.post("/shoulder/jobs", data=fields, follow_redirects=False)
    assert r.status_code == 303 and r.headers["location"].startswith("/jobs/")
    page = client.get(r.headers["location"])
    job_id = r.headers["location"].rsplit("/", 1)[1]
    if "data-active=\"true\"" in page.text:
        assert '<meta http-equiv="refresh"' in page.text and "/api/v1/jobs/" in page.text and "<progress" in page.text
    wait(client, f"/api/v1/jobs/{job_id}", done)
    rep = client.get(f"/jobs/{job_id}").text
    # force, motions, bow track + the 3D view's plan and profile at the peak (issue 16)
    assert rep.count("<svg") == 4 and 'id="fmax-3d"' in rep and 'id="fmax-1d"' in rep
    assert 'http-equiv="refresh"' not in rep and "input_sha256" in rep and "ship.length_m" in rep
    assert "<script" not in rep.split("</svg>")[-1]  # no polling once finished
    missing = client.get("/jobs/<script>alert(1)</script>")
    assert missing.status_code == 404 and "<script>alert" not in missing.text


def test_per_owner_quota_429_leaves_other_owners_free(tmp_path, monkeypatch):
    """Issue 9: a key with max_active_jobs_per_owner queued or running jobs gets 429; another key does not."""
    with service(tmp_path, monkeypatch, api_keys="alpha-key,beta-key", workers=1, max_active_jobs_per_owner=2,
                 job_wall_time_s=2) as c:
        a, b = {"X-API-Key": "alpha-key"}, {"X-API-Key": "beta-key"}
        body = {"kind": "shoulder", "input": shoulder(60.0)}
        codes = [c.post("/api/v1/jobs", json=body, headers=a).status_code for _ in range(3)]
        assert codes == [202, 202, 429]
        r = c.post("/api/v1/jobs", json=body, headers=b)
        assert r.status_code == 202
        assert "quota" in c.post("/api/v1/jobs", json=body, headers=a).json()["detail"]
