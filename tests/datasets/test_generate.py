"""``terrainkit generate``: exact counts, walkability, seeds, refusals, the CLI."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from terrainkit.classify import survey
from terrainkit.context import MapContext
from terrainkit.errors import ParameterError
from terrainkit.generate import COUNT_KEYS, dumps_terrain, generate_terrain, generate_terrains
from terrainkit.io import load_terrain
from terrainkit.robot import Robot
from terrainkit.validate import validate_document

DEFAULT = Robot()
#: A robot with clearance and other proportions: the generator must not assume the default one.
OTHER = Robot(
    max_step=10, max_crossing=15, foot_clearance=0.5, inner=15, outer=35, centers=(30, 5, -20)
)


def check_walkable(data: dict, robot: Robot, counts: dict, distance: float) -> None:
    """The generator's promises, checked on the real classification of the written terrain."""
    terrain = load_terrain(json.loads(dumps_terrain(data)), name="generated")
    measured = survey(terrain, robot)
    intervals = measured.intervals
    result = measured.classify(distance)
    assert {k: result.counts[k] for k in COUNT_KEYS} == counts
    assert result.counts["impassable_left"] == result.counts["impassable_right"] == 0
    assert result.violations == () and result.passable
    assert measured.start_conflicts == ()
    s = robot.max_step
    records = result.records
    # Every obstacle interval of the terrain is on the path (none is wasted beyond it).
    assert len(records) == len(intervals.left) + len(intervals.right)
    for side in ("left", "right"):
        rows = records[records["side"] == side].sort_values("u_start")
        gaps = rows["u_start"].to_numpy()[1:] - rows["u_end"].to_numpy()[:-1]
        large_next = (rows["class"].to_numpy()[1:] == "large") | (
            rows["class"].to_numpy()[:-1] == "large"
        )
        # a foot can stand between small obstacles; a large one has max_step free on each side
        assert (gaps[~large_next] >= s / 4 - 1e-6).all()
        assert (gaps[large_next] >= s - 1e-6).all()
    big_left = records[(records["side"] == "left") & (records["class"] == "large")]
    big_right = records[(records["side"] == "right") & (records["class"] == "large")]
    for a, b in zip(big_left["u_start"], big_left["u_end"], strict=True):
        for c, d in zip(big_right["u_start"], big_right["u_end"], strict=True):
            assert c - b > s or a - d > s  # never in one pair's workspaces at once


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    small_left=st.integers(0, 5),
    large_left=st.integers(0, 2),
    small_right=st.integers(0, 5),
    large_right=st.integers(0, 2),
    distance=st.floats(60, 240),
    seed=st.integers(0, 2**32 - 1),
    shapes=st.sampled_from(["rect", "convex", "any"]),
)
def test_generated_terrains_classify_to_exactly_the_requested_counts(
    small_left, large_left, small_right, large_right, distance, seed, shapes
) -> None:
    counts = dict(zip(COUNT_KEYS, (small_left, large_left, small_right, large_right), strict=True))
    data = generate_terrain(DEFAULT, **counts, distance=distance, seed=seed, shapes=shapes)
    check_walkable(data, DEFAULT, counts, distance)
    assert validate_document(data, "generated", MapContext(DEFAULT)) == []


@settings(max_examples=15, deadline=None)
@given(
    counts=st.tuples(st.integers(0, 4), st.integers(0, 1), st.integers(0, 4), st.integers(0, 1)),
    seed=st.integers(0, 10**6),
)
def test_other_robots_with_foot_clearance_get_exact_counts(counts, seed) -> None:
    wanted = dict(zip(COUNT_KEYS, counts, strict=True))
    data = generate_terrain(OTHER, **wanted, distance=150, seed=seed)
    check_walkable(data, OTHER, wanted, 150)
    assert validate_document(data, "generated", MapContext(OTHER)) == []


def walking_model_reaches(terrain, robot: Robot, distance: float, cap: int = 100_000) -> bool:
    """Whether the planner's walking model can carry the trunk to ``distance`` (best-first)."""
    import heapq

    from planner import WalkingModel

    model = WalkingModel(terrain, robot)
    seen = {model.start}
    frontier = [(-model.trunk(model.start), model.start)]
    while frontier and len(seen) < cap:
        trunk, state = heapq.heappop(frontier)
        if -trunk >= distance:
            return True
        for successor in model.transitions(state)[1]:
            if successor not in seen:
                seen.add(successor)
                heapq.heappush(frontier, (-model.trunk(successor), successor))
    return False


