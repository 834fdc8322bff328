"""The shared parts of the schemathesis fuzzing of the app's own OpenAPI document (issue 9):
tests/app/test_schemathesis.py fuzzes the analyses, tests/app/test_schemathesis_records.py the
job and case records (``RECORDS``). Two modules, so that pytest-xdist's ``--dist loadfile`` gives
them to two workers (POST /api/v1/jobs alone, a union of every job kind, draws ~4000 cases).

At least 200 generated cases per operation: no 500, no response that violates the documented
schema, no undocumented status code or content type. (``positive_data_acceptance`` is not
asserted: cross-field rules such as "exactly one of speed_kn, speed_m_s" are not expressible in
the JSON schema, so schema-valid bodies may rightly get a 422.) The per-operation case counts are
printed at the end of each module.
"""

from __future__ import annotations

import collections
import os
import sys

import pytest
import schemathesis
from hypothesis import HealthCheck, settings
from schemathesis.checks import positive_data_acceptance

from app.jobs.registry import kind_names
from app.settings import get_settings

CASES_PER_OPERATION = int(os.environ.get("FMAX_FUZZ_CASES", "200"))
COUNTS: collections.Counter = collections.Counter()
#: the operations of tests/app/test_schemathesis_records.py (the others: tests/app/test_schemathesis.py)
RECORDS = r"^/api/v1/(jobs|cases)"

CONTRACT_SETTINGS = settings(max_examples=CASES_PER_OPERATION, deadline=None,
                             suppress_health_check=list(HealthCheck), derandomize=True)


def app_and_schema():
    """A new app and its schemathesis schema (the document built first: the loader's first
    request must not wait for it, 10 s loader timeout)."""
    from app.main import create_app

    app = create_app()
    app.openapi()
    return app, schemathesis.openapi.from_asgi("/openapi.json", app)


@pytest.fixture(scope="module", autouse=True)
def job_service_running(tmp_path_factory, request):
    """The job service of the module's APP runs (its lifespan) while the fuzzer calls it, on a temporary store."""
    mp = pytest.MonkeyPatch()
    mp.setenv("FMAX_DATA_DIR", str(tmp_path_factory.mktemp("fuzz")))
    mp.setenv("FMAX_WORKERS", "1")
    mp.setenv("FMAX_JOB_WALL_TIME_S", "2")  # generated 3D jobs are valid but may be long: cap them
    mp.setenv("FMAX_MAX_QUEUED_JOBS", "25")
    mp.delenv("FMAX_DASK_SCHEDULER", raising=False)
    get_settings.cache_clear()
    from fastapi.testclient import TestClient

    COUNTS.clear()
    with TestClient(request.module.APP):
        yield
    get_settings.cache_clear()
    mp.undo()
    summary = ", ".join(f"{op} {n}" for op, n in sorted(COUNTS.items()))
    line = f"schemathesis: {sum(COUNTS.values())} cases over {len(COUNTS)} operations: {summary}"
    capture = request.config.pluginmanager.getplugin("capturemanager")
    with capture.global_and_fixture_disabled():
        sys.stdout.write(f"\n{line}\n")


def check_contract(case) -> None:
    COUNTS[case.operation.label] += 1
    case.call_and_validate(excluded_checks=[positive_data_acceptance])


# ------------------------------------------------------------------ non-finite numbers (issue 13)
# JSON has no NaN or Infinity, but Python's parser accepts the literals NaN, Infinity, -Infinity and
# turns an overflowing literal (1e309) into inf. The schemathesis generator never emits them, so each
# generated valid body gets one numeric leaf replaced by such a literal: every POST must answer 422
# with that leaf's path in ``loc`` (never a 500, never a 200).

NON_FINITE = ("NaN", "Infinity", "-Infinity", "1e309", "-1e309")
NON_FINITE_CASES = int(os.environ.get("FMAX_FUZZ_NONFINITE_CASES", "25"))
SENTINEL = 8.123456789e-300  # a float that no generated body contains


def _numeric_leaves(value, path=()):
    if isinstance(value, bool):
        return
    if isinstance(value, (int, float)):
        yield path
    elif isinstance(value, dict):
        for k, v in value.items():
            yield from _numeric_leaves(v, (*path, k))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            yield from _numeric_leaves(v, (*path, i))


def _set(value, path, new):
    if not path:
        return new
    out = dict(value) if isinstance(value, dict) else list(value)
    out[path[0]] = _set(value[path[0]], path[1:], new)
    return out


NON_FINITE_SETTINGS = settings(max_examples=NON_FINITE_CASES, deadline=None,
                               suppress_health_check=list(HealthCheck), derandomize=True)


def check_non_finite(app, case) -> None:
    import hashlib
    import json

    leaves = list(_numeric_leaves(case.body)) if isinstance(case.body, (dict, list)) else []
    if not leaves:
        return  # a body without numbers (counted below only when one is replaced)
    if case.formatted_path == "/api/v1/jobs" and case.body.get("kind") not in kind_names():
        return  # the generator sometimes leaves out the discriminator: that body is refused at body.kind anyway
    # which leaf and which literal: spread over the generated bodies, reproducibly (derandomized run)
    h = int(hashlib.sha256(json.dumps(case.body, sort_keys=True).encode()).hexdigest(), 16)
    path = leaves[h % len(leaves)]
    literal = NON_FINITE[(h // len(leaves)) % len(NON_FINITE)]
    text = json.dumps(_set(case.body, path, SENTINEL)).replace(repr(SENTINEL), literal)
    assert literal in text
    from fastapi.testclient import TestClient

    client = TestClient(app, raise_server_exceptions=False)
    r = client.post(case.formatted_path, content=text, headers={"content-type": "application/json"})
    COUNTS[f"non-finite {case.operation.label}"] += 1
    assert r.status_code == 422, (case.formatted_path, path, literal, r.status_code, r.text[:300])
    locs = [e["loc"] for e in r.json()["detail"]]
    want = ["body", *[str(p) if isinstance(p, str) else p for p in path]]
    # the error names the leaf (or, for a union member, the field that holds it)
    assert any(loc[: len(want)] == want or want[: len(loc)] == loc and len(loc) > 1 for loc in locs), (want, locs)


def fuzz_tests(schema, posts, app):
    """The two tests of a fuzzing module over ``schema`` (its POST operations: ``posts``), calling ``app``."""

    @schema.parametrize()
    @CONTRACT_SETTINGS
    def test_every_operation_holds_its_contract(case):
        check_contract(case)

    @posts.parametrize()
    @NON_FINITE_SETTINGS
    def test_non_finite_numbers_in_any_body_are_422_naming_the_field(case):
        check_non_finite(app, case)

    return test_every_operation_holds_its_contract, test_non_finite_numbers_in_any_body_are_422_naming_the_field
