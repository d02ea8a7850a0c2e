"""The report's page: its figures drawn and its numbers laid into the template.

:func:`render_html` takes a study folder's data and the numbers of
:func:`reports.build.compute_numbers` (``report.json``) and returns one self-contained HTML page:
the tables, the figures inline as SVG (:mod:`~reports.figures`, :mod:`~reports.maps`) and the
numbers embedded as JSON (:func:`embedded_json`), through the templates of
:mod:`~reports.render`.
"""

from __future__ import annotations

import base64
import json
from collections.abc import Mapping
from typing import Any

import pandas as pd
from markupsafe import Markup

from reports.analysis import Gait, swing_sets
from reports.data import StudyData
from reports.feet import RecordedWalks
from reports.summary import paper_terrains

__all__ = ["embedded_json", "json_data_url", "render_html", "report_json_text"]


def embedded_json(numbers: Mapping[str, Any]) -> Markup:
    """``numbers`` as JSON safe to put inside ``<script type="application/json">``: every ``<``,
    ``>`` and ``&`` is written as a ``\\u`` escape, so no string from a file can close the
    element (``</script>``) or open a comment (``<!--``); ``JSON.parse`` reads the same values."""
    text = json.dumps(numbers, ensure_ascii=False, allow_nan=False, separators=(",", ":"))
    text = text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")
    text = text.replace("\u2028", "\\u2028").replace("\u2029", "\\u2029")
    return Markup(text)


def report_json_text(numbers: Mapping[str, Any]) -> str:
    """The text of ``report.json``: ``numbers`` indented by one space, ASCII only, NaN refused."""
    return json.dumps(numbers, indent=1, allow_nan=False) + "\n"


def json_data_url(numbers: Mapping[str, Any]) -> str:
    """A ``data:`` URL holding the bytes of ``report.json`` (:func:`report_json_text`), base64:
    the page's download link, which needs neither the file beside the page nor a script."""
    payload = base64.b64encode(report_json_text(numbers).encode("ascii")).decode("ascii")
    return f"data:application/json;base64,{payload}"


def _shared_params(sensitivity: Mapping[str, Any] | None) -> dict[str, Any]:
    """The parameters every variant of the sensitivity section sets to the same value (the
    section lists them once, and per variant only the others)."""
    variants = (sensitivity or {}).get("variants") or []
    if not variants:
        return {}
    missing = object()
    return {
        key: value
        for key, value in variants[0]["params"].items()
        if all(v["params"].get(key, missing) == value for v in variants)
    }


def _drawn(data: StudyData, numbers: Mapping[str, Any]) -> list[str]:
    """The terrains whose figures are drawn (``numbers["figures"]``; every terrain in numbers
    made before the limit)."""
    record = numbers.get("figures")
    return list(record["terrains"]) if record else list(data.terrain_names)


def _gait(entry: Mapping[str, Any]) -> Gait:
    """The gait of a best walk as the numbers record it (``cyclic``, ``period``, ``transient``),
    with its swing sets to draw: the rule is not applied again."""
    return Gait(swing_sets(entry["actions"]), entry["cyclic"], entry["period"], entry["transient"])


def render_html(
    data: StudyData,
    numbers: Mapping[str, Any],
    json_name: str = "report.json",
    *,
    recorded: RecordedWalks | None = None,
) -> str:
    """The self-contained HTML page: the numbers in tables and embedded as JSON, the figures
    inline as SVG. ``recorded``: the run records already read for ``numbers``, whose walks it
    draws."""
    from reports import figures, maps, walks
    from reports.render import render, robot_rows

    results = data.results
    primary = numbers["study"]["primary_evaluator"]
    drawn = _drawn(data, numbers)
    terrains = [n for n in data.terrain_names if n in set(drawn)]
    robot = numbers["study"]["robot"]
    terrain_svgs = [
        (
            name,
            maps.terrain_map(name, data.terrains[name], robot),
            maps.categories(data.terrains[name]),
        )
        for name in terrains
        if name in data.terrains
    ]
    walk_svgs, walk_problems = (
        walks.walk_figures(data, numbers, drawn, recorded) if robot else ([], {})
    )
    curves = []
    for row in numbers["table3"]:
        if row["terrain"] not in set(drawn):
            continue
        for m, cell in row["cells"].items():
            for evaluator, distance in cell["max"].items():
                if evaluator != "optimal":
                    curves.append((row["terrain"], int(m), distance, f"{evaluator} (best run)"))
            if cell["optimum"] is not None:
                curves.append((row["terrain"], int(m), cell["optimum"], "exact optimum"))
            if cell["paper"] is not None:
                curves.append((row["terrain"], int(m), float(cell["paper"]), "paper (Table 3)"))
    curve_frame = pd.DataFrame(curves, columns=["terrain", "m", "distance", "source"])
    fig4 = figures.distance_figure(curve_frame) if len(curve_frame) else None
    cycles = results[
        (results["evaluator"] == primary)
        & results["cycles_to_max"].notna()
        & results["terrain"].isin(set(terrains))
    ]
    paper4 = data.reference.get("table4")
    fig5 = figures.cycles_figure(cycles, terrains, paper4) if len(cycles) else None
    runs = results[results["evaluator"] == primary]
    complexity_svg = figures.complexity_figure(runs) if len(runs) else None
    study = numbers.get("complexity_study")
    complexity_study_svg = figures.complexity_study_figure(study) if study else None
    gait_svgs = []
    for entry in numbers["gaits"]:
        if entry["gaits"] and entry["terrain"] in set(drawn):
            items = [(g["m"], _gait(g), g["distance"]) for g in entry["gaits"]]
            gait_svgs.append((entry["terrain"], figures.gait_figure(entry["terrain"], items)))
    columns = ["all", *(str(m) for m in numbers["study"]["actions"])]
    pivot: dict[tuple[str, str], dict[str, Any]] = {}
    for row in numbers["complexity"]:
        pivot.setdefault((row["outcome"], row["measure"]), {})[row["m"]] = row
    paper = paper_terrains(data.reference)
    return render(
        numbers=numbers,
        mine=numbers.get("summary") is not None,
        paper_terrains=paper,
        paper_in_study=[n for n in data.terrain_names if n in set(paper)],
        fitted_cells=sum(
            c.get("fitted", False) for r in numbers["table3"] for c in r["cells"].values()
        ),
        shared_params=_shared_params(numbers.get("sensitivity")),
        complexity_columns=columns,
        complexity_rows=list(pivot.items()),
        terrain_svgs=terrain_svgs,
        path_terrains=[
            n for n in terrains if n in data.terrains and maps.path_line(data.terrains[n])
        ],
        fig4=fig4,
        fig5=fig5,
        complexity_svg=complexity_svg,
        complexity_study_svg=complexity_study_svg,
        gait_svgs=gait_svgs,
        walk_svgs=walk_svgs,
        walk_problems=walk_problems,
        robot_rows=robot_rows(robot),
        category_colours=maps.CATEGORY_COLOURS,
        pair_colours=maps.PAIR_COLOURS,
        data_json=embedded_json(numbers),
        json_name=json_name,
        json_url=json_data_url(numbers),
    )
