"""The report of a user's own study in a real browser (headless Chromium, 1400 and 390 px): the
summary of the user's terrains is the first thing on the screen, and nothing errs."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from browser_checks import open_page

from reports import build_report

STRIP = Path(__file__).resolve().parents[1] / "data" / "strip.geojson"
STUDY = """
[study]
name = "my strip"
terrains = ["strip.geojson"]
actions = [6, 9]
runs = 3
cycles = 150
evaluators = ["qlearning", "tripod", "optimal"]
seed = 5
"""

pytestmark = pytest.mark.browser

# Where each section starts on the page, and whether the summary's heading, findings and table
# are on the first screen without scrolling.
LAYOUT = """() => {
  const top = el => el.getBoundingClientRect().top + window.scrollY;
  const sections = [...document.querySelectorAll('main section')].map(
    s => ({id: s.id, top: top(s)}));
  const summary = document.getElementById('summary');
  const heading = summary.querySelector('h2').getBoundingClientRect();
  const findings = summary.querySelector('#summary-findings').getBoundingClientRect();
  const table = summary.querySelector('#summary-table').getBoundingClientRect();
  return {sections, heading: [heading.top, heading.bottom], findings: findings.top,
          table: table.top, height: window.innerHeight,
          scroll: document.scrollingElement.scrollWidth, inner: window.innerWidth,
          badges: document.querySelectorAll('header .verdict').length};
}"""


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory):
    from planner.study import load_study, run_study
    from planner.study.executors import LocalExecutor

    folder = tmp_path_factory.mktemp("user-browser")
    (folder / "strip.geojson").write_bytes(STRIP.read_bytes())
    (folder / "study.toml").write_text(STUDY, encoding="utf-8")
    with LocalExecutor(workers=2) as pool:
        run_study(load_study(folder / "study.toml"), folder / "out", executor=pool)
    return build_report(folder / "out")


@pytest.mark.parametrize("width", [1400, 390])
def test_the_users_summary_is_first_on_screen(browser, report, tmp_path: Path, width: int) -> None:
    numbers = json.loads(report.json.read_text())
    page, problems, _ = open_page(browser, report.html.as_uri(), width)
    try:
        layout = page.evaluate(LAYOUT)
        ids = [s["id"] for s in sorted(layout["sections"], key=lambda s: s["top"])]
        assert ids[0] == "summary" and ids[1] == "claims", ids
        assert layout["badges"] == 0  # no headline badge of the paper's claims above it
        # the summary's heading and its first sentence are on the first screen, unscrolled
        assert 0 <= layout["heading"][0] < layout["heading"][1] <= layout["height"], layout
        assert layout["findings"] < layout["height"], layout
        assert layout["scroll"] <= layout["inner"], "the page scrolls sideways"
        summary = page.locator("#summary")
        assert summary.is_visible()
        items = summary.locator("#summary-findings li").all_inner_texts()
        assert items[: len(numbers["summary"]["findings"])] == numbers["summary"]["findings"]
        table = page.locator("#summary-table")
        table.scroll_into_view_if_needed()
        assert table.is_visible()
        rows = table.locator("tr[data-evaluator]")
        compared = [e for c in numbers["summary"]["cells"] for e in c["evaluators"]]
        assert rows.count() == sum(e["evaluator"] != "optimal" for e in compared)
        for i in range(rows.count()):
            row = rows.nth(i)
            cell = next(
                c
                for c in numbers["summary"]["cells"]
                if c["terrain"] == row.get_attribute("data-terrain")
                and c["m"] == int(row.get_attribute("data-m"))
            )
            entry = next(
                e
                for e in cell["evaluators"]
                if e["evaluator"] == row.get_attribute("data-evaluator")
            )
            assert float(row.locator("td.best").inner_text()) == entry["best"]
            assert float(row.locator("td.median").inner_text()) == entry["median"]
            assert row.locator("td.best").is_visible()
        page.screenshot(path=str(tmp_path / f"user-report-{width}.png"), full_page=False)
    finally:
        page.close()
    assert not problems, problems
