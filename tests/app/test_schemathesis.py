"""Schemathesis fuzzing of the analyses' operations (all but the job and case records, which
tests/app/test_schemathesis_records.py fuzzes): every operation holds its documented contract, and
a non-finite number in any body is a 422 naming the field.

The checks, settings and the job-service fixture are in tests/app/fuzzing.py.
"""

from __future__ import annotations

from tests.app.fuzzing import RECORDS, app_and_schema, fuzz_tests
from tests.app.fuzzing import job_service_running  # noqa: F401  (the module's autouse fixture)

APP, _schema = app_and_schema()
schema = _schema.exclude(path_regex=RECORDS)
posts = schema.include(method="POST")

test_every_operation_holds_its_contract, test_non_finite_numbers_in_any_body_are_422_naming_the_field = \
    fuzz_tests(schema, posts, APP)


def test_the_two_fuzzing_modules_cover_every_operation_once():
    from tests.app import test_schemathesis_records as records

    def labels(s):
        return {r.ok().label for r in s.get_all_operations()}

    every = {f"{m.upper()} {p}" for p, item in APP.openapi()["paths"].items() for m in item
             if m in ("get", "put", "post", "delete", "patch")}
    mine, theirs = labels(schema), labels(records.schema)
    assert not mine & theirs
    assert mine | theirs == every
    assert {r.ok().label for r in posts.get_all_operations()} == {x for x in mine if x.startswith("POST ")}
    assert {r.ok().label for r in records.posts.get_all_operations()} == {x for x in theirs if x.startswith("POST ")}
