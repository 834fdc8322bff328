"""Shared fixtures: the report's M.V. ARCTIC case (Tables 1-2) in SI; CI policies (issue 18).

CI policies (active when the environment variable ``CI`` is set to anything but "", "0", "false"):
- no silent skips: a skipped test (missing chromium, a missing tool, an importorskip, a skipped
  module) is reported as a FAILURE naming the skip reason, so the summary shows 0 skipped;
  ``xfail`` is not affected.
- Hypothesis runs the "ci" profile: derandomised (fixed seed) and without the example database.
Always (CI or not):
- every collected test has its own node id; two tests with one id fail the collection. pytest-xdist
  schedules by node id (``collection.index(nodeid)``), so of several tests sharing an id only the
  first runs, silently. schemathesis 4.32's ``schema.parametrize()`` under pytest 9.2 gave every
  operation the function's bare id (pytest 9.2 builds a Function's id from ``originalname`` and
  the callspec, and schemathesis passes neither the operation): 30 of its 32 generated tests never
  ran in the parallel suite. Its items get the operation label as their id's parameter here.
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


def _operation_node_ids(items) -> None:
    """Give each schemathesis-generated test the id ``test_x[<operation label>]`` (module docstring)."""
    for item in items:
        label = getattr(item, "operation_label", None)
        if label and item.id.params is None:
            item._id = item.id.with_params(label)


def duplicate_node_ids(items) -> dict[str, int]:
    """Node ids that more than one collected item carries, with their counts."""
    counts: dict[str, int] = {}
    for item in items:
        counts[item.nodeid] = counts.get(item.nodeid, 0) + 1
    return {k: n for k, n in counts.items() if n > 1}


def pytest_collection_modifyitems(session, config, items):
    _operation_node_ids(items)
    dupes = duplicate_node_ids(items)
    if dupes:
        listing = "; ".join(f"{k} x{n}" for k, n in sorted(dupes.items()))
        raise pytest.UsageError(f"tests share node ids (pytest-xdist would run only the first of each): {listing}")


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
