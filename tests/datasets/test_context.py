"""A map's context travels whole (issue 17 item 3): ``validate --start ... --fix`` judges the
repaired copy from the given start, as ``classify --start`` judges the map.

The map has one 8 mm rock in the left lane, ``x`` 30 to 38, ``y`` 25 to 35 (the default robot's
left lane is ``v`` 20 to 50). By hand: the feet of the start pose stand at the rear of their
workspaces, u = 34 for L1 and R1, -6 for the middle legs, -46 for the rear ones; so

- from a start at (0, 0, heading 0) the rock covers u 30 to 38 and L1's foot (u = 34) is on it:
  ``start-on-obstacle`` naming L1;
- from a start at (-100, 0, 0) the rock lies at u 130 to 138, ahead of every foot: the start is
  free, and the rock is an ordinary small obstacle on the path (8 mm <= max_step 12).

Each file also needs a repair, so that ``--fix`` writes a changed copy and validates it: a UTF-8
byte-order mark (a warning: the file is judged before the fix too) or an unclosed ring (an
error: nothing of the path is judged before the fix).
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import pytest

from terrainkit import MapContext, ParameterError, Robot
from terrainkit.datasets import validate_paths
from terrainkit.repair import fix_file
from terrainkit.validate import validate_file

ROCK = [[30.0, 25.0], [38.0, 25.0], [38.0, 35.0], [30.0, 35.0], [30.0, 25.0]]
ON_ROCK = (0.0, 0.0, 0.0)  # L1's foot at u = 34 is on the rock (u 30 to 38)
FREE = (-100.0, 0.0, 0.0)  # the rock at u 130 to 138, ahead of every foot


def _map(start: tuple[float, float, float], *, closed: bool = True) -> dict[str, Any]:
    ring = ROCK if closed else ROCK[:-1]
    x, y, heading = start
    return {
        "type": "FeatureCollection",
        "features": [
            {
                "type": "Feature",
                "properties": {"kind": "start", "heading": heading},
                "geometry": {"type": "Point", "coordinates": [x, y]},
            },
            {
                "type": "Feature",
                "id": "rock",
                "properties": {},
                "geometry": {"type": "Polygon", "coordinates": [ring]},
            },
        ],
    }


def _write(folder: Path, name: str, data: dict[str, Any], *, bom: bool) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    path.write_bytes((b"\xef\xbb\xbf" if bom else b"") + json.dumps(data).encode())
    return path


def _option(start: tuple[float, float, float]) -> str:
    return ",".join(f"{c:g}" for c in start)


def _error_codes(cli: Any, *args: Any) -> tuple[int, list[str]]:
    result = cli("validate", *args, "--format", "json")
    (report,) = json.loads(result.stdout)["files"]
    return result.exit_code, [p["code"] for p in report["problems"] if p["severity"] == "error"]


# (file start, given --start, is a foot on the rock from the given start)
CASES = {
    "file-start-on-rock-given-start-free": (ON_ROCK, FREE, False),
    "file-start-free-given-start-on-rock": (FREE, ON_ROCK, True),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_validate_start_fix_agrees_with_classify_start_before_and_after(
    cli: Any, tmp_path: Path, case: str
) -> None:
    file_start, given, blocked = CASES[case]
    path = _write(tmp_path / "in", "map.geojson", _map(file_start), bom=True)
    start = _option(given)
    expected = ["start-on-obstacle"] if blocked else []

    classified = cli("classify", path, "--start", start)
    assert classified.exit_code == (1 if blocked else 0)
    assert ("foot L1 stands on rock" in classified.stdout) is blocked

    before_status, before = _error_codes(cli, path, "--start", start)
    assert before == expected
    assert before_status == classified.exit_code

    out = tmp_path / "out"
    fixed = cli("validate", path, "--start", start, "--fix", out)
    assert fixed.exit_code == classified.exit_code
    assert "removed the UTF-8 byte-order mark" in fixed.stdout
    left = re.findall(r"still (\d+) errors?: (.*)", fixed.stdout)
    assert left == ([("1", "start-on-obstacle")] if blocked else [])
    copy = out / "map.geojson"
    assert not copy.read_bytes().startswith(b"\xef\xbb\xbf")

    # the copy, judged again from the same start, and classified from it, say the same
    after_status, after = _error_codes(cli, copy, "--start", start)
    assert (after_status, after) == (before_status, expected)
    assert cli("classify", copy, "--start", start).exit_code == classified.exit_code


@pytest.mark.parametrize("case", sorted(CASES))
def test_a_copy_mended_by_fix_is_judged_from_the_given_start(
    cli: Any, tmp_path: Path, case: str
) -> None:
    """An unclosed ring is an error: the reader builds no terrain and nothing of the path is
    judged before the fix; after it, the copy's path is judged from the given start."""
    file_start, given, blocked = CASES[case]
    path = _write(tmp_path / "in", "map.geojson", _map(file_start, closed=False), bom=False)
    start = _option(given)

    assert _error_codes(cli, path, "--start", start) == (1, ["ring-unclosed"])
    fixed = cli("validate", path, "--start", start, "--fix", tmp_path / "out")
    assert "closed the exterior ring" in fixed.stdout
    left = re.findall(r"still (\d+) errors?: (.*)", fixed.stdout)
    assert left == ([("1", "start-on-obstacle")] if blocked else [])
    copy = tmp_path / "out" / "map.geojson"
    assert cli("classify", copy, "--start", start).exit_code == (1 if blocked else 0)


