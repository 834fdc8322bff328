"""Browser test of the case form (issue 14): fill the identity with the M.V. ARCTIC example, save,
see the report with its title block and hash, then save a second revision and compare."""

from __future__ import annotations

import pytest

from tests.e2e.test_browser import ARGS, CHROMIUM, browser, server  # noqa: F401  (module fixtures)

pytestmark = pytest.mark.e2e


def test_case_form_saves_a_case_then_a_revision_and_compares(server, browser):  # noqa: F811
    page = browser.new_page()
    try:
        page.goto(server + "/cases/new?example=arctic")
        page.fill("#f-title", "Ramming <b>design</b> speed")
        page.fill("#f-ship_name", "M.V. ARCTIC")
        page.fill("#f-author", "A. Engineer")
        page.click("#save-case")
        page.wait_for_selector("#title-block")
        assert page.inner_text("#case-title") == "Ramming <b>design</b> speed"  # text, not markup
        assert page.inner_text("#tb-ship") == "M.V. ARCTIC"
        assert len(page.inner_text("#tb-sha256")) == 64
        sha1 = page.inner_text("#tb-sha256")
        page.click("#edit-case")
        page.wait_for_selector("#save-case")
        page.fill("#f-speed", "5,5")  # decimal comma
        page.click("#save-case")
        page.wait_for_selector("#title-block")
        assert page.inner_text("#tb-revision").startswith("2")
        assert page.inner_text("#tb-sha256") != sha1
        page.click("#compare-link")
        page.wait_for_selector("#compare-inputs")
        row = page.locator("#compare-inputs tr.changed", has_text="input.speed_kn")
        assert row.count() == 1
    finally:
        page.close()
