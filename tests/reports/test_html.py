"""The HTML page: self-contained, every section there, every string escaped, numbers beside it."""

from __future__ import annotations

import json
import re
from html.parser import HTMLParser
from pathlib import Path

import pandas as pd
import pytest
from report_cases import HOSTILE_ID, HOSTILE_NAME, HOSTILE_STUDY

from planner.study.tasks import run_filename
from reports import build_report
from reports.analysis import cycle_stats

SECTIONS = (
    "setup",
    "terrains",
    "table2",
    "table3",
    "table4",
    "fig4",
    "fig5",
    "complexity",
    "gaits",
    "claims",
)


class _Tags(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.tags: list[tuple[str, dict[str, str | None]]] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.tags.append((tag, dict(attrs)))


def _tags(html: str) -> list[tuple[str, dict[str, str | None]]]:
    parser = _Tags()
    parser.feed(html)
    return parser.tags


@pytest.fixture(scope="module")
def built(real_out: Path, tmp_path_factory) -> tuple[Path, str, dict]:
    target = tmp_path_factory.mktemp("page") / "page.html"
    report = build_report(real_out, target)
    assert report.json == target.with_suffix(".json")
    return target, target.read_text(encoding="utf-8"), json.loads(report.json.read_text())


def _embedded(html: str) -> object:
    """The report's data embedded in the page (the one script element: JSON, not code)."""
    opening = '<script type="application/json" id="report-data">'
    found = re.findall(re.escape(opening) + r"(.*?)</script>", html, re.S)
    assert len(found) == 1
    return json.loads(found[0])


def test_the_page_is_self_contained(built) -> None:
    _, html, numbers = built
    tags = _tags(html)
    names = {tag for tag, _ in tags}
    assert not names & {"link", "img", "iframe", "object", "embed"}
    scripts = [attrs for tag, attrs in tags if tag == "script"]
    assert scripts == [{"type": "application/json", "id": "report-data"}]  # data, never code
    assert _embedded(html) == numbers  # the page moved alone still carries its numbers
    for _, attrs in tags:
        for key in ("src", "href"):
            value = attrs.get(key) or ""
            assert not re.match(r"^(https?:)?//", value), value
    assert "@import" not in html and "url(http" not in html


def test_every_section_and_figure_is_there(built, real_out: Path) -> None:
    _, html, numbers = built
    ids = {attrs.get("id") for _, attrs in _tags(html)}
    assert set(SECTIONS) <= ids
    figures = re.findall(r'<figure class="fig" data-figure="(\w+)">', html)
    mine = ["terrain"] * 3 + ["walks"] * 3 + ["fig4", "fig5", "complexity"] + ["gait"] * 3
    assert sorted(f for f in figures if f in set(mine)) == sorted(mine)
    svg_ids = re.findall(r'<(?!svg)[^>]*\bid="([^"]+)"', html)
    assert len(svg_ids) == len(set(svg_ids)), "ids must be unique across the inline SVGs"
    assert numbers["study"]["evaluators"] == ["qlearning", "tripod", "optimal"]
    assert numbers["study"]["primary_evaluator"] == "qlearning"


def test_json_numbers_are_the_results(built, real_out: Path) -> None:
    _, _, numbers = built
    results = pd.read_csv(real_out / "results.csv")
    q = results[results.evaluator == "qlearning"]
    for row in numbers["table3"]:
        for m, cell in row["cells"].items():
            part = results[(results.terrain == row["terrain"]) & (results.m == int(m))]
            assert cell["max"]["qlearning"] == part[part.evaluator == "qlearning"].distance.max()
            assert cell["max"]["tripod"] == part[part.evaluator == "tripod"].distance.max()
            assert cell["optimum"] == part[part.evaluator == "optimal"].distance.iloc[0]
    for row in numbers["table4"]:
        values = q[(q.terrain == row["terrain"]) & (q.m == row["m"])].cycles_to_max
        assert row["ours"] == cycle_stats(values).to_dict()
    paper = {(r["terrain"]): r["cells"]["9"]["paper"] for r in numbers["table3"]}
    assert paper == {"paper-1": 96, "paper-2": 64, "paper-3": 66}  # read from data/reference
    assert len(numbers["claims"]) == 7


def test_hostile_strings_are_escaped(hostile_out: Path) -> None:
    report = build_report(hostile_out)
    html = report.html.read_text(encoding="utf-8")
    tags = _tags(html)
    assert [t for t, _ in tags if t in ("script", "img")] == ["script"]  # the data alone
    assert not [a for _, attrs in tags for a in attrs if a.startswith("on")]
    assert "&lt;script&gt;alert(&#34;study&#34;)&lt;/script&gt;" in html  # the study's name
    assert "&lt;img src=x onerror=alert(1)&gt;" in html  # the terrain's name, also inside SVGs
    title = re.search(r"<title>(.*?)</title>", html, re.S).group(1)
    assert "<" not in title
    numbers = json.loads(report.json.read_text())
    assert _embedded(html) == numbers
    assert numbers["study"]["name"] == HOSTILE_STUDY  # the data keep the raw strings
    assert numbers["study"]["terrains"][0]["name"] == HOSTILE_NAME
    geojson = json.loads((hostile_out / "terrains" / f"{HOSTILE_NAME}.geojson").read_text())
    assert HOSTILE_ID in [f.get("id") for f in geojson["features"]]


def test_cli_report_default_path_and_output_option(cli, real_out: Path, copy_out, tmp_path) -> None:
    folder = copy_out(real_out)
    result = cli("report", folder)
    assert result.exit_code == 0, result.stderr
    assert (folder / "report.html").is_file() and (folder / "report.json").is_file()
    result = cli("report", folder, "-o", tmp_path / "elsewhere" / "r.html")
    assert result.exit_code == 0
    assert (tmp_path / "elsewhere" / "r.json").is_file()


def test_cli_report_of_a_folder_without_results(cli, tmp_path: Path) -> None:
    result = cli("report", tmp_path)
    assert result.exit_code == 2
    assert result.stderr.startswith("terrainkit: error: ") and "no results.csv" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_degenerate_study_reports_undefined_tests(real_out: Path, copy_out) -> None:
    folder = copy_out(real_out)
    results = pd.read_csv(folder / "results.csv")
    learner = results.evaluator == "qlearning"
    results.loc[learner, "cycles_to_max"] = 17  # every run needed 17 cycles: JB is 0/0
    results.to_csv(folder / "results.csv", index=False)
    for run in (folder / "runs").glob("*__qlearning__*"):  # the run files say so too
        record = json.loads(run.read_text())
        record["result"]["cycles_to_max"] = 17
        run.write_text(json.dumps(record))
    report = build_report(folder)
    numbers = json.loads(report.json.read_text())
    assert {r["ours"]["jb_note"] for r in numbers["table4"]} == {
        "undefined: all 4 values are equal"
    }
    claim = next(c for c in numbers["claims"] if c["key"] == "cycles_not_normal")
    assert claim["verdict"] == "not testable"
    assert "undefined: all 4 values are equal" in report.html.read_text()


def test_a_study_without_learner_or_paper_terrains_still_reports(real_out: Path, copy_out) -> None:
    folder = copy_out(real_out)
    results = pd.read_csv(folder / "results.csv")
    results = results[results.evaluator != "qlearning"]
    results.loc[results.terrain == "paper-2", "terrain"] = "my-map"
    results.to_csv(folder / "results.csv", index=False)
    for run in (folder / "runs").glob("paper-2__*"):  # the run files name it too
        record = json.loads(run.read_text())
        record["key"] = record["key"].replace("paper-2/", "my-map/", 1)
        record["result"]["terrain"] = "my-map"
        (folder / "runs" / run_filename(record["key"])).write_text(json.dumps(record))
    (folder / "terrains" / "paper-2.geojson").rename(folder / "terrains" / "my-map.geojson")
    meta = json.loads((folder / "study.json").read_text())
    meta["config"]["evaluators"] = ["tripod", "optimal"]
    for terrain in meta["config"]["terrains"]:
        if terrain["name"] == "paper-2":
            terrain["name"] = "my-map"
    (folder / "study.json").write_text(json.dumps(meta))
    report = build_report(folder)
    numbers = json.loads(report.json.read_text())
    assert numbers["study"]["primary_evaluator"] == "tripod"
    assert numbers["table4"] == []
    verdicts = {c["key"]: c["verdict"] for c in numbers["claims"]}
    assert verdicts["median_cycles_grow"] == verdicts["cycles_not_normal"] == "not testable"
    mine = next(r for r in numbers["table3"] if r["terrain"] == "my-map")
    assert {c["paper"] for c in mine["cells"].values()} == {None}
    html = report.html.read_text()
    assert "tripod does not learn" in html
    assert html.count('data-figure="terrain"') == 3


def test_a_bare_results_table_still_reports(real_out: Path, copy_out) -> None:
    import shutil

    folder = copy_out(real_out)
    (folder / "study.json").unlink()
    shutil.rmtree(folder / "terrains")
    report = build_report(folder)
    numbers = json.loads(report.json.read_text())
    # without specs, learners are recognised by their cycles; kinds by the counts the runs met
    assert numbers["study"]["primary_evaluator"] == "qlearning"
    assert {t["name"]: t["kind"] for t in numbers["study"]["terrains"]} == {
        "paper-1": "flat",
        "paper-2": "small",
        "paper-3": "large",
    }
    html = report.html.read_text()
    assert "does not record its robot" in html and 'data-figure="terrain"' not in html


def test_embedded_data_cannot_close_its_script(real_out: Path) -> None:
    from reports.build import compute_numbers, render_html
    from reports.data import load_study_output

    data = load_study_output(real_out)
    numbers = compute_numbers(data)
    hostile = "</script><script>alert(1)</script><!-- & </SCRIPT >"
    numbers["study"]["name"] = hostile
    numbers["study"]["terrains"][0]["name"] = hostile
    html = render_html(data, numbers)
    tags = _tags(html)
    assert [t for t, _ in tags if t == "script"] == ["script"]
    assert "alert(1)</script>" not in html.split('id="report-data">', 1)[1].split("</script>")[0]
    assert "<!--" not in html
    assert _embedded(html) == json.loads(json.dumps(numbers))


def test_robot_table_has_the_papers_symbols_and_units(built) -> None:
    _, html, _ = built
    table = re.search(r'<table id="robot-table">(.*?)</table>', html, re.S).group(1)
    rows = {
        re.sub(r"<[^>]+>", "", r[0]): [re.sub(r"<[^>]+>", "", c) for c in r[1:]]
        for r in (re.findall(r"<td[^>]*>(.*?)</td>", row) for row in table.split("</tr>"))
        if r
    }
    assert rows["max_step"][:3] == ["dkSmax", "12.0", "mm"]
    assert rows["max_crossing"][:3] == ["lmax", "24.0", "mm"]
    assert rows["centers"][1:3] == ["40.0, 0.0, -40.0", "mm"]
    assert "<sub>kSmax</sub>" in table


def test_actions_wrap_between_actions_only(built) -> None:
    _, html, numbers = built
    cells = re.findall(r'<td class="actions"[^>]*><code>(.*?)</code></td>', html)
    expected = [g["actions"] for e in numbers["gaits"] for g in e["gaits"]]
    assert len(cells) == len(expected)
    for cell, actions in zip(cells, expected, strict=True):
        assert re.findall(r'<span class="act">([^<]*)</span>', cell) == actions.split(",")
        between = re.sub(r'<span class="act">[^<]*</span>', "|", cell)
        assert between == "|, " * actions.count(",") + "|"  # breaks only at the ", "


def test_figure_terrains_are_bounded_and_span_the_kinds() -> None:
    from reports.build import figure_terrains

    kinds = {f"s{i}": "small" for i in range(5)} | {"f1": "flat", "l1": "large", "l2": "large"}
    names = ["s0", "s1", "s2", "s3", "s4", "f1", "l1", "l2"]
    assert figure_terrains(names, kinds, limit=8) == names  # all when there are no more
    # one of each kind in turn, shown in the study's order
    assert figure_terrains(names, kinds, limit=3) == ["s0", "f1", "l1"]
    assert figure_terrains(names, kinds, limit=5) == ["s0", "s1", "f1", "l1", "l2"]
    # the paper's terrains first
    assert figure_terrains(names, kinds, paper=["s4", "l2"], limit=3) == ["s4", "f1", "l2"]


def test_a_large_study_draws_figures_for_the_chosen_terrains_only(
    real_out: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """With the limit below the study's three terrains, maps, walks, Fig. 5's panels and gaits
    are drawn for the chosen ones only, every section says so, and the tables keep them all."""
    from reports import build
    from reports.data import load_study_output

    monkeypatch.setattr(build, "FIGURE_TERRAINS", 2)
    data = load_study_output(real_out)
    numbers = build.compute_numbers(data)
    # the paper's terrains first: all three are the paper's, so the first two in the study's order
    assert numbers["figures"]["terrains"] == ["paper-1", "paper-2"]
    assert numbers["figures"]["not_drawn"] == ["paper-3"] and numbers["figures"]["limit"] == 2
    html = build.render_html(data, numbers)
    figures = re.findall(r'<figure class="fig" data-figure="(\w+)">', html)
    for kind in ("terrain", "walks", "gait"):
        assert figures.count(kind) == 2, (kind, figures)
    assert html.count("(C) paper-3") == 0 and "(B) paper-2" in html  # Fig. 5's panels
    assert html.count('class="muted figures-note"') == 5
    assert "Figures for 2 of 3 terrains: paper-1, paper-2" in html
    assert len(numbers["table3"]) == 3 and {g["terrain"] for g in numbers["gaits"]} == {
        "paper-1",
        "paper-2",
        "paper-3",
    }
    assert 'id="gait-table"' in html and re.search(r'<td class="l"[^>]*>paper-3</td>', html)
