"""Schemathesis fuzzing of the job and case records' operations (/api/v1/jobs, /api/v1/cases):
every operation holds its documented contract, and a non-finite number in any body is a 422
naming the field.

The checks, settings and the job-service fixture are in tests/app/fuzzing.py.
"""

from __future__ import annotations

from tests.app.fuzzing import RECORDS, app_and_schema, fuzz_tests
from tests.app.fuzzing import job_service_running  # noqa: F401  (the module's autouse fixture)

APP, _schema = app_and_schema()
schema = _schema.include(path_regex=RECORDS)
posts = _schema.include(path_regex=RECORDS, method="POST")  # one include: chained ones add up

test_every_operation_holds_its_contract, test_non_finite_numbers_in_any_body_are_422_naming_the_field = \
    fuzz_tests(schema, posts, APP)
