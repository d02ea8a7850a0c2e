"""The walking model under the one geometric tolerance (``terrainkit.classify.TOLERANCE``): a
foot never stands on or within it of an obstacle's edge; walks and the exact optimum are
unchanged when every vertex moves by less than it, when one obstacle moves by 1e-6 mm, and
after a UTM Shapefile / GeoPackage round trip (issue 16, item 2)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings

import planner
from planner._model_kernel import Ground
from planner.model import WalkingModel
from terrainkit import Robot, classify, load_terrain
from terrainkit.classify import TOLERANCE
from terrainkit.errors import TerrainFileError
from tests.core.test_tolerance import DOCUMENTS, MAPS, jittered, jitters
from tests.planner.test_model_equivalence import KERNELS, assert_same_dynamics, use_kernel

TOL = TOLERANCE
ROBOT = Robot()
A = ("R1", "L2", "R3")
B = ("L1", "R2", "L3")
#: (evaluator, m, seed) of the walks compared.
WALKS = (("tripod", 15, None), ("optimal", 6, None), ("optimal", 9, None), ("optimal", 12, None))


def walks(terrain: Any, cases: tuple[tuple[str, int, int | None], ...] = WALKS) -> list[Any]:
    """``(evaluator, m, distance, actions, advances)`` of each walk in ``cases``."""
    found = []
    for name, m, seed in cases:
        result = planner.get_evaluator(name).evaluate(terrain, ROBOT, m=m, seed=seed)
        found.append((name, m, result.distance, result.actions, result.advances))
    return found


# ------------------------------------------------------------------ the ground


@pytest.mark.parametrize(
    ("start", "end", "blocked"),
    [
        (54 + 0.9 * TOL, 60.0, range(54, 61)),  # tick 54 lies within the tolerance of the start
        (54 + 1.1 * TOL, 60.0, range(55, 61)),
        (54.0, 60 - 0.9 * TOL, range(54, 61)),
        (54.0, 59 + 1.1 * TOL, range(54, 60)),
        (54.5, 59.5, range(55, 60)),  # edges half-way between ticks: as before
    ],
)
def test_a_tick_is_blocked_within_the_tolerance_of_an_interval(start, end, blocked):
    ground = Ground(np.array([start]), np.array([end]), 1.0, origin=0)
    ticks = np.arange(0, 80)
    assert np.flatnonzero(ground.blocked(ticks)).tolist() == list(blocked)
    assert ground.top == blocked[-1] + 1  # the first tick beyond every grown interval
    expected = [t if t not in blocked else blocked[0] - 1 for t in range(80)]
    assert [ground.prev_free(t) for t in range(80)] == expected
    assert ground.dense(80).tolist() == expected  # what the compiled kernel reads


def test_the_grid_ground_at_half_a_millimetre_uses_the_same_tolerance():
    ground = Ground(np.array([27 + 0.9 * TOL]), np.array([30 - 0.9 * TOL]), 0.5, origin=0)
    # Ticks 54..60 are u = 27.0 .. 30.0; both ends are within the tolerance of a tick.
    assert np.flatnonzero(ground.blocked(np.arange(80))).tolist() == list(range(54, 61))


#: Obstacle ends within (0.9) and just beyond (1.1) the tolerance of grid ticks.
NEAR_EDGES = [
    ("left", 44 + 0.9 * TOL, 58 - 0.9 * TOL),
    ("right", 50 - 0.9 * TOL, 55 + 1.1 * TOL),
    ("left", 70 + 1.1 * TOL, 71.5 + 0.9 * TOL),
    ("right", 9 + 0.9 * TOL, 13 - 1.1 * TOL),
]


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("resolution", [1.0, 0.5])
def test_every_kernel_blocks_the_same_near_edge_ticks(make_terrain, kernel, resolution):
    # The three expansions (pure Python, the array kernel, compiled) against the plain
    # transcription of the dynamics, on ground whose edges lie within the tolerance of ticks.
    model = WalkingModel(make_terrain(NEAR_EDGES), ROBOT, resolution=resolution)
    assert_same_dynamics(use_kernel(model, kernel), 100)


# ------------------------------------------------------------------ hand-computed walks


@pytest.mark.parametrize(("offset", "landing"), [(0.9 * TOL, 53.0), (1.1 * TOL, 54.0)])
def test_a_foot_never_lands_within_the_tolerance_of_an_edge(make_terrain, offset, landing):
    # A rock from 54 + offset to 60 covers the front of L1's new LW [46, 58]: L1 lands on the
    # last tick more than the tolerance before it (test_model: at 54 when the rock starts at 55).
    _, second = WalkingModel(make_terrain([("left", 54 + offset, 60)]), ROBOT).walk([A, B])
    assert second.advance == 12.0
    assert second.feet_after[1] == landing


@pytest.mark.parametrize(
    ("end", "advance", "landing"), [(58 - 1.1 * TOL, 12.0, 58.0), (58 - 0.9 * TOL, 1.0, 35.0)]
)
def test_a_crossing_needs_a_free_tick_beyond_the_tolerance(make_terrain, end, advance, landing):
    # A rock from 36 to about 58: L1 (at 34) flies 24 mm to 58 when 58 is more than the
    # tolerance beyond it; otherwise the last free tick is 35, before the rock, and the trunk
    # advances until L1's new LW rear reaches it (l = 35 - 34).
    _, second = WalkingModel(make_terrain([("left", 36, end)]), ROBOT).walk([A, B])
    assert (second.advance, second.feet_after[1]) == (advance, landing)


def test_a_start_foot_within_the_tolerance_of_an_obstacle_is_refused(make_terrain):
    # L3 starts at u = -46: an obstacle ending 0.9 TOL behind it is under the foot.
    with pytest.raises(TerrainFileError, match=r"foot L3 .* stands on obstacle 'rock-0'"):
        WalkingModel(make_terrain([("left", -60, -46 - 0.9 * TOL)]), ROBOT)
    WalkingModel(make_terrain([("left", -60, -46 - 1.1 * TOL)]), ROBOT)  # free


# ------------------------------------------------------------------ one obstacle moved by 1e-6


def shifted(doc: dict[str, Any], fid: str, du: float) -> dict[str, Any]:
    """``doc`` with obstacle ``fid`` moved by ``du`` along x (the walking direction)."""
    moved = json.loads(json.dumps(doc))
    (feature,) = [f for f in moved["features"] if f.get("id") == fid]
    for ring in feature["geometry"]["coordinates"]:
        for vertex in ring:
            vertex[0] += du
    return moved


OPTIMA = (("optimal", 6, None), ("optimal", 9, None), ("optimal", 12, None))


def test_the_reported_defect_one_obstacle_moved_by_a_nanometre():
    # Before the tolerance, rock-02 moved by 1e-6 mm changed the strip's exact optimum at
    # m = 6 (50 -> 51 mm) and m = 9 (78 -> 79): its edge lies on a grid tick. At m = 12 the
    # walker is held at 94 mm by rock-07/rock-08 either way.
    doc = DOCUMENTS["strip"]
    original = walks(load_terrain(doc, name="strip.geojson"), OPTIMA)
    moved = walks(load_terrain(shifted(doc, "rock-02", 1e-6), name="strip.geojson"), OPTIMA)
    assert moved == original


def test_no_obstacle_of_the_strip_moved_by_a_nanometre_changes_a_walk():
    doc = DOCUMENTS["strip"]
    cases = (("tripod", 6, None), ("tripod", 9, None), *OPTIMA)
    original = walks(load_terrain(doc, name="strip.geojson"), cases)
    ids = [f["id"] for f in doc["features"] if f["properties"].get("kind") == "obstacle"]
    for fid in ids:
        for du in (1e-6, -1e-6):
            terrain = load_terrain(shifted(doc, fid, du), name="strip.geojson")
            assert walks(terrain, cases) == original, (fid, du)


# ------------------------------------------------------------------ every vertex jittered


def _check_jitter(name: str, amounts: list[float], cases=WALKS) -> None:
    doc = DOCUMENTS[name]
    original = walks(load_terrain(doc, name=f"{name}.geojson"), cases)
    moved = walks(load_terrain(jittered(doc, amounts), name=f"{name}.geojson"), cases)
    assert moved == original


@settings(max_examples=12, deadline=None, derandomize=True)
@given(amounts=jitters(DOCUMENTS["strip"]))
def test_strip_walks_the_same_under_sub_tolerance_jitter(amounts):
    _check_jitter("strip", amounts)


@settings(max_examples=12, deadline=None, derandomize=True)
@given(amounts=jitters(DOCUMENTS["barrier"]))
def test_barrier_walks_the_same_under_sub_tolerance_jitter(amounts):
    # Every evaluator is stuck at 1 mm before the 24 mm log, jittered or not.
    _check_jitter("barrier", amounts, (*WALKS, ("optimal", 15, None)))


@settings(max_examples=12, deadline=None, derandomize=True)
@given(amounts=jitters(DOCUMENTS["paper-3"]))
def test_paper_3_walks_the_same_under_sub_tolerance_jitter(amounts):
    _check_jitter("paper-3", amounts, (*WALKS, ("optimal", 15, None)))


def test_the_jittered_walks_are_the_documented_ones():
    # What the properties compare is not trivial: on the strip, tripod is stuck at 94 mm after
    # 13 of 15 actions and the optimum at m = 12 is held there too (rock-07 beside rock-08);
    # on the barrier every walk is stuck at 1 mm before the 24 mm log.
    tripod, *_, optimal = walks(load_terrain(MAPS["strip"]))
    assert (tripod[2], len(tripod[3])) == (94.0, 13)
    assert optimal[2] == 94.0
    (barrier,) = walks(load_terrain(MAPS["barrier"]), (("optimal", 15, None),))
    assert barrier[2] == 1.0
    assert len(barrier[3]) < 15


# ------------------------------------------------------------------ a UTM round trip

EAST, NORTH = 500_000.0, 5_500_000.0


@pytest.fixture(scope="module")
def utm_files(tmp_path_factory) -> dict[str, Path]:
    """The strip's obstacles in metres in UTM zone 33N (EPSG:32633), written by geopandas /
    pyogrio as a Shapefile and a GeoPackage: float noise of ~1e-8 mm on every vertex."""
    gpd = pytest.importorskip("geopandas")
    pytest.importorskip("pyogrio")
    frame = gpd.read_file(MAPS["strip"])
    frame = frame[frame["kind"] == "obstacle"].copy()
    frame.geometry = frame.geometry.scale(0.001, 0.001, origin=(0, 0)).translate(EAST, NORTH)
    frame = frame.set_crs("EPSG:32633", allow_override=True)
    folder = tmp_path_factory.mktemp("utm")
    paths = {suffix: folder / f"strip{suffix}" for suffix in (".shp", ".gpkg")}
    for path in paths.values():
        frame.to_file(path)
    return paths


UTM_WALKS = (
    ("tripod", 6, None),
    ("tripod", 15, None),
    ("optimal", 6, None),
    ("optimal", 9, None),
    ("optimal", 12, None),
    ("qlearning", 6, 0),
)


@pytest.mark.parametrize("suffix", [".shp", ".gpkg"])
def test_a_utm_round_trip_classifies_and_walks_as_the_mm_original(utm_files, suffix):
    original = load_terrain(MAPS["strip"])
    utm = load_terrain(utm_files[suffix], start=(EAST, NORTH, 0))
    before, after = classify(original, ROBOT, 260).records, classify(utm, ROBOT, 260).records
    for column in ("ids", "side", "class"):
        assert after[column].tolist() == before[column].tolist()
    for column in ("length", "u_start", "u_end", "enters_at"):
        np.testing.assert_allclose(after[column], before[column], rtol=0, atol=1e-6)
    # The round trip moved the vertices (else this would test nothing) ...
    noise = np.abs(after["u_end"].to_numpy() - before["u_end"].to_numpy()).max()
    assert 0 < noise < 1e-6
    # ... and the walks are the same.
    assert walks(utm, UTM_WALKS) == walks(original, UTM_WALKS)


def test_the_cli_plans_a_utm_shapefile_as_the_mm_original(cli, utm_files):
    start = f"{EAST},{NORTH},0"
    for evaluator in ("tripod", "optimal"):
        args = ("--evaluator", evaluator, "-m", "9", "--format", "json")
        mm = cli("plan", MAPS["strip"], *args)
        utm = cli("plan", utm_files[".shp"], "--start", start, *args)
        assert mm.exit_code == utm.exit_code == 0, utm.stderr
        expected, found = json.loads(mm.stdout), json.loads(utm.stdout)
        for key in ("distance", "actions", "advances"):
            assert found[key] == expected[key], (evaluator, key)
    mm = cli("classify", MAPS["strip"], "--format", "json")
    utm = cli(
        "classify", utm_files[".shp"], "--start", start, "--distance", "260", "--format", "json"
    )
    assert mm.exit_code == utm.exit_code == 0, utm.stderr
    expected, found = json.loads(mm.stdout), json.loads(utm.stdout)
    assert found["counts"] == expected["counts"]
    assert found["passable"] == expected["passable"]
    assert [(o["ids"], o["side"], o["class"]) for o in found["obstacles"]] == [
        (o["ids"], o["side"], o["class"]) for o in expected["obstacles"]
    ]
