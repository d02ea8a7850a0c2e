"""The repairs of ``--fix``: each on a document whose repaired form is known by hand."""

from __future__ import annotations

import json
import os
import re
import shutil
from pathlib import Path

import pytest
import shapely

from terrainkit._data import data_path
from terrainkit.datasets import find_terrain_files, validate_paths
from terrainkit.errors import OutputError
from terrainkit.io import load_terrain
from terrainkit.repair import fix_file, fix_targets, repair_document
from terrainkit.validate import validate_document, validate_file

CHECKS_DIR = Path(__file__).resolve().parent.parent / "data" / "checks"


def collection(*features: dict) -> dict:
    return {"type": "FeatureCollection", "features": list(features)}


def polygon(fid: object, ring: list, **extra: object) -> dict:
    feature = {
        "type": "Feature",
        "properties": {"kind": "obstacle"},
        "geometry": {"type": "Polygon", "coordinates": [ring]},
        **extra,
    }
    if fid is not None:
        feature["id"] = fid
    return feature


def test_an_unclosed_ring_is_closed_and_the_input_left_alone() -> None:
    data = collection(polygon("a", [[100, 0], [104, 0], [104, 4], [100, 4]]))
    original = json.dumps(data)
    fixed, changes = repair_document(data)
    assert json.dumps(data) == original
    assert fixed["features"][0]["geometry"]["coordinates"][0][-1] == [100, 0]
    assert changes == [
        'feature 0 ("a"): closed the exterior ring (appended its first position (100, 0))'
    ]
    assert validate_document(fixed, "fixed") == []


def test_a_bow_tie_becomes_its_two_triangles() -> None:
    # (100,0)-(106,20)-(106,0)-(100,20) crosses itself at (103, 10): two triangles of
    # base 20 and height 3, 30 mm² each.
    data = collection(polygon("tie", [[100, 0], [106, 20], [106, 0], [100, 20], [100, 0]]))
    fixed, changes = repair_document(data)
    assert changes == [
        'feature 0 ("tie"): made the polygon valid (Self-intersection at (103, 10)); '
        "it is now a MultiPolygon of 2 parts"
    ]
    terrain = load_terrain(fixed, name="fixed")
    (geometry,) = terrain.geometries
    assert geometry.geom_type == "MultiPolygon"
    assert [round(p.area, 9) for p in geometry.geoms] == [30.0, 30.0]
    # RFC 7946: exterior rings counter-clockwise.
    assert all(p.exterior.is_ccw for p in geometry.geoms)


def test_make_valid_keeps_only_polygonal_parts() -> None:
    # A square with a spike out to (120, 2): make_valid gives the square and a line.
    ring = [[100, 0], [110, 0], [120, 2], [110, 0], [110, 10], [100, 10], [100, 0]]
    fixed, _ = repair_document(collection(polygon("spike", ring)))
    geometry = shapely.from_geojson(json.dumps(fixed["features"][0]["geometry"]))
    assert geometry.geom_type == "Polygon"
    assert geometry.area == 100.0


def test_obstacles_sharing_an_id_are_merged_into_the_first() -> None:
    data = collection(
        polygon("rock", [[100, 0], [104, 0], [104, 4], [100, 4], [100, 0]]),
        polygon("other", [[200, 0], [201, 0], [201, 1], [200, 0]]),
        polygon("rock", [[102, 0], [106, 0], [106, 4], [102, 4], [102, 0]]),
    )
    fixed, changes = repair_document(data)
    assert changes == ['feature 0 ("rock"): merged features 2 (same id) into it']
    assert [f["id"] for f in fixed["features"]] == ["rock", "other"]
    merged = shapely.from_geojson(json.dumps(fixed["features"][0]["geometry"]))
    assert merged.area == 6 * 4  # the union of two overlapping 4 x 4 squares
    assert validate_document(fixed, "fixed") == []


def test_exact_copies_are_removed() -> None:
    square = polygon(None, [[100, 0], [104, 0], [104, 4], [100, 4], [100, 0]])
    fixed, changes = repair_document(collection(square, square))
    assert changes == ["feature 1: removed it, an exact copy of feature 0"]
    assert len(fixed["features"]) == 1


