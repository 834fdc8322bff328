"""End-to-end analytical head-on solution (docs/theory.md §2-5).

``solve_headon`` is the single-case driver used by the API: oscillator system, roots and residues,
Fmax, time histories, hull girder envelopes, the eq 61 one-line-formula value and the eq 70 C2 correction.
``fmax_batch`` is the vectorised path over many cases of one structure (sweeps, benchmarks).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from core.headon.energy import c2_correction_factor, energy_fmax_n, normal_kinetic_energy_j
from core.headon.girder import (
    Distribution,
    GirderAmplitudes,
    consistent_shape,
    station_grid,
    GirderEnvelope,
    distribution_properties,
    envelope,
    girder_amplitudes,
    make_distribution,
)
from core.headon.modal import ModalSolution, PeakResult, find_peak, solve_modal
from core.headon.one_line import in_validity_range, one_line_fmax_n
from core.headon.system import HeadOnParams, OscillatorSystem, PhysicalInputError, build_system

#: Time-grid density for envelopes and histories: points per shortest period (docs/theory.md §3).
ENVELOPE_POINTS_PER_PERIOD = 64
#: Search grid of find_peak (then Newton-refined); the same for single cases and batches.
PEAK_POINTS_PER_PERIOD = 8


@dataclass(frozen=True)
class CrushingLaw:
    """Pressure-area law p = C1 A^-C2 (eq 64) when the ice is given by C1; None fields: keq given directly."""

    c1_pa: float | None = None
    c2: float = 0.5
    elastic_stiffness_n_m: float | None = None


@dataclass(frozen=True)
class HeadOnSolution:
    params: HeadOnParams
    system: OscillatorSystem
    modal: ModalSolution
    peak: PeakResult
    distribution: Distribution
    girder: GirderAmplitudes
    envelope: GirderEnvelope
    envelope_times_s: np.ndarray
    one_line_fmax_n: float
    one_line_deviation_percent: float
    one_line_in_validity_range: bool
    c2_factor: float
    c2_corrected_fmax_n: float
    c2_law_exponent: float | None
    energy_fmax_n: float | None
    energy_fmax_c2_05_n: float | None
    distribution_properties: dict = field(default_factory=dict)
    warnings: tuple[str, ...] = ()

    @property
    def fmax_n(self) -> float:
        return float(self.peak.fmax_n[0])

    @property
    def fmax_vertical_n(self) -> float:
        """Vertical bow force at Fmax, F_z = G_mu1 F_n (eq 13) [N]."""
        return float(self.system.g_mu1[0] * self.peak.fmax_n[0])

    @property
    def time_of_max_s(self) -> float:
        return float(self.peak.time_of_max_s[0])

    @property
    def contact_duration_s(self) -> float:
        return float(self.peak.contact_end_s[0])

    def history(self, n_points: int = 201) -> dict[str, np.ndarray]:
        """Time histories over the contact, SI: forces [N], displacements [m], angles [rad]."""
        t = np.linspace(0.0, self.contact_duration_s, n_points)
        return self.history_at(t)

    def history_at(self, t: np.ndarray) -> dict[str, np.ndarray]:
        sol, s = self.modal, self.system
        f_n = sol.force_n(t)[0]
        out = {
            "time_s": t,
            "normal_force_n": f_n,
            "vertical_force_n": s.g_mu1[0] * f_n,
            "longitudinal_force_n": -s.g_mu2[0] * f_n,
            "heave_m": sol.coordinate("heave", t)[0],
            "pitch_rad": sol.coordinate("pitch", t)[0],
            "surge_velocity_m_s": self.params_speed + sol.free_mass_displacement(s.surge_gain[:1], t, 1)[0],
        }
        x_c = float(np.atleast_1d(self.params.length_m)[0]) / 2.0
        bow = out["heave_m"] + x_c * out["pitch_rad"]
        for n, label in enumerate(s.labels):
            if label.startswith("mode"):
                q = sol.coordinate(label, t)[0]
                out[f"{label}_coordinate"] = q
                bow = bow + s.mode_bow_value[0, int(label[4:]) - 1] * q
        out["bow_heave_m"] = bow  # u_z of eq 30
        if "floe" in s.labels:
            out["floe_edge_heave_m"] = sol.coordinate("floe", t)[0]
            out["floe_surge_velocity_m_s"] = -sol.free_mass_displacement(s.floe_surge_gain[:1], t, 1)[0]
        return out

    @property
    def params_speed(self) -> float:
        return float(np.atleast_1d(self.params.speed_m_s)[0])

    def station_history(self, x_over_l: float, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Shear [N] and moment [N m] histories at station x'/L (interpolated between grid stations)."""
        basis = np.sin(np.outer(t, self.modal.omega_j[0]))
        q = np.array([np.interp(x_over_l, self.girder.x_over_l, a) for a in self.girder.shear])
        m = np.array([np.interp(x_over_l, self.girder.x_over_l, a) for a in self.girder.moment])
        return basis @ q, basis @ m


def _scalar(v) -> float:
    return float(np.atleast_1d(np.asarray(v, dtype=float))[0])


