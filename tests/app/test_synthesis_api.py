"""Design-rule synthesis at the edges (issue 15): REST (sync), the rule_synthesis job kind, the CLI
and the server-rendered page, against core.studies.synthesis called directly in SI."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from fastapi.testclient import TestClient

from app.convert import headon_inputs
from app.main import app
from app.schemas.headon import ARCTIC_EXAMPLE, ARCTIC_FLOE_EXAMPLE, HeadOnRequest
from app.schemas.synthesis import RULE_SYNTHESIS_EXAMPLE, RuleSynthesisRequest
from core.constants import KNOT
from core.studies.synthesis import Range, synthesize_rule

client = TestClient(app)
URL = "/api/v1/rules/synthesis"
BODY = {**RULE_SYNTHESIS_EXAMPLE, "samples": 1024}


def test_sync_answer_equals_core_in_si_with_degrees_knots_converted():
    """The REST answer is core.synthesize_rule on the SI ranges (deg -> rad, kn -> m/s; geosim log kept):
    coefficient and exponents to 1e-12 relative, the same percentiles and eq 61 comparison."""
    r = client.post(URL, json=BODY)
    assert r.status_code == 200, r.text
    out = r.json()
    p = headon_inputs(HeadOnRequest.model_validate(ARCTIC_EXAMPLE))
    # the ranges in the order of their sorted API paths (the service's order, whatever the JSON key order)
    core = synthesize_rule(p.params, {"geosim_scale": Range(0.5, 2.0, log=True), "kappa": Range(0.1, 1.0),
                                      "stem_angle_rad": Range(math.radians(20), math.radians(40)),
                                      "speed_m_s": Range(2 * KNOT, 10 * KNOT)},
                           terms=BODY["terms"], samples=1024, seed=1, mass_distribution=p.mass_distribution)
    assert out["coefficient"] == pytest.approx(core.coefficient, rel=1e-12)
    assert out["exponents"] == pytest.approx(list(core.exponents), rel=1e-12)
    assert out["fit"]["error_percent"]["p95"] == pytest.approx(core.error_percent.p95, rel=1e-12)
    assert out["comparison"]["eq61"]["error_percent"]["p5"] == pytest.approx(core.eq61.error_percent.p5, rel=1e-12)
    assert out["comparison"]["eq61"]["exponents"] == {"kappa": 0.4, "sin_stem_angle": 0.2, "displacement_buoyancy": 0.5,
                                                      "speed_m_s": 1.0}
    assert out["fit"]["samples"] == 1024 and out["seed"] == 1
    assert "<sup>" in out["formula_html"] and out["provenance"]["software"] == "fmax"


@pytest.mark.parametrize("change, loc, words", [
    ({"ranges": {"ice.kappa": {"min": 0.1, "max": 1}}}, ["terms", "1"], "sin_stem_angle"),  # beta not ranged
    ({"ranges": {"ice.kappa": {"min": 1, "max": 0.5}}}, ["ranges", "ice", "kappa"], "larger than max"),
    ({"ranges": {"ice.kappa": {"min": 0, "max": 1}}}, ["ranges", "ice", "kappa", "min"], "validity"),
    ({"ranges": {"ship.stem_angle_deg": {"min": 20, "max": 95}}}, ["ranges", "ship", "stem_angle_deg", "max"], "validity"),
    ({"ranges": {"nonsense": {"min": 1, "max": 2}}}, ["ranges", "nonsense"], "not a sweepable"),
    ({"ranges": {"ice.pressure_c1_mpa": {"min": 1, "max": 2}}}, ["ranges", "ice", "pressure_c1_mpa"], "cannot be ranged"),
    ({"ranges": {"ice.floe.diameter_m": {"min": 50, "max": 500}}}, ["ranges", "ice", "floe", "diameter_m"], "floe"),
    ({"ranges": {"geosim_scale": {"min": -1, "max": 2, "log": True}}}, ["ranges", "geosim_scale"], "min > 0"),
    ({"terms": ["kappa", "bogus"]}, ["terms", 1], "kappa"),
    ({"target": "fmax_mn"}, ["target"], "fmax_normal_mn"),
    ({"samples": 5}, ["samples"], "greater than or equal"),
    ({"samples": 100_001}, ["samples"], "rule_synthesis"),
    ({"samples": 10**7 + 1}, ["samples"], "less than or equal"),
    ({"terms": ["mass_ratio"]}, ["terms"], "floe"),
])
def test_bad_body_is_422_naming_the_field_and_reason(change, loc, words):
    r = client.post(URL, json={**BODY, **change})
    assert r.status_code == 422, r.text
    d = r.json()["detail"][0]
    assert d["loc"][1:] == loc, d
    assert words in d["msg"], d


def test_samples_do_not_depend_on_the_key_order_of_the_ranges():
    """Each range is one dimension of the Sobol sequence; the service orders them by path, so a body with
    its ranges in another key order (as a job store may re-serialise it) gives the same fit (1e-14)."""
    a = client.post(URL, json=BODY).json()
    b = client.post(URL, json={**BODY, "ranges": dict(reversed(list(BODY["ranges"].items())))}).json()
    assert a["exponents"] == pytest.approx(b["exponents"], rel=1e-14)


def test_sync_limit_names_the_limit_and_the_job_kind():
    d = client.post(URL, json={**BODY, "samples": 200_000}).json()["detail"][0]
    assert "100000" in d["msg"] and "rule_synthesis" in d["msg"]


def test_job_kind_progress_is_reported_per_block_and_cancel_stops():
    """run_fn of rule_synthesis with the registry's callbacks: 2^16 + 2^10 samples are two blocks, so
    progress 0, 0.95/2 (first block solved), 0.95, then the pass-2 steps, ending at exactly 1; cancel
    before the first block gives the cancelled marker (no result)."""
    from app.jobs.registry import get_kind

    kind = get_kind("rule_synthesis")
    req = RuleSynthesisRequest.model_validate({**BODY, "samples": 2**16 + 2**10})
    seen = []
    out = kind.run_fn(req, seen.append, lambda: False)
    assert seen[0] == 0.0 and seen[-1] == 1.0 and seen == sorted(seen)
    assert seen[1] == pytest.approx(0.95 * 0.5, abs=1e-12)
    assert out["fit"]["fitted"] == 2**16 + 2**10
    assert kind.run_fn(req, seen.append, lambda: True) == {"cancelled": True}


def test_job_kind_end_to_end_equals_the_sync_answer(tmp_path, monkeypatch):
    from tests.app.test_jobs import done, service, wait

    with service(tmp_path, monkeypatch, workers=1) as c:
        r = c.post("/api/v1/jobs", json={"kind": "rule_synthesis", "input": BODY})
        assert r.status_code == 202, r.text
        j = wait(c, r.headers["location"], done, timeout=120)
        assert j["status"] == "succeeded", j
        assert j["progress"] == 1.0
        sync = client.post(URL, json=BODY).json()
        assert j["result"]["exponents"] == pytest.approx(sync["exponents"], rel=1e-12)
        bad = c.post("/api/v1/jobs", json={"kind": "rule_synthesis", "input": {**BODY, "ranges": {"ice.kappa": {"min": 2, "max": 1}}}})
        assert bad.status_code == 422 and "kappa" in json.dumps(bad.json()["detail"])


def test_cli_synthesize_prints_the_json_answer(tmp_path, capsys):
    from app.cli import main

    case = tmp_path / "case.json"
    case.write_text(json.dumps(ARCTIC_EXAMPLE))
    rc = main(["synthesize", str(case), "--range", "ice.kappa=0.1:1", "--range", "speed_kn=2:10",
               "--range", "ship.stem_angle_deg=20:40", "--range", "geosim_scale=0.5:2:log", "--samples", "1.024e3"])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    sync = client.post(URL, json=BODY).json()
    assert out["exponents"] == pytest.approx(sync["exponents"], rel=1e-12)
    assert main(["synthesize", str(case), "--range", "ice.kappa=0.1"]) == 2
    assert main(["synthesize", str(case), "--range", "ice.kappa=0.1:1"]) == 3  # sin_stem_angle does not vary
    assert "sin_stem_angle" in capsys.readouterr().err


def test_page_without_js_fits_the_rule_and_shows_eq61_beside_it():
    r = client.get("/rules/synthesis")
    assert r.status_code == 200 and 'name="r.ice.kappa.min"' in r.text
    r = client.post("/rules/synthesis", data={"case_source": "arctic", "r.ship.stem_angle_deg.min": "20",
                                              "r.ship.stem_angle_deg.max": "40", "r.ice.kappa.min": "0.1",
                                              "r.ice.kappa.max": "1", "terms": ["kappa", "sin_stem_angle"],
                                              "samples": "256", "seed": "1", "conservative_quantile": "0.95",
                                              "target": "fmax_normal_mn", "sampling": "sobol"})
    assert r.status_code == 200, r.text[:500]
    assert 'id="rule-formula"' in r.text and "κ<sup>" in r.text
    assert 'id="fig-rule-vs-exact"' in r.text and 'id="fig-error-histogram"' in r.text
    assert 'download="fmax-synthesis-samples.csv"' in r.text and "<td>0.4</td>" in r.text


def test_page_bad_range_is_422_next_to_the_field():
    r = client.get("/rules/synthesis?run=1&r.ice.kappa.min=0&r.ice.kappa.max=1&terms=kappa&samples=64")
    assert r.status_code == 422
    assert 'href="#f-r-ice-kappa-min-field"' in r.text and "validity" in r.text


def test_floe_study_links_to_a_synthesis_over_floes_up_to_the_design_floe():
    r = client.get("/studies/floe-size?fs.kind=power_law&fs.min_diameter_m=10&fs.exponent=1.5&fs.impacts=1000"
                   "&fs.exceedance_probability=0.01")
    assert r.status_code == 200
    import html
    import re

    href = html.unescape(re.search(r'id="design-floe-synthesis"><a href="([^"]+)"', r.text).group(1))
    assert href.startswith("/rules/synthesis?") and "r.ice.floe.diameter_m.max=" in href
    page = client.get(href + "&run=1&samples=128")
    assert page.status_code == 200, re.findall(r'class="(?:form-)?error">([^<]*)', page.text)
    assert 'id="rule-formula"' in page.text
