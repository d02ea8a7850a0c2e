"""The report of a user's own study: its results on its own terrains first, the paper after.

A real small study on the hand-drawn strip (tests/data/strip.geojson; not one of the paper's
terrains) with tripod, a few-cycle qlearning and the exact optimum at m = 6 and 9, where they
differ; every number of the summary is checked against results.csv read independently with
pandas, and the page's order, rows and dashes against its HTML.
"""

from __future__ import annotations

import json
import re
from html.parser import HTMLParser
from pathlib import Path

import pandas as pd
import pytest
from markupsafe import escape

from reports import build_report
from reports.summary import study_summary
from terrainkit._data import data_path

STRIP = Path(__file__).resolve().parents[1] / "data" / "strip.geojson"

STRIP_STUDY = """
[study]
name = "my strip"
terrains = ["strip.geojson"]
actions = [6, 9]
runs = 4
cycles = 200
evaluators = ["qlearning", "tripod", "optimal"]
seed = 3
"""

#: The strip with one of the paper's terrains: the summary is about the strip alone.
MIXED_STUDY = """
[study]
name = "strip and paper-3"
terrains = ["strip.geojson", "paper-3.geojson"]
actions = [6, 9]
runs = 2
cycles = 100
evaluators = ["qlearning", "tripod", "optimal"]
seed = 3
"""

#: At m = 15 tripod and qlearning get stuck on the strip (an 11 mm small rock beside a 15 mm
#: large one): stuck runs are results once results.csv records stopped_at.
STUCK_STUDY = """
[study]
name = "stuck strip"
terrains = ["strip.geojson"]
actions = [9, 15]
runs = 2
cycles = 100
evaluators = ["qlearning", "tripod", "optimal"]
seed = 3
"""

#: A "–" that stands for a missing value: not a range's dash ("1–3", "Jarque–Bera").
PLACEHOLDER = re.compile(r"(?<![0-9A-Za-z.])–(?![0-9A-Za-z.])")


def _study(folder: Path, text: str, files: dict[str, Path]) -> Path:
    from planner.study import load_study, run_study
    from planner.study.executors import LocalExecutor

    folder.mkdir(parents=True, exist_ok=True)
    for name, source in files.items():
        (folder / name).write_bytes(source.read_bytes())
    (folder / "study.toml").write_text(text, encoding="utf-8")
    out = folder / "out"
    with LocalExecutor(workers=2) as pool:
        run_study(load_study(folder / "study.toml"), out, executor=pool)
    return out


@pytest.fixture(scope="module")
def strip_report(tmp_path_factory: pytest.TempPathFactory):
    out = _study(tmp_path_factory.mktemp("strip"), STRIP_STUDY, {"strip.geojson": STRIP})
    report = build_report(out)
    return out, report.html.read_text(encoding="utf-8"), json.loads(report.json.read_text())


@pytest.fixture(scope="module")
def mixed_report(tmp_path_factory: pytest.TempPathFactory):
    files = {"strip.geojson": STRIP, "paper-3.geojson": data_path("terrains", "paper-3.geojson")}
    out = _study(tmp_path_factory.mktemp("mixed"), MIXED_STUDY, files)
    report = build_report(out)
    return out, report.html.read_text(encoding="utf-8"), json.loads(report.json.read_text())


@pytest.fixture(scope="module")
def bare_report(strip_report, tmp_path_factory: pytest.TempPathFactory):
    """The strip study's results.csv alone: no study.json, no classified terrains."""
    import shutil

    folder = tmp_path_factory.mktemp("bare") / "out"
    shutil.copytree(strip_report[0], folder)
    (folder / "study.json").unlink()
    shutil.rmtree(folder / "terrains")
    report = build_report(folder)
    return folder, report.html.read_text(encoding="utf-8"), json.loads(report.json.read_text())


class _Page(HTMLParser):
    """The page's sections in order, and every text with the table (by id) it is in."""

    def __init__(self) -> None:
        super().__init__()
        self.sections: list[str] = []
        self.texts: list[tuple[str | None, str]] = []  # (enclosing table id, text)
        self.dash_notes: dict[str, str] = {}
        self.badges_before_summary = 0
        self._tables: list[str | None] = []
        self._note: str | None = None
        self._skip = 0

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = dict(attrs)
        if tag in ("script", "style"):
            self._skip += 1
        if tag == "section":
            self.sections.append(a.get("id") or "")
        if tag == "table":
            self._tables.append(a.get("id"))
        classes = (a.get("class") or "").split()
        if tag == "span" and "verdict" in classes and "summary" not in self.sections:
            self.badges_before_summary += 1
        if tag == "p" and "dash-note" in classes:
            self._note = a.get("data-for") or ""
            self.dash_notes[self._note] = ""

    def handle_endtag(self, tag: str) -> None:
        if tag in ("script", "style"):
            self._skip -= 1
        if tag == "table":
            self._tables.pop()
        if tag == "p":
            self._note = None

    def handle_data(self, data: str) -> None:
        if self._skip:
            return
        if self._note is not None:
            self.dash_notes[self._note] += data
        self.texts.append((self._tables[-1] if self._tables else None, data))


