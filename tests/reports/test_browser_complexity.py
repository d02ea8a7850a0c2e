"""The report's complexity-study section in a real browser (headless Chromium, 1400 and 390 px):
its words and numbers are those of report.json's ``complexity_study`` (themselves recomputed here
from the study folder), its figure renders legibly, and a phone never scrolls the page sideways."""

from __future__ import annotations

import json

import pytest
from browser_checks import FIGURE_TEXT, MIN_TEXT_PX, OVERFLOW
from test_browser import _open

from reports import build_report
from reports import complexity as cx
from reports.render import _number

pytestmark = pytest.mark.browser

#: A complexity study small enough for a test (13 generated terrains, m = 6 and 9, two short
#: runs of the learner beside the exact optimum: about 50 runs), with every kind of set.
STUDY = """
[study]
name = "complexity-browser"
actions = [6, 9]
runs = 2
cycles = 40
evaluators = ["qlearning", "optimal"]
seed = 0

[[study.generated]]
name = "flat"
count = 1
seed = 1200

[[study.generated]]
name = "small"
count = 4
seed = 1201
small_left = [0, 8]
small_right = [0, 8]

[[study.generated]]
name = "large"
count = 4
seed = 1202
large_left = [1, 3]
large_right = [1, 3]

[[study.generated]]
name = "mixed"
count = 4
seed = 1204
small_left = [0, 5]
large_left = [0, 2]
small_right = [0, 5]
large_right = [0, 2]
"""

# The section's text, table by table: each row's cells as the reader sees them.
TABLE = """id => [...document.querySelectorAll('#' + id + ' tr')].slice(1)
  .map(r => [...r.cells].map(c => c.innerText.replace(/\\s+/g, ' ').trim()))"""
# Every table of the section: how wide it is, and whether its box scrolls it.
TABLE_BOXES = """() => [...document.querySelectorAll('#complexity-study table')].map(t => {
  const box = t.closest('.table-scroll');
  return {id: t.id, width: t.scrollWidth, boxed: !!box,
          box: box ? box.clientWidth : null,
          scrolls: box ? getComputedStyle(box).overflowX : null,
          inner: window.innerWidth};
})"""


@pytest.fixture(scope="module")
def complexity_report(tmp_path_factory: pytest.TempPathFactory):
    from planner.study import load_study, run_study
    from planner.study.executors import LocalExecutor

    folder = tmp_path_factory.mktemp("complexity-browser")
    study_file = folder / "study.toml"
    study_file.write_text(STUDY, encoding="utf-8")
    out = folder / "out"
    with LocalExecutor(workers=2) as pool:
        run_study(load_study(study_file), out, executor=pool)
    return build_report(out, folder / "report" / "report.html"), out


def test_report_json_is_the_answer_recomputed_from_the_study(complexity_report) -> None:
    from reports.data import load_study_output

    report, out = complexity_report
    numbers = json.loads(report.json.read_text())["complexity_study"]
    assert numbers is not None and numbers["terrains"] == 13 and numbers["actions"] == [6, 9]
    again = cx.answer(load_study_output(out), "qlearning")
    assert json.loads(json.dumps(again)) == numbers


def _cell(value: float | None) -> str:
    return _number(value, 2)


def _p(value: float | None) -> str:
    """A p-value as the page prints it: three decimals, two significant digits below 0.001."""
    if value is None:
        return "–"
    return f"{value:.2g}" if value < 0.001 else f"{value:.3f}"


def _repeated(split: dict | None) -> str:
    """The held-out R² over repeated splits as the model table shows it: median [interval]."""
    if split is None:
        return "–"
    return f"{_cell(split['r2'])} [{_cell(split['low'])}, {_cell(split['high'])}]"


