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


# The issue-19 sections (sensitivity, the complexity study, the held-out reproduction, Table 4 as
# the paper counts it) on a phone: their tables become cards as the claims do, never a box that
# scrolls; on a desktop they fit the page. Each measured on a small study that has the section.

#: The tables of each issue-19 section, by the study whose report has them.
ISSUE19_TABLES = {
    "sensitivity": (
        "sensitivity-table",
        "sensitivity-heldout-table",
        "sensitivity-settings-table",
        "table4-paper-table",
    ),
    "complexity": (
        "complexity-verdict-table",
        "complexity-model-table",
        "complexity-correlation-table",
        "complexity-definition-table",
    ),
    "reproduction": ("reproduction-table", "table4-paper-table"),
}
ISSUE19_SECTIONS = ("sensitivity", "complexity-study", "reproduction", "table4")
#: Per table at the current width: whether its header rows show, and per body cell whether
#: the label the card prints before it (its ::before) is that cell's column header's text.
CARD_LABELS = r"""ids => ids.map(id => {
  const table = document.getElementById(id);
  if (!table) return {id, missing: true};
  const heads = [...table.querySelectorAll('tr.head')];
  const cells = [...table.querySelectorAll('tr:not(.head) td')];
  return {id, heads: heads.length,
          headShown: heads.some(h => getComputedStyle(h).display !== 'none'),
          cells: cells.length,
          unlabelled: cells.filter(c => !c.dataset.label).map(c => c.innerText.slice(0, 30)),
          before: cells.map(c => getComputedStyle(c, '::before').content)};
})"""


@pytest.fixture(scope="module", params=sorted(ISSUE19_TABLES))
def issue19_report(request, tmp_path_factory: pytest.TempPathFactory):
    from report_cases import run_study_folder
    from test_browser_complexity import STUDY as COMPLEXITY
    from test_browser_sensitivity import STUDY as SENSITIVITY
    from test_reproduction_page import HELD_OUT

    folder = tmp_path_factory.mktemp(f"issue19-{request.param}")
    if request.param == "complexity":
        out = run_study_folder(COMPLEXITY, folder, {})
    elif request.param == "sensitivity":
        names = [f"paper-{n}.geojson" for n in (1, 2, 3)]
        # two seed blocks: a calibration and a held-out one, so both tables are shown
        study = SENSITIVITY.replace("runs = 3\n", "runs = 4\nreplicates = 2\n")
        assert study != SENSITIVITY
        out = run_study_folder(
            study, folder, {n: data_path("terrains", n).read_bytes() for n in names}
        )
    else:
        names = ["paper-3-01.geojson", "paper-3-02.geojson", "paper-3-03.geojson"]
        terrains = {n: data_path("terrains", "reproduction", n).read_bytes() for n in names}
        terrains["paper-3.geojson"] = data_path("terrains", "paper-3.geojson").read_bytes()
        out = run_study_folder(HELD_OUT, folder, terrains)
    return request.param, build_report(out)


@pytest.mark.parametrize("width", [390, 1400])
def test_issue19_tables_are_cards_on_a_phone_and_fit_a_desktop(
    browser, issue19_report, width: int
) -> None:
    which, built = issue19_report
    ids = ISSUE19_TABLES[which]
    page, problems, requests = open_page(browser, built.html.as_uri(), width)
    try:
        # every <details> open: the correlations table is measured too
        page.evaluate("() => document.querySelectorAll('details').forEach(d => d.open = true)")
        layout = page.evaluate(LAYOUT)
        labels = page.evaluate(CARD_LABELS, list(ids))
        cues = {
            box["id"]: cue_pixels(page, box["index"]) for box in layout["boxes"] if box["id"] in ids
        }
    finally:
        page.close()
    assert problems == []  # console errors and warnings, page errors, dialogs
    assert all(u.startswith(("file://", "data:")) for u in requests)
    assert layout["scroll"] <= layout["vw"], "the page scrolls sideways"
    tables = {t["id"]: t for t in layout["tables"] if t["id"] in ids}
    assert set(tables) == set(ids), f"missing from the {which} report: {set(ids) - set(tables)}"
    for table in tables.values():
        assert table["cards"], table
        assert table["width"] <= table["box"] + 1, table  # never wider than its box
        assert table["right"] <= layout["vw"], table
    boxes = [b for b in layout["boxes"] if b["id"] in ids]
    assert len(boxes) == len(ids)
    for box in boxes:
        assert not box["overflows"], box  # nothing to scroll to: the cards fit
        assert cues[box["id"]] == 0, box  # so no "scroll →" either
    # in these sections no line of text is off-screen and no word is cut across lines
    assert [c for c in layout["cut"] if c["section"] in ISSUE19_SECTIONS] == []
    assert [o for o in layout["offscreen"] if o["section"] in ISSUE19_SECTIONS] == []
    for table in labels:
        assert not table.get("missing") and table["cells"] > 0, table
        assert table["heads"] >= 1 and table["unlabelled"] == [], table
        if width == 390:  # a card: no header row, each value after its column's name
            assert not table["headShown"], table
            assert all(b.endswith(': "') and len(b) > 4 for b in table["before"]), table
        else:  # a table: its header row, and no label before the values
            assert table["headShown"], table
            assert set(table["before"]) <= {"none", "normal"}, table