def test_too_short_rings_are_dropped() -> None:
    hole = [[101, 1], [102, 1], [101, 1]]
    outer = [[100, 0], [104, 0], [104, 4], [100, 4], [100, 0]]
    feature = polygon("a", outer)
    feature["geometry"]["coordinates"].append(hole)
    fixed, changes = repair_document(collection(feature))
    assert changes == ['feature 0 ("a"): dropped the interior ring 1: only 3 positions']
    assert fixed["features"][0]["geometry"]["coordinates"] == [outer]


def test_what_cannot_be_repaired_is_left_for_validation() -> None:
    data = collection(polygon("a", [[100, 0], ["104", 0], [104, 4], [100, 0]]))
    fixed, changes = repair_document(data)
    assert changes == []
    assert fixed == data


def test_fix_file_copies_a_clean_file_byte_for_byte(tmp_path: Path) -> None:
    source = CHECKS_DIR / "ring-unclosed.pass.geojson"
    result = fix_file(source, tmp_path / "copy.geojson")
    assert result.written and result.changes == () and result.remaining == ()
    assert (tmp_path / "copy.geojson").read_bytes() == source.read_bytes()


def test_every_repairable_example_validates_after_fix(tmp_path: Path) -> None:
    repairable = [
        "ring-unclosed",
        "geometry-invalid",
        "id-duplicate",
        "file-encoding",
        "encoding-bom",
        "json-duplicate-key",
    ]
    for code in repairable:
        (source,) = CHECKS_DIR.glob(f"{code}.fail.*")
        target = tmp_path / source.name
        result = fix_file(source, target)
        assert result.changes, code
        assert result.remaining == (), (code, result.remaining)
        assert validate_file(target).problems == (), code


# ------------------------------------------------- --fix OUTDIR never writes over an input


def _inputs(tmp_path: Path) -> Path:
    """A folder of two terrain files, one needing a repair."""
    folder = tmp_path / "in"
    folder.mkdir()
    shutil.copy(CHECKS_DIR / "ring-unclosed.fail.geojson", folder / "a.geojson")
    shutil.copy(CHECKS_DIR / "ring-unclosed.pass.geojson", folder / "b.geojson")
    return folder


def _same_folder(tmp_path: Path, inputs: Path) -> Path:
    return inputs


def _symlink_to_the_folder(tmp_path: Path, inputs: Path) -> Path:
    (tmp_path / "link").symlink_to(inputs, target_is_directory=True)
    return tmp_path / "link"


def _symlink_to_an_input(tmp_path: Path, inputs: Path) -> Path:
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "a.geojson").symlink_to(inputs / "a.geojson")
    return tmp_path / "out"


def _hard_link_to_an_input(tmp_path: Path, inputs: Path) -> Path:
    (tmp_path / "out").mkdir()
    os.link(inputs / "a.geojson", tmp_path / "out" / "a.geojson")
    return tmp_path / "out"


def _symlinked_subfolder(tmp_path: Path, inputs: Path) -> Path:
    (tmp_path / "out" / "deep").mkdir(parents=True)
    (tmp_path / "out" / "deep" / "up").symlink_to(inputs.parent, target_is_directory=True)
    return tmp_path / "out" / "deep" / "up" / "in"


LANDINGS = {
    "the input folder": (_same_folder, "would overwrite an input file"),
    "a symlink to the input folder": (_symlink_to_the_folder, "would overwrite an input file"),
    "a symlink onto an input": (_symlink_to_an_input, "would overwrite an input file"),
    "a hard link of an input": (_hard_link_to_an_input, "would overwrite an input file"),
    "a path through a symlink": (_symlinked_subfolder, "would overwrite an input file"),
    "an input file": (lambda tmp, inputs: inputs / "a.geojson", "is a file, not a folder"),
    "under an input file": (
        lambda tmp, inputs: inputs / "a.geojson" / "deeper",
        "a.geojson is a file, not a folder",
    ),
}


