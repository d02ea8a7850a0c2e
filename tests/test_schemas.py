"""Every JSON output against its bundled JSON Schema (issue 21 item 6), with the ``jsonschema``
library: real outputs of the commands (classify, plan, validate, evaluators, report's numbers and
its --format json summary, a study's study.json and run records), the ids resolvable offline,
and each schema rejecting a document that breaks it (so none passes everything)."""

from __future__ import annotations

import copy
import json
import os
import subprocess
import sys
from pathlib import Path

import jsonschema
import pytest

from terrainkit import data
from tests.core.cli_checks import run

ROOT = Path(__file__).resolve().parents[1]
SCHEMAS = ROOT / "data" / "schema"
STRIP = ROOT / "tests" / "data" / "strip.geojson"
BARRIER = ROOT / "tests" / "data" / "barrier.geojson"


def _json(*args: str | Path) -> object:
    proc = run(*args)
    assert proc.returncode in (0, 1), proc.stderr.decode()
    return json.loads(proc.stdout)


def _errors(name: str, document: object) -> list[str]:
    return [e.message for e in data.validator(name).iter_errors(document)]


def test_every_schema_is_valid_draft_2020_12_with_a_relative_id() -> None:
    names = data.schema_names()
    assert set(names) >= {
        "classify",
        "plan",
        "validate",
        "evaluators",
        "report",
        "report-summary",
        "run-record",
        "study",
        "terrain",
    }
    assert names == sorted(p.name.removesuffix(".schema.json") for p in SCHEMAS.iterdir())
    for name in names:
        schema = data.schema(name)
        assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
        assert schema["$id"] == f"{name}.schema.json"  # relative: resolved where the file is
        jsonschema.Draft202012Validator.check_schema(schema)


def test_every_ref_resolves_offline() -> None:
    registry = data.schema_registry()
    for name in data.schema_names():
        resolver = registry.resolver(base_uri=f"{name}.schema.json")
        for ref in _refs(data.schema(name)):
            assert resolver.lookup(ref).contents is not None, (name, ref)


def _refs(node: object) -> list[str]:
    found: list[str] = []
    stack = [node]
    while stack:
        item = stack.pop()
        if isinstance(item, dict):
            if isinstance(item.get("$ref"), str):
                found.append(item["$ref"])
            stack.extend(item.values())
        elif isinstance(item, list):
            stack.extend(item)
    return found


@pytest.mark.parametrize(
    "args",
    [
        ("paper-3",),
        ("paper-1",),
        (ROOT / "tests" / "data" / "paper-3-table2.geojson", "--distance", "66"),
        (BARRIER,),
    ],
    ids=["paper-3", "paper-1-empty", "violation", "barrier"],
)
def test_classify_json(args) -> None:
    document = _json("classify", *args, "--format", "json")
    assert _errors("classify", document) == []
    assert document["records"] == document["obstacles"]  # the deprecated alias, same rows


def test_classify_json_of_a_map_in_a_crs(tmp_path: Path) -> None:
    pytest.importorskip("pyproj")
    terrain = json.loads((ROOT / "data" / "terrains" / "paper-3.geojson").read_text("utf-8"))
    terrain.pop("terrainkit")
    terrain["crs"] = {"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::32633"}}
    for feature in terrain["features"]:
        geometry = feature["geometry"]
        shift = lambda xy: [xy[0] / 1000 + 500_000, xy[1] / 1000 + 5_500_000]  # noqa: E731
        if geometry["type"] == "Point":
            geometry["coordinates"] = shift(geometry["coordinates"])
            feature["properties"]["distance"] /= 1000
        else:
            geometry["coordinates"] = [[shift(p) for p in ring] for ring in geometry["coordinates"]]
    path = tmp_path / "utm.geojson"
    path.write_text(json.dumps(terrain), encoding="utf-8")
    document = _json("classify", path, "--format", "json")
    assert _errors("classify", document) == []
    assert document["crs"] == "EPSG:32633" and document["map_units"] == "m"
    assert document["start"] == {"x": 500_000.0, "y": 5_500_000.0, "heading": 0.0}


def test_plan_json_walked_and_stuck() -> None:
    walked = _json(
        "plan", "paper-3", "-m", "6", "--seed", "1", "--cycles", "40", "--format", "json"
    )
    assert _errors("plan", walked) == [] and walked["learning_curve"]
    stuck = _json("plan", STRIP, "-m", "15", "--evaluator", "tripod", "--format", "json")
    assert _errors("plan", stuck) == [] and stuck["blockage"] is not None


def test_validate_and_evaluators_json(tmp_path: Path) -> None:
    bad = tmp_path / "bad.geojson"
    ring = [[0, 0], [10, 0], [10, 10]]  # not closed: an error
    feature = {
        "type": "Feature",
        "properties": {},
        "geometry": {"type": "Polygon", "coordinates": [ring]},
    }
    bad.write_text(json.dumps({"type": "FeatureCollection", "features": [feature]}), "utf-8")
    proc = run("validate", "paper-3", bad, "--format", "json")
    document = json.loads(proc.stdout)
    assert proc.returncode == 1 and _errors("validate", document) == []
    assert any(f["problems"] for f in document["files"])
    assert _errors("evaluators", _json("evaluators", "--format", "json")) == []


