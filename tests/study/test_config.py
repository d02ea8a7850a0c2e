"""Study files: the keys of issue #4, paths relative to the file, globs, and refusals."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from study_fakes import SMALL

from planner.study import load_study, plan_tasks
from terrainkit.errors import StudyConfigError


def test_small_study_reads_with_globs_relative_to_the_file(write_study, study_dir: Path) -> None:
    study = load_study(write_study(SMALL))
    assert study.name == "small"
    assert [p.name for p in study.terrains] == [f"paper-{n}.geojson" for n in (1, 2, 3)]
    assert all(p.parent == (study_dir / "terrains").resolve() for p in study.terrains)
    assert (study.actions, study.runs, study.cycles, study.seed) == ((3, 6), 3, 20, 7)
    assert study.evaluators == ("fake-learner",)
    assert study.robot is None


def test_bundled_paper_study_is_the_papers_grid() -> None:
    from terrainkit._data import data_path

    study = load_study(data_path("studies", "paper.toml"))
    assert [p.stem for p in study.terrains] == ["paper-1", "paper-2", "paper-3"]
    assert study.actions == (3, 6, 9, 12, 15)
    assert (study.runs, study.cycles) == (10, 2500)
    assert study.robot is not None and study.robot.name == "default.toml"


def test_name_defaults_to_the_file_stem(write_study) -> None:
    text = SMALL.replace('name = "small"\n', "")
    assert load_study(write_study(text, "my-study.toml")).name == "my-study"


@pytest.mark.parametrize(
    ("change", "key"),
    [
        (("seed = 7", "seed = 7\ncolour = 1"), "study.colour"),
        (("[study]", "tilt = 3\n[study]"), "tilt"),
        (("runs = 3", "runs = 0"), "study.runs"),
        (("runs = 3", "runs = 2.5"), "study.runs"),
        (("runs = 3", "runs = true"), "study.runs"),
        (("cycles = 20", 'cycles = "many"'), "study.cycles"),
        (("seed = 7", "seed = -1"), "study.seed"),
        (("actions = [3, 6]", "actions = []"), "study.actions"),
        (("actions = [3, 6]", "actions = [3, 0]"), "study.actions"),
        (("actions = [3, 6]", "actions = [3, 3]"), "study.actions"),
        (("actions = [3, 6]", 'actions = "3"'), "study.actions"),
        (('evaluators = ["fake-learner"]', "evaluators = []"), "study.evaluators"),
        (
            ('evaluators = ["fake-learner"]', 'evaluators = ["fake-learner", "fake-learner"]'),
            "study.evaluators",
        ),
        (('name = "small"', "name = 3"), "study.name"),
        (
            ('terrains = ["terrains/paper-*.geojson"]', 'terrains = ["terrains/none-*.geojson"]'),
            "study.terrains",
        ),
        (
            ('terrains = ["terrains/paper-*.geojson"]', 'terrains = ["terrains/missing.geojson"]'),
            "study.terrains",
        ),
        (('terrains = ["terrains/paper-*.geojson"]', "terrains = []"), "study.terrains"),
        (('name = "small"', 'name = "small"\nrobot = "robots/none.toml"'), "study.robot"),
    ],
)
def test_bad_values_are_refused_naming_the_key(write_study, change, key) -> None:
    old, new = change
    assert old in SMALL
    path = write_study(SMALL.replace(old, new, 1))
    with pytest.raises(StudyConfigError, match=r"study\.toml: " + re.escape(key) + ": "):
        load_study(path)


def test_missing_table_and_keys(write_study) -> None:
    with pytest.raises(StudyConfigError, match=r"study: missing \[study\] table"):
        load_study(write_study("[evaluators]\n"))
    with pytest.raises(StudyConfigError, match=r"study\.actions: missing"):
        load_study(write_study(SMALL.replace("actions = [3, 6]\n", "")))
    with pytest.raises(StudyConfigError, match=r"study\.evaluators: missing"):
        load_study(write_study(SMALL.replace('evaluators = ["fake-learner"]\n', "")))


def test_unreadable_files(tmp_path: Path, write_study) -> None:
    with pytest.raises(StudyConfigError, match="no such file"):
        load_study(tmp_path / "absent.toml")
    with pytest.raises(StudyConfigError, match="not valid TOML"):
        load_study(write_study("[study\n"))


def test_parameter_tables(write_study, source) -> None:
    with pytest.raises(StudyConfigError, match=r"evaluators\.tabu: not in study\.evaluators"):
        load_study(write_study(SMALL + "[evaluators.tabu]\nx = 1\n"))
    with pytest.raises(StudyConfigError, match=r"evaluators\.fake-learner\.cycles: set learning"):
        load_study(write_study(SMALL + "[evaluators.fake-learner]\ncycles = 5\n"))
    study = load_study(write_study(SMALL + "[evaluators.fake-learner]\nwobble = 1\n"))
    with pytest.raises(StudyConfigError, match=r"evaluators\.fake-learner: .*wobble"):
        plan_tasks(study, source)
    study = load_study(write_study(SMALL + "[evaluators.fake-learner]\ndelay = -1\n"))
    with pytest.raises(StudyConfigError, match=r"evaluators\.fake-learner: The 'delay' parameter"):
        plan_tasks(study, source)


def test_terrains_sharing_a_name_are_refused(write_study, study_dir: Path) -> None:
    (study_dir / "other").mkdir()
    (study_dir / "other" / "paper-1.geojson").write_bytes(
        (study_dir / "terrains" / "paper-1.geojson").read_bytes()
    )
    text = SMALL.replace(
        '["terrains/paper-*.geojson"]', '["terrains/paper-1.geojson", "other/*.geojson"]'
    )
    with pytest.raises(StudyConfigError, match="share the name 'paper-1'"):
        load_study(write_study(text))


def test_bundled_complexity_study_declares_its_generated_terrains() -> None:
    from planner.study.config import COUNT_KEYS
    from terrainkit._data import data_path

    study = load_study(data_path("studies", "complexity.toml"))
    assert study.terrains == ()
    assert sum(s.count for s in study.generated) >= 200
    assert study.actions == (6, 9, 12, 15) and study.runs == 5
    assert study.evaluators == ("qlearning", "optimal") and study.params == {}
    assert len({s.seed for s in study.generated}) == len(study.generated)
    # flat to crowded: a flat set, and sets reaching 4 large obstacles a side and 16 small ones
    highest = {key: max(_top(s.counts[key]) for s in study.generated) for key in COUNT_KEYS}
    assert any(all(_top(v) == 0 for v in s.counts.values()) for s in study.generated)
    assert highest == {"small_left": 16, "large_left": 4, "small_right": 16, "large_right": 4}


def _top(value) -> int:
    return value[1] if isinstance(value, tuple) else value


def test_bundled_sensitivity_study_is_every_reading_of_the_model() -> None:
    import itertools

    from terrainkit._data import data_path

    study = load_study(data_path("studies", "sensitivity.toml"))
    assert [p.stem for p in study.terrains] == ["paper-1", "paper-2", "paper-3"]
    assert study.actions == (3, 6, 9, 12, 15) and (study.runs, study.cycles) == (30, 2500)
    # three seed blocks of 10 runs: the default chosen on block 0, reported on blocks 1-2
    assert study.replicates == 3
    variants = [name for name in study.evaluators if name != "optimal"]
    assert {study.base(name) for name in variants} == {"qlearning"}
    readings = {
        (
            study.params[n]["reward_unit"],
            study.params[n]["temperature_schedule"],
            study.params[n]["beta"],
        )
        for n in variants
    }
    assert readings == set(itertools.product(("m", "mm"), ("state", "cycle"), (0.9, 0.99)))
    assert len(variants) == 8
    for name in variants:
        unit, schedule, beta = (
            study.params[name][k] for k in ("reward_unit", "temperature_schedule", "beta")
        )
        assert name == f"q-{unit}-{schedule}-b{round(beta * 100)}"
