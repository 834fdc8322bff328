"""Integrator-grade API (issue 13): non-finite numbers, typed jobs, one error schema, security scheme,
work budgets, job retention, HTTP details, open-mode quotas, the pages' session cookie, naming aliases
and the head-on answer cache. Tolerances: exact (status codes, locations, bytes) unless stated."""

from __future__ import annotations

import json
import base64
import re
import time
from contextlib import contextmanager

import pytest
from fastapi.testclient import TestClient

from app.schemas.headon import ARCTIC_EXAMPLE
from app.schemas.shoulder import SHOULDER_EXAMPLE
from app.settings import get_settings

ARCTIC_NAN = ('{"ship": {"length_m": %s, "displacement_t": 38030, "waterplane_area_m2": 3900, "stem_angle_deg": 30, '
              '"waterline_angle_deg": 30}, "ice": {"equivalent_stiffness_mn_m": 8.0}, "speed_kn": 4}')


@contextmanager
def service(tmp_path, monkeypatch, **env):
    monkeypatch.setenv("FMAX_DATA_DIR", str(tmp_path))
    monkeypatch.setenv("FMAX_WORKERS", "1")
    monkeypatch.delenv("FMAX_DASK_SCHEDULER", raising=False)
    for k, v in env.items():
        monkeypatch.setenv(f"FMAX_{k.upper()}", str(v))
    get_settings.cache_clear()
    from app.main import create_app

    try:
        app = create_app()
        with TestClient(app) as client:
            client.app_ref = app
            yield client
    finally:
        get_settings.cache_clear()


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    mp = pytest.MonkeyPatch()
    with service(tmp_path_factory.mktemp("integrator"), mp) as c:
        yield c
    mp.undo()


def wait_done(client, url, timeout=60.0, headers=None):
    t_end = time.monotonic() + timeout
    while True:
        j = client.get(url, headers=headers).json()
        if j.get("status") not in ("queued", "running"):
            return j
        assert time.monotonic() < t_end, f"timed out waiting; last {j}"
        time.sleep(0.05)


# ------------------------------------------------------------------ bad numbers

@pytest.mark.parametrize("literal", ["NaN", "Infinity", "-Infinity", "1e309", "-1e309"])
@pytest.mark.parametrize("path", ["/api/v1/headon", "/api/v1/headon/numerical", "/api/v1/c2-correction"])
def test_non_finite_literal_is_422_naming_the_field(client, path, literal):
    body = ARCTIC_NAN % literal
    if path.endswith("c2-correction"):
        body = body.replace('"ice": {"equivalent_stiffness_mn_m": 8.0}, ', '"pressure_c1_mpa": 3, "pressure_exponent_c2": 0.2, ')
    r = client.post(path, content=body, headers={"content-type": "application/json"})
    assert r.status_code == 422, r.text
    d = r.json()["detail"]
    assert d[0]["loc"] == ["body", "ship", "length_m"] and d[0]["type"] == "finite_number", d


def test_non_finite_in_a_job_input_is_422_at_input_path(client):
    body = '{"kind": "headon", "input": %s}' % (ARCTIC_NAN % "NaN")
    r = client.post("/api/v1/jobs", content=body, headers={"content-type": "application/json"})
    assert r.status_code == 422, r.text
    assert r.json()["detail"][0]["loc"] == ["body", "input", "ship", "length_m"]


# ------------------------------------------------------------------ HTTP details

def test_non_json_content_type_is_415(client):
    r = client.post("/api/v1/headon", content="length_m=5", headers={"content-type": "application/x-www-form-urlencoded"})
    assert r.status_code == 415 and "application/json" in r.json()["detail"]
    r = client.post("/api/v1/headon", content="{}", headers={"content-type": "text/plain"})
    assert r.status_code == 415
    # JSON with a charset, or a +json type, is JSON
    r = client.post("/api/v1/headon", json=ARCTIC_EXAMPLE, headers={"content-type": "application/json; charset=utf-8"})
    assert r.status_code == 200


def test_405_names_the_allowed_methods(client):
    r = client.put("/api/v1/headon", json=ARCTIC_EXAMPLE)
    assert r.status_code == 405 and r.headers["allow"] == "POST"
    r = client.patch("/api/v1/jobs/0b7c2f9e-3f37-4d43-9d0c-2a3b0c6b1f00")
    assert r.status_code == 405 and set(r.headers["allow"].split(", ")) == {"GET", "DELETE"}


