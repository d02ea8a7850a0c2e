"""Every limit of terrainkit.limits: documented in docs/cli.md, enforced with exit 2 and one line
naming it (and how to raise it), and raised by its environment variable where that makes sense."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

import pytest

from terrainkit import classify, load_terrain, read_terrain
from terrainkit.errors import ParameterError, RobotConfigError
from terrainkit.generate import generate_terrains
from terrainkit.limits import LIMITS, _show, check_at_most
from terrainkit.robot import Robot, load_robot
from tests.core.builders import collection, start
from tests.core.cli_checks import one_error_line, one_process_error_line, run

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs" / "cli.md"
PAPER_2 = ROOT / "data" / "terrains" / "paper-2.geojson"


def obstacle(ring, fid="rock-1"):
    return {
        "type": "Feature",
        "id": fid,
        "properties": {},
        "geometry": {"type": "Polygon", "coordinates": [ring]},
    }


# --------------------------------------------------------------------------------------------
# The table


def documented_limits() -> dict[str, tuple[str, str, str]]:
    """name -> (value with unit, what it bounds, how to raise) of docs/cli.md's limit table."""
    text = DOCS.read_text("utf-8").split("## Limits", 1)[1].split("\n## ", 1)[0]
    rows = {}
    for line in text.splitlines():
        row = re.match(r"^\| `([a-z-]+)` \| (.*?) \| (.*?) \| (.*?) \| .*? \|$", line)
        if row:
            rows[row.group(1)] = (row.group(2), row.group(3), row.group(4))
    return rows


def test_the_docs_table_is_the_limits_module() -> None:
    rows = documented_limits()
    assert list(rows) == list(LIMITS)
    for name, entry in LIMITS.items():
        raise_with = f"`{entry.env}`" if entry.env else "fixed"
        assert rows[name] == (f"{_show(entry.default)} {entry.unit}", entry.applies, raise_with)


def test_an_environment_variable_raises_a_limit_and_must_be_a_number(monkeypatch) -> None:
    monkeypatch.setenv("TERRAINKIT_MAX_M", "5000")
    assert LIMITS["m"].value() == 5000
    check_at_most("m", 5000, "-m 5000")
    monkeypatch.setenv("TERRAINKIT_MAX_M", "lots")
    with pytest.raises(ParameterError, match=r"TERRAINKIT_MAX_M='lots': must be a whole number"):
        LIMITS["m"].value()
    monkeypatch.setenv("TERRAINKIT_MAX_M", "0")
    with pytest.raises(ParameterError, match="must be a whole number >= 1"):
        LIMITS["m"].value()


def test_check_at_most_refuses_nan_and_names_the_limit() -> None:
    with pytest.raises(ParameterError, match=r"over the cycles limit of 1,000,000 cycles"):
        check_at_most("cycles", float("nan"), "--cycles nan")
    with pytest.raises(ParameterError, match=r"raise it with TERRAINKIT_MAX_CYCLES=N"):
        check_at_most("cycles", 1_000_001, "--cycles 1000001")
    check_at_most("cycles", 1_000_000, "--cycles 1000000")


# --------------------------------------------------------------------------------------------
# input-bytes


def test_dev_zero_as_map_is_refused_after_the_limit(cli, monkeypatch) -> None:
    monkeypatch.setenv("TERRAINKIT_MAX_INPUT_BYTES", "4096")
    line = one_error_line(cli("classify", "/dev/zero"))
    assert line == (
        "terrainkit: error: /dev/zero: larger than the limit of 4,096 bytes (input-bytes); "
        "raise it with TERRAINKIT_MAX_INPUT_BYTES=N"
    )


def test_a_file_one_byte_over_the_limit_is_refused_and_at_the_limit_read(
    tmp_path, monkeypatch
) -> None:
    raw = PAPER_2.read_bytes()
    path = tmp_path / "map.geojson"
    path.write_bytes(raw)
    monkeypatch.setenv("TERRAINKIT_MAX_INPUT_BYTES", str(len(raw)))
    assert read_terrain(path).problems == ()
    monkeypatch.setenv("TERRAINKIT_MAX_INPUT_BYTES", str(len(raw) - 1))
    problems = list(read_terrain(path).problems)
    assert [p.code for p in problems] == ["file-too-large"]


def test_dev_zero_as_a_real_process_and_on_stdin(tmp_path) -> None:
    env = {"TERRAINKIT_MAX_INPUT_BYTES": "1000"}
    line = one_process_error_line(run("classify", "/dev/zero", env=env))
    assert "larger than the limit of 1,000 bytes (input-bytes)" in line
    line = one_process_error_line(run("classify", "-", env=env, stdin=b" " * 5000))
    assert line.startswith("terrainkit: error: <stdin>: larger than the limit of 1,000 bytes")


