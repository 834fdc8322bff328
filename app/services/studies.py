"""Design studies: Fmax over a floe-size distribution (issue 8)."""

from __future__ import annotations

import numpy as np

from app import deadline
from app.convert import ensure_finite, headon_inputs, provenance
from app.schemas.studies import FloeSizeRequest
from core.constants import MN
from core.studies.floe_size import FloeSizeDistribution, floe_size_design_force


def distribution(spec) -> FloeSizeDistribution:
    return FloeSizeDistribution(
        kind=spec.kind, d_min_m=spec.min_diameter_m, mean_m=spec.mean_diameter_m, exponent=spec.exponent,
        d_max_m=spec.max_diameter_m, diameters_m=tuple(spec.diameters_m or ()), cumulative=tuple(spec.cumulative_probability or ()),
    )


#: a design floe beyond this diameter [m] is larger than the floe fields ships meet (vast floes are 2-10 km)
LARGEST_FIELD_FLOE_M = 10_000.0


def floe_size_warnings(req: FloeSizeRequest, design_diameter_m: float | None) -> list[str]:
    """What an engineer must see about the floe-size study's answer (issue 14)."""
    spec = req.distribution
    if design_diameter_m is None or design_diameter_m <= LARGEST_FIELD_FLOE_M:
        return []
    cap = ("the distribution is not truncated: set max_diameter_m to the largest floe of the field"
           if spec.max_diameter_m is None else f"the distribution is truncated only at {spec.max_diameter_m:g} m")
    return [f"the design floe is {design_diameter_m / 1000:.3g} km across, larger than the floe fields ships meet "
            f"(vast floes are 2-10 km); {cap}, or take the infinite-ice force"]


def floe_size(req: FloeSizeRequest, should_cancel=None) -> dict:
    """The result dict of ``POST /api/v1/headon/floe-size`` (held to the synchronous work budget); stops
    between chunks of the diameter grid when ``should_cancel`` (default: the request deadline) says so."""
    from app.services.budget import check_floe_size

    check_floe_size(req)
    inp = headon_inputs(req.case)
    r = floe_size_design_force(inp.params, distribution(req.distribution), impacts=req.impacts,
                               exceedance_probability=req.exceedance_probability, n_grid=req.grid_points,
                               mass_distribution=inp.mass_distribution, table=inp.table,
                               should_cancel=deadline.hook(should_cancel))
    step = max(1, r.diameter_m.size // 400)
    return ensure_finite({
        "design_force_mn": r.design_force_n / MN, "design_diameter_m": r.design_diameter_m,
        "infinite_ice_fmax_mn": r.infinite_ice_fmax_n / MN, "smallest_floe_fmax_mn": r.smallest_floe_fmax_n / MN,
        "monotone_in_diameter": r.monotone,
        "diameter_m": r.diameter_m[::step].tolist(), "fmax_normal_mn": (r.fmax_n[::step] / MN).tolist(),
        "cumulative_probability": np.asarray(r.cdf[::step]).tolist(),
        "force_mn": (r.force_n[::step] / MN).tolist(), "exceedance_per_impact": r.exceedance_per_impact[::step].tolist(),
        "exceedance_lifetime": r.exceedance_lifetime[::step].tolist(),
        "warnings": floe_size_warnings(req, r.design_diameter_m),
        "provenance": provenance(req, "finite-floe analytical solution over a floe-size distribution (quadrature)"),
    })
