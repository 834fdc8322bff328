"""Issue 14, UR I2 side of "a report a reviewer can check": the intermediate values of
POST /api/v1/rules/polar-class with their clauses, the bow-area loads along the bow, the
replaceable data file (FMAX_RULE_DATA: path, SHA-256, verified flag) in the JSON and the report.

Reference numbers are recomputed here from the UR I2 formulas with the Table I2.1 values typed
from the issue text, never from the code or its data file; tolerance rel 1e-9.
"""

from __future__ import annotations

import hashlib
import math
import re
from pathlib import Path
from urllib.parse import urlencode

import pytest
from fastapi.testclient import TestClient
from pydantic import ValidationError

from app.main import app
from app.schemas.headon import ARCTIC_EXAMPLE
from app.settings import Settings, get_settings
from app.web.forms import form_values, share_query

client = TestClient(app)
TOML = Path(__file__).resolve().parents[2] / "core" / "data" / "iacs_ur_i2.toml"
D = math.pi / 180
# Table I2.1 typed from the issue text: CF_C, CF_F, CF_D, CF_DIS, CF_L
TABLE = {"PC1": (17.69, 68.60, 2.01, 250, 7.46), "PC4": (4.50, 13.48, 1.42, 130, 3.15), "PC7": (1.80, 4.06, 1.11, 22, 1.81)}
ARCTIC = ARCTIC_EXAMPLE["ship"]  # 196.6 m, 38030 t, Awp 3900 m2, stem 30, waterline 30 deg
SMALL = {"length_m": 100.0, "displacement_t": 5467.0, "waterplane_area_m2": 1150.0,
         "stem_angle_deg": 22.0, "waterline_angle_deg": 20.0}  # below the 10 kt floor of I2.13.2
SHIPS = {"ARCTIC": ARCTIC, "SMALL": SMALL}


def post(ship, pc, **extra):
    r = client.post("/api/v1/rules/polar-class", json={"ship": ship, "polar_class": pc, **extra})
    assert r.status_code == 200, r.text
    return r.json()


def sheet(ship: dict, pc: str, x_fp: float = 0.0) -> dict:
    """Every intermediate value by hand (rule units), bow-area point at x_fp with beta' from the stem angle."""
    cf_c, cf_f, cf_d, cf_dis, cf_l = TABLE[pc]
    L, dkt, awp = ship["length_m"], ship["displacement_t"] / 1000, ship["waterplane_area_m2"]
    a, g = ship["waterline_angle_deg"], ship["stem_angle_deg"]
    delta = max(dkt, 10.0)
    k_f = (math.tan(a * D) / math.tan(g * D) ** 2) ** 0.9
    k_h = 0.01 * awp
    ki = k_f / k_h
    f1 = 0.534 * ki**0.15 * math.sin(g * D) ** 0.2 * (delta * k_h) ** 0.5 * cf_l
    f2 = 1.2 * cf_f
    bp = math.degrees(math.atan(math.sin(a * D) / math.tan(g * D)))
    dd = max(dkt, 5.0)
    xt = 0.097 - 0.68 * (x_fp / L - 0.15) ** 2
    fa1, fa2, fa3 = xt * a / math.sqrt(bp), 1.2 * cf_f / (math.sin(bp * D) * cf_c * dd**0.64), 0.6
    fa = min(fa1, fa2, fa3)
    F = fa * cf_c * dd**0.64
    ar = max(7.46 * math.sin(bp * D), 1.3)
    Q, P = F**0.61 * cf_d / ar**0.35, F**0.22 * cf_d**2 * ar**0.3
    return {
        "cf_c": cf_c, "cf_f": cf_f, "cf_d": cf_d, "cf_dis": cf_dis, "cf_l": cf_l,
        "lon.tan_alpha_stem": math.tan(a * D), "lon.tan_gamma_stem": math.tan(g * D), "lon.k_f": k_f,
        "lon.k_h": k_h, "lon.ki": ki, "lon.ki_term": ki**0.15, "lon.sin_gamma_term": math.sin(g * D) ** 0.2,
        "lon.dk_term": (delta * k_h) ** 0.5, "lon.f_ib1": f1, "lon.f_ib2": f2, "lon.f_ib": min(f1, f2),
        "lon.moment_sin_term": math.sin(g * D) ** -0.2, "lon.m_i": 0.1 * L * math.sin(g * D) ** -0.2 * min(f1, f2),
        "bow.x_over_l": x_fp / L, "bow.x_term": xt, "bow.alpha": a, "bow.beta_prime": bp,
        "bow.sin_beta_prime": math.sin(bp * D), "bow.d_term": dd**0.64, "bow.fa1": fa1, "bow.fa2": fa2,
        "bow.fa3": fa3, "bow.fa": fa, "bow.force": F, "bow.ar_raw": 7.46 * math.sin(bp * D), "bow.ar": ar,
        "bow.line_load": Q, "bow.pressure": P, "bow.patch_width": F / Q, "bow.patch_height": Q / P,
    }