def _page(html: str) -> _Page:
    page = _Page()
    page.feed(html)
    return page


def _rows(html: str, table_id: str) -> list[list[str]]:
    """The text of every cell of one table, row by row (tags stripped)."""
    table = re.search(rf'<table[^>]*id="{table_id}"[^>]*>(.*?)</table>', html, re.S)
    assert table is not None, table_id
    rows = re.findall(r"<tr\b[^>]*>(.*?)</tr>", table[1], re.S)
    return [
        [
            re.sub(r"<[^>]+>", "", c).strip()
            for c in re.findall(r"<t[dh]\b[^>]*>(.*?)</t[dh]>", r, re.S)
        ]
        for r in rows
    ]


def _expected(results: pd.DataFrame) -> dict[tuple[str, int, str], dict]:
    """The summary's numbers computed from results.csv with pandas, per (terrain, m, evaluator)."""
    expected = {}
    for (terrain, m, evaluator), part in results.groupby(["terrain", "m", "evaluator"]):
        at = int((part["distance"] >= part["optimal_distance"]).sum())
        stuck = int(part["stopped_at"].notna().sum()) if "stopped_at" in part else 0
        expected[terrain, int(m), evaluator] = {
            "runs": len(part),
            "best": float(part["distance"].max()),
            "median": float(part["distance"].median()),
            "runs_at_optimum": at,
            "share_at_optimum": at / len(part),
            "stuck": stuck,
        }
    return expected


def test_the_page_opens_with_the_summary_of_the_users_terrains(strip_report) -> None:
    _, html, numbers = strip_report
    page = _page(html)
    assert page.sections[0] == "summary"
    assert page.sections[1] == "claims"  # the paper's claims follow, in their own section
    assert page.badges_before_summary == 0  # no headline badge of the paper's claims
    assert 'id="claims-summary"' not in html
    assert numbers["summary"]["terrains"] == ["strip"]
    assert numbers["summary"]["paper_terrains"] == []
    assert numbers["summary"]["reference"] == "optimal"
    # "not testable" is a muted list in the claims section, not a badge
    untested = [c for c in numbers["claims"] if c["verdict"] == "not testable"]
    assert untested, "the strip has no flat terrain: claims 1-2 cannot be tested"
    quiet = re.search(r'<div class="muted" id="claims-untested">(.*?)</div>', html, re.S)
    assert quiet is not None
    for claim in untested:
        assert claim["statement"] in quiet[1]
    assert 'class="verdict not-testable"' not in html


def test_summary_numbers_are_those_of_results_csv(strip_report) -> None:
    out, html, numbers = strip_report
    results = pd.read_csv(out / "results.csv")
    expected = _expected(results)
    cells = numbers["summary"]["cells"]
    assert [(c["terrain"], c["m"]) for c in cells] == [("strip", 6), ("strip", 9)]
    seen = set()
    for cell in cells:
        part = results[(results.terrain == cell["terrain"]) & (results.m == cell["m"])]
        optimal = part[part.evaluator == "optimal"]
        assert cell["optimum"] == float(optimal["distance"].iloc[0])
        for entry in cell["evaluators"]:
            key = (cell["terrain"], cell["m"], entry["evaluator"])
            mine = {k: entry[k] for k in expected[key]}
            assert mine == pytest.approx(expected[key]), key
            seen.add(key)
    assert seen == set(expected)
    # the page's table shows the same numbers (compared evaluators; the optimum is the reference)
    rows = [r for r in _rows(html, "summary-table")[1:]]
    shown = {}
    for row in rows:
        if len(row) == 9:  # the first row of a cell carries terrain, m and the optimum
            terrain, m, optimum = row[0], int(row[1]), float(row[2])
            row = row[3:]
        evaluator, runs, best, median, share, stuck = row
        e = expected[terrain, m, evaluator]
        assert optimum == expected[terrain, m, "optimal"]["best"]
        assert (int(runs), float(best), float(median), int(stuck)) == (
            e["runs"],
            e["best"],
            e["median"],
            e["stuck"],
        )
        assert share.startswith(f"{e['runs_at_optimum']}/{e['runs']} ")
        assert f"({round(100 * e['share_at_optimum'])} %)" in share
        shown[terrain, m, evaluator] = True
    assert set(shown) == {k for k in expected if k[2] != "optimal"}


