"""The study folder (planner.study.results): what it reads back, and how it refuses bad files."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from study_fakes import SMALL

from planner.actions import format_actions, parse_actions
from planner.study import load_study, run_study
from planner.study import results as folder
from planner.study.executors import LocalExecutor
from terrainkit._io import plain_json
from terrainkit.errors import StudyConfigError, TerrainFileError
from terrainkit.robot import Robot, default_robot


@pytest.fixture(scope="module")
def small_out(tmp_path_factory) -> Path:
    """A finished SMALL study of the fakes (runs in one worker: 24 short runs)."""
    import shutil

    from study_fakes import FakeSource

    from terrainkit._data import data_path

    base = tmp_path_factory.mktemp("small")
    (base / "terrains").mkdir()
    for n in (1, 2, 3):
        shutil.copy(data_path("terrains", f"paper-{n}.geojson"), base / "terrains")
    (base / "study.toml").write_text(SMALL)
    with LocalExecutor(workers=1) as pool:
        run_study(load_study(base / "study.toml"), base / "out", executor=pool, source=FakeSource())
    return base / "out"


def test_results_read_back_with_their_dtypes(small_out: Path) -> None:
    frame = folder.read_results(small_out)
    assert list(frame.columns) == [*folder.RESULT_COLUMNS, *folder.TIMING_COLUMNS]
    assert str(frame["cycles_to_max"].dtype) == "Int64" and str(frame["m"].dtype) == "int64"
    optimal = frame[frame.evaluator == "optimal"]
    assert optimal["cycles_to_max"].isna().all()
    # every run file holds the actions results.csv shows, in the plan --actions syntax
    for path in (small_out / "runs").glob("*.json"):
        result = json.loads(path.read_text())["result"]
        row = frame[(frame.terrain == result["terrain"]) & (frame.evaluator == result["evaluator"])]
        row = row[(row.m == result["m"]) & (row.run == result["run"])]
        assert row["actions"].item() == format_actions(result["actions"])
        assert parse_actions(row["actions"].item()) == tuple(map(tuple, result["actions"]))


def test_meta_terrains_and_robot(small_out: Path) -> None:
    meta = folder.read_meta(small_out)
    assert meta["config"]["name"] == "small" and meta["tasks"] == 24
    assert set(meta["versions"]) == {"python", *folder.STUDY_PACKAGES}
    assert folder.read_robot(small_out) == default_robot()
    documents = folder.read_terrains(small_out)
    assert sorted(documents) == ["paper-1", "paper-2", "paper-3"]
    assert documents["paper-3"]["terrainkit"]["name"] == "paper-3"
    terrain = folder.classified_terrain(small_out, "paper-3")
    assert terrain.name == "paper-3"


def test_a_bare_folder_reads_as_empty_meta(tmp_path: Path) -> None:
    assert folder.read_meta(tmp_path) == {}
    assert folder.read_terrains(tmp_path) == {}
    assert folder.read_robot(tmp_path) is None
    with pytest.raises(TerrainFileError, match="no such file"):
        folder.classified_terrain(tmp_path, "paper-1")


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda d: None, r"no results\.csv \(run `terrainkit study"),
        (lambda d: (d / "results.csv").write_text(""), "not a results table"),
        (lambda d: (d / "results.csv").write_text("terrain,m\nx,1\n"), "missing columns"),
        (
            lambda d: (d / "results.csv").write_text(
                "terrain,evaluator,m,run,distance,cycles_to_max,actions\nx,e,two,0,1.0,,R1\n"
            ),
            "column 'm' is not integers",
        ),
    ],
)
def test_bad_results_tables_are_one_clear_error(tmp_path: Path, make, message) -> None:
    make(tmp_path)
    with pytest.raises(StudyConfigError, match=message):
        folder.read_results(tmp_path)


def test_unfinished_study_is_named_so(tmp_path: Path) -> None:
    (tmp_path / "study.json").write_text("{}")
    with pytest.raises(StudyConfigError, match="the study has not finished"):
        folder.read_results(tmp_path)


@pytest.mark.parametrize(
    "text", ["{", "[1]", '{"a": NaN', "[" * 100_000 + "]" * 100_000, b"\xff\xfe".decode("latin-1")]
)
def test_bad_study_json_is_one_clear_error(tmp_path: Path, text: str) -> None:
    (tmp_path / "study.json").write_bytes(text.encode("latin-1"))
    with pytest.raises(StudyConfigError, match=r"study\.json: not (JSON|a JSON object)"):
        folder.read_meta(tmp_path)


def test_a_robot_record_that_is_no_robot_is_refused(tmp_path: Path) -> None:
    (tmp_path / "study.json").write_text(json.dumps({"config": {"robot": {"legs": 8}}}))
    with pytest.raises(StudyConfigError, match=r"config\.robot: not a robot record"):
        folder.read_robot(tmp_path)
    record = Robot(max_crossing=20).to_dict()
    assert folder.robot_from_record(json.loads(json.dumps(record))) == Robot(max_crossing=20)


def test_the_empty_action_is_a_dash_both_ways() -> None:
    assert format_actions([("R1", "L2"), (), ("L3",)]) == "R1+L2,-,L3"
    assert parse_actions("R1+L2,-,L3") == (("R1", "L2"), (), ("L3",))


def test_plain_json_policies() -> None:
    value = {1: (np.float64(2.5), np.int64(3)), "x": [float("inf"), pd.NA, np.float64("nan")]}
    assert plain_json(value) == {"1": [2.5, 3], "x": [None, None, None]}
    assert plain_json(value, nonfinite="repr")["x"] == ["inf", None, "nan"]
    assert type(plain_json(np.int64(3))) is int