#: the clause each group of values must quote (the bundled data file's)
CLAUSE = {"cf_": "Table I2.1", "lon.m_i": "I2.13.4", "lon.moment_sin_term": "I2.13.4", "lon.": "I2.13.2",
          "bow.patch_": "I2.3.4", "bow.": "I2.3.2.1"}


def clause_of(key: str) -> str:
    return next(c for prefix, c in CLAUSE.items() if key.startswith(prefix))


@pytest.mark.parametrize("pc", list(TABLE))
@pytest.mark.parametrize("ship", list(SHIPS))
def test_intermediate_values_of_two_ships_three_classes_equal_the_formulas(ship, pc):
    d = post(SHIPS[ship], pc)
    got = {v["key"]: v for v in d["intermediate"]["values"]}
    ref = sheet(SHIPS[ship], pc)
    assert set(got) == set(ref)
    for key, value in ref.items():
        assert got[key]["value"] == pytest.approx(value, rel=1e-9), key
        assert got[key]["clause"] == clause_of(key), key
    floors = {f["key"]: f for f in d["intermediate"]["floors"]}
    small = ship == "SMALL"  # 5.467 kt: Delta raised to 10 kt for I2.13.2, D kept (above 5 kt) for I2.3.2.1
    assert floors["lon.displacement"]["applied"] is small
    assert floors["lon.displacement"]["used"] == pytest.approx(10.0 if small else 38.03, rel=1e-12)
    assert floors["bow.displacement"]["applied"] is False and floors["bow.aspect_ratio"]["applied"] is False
    assert d["intermediate"]["clauses"] == ["Table I2.1", "I2.13.2", "I2.13.4", "I2.3.2.1", "I2.3.4"]
    # the existing fields are the same numbers
    assert d["longitudinal"]["f_ib2_mn"] == got["lon.f_ib2"]["value"]
    assert d["bow_area"]["force_mn"] == got["bow.force"]["value"]


