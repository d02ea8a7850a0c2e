"""The report shows what is fitted and what is held out (issue 19 item 1): Table 3's cells the
bundled terrains were fitted to carry ``"fitted": true`` and a mark on the page, and a study of
held-out terrains (``paper-3-NN``) gets a section whose numbers are reports.reproduction's."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pandas as pd
import pytest
from report_cases import run_study_folder

from planner.study.results import read_results
from reports import build_report
from reports.data import load_reference
from reports.reproduction import reproduction
from terrainkit._data import data_path

HELD_OUT = """
[study]
name = "held out"
terrains = ["terrains/*.geojson"]
actions = [3, 6]
runs = 2
cycles = 60
evaluators = ["qlearning", "optimal"]
seed = 3
"""


@pytest.fixture(scope="module")
def held_out(tmp_path_factory: pytest.TempPathFactory):
    names = ["paper-3-01.geojson", "paper-3-02.geojson", "paper-3-03.geojson"]
    terrains = {n: data_path("terrains", "reproduction", n).read_bytes() for n in names}
    terrains["paper-3.geojson"] = data_path("terrains", "paper-3.geojson").read_bytes()
    out = run_study_folder(HELD_OUT, tmp_path_factory.mktemp("held-out"), terrains)
    return out, build_report(out)


def test_fitted_cells_are_marked_in_table3(real_out: Path, tmp_path: Path) -> None:
    report = build_report(real_out, tmp_path / "report.html")
    numbers = json.loads(report.json.read_text())
    fitted = load_reference()["fitted"]
    expected = {(t, int(m)) for t, m in fitted[["terrain", "m"]].itertuples(index=False)}
    marked = {
        (row["terrain"], int(m))
        for row in numbers["table3"]
        for m, cell in row["cells"].items()
        if cell["fitted"]
    }
    shown = {(row["terrain"], int(m)) for row in numbers["table3"] for m in row["cells"]}
    assert marked == expected & shown and marked  # paper-2, paper-3: fitted; paper-1: not
    assert not any(t == "paper-1" for t, _ in marked)
    page = report.html.read_text()
    assert page.count('title="the bundled terrain was fitted to this cell"') == len(marked)
    assert f"the {len(marked)} cells of the paper's rows that the bundled terrains" in page
    assert numbers["reproduction"] is None and 'id="reproduction"' not in page


def test_held_out_section_holds_the_reproductions_numbers(held_out) -> None:
    out, report = held_out
    numbers = json.loads(report.json.read_text())
    expected = reproduction(read_results(out), load_reference()["table3"])
    assert numbers["reproduction"] == json.loads(json.dumps(expected))
    cells = numbers["reproduction"]["cells"]
    assert [(c["terrain"], c["m"]) for c in cells] == [("paper-3", 3), ("paper-3", 6)]
    assert all(c["optimum"]["n"] == 3 and c["fitted"] is not None for c in cells)
    # the ensemble's optimum median, by hand from results.csv
    results = pd.read_csv(out / "results.csv")
    optima = results[
        (results["evaluator"] == "optimal") & results["terrain"].str.match(r"paper-3-")
    ]
    for cell in cells:
        values = optima[optima["m"] == cell["m"]]["distance"].sort_values().to_list()
        assert cell["optimum"]["median"] == values[1]  # the middle of three
    page = report.html.read_text()
    rows = re.findall(r'<tr data-terrain="paper-3" data-m="(\d+)">', page)
    assert rows == ["3", "6"]
    assert '<a href="#reproduction">Held out</a>' in page
