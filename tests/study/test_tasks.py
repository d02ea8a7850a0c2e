"""Tasks: one per run, each seed derived from (seed, terrain, m, run) in the documented,
process-independent way; evaluators and terrains checked once, at planning."""

from __future__ import annotations

import subprocess
import sys
import zlib
from pathlib import Path

import numpy as np
import pytest
from study_fakes import SMALL

from planner.study import derive_seed, load_study, plan_tasks
from terrainkit.errors import StudyConfigError, TerrainFileError
from terrainkit.io import load_terrain

ROOT = Path(__file__).resolve().parents[2]


def test_seed_is_the_documented_seed_sequence() -> None:
    crc = zlib.crc32(b"paper-2")
    expected = np.random.SeedSequence([5, crc, 9, 4]).generate_state(1, dtype=np.uint32)[0]
    assert derive_seed(5, "paper-2", 9, 4) == int(expected)


def test_seeds_differ_per_cell_and_repeat_per_call() -> None:
    seeds = {
        derive_seed(0, t, m, r) for t in ("paper-1", "paper-2") for m in (3, 6) for r in range(10)
    }
    assert len(seeds) == 40
    assert derive_seed(0, "paper-1", 3, 0) == derive_seed(0, "paper-1", 3, 0)
    assert derive_seed(1, "paper-1", 3, 0) != derive_seed(0, "paper-1", 3, 0)


def test_seeds_do_not_depend_on_the_process() -> None:
    # Python's hash() of a str changes with PYTHONHASHSEED; the derived seed must not.
    code = "from planner.study import derive_seed; print(derive_seed(3, 'paper-3', 12, 7))"
    outputs = {
        subprocess.run(
            [sys.executable, "-c", code],
            capture_output=True,
            text=True,
            check=True,
            env={"PYTHONHASHSEED": str(h), "PYTHONPATH": str(ROOT)},
        ).stdout.strip()
        for h in (1, 2)
    }
    assert outputs == {str(derive_seed(3, "paper-3", 12, 7))}


def test_tasks_carry_the_derived_seeds(write_study, source) -> None:
    plan = plan_tasks(load_study(write_study(SMALL)), source)
    for task in plan.tasks:
        assert task.seed == derive_seed(7, task.terrain.name, task.m, task.run)


def test_tasks_learners_get_cycles_and_deterministic_run_once(write_study, source) -> None:
    plan = plan_tasks(load_study(write_study(SMALL)), source)
    learner = [t for t in plan.tasks if t.evaluator == "fake-learner"]
    optimal = [t for t in plan.tasks if t.evaluator == "optimal"]
    assert len(learner) == 3 * 2 * 3  # terrains x m x runs
    assert {t.params["cycles"] for t in learner} == {20}
    # "optimal" is deterministic: once per (terrain, m), and planned although not listed
    assert sorted((t.terrain.name, t.m, t.run) for t in optimal) == [
        (f"paper-{n}", m, 0) for n in (1, 2, 3) for m in (3, 6)
    ]
    assert "cycles" not in optimal[0].params
    assert len({t.key for t in plan.tasks}) == len(plan.tasks)
    assert len({t.filename for t in plan.tasks}) == len(plan.tasks)


def test_overrides_reach_the_evaluator(write_study, source) -> None:
    plan = plan_tasks(
        load_study(write_study(SMALL + "[evaluators.fake-learner]\ndelay = 0.0\n")), source
    )
    assert plan.params["fake-learner"] == {"delay": 0.0, "cycles": 20}


def test_unknown_evaluator_is_a_study_error(write_study, source) -> None:
    study = load_study(write_study(SMALL.replace('["fake-learner"]', '["fake-lerner"]')))
    with pytest.raises(StudyConfigError, match=r"study\.evaluators: .*fake-lerner"):
        plan_tasks(study, source)


def test_bad_terrain_file_is_refused_once_at_planning(write_study, study_dir: Path, source) -> None:
    bad = study_dir / "terrains" / "paper-9.geojson"
    bad.write_text('{"type": "Feature"}')
    study = load_study(write_study(SMALL))
    with pytest.raises(TerrainFileError) as refused:
        plan_tasks(study, source)
    # the core reader's own message, as classify gives it for that file
    with pytest.raises(TerrainFileError) as classify_refusal:
        load_terrain(bad.resolve())
    assert str(refused.value) == str(classify_refusal.value)
    assert str(refused.value).startswith(f"{bad.resolve()}: not a GeoJSON FeatureCollection")


@pytest.mark.parametrize("code", ["start-on-obstacle", "impassable-on-path", "opposite-workspace"])
def test_a_terrain_whose_path_has_an_error_is_refused_naming_the_file(
    write_study, study_dir: Path, code: str
) -> None:
    import pickle
    import shutil

    from study_fakes import FakeSource

    from planner.study.tasks import UnwalkableTerrain
    from terrainkit.classify import survey
    from terrainkit.io import describe
    from terrainkit.robot import default_robot
    from terrainkit.validate import path_problems

    bad = study_dir / "terrains" / f"{code}.geojson"
    shutil.copy(ROOT / "tests" / "data" / "checks" / f"{code}.fail.geojson", bad)
    text = SMALL.replace('"terrains/paper-*.geojson"', f'"terrains/paper-1.geojson", "{bad.name}"')
    text = text.replace(f'"{bad.name}"', f'"terrains/{bad.name}"')
    with pytest.raises(UnwalkableTerrain) as caught:
        plan_tasks(load_study(write_study(text)), FakeSource())
    terrain = load_terrain(bad.resolve())
    first = path_problems(survey(terrain, default_robot()).classify())[0]
    assert first.code == code
    message = str(caught.value)
    assert message.startswith(describe(first, str(bad.resolve())) + "; not studied")
    assert "\n" not in message and caught.value.problems[0].code == code
    again = pickle.loads(pickle.dumps(caught.value))  # survives the trip from a worker
    assert str(again) == message and again.problems == caught.value.problems


def test_the_paper_terrains_have_no_path_error(write_study) -> None:
    from study_fakes import FakeSource

    plan = plan_tasks(load_study(write_study(SMALL)), FakeSource())
    assert [t.name for t in plan.terrains] == ["paper-1", "paper-2", "paper-3"]