def test_cors_exposes_location_retry_after_and_request_id(tmp_path, monkeypatch):
    with service(tmp_path, monkeypatch, cors_origins="https://tool.example") as c:
        r = c.get("/healthz", headers={"Origin": "https://tool.example"})
        exposed = {h.strip().lower() for h in r.headers["access-control-expose-headers"].split(",")}
        assert {"location", "retry-after", "x-request-id"} <= exposed


@pytest.mark.parametrize("query, loc", [("limit=0", ["query", "limit"]), ("limit=201", ["query", "limit"]),
                                        ("offset=-1", ["query", "offset"]), ("status=done", ["query", "status"]),
                                        ("kind=nope", ["query", "kind"])])
def test_list_bounds_are_422_at_the_query_parameter(client, query, loc):
    r = client.get(f"/api/v1/jobs?{query}")
    assert r.status_code == 422, r.text
    assert [e["loc"] for e in r.json()["detail"]] == [loc]


def test_error_locations_keep_the_users_own_dict_keys(client):
    """A ranges key that looks like a model name ("A", "Ship") or a pydantic branch name ("2(", "list[int]",
    "float") stays in the loc (both found by the fuzzer: such keys were dropped as if pydantic had added them
    for a union branch; the loc is now followed through the submitted JSON)."""
    from app.schemas.synthesis import RULE_SYNTHESIS_EXAMPLE

    for key in ("A", "Ship", "speed_kn", "2(", "list[int]", "float", "function-after"):
        text = json.dumps({**RULE_SYNTHESIS_EXAMPLE, "ranges": {key: {"min": 1, "max": 1e308}}}).replace("1e+308", "NaN")
        r = client.post("/api/v1/rules/synthesis", content=text, headers={"content-type": "application/json"})
        assert r.status_code == 422, r.text
        assert ["body", "ranges", key, "max"] in [e["loc"] for e in r.json()["detail"]], (key, r.json())


def test_error_locations_name_user_fields_not_pydantic_internals(client):
    body = {**ARCTIC_EXAMPLE, "ship": {**ARCTIC_EXAMPLE["ship"], "mass_distribution": {"x_over_l": [0, 1]}}}
    r = client.post("/api/v1/headon", json=body)
    assert r.status_code == 422
    locs = [e["loc"] for e in r.json()["detail"]]
    assert ["body", "ship", "mass_distribution", "mass_t_per_m"] in locs, locs
    assert not any(isinstance(p, str) and ("[" in p or p[:1].isupper()) for loc in locs for p in loc), locs
    r = client.post("/api/v1/jobs", json={"kind": "nope", "input": {}})
    assert [e["loc"] for e in r.json()["detail"]] == [["body", "kind"]]
    r = client.post("/api/v1/jobs", json={"kind": "shoulder", "input": {**SHOULDER_EXAMPLE, "ice": {"thickness_m": 3, "colour": 1}}})
    locs = [e["loc"] for e in r.json()["detail"]]
    assert ["body", "input", "ice", "colour"] in locs and not any("shoulder" in loc for loc in locs), locs


# ------------------------------------------------------------------ the OpenAPI document

def _doc(client):
    return client.get("/openapi.json").json()


def test_document_has_security_scheme_servers_license_contact(client):
    doc = _doc(client)
    assert doc["components"]["securitySchemes"]["ApiKey"] == {
        "type": "apiKey", "in": "header", "name": "X-API-Key",
        "description": doc["components"]["securitySchemes"]["ApiKey"]["description"]}
    assert doc["servers"] and doc["info"]["license"]["name"] == "MIT" and doc["info"]["contact"]["name"]
    for path, item in doc["paths"].items():
        for method, op in item.items():
            params = [p["name"].lower() for p in op.get("parameters", [])]
            assert "x-api-key" not in params, (path, method)
    # open mode (no FMAX_API_KEYS): the key is stated as optional, the service accepts every caller
    assert doc["paths"]["/api/v1/jobs"]["post"]["security"] == [{"ApiKey": []}, {}]
    assert client.post("/api/v1/cases", json={}).status_code == 422  # not 401: no key needed


def test_document_requires_the_key_when_the_service_has_keys(tmp_path, monkeypatch):
    with service(tmp_path, monkeypatch, api_keys="k1") as c:
        doc = _doc(c)
        for op_path, method in (("/api/v1/jobs", "post"), ("/api/v1/jobs", "get"), ("/api/v1/cases", "post")):
            assert doc["paths"][op_path][method]["security"] == [{"ApiKey": []}], (op_path, method)
        assert doc["paths"]["/api/v1/headon"]["post"]["security"] == []
        assert c.get("/api/v1/jobs").status_code == 401
        assert c.get("/api/v1/jobs", headers={"X-API-Key": "k1"}).status_code == 200