def test_summary_sentences_say_who_walked_farthest_and_by_how_much(strip_report) -> None:
    out, html, numbers = strip_report
    results = pd.read_csv(out / "results.csv")
    findings = numbers["summary"]["findings"]
    assert len(findings) == 2
    for m, sentence in zip((6, 9), findings, strict=True):
        part = results[(results.m == m) & (results.evaluator != "optimal")]
        best = part.groupby("evaluator")["distance"].max().sort_values(ascending=False)
        optimum = results[(results.m == m) & (results.evaluator == "optimal")].distance.iloc[0]
        assert sentence.startswith(f"On strip at m = {m}, ")
        if best.iloc[0] > best.iloc[1]:
            assert f"{best.index[0]} walked farthest: {best.iloc[0]:g} mm" in sentence
            gap = best.iloc[0] - best.iloc[1]
            assert f"{gap:g} mm more than {best.index[1]} ({best.iloc[1]:g} mm" in sentence
        else:
            assert f"walked equally far: {best.iloc[0]:g} mm" in sentence
        if best.iloc[0] < optimum:
            short = optimum - best.iloc[0]
            assert f"{short:g} mm short of the exact optimum ({optimum:g} mm)" in sentence
        else:
            assert "the exact optimum" in sentence
        assert sentence in html  # the page says it (no markup in these sentences)


def test_no_row_or_column_of_the_paper_for_the_users_terrains(strip_report) -> None:
    _, html, _ = strip_report
    table3 = _rows(html, "table3-table")
    assert not any("paper" in cell for row in table3 for cell in row)
    table4 = _rows(html, "table4-table")
    assert not any(cell == "paper" for row in table4 for cell in row)
    assert len(table4[1]) == 5 + 3 + 2 + 7  # this study's, Jarque–Bera, small-sample, optimum
    assert "paper (Table 3)" not in html  # Fig. 4 draws no paper curve
    assert "red crosses: the paper" not in html


def test_mixed_study_summarises_the_users_terrain_and_keeps_the_papers(mixed_report) -> None:
    out, html, numbers = mixed_report
    summary = numbers["summary"]
    assert summary["terrains"] == ["strip"] and summary["paper_terrains"] == ["paper-3"]
    assert {c["terrain"] for c in summary["cells"]} == {"strip"}
    assert _page(html).sections[0] == "summary"
    results = pd.read_csv(out / "results.csv")
    expected = _expected(results[results.terrain == "strip"])
    for cell in summary["cells"]:
        for entry in cell["evaluators"]:
            key = (cell["terrain"], cell["m"], entry["evaluator"])
            assert {k: entry[k] for k in expected[key]} == pytest.approx(expected[key])
    # Table 3: the paper's row for paper-3 only
    labels = [row for row in _rows(html, "table3-table")[1:]]
    paper_rows = [row for row in labels if "paper" in row]
    assert len(paper_rows) == 1
    paper = next(r for r in numbers["table3"] if r["terrain"] == "paper-3")["cells"]
    # each of paper-3's cells carries the "fit" mark: the bundled terrain was fitted to it
    assert paper_rows[0][1:] == [f"{paper[str(m)]['paper']}fit" for m in (6, 9)]
    # Table 4: the paper's columns, filled for paper-3, said to be absent for the strip
    for row in _rows(html, "table4-table")[2:]:
        if row[0] == "strip":
            assert "not one of the paper's terrains" in row
        else:
            assert "not one of the paper's terrains" not in row


@pytest.mark.parametrize("which", ["strip_report", "mixed_report", "bare_report"])
def test_every_dash_on_the_page_is_explained(which: str, request) -> None:
    _, html, numbers = request.getfixturevalue(which)
    assert numbers["summary"]["terrains"] == ["strip"]
    page = _page(html)
    dashes = [(table, text) for table, text in page.texts if PLACEHOLDER.search(text)]
    outside = [text for table, text in dashes if table is None and not text.startswith("–:")]
    assert not outside, f"a placeholder dash outside any table: {outside[:3]}"
    for table in {t for t, _ in dashes if t is not None}:
        note = page.dash_notes.get(table)
        assert note is not None, f"table {table} shows – without saying what it means"
        assert note.startswith("–: ") and len(note) > 20, note
    assert "version-table" in {t for t, _ in dashes}  # the versions table does show dashes here