def test_the_library_passes_the_context_to_the_copy_too(tmp_path: Path) -> None:
    path = _write(tmp_path, "map.geojson", _map(ON_ROCK), bom=True)
    free = MapContext(start=FREE)
    assert validate_file(path, free).problems[0].code == "encoding-bom"
    assert [p.code for p in validate_file(path).problems] == ["encoding-bom", "start-on-obstacle"]
    result = fix_file(path, tmp_path / "copy.geojson", free)
    assert result.written and result.remaining == ()
    (report,) = validate_paths([path], free, fix_to={path: tmp_path / "again.geojson"})
    assert [p.code for p in report.problems] == ["encoding-bom"]
    assert report.fix is not None and report.fix.remaining == ()
    # the robot travels in the same value: with leg centres at 60, 0, -60 mm the feet stand at
    # u = 54, -6 and -66, none on the rock (u 30 to 38), from the file's own start too
    apart = MapContext(Robot(centers=(60.0, 0.0, -60.0)))
    assert [p.code for p in validate_file(path, apart).problems] == ["encoding-bom"]
    result = fix_file(path, tmp_path / "apart.geojson", apart)
    assert result.written and result.remaining == ()


def test_a_context_refuses_what_it_cannot_hold() -> None:
    with pytest.raises(ParameterError, match=r"'robot' parameter of MapContext must be a Robot"):
        MapContext("default")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match=r"'start' parameter of MapContext must be None or"):
        MapContext(start=(0.0, float("nan"), 0.0))
    with pytest.raises(ParameterError, match=r"'start' parameter of MapContext must be None or"):
        MapContext(start=(0.0, 0.0))  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match=r"'layer' parameter of MapContext must be None"):
        MapContext(layer=3)  # type: ignore[arg-type]
    assert MapContext(start=(1, 2, 3)).start == (1.0, 2.0, 3.0)


@pytest.mark.filterwarnings("ignore:'crs' was not provided")  # a local map: no CRS
def test_validate_takes_the_layer_in_the_same_context(cli: Any, tmp_path: Path) -> None:
    """A GeoPackage with two layers: validate needs --layer as classify does, and judges the
    chosen layer from --start; --fix says it repairs GeoJSON only (no OGR text to mend)."""
    gpd = pytest.importorskip("geopandas")
    shapely = pytest.importorskip("shapely")
    path = tmp_path / "two.gpkg"
    for layer, x in (("rocks", 30.0), ("other", 300.0)):
        frame = gpd.GeoDataFrame({"id": [layer]}, geometry=[shapely.box(x, 25, x + 8, 35)])
        frame.to_file(path, layer=layer, driver="GPKG")
    assert _error_codes(cli, path) == (1, ["file-unreadable"])  # 2 layers: which one?
    assert _error_codes(cli, path, "--layer", "rocks") == (1, ["start-on-obstacle"])
    free = _option(FREE)
    assert _error_codes(cli, path, "--layer", "rocks", "--start", free) == (0, [])
    assert cli("classify", path, "--layer", "rocks", "--start", free).exit_code == 0
    fixed = cli("validate", path, "--layer", "rocks", "--fix", tmp_path / "out")
    assert "fix: not repaired (--fix repairs GeoJSON files; this is an OGR source)" in fixed.stdout