def test_every_operation_documents_its_4xx_answers_with_one_error_schema(client):
    doc = _doc(client)
    ref = {"$ref": "#/components/schemas/ErrorResponse"}
    for path, item in doc["paths"].items():
        for method, op in item.items():
            codes = {c for c in op["responses"] if c.startswith("4")}
            if path not in ("/healthz", "/metrics"):
                assert "422" in codes, (path, method)
            if "requestBody" in op:
                assert {"413", "415", "422"} <= codes, (path, method, codes)
            if "{" in path:
                assert "404" in codes, (path, method)
            for c in codes:
                assert op["responses"][c]["content"]["application/json"]["schema"] == ref, (path, method, c)
    assert "429" in doc["paths"]["/api/v1/jobs"]["post"]["responses"]
    assert "HTTPValidationError" not in doc["components"]["schemas"]


def test_jobs_are_a_union_discriminated_by_kind_of_every_registered_kind(client):
    from app.jobs.registry import kind_names

    doc = _doc(client)
    body = doc["paths"]["/api/v1/jobs"]["post"]["requestBody"]["content"]["application/json"]["schema"]
    assert body["discriminator"]["propertyName"] == "kind"
    assert set(body["discriminator"]["mapping"]) == set(kind_names())
    got = doc["paths"]["/api/v1/jobs/{job_id}"]["get"]["responses"]["200"]["content"]["application/json"]["schema"]
    assert set(got["discriminator"]["mapping"]) == set(kind_names())
    schemas = doc["components"]["schemas"]
    assert schemas["HeadonJobCreate"]["properties"]["input"] == {"$ref": "#/components/schemas/HeadOnRequest",
                                                                  "description": schemas["HeadonJobCreate"]["properties"]["input"]["description"]}
    for name in kind_names():
        job = schemas[got["discriminator"]["mapping"][name].rsplit("/", 1)[1]]
        result = job["properties"]["result"]
        refs = [a.get("$ref") for a in result.get("anyOf", [])]
        assert any(refs), (name, result)  # typed, not an untyped object
    kind_param = next(p for p in doc["paths"]["/api/v1/jobs"]["get"]["parameters"] if p["name"] == "kind")
    enum = next(a["enum"] for a in kind_param["schema"]["anyOf"] if "enum" in a)
    assert set(enum) == set(kind_names())


def test_a_newly_registered_kind_joins_the_typed_union():
    from pydantic import BaseModel

    from app.jobs import registry
    from app.schemas.common import Strict

    class EchoRequest(Strict):
        value_m: float

    class EchoResult(BaseModel):
        value_m: float

    registry.register_kind("echo_test", EchoRequest, lambda req, p, c: {"value_m": req.value_m}, result_model=EchoResult)
    try:
        models = registry.job_models()
        assert "echo_test" in models["names"]
        from pydantic import TypeAdapter

        ok = TypeAdapter(models["create"]).validate_python({"kind": "echo_test", "input": {"value_m": 2.0}})
        assert type(ok).__name__ == "EchoTestJobCreate" and ok.input.value_m == 2.0
    finally:
        registry.KINDS.pop("echo_test", None)
    assert "echo_test" not in registry.job_models()["names"]


def test_no_two_component_schemas_share_a_generated_name(client):
    names = list(_doc(client)["components"]["schemas"])
    snake = [re.sub(r"(?<!^)(?=[A-Z])", "_", n).lower() for n in names]
    assert len(set(snake)) == len(snake)


# ------------------------------------------------------------------ work budgets

def test_headon_over_the_work_budget_is_422_naming_budget_and_job_kind(tmp_path, monkeypatch):
    with service(tmp_path, monkeypatch, max_sync_work=1000) as c:
        r = c.post("/api/v1/headon", json=ARCTIC_EXAMPLE)
        assert r.status_code == 422, r.text
        e = r.json()["detail"][0]
        assert e["type"] == "work_budget" and "FMAX_MAX_SYNC_WORK" in e["msg"] and "'headon'" in e["msg"]
        r = c.post("/api/v1/headon/sweep", json={"case": ARCTIC_EXAMPLE, "parameter": "speed_kn", "values": [2 + 0.1 * i for i in range(30)]})
        e = r.json()["detail"][0]
        assert r.status_code == 422 and e["loc"] == ["body", "values"] and "'headon_sweep'" in e["msg"]
        # the same work as a job is accepted
        r = c.post("/api/v1/jobs", json={"kind": "headon", "input": ARCTIC_EXAMPLE})
        assert r.status_code == 202
        assert wait_done(c, r.headers["location"])["status"] == "succeeded"


