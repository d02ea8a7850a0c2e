"""``terrainkit study`` on hostile input: limits, tampered folders, --force, inputs in OUT, fuzz.

Each case is exit 2 (or the documented result), one line on stderr, no traceback.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

ROOT = Path(__file__).resolve().parents[2]
TINY = """
[study]
terrains = ["terrains/paper-1.geojson"]
actions = [3]
evaluators = ["tripod"]
"""


def _one_line(result, code: int = 2) -> str:
    assert result.exit_code == code, result.stderr
    assert "Traceback" not in result.stderr
    assert result.stderr.count("\n") == 1 and result.stderr.startswith("terrainkit: error: ")
    return result.stderr


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ("runs = 1000000000", "over the study-runs limit of 10,000 runs; raise it with TERRAIN"),
        ("cycles = 1000000000000", "over the study-cycles limit of 1,000,000 cycles"),
        ("actions = [3, 100000]", "study.actions: m = 100000: over the study-m limit"),
        # each number within its own limit, their product (101 m × 10,000 runs) is not
        (
            f"actions = {list(range(1, 102))}\nruns = 10000",
            "1,010,000 runs in all: over the study-tasks limit of 1,000,000 runs; "
            "raise it with TERRAINKIT_MAX_TASKS",
        ),
    ],
)
def test_study_limits(cli, write_study, tmp_path: Path, line: str, message: str) -> None:
    text = TINY.replace("actions = [3]\n", "" if line.startswith("actions") else "actions = [3]\n")
    result = cli("study", write_study(text + line + "\n"), "-o", tmp_path / "out")
    assert message in _one_line(result) and not (tmp_path / "out").exists()


def test_a_limit_is_raised_by_its_variable(write_study, tmp_path: Path) -> None:
    path = write_study(TINY + "runs = 3\n")
    done = subprocess.run(
        [sys.executable, "-m", "terrainkit", "study", str(path), "-o", str(tmp_path / "o")],
        capture_output=True,
        text=True,
        env={"PATH": "/usr/bin:/bin", "TERRAINKIT_MAX_RUNS": "2", "PYTHONPATH": str(ROOT)},
    )
    assert done.returncode == 2 and "TERRAINKIT_MAX_RUNS" in done.stderr
    assert "Traceback" not in done.stderr and done.stderr.count("\n") == 1


def test_the_study_prints_its_size_first(cli, write_study, tmp_path: Path) -> None:
    result = cli("study", write_study(TINY), "-o", tmp_path / "out")
    assert result.exit_code == 0
    assert result.stderr.splitlines()[0].startswith("study study: 2 runs")


def test_a_bad_scheduler_address(cli, write_study, tmp_path: Path) -> None:
    path = write_study(TINY)
    for address in ("not a url", "tcp://host", "tcp://h:99999"):
        result = cli(
            "study", path, "-o", tmp_path / "o", "--executor", "dask", "--scheduler", address
        )
        assert "not a scheduler address" in _one_line(result)


@pytest.fixture
def done_out(cli, write_study, tmp_path: Path) -> tuple[Path, Path]:
    path = write_study(TINY)
    out = tmp_path / "out"
    assert cli("study", path, "-o", out).exit_code == 0
    return path, out


def _run_file(out: Path) -> Path:
    return sorted((out / "runs").glob("*.json"))[0]


@pytest.mark.parametrize(
    "damage",
    [
        lambda p: p.write_text("[]"),
        lambda p: p.write_text(
            json.dumps({k: v for k, v in json.loads(p.read_text()).items() if k != "timing"})
        ),
        lambda p: p.write_text(p.read_text().replace('"actions": [', '"actions": 5, "x": [')),
        lambda p: p.write_text("{"),
    ],
)
def test_a_damaged_run_file_is_run_again_with_a_warning(cli, done_out, damage) -> None:
    path, out = done_out
    before = (out / "results.csv").read_text().splitlines()
    damage(_run_file(out))
    result = cli("study", path, "-o", out)
    assert result.exit_code == 0 and "Traceback" not in result.stderr
    assert "not a stored run of this study" in result.stderr
    after = (out / "results.csv").read_text().splitlines()
    strip = lambda lines: [line.rsplit(",", 1)[0] for line in lines]  # noqa: E731 - no wall_s
    assert strip(after) == strip(before)


@pytest.mark.parametrize("name", ["results.csv", "complexity.csv", "runs", "terrains"])
def test_a_study_file_replaced_by_something_else(cli, done_out, name: str) -> None:
    path, out = done_out
    target = out / name
    if target.is_dir():
        import shutil

        shutil.rmtree(target)
        target.write_text("x")
    else:
        target.unlink()
        target.mkdir()
    assert "remove it, or write to another folder" in _one_line(cli("study", path, "-o", out))


def test_force_removes_only_what_the_study_wrote(cli, done_out, write_study) -> None:
    _, out = done_out
    mine = out / "terrains" / "my-notes.geojson"
    mine.write_text("keep me")
    (out / "runs" / "notes.txt").write_text("keep me too")
    (out / "report.html").write_text("a report")
    changed = write_study(TINY.replace("[3]", "[3, 6]"))
    assert "different study" in _one_line(cli("study", changed, "-o", out))
    result = cli("study", changed, "-o", out, "--force")
    assert result.exit_code == 0, result.stderr
    assert mine.read_text() == "keep me" and (out / "runs" / "notes.txt").is_file()
    assert (out / "report.html").is_file()
    recorded = json.loads((out / "study.json").read_text())["files"]
    assert "terrains/paper-1.geojson" in recorded and "results.csv" in recorded


def test_force_on_a_folder_with_a_file_in_the_way_is_refused(cli, write_study, tmp_path) -> None:
    out = tmp_path / "mine"
    (out / "terrains").mkdir(parents=True)
    (out / "terrains" / "paper-1.geojson").write_text("the user's own")
    result = cli("study", write_study(TINY), "-o", out, "--force")
    assert "is in the way" in _one_line(result)
    assert (out / "terrains" / "paper-1.geojson").read_text() == "the user's own"


def test_an_input_inside_the_output_folder_is_refused(cli, study_dir: Path) -> None:
    """``-o .`` beside ``terrains/``: the study would write its copy over its input."""
    path = study_dir / "s.toml"
    path.write_text(TINY)
    before = (study_dir / "terrains" / "paper-1.geojson").read_bytes()
    result = cli("study", path, "-o", study_dir, "--force")
    assert "is an input of this study inside its output folder" in _one_line(result)
    assert (study_dir / "terrains" / "paper-1.geojson").read_bytes() == before


def test_a_tampered_folder_as_a_real_process(done_out) -> None:
    path, out = done_out
    (out / "results.csv").unlink()
    (out / "results.csv").mkdir()
    done = subprocess.run(
        [sys.executable, "-m", "terrainkit", "study", str(path), "-o", str(out)],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert done.stderr.count("\n") == 1 and "results.csv: is a folder" in done.stderr


_VALUES = st.one_of(
    st.integers(-3, 10**13),
    st.floats(allow_nan=True),
    st.text(max_size=6),
    st.booleans(),
    st.lists(st.integers(-2, 2000), max_size=3),
    st.just(["terrains/paper-1.geojson"]),
    st.just(["tripod"]),
    st.just({"gamma": 1.5}),
)
_KEYS = st.sampled_from(
    ["name", "terrains", "robot", "actions", "runs", "cycles", "evaluators", "seed", "bogus"]
)


def _toml(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return {"nan": "nan", "inf": "inf", "-inf": "-inf"}.get(repr(value), repr(value))
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {_toml(v)}" for k, v in value.items()) + "}"
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return json.dumps(value)


@settings(max_examples=25, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(changes=st.dictionaries(_KEYS, _VALUES, max_size=3))
def test_fuzzed_study_files_never_crash(cli, study_dir: Path, tmp_path_factory, changes) -> None:
    table = {"terrains": ["terrains/paper-1.geojson"], "actions": [3], "evaluators": ["tripod"]}
    table.update(changes)
    text = "[study]\n" + "".join(f"{k} = {_toml(v)}\n" for k, v in table.items())
    path = study_dir / "fuzz.toml"
    path.write_text(text, encoding="utf-8", errors="surrogateescape")
    out = tmp_path_factory.mktemp("fuzz") / "out"
    result = cli("study", path, "-o", out, "--workers", "1")
    assert result.exit_code in (0, 1, 2), result.stderr
    if result.exit_code != 0:
        assert result.stderr.startswith("terrainkit: error: ") and result.stderr.count("\n") == 1
