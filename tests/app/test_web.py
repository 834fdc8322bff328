"""HTML form and report (issue 3): the form fills HeadOnRequest, the report shows the API's numbers.

Also: HTML well-formedness (html.parser-based tag balance and unique ids), escaping of every user
string (form values, error messages that echo input, unknown parameter names, SVG text), 422 (never
500) for invalid and physically impossible entries, the downloads and the shareable link.
"""

from __future__ import annotations

import base64
import csv
import io
import json
import re
from html.parser import HTMLParser
from urllib.parse import parse_qsl, urlencode, urlsplit

import numpy as np
import pytest

from tests.conftest import with_changes
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from app.convert import canonical_json
from app.main import app
from app.schemas.headon import ARCTIC_EXAMPLE, ARCTIC_FLOE_EXAMPLE, HeadOnRequest
from app.web.forms import DEFAULTS, FIELDS, form_values, share_query, validate_form
from app.web.plots import Series, line_plot_svg, safe_text

client = TestClient(app)

VOID = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source", "track", "wbr"}


class BalanceChecker(HTMLParser):
    """Strict well-formedness: every non-void element closed in order, ids unique, one doctype."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.stack: list[tuple[str, tuple]] = []
        self.errors: list[str] = []
        self.ids: set[str] = set()
        self.doctype = False

    def handle_decl(self, decl):
        self.doctype = decl.lower() == "doctype html"

    def _id(self, attrs):
        for k, v in attrs:
            if k == "id":
                if v in self.ids:
                    self.errors.append(f"duplicate id {v!r}")
                self.ids.add(v)

    def handle_starttag(self, tag, attrs):
        self._id(attrs)
        if tag not in VOID:
            self.stack.append((tag, self.getpos()))

    def handle_startendtag(self, tag, attrs):
        self._id(attrs)

    def handle_endtag(self, tag):
        if tag in VOID:
            self.errors.append(f"end tag of void element {tag} at {self.getpos()}")
            return
        if not self.stack or self.stack[-1][0] != tag:
            self.errors.append(f"unexpected </{tag}> at {self.getpos()}, open: {self.stack[-3:]}")
            return
        self.stack.pop()


def check_html(text: str) -> BalanceChecker:
    p = BalanceChecker()
    p.feed(text)
    p.close()
    assert p.doctype, "missing <!DOCTYPE html>"
    assert not p.errors, p.errors[:5]
    assert not p.stack, f"unclosed: {p.stack[:5]}"
    return p


def data_values(html: str) -> dict[str, str]:
    return dict(re.findall(r'data-key="([^"]+)" data-value="([^"]*)"', html))


def assert_report_matches_api(html: str, api: dict) -> None:
    vals = data_values(html)
    expected = {
        "fmax_normal_mn": api["fmax_normal_mn"], "fmax_vertical_mn": api["fmax_vertical_mn"],
        "rule_fmax_normal_mn": api["rule_formula"]["fmax_normal_mn"],
        "rule_deviation_percent": api["rule_formula"]["deviation_percent"],
        "c2_factor": api["c2_correction"]["factor"], "c2_fmax_normal_mn": api["c2_correction"]["fmax_normal_mn"],
        "kappa": api["kappa"], "principal_frequency_rad_s": api["principal_frequency_rad_s"],
        "time_of_max_s": api["time_of_max_s"], "contact_duration_s": api["contact_duration_s"],
        "end_moment_residual_mnm": api["hull_girder"]["end_moment_residual_mnm"],
    }
    if api["hull_stiffness_lambda"] is not None:
        expected["hull_stiffness_lambda"] = api["hull_stiffness_lambda"]
    for j, m in enumerate(api["modes"]):
        expected[f"modes.{j}.frequency_hz"] = m["frequency_hz"]
        expected[f"modes.{j}.amplitude"] = m["amplitude"]
    for k, v in expected.items():
        assert float(vals[k]) == v, k  # the same computation: identical, not approximately equal
    assert api["provenance"]["input_sha256"] in html


def report(values: dict) -> object:
    return client.post("/report", data=values)


def api(case: dict) -> dict:
    r = client.post("/api/v1/headon", json=case)
    assert r.status_code == 200, r.text
    return r.json()


# ------------------------------------------------------------------ form page

def test_form_has_every_input_grouped_with_units_and_defaults():
    r = client.get("/")
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/html")
    check_html(r.text)
    for name in FIELDS:
        assert f'name="{name}"' in r.text, name
    for group in ("Ship", "Hull girder", "Ice", "Floe", "Scenario"):
        assert f"<legend>{group}</legend>" in r.text
    for sym in ("β", "α", "κ", "keq", "λ", "dx", "dz", "R_th", "R_A2", "μ", "C1", "C2"):
        assert sym in r.text, sym
    assert 'value="0.83"' in r.text and 'value="20000"' in r.text  # Table 2 / API defaults
    assert 'id="f-ice_stiffness_value-unit">[MN/m]' in r.text and "[deg]" in r.text  # unit of the chosen option
    assert 'value="c1" id="f-ice_stiffness-c1" data-value-field="f-ice_stiffness_value" data-symbol="C1" data-unit="MPa"' in r.text
    assert 'href="/?example=arctic"' in r.text
    assert "http://" not in r.text.replace("http://www.w3.org", "") and "https://" not in r.text  # no CDN


def test_value_units_follow_the_choice():
    r = client.post("/report", data=form_values(ARCTIC_EXAMPLE) | {"speed_unit": "m_s", "speed": "99",
                                                                   "hull_stiffness": "frequency"})
    assert r.status_code == 422
    assert 'id="f-speed-unit">[m/s]' in r.text and 'id="f-hull_stiffness_value-unit">[Hz]' in r.text


def test_static_script_is_local_and_csp_compatible():
    js = client.get("/static/web/fmax.js")
    assert js.status_code == 200 and js.headers["content-type"].startswith("text/javascript")
    assert client.get("/static/web/fmax.css").text.startswith("/* fmax")
    assert client.get("/static/web/..%2Fforms.py").status_code == 404
    for page in (client.get("/").text, report(form_values(ARCTIC_EXAMPLE)).text):
        assert "onclick" not in page and "<script>" not in page  # no inline script (CSP script-src 'self')
        assert '<script src="/static/web/fmax.js" defer></script>' in page


def test_example_fills_the_form():
    r = client.get("/?example=arctic")
    assert r.status_code == 200
    check_html(r.text)
    assert 'name="ship.length_m" id="f-ship-length_m" value="196.6"' in r.text
    assert 'value="lambda" id="f-hull_stiffness-lambda" checked' in r.text
    assert 'id="f-ice_stiffness_value" value="8"' in r.text
    assert client.get("/?example=nope").status_code == 422


# ------------------------------------------------------------------ report numbers = API numbers

CASES = {
    "arctic": ARCTIC_EXAMPLE,
    "floe": ARCTIC_FLOE_EXAMPLE,
    "kappa_uniform_ms": with_changes(ARCTIC_EXAMPLE, ice={"kappa": 0.5, "friction": 0.0}, speed_kn=...,
                                     speed_m_s=2.5, ship__mass_distribution="uniform"),
    "c1_c2": with_changes(ARCTIC_EXAMPLE, ice={"pressure_c1_mpa": 3.0, "pressure_exponent_c2": 0.2, "friction": 0.1}),
    "inertia_2modes": with_changes(ARCTIC_EXAMPLE, ship__hull_stiffness_lambda=..., ship__midship_inertia_m4=120.0,
                                   ship__youngs_modulus_gpa=200.0, ship__bending_modes=2),
    "f1_rigid_stations": with_changes(ARCTIC_EXAMPLE, ship__hull_stiffness_lambda=..., ship__bending_modes=...,
                                      output={"history_points": 101, "station_histories_x_over_l": [0.3, 0.7]}),
    "f1": with_changes(ARCTIC_EXAMPLE, ship__hull_stiffness_lambda=..., ship__first_bending_frequency_hz=0.93),
    "tabulated": with_changes(ARCTIC_EXAMPLE, ship__mass_distribution={
        "x_over_l": [0, 0.25, 0.5, 0.75, 1], "mass_t_per_m": [100, 220, 250, 220, 100], "breadth_m": [10, 22, 24, 22, 8]}),
}


@pytest.mark.parametrize("name", list(CASES))
def test_form_report_equals_api(name):
    case = CASES[name]
    values = form_values(case)
    r = report(values)
    assert r.status_code == 200, r.text[:2000]
    check_html(r.text)
    expected = api(case)
    assert_report_matches_api(r.text, expected)
    assert r.text.count("<svg") >= 3
    assert 'id="fig-forces"' in r.text and 'id="fig-girder"' in r.text
    assert ("Shear at stations" in r.text) == bool(case.get("output", {}).get("station_histories_x_over_l"))
    # the canonical input of the form's request is the API's (same sha256)
    assert canonical_json(HeadOnRequest.model_validate(case)) in r.text.replace("&#34;", '"')


def test_form_values_round_trip():
    for case in CASES.values():
        req, state = validate_form(form_values(case))
        assert not state.errors, state.errors
        assert canonical_json(req) == canonical_json(HeadOnRequest.model_validate(case))


def test_shareable_get_link_and_json_report_endpoint():
    r = report(form_values(ARCTIC_EXAMPLE))
    share = re.search(r'id="share-link" href="([^"]+)"', r.text).group(1).replace("&amp;", "&")
    assert share.startswith("/report?")
    g = client.get(share)
    assert g.status_code == 200
    assert data_values(g.text) == data_values(r.text)
    j = client.post("/api/v1/headon/report", json=ARCTIC_EXAMPLE)
    assert j.status_code == 200 and j.headers["content-type"].startswith("text/html")
    check_html(j.text)
    assert_report_matches_api(j.text, api(ARCTIC_EXAMPLE))
    assert share in j.text.replace("&amp;", "&")
    # the JSON endpoint keeps the API's JSON error contract
    bad = client.post("/api/v1/headon/report", json=with_changes(ARCTIC_EXAMPLE, ship__length_m=-1))
    assert bad.status_code == 422 and bad.json()["detail"][0]["loc"] == ["body", "ship", "length_m"]
    phys = client.post("/api/v1/headon/report", json=with_changes(ARCTIC_EXAMPLE, ship__pitch_gyradius=0.5))
    assert phys.status_code == 422 and phys.json()["detail"][0]["loc"] == ["body", "ship", "pitch_gyradius"]


def test_openapi_operation_ids():
    spec = client.get("/openapi.json").json()
    op = spec["paths"]["/api/v1/headon/report"]["post"]
    assert op["operationId"] == "headon_report"
    assert "text/html" in op["responses"]["200"]["content"]


def test_downloads_are_self_contained_data_links():
    r = report(form_values(ARCTIC_EXAMPLE))
    links = dict((f, h) for h, f in re.findall(r'href="(data:[^"]+)" download="([^"]+)"', r.text))
    assert set(links) == {"fmax-input.json", "fmax-result.json", "fmax-histories.csv", "fmax-envelopes.csv"}

    def body(name):
        return base64.b64decode(links[name].split(",", 1)[1]).decode()

    expected = api(ARCTIC_EXAMPLE)
    result = json.loads(body("fmax-result.json"))
    assert result["fmax_normal_mn"] == expected["fmax_normal_mn"]
    assert result["time_history"] == expected["time_history"] and result["hull_girder"] == expected["hull_girder"]
    assert HeadOnRequest.model_validate(json.loads(body("fmax-input.json"))) == HeadOnRequest.model_validate(ARCTIC_EXAMPLE)
    hist = list(csv.DictReader(io.StringIO(body("fmax-histories.csv"))))
    assert len(hist) == 201 and float(hist[-1]["time_s"]) == expected["time_history"]["time_s"][-1]
    env = list(csv.DictReader(io.StringIO(body("fmax-envelopes.csv"))))
    assert len(env) == 51 and float(env[10]["moment_max_mnm"]) == expected["hull_girder"]["moment_max_mnm"][10]


def test_report_methods_provenance_and_print_css():
    r = report(form_values(ARCTIC_EXAMPLE))
    t = r.text
    assert "mass-orthogonalised" in t and "Consistent distributions" in t
    assert "Friction trend" in t and "w1(L/2)" in t and "Eq 43" in t
    assert "eq 35" not in t  # no floe: the G_i sign inconsistency does not apply
    assert "End residual at the free stern end" in t
    assert "@page { size: A4" in t and "@media print" in t
    assert 'font-family: "DejaVu Sans"' in t  # the inline stylesheet is not HTML-escaped
    assert re.search(r"fmax 0\.\d+\.\d+", t) and re.search(r'id="input-sha256">[0-9a-f]{64}<', t)
    u = report(form_values(with_changes(ARCTIC_FLOE_EXAMPLE, ship__mass_distribution="uniform"))).text
    assert "as printed" in u and "mass-orthogonalised" not in u and "eq 35" in u


# ------------------------------------------------------------------ errors next to the field, entries kept

def field_div(html: str, dom_id: str) -> str:
    """The markup of one form field (up to the next field or the end of its fieldset)."""
    for chunk in html.split('<div class="field ')[1:]:
        if chunk.split(">", 1)[0].endswith(f'id="{dom_id}-field"'):
            return chunk.split("</fieldset>")[0]
    raise AssertionError(dom_id)


def test_invalid_value_rerenders_form_with_message_and_entries():
    values = form_values(ARCTIC_EXAMPLE) | {"ship.length_m": "-5", "ship.displacement_t": "lots"}
    r = report(values)
    assert r.status_code == 422
    check_html(r.text)
    div = field_div(r.text, "f-ship-length_m")
    assert "Input should be greater than 5" in div and 'value="-5"' in div and 'aria-invalid="true"' in div
    div = field_div(r.text, "f-ship-displacement_t")
    assert "Input should be a valid number (got &#39;lots&#39;)" in div and 'value="lots"' in div
    assert 'value="30"' in field_div(r.text, "f-ship-stem_angle_deg")  # other entries kept
    assert 'id="errors-summary"' in r.text


@pytest.mark.parametrize("changes, field, text", [
    ({"ship.pitch_gyradius": "0.5"}, "f-ship-pitch_gyradius", "gyradius between 0.775 and 1.342"),  # PhysicalInputError
    ({"speed": ""}, "f-speed", "Field required"),
    ({"ice_stiffness": "c1", "ice_stiffness_value": "0"}, "f-ice_stiffness_value", "Input should be greater than"),
    ({"ice.pressure_exponent_c2": "0.3"}, "f-ice-pressure_exponent_c2", "needs pressure_c1_mpa"),
    ({"hull_stiffness": "rigid", "ship.bending_modes": "2"}, "f-ship-bending_modes", "needs a hull stiffness"),
    ({"ship.bending_modes": "1.5"}, "f-ship-bending_modes", "valid integer"),
    ({"floe": "floe", "ice.floe.diameter_m": "4", "ice.floe.thickness_m": "5"}, "f-floe", "must be a plate"),
    ({"floe": "floe"}, "f-ice-floe-diameter_m", "Field required"),
    ({"ship.mass_distribution": "tabulated", "ship.mass_distribution.x_over_l": "0 0.5 1",
      "ship.mass_distribution.mass_t_per_m": "1 2 1", "ship.mass_distribution.breadth_m": "1 2"},
     "f-ship-mass_distribution", "same length"),
    ({"ship.mass_distribution.x_over_l": "0 1"}, "f-ship-mass_distribution-x_over_l", "only used with the tabulated"),
    ({"output.station_histories_x_over_l": "0.5 2"}, "f-output-station_histories_x_over_l", "item 2"),
    ({"speed_unit": "m_s", "speed": "16"}, "f-speed", "less than or equal to 15.5"),
    ({"ship.stem_angle_deg": "nan"}, "f-ship-stem_angle_deg", "valid number"),
])
def test_errors_land_next_to_their_field(changes, field, text):
    r = report(form_values(ARCTIC_EXAMPLE) | changes)
    assert r.status_code == 422, r.text[:500]
    check_html(r.text)
    assert text in field_div(r.text, field)


# ------------------------------------------------------------------ escaping

EVIL = '<script>alert("x")</script><img src=x onerror=alert(1)>'


def test_user_strings_are_escaped_everywhere():
    values = form_values(ARCTIC_EXAMPLE) | {
        "ship.mass_distribution": "tabulated",
        "ship.mass_distribution.x_over_l": f"0 {EVIL} 1",
        "ship.mass_distribution.mass_t_per_m": "1 1 1",
        "ship.mass_distribution.breadth_m": "1 1 1",
        "ship.length_m": EVIL,
        "speed_unit": EVIL,
        EVIL: "1",
    }
    for r in (report(values), client.get("/report?" + urlencode(values)), client.get("/?" + urlencode(values))):
        assert r.status_code == 422
        check_html(r.text)
        assert "<script>alert" not in r.text and "<img src=x" not in r.text
        assert "&lt;script&gt;alert(&#34;x&#34;)&lt;/script&gt;" in r.text  # kept, escaped, in the entries
        assert "(got &#39;&lt;script&gt;" in r.text  # and in the messages echoing the input
        assert "unknown parameter(s): &lt;script&gt;" in r.text


def test_svg_text_is_sanitised_and_ids_unique():
    evil_series = [Series([0, 1], [0, 1], label="a --> <script>x</script> $\\alpha$")]
    svg = line_plot_svg(evil_series, xlabel="<b>x</b>", ylabel="y & z", title=EVIL)
    assert "<script" not in svg and "<img" not in svg and "<b>" not in svg and "onerror=alert(1)>" not in svg
    assert svg.count("-->") == svg.count("<!--")  # no comment break-out
    assert not svg.startswith("<?xml") and svg.startswith("<svg")
    assert safe_text(EVIL) == "script alert( x ) /script img src=x onerror=alert(1)"
    two = svg + line_plot_svg(evil_series, "x", "y")
    ids = re.findall(r'\bid="([^"]+)"', two)
    assert len(ids) == len(set(ids))
    for ref in re.findall(r'url\(#([^)]+)\)|href="#([^"]+)"', two):
        assert (ref[0] or ref[1]) in ids


# ------------------------------------------------------------------ never a 500

TEXT = st.one_of(st.text(max_size=12), st.sampled_from(["", "0", "-1", "1e400", "nan", "1,5", "0x10", "  7 "]))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(field=st.sampled_from(sorted(FIELDS)), text=TEXT)
def test_any_entry_gives_a_page_never_500(field, text):
    r = client.post("/report", data=form_values(ARCTIC_EXAMPLE) | {field: text})
    assert r.status_code in (200, 422), (field, text, r.status_code)
    assert r.headers["content-type"].startswith("text/html")


def test_share_query_defaults_round_trip():
    q = share_query(form_values(ARCTIC_EXAMPLE))
    parsed = dict(parse_qsl(urlsplit("/report?" + q).query, keep_blank_values=True))
    assert parsed["ship.length_m"] == "196.6" and "ship.pitch_gyradius" not in parsed  # defaults left out
    merged = DEFAULTS | parsed
    req, state = validate_form(merged)
    assert not state.errors and canonical_json(req) == canonical_json(HeadOnRequest.model_validate(ARCTIC_EXAMPLE))


# ------------------------------------------------------------------ issue 7: Polar Class rule values on the report

def _arctic_url(**extra) -> str:
    return "/report?" + share_query(form_values(ARCTIC_EXAMPLE)) + ("&" + urlencode(extra) if extra else "")


def test_form_has_polar_class_selector_default_none_and_numerical_checkbox_off():
    r = client.get("/")
    check_html(r.text)
    assert 'name="polar_class"' in r.text and '<option value="none" selected>' in r.text
    assert all(f'<option value="PC{i}">' in r.text for i in range(1, 8))
    assert 'name="numerical"' in r.text and 'id="f-numerical" checked' not in r.text
    assert 'href="/studies"' in r.text


@pytest.mark.parametrize("pc", ["PC4", "PC1", "PC7"])
def test_polar_class_report_equals_rules_api(pc):
    rules = client.post("/api/v1/rules/polar-class", json={"ship": ARCTIC_EXAMPLE["ship"], "polar_class": pc})
    assert rules.status_code == 200, rules.text
    rj = rules.json()
    r = client.get(_arctic_url(polar_class=pc))
    assert r.status_code == 200
    check_html(r.text)
    vals = data_values(r.text)
    lon = rj["longitudinal"]
    assert float(vals["f_ib_mn"]) == lon["f_ib_mn"]
    assert float(vals["f_ib1_mn"]) == lon["f_ib1_mn"] and float(vals["f_ib2_mn"]) == lon["f_ib2_mn"]
    assert float(vals["m_i_mnm"]) == lon["m_i_mnm"]
    assert float(vals["bow_area_force_mn"]) == rj["bow_area"]["force_mn"]
    assert float(vals["direct_fmax_vertical_mn"]) == api(ARCTIC_EXAMPLE)["fmax_vertical_mn"]
    assert f'data-key="governing">{lon["governing"]}<' in r.text
    assert rj["rule_revision"] in r.text and "unverified" in r.text and "RULE_VERIFIED = False" in r.text
    assert f"UR I2 {pc}" in r.text  # the column of the results table and the rule curves' legend
    girder = r.text.split('id="fig-girder"')[1].split("</figure>")[0]
    assert f"UR I2 {pc} F_I" in girder and f"UR I2 {pc} M_I" in girder  # on the envelope axes
    # the share link and "edit this case" keep the class
    share = re.search(r'id="share-link" href="([^"]+)"', r.text).group(1).replace("&amp;", "&")
    assert f"polar_class={pc}" in share
    assert client.get(share).text.count(f'data-value="{lon["f_ib_mn"]}"') >= 1
    edit = re.search(r'id="edit-case" href="([^"]+)"', r.text).group(1).replace("&amp;", "&")
    assert f'<option value="{pc}" selected>' in client.get(edit).text


def test_polar_class_posted_from_the_form_and_no_class_no_rule_section():
    r = report(form_values(ARCTIC_EXAMPLE) | {"polar_class": "PC4"})
    assert r.status_code == 200 and 'id="rule-table"' in r.text
    plain = client.get(_arctic_url())
    assert 'id="rule-table"' not in plain.text and "UR I2" not in plain.text.split('id="methods"')[0]


def test_bad_polar_class_is_422_next_to_the_field_and_escaped():
    r = client.get(_arctic_url(polar_class=EVIL))
    assert r.status_code == 422
    check_html(r.text)
    assert "<script>alert" not in r.text
    field = r.text.split('id="f-polar_class-field"')[1].split('id="f-numerical-field"')[0]
    assert "choose none or one of PC1" in field
    assert client.get(_arctic_url(numerical="maybe")).status_code == 422


def test_rule_error_is_shown_not_500(monkeypatch):
    from app.services import report
    from core.rules import RuleInputError

    def boom(req):
        raise RuleInputError("alpha_stem_deg", f"out of range {EVIL}")

    monkeypatch.setattr(report, "polar_class_loads", boom)
    r = client.get(_arctic_url(polar_class="PC2"))
    assert r.status_code == 200  # the direct report stands; the rule block says why it is missing
    check_html(r.text)
    assert 'id="rule-error"' in r.text and "out of range" in r.text and "<script>alert" not in r.text


# ------------------------------------------------------------------ issue 4: numerical comparison and C2 study

@pytest.fixture(scope="module")
def numerical_page():
    r = client.get(_arctic_url(numerical="1"))
    assert r.status_code == 200
    return r.text


def test_numerical_section_equals_numerical_api(numerical_page):
    check_html(numerical_page)
    vals = data_values(numerical_page)
    for mode in ("irreversible", "two-way"):
        nj = client.post("/api/v1/headon/numerical", json={**ARCTIC_EXAMPLE, "crushing": mode})
        assert nj.status_code == 200
        assert float(vals[f"numerical_{mode}_fmax_normal_mn"]) == nj.json()["fmax_normal_mn"], mode
    assert 'id="fig-numerical"' in numerical_page and 'id="fig-c2-study"' in numerical_page
    fig = numerical_page.split('id="fig-numerical"')[1].split("</figure>")[0]
    assert "numerical, irreversible" in fig and "numerical, two-way" in fig and "analytical" in fig


def test_c2_study_values_and_c1_statement(numerical_page):
    from app.services.report import C2_VALUES

    # issue 14: the study uses the C1 that reproduces the case's keq (the numerical runs' law), never 3 MPa
    nr = client.post("/api/v1/headon/numerical", json={**ARCTIC_EXAMPLE, "crushing": "irreversible"}).json()
    c1 = nr["law"]["c1_mpa"]
    assert f"C1 = {c1:.4g} MPa, the C1 that reproduces the case" in numerical_page
    assert "C1 = 3 MPa" not in numerical_page
    # the irreversible value at C2 = 0 equals the numerical endpoint with that C1, C2 = 0
    body = {**ARCTIC_EXAMPLE, "ice": {"pressure_c1_mpa": c1, "pressure_exponent_c2": 0.0, "friction": 0.1,
                                      "elastic_stiffness_mn_m": nr["law"]["elastic_stiffness_mn_m"]}}
    nj = client.post("/api/v1/headon/numerical", json=body).json()
    vals = data_values(numerical_page)
    # c2_study integrates with rtol 1e-9, the endpoint with 1e-10: the same ram to 1e-7. (At this C1 a
    # hull-mode ripple once took delta past D and back within one solver step; the missed reload cost
    # 1.3e-4 until the elastic segments were checked on their dense output.)
    assert float(vals["c2_study.irreversible.0"]) == pytest.approx(nj["fmax_normal_mn"], rel=1e-7)
    assert C2_VALUES[0] == 0.0 and C2_VALUES[-1] == 0.9 and len(C2_VALUES) == 7
    eq70 = client.post("/api/v1/c2-correction", json={"ship": ARCTIC_EXAMPLE["ship"], "speed_kn": 4,
                                                     "pressure_c1_mpa": c1, "pressure_exponent_c2": 0.0})
    assert eq70.status_code == 200
    assert f"{eq70.json()['factor']:.3g}"[:3] in numerical_page.split('id="c2-table"')[1].split("</table>")[0]
    share = re.search(r'id="share-link" href="([^"]+)"', numerical_page).group(1).replace("&amp;", "&")
    assert "numerical=1" in share


def test_numerical_off_by_default():
    r = client.get(_arctic_url())
    assert 'id="numerical-vs-analytical"' not in r.text and 'id="c2-study"' not in r.text


# ------------------------------------------------------------------ issue 7 on the 3D shoulder job page

def test_shoulder_job_page_shows_ur_i2_glancing_force(tmp_path, monkeypatch):
    import time

    from app.web.jobs import rule_glancing
    from app.main import create_app
    from app.schemas.shoulder import SHOULDER_EXAMPLE
    from app.settings import get_settings
    from core.constants import MN, TONNE
    from core.rules import bow_area_loads

    monkeypatch.setenv("FMAX_DATA_DIR", str(tmp_path))
    monkeypatch.delenv("FMAX_DASK_SCHEDULER", raising=False)
    get_settings.cache_clear()
    fields = {"ship.length_m": "100", "ship.beam_m": "13.33", "ship.draught_m": "5", "ship.block_coefficient": "0.8",
              "ship.waterline_angle_deg": "40", "ship.normal_frame_angle_deg": "75", "ice.floe_radius_m": "50",
              "ice.thickness_m": "3", "ice.crushing_pressure_kpa": "100", "speed_m_s": "5",
              "simulation.duration_s": "6", "polar_class": "PC4"}
    try:
        with TestClient(create_app()) as c:
            form = c.get("/shoulder")
            assert 'name="polar_class"' in form.text and '<option value="none" selected>' in form.text
            assert c.post("/shoulder/jobs", data=fields | {"polar_class": EVIL}).status_code == 422
            r = c.post("/shoulder/jobs", data=fields, follow_redirects=False)
            assert r.status_code == 303 and r.headers["location"].endswith("?polar_class=PC4")
            job_id = r.headers["location"].split("/")[-1].split("?")[0]
            for _ in range(20_000):  # wait for the job to finish (a hang guard, not a speed limit)
                if c.get(f"/api/v1/jobs/{job_id}").json()["status"] not in ("queued", "running"):
                    break
                time.sleep(0.05)
            job = c.get(f"/api/v1/jobs/{job_id}").json()
            assert job["status"] == "succeeded" and "polar_class" not in job["input"]  # the input schema is untouched
            page = c.get(r.headers["location"]).text
            check_html(page)
            rule = rule_glancing(job["input"], "PC4")
            ref = bow_area_loads("PC4", displacement_kg=rule["displacement_t"] * TONNE, length_m=100.0,
                                 x_from_fp_m=0.75 * 13.33 / 2 / np.tan(np.radians(40)), waterline_angle_rad=np.radians(40.0),
                                 beta_prime_rad=np.radians(75.0))  # core.rules is SI
            assert rule["force_mn"] == pytest.approx(ref.force_n / MN, rel=1e-12)
            assert float(re.search(r'id="rule-glancing" data-value="([^"]+)"', page).group(1)) == rule["force_mn"]
            assert 'id="fmax-3d"' in page and 'id="fmax-1d"' in page and "unverified" in page
            assert rule["rule_revision"] in page
            other = c.get(f"/jobs/{job_id}?polar_class=PC1").text
            assert '<option value="PC1" selected>' in other and 'id="rule-glancing"' in other
            bad = c.get(f"/jobs/{job_id}?polar_class={EVIL}").text
            assert "<script>alert" not in bad and "unknown Polar Class" in bad
    finally:
        get_settings.cache_clear()


def test_shoulder_form_labels_are_engineering_labels_with_units():
    """Issue 14: the shoulder form shows 'Floe thickness h [m]', not the API name thickness_m."""
    from app.web.jobs import engineering_label

    html = client.get("/shoulder").text
    assert ">Floe thickness h [m]</label>" in html and ">Length L [m]</label>" in html
    assert ">thickness_m</label>" not in html and ">length_m</label>" not in html
    assert engineering_label("density_kg_m3", "ice density [kg/m3]") == "Ice density [kg/m3]"
    assert engineering_label("speed_kn", None) == "Speed kn [kn]"  # no description: the name's words and unit
