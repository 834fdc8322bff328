"""The data behind the HTML head-on report (issues 3, 4 and 7): the JSON of ``POST /api/v1/headon``,
optionally the UR I2 rule values (``POST /api/v1/rules/polar-class``) and the numerical comparison
with the C2 study (``POST /api/v1/headon/numerical`` in both crushing modes and
``core.headon.numerical.c2_study``). ``app.web.report`` turns it into the page."""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
from pydantic import ValidationError

from app.schemas.headon import HeadOnRequest
from app.schemas.numerical import NumericalRequest
from app.schemas.rules import PolarClassRequest
from app.services.headon import headon_json
from app.services.numerical import numerical_result, run_numerical
from app.services.rules import polar_class_loads
from core.constants import MN
from core.errors import located
from core.headon.numerical import c2_study
from core.headon.system import PhysicalInputError
from core.rules import RULE_REVISION, RULE_VERIFIED, RuleInputError

log = logging.getLogger(__name__)

#: C2 values of the C2 study (report Figs 38-39)
C2_VALUES = tuple(float(c) for c in np.round(np.linspace(0.0, 0.9, 7), 6))
#: history points of the numerical runs on the report: irreversible crushing bounces on the elastic ice
#: spring (period ~0.1 s for M.V. ARCTIC), which 201 points alias; Fmax does not depend on the sampling
HISTORY_POINTS = 2001


@dataclass(frozen=True)
class ReportData:
    result: dict  # exactly the JSON of POST /api/v1/headon
    rules: dict | None = None  # the JSON of POST /api/v1/rules/polar-class, or {"error": ...}
    numerical: dict | None = None  # numerical_section()


def rule_values(req: HeadOnRequest, polar_class: str) -> dict:
    """The rule dict of POST /api/v1/rules/polar-class for the report's ship, or ``{"error": ...}``."""
    try:
        rules = polar_class_loads(PolarClassRequest(ship=req.ship, polar_class=polar_class))
    except (RuleInputError, ValidationError, ArithmeticError, ValueError) as exc:
        log.info("UR I2 loads not available: %s", exc)
        return {"polar_class": polar_class, "error": located(exc), "rule_revision": RULE_REVISION,
                "rule_verified": RULE_VERIFIED}
    return rules


def numerical_request(req: HeadOnRequest, crushing: str, history_points: int | None = None) -> NumericalRequest:
    body = {**req.model_dump(mode="json"), "crushing": crushing}
    if history_points is not None:
        body["output"] = {**body.get("output", {}), "history_points": max(history_points, req.output.history_points)}
    return NumericalRequest.model_validate(body)


def numerical_section(req: HeadOnRequest) -> dict:
    """Both crushing modes (the numbers of POST /api/v1/headon/numerical) and the C2 study."""
    out: dict = {"runs": {}, "errors": []}
    params = None
    law = None
    for mode in ("irreversible", "two-way"):
        try:
            nreq = numerical_request(req, mode, HISTORY_POINTS)
            params, law, res = run_numerical(nreq)
            out["runs"][mode] = numerical_result(nreq, params, law, res)
        except (PhysicalInputError, ValidationError, ArithmeticError, ValueError) as exc:
            out["errors"].append(f"numerical ram ({mode}) not available: {exc}")
    if params is None or law is None:
        return out
    ice = req.ice
    # the C2 study varies C2 around the very law of the numerical runs: the case's C1, or, when the case
    # gives its ice by keq or kappa, the C1 of the linear C2 = 0.5 law that reproduces its keq (eq 38)
    study_law = law
    if ice.pressure_c1_mpa is not None:
        out["c1_note"] = f"C1 = {ice.pressure_c1_mpa:g} MPa of the case"
    else:
        out["c1_note"] = (f"C1 = {float(law.c1_pa) / MN:.4g} MPa, the C1 that reproduces the case's "
                          f"{'keq' if ice.equivalent_stiffness_mn_m is not None else 'κ'} at C2 = 0.5 (eq 38)")
    out["c1_mpa"] = float(study_law.c1_pa) / MN
    out["elastic_stiffness_mn_m"] = float(study_law.elastic_stiffness_n_m) / MN
    try:
        s = c2_study(params, study_law, C2_VALUES)
    except (PhysicalInputError, ArithmeticError, ValueError) as exc:
        out["errors"].append(f"C2 study not available: {exc}")
        return out
    out["study"] = {
        "c2": [float(c) for c in s["c2"]],
        "irreversible_mn": (s["fmax_irreversible_n"] / MN).tolist(),
        "two_way_mn": (s["fmax_two_way_n"] / MN).tolist(),
        "eq70_mn": (s["fmax_eq70_n"] / MN).tolist(),
        "ratio_irreversible": np.asarray(s["ratio_irreversible"]).tolist(),
        "ratio_two_way": np.asarray(s["ratio_two_way"]).tolist(),
        "ratio_eq70": np.asarray(s["ratio_eq70"]).tolist(),
        "analytical_mn": float(s["analytical_fmax_n"]) / MN,
    }
    return out


def headon_report(req: HeadOnRequest, polar_class: str | None = None, numerical: bool = False) -> ReportData:
    """Solve the case for its report (PhysicalInputError and ArithmeticError of the solve propagate;
    a rule or numerical section that cannot be computed carries its error instead)."""
    result = headon_json(req)
    rules = rule_values(req, polar_class) if polar_class and polar_class != "none" else None
    return ReportData(result, rules, numerical_section(req) if numerical else None)
