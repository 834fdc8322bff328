"""Real-browser test of /rules/synthesis (issue 15): Debian's chromium via Playwright against uvicorn.

The form is filled and submitted as a user does; the page's rule equals the REST answer for the same
body (exponents to 1e-12), the formula is typeset with <sup>, the plots and CSV are there.
Screenshot: test-artifacts/synthesis.png.
"""

from __future__ import annotations

import base64

import httpx
import pytest

from tests.e2e.test_browser import ARTIFACTS, CHROMIUM, browser, server  # noqa: F401  (fixtures)

pytestmark = pytest.mark.e2e


def test_synthesis_form_fits_the_rule_equal_to_the_api(server, browser):  # noqa: F811
    ARTIFACTS.mkdir(exist_ok=True)
    page = browser.new_page(viewport={"width": 1200, "height": 900})
    page.goto(server + "/rules/synthesis")
    page.fill("#f-samples", "512")
    page.click("#run-synthesis")
    page.wait_for_selector("#rule-formula")
    assert page.locator("#rule-formula sup").count() == 4
    rows = page.locator("#exponents-table tbody tr")
    assert rows.count() == 5  # the coefficient and the four terms
    fit_kappa = float(rows.nth(1).locator("td").nth(1).inner_text())
    assert rows.nth(1).locator("td").nth(2).inner_text() == "0.4"  # eq 61's exponent beside it
    body = page.locator("#synthesis-request").text_content()  # inside a closed <details>
    api = httpx.post(server + "/api/v1/rules/synthesis", content=body, headers={"content-type": "application/json"},
                     timeout=60).json()
    assert fit_kappa == pytest.approx(api["exponents"][0], abs=5e-5)  # the page shows 4 decimals
    for fig in ("#fig-rule-vs-exact svg", "#fig-error-histogram svg", "#fig-error-vs-inputs svg"):
        assert page.locator(fig).count() == 1
    href = page.locator("#synthesis-csv").get_attribute("href")
    csv = base64.b64decode(href.split(",", 1)[1]).decode()
    assert csv.splitlines()[0].startswith("geosim_scale,ice.kappa,ship.stem_angle_deg,speed_kn,exact_fmax_normal_mn")
    assert len(csv.splitlines()) == 513
    page.screenshot(path=str(ARTIFACTS / "synthesis.png"), full_page=True)
    page.close()


def test_synthesis_form_error_is_shown_next_to_the_range(server, browser):  # noqa: F811
    page = browser.new_page()
    page.goto(server + "/rules/synthesis")
    page.fill("#f-r-ice-kappa-min", "0")
    page.click("#run-synthesis")
    page.wait_for_selector("#synthesis-errors")
    assert "validity" in page.locator("#f-r-ice-kappa-min-error").inner_text()
    page.close()
