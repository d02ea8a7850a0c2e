"""The report in a real browser: headless Chromium through playwright, no network, no errors."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import pytest

from reports import build_report

CHROMIUM = "/usr/bin/chromium"
ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-quic",
]

pytestmark = pytest.mark.browser


def _sync_playwright():
    """playwright's sync API, or a skip when there is no browser and this is not CI."""
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        sync_playwright = None
    if sync_playwright is None or not (Path(CHROMIUM).exists() or shutil.which("chromium")):
        if os.environ.get("CI"):
            pytest.fail("CI must run the browser test: playwright and /usr/bin/chromium are needed")
        pytest.skip("no headless Chromium here (install the Debian package chromium)")
    return sync_playwright


def test_report_renders_in_chromium_without_errors(real_out: Path, tmp_path: Path) -> None:
    sync_playwright = _sync_playwright()
    report = build_report(real_out, tmp_path / "report.html")
    numbers = json.loads(report.json.read_text())
    executable = CHROMIUM if Path(CHROMIUM).exists() else shutil.which("chromium")
    problems: list[str] = []
    requests: list[str] = []
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=executable, args=ARGS)
        try:
            page = browser.new_page(viewport={"width": 1280, "height": 900})
            page.on(
                "console",
                lambda m: (
                    problems.append(f"console {m.type}: {m.text}")
                    if m.type in ("error", "warning")
                    else None
                ),
            )
            page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
            page.on("dialog", lambda d: problems.append(f"dialog: {d.message}"))
            page.on("request", lambda r: requests.append(r.url))
            page.goto(report.html.as_uri(), wait_until="load")

            figures = page.locator("figure.figure")
            # a map and a gait figure per terrain; figs. 4 and 5; complexity
            expected = len(numbers["study"]["terrains"]) * 2 + 3
            assert figures.count() == expected
            for i in range(figures.count()):
                svg = figures.nth(i).locator("svg")
                svg.scroll_into_view_if_needed()
                assert svg.is_visible(), f"figure {i} is not visible"
                box = svg.bounding_box()
                assert box is not None and box["width"] > 100 and box["height"] > 50, box
                # something was drawn: matplotlib's paths, or the gait diagrams' cells
                assert svg.locator("path, rect").count() > 5
            tables = page.locator("table")
            assert tables.count() >= 9
            for i in range(tables.count()):
                table = tables.nth(i)
                table.scroll_into_view_if_needed()
                assert table.is_visible(), f"table {i} is not visible"
                assert table.locator("tr").count() >= 2
            for section in ("setup", "table2", "table3", "table4", "claims"):
                assert page.locator(f"section#{section} h2").is_visible()
            verdicts = page.locator("#claims-table .verdict").all_inner_texts()
            assert verdicts == [c["verdict"] for c in numbers["claims"]]

            page.evaluate("window.scrollTo(0, 0)")
            shot = tmp_path / "report.png"
            page.screenshot(path=str(shot), full_page=True)
            assert shot.stat().st_size > 10_000
            target = os.environ.get("TERRAINKIT_REPORT_SCREENSHOT")
            if target:  # e.g. docs/images/report.png, when regenerating the docs
                shutil.copy(shot, target)
        finally:
            browser.close()
    assert problems == []
    assert requests and all(url.startswith("file://") for url in requests), requests
