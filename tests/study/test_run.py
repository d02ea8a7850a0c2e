"""Running a study: the output folder, resume, the config hash, runs classified as they walked."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from study_fakes import SMALL, FakeLearner, FakeOptimal

from planner.study import (
    RESULT_COLUMNS,
    derive_seed,
    load_study,
    plan_tasks,
    read_results,
    run_study,
)
from planner.study.executors import LocalExecutor
from terrainkit._data import data_path
from terrainkit.classify import classify
from terrainkit.errors import StudyConfigError
from terrainkit.io import load_terrain
from terrainkit.robot import default_robot


@pytest.fixture(scope="module")
def pool():
    with LocalExecutor(workers=2) as executor:
        yield executor


def results_only(frame: pd.DataFrame) -> pd.DataFrame:
    return frame[list(RESULT_COLUMNS)]


def test_results_are_the_evaluators_results_classified_at_their_distance(
    write_study, source, pool, tmp_path: Path
) -> None:
    study = load_study(write_study(SMALL))
    outcome = run_study(study, tmp_path / "out", executor=pool, source=source)
    assert (outcome.total, outcome.ran, outcome.reused) == (24, 24, 0)
    frame = read_results(tmp_path / "out")
    assert list(frame.columns) == [*RESULT_COLUMNS, "wall_s"]
    assert len(frame) == 24
    robot = default_robot()
    for row in frame.itertuples():
        terrain = load_terrain(data_path("terrains", f"{row.terrain}.geojson"))
        seed = derive_seed(7, row.terrain, row.m, row.run)
        assert row.seed == seed
        if row.evaluator == "fake-learner":
            expected = FakeLearner(cycles=20).evaluate(terrain, robot, row.m, seed=seed)
            assert row.cycles == 20 and row.cycles_to_max == expected.cycles_to_max
        else:
            expected = FakeOptimal().evaluate(terrain, robot, row.m)
            assert pd.isna(row.cycles_to_max)
        assert row.distance == expected.distance
        assert row.actions == ",".join("+".join(a) for a in expected.actions)
        assert row.advances == ",".join(repr(a) for a in expected.advances)
        counts = classify(terrain, robot, expected.distance).counts
        for key in ("small_left", "large_left", "small_right", "large_right"):
            assert getattr(row, key) == counts[key], (row.terrain, row.m, key)
        assert row.optimal_distance == FakeOptimal().evaluate(terrain, robot, row.m).distance
        if row.terrain == "paper-1":  # flat: the greedy walk is the optimum
            assert row.optimal_distance == 12.0 * (row.m - 1)
        assert row.wall_s >= 0


def test_output_folder_holds_what_a_report_needs(write_study, source, pool, tmp_path: Path) -> None:
    out = tmp_path / "out"
    run_study(load_study(write_study(SMALL)), out, executor=pool, source=source)
    meta = json.loads((out / "study.json").read_text())
    assert meta["config"]["robot"] == default_robot().to_dict()
    assert meta["config"]["evaluators"] == ["fake-learner", "optimal"]
    assert meta["specs"]["optimal"]["deterministic"] is True
    assert len(list((out / "runs").glob("*.json"))) == meta["tasks"] == 24
    terrain = json.loads((out / "terrains" / "paper-3.geojson").read_text())
    kinds = [f["properties"]["kind"] for f in terrain["features"]]
    assert kinds.count("lane") == 2 and kinds.count("start") == 1
    expected = classify(load_terrain(data_path("terrains", "paper-3.geojson")), default_robot())
    assert terrain["terrainkit"]["counts"]["large_right"] == expected.counts["large_right"]


def test_resume_reruns_only_missing_runs_and_ends_identical(
    write_study, source, pool, tmp_path: Path
) -> None:
    study = load_study(write_study(SMALL))
    run_study(study, tmp_path / "full", executor=pool, source=source)
    out = tmp_path / "part"
    run_study(study, out, executor=pool, source=source)
    files = sorted((out / "runs").glob("*.json"))
    for path in files[::3]:
        path.unlink()
    (out / "results.csv").unlink()
    (out / "runs" / ".stray.json.123.tmp").write_text("{")  # a write cut short by kill -9
    outcome = run_study(study, out, executor=pool, source=source)
    assert outcome.ran == len(files[::3]) and outcome.reused == 24 - len(files[::3])
    assert not list((out / "runs").glob(".*.tmp"))
    pd.testing.assert_frame_equal(
        results_only(read_results(out)), results_only(read_results(tmp_path / "full"))
    )
    # nothing left to do: a third run reuses everything
    assert run_study(study, out, executor=pool, source=source).ran == 0


def test_changed_study_is_refused_unless_forced(write_study, source, pool, tmp_path: Path) -> None:
    path = write_study(SMALL)
    out = tmp_path / "out"
    run_study(load_study(path), out, executor=pool, source=source)
    changed = load_study(write_study(SMALL.replace("seed = 7", "seed = 8")))
    with pytest.raises(StudyConfigError, match=r"different study .*--force"):
        run_study(changed, out, executor=pool, source=source)
    outcome = run_study(changed, out, executor=pool, source=source, force=True)
    assert outcome.ran == 24
    assert set(read_results(out)["seed"]) == {
        derive_seed(8, f"paper-{n}", m, r) for n in (1, 2, 3) for m in (3, 6) for r in range(3)
    }


def test_changed_terrain_changes_the_hash(
    write_study, study_dir: Path, source, pool, tmp_path
) -> None:
    path = write_study(SMALL)
    out = tmp_path / "out"
    run_study(load_study(path), out, executor=pool, source=source)
    terrain = study_dir / "terrains" / "paper-2.geojson"
    data = json.loads(terrain.read_text())
    data["features"][0]["properties"]["height"] = 99.0
    terrain.write_text(json.dumps(data))
    with pytest.raises(StudyConfigError, match="different study"):
        run_study(load_study(path), out, executor=pool, source=source)


def test_a_foreign_folder_is_not_overwritten(write_study, source, pool, tmp_path: Path) -> None:
    out = tmp_path / "mine"
    out.mkdir()
    (out / "thesis.tex").write_text("precious")
    with pytest.raises(StudyConfigError, match="not a study folder"):
        run_study(load_study(write_study(SMALL)), out, executor=pool, source=source)
    assert (out / "thesis.tex").read_text() == "precious"


def test_same_results_whatever_the_number_of_workers(write_study, source, tmp_path: Path) -> None:
    study = load_study(write_study(SMALL))
    with LocalExecutor(workers=1) as one:
        run_study(study, tmp_path / "one", executor=one, source=source)
    with LocalExecutor(workers=2) as two:
        run_study(study, tmp_path / "two", executor=two, source=source)
    a, b = (read_results(tmp_path / n) for n in ("one", "two"))
    pd.testing.assert_frame_equal(results_only(a), results_only(b))
    assert np.all(a["wall_s"].to_numpy() >= 0)


def test_a_changed_evaluator_default_changes_the_hash(write_study, source, monkeypatch) -> None:
    import dataclasses

    import study_fakes

    study = load_study(write_study(SMALL))
    before = plan_tasks(study, source).config_hash
    spec = study_fakes._SPECS["fake-learner"]
    changed = dataclasses.replace(spec, parameters={**spec.parameters, "delay": 0.5})
    monkeypatch.setitem(study_fakes._SPECS, "fake-learner", changed)
    assert plan_tasks(study, source).config_hash != before


def test_complexity_csv_is_the_core_measures_at_the_flat_ground_section(
    write_study, source, pool, tmp_path: Path
) -> None:
    from planner import get_evaluator
    from planner.study.results import read_complexity
    from terrainkit.complexity import MEASURES, complexity

    out = tmp_path / "out"
    run_study(load_study(write_study(SMALL)), out, executor=pool, source=source)
    table = read_complexity(out)
    names = [measure.name for measure in MEASURES]
    assert list(table.columns) == ["terrain", "m", "section", "flat_distance", *names]
    assert list(zip(table["terrain"], table["m"], strict=True)) == [
        (f"paper-{n}", m) for n in (1, 2, 3) for m in (3, 6)
    ]
    robot = default_robot()
    flat = load_terrain({"type": "FeatureCollection", "features": []}, name="flat")
    optimal = get_evaluator("optimal")
    for row in table.to_dict("records"):
        # on flat ground the first action lifts a tripod and each one after it advances a full
        # step of max_step = 12 mm: 12 (m - 1), which the exact optimum also finds
        assert row["flat_distance"] == row["section"] == 12.0 * (row["m"] - 1)
        assert optimal.evaluate(flat, robot, row["m"]).distance == row["flat_distance"]
        terrain = load_terrain(data_path("terrains", f"{row['terrain']}.geojson"))
        expected = complexity(classify(terrain, robot, row["section"]))
        assert {name: row[name] for name in names} == pytest.approx(expected, rel=1e-15)
    assert read_complexity(tmp_path / "nothing-here").empty
    # counts are written as whole numbers (issue 21: "complexity.csv counts are floats")
    text = (out / "complexity.csv").read_text().splitlines()
    header = text[0].split(",")
    for line in text[1:]:
        cells = dict(zip(header, line.split(","), strict=True))
        for measure in MEASURES:
            if measure.unit == "count":
                assert cells[measure.name].isdigit(), (measure.name, cells[measure.name])
