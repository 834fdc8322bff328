"""The one place where API units (t, kn, deg, MN, MPa, GPa) become SI for ``core`` and back."""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from datetime import datetime, timezone

import numpy as np

from app import __version__
from app.schemas.common import Provenance
from app.schemas.headon import HeadOnRequest, ShipSpec
from core.constants import KNOT, MN, RHO_W, TONNE
from core.contact import equivalent_stiffness_n_m, keq_from_kappa
from core.headon.analytical import CrushingLaw, HeadOnSolution
from core.headon.system import FloeParams, HeadOnParams, lambda_from_frequency, lambda_from_inertia


def speed_m_s(req) -> float:
    return req.speed_m_s if req.speed_m_s is not None else req.speed_kn * KNOT


def canonical_json(model) -> str:
    """Canonical input JSON (defaults filled, sorted keys, no whitespace): what the sha256 is of."""
    return json.dumps(model.model_dump(mode="json"), sort_keys=True, separators=(",", ":"))


def provenance(model, method: str) -> Provenance:
    return Provenance(
        software="fmax", version=__version__,
        input_sha256=hashlib.sha256(canonical_json(model).encode()).hexdigest(),
        computed_at_utc=datetime.now(timezone.utc).isoformat(timespec="seconds"), method=method,
    )


def ship_lambda(ship: ShipSpec):
    """Hull stiffness lambda from whichever of lambda, EI, f1 the user gave (eq 29; docs/theory.md §9).

    Works on a ShipSpec or on a namespace whose numeric leaves are numpy arrays (sweeps).
    """
    if ship.hull_stiffness_lambda is not None:
        return ship.hull_stiffness_lambda
    if ship.midship_inertia_m4 is not None:
        return lambda_from_inertia(ship.midship_inertia_m4, ship.youngs_modulus_gpa * 1e9, ship.length_m,
                                   ship.waterplane_area_m2, ship.added_mass_heave)
    if ship.first_bending_frequency_hz is not None:
        return lambda_from_frequency(ship.first_bending_frequency_hz, ship.displacement_t * TONNE, ship.waterplane_area_m2)
    return None


def ship_n_modes(ship) -> int:
    """Bending modes: as given, else 1 with a hull stiffness and 0 without (docs/api.md)."""
    has = any(getattr(ship, n) is not None for n in ("hull_stiffness_lambda", "midship_inertia_m4", "first_bending_frequency_hz"))
    return ship.bending_modes if ship.bending_modes is not None else (1 if has else 0)


@dataclass(frozen=True)
class HeadOnInputs:
    params: HeadOnParams
    crushing: CrushingLaw
    mass_distribution: str
    table: tuple | None


