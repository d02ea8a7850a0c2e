"""The report in a real browser: headless Chromium through playwright, at a desktop (1400 px)
and a phone (390 px) width — no network, no errors, no sideways page scroll, legible figures."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import pytest
from browser_checks import FIGURE_TEXT, MIN_TEXT_PX, OVERFLOW, open_page

from reports import build_report

pytestmark = pytest.mark.browser

# Every action of the gaits table inside one line box: no action is split across lines.
SPLIT_ACTIONS = """() => [...document.querySelectorAll('#gait-table .act')]
  .filter(a => a.getClientRects().length !== 1).map(a => a.textContent)"""


@pytest.fixture(scope="module")
def report(real_out: Path, tmp_path_factory: pytest.TempPathFactory):
    return build_report(real_out, tmp_path_factory.mktemp("browser") / "report.html")


def _open(browser, report, width: int):
    return open_page(browser, report.html.as_uri(), width)


@pytest.mark.parametrize("width", [1400, 390])
def test_report_reads_in_chromium(browser, report, tmp_path: Path, width: int) -> None:
    numbers = json.loads(report.json.read_text())
    page, problems, requests = _open(browser, report, width)
    try:
        overflow = page.evaluate(OVERFLOW)
        assert overflow["scroll"] <= overflow["inner"], f"the page scrolls sideways: {overflow}"

        n_terrains = len(numbers["study"]["terrains"])
        kinds = page.eval_on_selector_all("figure.fig", "fs => fs.map(f => f.dataset.figure)")
        for kind, count in {"terrain": n_terrains, "walks": n_terrains, "gait": n_terrains}.items():
            assert kinds.count(kind) == count, (kind, kinds)
        assert {"fig4", "fig5", "complexity"} <= set(kinds)
        figures = page.locator("figure.fig")
        for i in range(figures.count()):
            svg = figures.nth(i).locator("svg").first
            svg.scroll_into_view_if_needed()
            assert svg.is_visible(), f"figure {i} is not visible"
            box = svg.bounding_box()
            assert box is not None and box["width"] > 100 and box["height"] > 50, box
            assert figures.nth(i).locator("svg path, svg rect, svg polygon").count() > 5

        texts = page.evaluate(FIGURE_TEXT)
        assert len(texts) > 100
        small = [t for t in texts if t["px"] < MIN_TEXT_PX[width] - 0.05]
        assert not small, f"figure text under {MIN_TEXT_PX[width]} px: {small[:5]}"

        # the maps name every obstacle of the classified terrains
        ids = set(page.eval_on_selector_all("text.obstacle-id", "ts => ts.map(t => t.textContent)"))
        assert {"rock-01", "rock-05", "rock-11"} <= ids

        assert page.evaluate(SPLIT_ACTIONS) == []
        assert page.locator("#gait-table .act").count() == sum(
            g["actions"].count(",") + 1 for e in numbers["gaits"] for g in e["gaits"]
        )

        embedded = page.evaluate(
            "() => JSON.parse(document.getElementById('report-data').textContent)"
        )
        assert embedded == numbers

        tables = page.locator("table")
        assert tables.count() >= 9
        for i in range(tables.count()):
            table = tables.nth(i)
            table.scroll_into_view_if_needed()
            assert table.is_visible(), f"table {i} is not visible"
        verdicts = page.locator("#claims-table .verdict").all_inner_texts()
        assert verdicts == [c["verdict"] for c in numbers["claims"]]

        page.evaluate("window.scrollTo(0, 0)")
        shot = tmp_path / f"report-{width}.png"
        page.screenshot(path=str(shot), full_page=True)
        assert shot.stat().st_size > 10_000
        target = os.environ.get("TERRAINKIT_REPORT_SCREENSHOT")
        if target:  # e.g. docs/images/report.png, when regenerating the docs
            target = Path(target)
            shutil.copy(shot, target if width == 1400 else target.with_stem(f"{target.stem}-390"))
    finally:
        page.close()
    assert problems == []
    assert requests and all(url.startswith("file://") for url in requests), requests
