"""Design studies page (issue 8): the sweep and floe-size pages show the API's numbers, validate their
entries with 422 and the message next to the field, escape user strings, and never give a 500."""

from __future__ import annotations

import base64
import csv
import io
import re
from urllib.parse import urlencode

import numpy as np
import pytest
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_web import EVIL, check_html

from app.main import app
from app.schemas.headon import ARCTIC_EXAMPLE, ARCTIC_FLOE_EXAMPLE
from app.schemas.studies import FLOE_SIZE_EXAMPLE
from app.web.forms import form_values, share_query
from app.web.studies import STUDY_FIELDS, SWEEP_PARAMS

client = TestClient(app)


def cells(html: str, col: str) -> list[float]:
    return [float(v) for v in re.findall(rf'data-col="{col}" data-value="([^"]*)"', html)]


def field_block(html: str, name: str) -> str:
    dom = "f-" + name.replace(".", "-")
    return html.split(f'id="{dom}-field"')[1].split('<div class="field')[0]


def test_studies_page_has_both_forms_and_is_linked():
    r = client.get("/studies")
    assert r.status_code == 200
    check_html(r.text)
    assert 'id="sweep-form"' in r.text and 'id="floe-form"' in r.text
    for p in SWEEP_PARAMS:
        assert f'<option value="{p.key}"' in r.text
    assert "M.V. ARCTIC example" in r.text
    rep = client.get("/report?" + share_query(form_values(ARCTIC_EXAMPLE)))
    link = re.search(r'id="studies-link" href="([^"]+)"', rep.text).group(1).replace("&amp;", "&")
    page = client.get(link)
    assert page.status_code == 200 and "the case of the report link" in page.text
    assert 'type="hidden" name="ship.length_m" value="196.6"' in page.text  # the case travels with the forms


@pytest.mark.parametrize("key,lo,hi,n", [("speed_kn", 2, 10, 5), ("kappa", 0.1, 1.0, 10), ("stem_angle_deg", 20, 40, 5),
                                          ("geosim_scale", 0.5, 2, 4), ("friction", 0, 0.2, 3)])
def test_sweep_table_equals_api(key, lo, hi, n):
    p = {q.key: q for q in SWEEP_PARAMS}[key]
    r = client.get("/studies/sweep?" + urlencode({"sw.parameter": key, "sw.from": lo, "sw.to": hi, "sw.points": n}))
    assert r.status_code == 200, re.findall(r'class="error">([^<]*)', r.text)
    check_html(r.text)
    values = np.linspace(lo, hi, n).tolist()
    a = client.post("/api/v1/headon/sweep", json={"case": ARCTIC_EXAMPLE, "parameter": p.api, "values": values,
                                                   "include_modes": key == "kappa"})
    assert a.status_code == 200
    aj = a.json()
    for col in ("fmax_normal_mn", "fmax_vertical_mn", "rule_fmax_normal_mn", "kappa", "time_of_max_s"):
        assert cells(r.text, col) == aj[col], col  # identical: the same function
    assert 'id="fig-sweep"' in r.text
    href = re.search(r'id="sweep-csv" href="data:text/csv;base64,([^"]+)"', r.text).group(1)
    rows = list(csv.reader(io.StringIO(base64.b64decode(href).decode())))
    assert rows[0][0] == aj["parameter"] and [float(x[1]) for x in rows[1:]] == aj["fmax_normal_mn"]
    if key == "kappa":
        assert 'id="fig-kappa-modes"' in r.text and 'id="kappa-modes-table"' in r.text
        assert f"{aj['amplitudes'][0][0]:.4g}" in r.text.split('id="kappa-modes-table"')[1]
    else:
        assert 'id="fig-kappa-modes"' not in r.text


def test_sweep_on_the_case_of_a_report_link():
    case = dict(ARCTIC_EXAMPLE, speed_kn=6)
    q = share_query(form_values(case))
    r = client.get(f"/studies/sweep?{q}&" + urlencode({"sw.parameter": "kappa", "sw.from": 0.2, "sw.to": 0.6, "sw.points": 3}))
    assert r.status_code == 200
    aj = client.post("/api/v1/headon/sweep", json={"case": case, "parameter": "ice.kappa", "values": [0.2, 0.4, 0.6]}).json()
    assert cells(r.text, "fmax_normal_mn") == aj["fmax_normal_mn"]


