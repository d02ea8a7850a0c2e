"""One verdict per file: classify, validate, plan and study judge a tricky file alike.

Each case is a file and the verdict family every command must give (docs/verdicts.md):

- ``unreadable``: the reader's first error. classify, plan and study exit 2 with the same one
  line (``terrainkit: error: FILE: [feature N: ]what``); validate reports that very problem (code
  and message) and exits 1, as for any invalid file.
- ``path``: readable, but the robot cannot walk it (a path finding of severity error, e.g. a
  start foot on an obstacle): every command exits 1; plan and study say so in one line.
- ``ok``: readable and walkable: every command exits 0 (warnings allowed).

No command may print a traceback.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from terrainkit.io import describe, read_terrain
from terrainkit.problems import first_error

CHECKS = Path(__file__).resolve().parent / "data" / "checks"
BASE = json.loads((CHECKS / "opposite-workspace.pass.geojson").read_text("utf-8"))
BASE_TEXT = json.dumps(BASE)


def _with(text: str, old: str, new: str) -> bytes:
    assert old in text, old
    return text.replace(old, new, 1).encode()


def _rock(coordinates: list) -> str:
    feature = {
        "type": "Feature",
        "id": "rock-x",
        "properties": {},
        "geometry": {"type": "Polygon", "coordinates": coordinates},
    }
    return json.dumps({**BASE, "features": [*BASE["features"], feature]})


COMMANDS = ("classify", "validate", "plan", "study")
HEIGHT = '"height": 4.0'
#: name -> (file bytes, verdict family, expected code of the first error or None)
CASES: dict[str, tuple[bytes, str, str | None]] = {
    "plain": (BASE_TEXT.encode(), "ok", None),
    "bom": (b"\xef\xbb\xbf" + BASE_TEXT.encode(), "ok", None),
    "nan-property": (_with(BASE_TEXT, HEIGHT, '"height": NaN'), "unreadable", "json-nonstandard"),
    "infinity-in-properties": (
        _with(BASE_TEXT, HEIGHT, '"height": 4.0, "note": -Infinity'),
        "unreadable",
        "json-nonstandard",
    ),
    "integer-of-5000-digits-in-properties": (
        _with(BASE_TEXT, HEIGHT, '"height": 4.0, "note": ' + "7" * 5000),
        "ok",
        None,
    ),
    "integer-of-5000-digits-as-height": (
        _with(BASE_TEXT, HEIGHT, '"height": ' + "7" * 5000),
        "unreadable",
        "height-invalid",
    ),
    "nesting-100k-deep": (
        _with(BASE_TEXT, HEIGHT, '"height": 4.0, "note": ' + "[" * 100_000 + "]" * 100_000),
        "unreadable",
        "json-invalid",
    ),
    "coordinates-at-plus-minus-1.7e308": (
        _rock(
            [[[-1.7e308, -1.7e308], [1.7e308, -1.7e308], [1.7e308, 1.7e308], [-1.7e308, -1.7e308]]]
        ).encode(),
        "unreadable",
        "coordinates-range",
    ),
    "start-foot-on-obstacle": (
        (CHECKS / "start-on-obstacle.fail.geojson").read_bytes(),
        "path",
        None,
    ),
    "opposite-workspace": ((CHECKS / "opposite-workspace.fail.geojson").read_bytes(), "path", None),
    "impassable-on-path": ((CHECKS / "impassable-on-path.fail.geojson").read_bytes(), "path", None),
    "no-start": (
        json.dumps({**BASE, "features": BASE["features"][1:]}).encode(),
        "ok",
        None,
    ),
    "crs-member": (
        json.dumps({"crs": {"type": "name", "properties": {"name": "EPSG:3857"}}, **BASE}).encode(),
        "ok",
        None,
    ),
    "mixed-2d-3d-positions": (
        _rock([[[200, 30], [210, 30, 5.0], [210, 40], [200, 40, 1.5], [200, 30]]]).encode(),
        "ok",
        None,
    ),
    "lone-surrogate-id": (
        _with(BASE_TEXT, '"id": "rock-1"', '"id": "rock-\\ud800"'),
        "unreadable",
        "json-lone-surrogate",
    ),
    # more of our own
    "duplicate-key": (_with(BASE_TEXT, HEIGHT, '"height": 4.0, "height": 5.0'), "ok", None),
    "utf-16": (BASE_TEXT.encode("utf-16"), "unreadable", "file-encoding"),
    "empty": (b"", "unreadable", "file-empty"),
    "truncated": (BASE_TEXT[:-10].encode(), "unreadable", "json-invalid"),
    "unclosed-ring": (
        _rock([[[200, 30], [210, 30], [210, 40], [200, 41]]]).encode(),
        "unreadable",
        "ring-unclosed",
    ),
    "integer-beyond-a-double-as-coordinate": (
        _rock([[[200, 30], [10**400, 30], [210, 40], [200, 30]]]).encode(),
        "unreadable",
        "coordinates-nonfinite",
    ),
    "longitude-latitude": (
        json.dumps(
            {
                "type": "FeatureCollection",
                "features": [
                    {
                        "type": "Feature",
                        "properties": {},
                        "geometry": {
                            "type": "Polygon",
                            "coordinates": [
                                [
                                    [14.42, 50.08],
                                    [14.4201, 50.08],
                                    [14.4201, 50.0801],
                                    [14.42, 50.08],
                                ]
                            ],
                        },
                    }
                ],
            }
        ).encode(),
        "unreadable",
        "units-degrees",
    ),
}

#: Cases a command still judges otherwise because of code outside the reader and the catalogue
#: (with the reason); none left.
KNOWN: dict[tuple[str, str], str] = {}


def write_case(tmp_path: Path, name: str) -> Path:
    path = tmp_path / f"{name}.geojson"
    path.write_bytes(CASES[name][0])
    return path


def expected_line(path: Path) -> str:
    """The one line of an unreadable file, as the reader words it."""
    problems = list(read_terrain(path).problems)
    error = first_error(problems)
    assert error is not None
    return f"terrainkit: error: {describe(error, str(path))}"


def study_file(tmp_path: Path, terrain: Path) -> Path:
    toml = tmp_path / "tiny.toml"
    toml.write_text(
        "[study]\n"
        'name = "tiny"\n'
        f"terrains = [{json.dumps(str(terrain))}]\n"
        "actions = [3]\n"
        "runs = 1\n"
        "cycles = 2\n"
        'evaluators = ["tripod"]\n'
        "seed = 0\n"
    )
    return toml


def run(cli, command: str, path: Path, tmp_path: Path):
    if command == "classify":
        return cli("classify", path)
    if command == "validate":
        return cli("validate", path, "--format", "json")
    if command == "plan":
        return cli("plan", path, "-m", "3", "--evaluator", "tripod")
    return cli("study", study_file(tmp_path, path), "-o", tmp_path / "out", "--workers", "1")


def params():
    for name in sorted(CASES):
        for command in COMMANDS:
            reason = KNOWN.get((name, command))
            marks = [pytest.mark.xfail(strict=True, reason=reason)] if reason else []
            yield pytest.param(name, command, id=f"{name}-{command}", marks=marks)


def test_the_cases_are_what_they_claim() -> None:
    for name, (raw, family, code) in CASES.items():
        problems = list(read_terrain(raw, name=name).problems)
        error = first_error(problems)
        if family == "unreadable":
            assert error is not None and error.code == code, (name, problems)
        else:
            assert error is None, (name, problems)


@pytest.mark.parametrize(("name", "command"), list(params()))
def test_every_command_gives_the_same_verdict(cli, tmp_path, name: str, command: str) -> None:
    path = write_case(tmp_path, name)
    _, family, code = CASES[name]
    result = run(cli, command, path, tmp_path)
    assert "Traceback" not in result.stdout + result.stderr
    if command == "validate":
        report = json.loads(result.stdout)["files"][0]
        errors = [p for p in report["problems"] if p["severity"] == "error"]
        assert result.exit_code == (0 if family == "ok" else 1), report
        if family == "unreadable":
            problems = list(read_terrain(path).problems)
            first = first_error(problems)
            assert first is not None
            assert errors[0]["code"] == code
            assert errors[0]["message"] == first.message
        elif family == "path":
            assert {p["code"] for p in errors} <= {
                "start-on-obstacle",
                "impassable-on-path",
                "opposite-workspace",
            }
        return
    if family == "unreadable":
        assert result.exit_code == 2, result.stdout + result.stderr
        assert result.stderr.splitlines() == [expected_line(path)]
    elif family == "path":
        assert result.exit_code == 1, result.stdout + result.stderr
        if command != "classify":
            lines = [line for line in result.stderr.splitlines() if "error" in line]
            assert len(lines) == 1 and str(path) in lines[0], result.stderr
    else:
        assert result.exit_code == 0, result.stdout + result.stderr


SUBPROCESS_CASES = ["bom", "nan-property", "nesting-100k-deep", "lone-surrogate-id"]


@pytest.mark.parametrize("name", SUBPROCESS_CASES)
@pytest.mark.parametrize("command", ["classify", "plan"])
def test_as_a_real_process_the_error_is_one_line(tmp_path, name: str, command: str) -> None:
    path = write_case(tmp_path, name)
    extra = ["-m", "3", "--evaluator", "tripod"] if command == "plan" else []
    done = subprocess.run(
        [sys.executable, "-m", "terrainkit", command, str(path), *extra],
        capture_output=True,
        text=True,
        errors="backslashreplace",
    )
    assert "Traceback" not in done.stderr
    if CASES[name][1] == "unreadable":
        assert done.returncode == 2
        assert done.stderr.splitlines() == [expected_line(path)]
    else:
        assert done.returncode == 0, done.stderr
        assert len(done.stderr.splitlines()) <= 1  # the BOM's warning line