def headon_inputs(req: HeadOnRequest) -> HeadOnInputs:
    """HeadOnRequest (or a namespace of the same shape with array leaves, for sweeps) -> SI inputs."""
    ship, ice = req.ship, req.ice
    beta = np.radians(ship.stem_angle_deg)
    alpha = np.radians(ship.waterline_angle_deg)
    k_ice = ice.elastic_stiffness_mn_m * MN
    crushing = CrushingLaw()
    if ice.equivalent_stiffness_mn_m is not None:
        keq = ice.equivalent_stiffness_mn_m * MN
    elif ice.kappa is not None:
        keq = keq_from_kappa(ice.kappa, ship.waterplane_area_m2)
    else:
        c1 = ice.pressure_c1_mpa * MN
        keq = equivalent_stiffness_n_m(c1, alpha, beta, k_ice)  # eqs 11, 38 (C2 = 0.5 linearisation)
        crushing = CrushingLaw(c1_pa=c1, c2=ice.pressure_exponent_c2, elastic_stiffness_n_m=k_ice)
    floe = None
    if ice.floe is not None:
        f = ice.floe
        floe = FloeParams(
            diameter_m=f.diameter_m, thickness_m=f.thickness_m, density_kg_m3=f.density_kg_m3,
            added_mass_surge=f.added_mass_surge, added_mass_heave=f.added_mass_heave,
            ice_sign=1.0 if f.edge_term_sign == "printed" else -1.0,
        )
    lam = ship_lambda(ship)
    n_modes = ship_n_modes(ship)
    params = HeadOnParams(
        length_m=ship.length_m, mass_kg=ship.displacement_t * TONNE, waterplane_area_m2=ship.waterplane_area_m2,
        stem_angle_rad=beta, waterline_angle_rad=alpha, keq_n_m=keq, speed_m_s=speed_m_s(req),
        friction=ice.friction, added_mass_surge=ship.added_mass_surge, added_mass_heave=ship.added_mass_heave,
        pitch_gyradius=ship.pitch_gyradius, waterplane_gyradius=ship.waterplane_gyradius,
        hull_stiffness_lambda=lam if n_modes else None, bending_modes=n_modes, floe=floe,
    )
    md = ship.mass_distribution
    if isinstance(md, str):
        return HeadOnInputs(params, crushing, md, None)
    table = (np.asarray(md.x_over_l, dtype=float), np.asarray(md.mass_t_per_m, dtype=float) * TONNE,
             np.asarray(md.breadth_m, dtype=float))
    return HeadOnInputs(params, crushing, "tabulated", table)


def ensure_finite(obj, path: str = "result"):
    """Raise ArithmeticError (answered as a 422 'not solvable') if a result holds NaN or infinity."""
    if isinstance(obj, float):
        if not np.isfinite(obj):
            raise ArithmeticError(f"{path} is not finite for these inputs")
    elif isinstance(obj, dict):
        for k, v in obj.items():
            ensure_finite(v, f"{path}.{k}")
    elif isinstance(obj, (list, tuple)):
        if obj and isinstance(obj[0], float):
            if not np.all(np.isfinite(np.asarray(obj, dtype=float))):
                raise ArithmeticError(f"{path} is not finite for these inputs")
        else:
            for i, v in enumerate(obj):
                ensure_finite(v, f"{path}[{i}]")
    return obj


def _mn(a) -> list[float]:
    return (np.asarray(a) / MN).tolist()


