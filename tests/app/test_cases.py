"""Cases (docs/api.md "Cases"; issue 14): saved, revisioned, owned, hashed; HTML, PDF, compare, round trip.

Every test runs on its own SQLite file (Settings overridden) with two API keys, k1 and k2.
"""

from __future__ import annotations

import copy
import hashlib
import io
import json
import sqlite3

import pytest
from fastapi.testclient import TestClient

from app.db import migrate, schema_version
from app.main import app
from app.schemas.cases import CASE_EXAMPLE
from app.services.cases import CaseStore, input_sha256
from app.settings import Settings, get_settings

K1, K2 = {"X-API-Key": "k1"}, {"X-API-Key": "k2"}


@pytest.fixture
def client(tmp_path):
    app.dependency_overrides[get_settings] = lambda: Settings(data_dir=tmp_path, api_keys="k1,k2")
    try:
        yield TestClient(app)
    finally:
        app.dependency_overrides.pop(get_settings, None)


def body(**changes) -> dict:
    b = copy.deepcopy(CASE_EXAMPLE)
    b["options"] = {"polar_class": "none", "numerical": "none", "c2_study": False}
    b.update(changes)
    return b


def create(client, b=None, headers=K1) -> dict:
    r = client.post("/api/v1/cases", json=b or body(), headers=headers)
    assert r.status_code == 201, r.text
    assert r.headers["location"] == f"/api/v1/cases/{r.json()['id']}"
    return r.json()


