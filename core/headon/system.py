"""Oscillators and free masses of the head-on ram (docs/theory.md §2; report eqs 12-42, 50-57).

The ship (surge, heave, pitch, ``n`` free-free bending modes) and an optional round floe (surge,
edge heave) are coupled only through the bow force F_n. With sigma = s^2 the force transfer
function is (eq 39)

    F_n(s) = keq v sin(beta) / H(sigma),
    H(sigma) = sigma + C_x + C_ix + sum_k C_k sigma / (sigma + omega_k^2).

Every field of :class:`HeadOnParams` may be a float or a numpy array; arrays broadcast to a batch of
cases with a common structure (same number of bending modes, floe present or not). SI units.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from core.constants import BEAM_ROOTS, G, MAX_BENDING_MODES, RHO_ICE, RHO_W
from core.contact import friction_factors, heave_stiffness_n_m, omega_heave_rad_s
from core.headon.modes import consistent_mode_shapes, uniform_mode_shape
from core.errors import PhysicalInputError  # noqa: F401  (re-exported: imported from here by app/)


@dataclass(frozen=True)
class FloeParams:
    """Round ice floe (eqs 31-37). ``ice_sign`` is +1 for eq 35 as printed, -1 for eq 32's sign."""

    diameter_m: float | np.ndarray
    thickness_m: float | np.ndarray
    density_kg_m3: float | np.ndarray = RHO_ICE
    added_mass_surge: float | np.ndarray | None = None  # None: the ship's dx
    added_mass_heave: float | np.ndarray | None = None  # None: the ship's dz
    ice_sign: float = 1.0


@dataclass(frozen=True)
class HeadOnParams:
    """Head-on ram case in SI units (docs/theory.md §1-2). Fields broadcast as numpy arrays."""

    length_m: float | np.ndarray
    mass_kg: float | np.ndarray  # displacement mass M, without added mass
    waterplane_area_m2: float | np.ndarray
    stem_angle_rad: float | np.ndarray  # beta
    waterline_angle_rad: float | np.ndarray  # alpha (half entrance angle)
    keq_n_m: float | np.ndarray  # equivalent contact stiffness
    speed_m_s: float | np.ndarray
    friction: float | np.ndarray = 0.1
    added_mass_surge: float | np.ndarray = 0.05  # dx
    added_mass_heave: float | np.ndarray = 0.85  # dz
    pitch_gyradius: float | np.ndarray = 0.83  # R_th
    waterplane_gyradius: float | np.ndarray = 0.95  # R_A2
    hull_stiffness_lambda: float | np.ndarray | None = None  # None: rigid hull
    bending_modes: int = 0
    floe: FloeParams | None = None
    # m(x)/m0 on ``mode_grid`` (x'/L, odd count): None keeps the report's uniform-beam modes; else the
    # modes are made mass-orthogonal to rigid heave and pitch (core.headon.modes). Shape (G,) or (n, G).
    mode_mass_shape: np.ndarray | None = None
    mode_grid: np.ndarray | None = None


#: Largest non-dimensional ice stiffness accepted (eq 52); the report's studies span 0.05-1.
MAX_KAPPA = 100.0


@dataclass(frozen=True)
class OscillatorSystem:
    """H(sigma) of eq 39 for a batch of cases: arrays of shape (n_cases, ...).

    ``omega2`` [1/s^2] and ``c`` [1/s^2] are the oscillator poles and constants, shape (n, K);
    ``gain`` [m/N or rad/N] maps F_n to each oscillator coordinate (q_k'' + omega_k^2 q_k = gain_k F_n);
    ``c_free`` = C_x + C_ix [1/s^2]; ``force_scale`` = keq v sin(beta) [N/s].
    """

    labels: tuple[str, ...]
    omega2: np.ndarray
    c: np.ndarray
    gain: np.ndarray
    c_free: np.ndarray
    c_x: np.ndarray
    c_ix: np.ndarray
    force_scale: np.ndarray
    keq_n_m: np.ndarray
    g_mu1: np.ndarray
    g_mu2: np.ndarray
    omega_rad_s: np.ndarray  # Omega of eq 53
    kappa: np.ndarray
    surge_gain: np.ndarray  # G_mu2 / (M (1 + dx)) [1/kg]
    floe_surge_gain: np.ndarray  # G_mu2 / m_ix [1/kg]; 0 for infinite ice
    mode_bow_value: np.ndarray = field(default_factory=lambda: np.zeros((1, 0)))  # w_nc [1/sqrt(kg)]
    mode_shapes: np.ndarray | None = None  # (n, modes, G) dimensionless shapes on mode_grid, or None (uniform)
    mode_grid: np.ndarray | None = None

    @property
    def n_cases(self) -> int:
        return self.omega2.shape[0]

    def index(self, label: str) -> int:
        return self.labels.index(label)