def test_a_huge_robot_file_is_refused(cli, tmp_path, monkeypatch) -> None:
    robot = tmp_path / "robot.toml"
    robot.write_text("max_step = 12.0\n" + "# padding\n" * 1000)
    monkeypatch.setenv("TERRAINKIT_MAX_INPUT_BYTES", "1000")
    # generate reads no map: the robot file is the first input read
    line = one_error_line(cli("generate", "-o", tmp_path / "t.geojson", "--robot", robot))
    assert "robot.toml: larger than the limit of 1,000 bytes (input-bytes)" in line


# --------------------------------------------------------------------------------------------
# nesting


def test_json_nested_past_the_limit_names_the_feature(tmp_path, cli) -> None:
    def with_note(depth: int) -> Path:
        text = json.dumps(collection(start(), obstacle([[0, 25], [9, 25], [9, 35], [0, 25]])))
        text = text.replace(
            '"properties": {}', '"properties": {"note": %s}' % ("[" * depth + "]" * depth), 1
        )
        path = tmp_path / f"deep-{depth}.geojson"
        path.write_text(text)
        return path

    # collection 1, features 2, the feature 3, its properties 4: the note's arrays from 5 on
    ok, deep = with_note(64 - 4), with_note(64 - 3)
    assert read_terrain(ok).problems == ()
    problems = list(read_terrain(deep).problems)
    assert [(p.code, p.feature) for p in problems] == [("json-too-deep", 1)]
    line = one_error_line(cli("classify", deep))
    assert "feature 1" in line and "nested more than 64 levels deep" in line


def test_robot_toml_nested_10000_levels_is_one_line(cli, tmp_path) -> None:
    for name, text in {
        "arrays": "a = " + "[" * 10_000 + "]" * 10_000,
        "inline-tables": "a = " + "{b = " * 10_000 + "1" + "}" * 10_000,
        "dotted-keys": "workspace." + ".".join(["x"] * 10_000) + " = 1",
    }.items():
        robot = tmp_path / f"{name}.toml"
        robot.write_text(text + "\n")
        line = one_error_line(cli("classify", PAPER_2, "--robot", robot))
        assert line.endswith(
            "nested more than 64 levels deep (limit nesting); a robot file needs far fewer"
        ), name
    with pytest.raises(RobotConfigError, match="nested more than 64"):
        load_robot(robot)


# --------------------------------------------------------------------------------------------
# coordinate


@pytest.mark.parametrize("where", ["obstacle", "start"])
def test_coordinates_at_1_7e308_are_refused_naming_the_feature(tmp_path, cli, where) -> None:
    huge = 1.7e308
    triangle = [[-huge, -huge], [huge, -huge], [huge, huge], [-huge, -huge]]
    ring = triangle if where == "obstacle" else [[0, 25], [9, 25], [9, 35], [0, 25]]
    first = start(x=huge) if where == "start" else start()
    path = tmp_path / "huge.geojson"
    path.write_text(json.dumps(collection(first, obstacle(ring))))
    problems = list(read_terrain(path).problems)
    assert [(p.code, p.feature) for p in problems] == [
        ("coordinates-range", 0 if where == "start" else 1)
    ]
    for command in ("classify", "validate"):
        result = cli(command, path)
        if command == "classify":
            assert "beyond the limit of +-1e+09 mm" in one_error_line(result)
        else:
            assert result.exit_code == 1 and "coordinates-range" in result.output


def test_coordinates_at_the_limit_are_read(tmp_path) -> None:
    ring = [[1e9, 25], [1e9 - 9, 25], [1e9 - 9, 35], [1e9, 25]]
    path = tmp_path / "far.geojson"
    path.write_text(json.dumps(collection(start(), obstacle(ring))))
    assert read_terrain(path).problems == ()


def test_heading_1e20_is_heading_280(tmp_path) -> None:
    # 10**20 = 360 * k + 280 exactly (10**20 is a double; fmod is exact)
    assert 10**20 % 360 == 280
    results = []
    for heading in (280.0, 1e20, 280.0 - 360.0 * 7):
        data = json.loads(PAPER_2.read_text())
        starts = [f for f in data["features"] if f["properties"].get("kind") == "start"]
        starts[0]["properties"]["heading"] = heading
        terrain = load_terrain(json.dumps(data).encode())
        results.append(classify(terrain, Robot(), 140.0))
    counts = [r.counts for r in results]
    records = [r.records.drop(columns="features").to_dict("records") for r in results]
    assert counts[0] == counts[1] == counts[2]
    assert records[0] == records[1]


# --------------------------------------------------------------------------------------------
# robot-length


@pytest.mark.parametrize(
    "line",
    [
        "foot_clearance = 1e307",
        "foot_clearance = 1e200",
        "max_step = 2e6\nmax_crossing = 3e6",
        "[workspace]\nouter = 1e300",
        "[workspace]\ncenters = [1e308, 0.0, -40.0]",
    ],
)
def test_absurd_robot_numbers_never_reach_geos(cli, tmp_path, line) -> None:
    robot = tmp_path / "robot.toml"
    robot.write_text(line + "\n")
    text = one_error_line(cli("classify", PAPER_2, "--robot", robot))
    assert "beyond the limit of 1e+06 mm (limit robot-length)" in text