@pytest.fixture(scope="module")
def study_folder(tmp_path_factory) -> Path:
    """A small study of paper-3 and the strip (where the tripod gets stuck), run by the CLI."""
    folder = tmp_path_factory.mktemp("study")
    config = folder / "small.toml"
    config.write_text(
        "[study]\n"
        'name = "small"\n'
        f'terrains = ["{(ROOT / "data" / "terrains" / "paper-3.geojson").as_posix()}", '
        f'"{STRIP.as_posix()}"]\n'
        "actions = [3, 15]\nruns = 2\ncycles = 60\n"
        'evaluators = ["qlearning", "optimal", "tripod"]\nseed = 0\n',
        encoding="utf-8",
    )
    out = folder / "out"
    proc = run("study", config, "-o", out, "--workers", "1")
    assert proc.returncode == 0, proc.stderr.decode()
    return out


def test_study_json_and_every_run_record(study_folder: Path) -> None:
    study = json.loads((study_folder / "study.json").read_text("utf-8"))
    assert _errors("study", study) == []
    records = sorted((study_folder / "runs").glob("*.json"))
    assert len(records) == 2 * 2 * (2 + 1 + 1)  # terrains x m x (2 learner runs, optimum, tripod)
    blocked = 0
    for path in records:
        record = json.loads(path.read_text("utf-8"))
        assert _errors("run-record", record) == [], path.name
        blocked += record["result"]["blockage"] is not None
    assert blocked  # the strip's stuck tripod: the blockage's $ref into plan.schema.json


def test_report_numbers_and_its_json_summary(study_folder: Path, tmp_path: Path) -> None:
    html = tmp_path / "page.html"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "terrainkit",
            "report",
            study_folder,
            "-o",
            html,
            "--format",
            "json",
        ],
        capture_output=True,
        cwd=ROOT,
        timeout=600,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr.decode()
    summary = json.loads(proc.stdout)
    assert _errors("report-summary", summary) == []
    numbers = json.loads(Path(summary["json"]).read_text("utf-8"))
    assert _errors("report", numbers) == []
    # the summary is the numbers' claims and Table 3, said again
    assert [c["verdict"] for c in summary["claims"]] == [c["verdict"] for c in numbers["claims"]]
    assert sum(summary["verdicts"].values()) == len(numbers["claims"])
    cells = {
        (row["terrain"], int(m), evaluator): distance
        for row in numbers["table3"]
        for m, cell in row["cells"].items()
        for evaluator, distance in cell["max"].items()
    }
    assert {(b["terrain"], b["m"], b["evaluator"]): b["distance"] for b in summary["best"]} == cells


@pytest.mark.parametrize(
    ("name", "args", "break_it"),
    [
        ("classify", ("classify", "paper-3", "--format", "json"), lambda d: d.pop("units")),
        (
            "classify",
            ("classify", "paper-3", "--format", "json"),
            lambda d: d["records"][0].update({"class": "medium"}),
        ),
        (
            "plan",
            ("plan", "paper-3", "-m", "3", "--evaluator", "optimal", "--format", "json"),
            lambda d: d["actions"][0].append("X9"),
        ),
        (
            "validate",
            ("validate", "paper-3", "--format", "json"),
            lambda d: d["files"][0].update({"valid": "yes"}),
        ),
    ],
)
def test_a_broken_document_is_refused(name, args, break_it) -> None:
    document = _json(*args)
    assert _errors(name, document) == []
    broken = copy.deepcopy(document)
    break_it(broken)
    assert _errors(name, broken)


def test_the_schemas_are_in_the_wheel_data() -> None:
    # the wheel ships data/ as terrainkit/_bundled (pyproject force-include): the schemas too
    pyproject = (ROOT / "pyproject.toml").read_text("utf-8")
    assert '"data" = "terrainkit/_bundled"' in pyproject
    assert data.root().joinpath("schema", "classify.schema.json").is_file()


def test_report_dash_is_the_page_on_standard_output(study_folder: Path, tmp_path: Path) -> None:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    argv = [sys.executable, "-m", "terrainkit", "report", study_folder, "-o", "-"]
    proc = subprocess.run(argv, capture_output=True, cwd=tmp_path, env=env, timeout=600)
    assert proc.returncode == 0, proc.stderr.decode()
    assert proc.stdout.startswith(b"<!DOCTYPE html>") and proc.stdout.rstrip().endswith(b"</html>")
    assert list(tmp_path.iterdir()) == []  # no file named '-' (nor '-.json')
    both = subprocess.run([*argv, "--format", "json"], capture_output=True, cwd=tmp_path, env=env)
    assert both.returncode == 2 and both.stdout == b""
    assert both.stderr.decode().count("\n") == 1 and "--format json" in both.stderr.decode()


def test_generate_and_study_summaries(study_folder: Path, tmp_path: Path) -> None:
    one = _json("generate", "-o", tmp_path / "one.geojson", "--small-left", "2", "--seed", "5",
                "--format", "json")  # fmt: skip
    assert _errors("generate", one) == [] and one["files"][0]["counts"]["small_left"] == 2
    many = _json("generate", "-o", tmp_path / "many", "--count", "2", "--large-right", "1",
                 "--seed", "5", "--format", "json")  # fmt: skip
    assert _errors("generate", many) == [] and len(many["files"]) == 2
    # the study again into its folder: every run reused, and the summary says so
    if b"--format" not in run("study", "--help").stdout:  # the study engineer's, in progress
        pytest.skip("study --format json is not in this tree yet")
    config = study_folder.parent / "small.toml"
    again = _json("study", config, "-o", study_folder, "--workers", "1", "--format", "json")
    assert _errors("study-summary", again) == []
    assert again["runs"] == len(list((study_folder / "runs").glob("*.json")))