def mode_shape(x_over_l, mode: int):
    """Free-free uniform beam mode W_n(x'/L) [-], |W_n| = 2 at both ends (eqs 22-27); see core.headon.modes."""
    return uniform_mode_shape(x_over_l, mode)


def lambda_from_inertia(midship_inertia_m4, youngs_modulus_pa, length_m, waterplane_area_m2, added_mass_heave):
    """lambda = (beta_1 L)^4 EI / ((1 + dz) rho_w g Awp L^3) [-] (eq 29)."""
    return BEAM_ROOTS[0] ** 4 * youngs_modulus_pa * midship_inertia_m4 / (
        (1.0 + added_mass_heave) * heave_stiffness_n_m(waterplane_area_m2) * length_m**3
    )


def lambda_from_frequency(frequency_hz, mass_kg, waterplane_area_m2):
    """lambda [-] from the uncoupled first bending frequency f1 [Hz], f1 = sqrt(lambda) Omega / (2 pi) (eqs 29, 53; docs/theory.md §9); mass [kg], Awp [m^2]."""
    return (2.0 * np.pi * frequency_hz / omega_heave_rad_s(mass_kg, waterplane_area_m2)) ** 2


def build_system(p: HeadOnParams) -> OscillatorSystem:
    """Assemble the oscillators of eqs 16, 22-29, 31-37 for a batch of cases (docs/theory.md §2) [SI: omega2 1/s^2, gains 1/kg]."""
    n_modes = int(p.bending_modes)
    if not 0 <= n_modes <= MAX_BENDING_MODES:
        raise PhysicalInputError("ship.bending_modes", f"bending_modes must be 0..{MAX_BENDING_MODES}")
    if n_modes > 0 and p.hull_stiffness_lambda is None:
        raise PhysicalInputError("ship.hull_stiffness_lambda", "bending modes need a hull stiffness")
    arrays = [
        p.length_m, p.mass_kg, p.waterplane_area_m2, p.stem_angle_rad, p.waterline_angle_rad, p.keq_n_m,
        p.speed_m_s, p.friction, p.added_mass_surge, p.added_mass_heave, p.pitch_gyradius,
        p.waterplane_gyradius, p.hull_stiffness_lambda if n_modes else 0.0,
    ]
    if p.floe is not None:
        f = p.floe
        arrays += [
            f.diameter_m, f.thickness_m, f.density_kg_m3,
            p.added_mass_surge if f.added_mass_surge is None else f.added_mass_surge,
            p.added_mass_heave if f.added_mass_heave is None else f.added_mass_heave,
        ]
    b = np.broadcast_arrays(*[np.atleast_1d(np.asarray(a, dtype=float)) for a in arrays])
    length, mass, awp, beta, _alpha, keq, v, mu, dx, dz, r_th, r_a2, lam = b[:13]

    kappa = keq / heave_stiffness_n_m(awp)  # eq 52
    if np.any(kappa > MAX_KAPPA):
        raise PhysicalInputError(
            "ice",
            f"kappa = keq / (rho_w g Awp) = {float(np.max(kappa)):.3g} exceeds {MAX_KAPPA:g}: the bow contact would be far "
            "stiffer than the ship's buoyancy (the report studies 0.05-1); check the ice stiffness and the waterplane area",
        )
    g_mu1, g_mu2 = friction_factors(beta, mu)  # eq 13
    if np.any(g_mu1 <= 0.0):
        raise PhysicalInputError(
            "ice.friction",
            "G_mu1 = cos(beta) - mu sin(beta) <= 0: friction this high stops the bow riding up the ice "
            "(eq 13); the head-on model does not apply",
        )
    cos_b, sin_b = np.cos(beta), np.sin(beta)
    omega2_big = heave_stiffness_n_m(awp) / mass  # Omega^2, eq 53
    m_heave = mass * (1.0 + dz)
    x_c = length / 2.0
    i_th = m_heave * (r_th * length) ** 2 / 12.0  # pitch inertia with added mass
    labels = ["heave", "pitch"]
    omega2 = [omega2_big / (1.0 + dz), omega2_big * (r_a2 / r_th) ** 2 / (1.0 + dz)]
    gain = [g_mu1 / m_heave, g_mu1 * x_c / i_th]
    bow_factor = [np.ones_like(length), x_c]  # contribution of the coordinate to u_z at the bow (eq 30)
    w_nc = np.zeros((length.size, n_modes))
    shapes = None
    if n_modes and p.mode_mass_shape is not None:
        shapes = consistent_mode_shapes(np.asarray(p.mode_grid, dtype=float), p.mode_mass_shape, n_modes)
        shapes = np.broadcast_to(shapes, (length.size,) + shapes.shape[1:])
    for n in range(1, n_modes + 1):
        # mass-normalised bow value w_nc = W_n(L)/sqrt(M(1+dz)); |w_nc| = 2/sqrt(M(1+dz)) for uniform modes
        w_bow = (mode_shape(1.0, n) if shapes is None else shapes[:, n - 1, -1]) / np.sqrt(m_heave)
        w_nc[:, n - 1] = w_bow
        labels.append(f"mode{n}")
        omega2.append(lam * omega2_big * (BEAM_ROOTS[n - 1] / BEAM_ROOTS[0]) ** 4)  # eq 29
        gain.append(w_bow * g_mu1)
        bow_factor.append(w_bow)
    c_x = keq * g_mu2 * sin_b / (mass * (1.0 + dx))
    c_ix = np.zeros_like(c_x)
    floe_surge_gain = np.zeros_like(c_x)
    if p.floe is not None:
        d, h, rho_i, dx_i, dz_i = b[13:]
        if np.any(d <= 0) or np.any(h <= 0):
            raise PhysicalInputError("ice.floe", "floe diameter and thickness must be positive")
        m_disc = np.pi * rho_i * h * d**2 / 4.0
        m_ix = (1.0 + dx_i) * m_disc  # eq 31
        m_iz = (1.0 + dz_i) * m_disc
        g_i = 5.0 * g_mu1 + p.floe.ice_sign * 4.0 * (h / d) * g_mu2  # eq 35 (sign: docs/theory.md §9)
        if np.any(g_i <= 0.0):
            raise PhysicalInputError("ice.floe", "the floe edge factor G_i is not positive")
        c_ix = keq * g_mu2 * sin_b / m_ix
        floe_surge_gain = g_mu2 / m_ix
        labels.append("floe")
        omega2.append(RHO_W * G * (np.pi * d**2 / 4.0) / m_iz)  # eq 37
        gain.append(g_i / m_iz)
        bow_factor.append(np.ones_like(length))
    omega2 = np.stack(omega2, axis=-1)
    gain = np.stack(gain, axis=-1)
    # C_k = keq cos(beta) gain_k (bow factor), e.g. C_z = keq G_mu1 cos(beta)/(M(1+dz)) (eqs 36-42)
    c = keq[:, None] * cos_b[:, None] * gain * np.stack(bow_factor, axis=-1)
    if np.any(~np.isfinite(c)) or np.any(c < 0) or np.any(omega2 <= 0):
        raise PhysicalInputError("ship", "the ship and ice particulars give a non-physical oscillator system")
    return OscillatorSystem(
        labels=tuple(labels), omega2=omega2, c=c, gain=gain, c_free=c_x + c_ix, c_x=c_x, c_ix=c_ix,
        force_scale=keq * v * sin_b, keq_n_m=keq, g_mu1=g_mu1, g_mu2=g_mu2,
        omega_rad_s=np.sqrt(omega2_big), kappa=kappa,
        surge_gain=g_mu2 / (mass * (1.0 + dx)), floe_surge_gain=floe_surge_gain, mode_bow_value=w_nc,
        mode_shapes=shapes, mode_grid=None if shapes is None else np.asarray(p.mode_grid, dtype=float),
    )