@pytest.mark.parametrize("width", [1400, 390])
def test_complexity_section_reads_in_chromium(browser, complexity_report, width: int) -> None:
    report, _ = complexity_report
    numbers = json.loads(report.json.read_text())
    cxs = numbers["complexity_study"]
    page, problems, requests = _open(browser, report, width)
    try:
        section = page.locator("#complexity-study")
        assert section.count() == 1
        assert page.locator('nav a[href="#complexity-study"]').count() == 1  # linked from the top
        section.scroll_into_view_if_needed()
        assert section.is_visible()
        text = section.inner_text()
        assert "What predicts difficulty" in text
        actions = ", ".join(map(str, cxs["actions"]))
        assert f"{cxs['terrains']} terrains × m = {actions}" in text
        assert f"the learner is {cxs['learner']}" in text
        assert f"{cxs['method']['resamples']} bootstrap resamples" in text
        assert f"fitted on {len(cxs['models']['train'])} terrains" in text
        assert f"scored on the other {len(cxs['models']['test'])}" in text

        # the paper's expectations: statement, verdict and reason, as report.json has them
        verdicts = page.evaluate(TABLE, "complexity-verdict-table")
        assert verdicts == [
            [" ".join(v["statement"].split()), v["verdict"], " ".join(v["reason"].split())]
            for v in cxs["verdicts"]
        ]
        assert {v["verdict"] for v in cxs["verdicts"]} <= {"holds", "does not hold", "cannot tell"}
        badges = section.locator("#complexity-verdict-table .verdict")
        assert badges.count() == len(cxs["verdicts"]) == 3  # distance, available actions, pairs
        for i in range(badges.count()):
            assert badges.nth(i).is_visible()

        # which measure predicts which outcome, in words
        items = section.locator("ul li").all_inner_texts()
        assert [" ".join(t.split()) for t in items] == cxs["summary"]

        # held-out scores per outcome, pooled and per m
        models = page.evaluate(TABLE, "complexity-model-table")
        repeated = {h["outcome"]: h for h in cxs["heldout_r2"]}
        assert models == [
            [
                m["outcome"],
                _cell(m["r2_m_only"]),
                _cell(m["r2"]),
                _cell(m["rho"]),
                *(_cell(m["rho_by_m"].get(str(a))) for a in cxs["actions"]),
                f"{m['single'][0]['measure']} ({_cell(m['single'][0]['r2'])})",
                str(m["test_rows"]),
                _repeated(repeated.get(m["outcome"])),
            ]
            for m in cxs["models"]["models"]
        ]
        assert len(models) >= 3  # the deficit, the gaps, the cycles: every outcome with data

        # every rank correlation per m with its interval, in the folded table once opened
        section.locator("details summary").first.click()
        table = page.locator("#complexity-correlation-table")
        assert table.is_visible()
        correlations = page.evaluate(TABLE, "complexity-correlation-table")
        expected = []
        for row in cxs["correlations"]:
            cells = []
            for m in cxs["actions"]:
                c = row["cells"].get(str(m))
                defined = c is not None and c["rho"] is not None
                cells.append(
                    f"{_cell(c['rho'])} [{_cell(c['low'])}, {_cell(c['high'])}]"
                    f" padj {_p(c['p_adjusted'])}"
                    if defined
                    else "undefined"
                )
            expected.append([row["outcome"], row["measure"], *cells])
        assert correlations == expected
        n_measures, n_outcomes = len(cxs["measures"]), len(cxs["outcomes"])
        assert len(correlations) == n_measures * n_outcomes
        assert sum(cell != "undefined" for row in correlations for cell in row[2:]) > 0

        definitions = page.evaluate(TABLE, "complexity-definition-table")
        assert [r[0] for r in definitions] == [
            x["name"] for x in (*cxs["outcomes"], *cxs["measures"])
        ]
        assert f"{cxs['censored_cells']} terrain × m cells" in section.inner_text()

        # the figure: one panel per outcome with a best measure, legible, with its data
        figure = section.locator('figure.fig[data-figure="complexity-study"]')
        assert figure.count() == 1
        svg = figure.locator("svg").first
        svg.scroll_into_view_if_needed()
        assert svg.is_visible()
        box = svg.bounding_box()
        assert box is not None and box["width"] > 250 and box["height"] > 150, box
        assert figure.locator("svg path").count() > 10
        texts = [t for t in page.evaluate(FIGURE_TEXT) if t["figure"] == "complexity-study"]
        labels = {t["text"] for t in texts}
        assert {f"m = {m}" for m in cxs["actions"]} <= labels
        for outcome, measure in cxs["best_measure"].items():
            assert measure in labels and any(t.startswith(f"{outcome} [") for t in labels)
        small = [t for t in texts if t["px"] < MIN_TEXT_PX[width] - 0.05]
        assert not small, f"figure text under {MIN_TEXT_PX[width]} px: {small[:5]}"

        # a phone: the page never scrolls sideways
        overflow = page.evaluate(OVERFLOW)
        assert overflow["scroll"] <= overflow["inner"], f"the page scrolls sideways: {overflow}"
        boxes = page.evaluate(TABLE_BOXES)
        assert len(boxes) == 4
        for table_box in boxes:
            assert table_box["boxed"] and table_box["scrolls"] == "auto", table_box
            assert table_box["box"] <= table_box["inner"], table_box
        # on a phone each row is a card, as the claims (issue 21): no table is wider than
        # its box at either width (tests/reports/test_browser_layout.py measures the words)
        assert all(b["width"] <= b["box"] + 1 for b in boxes), boxes
    finally:
        page.close()
    assert problems == []
    assert requests and all(url.startswith("file://") for url in requests), requests
