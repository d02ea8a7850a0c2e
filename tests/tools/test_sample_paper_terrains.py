"""tools/sample_paper_terrains.py: the held-out terrains meet the fit's constraints, are drawn
without a look at any walk, and a seed fixes their bytes.

The constraints are checked on the bundled files (data/terrains/reproduction) by the library
(classify at Table 3's distances, the opposite-workspace violations, the lengths), with the
checks written for the fitted terrains (tests/core/test_paper_fit.py).
"""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import numpy as np
import pytest

from terrainkit import load_robot, load_terrain
from tests.core.test_paper_fit import check_counts, check_margins, check_no_violation

ROOT = Path(__file__).resolve().parents[2]
TOOL = ROOT / "tools" / "sample_paper_terrains.py"
BUNDLED = ROOT / "data" / "terrains" / "reproduction"


def _tool():
    spec = importlib.util.spec_from_file_location("sample_paper_terrains", TOOL)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


sampler = _tool()
FILES = sorted(BUNDLED.glob("*.geojson"))


def test_the_ensemble_has_at_least_20_terrains_per_paper_terrain_in_a_small_folder():
    names = [p.stem for p in FILES]
    for number in (2, 3):
        assert sum(n.startswith(f"paper-{number}-") for n in names) >= 20
    assert len(names) == 2 * sampler.DEFAULT_COUNT
    assert sum(p.stat().st_size for p in FILES) < 500_000


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.stem)
def test_each_terrain_has_table_2_counts_no_violation_and_the_margins(path):
    terrain = load_terrain(path)
    paper = path.stem.rsplit("-", 1)[0]  # paper-2-07 -> paper-2
    check_counts(terrain, paper)
    check_no_violation(terrain)
    check_margins(terrain)


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.stem)
def test_each_description_names_its_seed_and_the_version(path):
    data = json.loads(path.read_text())
    number, index = (int(x) for x in path.stem.split("-")[1:])
    assert data["name"] == path.stem
    assert f"seed [{sampler.DEFAULT_SEED}, {number}, {index}]" in data["description"]
    assert f"version {sampler.VERSION}," in data["description"]


def test_the_bundled_files_are_what_the_default_seed_writes(tmp_path, capsys):
    """Same seed, same bytes: the tool rewrites every bundled file byte for byte."""
    assert sampler.main(["--write", str(tmp_path)]) == 0
    written = sorted(tmp_path.iterdir())
    assert [p.name for p in written] == [p.name for p in FILES]
    for new, old in zip(written, FILES, strict=True):
        assert new.read_bytes() == old.read_bytes(), new.name


def test_a_file_depends_on_its_seed_alone(tmp_path, capsys):
    """Fewer files per terrain or another run: the first files are the same bytes; another seed
    gives other terrains."""
    a, b, c = (tmp_path / x for x in "abc")
    assert sampler.main(["--count", "2", "--write", str(a)]) == 0
    assert sampler.main(["--count", "2", "--write", str(b)]) == 0
    assert sampler.main(["--count", "2", "--seed", "20", "--write", str(c)]) == 0
    for name in ("paper-2-01", "paper-2-02", "paper-3-01", "paper-3-02"):
        data = (a / f"{name}.geojson").read_bytes()
        assert (
            data
            == (b / f"{name}.geojson").read_bytes()
            == (BUNDLED / f"{name}.geojson").read_bytes()
        )
        other = json.loads((c / f"{name}.geojson").read_text())
        assert other["features"] != json.loads(data)["features"], name


def test_no_walk_is_looked_at(tmp_path, monkeypatch, capsys):
    """The sampler selects by geometry only: with the walking model's optimum and the model
    itself made to fail, it still writes the same terrains."""

    def refuse(*args, **kwargs):
        raise AssertionError("the sampler evaluated a walk")

    monkeypatch.setattr(sampler.fit, "optimal_values", refuse)
    monkeypatch.setattr(sampler.fit, "WalkingModel", refuse)
    assert sampler.main(["--count", "1", "--write", str(tmp_path)]) == 0
    for name in ("paper-2-01", "paper-3-01"):
        written = (tmp_path / f"{name}.geojson").read_bytes()
        assert written == (BUNDLED / f"{name}.geojson").read_bytes()


def test_a_draw_that_breaks_a_constraint_is_refused():
    """Paper-2's first two small left obstacles (both entering by D = 24) on the same ticks
    overlap: the fit's filter refuses the draw, and so does the sampler."""
    robot = load_robot()
    spec = sampler.fit.fitted_spec(2, robot)
    rng = np.random.default_rng(0)
    placement = [sampler.draw_slot(slot, rng) for slot in spec.slots]
    small_left = [i for i, s in enumerate(spec.slots) if (s.side, s.kind) == ("left", "small")]
    first, second = small_left[:2]
    assert spec.slots[first].window == spec.slots[second].window == 1
    placement[second] = placement[first]
    assert sampler.fit.placement_problem(spec, tuple(placement)) == "too close to its neighbour"
    assert not sampler.passes(spec, tuple(placement), robot)


def test_count_must_be_positive():
    with pytest.raises(SystemExit) as raised:
        sampler.main(["--count", "0"])
    assert raised.value.code == 2


def test_the_reproduction_study_runs_every_held_out_terrain_with_the_paper_studys_settings():
    """data/studies/reproduction.toml: the fitted two and every bundled held-out file, the exact
    optimum and the learner with data/studies/paper.toml's parameters, cycles and seed."""
    from planner.study.config import load_study

    studies = ROOT / "data" / "studies"
    study = load_study(studies / "reproduction.toml")
    paper = load_study(studies / "paper.toml")
    terrains = ROOT / "data" / "terrains"
    expected = [terrains / "paper-2.geojson", terrains / "paper-3.geojson", *FILES]
    assert list(study.terrains) == [p.resolve() for p in expected]
    assert study.actions == (3, 6, 9, 12, 15)
    assert set(study.evaluators) == {"optimal", "qlearning"}
    assert (study.cycles, study.seed, study.robot) == (paper.cycles, paper.seed, paper.robot)
    assert study.params["qlearning"] == paper.params["qlearning"]
    assert study.runs >= 1
