"""Fuzzing: mutated terrain files never make ``validate`` or ``classify`` crash.

Valid terrain files are mutated (truncation, wrong types, swapped fields, huge and tiny numbers,
deep nesting, deleted and duplicated members, wrong encodings incl. UTF-16, Latin-1 and a BOM,
flipped bytes). ``validate`` and ``classify`` — through the ``cli`` fixture and through the
Python API — must answer with a result or a terrainkit error, never an unhandled exception or
a traceback. The smallest inputs the fuzzer found crashing the core are kept as plain tests at
the end of this file.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from terrainkit.classify import classify
from terrainkit.context import MapContext
from terrainkit.errors import TerrainFileError, TerrainkitError
from terrainkit.io import load_terrain, read_terrain
from terrainkit.robot import Robot
from terrainkit.validate import validate_file

CHECKS_DIR = Path(__file__).resolve().parent.parent / "data" / "checks"
ROBOT = Robot()

BASES: tuple[str, ...] = (
    (CHECKS_DIR / "opposite-workspace.pass.geojson").read_text("utf-8"),
    # A MultiPolygon, a hole and non-convex shapes, one feature per line: a file (not generated
    # here) so that the strategy stays the same when the generator changes.
    (CHECKS_DIR.parent / "generated-any.geojson").read_text("utf-8"),
)

WRONG_VALUES = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=8),
    st.lists(st.integers(-5, 5), max_size=4),
    st.dictionaries(
        st.sampled_from(["type", "coordinates", "kind", "id"]), st.integers(), max_size=2
    ),
    st.sampled_from(["Feature", "Polygon", "MultiPolygon", "Point", "start", "obstacle", "lane"]),
    # fresh objects each time: mutations later in a draw must not change the strategy itself
    st.sampled_from(["[]", "[[]]", "[[[]]]", "{}"]).map(json.loads),
)
NUMBERS = st.sampled_from(
    [1e308, -1e308, 5e-324, -5e-324, 1e-300, 0, -0.0, 2**63, -(2**64) - 1, 10**400, 1e16 + 1]
)
NEST = "__nest__"
ENCODINGS = ["utf-16", "utf-16-le", "utf-16-be", "utf-32", "latin-1", "cp1252", "utf-8-sig"]


def nodes(value: Any, path: tuple = ()) -> list[tuple]:
    """Paths of every node under ``value`` (not the root)."""
    found = []
    children = (
        value.items()
        if isinstance(value, dict)
        else enumerate(value)
        if isinstance(value, list)
        else ()
    )
    for key, child in children:
        found.append((*path, key))
        found += nodes(child, (*path, key))
    return found


def get(data: Any, path: tuple) -> Any:
    for key in path:
        data = data[key]
    return data


def put(data: Any, path: tuple, value: Any) -> None:
    get(data, path[:-1])[path[-1]] = value


@st.composite
def mutated(draw: st.DrawFn) -> bytes:
    data = json.loads(draw(st.sampled_from(BASES)))
    nest = ""
    for _ in range(draw(st.integers(1, 3))):
        paths = nodes(data)
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        how = draw(st.sampled_from(["retype", "swap", "number", "nest", "delete", "copy"]))
        if how == "retype":
            put(data, path, draw(WRONG_VALUES))
        elif how == "swap":
            other = draw(st.sampled_from(paths))
            if other[: len(path)] != path and path[: len(other)] != other:
                a, b = copy.deepcopy(get(data, path)), copy.deepcopy(get(data, other))
                put(data, path, b)
                put(data, other, a)
        elif how == "number":
            numeric = [p for p in paths if isinstance(get(data, p), int | float)]
            if numeric:
                put(data, draw(st.sampled_from(numeric)), draw(NUMBERS))
        elif how == "nest" and not nest:
            depth = draw(st.sampled_from([2, 60, 400, 3000]))
            bracket = draw(st.sampled_from(["[]", "{}"]))
            inner = json.dumps(get(data, path))
            if bracket == "[]":
                nest = "[" * depth + inner + "]" * depth
            else:
                nest = '{"a": ' * depth + inner + "}" * depth
            put(data, path, NEST)
        elif how == "delete":
            container = get(data, path[:-1])
            del container[path[-1]]
        elif how == "copy":
            container = get(data, path[:-1])
            if isinstance(container, list):
                container.append(copy.deepcopy(get(data, path)))
    text = json.dumps(data, allow_nan=True, ensure_ascii=False)
    if nest:
        text = text.replace(json.dumps(NEST), nest, 1)
    if draw(st.booleans()):
        text = text.replace("rock", "röck€", draw(st.integers(1, 3)))
    raw = text.encode("utf-8")
    layer = draw(st.sampled_from(["none", "none", "truncate", "encode", "flip"]))
    if layer == "truncate":
        raw = raw[: draw(st.integers(0, max(0, len(raw) - 1)))]
    elif layer == "encode":
        raw = text.encode(draw(st.sampled_from(ENCODINGS)), errors="replace")
    elif layer == "flip":
        flipped = bytearray(raw)
        for _ in range(draw(st.integers(1, 4))):
            at = draw(st.integers(0, len(flipped) - 1))
            flipped[at] = draw(st.integers(0, 255))
        raw = bytes(flipped)
    return raw


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("fuzz")


def write(folder: Path, raw: bytes) -> Path:
    path = folder / "mutant.geojson"
    path.write_bytes(raw)
    return path


FUZZ = settings(
    max_examples=120,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
CORE_STAGES = ("terrainkit._reader.read_document", "terrainkit.classify")


@FUZZ
@given(raw=mutated())
def test_fuzz_validate_api_reports_problems_never_raises(folder: Path, raw: bytes) -> None:
    report = validate_file(write(folder, raw), MapContext(ROBOT))
    for problem in report.problems:
        assert problem.severity in ("error", "warning")
        if problem.code == "internal-error":
            # Failures of validation's own stages are bugs of this module: none allowed. The
            # core's crashes are pinned down by the test_core_* tests below.
            assert any(stage in problem.message for stage in CORE_STAGES), problem.message


@FUZZ
@given(raw=mutated())
def test_fuzz_validate_cli_answers_in_json(cli, folder: Path, raw: bytes) -> None:
    result = cli("validate", write(folder, raw), "--format", "json")
    assert result.exit_code in (0, 1), result.stderr
    assert "Traceback" not in result.stdout + result.stderr
    report = json.loads(result.stdout)
    assert report["summary"]["files"] == 1
    assert report["files"][0]["valid"] == (result.exit_code == 0)


@FUZZ
@given(raw=mutated())
def test_fuzz_classify_api_raises_only_terrainkit_errors(folder: Path, raw: bytes) -> None:
    try:
        terrain = load_terrain(write(folder, raw))
        classify(terrain, ROBOT)
    except TerrainkitError:
        pass


@FUZZ
@given(raw=mutated())
def test_fuzz_classify_cli_answers_or_exits_2(cli, folder: Path, raw: bytes) -> None:
    result = cli("classify", write(folder, raw), "--format", "json")
    assert result.exit_code in (0, 1, 2)
    assert "Traceback" not in result.stdout + result.stderr
    if result.exit_code == 2:
        (line,) = result.stderr.splitlines()
        assert line.startswith("terrainkit: error: ")


@FUZZ
@given(raw=mutated())
def test_fuzz_schema_fast_path_reports_what_the_full_schema_reports(raw: bytes) -> None:
    # validate skips what the core vetted and remembers valid feature shapes; on any input it
    # must report exactly the schema errors a plain walk of the whole document reports.
    from terrainkit.validate import _schema_errors, _schema_validator

    reading = read_terrain(raw, name="x")
    data = reading.data
    if not isinstance(data, dict | list):
        return
    try:
        core = list(read_terrain(data, name="x").problems)
        full = [
            (list(e.absolute_path), e.message, str(e.validator))
            for e in _schema_validator().iter_errors(data)
        ]
    except (RecursionError, ValueError, OverflowError):
        return  # too deep for jsonschema, or a known core crash (test_core_* below)
    covered = {p.feature for p in core if p.severity == "error" or p.code == "geometry-missing"}

    def outside(errors: list) -> list:
        keep = [
            (path, text, keyword)
            for path, text, keyword in errors
            if not (len(path) > 1 and path[0] == "features" and path[1] in covered)
        ]
        return sorted(keep, key=repr)

    vetted = not any(p.code in ("not-feature-collection", "features-invalid") for p in core)
    assert outside(list(_schema_errors(data, covered, vetted))) == outside(full)


# The smallest inputs the fuzzer found crashing the core (terrainkit._reader), kept as
# regression tests (the core handles them since e4876e4); validate reported them all along.

BASE = json.loads(BASES[0])


def _with(path: tuple, value: Any) -> dict:
    data = copy.deepcopy(BASE)
    put(data, path, value)
    return data


RING = ("features", 1, "geometry", "coordinates")
CORE_CRASHES = {
    # Polygon coordinates [[]]: an empty exterior ring -> ValueError from np.concatenate
    "empty-ring": _with(RING, [[]]),
    # integers beyond a double's range -> OverflowError converting them to float
    "huge-int-coordinate": _with((*RING, 0, 1), [10**400, 25]),
    "huge-int-heading": _with(("features", 0, "properties", "heading"), 10**400),
    "huge-int-distance": _with(("features", 0, "properties", "distance"), 10**400),
    "huge-int-height": _with(("features", 1, "properties", "height"), 10**400),
    "huge-int-start": _with(("features", 0, "geometry", "coordinates"), [10**400, 0]),
}


@pytest.mark.parametrize("case", sorted(CORE_CRASHES))
def test_core_read_terrain_reports_instead_of_crashing(case: str) -> None:
    reading = read_terrain(CORE_CRASHES[case], name="crash.geojson")
    terrain, problems = reading.terrain, list(reading.problems)
    assert terrain is None
    assert [p.severity for p in problems] == ["error"]
    with pytest.raises(TerrainFileError):
        load_terrain(CORE_CRASHES[case], name="crash.geojson")


def test_core_load_terrain_survives_a_number_of_5000_digits(tmp_path: Path) -> None:
    # json.loads raises ValueError (not JSONDecodeError) past Python's 4300-digit int limit;
    # the reader reads it as infinite, which is no valid height.
    text = (CHECKS_DIR / "opposite-workspace.pass.geojson").read_text("utf-8")
    path = tmp_path / "digits.geojson"
    path.write_text(text.replace('"height": 4.0', '"height": ' + "1" * 5000))
    with pytest.raises(TerrainFileError, match="height must be a number; got Infinity"):
        load_terrain(path)


def test_core_rejects_booleans_among_coordinates() -> None:
    # [true, 25] is read as (1, 25) when the other positions are numbers: numpy turns True to 1.
    data = _with((*RING, 0, 1), [True, 25])
    reading = read_terrain(data, name="bool.geojson")
    terrain, problems = reading.terrain, list(reading.problems)
    assert terrain is None
    assert [p.code for p in problems] == ["coordinates-invalid"]


@pytest.mark.parametrize("case", sorted(CORE_CRASHES))
def test_validate_reports_the_core_crash_inputs_without_crashing(case: str) -> None:
    from terrainkit.validate import validate_document

    problems = validate_document(CORE_CRASHES[case], "crash.geojson", MapContext(ROBOT))
    assert any(p.severity == "error" for p in problems)


# --------------------------------------------------------------------------------------------
# Robot TOML: structure and values, through `terrainkit classify --robot`

PAPER_2 = Path(__file__).resolve().parents[2] / "data" / "terrains" / "paper-2.geojson"
ROBOT_KEYS = ["name", "max_step", "max_crossing", "foot_clearance", "workspace", "extra"]
WORKSPACE_KEYS = ["inner", "outer", "centers", "extra"]
TOML_SCALARS = st.one_of(
    st.booleans(),
    st.integers(-(2**63), 2**63 - 1),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 1e-300, 5e-324, 1e6, 1e6 + 1, 1e200, 1e307, 1.7e308, -1e308]),
    st.text(max_size=6),
)


def toml_value(value: Any) -> str:
    """``value`` as a TOML value (floats with their exact repr, inf/nan spelled as TOML does)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if value != value:
            return "nan"
        if value in (float("inf"), float("-inf")):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        return json.dumps(value)  # a JSON string is a TOML basic string
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{json.dumps(k)} = {toml_value(v)}" for k, v in value.items()) + "}"
    raise TypeError(value)


