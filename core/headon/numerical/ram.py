"""The numerical head-on ram: one case (adaptive or RK4) or a vectorised RK4 batch (docs/theory.md §6) [SI]."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from core.errors import PhysicalInputError
from core.headon.system import HeadOnParams

from .adaptive import simulate_adaptive
from .contact import load_force_n
from .dof import bounce_period_s, build_dof, fastest_period_s
from .law import PressureLaw, analytical_reference, law_arrays
from .limits import DEFAULT_STEPS_PER_PERIOD, NumericalRamError, check_crushing, check_dt, time_cap
from .rk4 import RK4Evaluator, simulate_rk4

__all__ = ["NumericalRamResult", "NumericalBatchResult", "simulate_ram", "simulate_ram_batch", "broadcast_params"]


@dataclass(frozen=True)
class NumericalRamResult:
    """One simulated ram. Forces [N], times [s]; ``history`` arrays on ``n_history`` points over the ram."""

    fmax_n: float
    time_of_max_s: float
    contact_end_s: float
    n_contacts: int
    max_indentation_m: float
    history: dict[str, np.ndarray]
    law: PressureLaw
    crushing: str
    method: str
    bow_dof: str
    dt_s: float | None
    bounce_period_s: float
    analytical_fmax_n: float  # solve of eqs 39-42 with keq of the law at C2 = 0.5 (eq 38)
    analytical_keq_n_m: float
    analytical_contact_end_s: float
    c2_factor: float  # eq 70
    eq70_fmax_n: float  # analytical_fmax_n * c2_factor
    n_steps: int
    warnings: tuple[str, ...] = ()
    _evaluator: object = field(default=None, repr=False, compare=False)

    @property
    def fmax_vertical_n(self) -> float:
        """Vertical bow force at Fmax, F_z = G_mu1 F_n (eq 13) [N]."""
        return self.fmax_n * float(self._evaluator.g_mu1)

    def history_at(self, t_s) -> dict[str, np.ndarray]:
        """Histories at arbitrary times within [0, contact_end_s] (dense output / cubic Hermite)."""
        return self._evaluator.history(np.asarray(t_s, dtype=float))



def simulate_ram(
    params: HeadOnParams,
    law: PressureLaw,
    *,
    crushing: str = "irreversible",
    method: str = "adaptive",
    dt_s: float | None = None,
    max_time_s: float | None = None,
    n_history: int = 401,
    bow_dof: str = "separate",
    rtol: float = 1e-10,
    max_steps: int | None = None,
    should_cancel: Callable[[], bool] | None = None,
) -> NumericalRamResult:
    """One numerical head-on ram (docs/theory.md §6; report section 3.7).

    ``law`` replaces ``params.keq_n_m`` for the contact; the analytical comparison uses the keq that the
    law gives at C2 = 0.5 (eq 38) in the same oscillator system, and eq 70 scales it to the law's C2.
    ``method='adaptive'`` (DOP853 with events, relative tolerance ``rtol``) or ``'rk4'`` (fixed step
    ``dt_s``, default fastest period / 32). ``max_time_s`` caps the simulated time (default 10 x the
    analytical contact duration, at least 30 s, at most 600 s); a ram that does not end raises
    :class:`NumericalRamError`. History: ``n_history`` points over [0, contact_end_s]. ``max_steps`` bounds
    the work (adaptive steps, or RK4 steps to the time cap): beyond it NumericalRamError, never a hang.
    ``should_cancel()`` is polled during the integration (True raises :class:`RamCancelled`).
    """
    check_crushing(crushing)
    if method not in ("adaptive", "rk4"):
        raise PhysicalInputError("method", "method must be 'adaptive' or 'rk4'")
    if n_history < 2:
        raise PhysicalInputError("n_history", "n_history must be at least 2")
    dof = build_dof(params, bow_dof)
    if dof.s.shape[0] != 1:
        raise PhysicalInputError("params", "simulate_ram takes one case; use simulate_ram_batch for arrays")
    a, expo, k, c1, c2, alpha, beta = law_arrays(law, params, 1)
    t_fast = fastest_period_s(dof, k)
    t_bounce = float(bounce_period_s(dof, k)[0])
    check_dt(dt_s, t_fast)
    keq, fmax_an, end_an, r70 = analytical_reference(params, c1, c2, alpha, beta, k)
    t_cap = time_cap(max_time_s, end_an)
    warnings = []
    if method == "adaptive":
        delta_ref = float(fmax_an[0] / keq[0])
        ev, d_max, t_dmax, t_end, n_contacts, n_steps = simulate_adaptive(
            dof, a[0], expo[0], k[0], crushing, t_cap, rtol, float(t_fast[0]), delta_ref, max_steps, should_cancel)
        dt_used = None
    else:
        dt_used = float(t_fast[0]) / DEFAULT_STEPS_PER_PERIOD if dt_s is None else float(dt_s)
        budget_cap = t_cap if max_steps is None else min(t_cap, max_steps * dt_used)
        out = simulate_rk4(dof, a, expo, k, crushing, dt_used, budget_cap, record=True, should_cancel=should_cancel)
        if not out["finished"][0]:
            if budget_cap < t_cap:
                raise NumericalRamError(
                    "body", f"the ram did not end within {max_steps:,} RK4 steps of {dt_used:.3g} s: raise dt_s, "
                    "or run it as a job")
            raise NumericalRamError(
                "max_time_s", f"the ram did not end within the simulated-time cap of {t_cap:.4g} s; "
                "raise max_time_s or check the case")
        r = out["record"]
        ev = RK4Evaluator(dof, a[0], expo[0], k[0], crushing, r["t"], r["q"], r["qd"], r["acc"], r["dmax"], r["up"])
        d_max, t_dmax = float(out["max_indentation_m"][0]), float(out["time_of_max_s"][0])
        t_end, n_contacts, n_steps = float(out["contact_end_s"][0]), int(out["n_contacts"][0]), int(out["n_steps"])
    fmax = float(load_force_n(d_max, a[0], expo[0], k[0]))
    history = ev.history(np.linspace(0.0, t_end, n_history))
    if law.kind == "constant":
        warnings.append("constant pressure p0 = c1_pa: the analytical and eq 70 values treat p0 as C1 of the C2 = 0.5 law")
    return NumericalRamResult(
        fmax_n=fmax, time_of_max_s=float(t_dmax), contact_end_s=float(t_end), n_contacts=int(n_contacts),
        max_indentation_m=float(d_max), history=history, law=law, crushing=crushing, method=method,
        bow_dof=bow_dof, dt_s=dt_used, bounce_period_s=t_bounce, analytical_fmax_n=float(fmax_an[0]),
        analytical_keq_n_m=float(keq[0]), analytical_contact_end_s=float(end_an[0]), c2_factor=float(r70[0]),
        eq70_fmax_n=float(fmax_an[0] * r70[0]), n_steps=int(n_steps), warnings=tuple(warnings), _evaluator=ev,
    )


@dataclass(frozen=True)
class NumericalBatchResult:
    """RK4 batch: per-case arrays (n,) [N, s, m]; ``dt_s`` common step [s]."""

    fmax_n: np.ndarray
    time_of_max_s: np.ndarray
    contact_end_s: np.ndarray
    max_indentation_m: np.ndarray
    n_contacts: np.ndarray
    finished: np.ndarray
    analytical_fmax_n: np.ndarray
    eq70_fmax_n: np.ndarray
    dt_s: float
    n_steps: int


def simulate_ram_batch(
    params_batch: HeadOnParams,
    law: PressureLaw,
    *,
    crushing: str = "irreversible",
    dt_s: float | None = None,
    max_time_s: float | None = None,
    bow_dof: str = "separate",
    allow_unfinished: bool = False,
    should_cancel: Callable[[], bool] | None = None,
) -> NumericalBatchResult:
    """Vectorised RK4 rams over a batch (array fields in ``params_batch`` and/or ``law``), one common dt [s] (docs/theory.md §6; eqs 3, 5, 65, 70).

    Results per case: Fmax [N], times [s], indentation [m]; analytical and eq 70 values [N].

    Each case follows exactly the arithmetic of a single :func:`simulate_ram` RK4 run with the same dt
    (bitwise). Unfinished cases raise :class:`NumericalRamError` unless ``allow_unfinished`` (then NaN).
    ``should_cancel()`` is polled during the integration (True raises :class:`RamCancelled`).
    """
    check_crushing(crushing)
    dof = build_dof(params_batch, bow_dof)
    n = dof.s.shape[0]
    law_n = max(np.size(law.c1_pa), np.size(law.effective_c2), np.size(law.elastic_stiffness_n_m))
    if n == 1 and law_n > 1:  # the batch is spanned by the law alone
        params_batch = broadcast_params(params_batch, law_n)
        dof = build_dof(params_batch, bow_dof)
        n = law_n
    a, expo, k, c1, c2, alpha, beta = law_arrays(law, params_batch, n)
    t_fast = fastest_period_s(dof, k)
    check_dt(dt_s, t_fast)
    keq, fmax_an, end_an, r70 = analytical_reference(broadcast_params(params_batch, n), c1, c2, alpha, beta, k)
    t_cap = time_cap(max_time_s, end_an)
    dt = float(np.min(t_fast)) / DEFAULT_STEPS_PER_PERIOD if dt_s is None else float(dt_s)
    out = simulate_rk4(dof, a, expo, k, crushing, dt, t_cap, should_cancel=should_cancel)
    if not np.all(out["finished"]) and not allow_unfinished:
        bad = np.flatnonzero(~out["finished"])
        raise NumericalRamError(
            "max_time_s", f"{bad.size} of {n} rams did not end within {t_cap:.4g} s (first: case {bad[0]})")
    return NumericalBatchResult(
        fmax_n=out["fmax_n"], time_of_max_s=out["time_of_max_s"], contact_end_s=out["contact_end_s"],
        max_indentation_m=out["max_indentation_m"], n_contacts=out["n_contacts"], finished=out["finished"],
        analytical_fmax_n=fmax_an, eq70_fmax_n=fmax_an * r70, dt_s=dt, n_steps=int(out["n_steps"]),
    )


def broadcast_params(p: HeadOnParams, n: int) -> HeadOnParams:
    """Every numeric field of ``p`` broadcast to shape (n,) (SI units unchanged)."""
    names = ["length_m", "mass_kg", "waterplane_area_m2", "stem_angle_rad", "waterline_angle_rad", "keq_n_m",
             "speed_m_s", "friction", "added_mass_surge", "added_mass_heave", "pitch_gyradius", "waterplane_gyradius"]
    upd = {nm: np.broadcast_to(np.asarray(getattr(p, nm), dtype=float), (n,)).copy() for nm in names}
    if p.hull_stiffness_lambda is not None:
        upd["hull_stiffness_lambda"] = np.broadcast_to(np.asarray(p.hull_stiffness_lambda, dtype=float), (n,)).copy()
    return replace(p, **upd)