@pytest.mark.parametrize("case", list(LANDINGS))
def test_fix_targets_refuse_every_way_onto_an_input(tmp_path: Path, case: str) -> None:
    inputs = _inputs(tmp_path)
    make, message = LANDINGS[case]
    outdir = make(tmp_path, inputs)
    files = find_terrain_files([inputs])
    with pytest.raises(OutputError, match=f"^--fix {re.escape(str(outdir))}: .*{message}"):
        fix_targets(files, outdir)


@pytest.mark.parametrize("case", list(LANDINGS))
def test_validate_fix_refuses_in_one_line_and_leaves_inputs_alone(
    cli, tmp_path: Path, case: str
) -> None:
    inputs = _inputs(tmp_path)
    before = {p: p.read_bytes() for p in inputs.iterdir()}
    make, message = LANDINGS[case]
    outdir = make(tmp_path, inputs)
    result = cli("validate", inputs, "--fix", outdir)
    assert result.exit_code == 2
    assert result.stdout == ""
    (line,) = result.stderr.splitlines()
    assert line.startswith(f"terrainkit: error: --fix {outdir}: ") and message in line
    assert {p: p.read_bytes() for p in inputs.iterdir()} == before


def test_fix_targets_refuse_a_copy_onto_a_folder(tmp_path: Path) -> None:
    inputs = _inputs(tmp_path)
    (tmp_path / "out" / "a.geojson").mkdir(parents=True)
    with pytest.raises(OutputError, match=r"would land on the folder .*a\.geojson$"):
        fix_targets(find_terrain_files([inputs]), tmp_path / "out")


def test_fix_targets_refuse_a_symlink_loop_in_one_line(cli, tmp_path: Path) -> None:
    inputs = _inputs(tmp_path)
    (tmp_path / "loop").symlink_to(tmp_path / "loop")
    with pytest.raises(OutputError, match="cannot use it for the repaired copies"):
        fix_targets(find_terrain_files([inputs]), tmp_path / "loop")
    result = cli("validate", inputs, "--fix", tmp_path / "loop")
    assert result.exit_code == 2 and len(result.stderr.splitlines()) == 1
    assert "Traceback" not in result.stderr


def test_no_copy_replaces_the_robot_file(cli, tmp_path: Path) -> None:
    # a robot file given under a terrain's name in the output folder is an input too
    inputs = _inputs(tmp_path)
    out = tmp_path / "out"
    out.mkdir()
    robot = out / "a.geojson"
    shutil.copy(data_path("robots", "default.toml"), robot)
    before = robot.read_bytes()
    files = find_terrain_files([inputs])
    with pytest.raises(OutputError, match="would overwrite an input file"):
        fix_targets(files, out, other_inputs=(robot,))
    assert set(fix_targets(files, out).values()) == {out / "a.geojson", out / "b.geojson"}
    result = cli("validate", inputs, "--robot", robot, "--fix", out)
    assert result.exit_code == 2 and "would overwrite an input file" in result.stderr
    assert robot.read_bytes() == before


def test_a_fresh_output_folder_gets_the_inputs_layout(cli, tmp_path: Path) -> None:
    inputs = _inputs(tmp_path)
    out = tmp_path / "new" / "fixed"
    targets = fix_targets(find_terrain_files([inputs]), out)
    assert targets == {
        inputs / "a.geojson": out / "a.geojson",
        inputs / "b.geojson": out / "b.geojson",
    }
    result = cli("validate", inputs, "--fix", out)
    assert result.exit_code == 1  # a.geojson, the input, has an unclosed ring
    assert validate_file(out / "a.geojson").problems == ()
    assert (out / "b.geojson").read_bytes() == (inputs / "b.geojson").read_bytes()


def test_a_copy_that_cannot_be_written_is_said_so_and_the_file_still_validated(
    tmp_path: Path,
) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    source = CHECKS_DIR / "ring-unclosed.fail.geojson"
    result = fix_file(source, blocker / "copy.geojson")
    assert not result.written
    assert result.reason is not None and "cannot write" in result.reason
    assert result.changes  # what the repair would have been is still known
    reports = list(validate_paths([source], fix_to={source: blocker / "copy.geojson"}, jobs=1))
    (report,) = reports
    assert [p.code for p in report.problems] == ["ring-unclosed"]
    assert report.fix is not None and not report.fix.written