TOML_VALUES = st.recursive(
    TOML_SCALARS,
    lambda inner: st.one_of(
        st.lists(inner, max_size=4),
        st.dictionaries(st.sampled_from(WORKSPACE_KEYS), inner, max_size=3),
    ),
    max_leaves=8,
)


@st.composite
def robot_files(draw: st.DrawFn) -> bytes:
    """A robot file: the default robot with keys dropped, added, retyped, nested or broken."""
    top = {"name": "fuzz", "max_step": 12.0, "max_crossing": 24.0, "foot_clearance": 0.0}
    workspace: dict[str, Any] = {"inner": 20.0, "outer": 50.0, "centers": [40.0, 0.0, -40.0]}
    for key in draw(st.lists(st.sampled_from(ROBOT_KEYS), max_size=3)):
        top[key] = draw(TOML_VALUES)
    for key in draw(st.lists(st.sampled_from(WORKSPACE_KEYS), max_size=3)):
        workspace[key] = draw(TOML_VALUES)
    for key in draw(st.lists(st.sampled_from(ROBOT_KEYS), max_size=2)):
        top.pop(key, None)
    lines = [f"{key} = {toml_value(value)}" for key, value in top.items() if key != "workspace"]
    if "workspace" in top:
        lines.append(f"workspace = {toml_value(top['workspace'])}")
    elif draw(st.booleans()):
        lines += ["[workspace]"] + [f"{k} = {toml_value(v)}" for k, v in workspace.items()]
    text = "\n".join(lines) + "\n"
    depth = draw(st.sampled_from([0, 0, 0, 63, 65, 2000]))
    if depth:
        text += "deep = " + "[" * depth + "]" * depth + "\n"
    raw = text.encode("utf-8")
    cut = draw(st.one_of(st.none(), st.integers(0, len(raw))))
    if cut is not None:  # a truncated file, or a stray byte in it
        raw = raw[:cut] + draw(st.sampled_from([b"", b"\xff", b"=", b"[", b"\x00"]))
    return raw


