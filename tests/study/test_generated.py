"""Generated terrains inside a study: the set a study file declares, bit for bit, and its hash."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest
from study_fakes import FakeSource

from planner.study import load_study, plan_tasks, run_study
from planner.study.results import classified_terrain, read_terrains
from terrainkit.classify import survey
from terrainkit.errors import StudyConfigError
from terrainkit.io import load_terrain
from terrainkit.robot import default_robot

GENERATED = """
[study]
name = "generated"
actions = [3]
runs = 1
cycles = 5
evaluators = ["fake-learner"]
seed = 0

[[study.generated]]
name = "gen"
count = 4
seed = {seed}
distance = 60
shapes = "any"
small_left = [0, 3]
large_right = [0, 1]
small_right = 1
"""


class Serial:
    """Runs the tasks in this process, in order: the study machinery without a pool."""

    def map_unordered(self, fn, tasks):
        for task in tasks:
            yield task, fn(task)

    def close(self) -> None:
        pass


def generated_bytes(plan) -> dict[str, bytes]:
    return {t.name: t.content for t in plan.terrains}


def test_the_same_seed_gives_the_same_bytes_and_hash(write_study, study_dir: Path) -> None:
    first = plan_tasks(load_study(write_study(GENERATED.format(seed=5), "a.toml")), FakeSource())
    again = plan_tasks(load_study(write_study(GENERATED.format(seed=5), "b.toml")), FakeSource())
    other = plan_tasks(load_study(write_study(GENERATED.format(seed=6), "c.toml")), FakeSource())
    assert [t.name for t in first.terrains] == ["gen-0001", "gen-0002", "gen-0003", "gen-0004"]
    assert generated_bytes(first) == generated_bytes(again)
    assert first.config_hash == again.config_hash
    assert generated_bytes(first) != generated_bytes(other)
    assert first.config_hash != other.config_hash
    # the definition counts too: the same terrains under another declared distance are another
    # study, and so is the same definition under another name
    moved = GENERATED.format(seed=5).replace("distance = 60", "distance = 61")
    assert plan_tasks(load_study(write_study(moved, "d.toml")), FakeSource()).config_hash != (
        first.config_hash
    )
    definition = first.config["generated"]
    assert definition == [
        {
            "name": "gen",
            "count": 4,
            "counts": {
                "small_left": [0, 3],
                "large_left": 0,
                "small_right": 1,
                "large_right": [0, 1],
            },
            "distance": 60.0,
            "shapes": "any",
            "seed": 5,
        }
    ]


def test_the_set_is_what_terrainkit_generate_writes(
    cli, write_study, study_dir: Path, tmp_path: Path
) -> None:
    study = load_study(write_study(GENERATED.format(seed=11)))
    run_study(study, tmp_path / "out", executor=Serial(), source=FakeSource())
    written = tmp_path / "generate"
    result = cli(
        "generate",
        "-o",
        written,
        "--count",
        "4",
        "--seed",
        "11",
        "--distance",
        "60",
        "--shapes",
        "any",
        "--small-left",
        "0-3",
        "--large-right",
        "0-1",
        "--small-right",
        "1",
    )
    assert result.exit_code == 0, result.stderr
    for n in range(1, 5):
        kept = tmp_path / "out" / "terrains" / "generated" / f"gen-{n:04d}.geojson"
        assert kept.read_bytes() == (written / f"terrain-{n:04d}.geojson").read_bytes()


def test_generated_terrains_run_and_are_kept_classified(
    write_study, study_dir: Path, tmp_path: Path
) -> None:
    study = load_study(write_study(GENERATED.format(seed=3)))
    out = tmp_path / "out"
    run_study(study, out, executor=Serial(), source=FakeSource())
    robot = default_robot()
    classified = read_terrains(out)
    assert sorted(classified) == ["gen-0001", "gen-0002", "gen-0003", "gen-0004"]
    for name, document in classified.items():
        source = load_terrain(out / "terrains" / "generated" / f"{name}.geojson")
        expected = survey(source, robot).classify(60.0).counts
        counts = document["terrainkit"]["counts"]
        assert document["terrainkit"]["distance"] == 60.0
        assert document["terrainkit"]["name"] == name
        assert counts == {key: int(expected[key]) for key in counts}
        assert counts["small_right"] == 1 and 0 <= counts["small_left"] <= 3
        assert classified_terrain(out, name).name  # the copy reads back by the one reader


def test_files_and_generated_sets_together(write_study, study_dir: Path) -> None:
    text = GENERATED.format(seed=2).replace(
        'name = "generated"', 'name = "both"\nterrains = ["terrains/paper-1.geojson"]'
    )
    plan = plan_tasks(load_study(write_study(text)), FakeSource())
    assert [t.name for t in plan.terrains] == [
        "paper-1",
        "gen-0001",
        "gen-0002",
        "gen-0003",
        "gen-0004",
    ]
    assert [t.generated for t in plan.terrains] == [None, "gen", "gen", "gen", "gen"]


def test_a_request_the_generator_cannot_place_names_the_set(write_study) -> None:
    text = GENERATED.format(seed=1).replace("large_right = [0, 1]", "large_right = 40")
    with pytest.raises(StudyConfigError, match=r"study\.toml: study\.generated\[0\]: "):
        plan_tasks(load_study(write_study(text)), FakeSource())


@pytest.mark.parametrize(
    ("change", "key"),
    [
        (("count = 4", "count = 0"), "study.generated[0].count"),
        (("count = 4", 'count = "4"'), "study.generated[0].count"),
        (("seed = 5", "seed = -1"), "study.generated[0].seed"),
        (("seed = 5\n", ""), "study.generated[0].seed"),
        (("distance = 60", "distance = 0"), "study.generated[0].distance"),
        (('shapes = "any"', 'shapes = "round"'), "study.generated[0].shapes"),
        (("small_left = [0, 3]", "small_left = [3, 0]"), "study.generated[0].small_left"),
        (("small_left = [0, 3]", "small_left = [0, 1, 2]"), "study.generated[0].small_left"),
        (("small_right = 1", "small_right = -1"), "study.generated[0].small_right"),
        (("small_right = 1", "colour = 1"), "study.generated[0].colour"),
        (('name = "gen"', 'name = "a/b"'), "study.generated[0].name"),
    ],
)
def test_bad_sets_are_refused_naming_the_key(write_study, change, key) -> None:
    old, new = change
    text = GENERATED.format(seed=5)
    assert old in text
    with pytest.raises(StudyConfigError, match=r"study\.toml: " + re.escape(key) + ": "):
        load_study(write_study(text.replace(old, new, 1)))


def test_a_generated_name_may_not_be_a_files_name(write_study, study_dir: Path) -> None:
    shutil.copy(
        study_dir / "terrains" / "paper-1.geojson", study_dir / "terrains" / "gen-0002.geojson"
    )
    text = GENERATED.format(seed=5).replace(
        "[study]\n", '[study]\nterrains = ["terrains/gen-0002.geojson"]\n'
    )
    with pytest.raises(StudyConfigError, match=r"study\.generated: .*'gen-0002'"):
        load_study(write_study(text))


def test_a_generated_terrain_is_named_like_its_file(write_study) -> None:
    plan = plan_tasks(load_study(write_study(GENERATED.format(seed=5))), FakeSource())
    for terrain in plan.terrains:
        assert plan.parsed[terrain.name].name == terrain.name
        assert terrain.source.endswith(f"study.toml: study.generated[0]/{terrain.name}.geojson")
