"""Design studies: Fmax over a floe-size distribution (issue 8)."""

from __future__ import annotations

import numpy as np

from app.convert import ensure_finite, headon_inputs, provenance
from app.schemas.studies import FloeSizeRequest
from core.constants import MN
from core.studies.floe_size import FloeSizeDistribution, floe_size_design_force


def distribution(spec) -> FloeSizeDistribution:
    return FloeSizeDistribution(
        kind=spec.kind, d_min_m=spec.min_diameter_m, mean_m=spec.mean_diameter_m, exponent=spec.exponent,
        d_max_m=spec.max_diameter_m, diameters_m=tuple(spec.diameters_m or ()), cumulative=tuple(spec.cumulative_probability or ()),
    )


def floe_size(req: FloeSizeRequest) -> dict:
    """The result dict of ``POST /api/v1/headon/floe-size`` (held to the synchronous work budget)."""
    from app.services.budget import check_floe_size

    check_floe_size(req)
    inp = headon_inputs(req.case)
    r = floe_size_design_force(inp.params, distribution(req.distribution), impacts=req.impacts,
                               exceedance_probability=req.exceedance_probability, n_grid=req.grid_points,
                               mass_distribution=inp.mass_distribution, table=inp.table)
    step = max(1, r.diameter_m.size // 400)
    return ensure_finite({
        "design_force_mn": r.design_force_n / MN, "design_diameter_m": r.design_diameter_m,
        "infinite_ice_fmax_mn": r.infinite_ice_fmax_n / MN, "smallest_floe_fmax_mn": r.smallest_floe_fmax_n / MN,
        "monotone_in_diameter": r.monotone,
        "diameter_m": r.diameter_m[::step].tolist(), "fmax_normal_mn": (r.fmax_n[::step] / MN).tolist(),
        "cumulative_probability": np.asarray(r.cdf[::step]).tolist(),
        "force_mn": (r.force_n[::step] / MN).tolist(), "exceedance_per_impact": r.exceedance_per_impact[::step].tolist(),
        "exceedance_lifetime": r.exceedance_lifetime[::step].tolist(),
        "provenance": provenance(req, "finite-floe analytical solution over a floe-size distribution (quadrature)"),
    })
