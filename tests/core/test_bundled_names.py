"""Bundled data by name (issue 21 item 3): ``terrainkit.data`` and every command and the env
taking ``paper-3`` / ``paper`` / ``default`` where they take a file; a real file of that name
wins."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from terrainkit import data, load_terrain
from terrainkit.errors import ParameterError
from tests.core.cli_checks import one_error_line, one_process_error_line, run

REPO_DATA = Path(__file__).resolve().parents[2] / "data"


def test_path_finds_each_kind_by_name_with_or_without_suffix() -> None:
    assert data.path("paper-3").samefile(REPO_DATA / "terrains" / "paper-3.geojson")
    assert data.path("paper-3.geojson").samefile(REPO_DATA / "terrains" / "paper-3.geojson")
    assert data.path("paper").samefile(REPO_DATA / "studies" / "paper.toml")
    assert data.path("default").samefile(REPO_DATA / "robots" / "default.toml")
    # a terrain of the reproduction set, in its subfolder
    nested = REPO_DATA / "terrains" / "reproduction" / "paper-2-07.geojson"
    assert data.path("paper-2-07", kind="terrains").samefile(nested)


def test_listing_is_every_file_of_each_folder() -> None:
    listing = data.listing()
    assert set(listing) == {"terrains", "studies", "robots"}
    kinds = (("terrains", (".geojson", ".asc")), ("studies", (".toml",)), ("robots", (".toml",)))
    for kind, suffixes in kinds:
        on_disk = sorted(
            p.name[: -len(suffix)]
            for suffix in suffixes
            for p in (REPO_DATA / kind).rglob(f"*{suffix}")
        )
        assert listing[kind] == on_disk
        assert data.names(kind) == on_disk
    assert "paper-3" in data.names() and "paper" in data.names()
    assert "paper-3-heights" in data.names("terrains")  # the bundled heightmap


def test_the_bundled_heightmap_is_found_by_name(tmp_path, monkeypatch) -> None:
    heightmap = REPO_DATA / "terrains" / "paper-3-heights.asc"
    assert data.path("paper-3-heights").samefile(heightmap)
    assert data.path("paper-3-heights.asc").samefile(heightmap)
    monkeypatch.chdir(tmp_path)
    assert Path(data.resolve("paper-3-heights", "terrains")).samefile(heightmap)
    proc = run("classify", "paper-3-heights", "--step-height", "2", "--format", "json")
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["terrain"] == str(data.path("paper-3-heights"))
    # without a step height: the reader's one line, naming the bundled file
    line = one_process_error_line(run("classify", "paper-3-heights"))
    assert "paper-3-heights.asc: a heightmap needs a step height" in line


def test_an_unknown_name_or_kind_is_one_error_listing_what_there_is() -> None:
    with pytest.raises(ParameterError) as caught:
        data.path("paper-9")
    message = str(caught.value)
    assert "'paper-9'" in message and "paper-1 paper-2 paper-3" in message
    assert "\n" not in message
    with pytest.raises(ParameterError, match="kinds are terrains, studies, robots"):
        data.path("paper-3", kind="maps")
    with pytest.raises(ParameterError, match="no bundled studies named 'paper-3'"):
        data.path("paper-3", kind="studies")


def test_resolve_prefers_a_real_file_and_leaves_paths_alone(tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert data.resolve("paper-3", "terrains") == data.path("paper-3")
    Path("paper-3").write_text("{}", encoding="utf-8")
    assert data.resolve("paper-3", "terrains") == "paper-3"  # the user's file wins
    assert data.resolve("sub/paper-1", "terrains") == "sub/paper-1"  # a path is a path
    assert data.resolve("-", "terrains") == "-"


def _json(proc) -> dict:
    assert proc.returncode in (0, 1), proc.stderr.decode()
    return json.loads(proc.stdout)


def test_classify_by_name_is_the_bundled_file(tmp_path) -> None:
    by_name = _json(run("classify", "paper-3", "--format", "json"))
    by_path = _json(run("classify", REPO_DATA / "terrains" / "paper-3.geojson", "--format", "json"))
    assert Path(by_name.pop("terrain")).samefile(Path(by_path.pop("terrain")))
    assert by_name == by_path


def test_a_real_file_named_like_a_bundled_terrain_wins(tmp_path) -> None:
    # a file called paper-3 holding paper-1: classify must describe paper-1
    shutil.copy(REPO_DATA / "terrains" / "paper-1.geojson", tmp_path / "paper-3")
    proc = _run_in(tmp_path, "classify", "paper-3", "--format", "json")
    expected = _json(
        run("classify", REPO_DATA / "terrains" / "paper-1.geojson", "--format", "json")
    )
    got = json.loads(proc.stdout)
    assert got["terrain"] == "paper-3"
    assert got["counts"] == expected["counts"]
    assert got["obstacle_counts"] == expected["obstacle_counts"]


def _run_in(folder: Path, *args: str) -> subprocess.CompletedProcess[bytes]:
    root = str(Path(__file__).resolve().parents[2])
    env = {**os.environ, "PYTHONPATH": root + os.pathsep + os.environ.get("PYTHONPATH", "")}
    return subprocess.run(
        [sys.executable, "-m", "terrainkit", *args],
        cwd=folder,
        capture_output=True,
        env=env,
        timeout=120,
        check=False,
    )


def test_plan_and_validate_take_a_bundled_name(cli) -> None:
    named = cli("plan", "paper-2", "-m", "3", "--evaluator", "optimal", "--format", "json")
    path = REPO_DATA / "terrains" / "paper-2.geojson"
    pathed = cli("plan", path, "-m", "3", "--evaluator", "optimal", "--format", "json")
    assert named.exit_code == pathed.exit_code == 0, named.stderr
    a, b = json.loads(named.stdout), json.loads(pathed.stdout)
    assert a["distance"] == b["distance"] and a["actions"] == b["actions"]
    checked = cli("validate", "paper-2", "--format", "json")
    assert checked.exit_code == 0, checked.stderr
    assert "paper-2.geojson" in checked.stdout


def test_robot_by_name_and_an_unknown_name_is_the_missing_file_line(cli) -> None:
    default = cli("classify", "paper-3", "--robot", "default", "--format", "json")
    plain = cli("classify", "paper-3", "--format", "json")
    assert json.loads(default.stdout)["robot"] == json.loads(plain.stdout)["robot"]
    line = one_error_line(cli("classify", "paper-9"))
    assert "paper-9" in line and "no such file" in line


def test_study_takes_a_bundled_study_name(cli, monkeypatch) -> None:
    # the study itself is the study tests' business: here only which file it reads
    import planner.study.config as config

    seen = []

    def load_study(path):
        seen.append(Path(path))
        raise ParameterError("stop here")

    monkeypatch.setattr(config, "load_study", load_study)
    one_error_line(cli("study", "paper", "-o", "unused-out"))
    assert seen and seen[0].samefile(REPO_DATA / "studies" / "paper.toml")


def test_the_env_takes_a_bundled_name() -> None:
    pytest.importorskip("gymnasium")
    from planner.env import HexapodWalkEnv

    terrain = load_terrain(REPO_DATA / "terrains" / "paper-3.geojson")
    env = HexapodWalkEnv("paper-3", m=3)
    assert list(env.model.terrain.ids) == list(terrain.ids)
    assert list(env.model.terrain.ids) != list(HexapodWalkEnv(m=3).model.terrain.ids)