@pytest.mark.parametrize("ship", list(SHIPS))
def test_bow_stations_are_monotone_along_the_bow_and_the_stem_station_is_the_stem_value(ship):
    s = SHIPS[ship]
    d = post(s, "PC4")
    bs, stem = d["bow_area_stations"], d["bow_area"]
    st = bs["stations"]
    assert [x["label"] for x in st] == ["stem", "sub-region 1", "sub-region 2", "sub-region 3", "sub-region 4"]
    # bow area: waterline reaches B/2 at B/(2 tan alpha), B estimated as Awp/L, plus 0.04 L
    lb = s["waterplane_area_m2"] / s["length_m"] / (2 * math.tan(s["waterline_angle_deg"] * D)) + 0.04 * s["length_m"]
    assert bs["bow_region_length_m"] == pytest.approx(lb, rel=1e-12)
    assert [x["x_from_fp_m"] for x in st] == pytest.approx([0, lb / 8, 3 * lb / 8, 5 * lb / 8, 7 * lb / 8], rel=1e-12)
    xs = [x["x_from_fp_m"] for x in st]
    assert all(b > a for a, b in zip(xs, xs[1:]))
    # constant angles along a wedge bow: fa1 follows 0.097 - 0.68 (x/L - 0.15)^2, largest nearest x/L = 0.15
    dist = [abs(x["x_over_l"] - 0.15) for x in st]
    assert sorted(range(len(st)), key=lambda i: dist[i]) == sorted(range(len(st)), key=lambda i: -st[i]["fa1"])
    if ship == "ARCTIC":  # its bow area ends before 0.15 L: fa1 and F rise from the stem aft
        assert xs[-1] / s["length_m"] < 0.15
        assert all(b["fa1"] > a["fa1"] for a, b in zip(st, st[1:]))
        assert all(b["force_mn"] >= a["force_mn"] for a, b in zip(st, st[1:]))
    for key in ("fa1", "fa2", "fa", "force_mn", "line_load_mn_m", "pressure_mpa", "patch_width_m", "patch_height_m",
                "aspect_ratio", "normal_frame_angle_deg", "x_from_fp_m", "governing"):
        assert st[0][key] == stem[key], key
    for x in st[1:]:  # each station recomputed by hand
        ref = sheet(s, "PC4", x["x_from_fp_m"])
        assert x["force_mn"] == pytest.approx(ref["bow.force"], rel=1e-9)
        assert x["line_load_mn_m"] == pytest.approx(ref["bow.line_load"], rel=1e-9)
        assert x["pressure_mpa"] == pytest.approx(ref["bow.pressure"], rel=1e-9)
    assert bs["max_force_mn"] == max(x["force_mn"] for x in st)


def test_user_stations_use_their_own_angles_and_show_the_aspect_ratio_floor():
    stations = [{"x_from_fp_m": 0.0}, {"x_from_fp_m": 10.0, "waterline_angle_deg": 25.0, "normal_frame_angle_deg": 8.0}]
    d = post(ARCTIC, "PC4", bow_area={"stations": stations})
    st = d["bow_area_stations"]["stations"]
    assert d["bow_area_stations"]["source"] == "user" and [x["label"] for x in st] == ["station 1", "station 2"]
    assert st[0]["force_mn"] == d["bow_area"]["force_mn"]  # the stem with the ship's angles
    assert st[1]["waterline_angle_deg"] == 25.0 and st[1]["normal_frame_angle_deg"] == 8.0
    assert st[1]["aspect_ratio_floor_applied"] is True and st[1]["aspect_ratio"] == 1.3  # 7.46 sin 8 deg = 1.04


@pytest.mark.parametrize("bow_area, loc, reason", [
    ({"stations": [{"x_from_fp_m": 10.0}, {"x_from_fp_m": 5.0}]}, "body.bow_area", "must increase strictly"),
    ({"stations": [{"x_from_fp_m": 150.0}]}, "body.bow_area.stations.0.x_from_fp_m", "is not positive at x/L"),
    ({"bow_region_length_m": 120.0}, "body.bow_area.bow_region_length_m", "bow area 120 m long"),
])
def test_bad_bow_stations_are_422_naming_the_field(bow_area, loc, reason):
    r = client.post("/api/v1/rules/polar-class", json={"ship": ARCTIC, "polar_class": "PC4", "bow_area": bow_area})
    assert r.status_code == 422, r.text
    assert any(".".join(map(str, e["loc"])) == loc and reason in e["msg"] for e in r.json()["detail"]), r.json()


# ---------------------------------------------------------------------------------------
# the replaceable data file
# ---------------------------------------------------------------------------------------
@pytest.fixture
def rule_data_env(monkeypatch):
    """Set FMAX_RULE_DATA for one test (settings are cached: cleared before and after)."""

    def use(path: Path):
        monkeypatch.setenv("FMAX_RULE_DATA", str(path))
        get_settings.cache_clear()

    yield use
    monkeypatch.delenv("FMAX_RULE_DATA", raising=False)
    get_settings.cache_clear()


