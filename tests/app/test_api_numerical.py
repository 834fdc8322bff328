"""POST /api/v1/headon/numerical (issue 4): the time-domain ram beside the analytical and eq 70 values."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from fastapi.testclient import TestClient

from app.main import app
from app.schemas.headon import ARCTIC_EXAMPLE, ARCTIC_FLOE_EXAMPLE
from app.schemas.numerical import NUMERICAL_EXAMPLE

client = TestClient(app)


@pytest.mark.parametrize("case", [ARCTIC_EXAMPLE, ARCTIC_FLOE_EXAMPLE], ids=["infinite", "floe"])
def test_two_way_linear_law_equals_the_analytical_endpoint(case):
    """C2 = 0.5 two-way: the numerical Fmax and history equal POST /api/v1/headon (1e-6 relative)."""
    num = client.post("/api/v1/headon/numerical", json={**case, "crushing": "two-way"}).json()
    ana = client.post("/api/v1/headon", json=case).json()
    assert num["fmax_normal_mn"] == pytest.approx(ana["fmax_normal_mn"], rel=1e-6)
    assert num["analytical_fmax_normal_mn"] == pytest.approx(ana["fmax_normal_mn"], rel=1e-12)
    th = num["time_history"]
    diff = np.max(np.abs(np.array(th["normal_force_mn"]) - np.array(th["analytical_normal_force_mn"])))
    assert diff <= 1e-6 * ana["fmax_normal_mn"]


def test_c2_zero_irreversible_between_analytical_and_eq70():
    """docs/theory.md §6: with C1 = 3 MPa the numerical C2 = 0 force is about 1.4-1.5 x the C2 = 0.5 one,
    below the eq 70 estimate (about 2.0 at 4 kn)."""
    d = client.post("/api/v1/headon/numerical", json=NUMERICAL_EXAMPLE).json()
    half = copy.deepcopy(NUMERICAL_EXAMPLE)
    half["ice"]["pressure_exponent_c2"] = 0.5
    h = client.post("/api/v1/headon/numerical", json=half).json()
    ratio = d["fmax_normal_mn"] / h["fmax_normal_mn"]
    assert 1.3 < ratio < 1.6
    assert d["c2_factor"] == pytest.approx(2.0, rel=0.05)
    assert d["fmax_normal_mn"] < d["eq70_fmax_normal_mn"]
    assert d["law"] == {"kind": "power", "c1_mpa": 3.0, "c2": 0.0, "elastic_stiffness_mn_m": 20000.0}


def test_rk4_method_agrees_with_adaptive():
    a = client.post("/api/v1/headon/numerical", json=NUMERICAL_EXAMPLE).json()
    r = client.post("/api/v1/headon/numerical", json={**NUMERICAL_EXAMPLE, "method": "rk4"}).json()
    assert r["fmax_normal_mn"] == pytest.approx(a["fmax_normal_mn"], rel=1e-4)


@pytest.mark.parametrize("body, loc", [
    ({**NUMERICAL_EXAMPLE, "ice": {"pressure_c1_mpa": 3.0, "pressure_exponent_c2": 1.0}}, ("body", "ice", "pressure_exponent_c2")),
    ({**NUMERICAL_EXAMPLE, "ice": {"pressure_c1_mpa": -3.0}}, ("body", "ice", "pressure_c1_mpa")),
    ({**NUMERICAL_EXAMPLE, "method": "rk4", "dt_s": 0.5}, ("body", "dt_s")),
    ({**NUMERICAL_EXAMPLE, "max_time_s": 1.0}, ("body", "max_time_s")),
    ({**NUMERICAL_EXAMPLE, "crushing": "elastic"}, ("body", "crushing")),
    ({**ARCTIC_EXAMPLE, "pressure_law": "constant"}, ("body", "ice", "pressure_c1_mpa")),
])
def test_bad_numerical_input_is_422(body, loc):
    r = client.post("/api/v1/headon/numerical", json=body)
    assert r.status_code == 422, r.text
    assert any(tuple(d["loc"])[: len(loc)] == loc for d in r.json()["detail"]), r.json()


def test_tiny_ship_with_c2_near_zero_answers_422_not_500():
    """Found by the schemathesis run: brentq's bracket failed on rounding in the reload search
    (tests/core/test_numerical_reload_bracket.py); the case now runs into the step budget, a 422 at dt_s."""
    body = {"ship": {"length_m": 10.0, "displacement_t": 2.5, "waterplane_area_m2": 2.5, "stem_angle_deg": 30,
                     "waterline_angle_deg": 30, "added_mass_surge": 0.25, "added_mass_heave": 0.85,
                     "pitch_gyradius": 0.83, "waterplane_gyradius": 0.95, "hull_stiffness_lambda": 25,
                     "bending_modes": 1, "mass_distribution": "consistent"},
            "ice": {"pressure_c1_mpa": 0.5, "pressure_exponent_c2": 0.0025, "friction": 0.1},
            "speed_kn": 4, "crushing": "irreversible"}
    r = client.post("/api/v1/headon/numerical", json=body)
    assert r.status_code == 422, r.text
    assert r.json()["detail"][0]["loc"][-1] == "dt_s"