@settings(max_examples=25, deadline=None)
@given(
    counts=st.tuples(st.integers(0, 6), st.integers(0, 2), st.integers(0, 6), st.integers(0, 2)),
    distance=st.floats(40, 200),
    seed=st.integers(0, 10**6),
    robot=st.sampled_from(
        [DEFAULT, Robot(max_step=10, max_crossing=15), Robot(foot_clearance=0.5)]
    ),
)
def test_generated_terrains_are_walkable_by_the_planner_model(
    counts, distance, seed, robot
) -> None:
    # Terrains drawn by the first rules alone (gaps, free ground around large obstacles) had one
    # in three deadlocked for the planner: a foot behind an obstacle holding the trunk back
    # while another leg needed the trunk further on to cross its own (see _deadlocks).
    wanted = dict(zip(COUNT_KEYS, counts, strict=True))
    try:
        data = generate_terrain(robot, **wanted, distance=distance, seed=seed)
    except ParameterError:
        return  # a dense request the placement could not meet; refusals are tested apart
    terrain = load_terrain(data, name="generated")
    assert walking_model_reaches(terrain, robot, distance)


def test_same_seed_same_bytes_other_seed_other_terrain() -> None:
    args = dict(small_left=3, large_left=1, small_right=2, large_right=1, distance=140)
    first = dumps_terrain(generate_terrain(seed=11, **args))
    assert dumps_terrain(generate_terrain(seed=11, **args)) == first
    assert dumps_terrain(generate_terrain(seed=12, **args)) != first


def test_the_start_carries_the_distance_and_obstacles_have_ids_and_heights() -> None:
    data = generate_terrain(small_left=2, large_right=1, distance=90, seed=5)
    start, *obstacles = data["features"]
    assert start["geometry"]["coordinates"] == [0.0, 0.0]
    assert start["properties"] == {"kind": "start", "heading": 0.0, "distance": 90.0}
    assert [f["id"] for f in obstacles] == ["rock-1", "rock-2", "rock-3"]
    assert all(2 <= f["properties"]["height"] <= 30 for f in obstacles)


def test_shapes_rect_are_rectangles() -> None:
    data = generate_terrain(small_left=3, small_right=3, distance=100, seed=2, shapes="rect")
    for feature in data["features"][1:]:
        (ring,) = feature["geometry"]["coordinates"]
        assert len(ring) == 5
        assert len({x for x, _ in ring}) == 2 and len({y for _, y in ring}) == 2


def test_impossible_requests_are_refused_with_the_reason() -> None:
    # Section for D = 10: u in [-46, 56], 102 mm. 30 small obstacles need at least
    # 30 x 3 (length) + 29 x 3 (gaps) + 1.5 (off the rear foot) = 178.5 mm.
    with pytest.raises(
        ParameterError,
        match=r"cannot fit 30 small and 0 large obstacles on the "
        r"left side within distance 10: the path section u in \[-46, 56\] is 102 "
        r"mm long, but they need at least 178.5 mm",
    ):
        generate_terrain(small_left=30, distance=10, seed=0)
    with pytest.raises(ParameterError, match="no two large obstacles on opposite sides"):
        generate_terrain(large_left=3, large_right=3, distance=20, seed=0)
    with pytest.raises(
        ParameterError, match="'small_left' parameter of generate_terrain must be an int"
    ):
        generate_terrain(small_left=-1)
    with pytest.raises(ParameterError, match="'shapes' parameter"):
        generate_terrain(shapes="round")  # type: ignore[arg-type]


def test_generate_terrains_children_and_ranges() -> None:
    terrains = list(generate_terrains(6, counts={"small_left": (0, 3)}, distance=60, seed=9))
    assert len(terrains) == 6
    again = [
        dumps_terrain(t)
        for t in generate_terrains(6, counts={"small_left": (0, 3)}, distance=60, seed=9)
    ]
    assert [dumps_terrain(t) for t in terrains] == again
    drawn = {len(t["features"]) - 1 for t in terrains}
    assert drawn <= {0, 1, 2, 3} and len(drawn) > 1
    with pytest.raises(ParameterError, match="range"):
        next(generate_terrains(1, counts={"small_left": (3, 1)}))


# CLI


def test_cli_writes_one_terrain_and_classify_agrees(cli, tmp_path: Path) -> None:
    out = tmp_path / "t.geojson"
    result = cli(
        "generate",
        "-o",
        out,
        "--small-left",
        "3",
        "--large-right",
        "1",
        "--distance",
        "100",
        "--seed",
        "4",
    )
    assert result.exit_code == 0, result.stderr
    assert "(seed 4)" in result.stderr
    classified = cli("classify", out, "--format", "json")
    assert classified.exit_code == 0
    counts = json.loads(classified.stdout)["counts"]
    assert counts == {
        "small_left": 3,
        "large_left": 0,
        "small_right": 0,
        "large_right": 1,
        "impassable_left": 0,
        "impassable_right": 0,
    }
    assert cli("validate", out, "--strict").exit_code == 0