def report_html(pc: str) -> str:
    r = client.get("/report?" + share_query(form_values(ARCTIC_EXAMPLE)) + "&" + urlencode({"polar_class": pc}))
    assert r.status_code == 200
    return r.text


def status_of(html: str) -> str:
    return html.split('id="rule-status"')[1].split("</p>")[0]


def test_bundled_data_file_is_named_with_its_sha256_and_unverified_in_json_and_report():
    sha = hashlib.sha256(TOML.read_bytes()).hexdigest()
    d = post(ARCTIC, "PC4")
    assert d["rule_data"]["sha256"] == sha and d["rule_data"]["verified"] is False and d["rule_data"]["bundled"] is True
    status = status_of(report_html("PC4"))
    assert sha in status and "unverified" in status and "RULE_VERIFIED = False" in status


def test_replaced_verified_data_file_changes_the_answer_and_the_report_shows_its_sha256(tmp_path, rule_data_env):
    text = TOML.read_text(encoding="utf-8")
    changed = text.replace("cf_f = 13.48", "cf_f = 14.00").replace("verified = false", "verified = true")
    assert changed.count("cf_f = 14.00") == 1 and "verified = true" in changed
    p = tmp_path / "ur_i2_verified.toml"
    p.write_text(changed, encoding="utf-8")
    sha = hashlib.sha256(p.read_bytes()).hexdigest()
    base = post(ARCTIC, "PC4")
    rule_data_env(p)
    d = post(ARCTIC, "PC4")
    assert d["longitudinal"]["f_ib2_mn"] == pytest.approx(1.2 * 14.00, rel=1e-12)  # was 1.2 * 13.48
    assert base["longitudinal"]["f_ib2_mn"] == pytest.approx(1.2 * 13.48, rel=1e-12)
    assert d["bow_area"]["fa2"] == pytest.approx(base["bow_area"]["fa2"] * 14.00 / 13.48, rel=1e-12)
    assert d["longitudinal"]["f_ib1_mn"] == base["longitudinal"]["f_ib1_mn"]  # CF_F does not enter F_IB,1
    assert d["rule_verified"] is True
    assert d["rule_data"]["sha256"] == sha
    assert d["rule_data"]["path"] == str(p.resolve()) and d["rule_data"]["bundled"] is False
    html = report_html("PC4")
    status = status_of(html)
    assert sha in status and str(p.resolve()) in status
    assert re.search(r'id="rule-data-verified" data-value="true">verified<', status)
    assert "unverified" not in status and "RULE_VERIFIED = False" not in status
    assert f'data-key="f_ib2_mn" data-value="{d["longitudinal"]["f_ib2_mn"]}"' in html
    assert f'data-key="ur.cf_f" data-value="14.0"' in html


def test_malformed_rule_data_setting_fails_at_start_up_naming_the_key(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text(TOML.read_text(encoding="utf-8").replace("ar_min = 1.3", 'ar_min = "1.3"'), encoding="utf-8")
    with pytest.raises(ValidationError) as ei:
        Settings(rule_data=p)
    assert "'bow_area.ar_min'" in str(ei.value) and "must be a number" in str(ei.value)


@pytest.mark.parametrize("pc", ["PC1", "PC4"])
def test_report_shows_each_intermediate_value_with_its_clause_and_the_flexural_label(pc):
    d = post(ARCTIC, pc)
    html = report_html(pc)
    part = html.split('id="rule-details"')[1].split("</details>")[0]
    for v in d["intermediate"]["values"]:
        row = re.search(rf'<tr id="ur-{re.escape(v["key"].replace(".", "-"))}">(.*?)</tr>', part).group(1)
        assert f'data-value="{v["value"]}"' in row and f">{v['clause']}</td>" in row, v["key"]
    for s in d["bow_area_stations"]["stations"]:
        assert f'data-value="{s["force_mn"]}"' in part
    assert "flexural failure term" in html and "vertical stiffness" not in html