@settings(
    max_examples=100,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(raw=robot_files())
def test_fuzz_robot_toml_through_classify_answers_or_exits_2(cli, folder: Path, raw: bytes) -> None:
    robot = folder / "robot.toml"
    robot.write_bytes(raw)
    result = cli("classify", PAPER_2, "--robot", robot, "--format", "json")
    assert "Traceback" not in result.stdout + result.stderr
    assert result.exit_code in (0, 1, 2), result.stderr
    if result.exit_code == 2:
        (line,) = result.stderr.splitlines()
        assert line.startswith(f"terrainkit: error: {robot}: ")
    else:
        json.loads(result.stdout)


# What the robot fuzzing found crashing before the limits: kept as plain tests.
ROBOT_CRASHES = {
    # GEOSException: orientationIndex encountered NaN/Inf numbers
    "foot-clearance-1e307": "foot_clearance = 1e307\n",
    # no exception, a wrong answer: every obstacle grown past the path, "no obstacles, passable"
    "foot-clearance-1e200": "foot_clearance = 1e200\n",
    # RecursionError from tomllib
    "arrays-10000-deep": "a = " + "[" * 10_000 + "]" * 10_000 + "\n",
    "workspace-outer-1e300": "[workspace]\nouter = 1e300\n",
}


@pytest.mark.parametrize("case", sorted(ROBOT_CRASHES))
def test_robot_crash_inputs_are_one_line(cli, tmp_path: Path, case: str) -> None:
    robot = tmp_path / "robot.toml"
    robot.write_text(ROBOT_CRASHES[case])
    result = cli("classify", PAPER_2, "--robot", robot)
    assert result.exit_code == 2
    (line,) = result.stderr.splitlines()
    assert line.startswith(f"terrainkit: error: {robot}: ")
    assert "Traceback" not in result.stdout + result.stderr