def test_summary_of_stuck_and_no_optimum_on_constructed_results() -> None:
    """Hand-computed: two qlearning runs, one stuck; tripod stuck; the optimum walks."""
    results = pd.DataFrame(
        {
            "terrain": ["mine"] * 4,
            "evaluator": ["qlearning", "qlearning", "tripod", "optimal"],
            "m": [15] * 4,
            "distance": [94.0, 110.0, 94.0, 120.0],
            "optimal_distance": [120.0] * 4,
            "actions": ["A," * 12 + "A", "A," * 14 + "A", "A," * 12 + "A", "A," * 14 + "A"],
            "stopped_at": pd.array([13, pd.NA, 13, pd.NA], dtype="Int64"),
            "stop_reason": ["blocked at u = 94 mm", None, "blocked at u = 94 mm", None],
        }
    )
    summary = study_summary(results, ["mine"], ["qlearning", "tripod", "optimal"], ["paper-1"])
    (cell,) = summary["cells"]
    q, t, o = cell["evaluators"]
    assert (q["runs"], q["best"], q["median"], q["stuck"]) == (2, 110.0, 102.0, 1)
    assert (q["runs_at_optimum"], t["stuck"], o["stuck"]) == (0, 1, 0)
    assert q["stops"] == [
        {
            "reason": "blocked at u = 94 mm",
            "runs": 1,
            "stopped_at": [13],
            "actions_done": [13],
            "distance": [94.0],
        }
    ]
    assert summary["stuck_runs"] == 2
    assert summary["stops"] == [
        "On mine at m = 15, 1 of 2 qlearning runs and tripod stopped after 13 of 15 actions, "
        "at 94 mm: blocked at u = 94 mm."
    ]
    # without the optimum: no reference, no share, one sentence saying so
    alone = results[results.evaluator != "optimal"].assign(optimal_distance=float("nan"))
    summary = study_summary(alone, ["mine"], ["qlearning", "tripod"], [])
    assert summary["reference"] is None
    assert all("share_at_optimum" not in e for c in summary["cells"] for e in c["evaluators"])
    assert any("no exact optimum" in note for note in summary["notes"])
    # an older folder: no stopped_at column, no stuck runs recorded
    older = results.drop(columns=["stopped_at", "stop_reason"])
    summary = study_summary(older, ["mine"], ["qlearning", "tripod", "optimal"], [])
    assert summary["stuck_runs"] == 0 and summary["stops"] == []
    assert any("no stuck runs recorded" in note for note in summary["notes"])
    # every terrain the paper's: no summary (the paper's page is unchanged)
    assert study_summary(results, ["mine"], ["qlearning"], ["mine"]) is None


def test_a_study_without_the_optimum_says_so_and_leaves_out_the_share(
    strip_report, tmp_path: Path
) -> None:
    import shutil

    out, _, _ = strip_report
    folder = tmp_path / "out"
    shutil.copytree(out, folder)
    results = pd.read_csv(folder / "results.csv")
    results = results[results.evaluator != "optimal"].assign(optimal_distance="")
    results.to_csv(folder / "results.csv", index=False)
    meta = json.loads((folder / "study.json").read_text())
    meta["config"]["evaluators"] = ["qlearning", "tripod"]
    (folder / "study.json").write_text(json.dumps(meta))
    for run in (folder / "runs").glob("*__optimal__*"):
        run.unlink()
    report = build_report(folder)
    numbers = json.loads(report.json.read_text())
    html = report.html.read_text()
    summary = numbers["summary"]
    assert summary["reference"] is None
    assert all("share_at_optimum" not in e for c in summary["cells"] for e in c["evaluators"])
    header = _rows(html, "summary-table")[0]
    assert "at the optimum" not in header and "exact optimum [mm]" not in header
    assert "The study has no exact optimum" in html