def test_default_budget_admits_the_largest_headon_request(client):
    from app.schemas.headon import HeadOnRequest
    from app.services.budget import headon_work, max_sync_work

    biggest = {**ARCTIC_EXAMPLE, "ship": {**ARCTIC_EXAMPLE["ship"], "bending_modes": 5},
               "output": {"history_points": 5001, "girder_stations": 401, "station_histories_x_over_l": [0.1] * 10}}
    assert headon_work(HeadOnRequest.model_validate(biggest)) <= max_sync_work()


# ------------------------------------------------------------------ retention and listing

def test_delete_of_a_finished_job_removes_it(client):
    r = client.post("/api/v1/jobs", json={"kind": "headon", "input": ARCTIC_EXAMPLE})
    loc = r.headers["location"]
    j = wait_done(client, loc)
    assert j["status"] == "succeeded" and j["expires_at"] > j["finished_at"]
    r = client.delete(loc)
    assert r.status_code == 200 and r.json()["status"] == "succeeded"
    assert client.get(loc).status_code == 404
    assert client.delete(loc).status_code == 404


def test_finished_jobs_expire_after_the_retention_period(tmp_path, monkeypatch):
    with service(tmp_path, monkeypatch, job_retention_days=1e-6) as c:  # 86 ms
        r = c.post("/api/v1/jobs", json={"kind": "headon", "input": ARCTIC_EXAMPLE})
        loc = r.headers["location"]
        t_end = time.monotonic() + 60
        while c.get(loc).status_code == 200:  # finished, then expired
            assert time.monotonic() < t_end
            time.sleep(0.05)
        assert c.get(loc).status_code == 404
        assert c.get("/api/v1/jobs").json()["total"] == 0


def test_list_filters_by_kind_and_status(client):
    a = client.post("/api/v1/jobs", json={"kind": "headon", "input": ARCTIC_EXAMPLE}).headers["location"]
    b = client.post("/api/v1/jobs", json={"kind": "headon_sweep", "input": {"case": ARCTIC_EXAMPLE, "parameter": "speed_kn",
                                                                              "values": [2, 3]}}).headers["location"]
    wait_done(client, a), wait_done(client, b)
    sweeps = client.get("/api/v1/jobs?kind=headon_sweep&status=succeeded").json()
    assert sweeps["items"] and all(i["kind"] == "headon_sweep" and i["status"] == "succeeded" for i in sweeps["items"])
    assert b.rsplit("/", 1)[1] in [i["id"] for i in sweeps["items"]]
    assert a.rsplit("/", 1)[1] not in [i["id"] for i in sweeps["items"]]


def test_open_mode_quota_is_per_client_address(tmp_path, monkeypatch):
    slow = {**SHOULDER_EXAMPLE, "simulation": {"dt_s": 0.0002, "duration_s": 60.0}}
    with service(tmp_path, monkeypatch, max_active_jobs_per_owner=1) as c:
        other = TestClient(c.app_ref, client=("10.0.0.2", 50000))
        first = c.post("/api/v1/jobs", json={"kind": "shoulder", "input": slow})
        assert first.status_code == 202
        assert c.post("/api/v1/jobs", json={"kind": "shoulder", "input": slow}).status_code == 429
        r = other.post("/api/v1/jobs", json={"kind": "shoulder", "input": slow})
        assert r.status_code == 202, "another address has its own quota"
        for loc in (first.headers["location"], r.headers["location"]):
            c.delete(loc)


# ------------------------------------------------------------------ the pages' session cookie

