"""GET /api/v1/jobs/{id}/motion (issue 16): the poses behind the 3D view agree with the stored
result, the earth-frame mapping follows docs/theory-shoulder.md sections 1 and 3, and the errors
are 404 / 409 / 422. One short shoulder run (3 s simulated, R = 15 m, h = 1 m, 3 m/s: its Fmax is at
2.675 s, between two of the 50 stored samples), a 2-case batch and a 2-value sweep of it."""

from __future__ import annotations

import copy
import math
import time
from contextlib import contextmanager

import numpy as np
import pytest
from fastapi.testclient import TestClient

from app.schemas.headon import ARCTIC_EXAMPLE
from app.schemas.shoulder import SHOULDER_EXAMPLE
from app.settings import get_settings


def short_case(max_points: int = 50, duration_s: float = 3.0) -> dict:
    d = copy.deepcopy(SHOULDER_EXAMPLE)
    d["ice"].update(floe_radius_m=15, thickness_m=1)
    d["speed_m_s"] = 3
    d["simulation"] = {"dt_s": 0.005, "duration_s": duration_s, "max_points": max_points}
    return d


@contextmanager
def service(tmp_path, monkeypatch):
    monkeypatch.setenv("FMAX_DATA_DIR", str(tmp_path))
    monkeypatch.delenv("FMAX_DASK_SCHEDULER", raising=False)
    monkeypatch.delenv("FMAX_API_KEYS", raising=False)
    monkeypatch.setenv("FMAX_WORKERS", "2")
    get_settings.cache_clear()
    from app.main import create_app

    try:
        with TestClient(create_app()) as client:
            yield client
    finally:
        get_settings.cache_clear()


def finished(client, loc: str, timeout_s: float = 240.0) -> dict:
    t_end = time.monotonic() + timeout_s
    while True:
        j = client.get(loc).json()
        if j["status"] not in ("queued", "running"):
            return j
        assert time.monotonic() < t_end, f"job did not finish: {j}"
        time.sleep(0.1)


@pytest.fixture(scope="module")
def jobs(tmp_path_factory):
    mp = pytest.MonkeyPatch()
    with service(tmp_path_factory.mktemp("motion"), mp) as c:
        subs = {
            "shoulder": {"kind": "shoulder", "input": short_case()},
            "batch": {"kind": "shoulder_batch", "input": {"cases": [short_case(), {**short_case(), "speed_m_s": 4}]}},
            "sweep": {"kind": "shoulder_sweep", "input": {"case": short_case(), "parameter": "speed_m_s", "values": [3, 4]}},
            "headon": {"kind": "headon", "input": ARCTIC_EXAMPLE},
        }
        locs = {}
        for k, body in subs.items():
            r = c.post("/api/v1/jobs", json=body)
            assert r.status_code == 202, r.text
            locs[k] = r.headers["location"]
        out = {k: finished(c, loc) for k, loc in locs.items()}
        for k, j in out.items():
            assert j["status"] == "succeeded", (k, j)
        yield c, out
    mp.undo()


def motion(client, job, **q):
    return client.get(f"/api/v1/jobs/{job['id']}/motion", params=q)


def test_motion_peak_force_equals_the_jobs_fmax_exactly(jobs):
    c, j = jobs
    res = j["shoulder"]["result"]
    # the stored 50-sample history steps over the peak: its largest sample is below fmax_mn
    assert max(res["time_history"]["force_mn"]) < res["fmax_mn"]
    m = motion(c, j["shoulder"]).json()
    i = m["peak_index"]
    assert m["contact"]["force_mn"][i] == res["fmax_mn"]  # the stored number itself
    assert max(m["contact"]["force_mn"]) == res["fmax_mn"]
    assert m["time_s"][i] == res["time_of_max_s"] == pytest.approx(2.675, abs=1e-12)
    assert m["fmax_mn"] == res["fmax_mn"]
    assert m["time_s"] == sorted(m["time_s"]) and m["n_samples"] == len(m["time_s"]) == len(res["time_history"]["time_s"]) + 1