def solve_headon(
    params: HeadOnParams,
    *,
    crushing: CrushingLaw | None = None,
    mass_distribution: str = "consistent",
    table=None,
    n_stations: int = 201,
) -> HeadOnSolution:
    """Analytical head-on ram for one case (docs/theory.md §2-5; eqs 12-42, 43-49, 50-63, 61, 64-70).

    ``params`` in SI (m, kg, rad, N/m, m/s); the solution in SI: forces [N], times [s], shear [N], moment [N m].
    """
    crushing = crushing or CrushingLaw()
    length = _scalar(params.length_m)
    mass = _scalar(params.mass_kg)
    awp = _scalar(params.waterplane_area_m2)
    dist = make_distribution(
        mass_distribution, length_m=length, mass_kg=mass, waterplane_area_m2=awp,
        added_mass_heave=_scalar(params.added_mass_heave), pitch_gyradius=_scalar(params.pitch_gyradius),
        waterplane_gyradius=_scalar(params.waterplane_gyradius), table=table, n_stations=n_stations,
    )
    # bending modes made mass-orthogonal to rigid motion under this distribution (core.headon.modes)
    params = with_mode_mass_shape(params, mass_distribution, table, n_stations)
    system = build_system(params)
    if system.n_cases != 1:
        raise ValueError("solve_headon takes one case; use fmax_batch for arrays")
    modal = solve_modal(system)
    peak = find_peak(modal, points_per_period=PEAK_POINTS_PER_PERIOD)
    t_end = float(peak.contact_end_s[0])
    omega_max = float(modal.omega_j[0].max())
    n_t = int(min(200_000, max(512, np.ceil(t_end * omega_max / (2 * np.pi) * ENVELOPE_POINTS_PER_PERIOD))))
    t_env = np.linspace(0.0, t_end, n_t)
    amps = girder_amplitudes(modal, 0, dist, length)
    env = envelope(amps, modal.omega_j[0], t_env)
    beta = _scalar(params.stem_angle_rad)
    alpha = _scalar(params.waterline_angle_rad)
    v = _scalar(params.speed_m_s)
    kappa = float(system.kappa[0])
    fmax = float(peak.fmax_n[0])
    one_line = float(one_line_fmax_n(kappa, beta, mass, awp, v))
    linear = crushing.c1_pa is None or abs(crushing.c2 - 0.5) < 1e-12
    in_range = bool(in_validity_range(kappa, beta, infinite_ice=params.floe is None, linear_crushing=linear))
    warnings = []
    if not in_range:
        warnings.append("eq 61 is used outside its stated validity range (20-40 deg stem, kappa 0.1-1, infinite ice, C2 = 0.5)")
    factor, e_f, e_05 = 1.0, None, None
    if crushing.c1_pa is not None:
        t_n = normal_kinetic_energy_j(mass, _scalar(params.added_mass_surge), v, beta)
        factor = float(c2_correction_factor(crushing.c1_pa, crushing.c2, alpha, beta, t_n))
        e_f = float(energy_fmax_n(crushing.c1_pa, crushing.c2, alpha, beta, t_n))
        e_05 = float(energy_fmax_n(crushing.c1_pa, 0.5, alpha, beta, t_n))
        if not linear:
            warnings.append(
                "C2 != 0.5: the analytical history uses the linear (C2 = 0.5) law; the corrected Fmax applies eq 70"
            )
    return HeadOnSolution(
        params=params, system=system, modal=modal, peak=peak, distribution=dist, girder=amps, envelope=env,
        envelope_times_s=t_env, one_line_fmax_n=one_line, one_line_deviation_percent=100.0 * (one_line - fmax) / fmax,
        one_line_in_validity_range=in_range, c2_factor=factor, c2_corrected_fmax_n=fmax * factor,
        c2_law_exponent=None if crushing.c1_pa is None else crushing.c2,
        energy_fmax_n=e_f, energy_fmax_c2_05_n=e_05,
        distribution_properties=distribution_properties(dist, length), warnings=tuple(warnings),
    )


def with_mode_mass_shape(params: HeadOnParams, mass_distribution: str, table=None, n_stations: int = 201) -> HeadOnParams:
    """Attach the normalised mass shape m/m0 [-] the bending modes are orthogonalised against (batched; eqs 22-30).

    "uniform" keeps the report's modes; "consistent" uses 1 + c P2 with c from each case's R_th;
    "tabulated" the table's shape. Gives the same modes as :func:`solve_headon` for every case.
    """
    if mass_distribution == "uniform" or params.bending_modes == 0:
        return params
    x = station_grid(n_stations)
    if mass_distribution == "consistent":
        shape = consistent_shape(x, np.asarray(params.pitch_gyradius, dtype=float), "ship.pitch_gyradius")
        consistent_shape(x, np.asarray(params.waterplane_gyradius, dtype=float), "ship.waterplane_gyradius")
    else:
        d = make_distribution("tabulated", length_m=1.0, mass_kg=1.0, waterplane_area_m2=1.0, added_mass_heave=0.0,
                              pitch_gyradius=1.0, waterplane_gyradius=1.0, table=table, n_stations=n_stations)
        shape = d.mass_kg_m
    return replace(params, mode_mass_shape=shape, mode_grid=x)


def fmax_batch(params: HeadOnParams, *, points_per_period: int = PEAK_POINTS_PER_PERIOD,
               mass_distribution: str = "uniform", table=None) -> tuple[OscillatorSystem, ModalSolution, PeakResult]:
    """Vectorised Fmax [N] for many cases of one structure (arrays in ``params``, SI), eqs 39-42, 56-60.

    ``mass_distribution`` selects the bending mode shapes as in :func:`solve_headon`.
    """
    system = build_system(with_mode_mass_shape(params, mass_distribution, table))
    modal = solve_modal(system)
    return system, modal, find_peak(modal, points_per_period=points_per_period)


__all__ = ["CrushingLaw", "HeadOnSolution", "PhysicalInputError", "fmax_batch", "solve_headon"]