def test_stuck_runs_are_summarised_with_their_reason(cli, tmp_path: Path) -> None:
    """A new user's map with stuck walks, through `terrainkit study` and `terrainkit report`
    with exit 0. Enabled once results.csv records stuck runs (stopped_at, stop_reason; issue
    16 item 1): until then a study with a stuck walk cannot finish, and this test skips."""
    (tmp_path / "strip.geojson").write_bytes(STRIP.read_bytes())
    (tmp_path / "study.toml").write_text(STUCK_STUDY, encoding="utf-8")
    out = tmp_path / "out"
    done = cli("study", tmp_path / "study.toml", "-o", out, "--workers", "2")
    if done.exit_code != 0 and "not a whole run" in done.stderr:
        pytest.skip(f"stuck walks are not stored as results yet: {done.stderr.strip()}")
    assert done.exit_code == 0, done.stderr
    results = pd.read_csv(out / "results.csv")
    if "stopped_at" not in results.columns:
        pytest.skip("results.csv has no stopped_at column yet")
    stuck = results[results["stopped_at"].notna()]
    assert len(stuck), "tripod gets stuck on the strip at m = 15"
    done = cli("report", out)
    assert done.exit_code == 0, done.stderr
    numbers = json.loads((out / "report.json").read_text())
    html = (out / "report.html").read_text()
    summary = numbers["summary"]
    assert summary["stops_recorded"] is True
    assert summary["stuck_runs"] == len(stuck)
    expected = _expected(results)
    for cell in summary["cells"]:
        for entry in cell["evaluators"]:
            key = (cell["terrain"], cell["m"], entry["evaluator"])
            assert {k: entry[k] for k in expected[key]} == pytest.approx(expected[key])
    for reason in stuck["stop_reason"].dropna().unique():
        assert any(reason in line for line in summary["stops"]), reason
    for (evaluator, m), part in stuck.groupby(["evaluator", "m"]):
        done_actions = {len(a.split(",")) for a in part["actions"]}
        line = next(x for x in summary["stops"] if f"at m = {m}," in x)
        assert f"{evaluator}" in line
        assert any(f"after {n} " in line or f" to {n} of" in line for n in done_actions)
    for line in summary["stops"]:
        assert str(escape(line)) in html
    assert _page(html).sections[0] == "summary"


def test_the_papers_own_study_has_no_summary(tmp_path: Path) -> None:
    study = """
[study]
name = "paper-1 alone"
terrains = ["paper-1.geojson"]
actions = [3, 6]
runs = 2
cycles = 50
evaluators = ["qlearning", "optimal"]
"""
    out = _study(tmp_path, study, {"paper-1.geojson": data_path("terrains", "paper-1.geojson")})
    report = build_report(out)
    numbers = json.loads(report.json.read_text())
    html = report.html.read_text()
    assert numbers["summary"] is None
    page = _page(html)
    assert page.sections[0] == "claims" and "summary" not in page.sections
    assert 'id="claims-summary"' in html  # the paper's page keeps its headline badges
    assert sum(row[0] == "paper" for row in _rows(html, "table3-table")[1:]) == 1


def test_a_large_study_lists_the_drawn_terrains_and_counts_every_one(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """With more user terrains than the figures draw, the table lists the drawn ones and the
    sentences count per m, over every terrain, who walked farthest and who reached the optimum."""
    from reports import build

    study = STRIP_STUDY.replace('["strip.geojson"]', '["strip.geojson", "my-map.geojson"]')
    files = {"strip.geojson": STRIP, "my-map.geojson": data_path("terrains", "paper-2.geojson")}
    out = _study(tmp_path, study, files)
    monkeypatch.setattr(build, "FIGURE_TERRAINS", 1)
    report = build_report(out)
    numbers = json.loads(report.json.read_text())
    html = report.html.read_text()
    summary = numbers["summary"]
    drawn = numbers["figures"]["terrains"]
    assert summary["terrains"] == ["strip", "my-map"] and summary["listed"] == drawn
    assert len(drawn) == 1
    assert {c["terrain"] for c in summary["cells"]} == {"strip", "my-map"}  # every terrain
    rows = re.findall(r'<tr data-terrain="([^"]+)"', html)
    assert set(rows) == set(drawn)  # the table lists the drawn terrain
    assert f"The table lists the 1 of these terrains that have figures ({drawn[0]})" in html
    results = pd.read_csv(out / "results.csv")
    for m, sentence in zip((6, 9), summary["findings"], strict=True):
        part = results[(results.m == m) & (results.evaluator != "optimal")]
        best = part.groupby(["terrain", "evaluator"])["distance"].max().unstack()
        optimum = results[(results.m == m) & (results.evaluator == "optimal")].set_index("terrain")[
            "distance"
        ]
        wins = {e: int((best[e] > best.drop(columns=e).max(axis=1)).sum()) for e in best.columns}
        ties = int((best.eq(best.max(axis=1), axis=0).sum(axis=1) > 1).sum())
        reached = int((best.max(axis=1) >= optimum[best.index]).sum())
        assert sentence.startswith(f"At m = {m}, of 2 terrains: ")
        for e in ("qlearning", "tripod"):
            assert f"{e} walked farthest on {wins[e]}" in sentence
        assert f"{ties} tied" in sentence
        assert f"the farthest best run reached the exact optimum on {reached}." in sentence
