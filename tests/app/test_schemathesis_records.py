"""Schemathesis fuzzing of the job and case records' operations (/api/v1/jobs, /api/v1/cases):
every operation holds its documented contract, and a non-finite number in any body is a 422
naming the field.

The checks, settings and the job-service fixture are in tests/app/fuzzing.py.
"""

from __future__ import annotations

from tests.app.fuzzing import (  # noqa: F401  (job_service_running: the module's autouse fixture)
    CONTRACT_SETTINGS,
    NON_FINITE_SETTINGS,
    RECORDS,
    app_and_schema,
    check_contract,
    check_non_finite,
    job_service_running,
)

APP, _schema = app_and_schema()
schema = _schema.include(path_regex=RECORDS)
posts = _schema.include(path_regex=RECORDS, method="POST")  # one include: chained ones add up


@schema.parametrize()
@CONTRACT_SETTINGS
def test_every_operation_holds_its_contract(case):
    check_contract(case)


@posts.parametrize()
@NON_FINITE_SETTINGS
def test_non_finite_numbers_in_any_body_are_422_naming_the_field(case):
    check_non_finite(APP, case)