def headon_result(req: HeadOnRequest, sol: HeadOnSolution) -> dict:
    """HeadOnSolution (SI) -> the HeadOnResult fields (API units)."""
    out = req.output
    h = sol.history(out.history_points)
    modal, sys = sol.modal, sol.system
    order = np.argsort(modal.omega_j[0])
    modes = [
        {"frequency_hz": float(modal.omega_j[0, j] / (2 * np.pi)), "amplitude": float(modal.amplitude_report[0, j]),
         "residue": float(modal.a_j[0, j])}
        for j in order
    ]
    modal_coords = {k.removesuffix("_coordinate"): v.tolist() for k, v in h.items() if k.endswith("_coordinate")}
    env = sol.envelope
    stations = np.linspace(0.0, 1.0, out.girder_stations)
    gx = env.x_over_l
    station_hist = []
    for x in out.station_histories_x_over_l:
        q, m = sol.station_history(x, h["time_s"])
        station_hist.append({"x_over_l": x, "shear_mn": _mn(q), "moment_mnm": _mn(m)})
    props = sol.distribution_properties
    warnings = list(sol.warnings)
    if sol.distribution.kind == "tabulated":
        warnings.append(
            f"tabulated distribution scaled by {sol.distribution.mass_scale:.4f} (mass) and "
            f"{sol.distribution.breadth_scale:.4f} (breadth) to match the displacement and waterplane area"
        )
    if "floe_edge_heave_m" in h:
        f = req.ice.floe
        freeboard = f.thickness_m * (1.0 - f.density_kg_m3 / RHO_W)
        if float(np.max(h["floe_edge_heave_m"])) > freeboard:
            warnings.append(
                "the floe edge is pushed down by more than its freeboard: the bow would start to ride over "
                "the floe, which the linear floe model does not represent"
            )
    return ensure_finite({
        "fmax_normal_mn": sol.fmax_n / MN,
        "fmax_vertical_mn": sol.fmax_vertical_n / MN,
        "time_of_max_s": sol.time_of_max_s,
        "contact_duration_s": sol.contact_duration_s,
        "kappa": float(sys.kappa[0]),
        "equivalent_stiffness_mn_m": float(sys.keq_n_m[0]) / MN,
        "principal_frequency_rad_s": float(sys.omega_rad_s[0]),
        "hull_stiffness_lambda": sol.params.hull_stiffness_lambda,
        "bending_modes": sol.params.bending_modes,
        "modes": modes,
        "rule_formula": {
            "fmax_normal_mn": sol.one_line_fmax_n / MN, "deviation_percent": sol.one_line_deviation_percent,
            "in_validity_range": sol.one_line_in_validity_range,
        },
        "c2_correction": {
            "factor": sol.c2_factor, "fmax_normal_mn": sol.c2_corrected_fmax_n / MN,
            "pressure_exponent_c2": sol.c2_law_exponent,
            "energy_fmax_normal_mn": None if sol.energy_fmax_n is None else sol.energy_fmax_n / MN,
            "energy_fmax_c2_05_mn": None if sol.energy_fmax_c2_05_n is None else sol.energy_fmax_c2_05_n / MN,
        },
        "time_history": {
            "time_s": h["time_s"].tolist(),
            "normal_force_mn": _mn(h["normal_force_n"]),
            "vertical_force_mn": _mn(h["vertical_force_n"]),
            "heave_m": h["heave_m"].tolist(),
            "pitch_deg": np.degrees(h["pitch_rad"]).tolist(),
            "bow_heave_m": h["bow_heave_m"].tolist(),
            "surge_velocity_m_s": h["surge_velocity_m_s"].tolist(),
            "modal_coordinates": modal_coords,
            "floe_edge_heave_m": h["floe_edge_heave_m"].tolist() if "floe_edge_heave_m" in h else None,
            "floe_surge_velocity_m_s": h["floe_surge_velocity_m_s"].tolist() if "floe_surge_velocity_m_s" in h else None,
        },
        "hull_girder": {
            "mass_distribution": sol.distribution.kind,
            "x_over_l": stations.tolist(),
            "shear_max_mn": _mn(np.interp(stations, gx, env.shear_max)),
            "shear_min_mn": _mn(np.interp(stations, gx, env.shear_min)),
            "moment_max_mnm": _mn(np.interp(stations, gx, env.moment_max)),
            "moment_min_mnm": _mn(np.interp(stations, gx, env.moment_min)),
            "end_moment_residual_mnm": env.stern_moment_residual_nm / MN,
            "end_shear_residual_mn": env.stern_shear_residual_n / MN,
            "peak_moment_mnm": env.peak_moment_nm / MN,
            "peak_moment_x_over_l": env.x_over_l_of_peak_moment,
            "peak_shear_mn": env.peak_shear_n / MN,
            "distribution_gyradii": {
                "mass_gyradius": props["mass"]["gyradius"], "mass_centroid_x_over_l": props["mass"]["centroid_x_over_l"],
                "breadth_gyradius": props["breadth"]["gyradius"], "breadth_centroid_x_over_l": props["breadth"]["centroid_x_over_l"],
            },
            "station_histories": station_hist,
        },
        "warnings": warnings,
        "provenance": provenance(req, "analytical residue solution, TP 12734E eqs 12-70"),
    })


