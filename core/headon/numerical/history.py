"""History arrays of a numerical ram (forces eq 13, indentation, crushing, bow motion eq 30) [SI]."""

from __future__ import annotations

import numpy as np

from .contact import load_force_n

__all__ = ["history_dict", "cos_stem"]


def history_dict(dof, q, qd, t, dmax, up, a, expo, k, crushing, regime=None):
    """History arrays from coordinates q, q' (m, K) at times t (m,) [SI]."""
    s = dof.s[0]
    delta = q @ s
    load = load_force_n(delta, a, expo, k)
    if crushing == "two-way":
        force = load
        crush = np.where(delta > 0, delta - force / k, 0.0)
    else:
        elastic = k * (delta - up)
        force = np.where(delta > up, np.minimum(elastic, load), 0.0)
        if regime is not None:  # exact regime of the adaptive segment
            force = np.where(regime == "free", 0.0, np.where(regime == "elastic", np.maximum(elastic, 0.0), force))
        crush = np.where(force > 0, delta - force / k, up)
        crush = np.maximum(crush, up)
    labels = dof.labels
    out = {
        "time_s": t,
        "normal_force_n": force,
        "vertical_force_n": dof.g_mu1[0] * force,  # eq 13
        "longitudinal_force_n": -dof.g_mu2[0] * force,
        "indentation_m": delta,
        "crush_depth_m": crush,
        "max_indentation_m": dmax,
        "surge_velocity_m_s": qd[:, dof.surge],
        "surge_m": q[:, dof.surge],
    }
    x_c = float(dof.length_m[0]) / 2.0
    bow = np.zeros_like(t)
    if "heave" in labels:
        out["heave_m"] = q[:, labels.index("heave")]
        out["pitch_rad"] = q[:, labels.index("pitch")]
        bow = out["heave_m"] + x_c * out["pitch_rad"]
        out["bow_rigid_heave_m"] = bow.copy()
    else:
        out["bow_rigid_heave_m"] = q[:, labels.index("bow_heave")]
        bow = out["bow_rigid_heave_m"].copy()
    for i, lab in enumerate(labels):
        if lab.startswith("mode"):
            out[f"{lab}_coordinate"] = q[:, i]
            bow = bow + (-s[i] / cos_stem(dof)) * q[:, i]  # w_nc eta_n
    out["bow_heave_m"] = bow  # u_z of eq 30
    if "floe" in labels:
        out["floe_edge_heave_m"] = q[:, labels.index("floe")]
        out["floe_surge_velocity_m_s"] = qd[:, dof.floe_surge]
    return out


def cos_stem(dof):
    """cos(beta) of the first case, from the heave (or bow-heave) coordinate's bow factor [-]."""
    return float(-dof.s[0, dof.labels.index("heave" if "heave" in dof.labels else "bow_heave")])
