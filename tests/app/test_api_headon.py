"""REST contract of the head-on endpoints (docs/api.md): names, units, 422s that name the field."""

from __future__ import annotations

import pytest
from fastapi.testclient import TestClient

from app.main import app
from app.schemas.headon import ARCTIC_EXAMPLE, ARCTIC_FLOE_EXAMPLE
from tests.conftest import with_changes

client = TestClient(app)


def case(**changes):
    return with_changes(ARCTIC_EXAMPLE, **changes)


def locs(resp):
    return [tuple(d["loc"]) for d in resp.json()["detail"]]


def test_arctic_example_matches_api_md_response():
    """docs/api.md's example response: Fmax about 28.0 MN normal, 22.9 vertical, t_max 7.6 s, contact 16.2 s."""
    r = client.post("/api/v1/headon", json=ARCTIC_EXAMPLE)
    assert r.status_code == 200
    d = r.json()
    assert d["fmax_normal_mn"] == pytest.approx(28.0, rel=0.02)
    assert d["fmax_vertical_mn"] == pytest.approx(22.9, rel=0.02)
    assert d["time_of_max_s"] == pytest.approx(7.6, abs=0.1)
    assert d["contact_duration_s"] == pytest.approx(16.2, abs=0.1)
    assert d["kappa"] == pytest.approx(0.204, abs=1e-3)
    assert d["principal_frequency_rad_s"] == pytest.approx(1.015, rel=1e-3)
    assert d["modes"][0]["frequency_hz"] == pytest.approx(0.0297, rel=0.01)
    assert d["modes"][0]["amplitude"] == pytest.approx(1.61, rel=0.03)
    assert sum(m["residue"] for m in d["modes"]) == pytest.approx(1.0, abs=1e-12)
    assert d["rule_formula"]["in_validity_range"] is True
    hg = d["hull_girder"]
    assert hg["mass_distribution"] == "consistent"
    assert hg["x_over_l"][0] == 0.0 and hg["x_over_l"][-1] == 1.0
    assert hg["end_moment_residual_mnm"] < 0.01 * hg["peak_moment_mnm"]
    th = d["time_history"]
    assert len(th["time_s"]) == 201 and max(th["normal_force_mn"]) <= d["fmax_normal_mn"] + 1e-9
    assert len(d["provenance"]["input_sha256"]) == 64


def test_uniform_distribution_reports_end_residual():
    d = client.post("/api/v1/headon", json=case(ship__mass_distribution="uniform")).json()
    assert d["hull_girder"]["mass_distribution"] == "uniform"
    assert d["hull_girder"]["end_moment_residual_mnm"] > 300.0  # docs/theory.md §3: about 440 MNm


def test_tabulated_distribution_uniform_table_equals_uniform():
    table = {"x_over_l": [0.0, 0.5, 1.0], "mass_t_per_m": [100.0, 100.0, 100.0], "breadth_m": [20.0, 20.0, 20.0]}
    tab = client.post("/api/v1/headon", json=case(ship__mass_distribution=table, ship__bending_modes=0)).json()
    uni = client.post("/api/v1/headon", json=case(ship__mass_distribution="uniform", ship__bending_modes=0)).json()
    assert tab["hull_girder"]["mass_distribution"] == "tabulated"
    assert tab["hull_girder"]["peak_moment_mnm"] == pytest.approx(uni["hull_girder"]["peak_moment_mnm"], rel=1e-6)


def test_finite_floe_example():
    d = client.post("/api/v1/headon", json=ARCTIC_FLOE_EXAMPLE).json()
    assert d["time_history"]["floe_edge_heave_m"] is not None
    infinite = client.post("/api/v1/headon", json=ARCTIC_EXAMPLE).json()["fmax_normal_mn"]
    assert d["fmax_normal_mn"] < infinite


def test_ice_from_pressure_c1_with_c2_correction():
    d = client.post("/api/v1/headon", json=case(ice__equivalent_stiffness_mn_m=..., ice__pressure_c1_mpa=3.0,
                                                 ice__pressure_exponent_c2=0.0)).json()
    assert d["c2_correction"]["factor"] == pytest.approx(2.0, rel=0.05)  # docs/theory.md §5 at 4 kn
    assert d["c2_correction"]["fmax_normal_mn"] == pytest.approx(d["fmax_normal_mn"] * d["c2_correction"]["factor"])
    assert any("C2" in w for w in d["warnings"])


