"""``terrainkit validate`` through the CLI: folders, output, exit codes, parallelism, --fix."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from terrainkit._data import data_path
from terrainkit.datasets import find_terrain_files
from terrainkit.validate import validate_file

CHECKS_DIR = Path(__file__).resolve().parent.parent / "data" / "checks"
GOOD = CHECKS_DIR / "ring-unclosed.pass.geojson"

BAD = {
    "ring-unclosed.fail.geojson": "ring-unclosed",
    "opposite-workspace.fail.geojson": "opposite-workspace",
    "json-invalid.fail.json": "json-invalid",
    "file-encoding.fail.geojson": "file-encoding",
}
WARNED = {"obstacle-overlap.fail.geojson": "obstacle-overlap"}


@pytest.fixture
def mixed(tmp_path: Path) -> Path:
    """A folder tree of 3 good files, 1 with a warning and 4 bad ones, plus files to skip."""
    folder = tmp_path / "mixed"
    (folder / "sub" / "deeper").mkdir(parents=True)
    shutil.copy(GOOD, folder / "good-1.geojson")
    shutil.copy(GOOD, folder / "sub" / "good-2.json")
    shutil.copy(
        CHECKS_DIR / "opposite-workspace.pass.geojson", folder / "sub" / "deeper" / "c.geojson"
    )
    for name in BAD:
        shutil.copy(CHECKS_DIR / name, folder / "sub" / name)
    for name in WARNED:
        shutil.copy(CHECKS_DIR / name, folder / name)
    (folder / "notes.txt").write_text("not a terrain")
    (folder / "sub" / "study.toml").write_text("name = 'x'\n")
    shutil.copy(data_path("schema", "terrain.schema.json"), folder / "terrain.schema.json")
    return folder


def test_a_mixed_folder_reports_exactly_the_bad_files(cli, mixed: Path) -> None:
    result = cli("validate", mixed, "--format", "json")
    assert result.exit_code == 1
    report = json.loads(result.stdout)
    by_name = {Path(f["path"]).name: f for f in report["files"]}
    assert sorted(by_name) == sorted(["good-1.geojson", "good-2.json", "c.geojson", *BAD, *WARNED])
    invalid = {name for name, f in by_name.items() if not f["valid"]}
    assert invalid == set(BAD)
    for name, code in {**BAD, **WARNED}.items():
        assert code in [p["code"] for p in by_name[name]["problems"]]
    for name in ("good-1.geojson", "good-2.json", "c.geojson"):
        assert by_name[name]["problems"] == []
    assert report["summary"] == {"files": 8, "valid": 4, "errors": 4, "warnings": 1}


def test_json_shape_is_exactly_the_documented_one(cli) -> None:
    result = cli("validate", CHECKS_DIR / "id-duplicate.fail.geojson", "--format", "json")
    report = json.loads(result.stdout)
    assert list(report) == ["files", "summary"]
    (entry,) = report["files"]
    assert list(entry) == ["path", "valid", "problems"]
    assert entry["problems"] == [
        {
            "code": "id-duplicate",
            "severity": "error",
            "message": 'id "rock-1" is also the id of feature 1; records and violations name '
            "obstacles by id",
            "feature": 2,
            "id": "rock-1",
        }
    ]
    assert list(report["summary"]) == ["files", "valid", "errors", "warnings"]


def test_text_output_lists_every_file_and_problem(cli) -> None:
    bad = CHECKS_DIR / "ring-unclosed.fail.geojson"
    result = cli("validate", bad, GOOD)
    assert result.exit_code == 1
    lines = result.stdout.splitlines()
    assert lines[0] == f"{bad}: INVALID (1 error, 0 warnings)"
    assert lines[1].split()[:4] == ["error", "ring-unclosed", "feature", "1"]
    assert '("rock-1"): exterior ring is not closed' in lines[1]
    assert lines[2] == f"{GOOD}: valid"
    assert lines[3] == "2 files: 1 valid, 1 invalid; 1 error, 0 warnings"
    assert result.stderr == ""


def test_exit_codes_and_strict(cli) -> None:
    warned = CHECKS_DIR / "obstacle-overlap.fail.geojson"
    assert cli("validate", GOOD).exit_code == 0
    assert cli("validate", warned).exit_code == 0
    strict = cli("validate", warned, "--strict", "--format", "json")
    assert strict.exit_code == 1
    assert json.loads(strict.stdout)["files"][0]["valid"] is False
    assert cli("validate", CHECKS_DIR / "ring-unclosed.fail.geojson").exit_code == 1


@pytest.mark.parametrize(
    "args",
    [
        (),  # no PATH
        ("no/such/folder",),
        (str(GOOD), "--format", "xml"),
        (str(GOOD), "--distance", "-1"),
        (str(GOOD), "--robot", "no-such-robot.toml"),
    ],
)
def test_usage_errors_exit_2_with_one_line(cli, args) -> None:
    result = cli("validate", *args)
    assert result.exit_code == 2
    assert "Traceback" not in result.stderr
    assert result.stdout == ""


def test_a_folder_without_terrain_files_is_a_usage_error(cli, tmp_path: Path) -> None:
    (tmp_path / "notes.txt").write_text("no terrain here")
    result = cli("validate", tmp_path)
    assert result.exit_code == 2
    assert "no terrain files (*.geojson, *.json)" in result.stderr


def test_robot_and_distance_options_reach_the_path_checks(cli, tmp_path: Path) -> None:
    bad = CHECKS_DIR / "impassable-on-path.fail.geojson"
    assert cli("validate", bad, "--distance", "13").exit_code == 0
    assert cli("validate", bad, "--distance", "14").exit_code == 1
    robot = tmp_path / "long.toml"
    robot.write_text('name = "long"\nmax_step = 16.0\nmax_crossing = 32.0\n')
    assert cli("validate", bad, "--robot", robot).exit_code == 0


def test_parallel_output_equals_serial_output(cli, mixed: Path) -> None:
    serial = cli("validate", mixed, "--format", "json", "-j", "1")
    parallel = cli("validate", mixed, "--format", "json", "-j", "2")
    assert parallel.exit_code == serial.exit_code == 1
    assert parallel.stdout == serial.stdout


def test_folders_are_searched_recursively_and_sorted(mixed: Path) -> None:
    files = find_terrain_files([mixed, mixed / "good-1.geojson"])
    names = [str(p.relative_to(mixed)) for p in files]
    assert names == sorted(names)
    assert "terrain.schema.json" not in names and "notes.txt" not in names
    assert len(names) == 8  # the file given again is not validated twice


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_fix_writes_repaired_copies_that_validate(
    cli, mixed: Path, tmp_path: Path, jobs: str
) -> None:
    before = {p: p.read_bytes() for p in mixed.rglob("*") if p.is_file()}
    out = tmp_path / "fixed"
    result = cli("validate", mixed, "--fix", out, "-j", jobs)
    assert result.exit_code == 1  # the inputs are what is reported
    assert {p: p.read_bytes() for p in mixed.rglob("*") if p.is_file()} == before
    assert "closed the exterior ring (appended its first position (10, 25))" in result.stdout
    assert "re-encoded as UTF-8 (it was UTF-16 LE)" in result.stdout
    assert "not repaired (not valid JSON" in result.stdout
    # Unchanged files are copied byte for byte, at the same relative place.
    assert (out / "good-1.geojson").read_bytes() == (mixed / "good-1.geojson").read_bytes()
    assert not (out / "sub" / "json-invalid.fail.json").exists()
    fixed = out / "sub" / "ring-unclosed.fail.geojson"
    assert validate_file(fixed).problems == ()
    again = cli("validate", out / "sub" / "file-encoding.fail.geojson")
    assert again.exit_code == 0
    # opposite-workspace is not a repair --fix can make: the copy still reports it.
    assert "still 1 error: opposite-workspace" in result.stdout


def test_fix_refuses_to_overwrite_inputs(cli, tmp_path: Path) -> None:
    target = tmp_path / "a.geojson"
    shutil.copy(CHECKS_DIR / "ring-unclosed.fail.geojson", target)
    before = target.read_bytes()
    result = cli("validate", target, "--fix", tmp_path)
    assert result.exit_code == 2
    assert "would overwrite an input file" in result.stderr
    assert target.read_bytes() == before


def test_fix_in_json_mode_keeps_stdout_pure_json(cli, tmp_path: Path) -> None:
    bad = CHECKS_DIR / "ring-unclosed.fail.geojson"
    result = cli("validate", bad, "--fix", tmp_path / "out", "--format", "json")
    report = json.loads(result.stdout)
    assert report["summary"]["errors"] == 1
    assert "closed the exterior ring" in result.stderr


def test_bundled_terrains_have_no_problem_at_all() -> None:
    files = find_terrain_files([data_path()])
    assert {p.name for p in files} >= {"paper-1.geojson", "paper-2.geojson", "paper-3.geojson"}
    for path in files:
        assert validate_file(path).problems == (), path


def test_bundled_data_validates_clean(cli) -> None:
    result = cli("validate", data_path(), "--strict", "--format", "json")
    assert result.exit_code == 0
    report = json.loads(result.stdout)
    assert report["summary"]["errors"] == report["summary"]["warnings"] == 0
    assert all(f["valid"] for f in report["files"])


def test_the_exact_table_2_terrain_fails_only_the_opposite_workspace_check(cli) -> None:
    exact = CHECKS_DIR.parent / "paper-3-table2.geojson"
    report = validate_file(exact)
    assert {p.code for p in report.problems} == {"opposite-workspace"}
    assert cli("validate", exact, "--distance", "53").exit_code == 0
