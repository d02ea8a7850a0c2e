"""The sensitivity section in a real browser: headless Chromium through playwright, at a desktop
(1400 px) and a phone (390 px) width, on a small study of two qlearning variants.

The section "How the conclusions depend on the model's reading" shows one row per variant with
the numbers of ``report.json`` (Table 3's error, runs at the exact optimum, Table 4's ratio, the
claims holding), names the closest variant, and does not make the page scroll sideways on a
phone (its wide table scrolls in its own box). No console message or page error.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from browser_checks import OVERFLOW

from reports import build_report
from terrainkit._data import data_path

pytestmark = pytest.mark.browser

#: Two readings of the paper's model, as data/studies/sensitivity.toml names them, on the paper's
#: terrains; few runs and cycles, so that it runs in seconds.
STUDY = """
[study]
name = "sensitivity, small"
terrains = ["terrains/paper-*.geojson"]
actions = [3, 6]
runs = 3
cycles = 200
seed = 3
evaluators = ["q-m-state-b90", "q-mm-cycle-b99", "optimal"]

[evaluators.q-m-state-b90]
evaluator = "qlearning"
reward_unit = "m"
temperature_schedule = "state"
beta = 0.9

[evaluators.q-mm-cycle-b99]
evaluator = "qlearning"
reward_unit = "mm"
temperature_schedule = "cycle"
beta = 0.99
"""

#: Per row of the sensitivity table: the variant and the text of its four number cells.
ROWS = """() => [...document.querySelectorAll('#sensitivity-table tr[data-variant]')].map(r => ({
  variant: r.dataset.variant,
  closest: r.classList.contains('closest'),
  table3: r.querySelector('.table3-error').innerText,
  optimum: r.querySelector('.at-optimum').innerText,
  table4: r.querySelector('.table4-ratio').innerText,
  holding: r.querySelector('.holding').innerText,
}))"""
#: The table's own box: what it shows, how wide its content is and whether it scrolls.
TABLE_BOX = """() => {
  const box = document.querySelector('#sensitivity-table').closest('.table-scroll');
  return {client: box.clientWidth, scroll: box.scrollWidth,
          overflow: getComputedStyle(box).overflowX};
}"""


@pytest.fixture(scope="module")
def sensitivity_report(tmp_path_factory: pytest.TempPathFactory):
    from planner.study import load_study, run_study
    from planner.study.executors import LocalExecutor

    folder = tmp_path_factory.mktemp("sensitivity")
    (folder / "terrains").mkdir()
    for n in (1, 2, 3):
        source = data_path("terrains", f"paper-{n}.geojson")
        (folder / "terrains" / source.name).write_bytes(source.read_bytes())
    study_file = folder / "study.toml"
    study_file.write_text(STUDY, encoding="utf-8")
    with LocalExecutor(workers=2) as pool:
        run_study(load_study(study_file), folder / "out", executor=pool)
    return build_report(folder / "out", folder / "report" / "report.html")


def _number(text: str) -> float | None:
    """The number a cell starts with (``12.5 (6 cells)``), None for the en dash."""
    first = text.split()[0]
    return None if first == "–" else float(first)


@pytest.mark.parametrize("width", [1400, 390])
def test_sensitivity_section_reads_in_chromium(browser, sensitivity_report, width: int) -> None:
    numbers = json.loads(Path(sensitivity_report.json).read_text())
    sv = numbers["sensitivity"]
    assert [v["variant"] for v in sv["variants"]] == ["q-m-state-b90", "q-mm-cycle-b99"]
    problems: list[str] = []
    page = browser.new_page(viewport={"width": width, "height": 900})
    page.on("console", lambda m: problems.append(f"console {m.type}: {m.text}"))
    page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
    try:
        page.goto(sensitivity_report.html.as_uri(), wait_until="load")
        heading = page.locator("#sensitivity h2")
        assert heading.inner_text() == "How the conclusions depend on the model's reading"
        heading.scroll_into_view_if_needed()
        assert heading.is_visible()

        rows = page.evaluate(ROWS)
        assert [r["variant"] for r in rows] == [v["variant"] for v in sv["variants"]]
        for row, v in zip(rows, sv["variants"], strict=True):
            assert _number(row["table3"]) == v["table3_error"]
            assert f"({v['table3_cells']} cells)" in row["table3"]
            assert row["optimum"] == f"{v['at_optimum']['reached']}/{v['at_optimum']['runs']}"
            ratio = _number(row["table4"])
            if v["table4_ratio"] is None:
                assert ratio is None
            else:
                assert ratio == pytest.approx(v["table4_ratio"], abs=0.005)
            assert row["holding"] == f"{v['holding']}/{v['testable']}"
            assert row["closest"] == (v["variant"] == sv["closest"])

        assert sv["closest"] in {"q-m-state-b90", "q-mm-cycle-b99"}
        closest = page.locator("#sensitivity-closest .variant")
        assert closest.inner_text() == sv["closest"]
        assert closest.is_visible()

        overflow = page.evaluate(OVERFLOW)
        assert overflow["scroll"] <= overflow["inner"], f"the page scrolls sideways: {overflow}"
        box = page.evaluate(TABLE_BOX)
        assert box["client"] <= width
        # on a phone each variant is a card, as the claims (issue 21): nothing to scroll to,
        # at 1400 px the table fits (tests/reports/test_browser_layout.py measures the words)
        assert box["scroll"] <= box["client"] + 1, box
    finally:
        page.close()
    assert problems == []
