"""Optional sections of the head-on report (issues 4 and 7).

* ``PageOptions``: the report's page-only options (not part of ``HeadOnRequest``): the IACS Polar
  Class of the rule comparison (``polar_class``, default none) and the numerical comparison + C2
  study (``numerical``, default off: it costs about 2-3 s, far over the 300 ms report budget).
  They travel as extra query parameters of the shareable ``GET /report`` link.
* ``rule_values``: ``app.api.rules.polar_class_loads`` for the report's ship (the same dict as
  ``POST /api/v1/rules/polar-class``), the extra results-table column and the rule block.
* ``numerical_section``: ``app.api.numerical`` for both crushing modes (the same numbers as
  ``POST /api/v1/headon/numerical``) and ``core.headon.numerical.c2_study``.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from pydantic import ValidationError

from app.api.numerical import numerical_result, pressure_law, run_numerical
from app.api.rules import polar_class_loads
from app.schemas.headon import HeadOnRequest
from app.schemas.numerical import NumericalRequest
from app.schemas.rules import PolarClassRequest
from core.constants import MN
from core.errors import located
from core.headon.numerical import PressureLaw, c2_study
from core.headon.system import PhysicalInputError
from core.rules import POLAR_CLASSES, RULE_REVISION, RULE_VERIFIED, RuleInputError

log = logging.getLogger(__name__)

#: page-only parameters of the report (never sent to HeadOnRequest)
PAGE_PARAMS = ("polar_class", "numerical")
POLAR_CHOICES = (("none", "none (no rule comparison)"),) + tuple((pc, pc) for pc in POLAR_CLASSES)
DEFAULT_POLAR_CLASS = "none"
#: C2 values of the C2 study (report Figs 38-39)
C2_VALUES = tuple(float(c) for c in np.round(np.linspace(0.0, 0.9, 7), 6))
#: C1 of the C2 study when the case gives its ice by keq or kappa [MPa]
DEFAULT_C1_MPA = 3.0


@dataclass
class PageOptions:
    polar_class: str = DEFAULT_POLAR_CLASS
    numerical: bool = False
    errors: dict[str, str] = field(default_factory=dict)

    def query_items(self) -> list[tuple[str, str]]:
        items = []
        if self.polar_class != DEFAULT_POLAR_CLASS:
            items.append(("polar_class", self.polar_class))
        if self.numerical:
            items.append(("numerical", "1"))
        return items

    def form_values(self) -> dict[str, str]:
        return {"polar_class": self.polar_class, "numerical": "1" if self.numerical else ""}


def split_page_options(raw: Mapping[str, str]) -> tuple[dict[str, str], PageOptions]:
    """(the case's form values, the page options) of a submitted form or query string."""
    case = {k: v for k, v in raw.items() if k not in PAGE_PARAMS}
    opts = PageOptions()
    pc = str(raw.get("polar_class", "") or "").strip()
    if pc and pc != "none":
        if pc.upper() in POLAR_CLASSES:
            opts.polar_class = pc.upper()
        else:
            opts.errors["polar_class"] = f"choose none or one of {', '.join(POLAR_CLASSES)}"
    num = str(raw.get("numerical", "") or "").strip().lower()
    if num in ("1", "on", "true", "yes"):
        opts.numerical = True
    elif num not in ("", "0", "off", "false", "no"):
        opts.errors["numerical"] = "use 1 (on) or 0 (off)"
    return case, opts


# ---------------------------------------------------------------- issue 7: UR I2 rule values

def rule_values(req: HeadOnRequest, polar_class: str) -> dict:
    """The rule dict of POST /api/v1/rules/polar-class for the report's ship, or ``{"error": ...}``."""
    try:
        rules = polar_class_loads(PolarClassRequest(ship=req.ship, polar_class=polar_class))
    except (RuleInputError, ValidationError, ArithmeticError, ValueError) as exc:
        log.info("UR I2 loads not available: %s", exc)
        return {"polar_class": polar_class, "error": located(exc), "rule_revision": RULE_REVISION,
                "rule_verified": RULE_VERIFIED}
    return rules


def rule_sign(result: dict) -> float:
    """Sign that draws the rule curves in the direct calculation's sign convention: the rule's M_I
    is stated positive; the direct envelope's governing (largest |M|) side decides."""
    g = result["hull_girder"]
    return -1.0 if abs(min(g["moment_min_mnm"])) > abs(max(g["moment_max_mnm"])) else 1.0


def rule_column(rules: dict) -> dict:
    lon = rules["longitudinal"]
    return {
        "title": f"UR I2 {rules['polar_class']}",
        "values": {"fmax_vertical_mn": lon["f_ib_mn"], "peak_moment_mnm": lon["m_i_mnm"],
                   "peak_shear_mn": lon["f_ib_mn"]},
        "note": (f"design vertical ice force at the bow F_IB (I2.13.2), peak design shear F_IB (C_f = 1) and peak "
                 f"design bending moment M_I (C_m = 1, I2.13.4) of {rules['rule_revision']}; unverified "
                 "secondary-source coefficients (RULE_VERIFIED = False)." if not rules["rule_verified"] else
                 f"design vertical ice force F_IB, shear and bending moment of {rules['rule_revision']}."),
    }


# ---------------------------------------------------------------- issue 4: numerical vs analytical, C2 study

#: history points of the numerical runs on the report: irreversible crushing bounces on the elastic ice
#: spring (period ~0.1 s for M.V. ARCTIC), which 201 points alias; Fmax does not depend on the sampling
HISTORY_POINTS = 2001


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
    if ice.pressure_c1_mpa is not None:
        study_law = pressure_law(numerical_request(req, "irreversible"), params)
        out["c1_note"] = f"C1 = {ice.pressure_c1_mpa:g} MPa of the case"
    else:
        study_law = PressureLaw(c1_pa=DEFAULT_C1_MPA * MN, c2=0.5, elastic_stiffness_n_m=ice.elastic_stiffness_mn_m * MN)
        out["c1_note"] = (f"C1 = {DEFAULT_C1_MPA:g} MPa assumed (the case gives its ice by "
                          f"{'keq' if ice.equivalent_stiffness_mn_m is not None else 'κ'}, not by C1)")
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


__all__ = ["C2_VALUES", "DEFAULT_C1_MPA", "PAGE_PARAMS", "POLAR_CHOICES", "PageOptions", "numerical_section",
           "rule_column", "rule_sign", "rule_values", "split_page_options"]
