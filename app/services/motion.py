"""The motion of a finished shoulder run in the earth frame, for the 3D view (issue 16):
``GET /api/v1/jobs/{id}/motion`` and the job page.

Sources, all stored in the job's result (nothing is recomputed):

- ``shoulder`` job: the result's histories (``time_history``, ``ship_motion``, ``floe_motion``,
  ``contact_track_hull_m``) plus ``peak_pose``, the poses at the step of Fmax recorded at full
  resolution by the RK4 (a decimated history may step over the peak);
- ``shoulder_batch`` job, run ``i``: ``cases[i]`` (its histories when ``include_histories``, else
  its compact ``motion`` block);
- ``shoulder_sweep`` job, run ``i``: ``motion[i]``.

Frames (docs/theory-shoulder.md section 1): earth axes with the origin at the ship's CG at t = 0,
x forward, y to port, z up. Ship pose = (surge, sway, heave) and R = R_z(yaw) R_y(pitch) R_x(roll).
The floe has 3 DOF (u, w, Phi; section 3): CG = r_ice(0) + u e_u + w z, and its attitude is the
rotation by Phi about e_Phi = z x e_u; that rotation is given as roll/pitch/yaw angles of the same
convention as the ship (R_z R_y R_x), so one formula places both bodies. The contact point is
stored in hull axes and mapped to earth axes as c = r_ship + R_ship c_hull.
"""

from __future__ import annotations

import math

import numpy as np

from app.convert import shoulder_case
from app.services.jobs import read_job

ROLL_LIMIT_DEG = 15.0  #: beyond this the linear, uncoupled roll restoring of eq 71 is stretched (warning)
MAX_SAMPLES = 2000  #: the motion answer has at most this many samples (the peak-force sample is kept)
SHOULDER_KINDS = ("shoulder", "shoulder_batch", "shoulder_sweep")
DECK_FREEBOARD_FRACTION = 0.5  #: drawn deck height above the waterline, as a fraction of T (display only)


class MotionUnavailable(Exception):
    """The job exists but has no motion to show (another kind, not finished, nothing stored): 409."""


class MotionRunError(ValueError):
    """A bad ``run`` index (422 naming the field)."""

    def __init__(self, field: str, reason: str):
        super().__init__(f"{field}: {reason}")
        self.field, self.reason = field, reason


# ------------------------------------------------------------------------------ geometry

def _rot(roll: np.ndarray, pitch: np.ndarray, yaw: np.ndarray) -> np.ndarray:
    """R = R_z(yaw) R_y(pitch) R_x(roll), shape (n, 3, 3) [rad]."""
    cf, sf = np.cos(roll), np.sin(roll)
    ct, st = np.cos(pitch), np.sin(pitch)
    cp, sp = np.cos(yaw), np.sin(yaw)
    return np.stack([
        np.stack([cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf], -1),
        np.stack([sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf], -1),
        np.stack([-st, ct * sf, ct * cf], -1),
    ], -2)


def _axis_rotation(axis: tuple[float, float, float], angle: np.ndarray) -> np.ndarray:
    """Rotation by ``angle`` [rad] about the unit ``axis`` (Rodrigues), shape (n, 3, 3)."""
    k = np.asarray(axis, dtype=float)
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    c, s = np.cos(angle)[:, None, None], np.sin(angle)[:, None, None]
    return np.eye(3) + s * K + (1.0 - c) * (K @ K)