def test_html_job_pages_with_api_keys_use_a_signed_session_cookie_and_csrf(tmp_path, monkeypatch):
    from app.web.jobs import _flatten

    with service(tmp_path, monkeypatch, api_keys="k1,k2") as c:
        r = c.get("/jobs/0b7c2f9e-3f37-4d43-9d0c-2a3b0c6b1f00")
        assert r.status_code == 401 and 'id="session-form"' in r.text
        assert c.post("/session", data={"api_key": "wrong", "next": "/shoulder"}, follow_redirects=False).status_code == 401
        r = c.post("/session", data={"api_key": "k1", "next": "https://evil.example/"}, follow_redirects=False)
        assert r.status_code == 303 and r.headers["location"] == "/shoulder"  # no open redirect
        cookie = r.headers["set-cookie"]
        assert "HttpOnly" in cookie and "SameSite=strict" in cookie and "Max-Age=" in cookie
        # the key itself is not in the cookie: its signed payload holds the owner's hash and the CSRF token only
        # (a substring test on the whole cookie fails at random: base64 signatures contain "k1" now and then)
        value = cookie.split(";")[0].split("=", 1)[1]
        payload = json.loads(base64.urlsafe_b64decode(value.split(".")[0] + "=="))
        assert set(payload) == {"owner", "csrf"} and payload["owner"].startswith("key:") and "k1" not in payload["owner"]
        token = re.search(r'name="csrf_token" value="([^"]+)"', c.get("/shoulder").text).group(1)
        form = {k: str(v) for k, v in _flatten({**SHOULDER_EXAMPLE, "simulation": {"duration_s": 1.0}}).items()}
        assert c.post("/shoulder/jobs", data=form, follow_redirects=False).status_code == 403
        r = c.post("/shoulder/jobs", data={**form, "csrf_token": token}, follow_redirects=False)
        assert r.status_code == 303
        page = c.get(r.headers["location"])
        assert page.status_code == 200
        job_id = r.headers["location"].split("/")[2].split("?")[0]
        assert c.get(f"/api/v1/jobs/{job_id}").status_code == 200  # the page script's poll works
        assert c.delete(f"/api/v1/jobs/{job_id}").status_code == 403  # no CSRF header
        csrf = re.search(r'data-csrf="([^"]+)"', page.text).group(1)
        assert c.delete(f"/api/v1/jobs/{job_id}", headers={"X-CSRF-Token": csrf}).status_code == 200
        c.cookies.set("fmax_session", cookie.split(";")[0].split("=", 1)[1][:-2] + "xx")  # tampered signature
        assert c.get(f"/api/v1/jobs/{job_id}").status_code == 401
        c.cookies.clear()
        assert c.get(f"/api/v1/jobs/{job_id}", headers={"X-API-Key": "k2"}).status_code == 404  # another key


# ------------------------------------------------------------------ names and the cache

def test_consistent_names_and_their_deprecated_aliases_agree(client):
    old = client.post("/api/v1/shoulder/estimate", json=SHOULDER_EXAMPLE).json()
    new = client.post("/api/v1/shoulder/estimate", json={**SHOULDER_EXAMPLE, "ice": {
        "floe_diameter_m": 100, "thickness_m": 3, "crushing_pressure_mpa": 0.1}}).json()
    assert new["fmax_normal_mn"] == pytest.approx(old["fmax_mn"], rel=1e-12)
    assert new["energy_mj"] == pytest.approx(old["energy_kj"] / 1e3, rel=1e-12)
    r = client.post("/api/v1/shoulder/estimate", json={**SHOULDER_EXAMPLE, "ice": {
        "floe_diameter_m": 100, "floe_radius_m": 20, "thickness_m": 3}})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "ice"]
    schemas = _doc(client)["components"]["schemas"]
    assert schemas["ShoulderIce"]["properties"]["floe_radius_m"]["deprecated"] is True
    assert schemas["ShoulderIce"]["properties"]["crushing_pressure_kpa"]["deprecated"] is True
    assert schemas["ShoulderEstimateResult"]["properties"]["fmax_mn"]["deprecated"] is True
    assert schemas["ShoulderEstimateResult"]["properties"]["energy_kj"]["deprecated"] is True


def test_identical_headon_requests_get_the_cached_identical_answer(client):
    from app.services.headon import HEADON_CACHE

    HEADON_CACHE.clear()
    a = client.post("/api/v1/headon", json=ARCTIC_EXAMPLE)
    b = client.post("/api/v1/headon", json=dict(reversed(list(ARCTIC_EXAMPLE.items()))))  # same case, other key order
    c = client.post("/api/v1/headon", json={**ARCTIC_EXAMPLE, "speed_kn": 5})
    assert (a.headers["x-cache"], b.headers["x-cache"], c.headers["x-cache"]) == ("miss", "hit", "miss")
    assert a.content == b.content and a.json()["fmax_normal_mn"] != c.json()["fmax_normal_mn"]