def test_robot_numbers_at_the_limit_are_accepted() -> None:
    Robot(foot_clearance=1e6)
    with pytest.raises(RobotConfigError, match="robot-length"):
        Robot(foot_clearance=1.0000001e6)


def test_foot_clearance_1e307_as_a_real_process(tmp_path) -> None:
    robot = tmp_path / "robot.toml"
    robot.write_text("foot_clearance = 1e307\n")
    line = one_process_error_line(run("classify", PAPER_2, "--robot", robot))
    assert "foot_clearance: beyond the limit" in line


# --------------------------------------------------------------------------------------------
# plan's m and cycles


def test_plan_m_10_to_12_is_refused_at_once(cli) -> None:
    began = time.perf_counter()
    line = one_error_line(cli("plan", PAPER_2, "-m", str(10**12)))
    assert line == (
        "terrainkit: error: -m 1000000000000: over the m limit of 1,000 actions; "
        "raise it with TERRAINKIT_MAX_M=N"
    )
    assert time.perf_counter() - began < 30  # refused, not attempted


def test_plan_cycles_by_flag_or_param_are_refused(cli) -> None:
    line = one_error_line(cli("plan", PAPER_2, "-m", "3", "--cycles", str(10**12)))
    assert "--cycles 1000000000000: over the cycles limit of 1,000,000 cycles" in line
    line = one_error_line(cli("plan", PAPER_2, "-m", "3", "--param", "cycles=1e15"))
    assert "--param cycles=1e+15" in line or "--param cycles=1000000000000000.0" in line


def test_plan_m_limit_is_raised_by_its_variable(cli, monkeypatch) -> None:
    monkeypatch.setenv("TERRAINKIT_MAX_M", "2")
    assert "over the m limit of 2 actions" in one_error_line(
        cli("plan", PAPER_2, "-m", "3", "--evaluator", "tripod")
    )
    monkeypatch.setenv("TERRAINKIT_MAX_M", "3")
    assert cli("plan", PAPER_2, "-m", "3", "--evaluator", "tripod").exit_code == 0


def test_plan_m_as_a_real_process() -> None:
    line = one_process_error_line(run("plan", PAPER_2, "-m", str(10**12)))
    assert "over the m limit" in line


# --------------------------------------------------------------------------------------------
# generate's count: refused past the limit, streamed below it


def test_generate_count_past_the_limit(cli, tmp_path) -> None:
    line = one_error_line(cli("generate", "-o", tmp_path / "many", "--count", "100000000"))
    assert line == (
        "terrainkit: error: --count 100000000: over the count limit of 1,000,000 terrains; "
        "raise it with TERRAINKIT_MAX_COUNT=N"
    )
    assert not (tmp_path / "many").exists()


def test_generate_terrains_allocates_nothing_in_proportion_to_the_count() -> None:
    tracemalloc.start()
    try:
        terrains = generate_terrains(10**8, seed=1, counts={"small_left": 1}, distance=40)
        first = next(terrains)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert first["type"] == "FeatureCollection"
    assert peak < 20 * 2**20  # 10**8 child seeds alone would be gigabytes


def test_generate_streams_the_same_terrains_as_before() -> None:
    import numpy as np

    from terrainkit.generate import generate_terrain

    streamed = list(generate_terrains(3, seed=7, counts={"small_right": 1}, distance=40))
    children = np.random.SeedSequence(7).spawn(3)
    direct = [
        generate_terrain(distance=40, seed=np.random.default_rng(c), small_right=1)
        for c in children
    ]
    assert streamed == direct


def test_generate_count_10_to_8_writes_its_first_files_at_once(tmp_path) -> None:
    out = tmp_path / "many"
    env = {**os.environ, "TERRAINKIT_MAX_COUNT": str(10**8)}
    proc = subprocess.Popen(
        [sys.executable, "-m", "terrainkit", "generate", "-o", out, "--count", str(10**8)],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and len(list(out.glob("*.geojson"))) < 3:
            time.sleep(0.2)
        names = sorted(p.name for p in out.glob("*.geojson"))
        rss_kib = _rss_kib(proc.pid)
    finally:
        proc.kill()
        proc.wait()
    assert names[:3] == [f"terrain-{n:09d}.geojson" for n in (1, 2, 3)]
    assert rss_kib is None or rss_kib < 400 * 1024  # the old code was past 1 GB


def _rss_kib(pid: int) -> int | None:
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return None
    match = re.search(r"VmRSS:\s+(\d+) kB", status)
    return int(match.group(1)) if match else None


# --------------------------------------------------------------------------------------------
# validate --distance


@pytest.mark.parametrize("value", ["nan", "inf", "-1"])
def test_validate_distance_is_the_librarys_rule(cli, value) -> None:
    line = one_error_line(cli("validate", PAPER_2, "--distance", value))
    assert line.startswith("terrainkit: error: --distance must be a float in [0, inf); got ")


def test_validate_distance_nan_as_a_real_process() -> None:
    line = one_process_error_line(run("validate", PAPER_2, "--distance", "nan"))
    assert line == "terrainkit: error: --distance must be a float in [0, inf); got nan instead."