def test_motion_ship_poses_are_the_stored_ship_motion(jobs):
    c, j = jobs
    res = j["shoulder"]["result"]
    m = motion(c, j["shoulder"]).json()
    i = m["peak_index"]
    keep = [k for k in range(m["n_samples"]) if k != i]  # the inserted peak sample aside
    for ours, stored in (("x_m", "surge_m"), ("y_m", "sway_m"), ("z_m", "heave_m"), ("roll_deg", "roll_deg"),
                         ("pitch_deg", "pitch_deg"), ("yaw_deg", "yaw_deg")):
        assert [m["ship"][ours][k] for k in keep] == res["ship_motion"][stored]
        assert m["ship"][ours][i] == res["peak_pose"]["ship_motion"][stored]


def test_motion_contact_point_is_ship_pose_applied_to_the_hull_point(jobs):
    """c_earth = r_ship + R(roll, pitch, yaw) c_hull with core's rotation_matrix (eqs 88-90); 1e-9 m."""
    from core.shoulder.geometry import rotation_matrix

    c, j = jobs
    m = motion(c, j["shoulder"]).json()
    s, ct = m["ship"], m["contact"]
    checked = 0
    for k in range(m["n_samples"]):
        if ct["x_hull_m"][k] is None:
            assert ct["x_m"][k] is None and ct["force_mn"][k] == 0.0
            continue
        R = rotation_matrix(*np.radians([s["roll_deg"][k], s["pitch_deg"][k], s["yaw_deg"][k]]))
        want = np.array([s["x_m"][k], s["y_m"][k], s["z_m"][k]]) + R @ np.array([ct["x_hull_m"][k], ct["y_hull_m"][k], ct["z_hull_m"][k]])
        assert np.allclose([ct["x_m"][k], ct["y_m"][k], ct["z_m"][k]], want, rtol=0, atol=1e-9)
        checked += 1
    assert checked > 10


def test_motion_floe_pose_maps_u_w_phi_to_the_earth_frame(jobs):
    """Floe CG = r_ice(0) + u e_u + w z and axis a = cos(Phi) z + sin(Phi) e_u (theory-shoulder 3);
    the axis from the reported roll/pitch/yaw (R_z R_y R_x) to 1e-12."""
    from core.shoulder.geometry import rotation_matrix

    c, j = jobs
    m = motion(c, j["shoulder"]).json()
    f, eu = m["floe"], np.array(m["floe_axis_u"])
    cg0 = np.array([f["x_m"][0], f["y_m"][0], f["z_m"][0]]) - f["u_m"][0] * eu - np.array([0, 0, f["w_m"][0]])
    assert f["u_m"][0] == 0.0 and f["w_m"][0] == 0.0  # at rest at t = 0
    moved = 0
    for k in range(m["n_samples"]):
        cg = cg0 + f["u_m"][k] * eu + np.array([0.0, 0.0, f["w_m"][k]])
        assert np.allclose([f["x_m"][k], f["y_m"][k], f["z_m"][k]], cg, rtol=0, atol=1e-9)
        phi = math.radians(f["pitch_dof_deg"][k])
        a_model = math.cos(phi) * np.array([0.0, 0.0, 1.0]) + math.sin(phi) * eu
        R = rotation_matrix(*np.radians([f["roll_deg"][k], f["pitch_deg"][k], f["yaw_deg"][k]]))
        assert np.allclose(R @ np.array([0.0, 0.0, 1.0]), a_model, rtol=0, atol=1e-12)
        moved += abs(phi) > 1e-6
    assert moved > 0, "the floe pitched in this run"


