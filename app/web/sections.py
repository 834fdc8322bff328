"""Page-only options and presentation of the optional report sections (issues 4 and 7).

* ``PageOptions``: the report's page-only options (not part of ``HeadOnRequest``): the IACS Polar
  Class of the rule comparison (``polar_class``, default none) and the numerical comparison + C2
  study (``numerical``, default off: it costs about 2-3 s, far over the 300 ms report budget).
  They travel as extra query parameters of the shareable ``GET /report`` link.
* ``rule_column`` / ``rule_sign``: the UR I2 values (``app.services.report.rule_values``, the same
  dict as ``POST /api/v1/rules/polar-class``) as an extra results-table column and curves.

The numbers themselves (rule values, numerical runs, C2 study) come from ``app.services.report``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from core.rules import POLAR_CLASSES

#: page-only parameters of the report (never sent to HeadOnRequest)
PAGE_PARAMS = ("polar_class", "numerical")
POLAR_CHOICES = (("none", "none (no rule comparison)"),) + tuple((pc, pc) for pc in POLAR_CLASSES)
DEFAULT_POLAR_CLASS = "none"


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


__all__ = ["PAGE_PARAMS", "POLAR_CHOICES", "PageOptions", "rule_column", "rule_sign", "split_page_options"]