def test_floe_parameters_use_the_floe_example_and_c2_uses_c1():
    r = client.get("/studies/sweep?" + urlencode({"sw.parameter": "floe_diameter_m", "sw.from": 100, "sw.to": 1000, "sw.points": 4}))
    assert r.status_code == 200 and "328 m" in r.text
    aj = client.post("/api/v1/headon/sweep", json={"case": ARCTIC_FLOE_EXAMPLE, "parameter": "ice.floe.diameter_m",
                                                    "values": [100, 400, 700, 1000]}).json()
    assert cells(r.text, "fmax_normal_mn") == aj["fmax_normal_mn"]
    c2 = client.get("/studies/sweep?" + urlencode({"sw.parameter": "pressure_exponent_c2", "sw.from": 0, "sw.to": 0.5, "sw.points": 3}))
    assert c2.status_code == 200 and "C1 = 3 MPa" in c2.text
    eq70 = client.post("/api/v1/c2-correction", json={"ship": ARCTIC_EXAMPLE["ship"], "speed_kn": 4,
                                                      "pressure_c1_mpa": 3.0, "pressure_exponent_c2": 0.0}).json()
    assert cells(c2.text, "c2_corrected_fmax_normal_mn")[-1] == pytest.approx(cells(c2.text, "fmax_normal_mn")[-1])
    assert cells(c2.text, "c2_corrected_fmax_normal_mn")[0] / cells(c2.text, "fmax_normal_mn")[0] == pytest.approx(eq70["factor"], rel=1e-12)
    # a given case with infinite ice cannot sweep the floe diameter: 422 on the parameter
    q = share_query(form_values(ARCTIC_EXAMPLE))
    bad = client.get(f"/studies/sweep?{q}&sw.parameter=floe_diameter_m")
    assert bad.status_code == 422 and "needs a round floe" in field_block(bad.text, "sw.parameter")


@pytest.mark.parametrize("params,field,text", [
    ({"sw.parameter": "kappa", "sw.from": "0", "sw.to": "1", "sw.points": "5"}, "sw.from", "greater than"),
    ({"sw.parameter": "kappa", "sw.from": "abc"}, "sw.from", "not a number"),
    ({"sw.parameter": "kappa", "sw.points": "1"}, "sw.points", "2 to 200"),
    ({"sw.parameter": "kappa", "sw.points": "2.5"}, "sw.points", "whole number"),
    ({"sw.parameter": "kappa", "sw.from": "0.5", "sw.to": "0.5"}, "sw.to", "must differ"),
    ({"sw.parameter": "geosim_scale", "sw.from": "1", "sw.to": "20", "sw.points": "3"}, "sw.to", "(0, 10]"),
    ({"sw.parameter": "nope"}, "sw.parameter", "choose one of"),
    ({"sw.parameter": "speed_kn", "sw.from": "nan"}, "sw.from", "finite"),
])
def test_sweep_errors_next_to_field(params, field, text):
    r = client.get("/studies/sweep?" + urlencode(params))
    assert r.status_code == 422
    check_html(r.text)
    assert text in field_block(r.text, field), re.findall(r'class="error">([^<]*)', r.text)


def test_floe_size_design_force_equals_api():
    params = {"fs.kind": "power_law", "fs.min_diameter_m": "10", "fs.exponent": "1.5", "fs.impacts": "1000",
              "fs.exceedance_probability": "0.01", "fs.thickness_m": "5"}
    r = client.get("/studies/floe-size?" + urlencode(params))
    assert r.status_code == 200, re.findall(r'class="error">([^<]*)', r.text)
    check_html(r.text)
    aj = client.post("/api/v1/headon/floe-size", json=FLOE_SIZE_EXAMPLE).json()
    vals = dict(re.findall(r'data-key="([^"]+)" data-value="([^"]*)"', r.text))
    assert float(vals["design_force_mn"]) == aj["design_force_mn"]
    assert float(vals["infinite_ice_fmax_mn"]) == aj["infinite_ice_fmax_mn"]
    assert float(vals["design_diameter_m"]) == aj["design_diameter_m"]
    fig = r.text.split('id="fig-floe-size"')[1].split("</figure>")[0]
    assert "infinite ice" in fig and "design" in fig
    assert 'id="fig-exceedance"' in r.text