def shoulder_case(req):
    """ShoulderRequest (API units) -> core.shoulder.ShoulderCase (SI)."""
    from core.shoulder import ShoulderCase

    s, i, o = req.ship, req.ice, req.options
    p_cr = (i.crushing_pressure_kpa if i.crushing_pressure_kpa is not None else 100.0) * 1e3
    return ShoulderCase(
        length_m=s.length_m, beam_m=s.beam_m, draught_m=s.draught_m,
        waterline_angle_rad=float(np.radians(s.waterline_angle_deg)),
        normal_frame_angle_rad=float(np.radians(s.normal_frame_angle_deg)),
        floe_radius_m=i.floe_radius_m, thickness_m=i.thickness_m, speed_m_s=speed_m_s(req),
        crushing_pressure_pa=p_cr, block_coefficient=s.block_coefficient,
        displacement_kg=None if s.displacement_t is None else s.displacement_t * TONNE,
        ice_density_kg_m3=i.density_kg_m3,
        pressure_c1_pa=None if i.pressure_c1_mpa is None else i.pressure_c1_mpa * MN, pressure_c2=i.pressure_exponent_c2,
        edge=i.edge, edge_angle_rad=float(np.radians(i.edge_angle_deg)),
        approach_angle_rad=float(np.radians(i.approach_angle_deg)), initial_gap_m=i.initial_gap_m,
        beta_convention=o.beta_convention, y_frac=o.impact_point_fraction, plate_aft_limit=o.plate_aft_limit,
        elast_m=o.elastic_layer_m, elastic_layer=o.elastic_layer, area_mode=o.area_mode, thickness_cap=o.thickness_cap,
        friction=o.friction, drag_coefficient=o.drag_coefficient, ship_drag=o.ship_drag, ice_drag=o.ice_drag,
        waterplane_coefficient=s.waterplane_coefficient, kg_m=s.kg_m,
        cx=o.cx, cy=o.cy, cz=o.cz, ci_roll=o.ci_roll, ci_pitch=o.ci_pitch, ci_yaw=o.ci_yaw,
    )


def shoulder_warnings(res) -> list[str]:
    """Cautions about a 3D run that a reviewer should see beside its Fmax."""
    out = []
    if getattr(res, "max_side_depth_ratio", 0.0) > 1.0:
        out.append(
            "the crushed patch grew deeper than the floe thickness (the plate turned nearly vertical with roll): "
            "eq 91 is outside its range; consider options.thickness_cap = true"
        )
    if abs(np.degrees(res.max_roll_rad)) > 20.0:
        out.append(f"maximum roll {np.degrees(res.max_roll_rad):.0f} deg: the linear, uncoupled restoring of eq 71 is stretched")
    return out


def shoulder_result(res) -> dict:
    """core.shoulder.ShoulderResult (SI) -> the JSON result of a 3D shoulder run (API units)."""
    ship = res.ship_motion
    floe = res.floe_motion
    track = res.contact_point_hull_m

    def clean(a):
        return [None if not np.isfinite(v) else float(v) for v in np.asarray(a, dtype=float)]

    return {
        "fmax_mn": res.fmax_n / MN,
        "time_of_max_s": res.time_of_max_s,
        "n_contact_peaks": res.n_contact_peaks,
        "max_penetration_m": res.max_penetration_m,
        "first_peak_mn": None if not np.isfinite(res.first_peak_n) else res.first_peak_n / MN,
        "first_peak_time_s": None if not np.isfinite(res.first_peak_time_s) else res.first_peak_time_s,
        "max_roll_deg": float(np.degrees(res.max_roll_rad)),
        "energy_residual": res.energy_residual,
        "solver": res.solver, "dt_s": res.dt_s, "n_steps": res.n_steps,
        "warnings": shoulder_warnings(res),
        "time_history": {"time_s": res.time_s.tolist(), "force_mn": (res.force_n / MN).tolist()},
        "ship_motion": {
            "surge_m": ship[:, 0].tolist(), "sway_m": ship[:, 1].tolist(), "heave_m": ship[:, 2].tolist(),
            "roll_deg": np.degrees(ship[:, 3]).tolist(), "pitch_deg": np.degrees(ship[:, 4]).tolist(),
            "yaw_deg": np.degrees(ship[:, 5]).tolist(),
        },
        "floe_motion": {"u_m": floe[:, 0].tolist(), "w_m": floe[:, 1].tolist(), "pitch_deg": np.degrees(floe[:, 2]).tolist()},
        "contact_track_hull_m": {"x": clean(track[:, 0]), "y": clean(track[:, 1]), "z": clean(track[:, 2])},
        "peak_pose": shoulder_peak_pose(res),
    }