def test_motion_hull_is_the_models_wedge_bow(jobs):
    """Waterline section: stem at L/2 on the centreline, shoulder at L/2 - (B/2)/tan(alpha), z = T - KG."""
    c, j = jobs
    m = motion(c, j["shoulder"]).json()
    h, ship = m["hull"], SHOULDER_EXAMPLE["ship"]
    wl = next(s for s in h["sections"] if s["name"] == "waterline")
    L, B, a = ship["length_m"], ship["beam_m"], math.radians(ship["waterline_angle_deg"])
    assert wl["points_m"][-1] == pytest.approx([L / 2, 0.0], abs=1e-12)
    assert wl["points_m"][-2] == pytest.approx([L / 2 - B / 2 / math.tan(a), B / 2], abs=1e-12)
    assert wl["z_m"] == pytest.approx(h["draught_m"] - h["kg_m"], abs=1e-12) == m["water_z_m"]
    keel = next(s for s in h["sections"] if s["name"] == "keel")
    # the plate: the keel's stem is aft of the waterline's by T tan(beta_n)/sin(alpha)
    shift = h["draught_m"] * math.tan(math.radians(h["normal_frame_angle_from_vertical_deg"])) / math.sin(a)
    assert keel["points_m"][-1][0] == pytest.approx(max(L / 2 - shift, -0.45 * L), abs=1e-9)


def test_motion_of_batch_and_sweep_runs_by_index(jobs):
    c, j = jobs
    for job, fmax in ((j["batch"], j["batch"]["result"]["fmax_mn"]), (j["sweep"], j["sweep"]["result"]["fmax_mn"])):
        for run in (0, 1):
            m = motion(c, job, run=run).json()
            assert m["run"] == run and m["contact"]["force_mn"][m["peak_index"]] == fmax[run]
        assert fmax[1] > fmax[0]  # 4 m/s hits harder than 3 m/s
    # the batch's run 0 is the single job's case: same peak, bit for bit (batch == single)
    single = motion(c, j["shoulder"]).json()
    b0 = motion(c, j["batch"], run=0).json()
    assert b0["contact"]["force_mn"][b0["peak_index"]] == single["contact"]["force_mn"][single["peak_index"]]
    assert b0["ship"]["roll_deg"][b0["peak_index"]] == single["ship"]["roll_deg"][single["peak_index"]]


@pytest.mark.parametrize("kind,params,field", [("batch", {}, "run"), ("batch", {"run": 2}, "run"),
                                               ("sweep", {"run": 7}, "run"), ("shoulder", {"run": 1}, "run")])
def test_motion_bad_run_index_is_422_naming_run(jobs, kind, params, field):
    c, j = jobs
    r = motion(c, j[kind], **params)
    assert r.status_code == 422, r.text
    assert r.json()["detail"][0]["loc"] == ["query", field]


def test_motion_negative_run_is_422(jobs):
    c, j = jobs
    assert motion(c, j["batch"], run=-1).status_code == 422


def test_motion_unknown_job_is_404(jobs):
    c, _ = jobs
    assert c.get("/api/v1/jobs/00000000-0000-4000-8000-000000000000/motion").status_code == 404
    assert c.get("/api/v1/jobs/not-a-uuid/motion").status_code == 404


def test_motion_of_a_headon_job_is_409_with_a_json_error(jobs):
    c, j = jobs
    r = motion(c, j["headon"])
    assert r.status_code == 409 and r.headers["content-type"].startswith("application/json")
    assert "headon" in r.json()["detail"]


def test_motion_of_an_unfinished_job_is_409(jobs):
    c, _ = jobs
    r = c.post("/api/v1/jobs", json={"kind": "shoulder", "input": short_case(duration_s=600.0)})
    loc = r.headers["location"]
    try:
        m = c.get(loc + "/motion")
        status = c.get(loc).json()["status"]
        assert status in ("queued", "running")  # a 600 s run cannot have finished
        assert m.status_code == 409 and "motion exists once it has succeeded" in m.json()["detail"]
    finally:
        c.delete(loc)


