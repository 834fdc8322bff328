"""Work budgets of the synchronous endpoints (issue 13): instead of a timeout that only stops
waiting, a request whose work (points x modes x time steps x table rows) exceeds FMAX_MAX_SYNC_WORK
is refused up front with a 422 that names the budget and the job kind that takes the same work."""

from __future__ import annotations

from app.sweep import SweepError


class WorkBudgetError(SweepError):
    """422 at ``field``: the request's work exceeds the synchronous budget (type ``work_budget``)."""

    error_type = "work_budget"


def max_sync_work() -> int:
    from app.settings import get_settings

    return get_settings().max_sync_work


def check_budget(work: int, field: str, formula: str, job_kind: str, budget: int | None = None) -> None:
    budget = max_sync_work() if budget is None else budget
    if work > budget:
        raise WorkBudgetError(field, (
            f"the work of this request, {formula} = {work:,}, exceeds the synchronous work budget of "
            f"{budget:,} (FMAX_MAX_SYNC_WORK); submit it as a background job of kind {job_kind!r} "
            f"(POST /api/v1/jobs) or reduce it"))


def headon_coordinates(req) -> int:
    """Generalised coordinates of a head-on case: surge-free heave and pitch, bending modes, floe."""
    ship = req.ship
    has_stiffness = any(getattr(ship, n) is not None for n in
                        ("hull_stiffness_lambda", "midship_inertia_m4", "first_bending_frequency_hz"))
    modes = ship.bending_modes if ship.bending_modes is not None else (1 if has_stiffness else 0)
    return 2 + modes + (2 if req.ice.floe is not None else 0)


def table_rows(req) -> int:
    md = req.ship.mass_distribution
    return len(md.x_over_l) if hasattr(md, "x_over_l") else 0


#: time points of the envelope search per girder station (core.headon.analytical: at least 512)
ENVELOPE_POINTS = 512


def headon_work(req) -> int:
    out = req.output
    n = headon_coordinates(req)
    return (out.history_points * n * (1 + len(out.station_histories_x_over_l))
            + out.girder_stations * n * ENVELOPE_POINTS + table_rows(req) * 201)


def check_headon(req) -> None:
    check_budget(headon_work(req), "output.history_points",
                 "history_points x coordinates x (1 + station histories) + girder_stations x coordinates x 512 + "
                 "table rows x 201", "headon")


#: peak-search time points per case of the vectorised sweep (8 per period over about 2 periods)
SWEEP_POINTS_PER_CASE = 16


def check_sweep(req, n_points: int) -> None:
    n = headon_coordinates(req.case)
    work = n_points * n * SWEEP_POINTS_PER_CASE * (2 if req.include_modes else 1) + table_rows(req.case) * 201
    check_budget(work, "values", f"points ({n_points:,}) x coordinates ({n}) x {SWEEP_POINTS_PER_CASE} time points"
                 + (" x 2 (include_modes)" if req.include_modes else "") + " + table rows x 201", "headon_sweep")


def check_floe_size(req) -> None:
    n = headon_coordinates(req.case)
    work = req.grid_points * n * SWEEP_POINTS_PER_CASE + table_rows(req.case) * 201
    check_budget(work, "grid_points", f"grid_points x coordinates ({n}) x {SWEEP_POINTS_PER_CASE} time points",
                 "headon_sweep")