def test_create_answers_201_location_and_revision_1_with_defaults_filled(client):
    c = create(client, {k: v for k, v in body().items() if k != "options"})
    assert c["revision"] == 1 and c["revisions"] == 1
    assert c["options"] == {"polar_class": "none", "numerical": "none", "c2_study": False}
    assert c["input"]["ship"]["youngs_modulus_gpa"] == 207  # a default of HeadOnRequest, filled
    hashed = {"analysis": c["analysis"], "input": c["input"], "options": c["options"]}
    assert c["input_sha256"] == hashlib.sha256(json.dumps(hashed, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def test_update_adds_a_revision_and_revision_1_reads_back_unchanged(client):
    c1 = create(client)
    r = client.put(f"/api/v1/cases/{c1['id']}", json=body(input={**body()["input"], "speed_kn": 6}), headers=K1)
    assert r.status_code == 200 and r.json()["revision"] == 2
    again = client.get(f"/api/v1/cases/{c1['id']}/revisions/1", headers=K1).json()
    assert {k: v for k, v in again.items() if k != "revisions"} == {k: v for k, v in c1.items() if k != "revisions"}
    assert again["revisions"] == 2
    latest = client.get(f"/api/v1/cases/{c1['id']}", headers=K1).json()
    assert latest["revision"] == 2 and latest["input"]["speed_kn"] == 6
    assert client.get(f"/api/v1/cases/{c1['id']}/revisions/3", headers=K1).status_code == 404
    assert client.get(f"/api/v1/cases/{c1['id']}/revisions/0", headers=K1).status_code == 422


def test_list_is_newest_first_with_paging(client):
    ids = [create(client, body(title=f"case {i}"))["id"] for i in range(3)]
    r = client.get("/api/v1/cases?limit=2&offset=0", headers=K1).json()
    assert r["total"] == 3 and [c["id"] for c in r["items"]] == ids[::-1][:2]
    assert [c["id"] for c in client.get("/api/v1/cases?limit=2&offset=2", headers=K1).json()["items"]] == ids[:1]


def test_a_case_is_invisible_to_another_key(client):
    c = create(client)
    for path in (f"/api/v1/cases/{c['id']}", f"/api/v1/cases/{c['id']}/revisions/1", f"/cases/{c['id']}",
                 f"/cases/{c['id']}/report.pdf", f"/cases/{c['id']}/input.json", f"/cases/{c['id']}/compare?a=1&b=1"):
        assert client.get(path, headers=K2).status_code == 404, path
    assert client.put(f"/api/v1/cases/{c['id']}", json=body(), headers=K2).status_code == 404
    assert client.get("/api/v1/cases", headers=K2).json() == {"items": [], "total": 0}
    assert client.get("/api/v1/cases").status_code == 401


def test_hash_changes_with_an_option_and_not_with_a_title(client):
    base = create(client)
    renamed = create(client, body(title="another title", ship_name="other", author="X", notes="n"))
    optioned = create(client, body(options={"polar_class": "PC4", "numerical": "none", "c2_study": False}))
    assert renamed["input_sha256"] == base["input_sha256"]
    assert optioned["input_sha256"] != base["input_sha256"]


@pytest.mark.parametrize("change, loc", [
    ({"title": ""}, ["body", "title"]), ({"ship_name": "x" * 301}, ["body", "ship_name"]),
    ({"notes": "x" * 20001}, ["body", "notes"]), ({"analysis": "shoulder"}, ["body", "analysis"]),
    ({"options": {"polar_class": "PC9"}}, ["body", "options", "polar_class"]), ({"colour": 1}, ["body", "colour"]),
])
def test_bad_case_bodies_are_422_naming_the_field(client, change, loc):
    r = client.post("/api/v1/cases", json=body(**change), headers=K1)
    assert r.status_code == 422 and any(e["loc"][:len(loc)] == loc for e in r.json()["detail"]), r.text


def test_exported_case_file_round_trips_by_api_and_by_form_upload(client):
    c = create(client, body(notes="line 1\nline 2 ü"))
    r = client.get(f"/cases/{c['id']}/input.json", headers=K1)
    assert r.headers["content-disposition"] == f'attachment; filename="{c["id"]}-r1-input.json"'
    again = create(client, r.json())
    strip = lambda d: {k: v for k, v in d.items() if k not in ("id", "created_at", "updated_at")}
    assert strip(again) == strip(c)
    up = client.post("/cases", files={"case_file": ("x.json", r.content, "application/json")}, headers=K1,
                     follow_redirects=False)
    assert up.status_code == 303
    new_id = up.headers["location"].split("/")[-1]
    assert strip(client.get(f"/api/v1/cases/{new_id}", headers=K1).json()) == strip(c)


def test_script_in_a_ship_name_is_escaped_in_html_and_pdf(client):
    from pypdf import PdfReader

    evil = '<script>alert(1)</script>"x'
    c = create(client, body(ship_name=evil, title=evil))
    page = client.get(f"/cases/{c['id']}", headers=K1).text
    assert evil not in page and "&lt;script&gt;alert(1)&lt;/script&gt;" in page
    assert "<script>" not in client.get("/cases", headers=K1).text
    pdf = client.get(f"/cases/{c['id']}/report.pdf", headers=K1)
    text = "\n".join(p.extract_text() for p in PdfReader(io.BytesIO(pdf.content)).pages)
    assert "<script>alert(1)</script>" in text  # shown as text, in the header and the title block


def test_pdf_pages_carry_the_header_and_page_i_of_n(client):
    from pypdf import PdfReader

    c = create(client, body(options={"polar_class": "PC4", "numerical": "none", "c2_study": False}))
    r = client.get(f"/cases/{c['id']}/report.pdf", headers=K1)
    assert r.status_code == 200 and r.headers["content-type"] == "application/pdf"
    assert r.headers["content-disposition"] == f'attachment; filename="{c["id"]}-r1-report.pdf"'
    pages = PdfReader(io.BytesIO(r.content)).pages
    n = len(pages)
    assert n >= 3
    for i, p in enumerate(pages, 1):
        t = p.extract_text()
        assert f"Page {i} of {n}" in t
        assert c["title"] in t and c["id"] in t and "revision 1" in t and c["input_sha256"][:12] in t
    first = pages[0].extract_text()
    for v in ("Refit 2027", "M.V. ARCTIC", "PC4", "A. Engineer", "B. Checker"):
        assert v in first


def test_report_page_shows_identity_hash_build_history_and_method_links(client):
    c1 = create(client)
    client.put(f"/api/v1/cases/{c1['id']}", json=body(checker="C. Checker"), headers=K1)
    page = client.get(f"/cases/{c1['id']}?revision=1", headers=K1).text
    assert c1["input_sha256"] in page and 'id="build-commit"' in page and 'id="history-table"' in page
    assert 'href="/docs/methods/theory.md"' in page and "hogging" in page
    for name in ("theory.md", "api.md", "equations.md"):
        assert client.get(f"/docs/methods/{name}").status_code == 200
    assert client.get("/docs/methods/..%2Fapp%2Fmain.py").status_code == 404
    assert client.get(f"/cases/{c1['id']}?revision=x", headers=K1).status_code == 422


def test_compare_marks_the_changed_input_and_results(client):
    c = create(client)
    client.put(f"/api/v1/cases/{c['id']}", json=body(input={**body()["input"], "speed_kn": 6}), headers=K1)
    page = client.get(f"/cases/{c['id']}/compare?a=1&b=2", headers=K1).text
    row = page.split("<code>input.speed_kn</code>")[1].split("</tr>")[0]
    assert "changed" in row and ">4<" in row.replace(".0<", "<") and ">6<" in row.replace(".0<", "<")
    title_row = page.split("<code>title</code>")[1].split("</tr>")[0]
    assert "changed" not in title_row
    fmax_row = page.split("Maximum normal bow force")[1].split("</tr>")[0]
    assert "changed" in fmax_row


def test_form_creates_then_adds_a_revision_and_accepts_a_decimal_comma(client):
    from app.schemas.headon import ARCTIC_EXAMPLE
    from app.web.forms import form_values

    values = form_values(ARCTIC_EXAMPLE) | {"title": "by form", "ship_name": "M.V. ARCTIC", "speed": "4,5",
                                           "polar_class": "none", "numerical": "none"}
    r = client.post("/cases", data=values, headers=K1, follow_redirects=False)
    assert r.status_code == 303, r.text
    cid = r.headers["location"].split("/")[-1]
    c = client.get(f"/api/v1/cases/{cid}", headers=K1).json()
    assert c["input"]["speed_kn"] == 4.5 and c["title"] == "by form"
    r = client.post(f"/cases/{cid}/edit", data=values | {"title": ""}, headers=K1)
    assert r.status_code == 422 and 'id="f-title-error"' in r.text
    r = client.post(f"/cases/{cid}/edit", data=values | {"c2_study": "1"}, headers=K1, follow_redirects=False)
    assert r.status_code == 303 and client.get(f"/api/v1/cases/{cid}", headers=K1).json()["revision"] == 2


def test_cases_survive_a_new_store_on_the_same_file(tmp_path):
    from app.schemas.cases import CaseRequest
    from app.services.cases import create_case

    s = CaseStore(tmp_path / "db.sqlite")
    c = create_case(s, CaseRequest.model_validate_json(json.dumps(body())), "anonymous")
    again = CaseStore(tmp_path / "db.sqlite").get(c["id"], "anonymous")
    assert again == c and input_sha256(again) == c["input_sha256"]
    with pytest.raises(sqlite3.DatabaseError, match="immutable"):
        sqlite3.connect(tmp_path / "db.sqlite").execute("UPDATE case_revisions SET title = 'x'" if False else
                                                       "UPDATE case_revisions SET body = '{}'")


def test_migrations_apply_once_in_order_and_jobs_share_the_file(tmp_path):
    from app.jobs.store import JobStore

    path = tmp_path / "db.sqlite"
    JobStore(path)
    CaseStore(path)
    c = sqlite3.connect(path, isolation_level=None)
    assert schema_version(c, "jobs") == 2 and schema_version(c, "cases") == 1
    calls = []
    steps = ((1, "CREATE TABLE t (a)"), (2, lambda conn: calls.append(2)))
    assert migrate(c, "demo", steps) == 2 and migrate(c, "demo", steps) == 2
    assert calls == [2]  # the second run applied nothing
    with pytest.raises(ValueError):
        migrate(c, "demo", ((2, "x"), (1, "y")))