def _opt(v) -> float | None:
    return float(v) if np.isfinite(v) else None


def shoulder_peak_pose(res) -> dict | None:
    """The poses at the step of Fmax (issue 16), in the units and names of the result's histories:
    ``{"time_s", "force_mn", "ship_motion": {surge_m, ...}, "floe_motion": {u_m, w_m, pitch_deg},
    "contact_hull_m": {x, y, z}}`` (None for a result that did not record them)."""
    if getattr(res, "peak_ship_motion", None) is None:
        return None
    s, f, c = res.peak_ship_motion, res.peak_floe_motion, res.peak_contact_point_hull_m
    return {
        "time_s": res.time_of_max_s, "force_mn": res.fmax_n / MN,
        "ship_motion": {"surge_m": float(s[0]), "sway_m": float(s[1]), "heave_m": float(s[2]),
                        "roll_deg": float(np.degrees(s[3])), "pitch_deg": float(np.degrees(s[4])),
                        "yaw_deg": float(np.degrees(s[5]))},
        "floe_motion": {"u_m": float(f[0]), "w_m": float(f[1]), "pitch_deg": float(np.degrees(f[2]))},
        "contact_hull_m": {"x": _opt(c[0]), "y": _opt(c[1]), "z": _opt(c[2])},
    }


def shoulder_motion_block(res, n_uniform: int = 60, n_contact: int = 60) -> dict:
    """A compact ``motion`` block of one run of a batch or sweep (issue 16): the histories of
    ``shoulder_result`` (time_history, ship_motion, floe_motion, contact_track_hull_m) at about
    ``n_uniform`` evenly spaced stored samples over the run plus ``n_contact`` over the contact
    window (first to last sample with force > 0), and ``peak_pose``."""
    n = res.time_s.size

    def spaced(a: int, b: int, k: int) -> np.ndarray:
        return np.unique(np.linspace(a, b, num=min(k, b - a + 1)).round().astype(int))

    idx = [spaced(0, n - 1, n_uniform)]
    hit = np.nonzero(res.force_n > 0.0)[0]
    if hit.size:
        idx.append(spaced(int(hit[0]), int(hit[-1]), n_contact))
    idx = np.unique(np.concatenate(idx))
    ship, floe, track = res.ship_motion[idx], res.floe_motion[idx], res.contact_point_hull_m[idx]

    def clean(a):
        return [None if not np.isfinite(v) else float(v) for v in np.asarray(a, dtype=float)]

    return {
        "time_s": res.time_s[idx].tolist(), "force_mn": (res.force_n[idx] / MN).tolist(),
        "ship_motion": {
            "surge_m": ship[:, 0].tolist(), "sway_m": ship[:, 1].tolist(), "heave_m": ship[:, 2].tolist(),
            "roll_deg": np.degrees(ship[:, 3]).tolist(), "pitch_deg": np.degrees(ship[:, 4]).tolist(),
            "yaw_deg": np.degrees(ship[:, 5]).tolist(),
        },
        "floe_motion": {"u_m": floe[:, 0].tolist(), "w_m": floe[:, 1].tolist(), "pitch_deg": np.degrees(floe[:, 2]).tolist()},
        "contact_track_hull_m": {"x": clean(track[:, 0]), "y": clean(track[:, 1]), "z": clean(track[:, 2])},
        "peak_pose": shoulder_peak_pose(res),
    }