def test_stiffness_alternatives_give_lambda():
    f1 = client.post("/api/v1/headon", json=case(ship__hull_stiffness_lambda=..., ship__first_bending_frequency_hz=0.81)).json()
    assert f1["hull_stiffness_lambda"] == pytest.approx(25.0, rel=0.02)  # docs/theory.md §9: lambda 25 <-> 0.81 Hz
    ei = client.post("/api/v1/headon", json=case(ship__hull_stiffness_lambda=..., ship__midship_inertia_m4=100.0)).json()
    assert ei["hull_stiffness_lambda"] > 0
    rigid = client.post("/api/v1/headon", json=case(ship__hull_stiffness_lambda=..., ship__bending_modes=...)).json()
    assert rigid["bending_modes"] == 0 and rigid["hull_stiffness_lambda"] is None


def test_station_histories_returned():
    d = client.post("/api/v1/headon", json=case(output={"station_histories_x_over_l": [0.5, 0.7]})).json()
    st = d["hull_girder"]["station_histories"]
    assert [s["x_over_l"] for s in st] == [0.5, 0.7]
    assert len(st[0]["moment_mnm"]) == len(d["time_history"]["time_s"])


@pytest.mark.parametrize("body, loc", [
    (case(ship__length_m=True), ("body", "ship", "length_m")),
    (case(ship__length_m="196.6"), ("body", "ship", "length_m")),
    (case(ship__stem_angle_deg=90), ("body", "ship", "stem_angle_deg")),
    (case(ship__length_m=...), ("body", "ship", "length_m")),
    (case(ship__colour="red"), ("body", "ship", "colour")),
    (case(ice__kappa=0.2), ("body", "ice")),
    (case(ice__equivalent_stiffness_mn_m=...), ("body", "ice")),
    (case(speed_m_s=2.0), ("body",)),
    (case(speed_kn=-1), ("body", "speed_kn")),
    (case(ship__bending_modes=6), ("body", "ship", "bending_modes")),
    (case(ship__midship_inertia_m4=50.0), ("body", "ship")),
    (case(ice__floe={"diameter_m": 4, "thickness_m": 5}), ("body", "ice", "floe")),
    (case(ice__floe={"diameter_m": 100, "thickness_m": 5, "density_kg_m3": 1100}), ("body", "ice", "floe", "density_kg_m3")),
    (case(ice__pressure_exponent_c2=0.2), ("body", "ice")),
    (case(ice__friction=1.5), ("body", "ice", "friction")),
    (case(ice__friction=0.7, ship__stem_angle_deg=60), ("body", "ice", "friction")),
    (case(ship__pitch_gyradius=0.5), ("body", "ship", "pitch_gyradius")),
    (case(ship__mass_distribution={"x_over_l": [0, 1], "mass_t_per_m": [1, 1], "breadth_m": [1]}), ("body", "ship", "mass_distribution")),
])
def test_bad_input_is_422_naming_the_field(body, loc):
    r = client.post("/api/v1/headon", json=body)
    assert r.status_code == 422, r.text
    assert any(l[: len(loc)] == loc for l in locs(r)), r.json()
    assert all(d["msg"] for d in r.json()["detail"])


def test_non_json_body_is_422():
    r = client.post("/api/v1/headon", content=b"not json", headers={"content-type": "application/json"})
    assert r.status_code == 422


def test_c2_correction_endpoint_eq70():
    r = client.post("/api/v1/c2-correction", json={"ship": ARCTIC_EXAMPLE["ship"], "pressure_c1_mpa": 3.0,
                                                   "pressure_exponent_c2": 0.0, "speed_kn": 8})
    assert r.status_code == 200
    assert r.json()["factor"] == pytest.approx(2.5, rel=0.05)
    assert r.json()["energy_fmax_c2_05_mn"] < r.json()["energy_fmax_normal_mn"]


def test_healthz_and_openapi_operation_ids():
    assert client.get("/healthz").json() == {"status": "ok"}
    spec = client.get("/openapi.json").json()
    ops = {op["operationId"] for path in spec["paths"].values() for op in path.values()}
    assert {"headon_analytical", "c2_correction", "healthz"} <= ops
    example = spec["paths"]["/api/v1/headon"]["post"]["requestBody"]["content"]["application/json"]["examples"]["arctic"]
    assert example["value"]["ship"]["length_m"] == 196.6