def test_cli_same_seed_same_bytes_and_count_folder(cli, tmp_path: Path) -> None:
    args = ("--small-left", "2", "--small-right", "1-3", "--seed", "7")
    assert cli("generate", "-o", tmp_path / "a.geojson", *args).exit_code == 0
    assert cli("generate", "-o", tmp_path / "b.geojson", *args).exit_code == 0
    assert (tmp_path / "a.geojson").read_bytes() == (tmp_path / "b.geojson").read_bytes()
    result = cli("generate", "-o", tmp_path / "many", "--count", "12", *args)
    assert result.exit_code == 0
    files = sorted((tmp_path / "many").iterdir())
    assert [f.name for f in files] == [f"terrain-{k:04d}.geojson" for k in range(1, 13)]
    # A single file is the first terrain of the same seed's folder.
    assert files[0].read_bytes() == (tmp_path / "a.geojson").read_bytes()
    assert cli("validate", tmp_path / "many", "--strict").exit_code == 0


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--small-left", "40", "--distance", "10"), "cannot fit 40 small"),
        (("--small-left", "x"), "is not a count"),
        (("--small-left", "3-1"), "is not a count"),
        (("--shapes", "round"), "round"),
        (("--seed", "-1"), "-1"),
    ],
)
def test_cli_refusals_exit_2(cli, tmp_path: Path, args, message) -> None:
    result = cli("generate", "-o", tmp_path / "x.geojson", *args)
    assert result.exit_code == 2
    assert message in result.stderr
    assert "Traceback" not in result.stderr
    assert not (tmp_path / "x.geojson").exists()


def test_cli_folder_and_file_confusions_are_usage_errors(cli, tmp_path: Path) -> None:
    assert cli("generate", "-o", tmp_path).exit_code == 2
    (tmp_path / "f.geojson").write_text("{}")
    assert cli("generate", "-o", tmp_path / "f.geojson", "--count", "2").exit_code == 2


def test_seeds_are_numpy_generators() -> None:
    rng = np.random.default_rng(3)
    a = dumps_terrain(generate_terrain(small_left=1, seed=rng))
    b = dumps_terrain(generate_terrain(small_left=1, seed=np.random.default_rng(3)))
    assert a == b


def test_the_generator_docstring_examples_run() -> None:
    import doctest

    import terrainkit.generate

    result = doctest.testmod(terrainkit.generate, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0


def test_the_layout_keeps_its_limits_apart_from_class_boundaries() -> None:
    # the planned lengths stay clear of max_step and max_crossing, so drawing cannot change a class
    from terrainkit.generate.layout import limits

    lim = limits(DEFAULT, 140.0)
    s, lmax = DEFAULT.max_step, DEFAULT.max_crossing
    assert lim.small_length[1] < s < lim.large_length[0] <= lim.large_length[1] < lmax
    assert lim.section == (DEFAULT.reach[0], DEFAULT.reach[1] + 140.0)
    assert lim.min_gap == s / 4 and lim.foot_margin == s / 8


def test_dash_output_is_standard_output(tmp_path: Path) -> None:
    # -o - means standard output, as for every command; it never creates a file named "-"
    import subprocess
    import sys

    args = ["generate", "--small-left", "2", "--large-right", "1", "--distance", "60"]
    args += ["--seed", "3"]
    run = [sys.executable, "-m", "terrainkit", *args]
    piped = subprocess.run([*run, "-o", "-"], cwd=tmp_path, capture_output=True, check=False)
    assert piped.returncode == 0, piped.stderr
    assert not (tmp_path / "-").exists()
    assert piped.stderr.decode().startswith("wrote standard output: small left 2")
    written = subprocess.run([*run, "-o", "map.geojson"], cwd=tmp_path, capture_output=True)
    assert written.returncode == 0
    assert piped.stdout == (tmp_path / "map.geojson").read_bytes()  # the same bytes
    terrain = load_terrain(piped.stdout, name="piped")
    assert len(terrain.geometries) == 3  # 2 small left, 1 large right
    refused = subprocess.run([*run, "-o", "-", "--count", "2"], cwd=tmp_path, capture_output=True)
    assert refused.returncode == 2
    assert refused.stderr.decode().splitlines() == [
        "terrainkit: error: -o -: --count writes a folder of files; give the folder's name"
    ]