def test_floe_size_exponential_and_tabulated():
    r = client.get("/studies/floe-size?" + urlencode({"fs.kind": "exponential", "fs.mean_diameter_m": "200", "fs.impacts": "500"}))
    assert r.status_code == 200
    body = {**FLOE_SIZE_EXAMPLE, "distribution": {"kind": "exponential", "min_diameter_m": 10, "mean_diameter_m": 200},
            "impacts": 500}
    aj = client.post("/api/v1/headon/floe-size", json=body).json()
    assert f'data-value="{aj["design_force_mn"]}"' in r.text
    t = client.get("/studies/floe-size?" + urlencode({"fs.kind": "tabulated", "fs.diameters_m": "10 100 1000",
                                                      "fs.cumulative_probability": "0 0.9 1"}))
    assert t.status_code == 200 and 'id="fig-floe-size"' in t.text


@pytest.mark.parametrize("params,field,text", [
    ({"fs.kind": "exponential"}, "fs.mean_diameter_m", "mean_diameter_m"),
    ({"fs.kind": "power_law", "fs.exponent": ""}, "fs.exponent", "exponent"),
    ({"fs.impacts": "0"}, "fs.impacts", "greater than"),
    ({"fs.impacts": "x"}, "fs.impacts", "not a number"),
    ({"fs.exceedance_probability": "1.5"}, "fs.exceedance_probability", "less than"),
    ({"fs.thickness_m": "-1"}, "fs.thickness_m", ""),
    ({"fs.kind": "tabulated", "fs.diameters_m": "10 5", "fs.cumulative_probability": "0 1"}, "fs.diameters_m", "increase"),
    ({"fs.kind": "weird"}, "fs.kind", "choose one of"),
])
def test_floe_size_errors_next_to_field(params, field, text):
    r = client.get("/studies/floe-size?" + urlencode(params))
    assert r.status_code == 422, r.status_code
    check_html(r.text)
    block = field_block(r.text, field)
    assert 'class="error"' in block and text in block, re.findall(r'class="error">([^<]*)', r.text)


def test_studies_escape_user_strings():
    for url in ("/studies/sweep?" + urlencode({"sw.parameter": EVIL, "sw.from": EVIL}),
                "/studies/floe-size?" + urlencode({"fs.kind": EVIL, "fs.impacts": EVIL, "fs.diameters_m": EVIL}),
                "/studies?" + urlencode({EVIL: "1", "ship.length_m": EVIL})):
        r = client.get(url)
        assert r.status_code == 422, url
        check_html(r.text)
        assert "<script>alert" not in r.text and "<img src=x" not in r.text


TEXT = st.one_of(st.text(max_size=10), st.sampled_from(["", "0", "-1", "1e400", "nan", "1e-300", "3", "200"]))


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(field=st.sampled_from(sorted(STUDY_FIELDS)), text=TEXT,
       kind=st.sampled_from(["power_law", "exponential", "tabulated"]),
       param=st.sampled_from([p.key for p in SWEEP_PARAMS]))
def test_any_study_entry_gives_a_page_never_500(field, text, kind, param):
    path = "/studies/sweep" if field.startswith("sw.") else "/studies/floe-size"
    base = {"sw.parameter": param, "sw.points": "4"} if path.endswith("sweep") else {"fs.kind": kind}
    r = client.get(path + "?" + urlencode(base | {field: text}))
    assert r.status_code in (200, 422), (field, text, r.status_code)
    assert r.headers["content-type"].startswith("text/html")


def test_floe_size_design_floe_larger_than_any_field_is_warned():
    """Issue 14: an untruncated power law (exponent 1.1) over 10^6 impacts puts the design floe at tens
    of km, beyond any physical floe field: the JSON warns and names max_diameter_m; truncated at 5 km,
    no warning (the design floe is then at most 5 km)."""
    from app.schemas.studies import FLOE_SIZE_EXAMPLE

    body = {**FLOE_SIZE_EXAMPLE, "impacts": 10**6, "exceedance_probability": 0.01,
            "distribution": {"kind": "power_law", "min_diameter_m": 10, "exponent": 1.1}}
    r = client.post("/api/v1/headon/floe-size", json=body)
    assert r.status_code == 200, r.text
    out = r.json()
    assert out["design_diameter_m"] > 10_000
    assert len(out["warnings"]) == 1 and "max_diameter_m" in out["warnings"][0]
    body["distribution"] = {**body["distribution"], "max_diameter_m": 5000}
    out = client.post("/api/v1/headon/floe-size", json=body).json()
    assert out["design_diameter_m"] <= 5000 and out["warnings"] == []
