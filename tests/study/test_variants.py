"""Named variants of one evaluator: their names in the results, their base and parameters in
study.json, their seeds shared with the other evaluators of a (terrain, m, run)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from study_fakes import FakeLearner, FakeSource

from planner.study import derive_seed, load_study, plan_tasks, read_results, run_study
from planner.study.results import read_meta
from terrainkit._data import data_path
from terrainkit.errors import StudyConfigError
from terrainkit.io import load_terrain
from terrainkit.robot import default_robot

VARIANTS = """
[study]
name = "variants"
terrains = ["terrains/paper-1.geojson", "terrains/paper-2.geojson"]
actions = [3, 6]
runs = 2
cycles = 30
evaluators = ["fake-learner", "short", "long"]
seed = 4

[evaluators.short]
evaluator = "fake-learner"
delay = 0.0

[evaluators.long]
evaluator = "fake-learner"
"""


class Serial:
    """Runs the tasks in this process, in order."""

    def map_unordered(self, fn, tasks):
        for task in tasks:
            yield task, fn(task)

    def close(self) -> None:
        pass


@pytest.fixture
def variants(write_study) -> Path:
    return write_study(VARIANTS)


def test_a_variant_runs_its_base_under_its_own_name(variants: Path, tmp_path: Path) -> None:
    study = load_study(variants)
    assert study.evaluators == ("fake-learner", "short", "long")
    assert (study.base("short"), study.base("long"), study.base("fake-learner")) == (
        "fake-learner",
        "fake-learner",
        "fake-learner",
    )
    assert study.params["short"] == {"delay": 0.0}  # the `evaluator` key is not a parameter
    out = tmp_path / "out"
    run_study(study, out, executor=Serial(), source=FakeSource())
    frame = read_results(out)
    assert list(dict.fromkeys(frame["evaluator"])) == ["fake-learner", "short", "long", "optimal"]
    assert len(frame) == 2 * (3 * 2 * 2 + 2)
    robot = default_robot()
    for row in frame[frame["evaluator"] != "optimal"].itertuples():
        terrain = load_terrain(data_path("terrains", f"{row.terrain}.geojson"))
        seed = derive_seed(4, row.terrain, row.m, row.run)
        assert row.seed == seed  # the same seed for every evaluator and variant of the cell
        expected = FakeLearner(cycles=30).evaluate(terrain, robot, row.m, seed=seed)
        assert row.distance == expected.distance and row.cycles == 30
    # a paired comparison: variants with equal parameters give equal runs, cell by cell
    cells = ["terrain", "m", "run"]
    columns = ["seed", "distance", "actions", "advances", "cycles_to_max"]
    by = {
        name: frame[frame["evaluator"] == name].set_index(cells)[columns]
        for name in ("fake-learner", "short", "long")
    }
    assert by["short"].equals(by["fake-learner"]) and by["long"].equals(by["fake-learner"])
    meta = read_meta(out)
    assert meta["config"]["variants"] == {"short": "fake-learner", "long": "fake-learner"}
    assert meta["config"]["params"]["short"] == {"delay": 0.0, "cycles": 30}
    assert meta["config"]["params"]["long"] == {"cycles": 30}
    assert meta["specs"]["short"]["evaluator"] == "fake-learner"
    assert meta["specs"]["fake-learner"]["evaluator"] == "fake-learner"
    assert meta["specs"]["short"]["learner"] is True
    assert {path.name.split("__")[1] for path in (out / "runs").glob("*.json")} == {
        "fake-learner",
        "short",
        "long",
        "optimal",
    }


def test_a_plain_table_keeps_its_meaning(write_study) -> None:
    # `evaluator = NAME` inside [evaluators.NAME] is the plain table: no variant, same hash
    plain = VARIANTS.replace('"fake-learner", "short", "long"]', '"fake-learner"]')
    plain = plain[: plain.index("[evaluators.short]")] + "[evaluators.fake-learner]\ndelay = 0.0\n"
    named = plain.replace("delay = 0.0", 'evaluator = "fake-learner"\ndelay = 0.0')
    first = plan_tasks(load_study(write_study(plain, "a.toml")), FakeSource())
    second = plan_tasks(load_study(write_study(named, "b.toml")), FakeSource())
    assert "variants" not in first.config
    assert first.config_hash == second.config_hash
    assert all(task.base is None and task.registered == task.evaluator for task in first.tasks)


def test_variants_of_the_real_learner_differ_by_their_parameters(write_study, tmp_path) -> None:
    text = """
[study]
terrains = ["terrains/paper-2.geojson"]
actions = [6]
runs = 2
cycles = 40
evaluators = ["qlearning", "qlearning-mm"]

[evaluators.qlearning-mm]
evaluator = "qlearning"
reward_unit = "mm"
"""
    from planner import get_evaluator
    from reports.data import load_study_output

    out = tmp_path / "out"
    run_study(load_study(write_study(text)), out, executor=Serial())
    frame = read_results(out)
    terrain = load_terrain(data_path("terrains", "paper-2.geojson"))
    robot = default_robot()
    for row in frame[frame["evaluator"] != "optimal"].itertuples():
        params = {"cycles": 40} | ({"reward_unit": "mm"} if row.evaluator == "qlearning-mm" else {})
        expected = get_evaluator("qlearning", **params).evaluate(terrain, robot, 6, seed=row.seed)
        assert (row.distance, row.cycles_to_max) == (expected.distance, expected.cycles_to_max)
    data = load_study_output(out)
    assert data.evaluators == ["qlearning", "qlearning-mm", "optimal"]
    assert data.is_learner("qlearning-mm")


@pytest.mark.parametrize(
    ("table", "key", "message"),
    [
        ('evaluator = "nope"', "evaluators.short.evaluator", "nope"),
        ("evaluator = 3", "evaluators.short.evaluator", "registered evaluator"),
        ('evaluator = "fake-learner"\ncolour = 1', "evaluators.short", "colour"),
        ('evaluator = "fake-learner"\ncycles = 3', "evaluators.short.cycles", "study.cycles"),
    ],
)
def test_bad_variants_are_refused_naming_the_key(write_study, table, key, message) -> None:
    text = VARIANTS[: VARIANTS.index("[evaluators.short]")] + f"[evaluators.short]\n{table}\n"
    text += '[evaluators.long]\nevaluator = "fake-learner"\n'
    with pytest.raises(StudyConfigError, match=re.escape(f"study.toml: {key}: ") + ".*" + message):
        plan_tasks(load_study(write_study(text)), FakeSource())


def test_a_variant_may_not_take_a_registered_name_or_a_bad_one(write_study) -> None:
    head = VARIANTS[: VARIANTS.index("[evaluators.short]")]
    optimal = head.replace('"long"]', '"long", "optimal"]') + (
        '[evaluators.optimal]\nevaluator = "fake-learner"\n'
    )
    with pytest.raises(StudyConfigError, match=r"evaluators\.optimal: .*cannot be a variant"):
        load_study(write_study(optimal, "a.toml"))
    slash = head.replace('"short"', '"a/b"') + '["evaluators"."a/b"]\nevaluator = "fake-learner"\n'
    with pytest.raises(StudyConfigError, match=r"evaluators\.a/b: a variant's name"):
        load_study(write_study(slash, "b.toml"))
    taken = head + '[evaluators.fake-learner]\nevaluator = "optimal"\n'
    with pytest.raises(StudyConfigError, match=r"evaluators\.fake-learner: names the registered"):
        plan_tasks(load_study(write_study(taken, "c.toml")), FakeSource())
