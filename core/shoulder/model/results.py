"""Result record of a shoulder run and its post-processing (peaks, decimation) [SI]."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["ShoulderResult", "count_peaks", "first_peak_separate", "decimation"]


@dataclass(frozen=True)
class ShoulderResult:
    """Outputs of one run. Histories are decimated to at most ``max_points`` samples.

    ship_motion columns: surge x [m], sway y [m], heave z [m], roll phi [rad], pitch theta [rad],
    yaw psi [rad] (earth-fixed, from the initial CG). floe_motion: u [m], w [m], Phi [rad].
    contact_point_hull_m: contact point in ship body axes (origin at the CG, x fwd, y port,
    z up) [m], NaN while there is no contact force.

    peak_*: the same quantities at the step of Fmax (``time_of_max_s``), recorded at full resolution
    so that a decimated history can still show the pose at the peak (None when not recorded).
    """

    time_s: np.ndarray
    force_n: np.ndarray
    ship_motion: np.ndarray  # (n, 6)
    floe_motion: np.ndarray  # (n, 3)
    contact_point_hull_m: np.ndarray  # (n, 3)
    penetration_m: np.ndarray  # zeta (negative: separated)
    fmax_n: float
    time_of_max_s: float
    n_contact_peaks: int
    max_penetration_m: float  # maximum of y18 (crushed depth normal to the plate)
    first_peak_n: float  # first local maximum of the force (nan if none)
    first_peak_time_s: float
    first_peak_separate: bool  # force falls below half of it before exceeding it
    initial_energy_j: float
    final_kinetic_j: float
    final_potential_j: float
    contact_work_j: float
    drag_work_j: float
    energy_residual: float  # (E_kin + E_pot + W_contact + W_drag - E0) / E0
    max_roll_rad: float
    max_side_depth_ratio: float  # max (crushed depth down the floe side) / h in contact; > 1: the
    #   patch of eq 91 would extend below the floe (see option thickness_cap)
    solver: str
    dt_s: float
    n_steps: int
    final_state: np.ndarray  # the 20 states of Table 5 at the end (y19 = velpen there)
    peak_ship_motion: np.ndarray | None = None  # (6,) ship_motion at the step of Fmax
    peak_floe_motion: np.ndarray | None = None  # (3,) floe_motion at the step of Fmax
    peak_contact_point_hull_m: np.ndarray | None = None  # (3,) contact point at Fmax (NaN if Fmax = 0)



def count_peaks(force: np.ndarray, fmax: float) -> int:
    """Local maxima of the force with a prominence >= 10 % of Fmax (and height >= 5 %)."""
    if not (fmax > 0):
        return 0
    from scipy.signal import find_peaks

    f = np.concatenate(([0.0], force, [0.0]))
    pk, _ = find_peaks(f, height=0.05 * fmax, prominence=0.10 * fmax)
    return int(pk.size)


def first_peak_separate(force: np.ndarray, i_first: int, f_first: float) -> bool:
    if i_first < 0:
        return False
    after = force[i_first + 1 :]
    above = np.nonzero(after > f_first)[0]
    seg = after if above.size == 0 else after[: above[0]]
    return bool(seg.size > 0 and seg.min() < 0.5 * f_first)


def decimation(n_steps: int, max_points: int) -> int:
    return max(1, math.ceil((n_steps + 1) / max(2, max_points)))
