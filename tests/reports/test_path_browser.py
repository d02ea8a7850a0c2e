"""The report of a study on an arc-path map in a real browser (headless Chromium, 1400 and 390
px): no console or page error, the path drawn on the terrain map (a visible line as long as the
map's path at the figure's scale), the walk figures saying they are straightened, and the page
scrolling no wider than the screen."""

from __future__ import annotations

from pathlib import Path

import pytest
from browser_checks import open_page
from report_cases import run_study_folder

from reports import build_report

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "curved-path"
STUDY = """
[study]
name = "an arc"
terrains = ["terrains/arc-left.geojson"]
actions = [3, 6]
runs = 2
cycles = 50
evaluators = ["qlearning", "optimal"]
seed = 3
"""

pytestmark = pytest.mark.browser

PATHS = """() => [...document.querySelectorAll('figure[data-figure="terrain"] polyline.path')]
  .map(p => {
    const box = p.getBoundingClientRect();
    const svg = p.ownerSVGElement;
    const scale = svg.getBoundingClientRect().width / svg.viewBox.baseVal.width;
    return {width: box.width, height: box.height, length: p.getTotalLength() * scale,
            marks: svg.querySelectorAll('.path-mark').length,
            stroke: getComputedStyle(p).stroke, visible: box.width > 0 && box.height > 0};
  })"""


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory):
    terrains = {"arc-left.geojson": (EXAMPLES / "arc-left.geojson").read_bytes()}
    out = run_study_folder(STUDY, tmp_path_factory.mktemp("arc-browser"), terrains)
    return build_report(out)


@pytest.mark.parametrize("width", [1400, 390])
def test_the_arc_path_is_drawn(browser, report, tmp_path: Path, width: int) -> None:
    page, problems, _ = open_page(browser, report.html.as_uri(), width)
    try:
        figure = page.locator('figure[data-figure="terrain"]').first
        figure.scroll_into_view_if_needed()
        (path,) = page.evaluate(PATHS)
        assert path["visible"] and path["stroke"] == "rgb(0, 0, 0)", path
        # the arc-left path: 30 mm straight, 120 degrees of a 120 mm circle, 60 mm straight
        # (341.3 mm); on screen at least the figure's smallest scale of 2 px/mm x MIN_SCALE
        assert path["length"] > 341.3 * 2 * 0.7 - 1, path
        assert path["marks"] == 3, path
        assert "path (s: arc length from the start, mm)" in figure.inner_text()
        notes = page.locator('figure[data-figure="walks"] .path-note')
        assert notes.count() >= 1
        notes.first.scroll_into_view_if_needed()
        assert notes.first.is_visible()
        assert "straightened" in notes.first.inner_text()
        scroll = page.evaluate("() => document.scrollingElement.scrollWidth")
        assert scroll <= width, "the page scrolls sideways"
        figure.screenshot(path=str(tmp_path / f"arc-map-{width}.png"))
    finally:
        page.close()
    assert not problems, problems
