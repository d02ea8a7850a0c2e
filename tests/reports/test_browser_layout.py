"""The report on a phone (390 px) and a desktop (1400 px), measured in Chromium over every section
of two reports: the paper's study as it ships (data/studies/paper.toml) and a user's study of
tests/data/strip.geojson. What is measured is what a reader meets: lines of text beyond the
screen, words cut across lines, tables wider than their box, scroll boxes and their "scroll →"
cue (pixels on screen), overlapping labels in the figures, legends off-screen, and the page's
download of report.json (its bytes)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from browser_checks import LAYOUT, LEGENDS, cue_pixels, open_page
from test_html import SECTIONS as HTML_SECTIONS

from reports import build_report
from terrainkit._data import data_path

pytestmark = pytest.mark.browser

STRIP = Path(__file__).resolve().parents[1] / "data" / "strip.geojson"
STRIP_STUDY = """
[study]
name = "my strip"
terrains = ["strip.geojson"]
actions = [6, 9, 12, 15]
runs = 3
cycles = 150
evaluators = ["qlearning", "tripod", "optimal"]
seed = 5
"""
#: Sections every report has (the user's adds its summary first): test_html's, and the walks.
SECTIONS = (*HTML_SECTIONS, "walks")


def _study(folder: Path, study: Path, files: dict[str, bytes]) -> Path:
    from planner.study import load_study, run_study
    from planner.study.executors import LocalExecutor

    for name, content in files.items():
        (folder / name).write_bytes(content)
    with LocalExecutor(workers=2) as pool:
        run_study(load_study(study), folder / "out", executor=pool)
    return folder / "out"


@pytest.fixture(scope="module", params=["paper", "strip"])
def report(request, tmp_path_factory: pytest.TempPathFactory):
    folder = tmp_path_factory.mktemp(f"layout-{request.param}")
    if request.param == "paper":
        out = _study(folder, data_path("studies", "paper.toml"), {})
    else:
        (folder / "study.toml").write_text(STRIP_STUDY, encoding="utf-8")
        out = _study(folder, folder / "study.toml", {"strip.geojson": STRIP.read_bytes()})
    return request.param, build_report(out)


@pytest.fixture(scope="module", params=[390, 1400])
def measured(request, browser, report):
    """The page at one width, measured (:data:`browser_checks.LAYOUT`), with the cue's pixels of
    every scroll box before and after it is scrolled to its end; the page stays open."""
    which, built = report
    width = request.param
    page, problems, requests = open_page(browser, built.html.as_uri(), width)
    layout = page.evaluate(LAYOUT)
    cues = {}
    for box in layout["boxes"]:
        before = cue_pixels(page, box["index"])
        page.locator(".table-scroll, figure.fig").nth(box["index"]).evaluate(
            "b => { b.scrollLeft = b.scrollWidth; }"
        )
        cues[box["index"]] = (before, cue_pixels(page, box["index"]))
        page.locator(".table-scroll, figure.fig").nth(box["index"]).evaluate(
            "b => { b.scrollLeft = 0; }"
        )
    yield {
        "which": which,
        "width": width,
        "page": page,
        "layout": layout,
        "cues": cues,
        "problems": problems,
        "requests": requests,
        "report": built,
    }
    page.close()


def test_every_section_is_there_and_nothing_errs(measured) -> None:
    page = measured["page"]
    ids = page.eval_on_selector_all("main section", "ss => ss.map(s => s.id)")
    assert set(SECTIONS) <= set(ids), ids
    if measured["which"] == "strip":
        assert ids[0] == "summary"
    assert measured["layout"]["lines"] > 1000  # the measure saw the page's text
    assert measured["problems"] == []  # console errors and warnings, page errors, dialogs
    assert all(u.startswith(("file://", "data:")) for u in measured["requests"])
    layout = measured["layout"]
    assert layout["scroll"] <= layout["vw"], "the page scrolls sideways"


def test_no_line_of_text_off_screen_and_no_cut_word(measured) -> None:
    layout, cues = measured["layout"], measured["cues"]
    assert layout["cut"] == [], layout["cut"][:10]
    overflowing = {b["section"] for b in layout["boxes"] if b["overflows"]}
    stray = [line for line in layout["offscreen"] if line["section"] not in overflowing]
    assert stray == [], stray[:10]
    if measured["width"] == 1400:
        assert layout["offscreen"] == []
    # what lies beyond the screen lies in a scroll box that says so
    for box in layout["boxes"]:
        if box["overflows"]:
            assert cues[box["index"]][0] > 20, ("no scroll cue", box)


def test_tables_fit_their_box_or_scroll_with_the_cue(measured) -> None:
    layout, cues = measured["layout"], measured["cues"]
    tables = layout["tables"]
    assert len(tables) >= 10
    for table in tables:
        if measured["width"] == 1400 or table["cards"]:
            # no table wider than the page at 1400 px (Table 4 was 1375 px), and the cards
            # (claims, robot, ...) never wider than the phone
            assert table["width"] <= table["box"] + 1, table
            assert table["right"] <= layout["vw"], table
    cards = [t["id"] for t in tables if t["cards"]]
    assert {"claims-table", "robot-table", "table4-table", "gait-table"} <= set(cards)
    for box in layout["boxes"]:
        before, after = cues[box["index"]]
        if box["overflows"]:
            assert before > 20 and after == 0, box  # gone once scrolled to the end
        else:
            assert before == 0, box  # no cue on a box whose content fits
    if measured["width"] == 1400:
        assert [b for b in layout["boxes"] if b["overflows"]] == []


def test_figures_labels_do_not_overlap_and_legends_are_on_screen(measured) -> None:
    page, layout = measured["page"], measured["layout"]
    assert layout["overlaps"] == [], layout["overlaps"][:10]
    legends = page.evaluate(LEGENDS)
    kinds = {entry["figure"] for entry in legends}
    assert {"terrain", "walks", "fig4", "complexity"} <= kinds
    off = [e for e in legends if e["left"] < 0 or e["right"] > layout["vw"] + 0.5]
    assert off == [], off[:5]
    fig4 = [e["text"] for e in legends if e["figure"] == "fig4"]
    assert "terrain" in fig4 and "exact optimum" in fig4
    boxes = {b["id"]: b for b in layout["boxes"]}
    for box in layout["boxes"]:
        if box["section"] in ("fig4", "fig5", "complexity"):
            assert not box["overflows"], box  # the statistical figures fit a phone's width
    assert boxes  # measured


def test_walk_strips_name_the_obstacles_the_walks_met(measured) -> None:
    page = measured["page"]
    numbers = measured["report"].numbers
    overcome = next(c for c in numbers["claims"] if c["key"] == "all_overcome")
    met: dict[str, set[str]] = {}
    for walk in overcome["numbers"].get("walks", []):
        for obstacle in walk["obstacles"]:
            met.setdefault(walk["terrain"], set()).update(obstacle["ids"])
    assert met, "no walk met an obstacle"
    named = page.evaluate(
        """() => Object.fromEntries([...document.querySelectorAll(
             'figure[data-figure="walks"]')].map(f => [f.querySelector('h3').textContent,
             [...f.querySelectorAll('text.obstacle-id')].map(t => t.textContent)]))"""
    )
    for terrain, ids in met.items():
        assert ids <= set(named[terrain]), (terrain, ids - set(named[terrain]))


def test_the_download_is_report_json_byte_for_byte(measured) -> None:
    page, built = measured["page"], measured["report"]
    link = page.locator("#report-json")
    assert link.get_attribute("download") == "report.json"
    assert link.get_attribute("href").startswith("data:application/json;base64,")
    link.scroll_into_view_if_needed()
    with page.expect_download() as info:
        link.click()
    download = info.value
    assert download.suggested_filename == "report.json"
    assert Path(download.path()).read_bytes() == built.json.read_bytes()
    assert json.loads(Path(download.path()).read_text()) == built.numbers
