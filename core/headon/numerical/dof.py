"""Degrees of freedom of the numerical ram (docs/theory.md §6; eqs 3, 12, 16, 22-37) and its time scales [SI]."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from core.errors import PhysicalInputError
from core.headon.system import HeadOnParams, build_system

__all__ = ["Dof", "build_dof", "bounce_period_s", "fastest_period_s"]


@dataclass(frozen=True)
class Dof:
    """Normalised oscillators for a batch: arrays (n, K). ``roles`` name the coordinates."""

    labels: tuple[str, ...]
    omega2: np.ndarray
    gain: np.ndarray
    s: np.ndarray
    v0: np.ndarray  # initial velocity of each coordinate (n, K)
    g_mu1: np.ndarray
    g_mu2: np.ndarray
    length_m: np.ndarray
    surge: int
    floe_surge: int | None
    stiffness_sum: np.ndarray  # sum_k -gain_k s_k = sum(-f_k g_k / m_k) [1/kg]


def build_dof(params: HeadOnParams, bow_dof: str = "separate") -> Dof:
    """Degrees of freedom of docs/theory.md §6 from :func:`build_system` (eqs 3, 12, 16, 22-37) [omega2 1/s^2, gain 1/kg]."""
    if bow_dof not in ("separate", "combined"):
        raise PhysicalInputError("bow_dof", "bow_dof must be 'separate' or 'combined'")
    sys_ = build_system(params)
    n = sys_.n_cases
    beta = np.broadcast_to(np.atleast_1d(np.asarray(params.stem_angle_rad, dtype=float)), (n,))
    length = np.broadcast_to(np.atleast_1d(np.asarray(params.length_m, dtype=float)), (n,))
    v = np.broadcast_to(np.atleast_1d(np.asarray(params.speed_m_s, dtype=float)), (n,))
    cos_b, sin_b = np.cos(beta), np.sin(beta)
    x_c = length / 2.0
    labels, om, ga, ss = [], [], [], []
    for i, lab in enumerate(sys_.labels):
        if lab == "heave":
            bow = np.ones(n)
        elif lab == "pitch":
            bow = x_c
        elif lab.startswith("mode"):
            bow = sys_.mode_bow_value[:, int(lab[4:]) - 1]
        elif lab == "floe":
            bow = np.ones(n)
        else:  # pragma: no cover - build_system labels are fixed
            raise ValueError(lab)
        labels.append(lab)
        om.append(sys_.omega2[:, i])
        ga.append(sys_.gain[:, i])
        ss.append(-cos_b * bow)
    if bow_dof == "combined":
        ih, ip = labels.index("heave"), labels.index("pitch")
        m_h = sys_.g_mu1 / ga[ih]  # M (1 + dz)
        k_h = om[ih] * m_h  # rho_w g Awp
        i_th = sys_.g_mu1 * x_c / ga[ip]
        k_th = om[ip] * i_th  # rho_w g A2
        inv_my = 1.0 / m_h + x_c**2 / i_th  # Fig 30
        inv_ky = 1.0 / k_h + x_c**2 / k_th
        for j in sorted((ih, ip), reverse=True):
            del labels[j], om[j], ga[j], ss[j]
        labels.insert(0, "bow_heave")
        om.insert(0, inv_my / inv_ky)  # K_y / M_y
        ga.insert(0, sys_.g_mu1 * inv_my)
        ss.insert(0, -cos_b)
    labels.append("surge")
    om.append(np.zeros(n))
    ga.append(-sys_.surge_gain)
    ss.append(sin_b)
    floe_surge = None
    if params.floe is not None:
        floe_surge = len(labels)
        labels.append("floe_surge")
        om.append(np.zeros(n))
        ga.append(sys_.floe_surge_gain)
        ss.append(-sin_b)
    omega2 = np.stack(om, axis=-1)
    gain = np.stack(ga, axis=-1)
    s = np.stack(ss, axis=-1)
    v0 = np.zeros_like(s)
    surge = labels.index("surge")
    v0[:, surge] = v
    return Dof(
        labels=tuple(labels), omega2=omega2, gain=gain, s=s, v0=v0, g_mu1=sys_.g_mu1, g_mu2=sys_.g_mu2,
        length_m=np.asarray(length, dtype=float), surge=surge, floe_surge=floe_surge,
        stiffness_sum=np.sum(-gain * s, axis=-1),
    )


def bounce_period_s(dof: Dof, k_ice_n_m) -> np.ndarray:
    """Elastic bounce period 2 pi / sqrt(k_ice sum(-f_k g_k / m_k)) [s] (docs/theory.md §6), per case."""
    return 2.0 * np.pi / np.sqrt(np.asarray(k_ice_n_m, dtype=float) * dof.stiffness_sum)


def fastest_period_s(dof: Dof, k_ice_n_m) -> np.ndarray:
    """Shortest of the elastic bounce period and the highest oscillator period [s] (bounds dt; docs/theory.md §6, eq 5)."""
    w_max = np.sqrt(np.max(dof.omega2, axis=-1))
    with np.errstate(divide="ignore"):
        t_osc = np.where(w_max > 0, 2.0 * np.pi / w_max, np.inf)
    return np.minimum(bounce_period_s(dof, k_ice_n_m), t_osc)