def test_motion_is_decimated_keeping_the_peak_sample(jobs):
    from app.services.motion import _histories, motion_of

    _, j = jobs
    res, inp = j["shoulder"]["result"], j["shoulder"]["input"]
    m = motion_of(inp, res, _histories(res), max_samples=20)
    assert m["n_samples"] <= 20
    assert m["time_s"][0] == 0.0 and m["time_s"][-1] == res["time_history"]["time_s"][-1]
    assert m["contact"]["force_mn"][m["peak_index"]] == res["fmax_mn"]


def test_motion_warns_beyond_15_deg_roll_and_not_below(jobs):
    from app.services.motion import _histories, motion_of

    _, j = jobs
    res, inp = copy.deepcopy(j["shoulder"]["result"]), j["shoulder"]["input"]
    base = motion_of(inp, res, _histories(res))
    assert base["max_roll_deg"] < 15 and not any("rolls" in w for w in base["warnings"])
    res["ship_motion"]["roll_deg"] = [2.0 * r for r in res["ship_motion"]["roll_deg"]]
    res["ship_motion"]["roll_deg"][5] = 16.0
    m = motion_of(inp, res, _histories(res))
    assert any("rolls 16.0 deg, beyond 15 deg" in w for w in m["warnings"])


def test_motion_warns_when_the_peak_is_aft_of_the_shoulder(jobs):
    from app.services.motion import _histories, motion_of

    _, j = jobs
    res, inp = copy.deepcopy(j["shoulder"]["result"]), j["shoulder"]["input"]
    m = motion_of(inp, res, _histories(res))
    x_peak, x_sh = res["peak_pose"]["contact_hull_m"]["x"], m["hull"]["shoulder_x_m"]
    aft = [w for w in m["warnings"] if "aft of the shoulder" in w]
    assert bool(aft) == (x_peak < x_sh)
    res["peak_pose"]["contact_hull_m"]["x"] = x_sh - 1.5
    m2 = motion_of(inp, res, _histories(res))
    assert any("1.50 m aft of the shoulder" in w for w in m2["warnings"])


def test_job_page_has_the_3d_view_and_its_svg_fallback(jobs):
    c, j = jobs
    html = c.get(f"/jobs/{j['shoulder']['id']}").text
    assert 'id="view3d-canvas"' in html and f'data-motion-url="/api/v1/jobs/{j["shoulder"]["id"]}/motion"' in html
    assert '<script type="module" src="/static/web/view3d.js"></script>' in html
    fig = html[html.index('id="plot-peak-geometry"'):]
    assert "<svg" in fig[:400] and "plan at t = 2.675 s" in fig
    for name in ("view3d.js", "vendor/three/three.module.min.js", "vendor/three/OrbitControls.js", "vendor/three/LICENSE"):
        r = c.get(f"/static/web/{name}")
        assert r.status_code == 200, name
    assert "from './three.module.min.js'" in c.get("/static/web/vendor/three/OrbitControls.js").text


def test_peak_pose_of_a_batch_is_bit_for_bit_the_single_runs():
    """The peak pose recorded by the RK4 batch equals the single run's (and Fmax is unchanged)."""
    from app.convert import shoulder_case
    from app.schemas.shoulder import ShoulderRequest
    from core.shoulder import simulate, simulate_batch

    cases = [shoulder_case(ShoulderRequest.model_validate({**short_case(), "speed_m_s": v})) for v in (3, 4)]
    one = simulate(cases[1], dt_s=0.005, duration_s=1.5, max_points=50)
    both = simulate_batch(cases, dt_s=0.005, duration_s=1.5, max_points=50)
    assert both[1].fmax_n == one.fmax_n and both[1].time_of_max_s == one.time_of_max_s
    for k in ("peak_ship_motion", "peak_floe_motion", "peak_contact_point_hull_m"):
        assert np.array_equal(getattr(both[1], k), getattr(one, k)), k