def _euler_zyx(R: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(roll, pitch, yaw) [rad] with R = R_z(yaw) R_y(pitch) R_x(roll)."""
    pitch = -np.arcsin(np.clip(R[:, 2, 0], -1.0, 1.0))
    roll = np.arctan2(R[:, 2, 1], R[:, 2, 2])
    yaw = np.arctan2(R[:, 1, 0], R[:, 0, 0])
    return roll, pitch, yaw


def hull_geometry(case) -> dict:
    """The hull the model used (docs/theory-shoulder.md section 4), body axes from the CG [m, deg]:
    a wedge bow (stem at x = L/2 on the centreline, waterline entrance angle alpha) whose sides are
    the bow plate (normal frame angle beta_n from the vertical, so each level's waterline is the
    design waterline offset outward by (z - z_wl) tan beta_n), and a wall-sided parallel body of
    breadth B to a square stern at x = -L/2. ``sections``: port half-outlines [[x, y], ...] from the
    stern to the stem at the keel, the waterline and a deck drawn at z_wl + 0.5 T (the deck height is
    display only; the model has no freeboard)."""
    from core.shoulder.derived import case_geometry

    sd, _, pg = case_geometry(case)
    L, B, T = case.length_m, case.beam_m, case.draught_m
    a, b = case.waterline_angle_rad, pg.beta_vertical_rad
    z_wl = pg.waterline_z_m
    sections = []
    for name, dz in (("keel", -T), ("waterline", 0.0), ("deck", DECK_FREEBOARD_FRACTION * T)):
        shift = dz * math.tan(b) / math.sin(a)
        x_stem = max(0.5 * L + shift, -0.45 * L)
        x_sh = min(max(0.5 * L + shift - 0.5 * B / math.tan(a), -0.5 * L), x_stem)
        sections.append({"name": name, "z_m": z_wl + dz,
                         "points_m": [[-0.5 * L, 0.0], [-0.5 * L, 0.5 * B], [x_sh, 0.5 * B], [x_stem, 0.0]]})
    return {
        "length_m": L, "beam_m": B, "draught_m": T, "kg_m": sd.kg_m, "waterline_z_m": z_wl,
        "waterline_angle_deg": math.degrees(a), "normal_frame_angle_deg": math.degrees(case.normal_frame_angle_rad),
        "normal_frame_angle_from_vertical_deg": math.degrees(b), "beta_convention": case.beta_convention,
        "stem_x_m": 0.5 * L, "shoulder_x_m": pg.shoulder_x_m,
        "impact_point_m": list(pg.point_body_m), "plate_normal": list(pg.normal_body),
        "sections": sections,
    }


# ------------------------------------------------------------------------------ the runs

def _col(d: dict, key: str) -> np.ndarray:
    return np.array([math.nan if v is None else float(v) for v in d[key]], dtype=float)


def _histories(run: dict) -> dict | None:
    """The run's stored histories (its own keys, or its ``motion`` block), or None."""
    src = run if "time_history" in run and "ship_motion" in run else run.get("motion")
    if not src:
        return None
    th = src.get("time_history") or {"time_s": src.get("time_s"), "force_mn": src.get("force_mn")}
    if th.get("time_s") is None:
        return None
    return {"time_history": th, "ship_motion": src["ship_motion"], "floe_motion": src["floe_motion"],
            "contact_track_hull_m": src.get("contact_track_hull_m"),
            "peak_pose": src.get("peak_pose", run.get("peak_pose"))}


def _select(job, run: int | None) -> tuple[dict, dict, dict]:
    """(run input, run result, histories) of the job's run ``run``."""
    if job.kind not in SHOULDER_KINDS:
        raise MotionUnavailable(f"job {job.id} is a {job.kind!r} job: motion exists only for shoulder, "
                                "shoulder_batch and shoulder_sweep jobs")
    if job.status != "succeeded" or not job.result:
        raise MotionUnavailable(f"job {job.id} is {job.status}: motion exists once it has succeeded")
    res, inp = job.result, job.input_data
    if job.kind == "shoulder":
        if run not in (None, 0):
            raise MotionRunError("run", "a shoulder job has one run: omit run or give 0")
        r_in, r_res = inp, res
    else:
        if job.kind == "shoulder_batch":
            inputs, results = inp["cases"], res.get("cases") or []
        else:
            from app.jobs.study_kinds import ShoulderSweepRequest, shoulder_sweep_requests

            inputs = [r.model_dump(mode="json") for r in shoulder_sweep_requests(ShoulderSweepRequest.model_validate(inp))]
            motions = res.get("motion") or []
            results = [{"fmax_mn": f, "time_of_max_s": t, "max_roll_deg": m, "motion": mo}
                       for f, t, m, mo in zip(res["fmax_mn"], res["time_of_max_s"], res["max_roll_deg"], motions)]
        n = len(inputs)
        if run is None:
            raise MotionRunError("run", f"a {job.kind} job has {n} runs: give ?run=0..{n - 1}")
        if not 0 <= run < n:
            raise MotionRunError("run", f"must be in 0..{n - 1} ({n} runs)")
        if run >= len(results):
            raise MotionUnavailable(f"job {job.id} stored no motion for its runs (it finished before motion was recorded)")
        r_in, r_res = inputs[run], results[run]
    hist = _histories(r_res)
    if hist is None:
        raise MotionUnavailable(f"job {job.id} stored no motion for run {run or 0} (it finished before motion was recorded)")
    return r_in, r_res, hist


def _keep_indices(n: int, max_samples: int, keep: int | None) -> np.ndarray:
    """At most ``max_samples`` evenly spread indices of 0..n-1 with the first, last and ``keep``."""
    if n <= max_samples:
        return np.arange(n)
    idx = np.unique(np.linspace(0, n - 1, num=max_samples - (1 if keep is not None else 0)).round().astype(int))
    if keep is not None:
        idx = np.unique(np.append(idx, keep))
    return idx


def motion_of(run_input: dict, run_result: dict, hist: dict, max_samples: int = MAX_SAMPLES) -> dict:
    """The motion answer of one stored run (see the module docstring for frames and sources)."""
    from app.schemas.shoulder import ShoulderRequest

    case = shoulder_case(ShoulderRequest.model_validate(run_input))
    from core.shoulder.derived import case_geometry

    _, fd, pg = case_geometry(case)
    th, sm, fm = hist["time_history"], hist["ship_motion"], hist["floe_motion"]
    t, f = _col(th, "time_s"), _col(th, "force_mn")
    ship = np.stack([_col(sm, k) for k in ("surge_m", "sway_m", "heave_m", "roll_deg", "pitch_deg", "yaw_deg")], 1)
    floe = np.stack([_col(fm, k) for k in ("u_m", "w_m", "pitch_deg")], 1)
    tr = hist.get("contact_track_hull_m")
    track = (np.stack([_col(tr, k) for k in ("x", "y", "z")], 1) if tr else np.full((t.size, 3), math.nan))
    warnings = list(run_result.get("warnings") or [])
    pk = hist.get("peak_pose")
    i_peak = None
    if pk:
        pk_ship = [pk["ship_motion"][k] for k in ("surge_m", "sway_m", "heave_m", "roll_deg", "pitch_deg", "yaw_deg")]
        pk_floe = [pk["floe_motion"][k] for k in ("u_m", "w_m", "pitch_deg")]
        pk_c = [math.nan if pk["contact_hull_m"][k] is None else pk["contact_hull_m"][k] for k in ("x", "y", "z")]
        j = int(np.searchsorted(t, pk["time_s"]))
        same = j < t.size and abs(t[j] - pk["time_s"]) <= 1e-9 * max(1.0, abs(pk["time_s"]))
        if not same:  # the peak step was not among the stored samples: insert it
            t, f = np.insert(t, j, pk["time_s"]), np.insert(f, j, pk["force_mn"])
            ship, floe, track = np.insert(ship, j, pk_ship, 0), np.insert(floe, j, pk_floe, 0), np.insert(track, j, pk_c, 0)
        else:
            t[j], f[j], ship[j], floe[j], track[j] = pk["time_s"], pk["force_mn"], pk_ship, pk_floe, pk_c
        i_peak = j
    else:
        if f.size and np.nanmax(f) > 0:
            i_peak = int(np.nanargmax(f))
        warnings.append("this job was stored without the pose at Fmax: the view shows the largest stored sample, "
                        "which may be below fmax_mn")
    idx = _keep_indices(t.size, max(2, int(max_samples)), i_peak)
    if i_peak is not None:
        i_peak = int(np.searchsorted(idx, i_peak))
    t, f, ship, floe, track = t[idx], f[idx], ship[idx], floe[idx], track[idx]

    # ship pose (earth) and the contact point c = r + R c_hull
    rs = np.radians(ship[:, 3:6])
    Rs = _rot(rs[:, 0], rs[:, 1], rs[:, 2])
    c_earth = ship[:, 0:3] + np.einsum("nij,nj->ni", Rs, track)
    # floe: CG = r_ice(0) + u e_u + w z; attitude = rotation by Phi about e_Phi
    eu, ephi = np.array(pg.e_u), pg.e_phi
    cg = np.array(pg.floe_cg0_m)[None, :] + floe[:, 0:1] * eu[None, :] + floe[:, 1:2] * np.array([0.0, 0.0, 1.0])[None, :]
    Rf = _axis_rotation(ephi, np.radians(floe[:, 2]))
    fr, fp, fy = _euler_zyx(Rf)

    def lst(a):
        return [None if not math.isfinite(v) else float(v) for v in np.asarray(a, dtype=float)]

    fmax = run_result.get("fmax_mn")
    # warnings: outside the model's assumptions
    if i_peak is not None and math.isfinite(track[i_peak, 0]) and track[i_peak, 0] < pg.shoulder_x_m:
        warnings.append(f"the peak force acts {pg.shoulder_x_m - track[i_peak, 0]:.2f} m aft of the shoulder "
                        f"(x = {track[i_peak, 0]:.2f} m < {pg.shoulder_x_m:.2f} m): the bow plate is taken as unbounded "
                        "there (docs/theory-shoulder.md section 4; option plate_aft_limit)")
    roll_max = float(np.nanmax(np.abs(ship[:, 3]))) if t.size else 0.0
    roll_max = max(roll_max, abs(float(run_result.get("max_roll_deg") or 0.0)))
    if roll_max > ROLL_LIMIT_DEG:
        warnings.append(f"the ship rolls {roll_max:.1f} deg, beyond {ROLL_LIMIT_DEG:g} deg: the linear, uncoupled "
                        "restoring of eq 71 is outside its assumptions (docs/theory-shoulder.md section 2)")
    return {
        "time_s": t.tolist(),
        "ship": {"x_m": ship[:, 0].tolist(), "y_m": ship[:, 1].tolist(), "z_m": ship[:, 2].tolist(),
                 "roll_deg": ship[:, 3].tolist(), "pitch_deg": ship[:, 4].tolist(), "yaw_deg": ship[:, 5].tolist()},
        "floe": {"x_m": cg[:, 0].tolist(), "y_m": cg[:, 1].tolist(), "z_m": cg[:, 2].tolist(),
                 "roll_deg": np.degrees(fr).tolist(), "pitch_deg": np.degrees(fp).tolist(), "yaw_deg": np.degrees(fy).tolist(),
                 "u_m": floe[:, 0].tolist(), "w_m": floe[:, 1].tolist(), "pitch_dof_deg": floe[:, 2].tolist()},
        "contact": {"x_m": lst(c_earth[:, 0]), "y_m": lst(c_earth[:, 1]), "z_m": lst(c_earth[:, 2]),
                    "force_mn": f.tolist(),
                    "x_hull_m": lst(track[:, 0]), "y_hull_m": lst(track[:, 1]), "z_hull_m": lst(track[:, 2])},
        "hull": hull_geometry(case),
        "floe_radius_m": case.floe_radius_m, "floe_thickness_m": case.thickness_m,
        "floe_draught_m": fd.draught_m, "floe_axis_u": list(pg.e_u), "floe_pitch_axis": list(pg.e_phi),
        "water_z_m": pg.waterline_z_m,
        "fmax_mn": fmax, "time_of_max_s": run_result.get("time_of_max_s"),
        "peak_index": i_peak, "n_samples": int(t.size), "max_roll_deg": roll_max,
        "warnings": warnings,
    }


def job_motion(jobs, job_id: str, owner: str, run: int | None = None, max_samples: int = MAX_SAMPLES) -> dict:
    """``GET /api/v1/jobs/{id}/motion``: JobNotFound (404), MotionUnavailable (409), MotionRunError (422)."""
    job = read_job(jobs, job_id, owner)
    r_in, r_res, hist = _select(job, run)
    out = motion_of(r_in, r_res, hist, max_samples)
    out["job_id"], out["kind"], out["run"] = job.id, job.kind, run if run is not None else 0
    return out


def result_motion(job_input: dict, result: dict, max_samples: int = MAX_SAMPLES) -> dict | None:
    """The motion of a stored ``shoulder`` job result (None if it stored no histories)."""
    hist = _histories(result)
    return None if hist is None else motion_of(job_input, result, hist, max_samples)


def peak_geometry(motion: dict, n_rim: int = 72) -> dict:
    """Earth-frame outlines at the Fmax sample (or the last sample without contact), for the SVG plan
    and profile: hull section rings [(n, 3)], the floe's top and bottom rims, the contact track,
    the contact point and the unit plate normal there (the direction of the force on the floe)."""
    i = motion["peak_index"] if motion["peak_index"] is not None else len(motion["time_s"]) - 1
    s, fl, hull = motion["ship"], motion["floe"], motion["hull"]
    Rs = _rot(*(np.radians([[s[k][i]] for k in ("roll_deg", "pitch_deg", "yaw_deg")])))[0]
    r = np.array([s["x_m"][i], s["y_m"][i], s["z_m"][i]])
    rings = []
    for sec in hull["sections"]:
        port = np.array(sec["points_m"], dtype=float)
        stbd = port[::-1] * np.array([1.0, -1.0])
        ring2 = np.vstack([port[1:], stbd[1:-1]])  # stern port, shoulder, stem, shoulder stbd, stern stbd
        pts = np.column_stack([ring2, np.full(len(ring2), sec["z_m"])])
        rings.append({"name": sec["name"], "points": (r + pts @ Rs.T)})
    Rf = _rot(*(np.radians([[fl[k][i]] for k in ("roll_deg", "pitch_deg", "yaw_deg")])))[0]
    cg = np.array([fl["x_m"][i], fl["y_m"][i], fl["z_m"][i]])
    ang = np.linspace(0.0, 2 * math.pi, n_rim, endpoint=False)
    R, h = motion["floe_radius_m"], motion["floe_thickness_m"]
    rims = [cg + np.column_stack([R * np.cos(ang), R * np.sin(ang), np.full(n_rim, dz)]) @ Rf.T for dz in (0.5 * h, -0.5 * h)]
    c = motion["contact"]
    track = np.array([[np.nan if c[k][j] is None else c[k][j] for k in ("x_m", "y_m", "z_m")] for j in range(len(c["x_m"]))])
    n_earth = Rs @ np.array(hull["plate_normal"])
    return {"index": i, "time_s": motion["time_s"][i], "force_mn": c["force_mn"][i], "rings": rings, "floe_rims": rims,
            "track": track, "contact": track[i] if track.size else np.full(3, np.nan), "normal": n_earth,
            "water_z_m": motion["water_z_m"], "fmax_mn": motion["fmax_mn"]}
