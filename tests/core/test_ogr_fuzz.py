"""Fuzzing the OGR surface (issue 22 item 8): layers written by pyogrio with random NULL, empty
and odd geometries and random CRSs, read by the API and by ``classify`` and ``validate``.

The oracle is worked out from what was drawn, feature by feature (docs/gis.md's table): which
features become obstacles, which are skipped, which are refused, and what the CRS does. The
examples are derived from the test (``derandomize``) and bounded in number. Crashes found this
way are kept as named tests in test_ogr_hostile.py.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

pytest.importorskip("pyogrio")

from terrainkit import read_terrain
from terrainkit.problems import CATALOGUE
from tests.core import ogr_layers as L

#: kind -> (WKB maker, kind field, what the reader makes of it)
KINDS = {
    "polygon": (L.polygon, "obstacle", "obstacle"),
    "triangle": (L.triangle, "obstacle", "obstacle"),
    "curve": (L.circle, "obstacle", "obstacle"),
    "zm": (L.polygon_zm, "obstacle", "obstacle"),
    "polygons": (
        lambda: L.wkt("GEOMETRYCOLLECTION (POLYGON ((100 25, 110 25, 110 35, 100 25)))"),
        "obstacle",
        "obstacle",
    ),
    "null": (lambda: None, "obstacle", "skipped"),
    "empty": (lambda: L.wkt("POLYGON EMPTY"), "obstacle", "refused"),
    "empty-point": (lambda: L.wkt("POINT EMPTY"), "start", "refused"),
    "tin": (L.tin, "obstacle", "refused"),
    "line": (lambda: L.wkt("LINESTRING (0 0, 1 1)"), "obstacle", "refused"),
    "mixed": (
        lambda: L.wkt("GEOMETRYCOLLECTION (POINT (0 0), LINESTRING (0 0, 1 1))"),
        "obstacle",
        "refused",
    ),
    "start": (lambda: L.wkt("POINT (0 0)"), "start", "start"),
    "one-point-start": (lambda: L.wkt("MULTIPOINT ((0 0))"), "start", "start"),
    "two-point-start": (lambda: L.wkt("MULTIPOINT ((0 0), (1 1))"), "start", "refused"),
}
ENG_MM = (
    'ENGCRS["e",EDATUM["d"],CS[Cartesian,2],AXIS["x",east],AXIS["y",north],'
    'LENGTHUNIT["millimetre",0.001]]'
)
KM = 'LOCAL_CS["k",LOCAL_DATUM["t",32767],UNIT["metre",1E3],AXIS["X",EAST],AXIS["Y",NORTH]]'
#: CRS -> what it does: "mm" (read as it is), "start" (needs a start), or the error code
CRSS = {
    None: "mm",
    ENG_MM: "mm",
    "EPSG:32633": "start",
    KM: "start",
    "EPSG:4326": "units-degrees",
    "EPSG:5773": "frame-invalid",
    "EPSG:4978": "frame-invalid",
}


@st.composite
def layers(draw):
    kinds = draw(st.lists(st.sampled_from(sorted(KINDS)), min_size=1, max_size=5))
    crs = draw(st.sampled_from(list(CRSS)))
    driver = draw(st.sampled_from(["GPKG", "FlatGeobuf"]))
    return kinds, crs, driver


def expected(kinds: list[str], crs: str | None) -> tuple[int | None, set[int], str | None]:
    """The obstacles read (``None``: no terrain), the features refused, the frame's error."""
    outcomes = [KINDS[k][2] for k in kinds]
    refused: set[int] = set()
    starts = 0
    for index, outcome in enumerate(outcomes):
        starts += outcome == "start"
        # a refused geometry, or a second start (start-multiple, named at that feature)
        if outcome == "refused" or (outcome == "start" and starts > 1):
            refused.add(index)
    frame = CRSS[crs]
    frame_error = frame if frame not in ("mm", "start") else None
    ok = not refused and frame_error is None and not (frame == "start" and starts == 0)
    return (outcomes.count("obstacle") if ok else None), refused, frame_error


def write(folder: Path, kinds: list[str], crs: str | None, driver: str) -> Path | None:
    if driver == "FlatGeobuf" and any(k in ("null", "empty", "empty-point") for k in kinds):
        driver = "GPKG"  # FlatGeobuf writes no NULL or empty geometry
    suffix = {"GPKG": "gpkg", "FlatGeobuf": "fgb"}[driver]
    path = folder / f"layer.{suffix}"
    geometries = [KINDS[k][0]() for k in kinds]
    return L.write_layer(
        path,
        geometries,
        ids=[f"f{i}" for i in range(len(kinds))],
        kinds=[KINDS[k][1] for k in kinds],
        crs=crs,
        driver=driver,
    )


FUZZ = settings(
    max_examples=40,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)


@FUZZ
@given(layers())
def test_a_random_layer_reads_as_its_features_say(case) -> None:
    kinds, crs, driver = case
    with tempfile.TemporaryDirectory() as folder:
        path = write(Path(folder), kinds, crs, driver)
        reading = read_terrain(path)
    obstacles, refused, frame_error = expected(kinds, crs)
    for problem in reading.problems:
        assert CATALOGUE[problem.code].severity == problem.severity
        assert problem.code != "internal-error", problem
    errors = [p for p in reading.problems if p.severity == "error"]
    if obstacles is None:
        assert reading.terrain is None and errors
    else:
        assert reading.terrain is not None, errors
        assert len(reading.terrain) == obstacles
    if frame_error is not None:
        assert frame_error in {p.code for p in errors}
    else:
        # every refused feature is named, and no other feature is
        named = {p.feature for p in errors if p.feature is not None}
        assert named == refused
    skipped = {i for i, k in enumerate(kinds) if KINDS[k][2] == "skipped"}
    warned = {p.feature for p in reading.problems if p.code == "geometry-missing"}
    assert warned == skipped


@FUZZ
@given(layers())
def test_classify_and_validate_never_crash_on_a_random_layer(cli, case) -> None:
    kinds, crs, driver = case
    with tempfile.TemporaryDirectory() as folder:
        path = write(Path(folder), kinds, crs, driver)
        obstacles, _, _ = expected(kinds, crs)
        classified = cli("classify", str(path))
        validated = cli("validate", str(path))
    for result in (classified, validated):
        assert result.exit_code in (0, 1, 2)
        assert "Traceback" not in result.output + result.stderr
        assert all(line.startswith("terrainkit: ") for line in result.stderr.splitlines())
        assert "internal-error" not in result.output + result.stderr
    if obstacles is None:
        assert classified.exit_code == 2
        errors = [x for x in classified.stderr.splitlines() if x.startswith("terrainkit: error:")]
        assert len(errors) == 1
        assert validated.exit_code == 1
    else:
        assert classified.exit_code in (0, 1)  # read; the path's verdict is the map's
