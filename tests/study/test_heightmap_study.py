"""A study over a heightmap (issue 20): the bundled paper-3-heights.asc beside the polygon map.

The study names its step height (``study.step_height``); its heightmap is read by the core's
reader in the study's context, as ``terrainkit classify --step-height`` reads it. The polygon
map is paper-3.geojson without its start's distance, so that both are studied at their
default distance (up to the farthest obstacle ahead): where the two classify the same, the
exact optimum must be the same, run for run.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pandas as pd
import pytest

from planner.study import read_results
from planner.study.config import parse_study
from terrainkit._data import data_path
from terrainkit.context import HeightmapOptions
from terrainkit.errors import StudyConfigError

STUDY = """
[study]
name = "heightmap"
terrains = ["paper-3-heights.asc", "paper-3-polygons.geojson"]
actions = [3, 6, 9]
evaluators = ["optimal"]
step_height = 2.0
"""
SAME = [
    "distance",
    "optimal_distance",
    "small_left",
    "large_left",
    "small_right",
    "large_right",
    "impassable_left",
    "impassable_right",
    "violations",
    "actions",
    "advances",
]


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    here = tmp_path_factory.mktemp("heightmap-study")
    shutil.copy(data_path("terrains", "paper-3-heights.asc"), here)
    document = json.loads(data_path("terrains", "paper-3.geojson").read_text("utf-8"))
    for feature in document["features"]:
        if feature["properties"]["kind"] == "start":
            del feature["properties"]["distance"]
    (here / "paper-3-polygons.geojson").write_text(json.dumps(document), encoding="utf-8")
    (here / "study.toml").write_text(STUDY, encoding="utf-8")
    return here


@pytest.fixture(scope="module")
def studied(folder: Path) -> Path:
    from click.testing import CliRunner

    from terrainkit.cli import main

    runner = CliRunner()
    out = folder / "out"
    args = ["study", str(folder / "study.toml"), "-o", str(out)]
    first = runner.invoke(main, args, catch_exceptions=False)
    assert first.exit_code == 0, first.stderr
    assert "6 runs (6 run now, 0 already stored)" in first.stdout
    again = runner.invoke(main, args, catch_exceptions=False)
    assert again.exit_code == 0, again.stderr
    assert "6 runs (0 run now, 6 already stored)" in again.stdout
    report = runner.invoke(main, ["report", str(out)], catch_exceptions=False)
    assert report.exit_code == 0, report.stderr
    assert (out / "report.html").is_file()
    return out


def test_the_optimum_on_the_heightmap_is_the_polygon_maps(studied: Path) -> None:
    frame = read_results(studied)
    by_terrain = {
        name: rows.set_index("m")[SAME].sort_index() for name, rows in frame.groupby("terrain")
    }
    assert set(by_terrain) == {"paper-3-heights", "paper-3-polygons"}
    pd.testing.assert_frame_equal(by_terrain["paper-3-heights"], by_terrain["paper-3-polygons"])
    assert by_terrain["paper-3-heights"]["optimal_distance"].tolist() == sorted(
        by_terrain["paper-3-heights"]["optimal_distance"].tolist()
    )
    assert by_terrain["paper-3-heights"]["optimal_distance"].iloc[-1] > 0


def test_the_folder_keeps_the_heightmap_and_how_it_was_read(studied: Path) -> None:
    meta = json.loads((studied / "study.json").read_text("utf-8"))
    assert meta["config"]["heightmap"] == {
        "step_height": 2.0,
        "cell_size": None,
        "ground_window": 96.0,  # 4 x the default robot's max_crossing
    }
    raster = json.loads((studied / "terrains" / "paper-3-heights.geojson").read_text("utf-8"))
    polygons = json.loads((studied / "terrains" / "paper-3-polygons.geojson").read_text("utf-8"))
    assert raster["terrainkit"]["heightmap"] == {
        "raster": "paper-3-heights.asc",
        **meta["config"]["heightmap"],
    }
    assert "heightmap" not in polygons["terrainkit"]
    for key in ("distance", "counts", "violations"):
        assert raster["terrainkit"][key] == polygons["terrainkit"][key]
    # the report draws the copy: the heightmap's 16 obstacle polygons (and its start)
    kinds = [f["properties"].get("kind") for f in raster["features"]]
    assert kinds.count("obstacle") == 16 and kinds.count("start") == 1


def test_another_step_height_is_another_study(folder: Path, studied: Path) -> None:
    from click.testing import CliRunner

    from terrainkit.cli import main

    changed = folder / "changed.toml"
    changed.write_text(STUDY.replace("step_height = 2.0", "step_height = 2.5"), "utf-8")
    result = CliRunner().invoke(main, ["study", str(changed), "-o", str(studied)])
    assert result.exit_code == 2
    assert "config hash" in result.stderr or "another study" in result.stderr


def _parse(folder: Path, extra: str) -> object:
    text = STUDY.replace("step_height = 2.0\n", extra)
    import tomllib

    return parse_study(tomllib.loads(text), source="s.toml", base=folder)


def test_the_study_reads_its_heightmap_options(folder: Path) -> None:
    study = _parse(folder, "step_height = 3\nground_window = 50.0\n")
    assert study.heights == HeightmapOptions(3.0, ground_window=50.0)
    assert _parse(folder, "step_height = 2.0\n").heights == HeightmapOptions(2.0)


@pytest.mark.parametrize(
    ("extra", "line"),
    [
        ("", "s.toml: study.step_height: missing: paper-3-heights.asc is a heightmap"),
        ("step_height = 0\n", "s.toml: study.step_height: must be a number of mm > 0; got 0"),
        ("step_height = '2'\n", "s.toml: study.step_height: must be a number of mm > 0; got '2'"),
        ("step_height = nan\n", "s.toml: study.step_height: must be a number of mm > 0; got nan"),
        ("step_height = 2\ncell_size = -1\n", "s.toml: study.cell_size: must be a number of mm"),
        ("ground_window = 80\n", "s.toml: study.step_height: missing: study.ground_window is"),
        ("step_height = 1e9\n", "s.toml: study.step_height: "),
    ],
)
def test_a_bad_heightmap_option_is_one_line(folder: Path, extra: str, line: str) -> None:
    with pytest.raises(StudyConfigError) as caught:
        _parse(folder, extra)
    message = str(caught.value)
    assert message.startswith(line), message
    assert "\n" not in message
    if "1e9" in extra:  # the limit's own words, whatever they are: its name and its value
        assert "step-height limit" in message and "1,000,000 mm" in message, message


def test_a_npy_terrain_takes_the_studys_cell_size(folder: Path) -> None:
    import numpy as np

    from planner.study.tasks import plan_tasks
    from terrainkit._raster import read_grid

    np.save(folder / "grid.npy", read_grid(folder / "paper-3-heights.asc").heights)
    text = STUDY.replace('"paper-3-heights.asc", "paper-3-polygons.geojson"', '"grid.npy"')
    import tomllib

    raw = tomllib.loads(text.replace("step_height = 2.0\n", "step_height = 2.0\ncell_size = 0.5\n"))
    plan = plan_tasks(parse_study(raw, source="s.toml", base=folder))
    assert plan.config["heightmap"] == {"step_height": 2.0, "cell_size": 0.5, "ground_window": 96.0}
    assert len(plan.parsed["grid"]) == 16  # the same boxes, placed as a .npy is
    with pytest.raises(
        StudyConfigError, match=r"study\.step_height: missing: grid\.npy is a heightmap"
    ):
        parse_study(tomllib.loads(text.replace("step_height = 2.0\n", "")), source="s", base=folder)
