"""Shared fixtures: the report's M.V. ARCTIC case (Tables 1-2) in SI; CI policies (issue 18).

CI policies (active when the environment variable ``CI`` is set to anything but "", "0", "false"):
- no silent skips: a skipped test (missing chromium, a missing tool, an importorskip, a skipped
  module) is reported as a FAILURE naming the skip reason, so the summary shows 0 skipped;
  ``xfail`` is not affected.
- Hypothesis runs the "ci" profile: derandomised (fixed seed) and without the example database.
Locally Hypothesis is randomised (the "dev" profile) and skips stay skips.
"""

from __future__ import annotations

import copy
import os

import numpy as np
import pytest
from hypothesis import settings as hypothesis_settings

from core.constants import G, KNOT, RHO_W
from core.headon.system import HeadOnParams

def ci_enabled() -> bool:
    return os.environ.get("CI", "").strip().lower() not in ("", "0", "false", "no")


hypothesis_settings.register_profile("ci", derandomize=True, database=None, print_blob=True)
hypothesis_settings.register_profile("dev")
hypothesis_settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE") or ("ci" if ci_enabled() else "dev"))


def _skip_reason(longrepr) -> str:
    if isinstance(longrepr, tuple) and len(longrepr) == 3:
        return str(longrepr[2])
    return str(longrepr)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    rep = outcome.get_result()
    if ci_enabled() and rep.skipped and not hasattr(rep, "wasxfail"):
        rep.outcome = "failed"
        rep.longrepr = f"skipped in CI (CI is set, skips are failures): {_skip_reason(rep.longrepr)}"


@pytest.hookimpl(hookwrapper=True)
def pytest_make_collect_report(collector):
    outcome = yield
    rep = outcome.get_result()
    if ci_enabled() and rep.skipped:
        rep.outcome = "failed"
        rep.longrepr = f"module skipped in CI (CI is set, skips are failures): {_skip_reason(rep.longrepr)}"


ARCTIC = dict(
    length_m=196.6, mass_kg=38030e3, waterplane_area_m2=3900.0,
    stem_angle_rad=np.radians(30.0), waterline_angle_rad=np.radians(30.0),
    keq_n_m=8.0e6, speed_m_s=4 * KNOT, friction=0.1, added_mass_surge=0.05, added_mass_heave=0.85,
    pitch_gyradius=0.83, waterplane_gyradius=0.95, hull_stiffness_lambda=25.0, bending_modes=1,
)


def arctic(**over) -> HeadOnParams:
    """M.V. ARCTIC (report Table 2) with overrides; ``kappa=`` sets keq = kappa rho_w g Awp."""
    d = dict(ARCTIC)
    if "kappa" in over:
        d["keq_n_m"] = over.pop("kappa") * RHO_W * G * d["waterplane_area_m2"]
    d.update(over)
    return HeadOnParams(**d)


@pytest.fixture
def arctic_params():
    return arctic


def with_changes(case: dict, **changes) -> dict:
    """A deep copy of a JSON case with ``a__b__c=value`` set (``...`` removes the key)."""
    c = copy.deepcopy(case)
    for path, value in changes.items():
        node = c
        keys = path.split("__")
        for k in keys[:-1]:
            node = node.setdefault(k, {})
        if value is ...:
            node.pop(keys[-1], None)
        else:
            node[keys[-1]] = value
    return c
