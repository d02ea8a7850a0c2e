"""``terrainkit report`` on a tampered study folder: exit 2, one line naming the file, no traceback.

Also: the report never writes over the study's files, and its HTML and JSON copy never share a
path. Whole folders are fuzzed with hypothesis (a few examples: each builds a report).
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

ROOT = Path(__file__).resolve().parents[2]


def _cells(column: str, value: str) -> Callable[[Path], None]:
    def change(folder: Path) -> None:
        frame = pd.read_csv(folder / "results.csv", dtype=str, keep_default_na=False)
        frame.loc[0, column] = value
        frame.to_csv(folder / "results.csv", index=False)

    return change


def _drop(column: str) -> Callable[[Path], None]:
    def change(folder: Path) -> None:
        frame = pd.read_csv(folder / "results.csv", dtype=str, keep_default_na=False)
        frame.drop(columns=[column]).to_csv(folder / "results.csv", index=False)

    return change


def _write(name: str, text: str) -> Callable[[Path], None]:
    return lambda folder: (folder / name).write_text(text)


TAMPERED = {
    "study.json is a list": (_write("study.json", "[]"), "study.json: not a JSON object"),
    "study.json config a list": (_write("study.json", '{"config": []}'), "config: must be"),
    "study.json specs": (_write("study.json", '{"specs": {"q": 3}}'), "specs: must be"),
    "header only": (
        lambda f: (f / "results.csv").write_text(
            (f / "results.csv").read_text().splitlines()[0] + "\n"
        ),
        "holds no runs",
    ),
    "distance text": (_cells("distance", "abc"), "column 'distance' is not finite numbers"),
    "distance nan": (_cells("distance", "nan"), "column 'distance' is not finite numbers"),
    "distance inf": (_cells("distance", "-inf"), "column 'distance' is not finite numbers"),
    "missing seed": (_drop("seed"), "missing columns seed"),
    "missing optimum": (_drop("optimal_distance"), "missing columns optimal_distance"),
    "cycles_to_max 1.5": (_cells("cycles_to_max", "1.5"), "column 'cycles_to_max' is not integ"),
    "cycles_to_max > cycles": (_cells("cycles_to_max", "99999"), "is more than its cycles"),
    "m 1e23": (_cells("m", str(10**23)), "column 'm' is not integers"),
    "m 0": (_cells("m", "0"), "column 'm' is not integers"),
    "actions unknown leg": (_cells("actions", "X9"), "column 'actions': action 1"),
    "actions count": (_cells("actions", "R1"), "actions where m is"),
    "advances text": (_cells("advances", "a,b"), "column 'advances'"),
    "a run twice": (
        lambda f: (f / "results.csv").write_text(
            (f / "results.csv").read_text() + (f / "results.csv").read_text().splitlines()[1]
        ),
        "repeats the run of row 1",
    ),
    "classified copy a list": (
        _write("terrains/paper-1.geojson", "[]"),
        "paper-1.geojson: not a classified terrain",
    ),
    "results.csv a folder": (
        lambda f: ((f / "results.csv").unlink(), (f / "results.csv").mkdir()),
        "results.csv: not a file",
    ),
}


@pytest.mark.parametrize("case", list(TAMPERED))
def test_a_tampered_folder_is_one_line_exit_2(cli, real_out: Path, copy_out, case: str) -> None:
    change, message = TAMPERED[case]
    folder = copy_out(real_out)
    change(folder)
    result = cli("report", folder, "-o", folder.parent / "r.html")
    assert result.exit_code == 2, result.stderr
    assert result.stderr.startswith("terrainkit: error: ") and result.stderr.count("\n") == 1
    assert message in result.stderr and "Traceback" not in result.stderr


@pytest.mark.parametrize("case", ["study.json is a list", "m 1e23", "distance nan"])
def test_a_tampered_folder_as_a_real_process(real_out: Path, copy_out, case: str) -> None:
    change, message = TAMPERED[case]
    folder = copy_out(real_out)
    change(folder)
    done = subprocess.run(
        [sys.executable, "-m", "terrainkit", "report", str(folder)],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert done.stderr.count("\n") == 1 and message in done.stderr


@pytest.mark.parametrize("target", ["study.json", "results.csv", "runs/a.html", "terrains/x.html"])
def test_the_report_never_writes_over_the_study(cli, real_out, copy_out, target: str) -> None:
    folder = copy_out(real_out)
    before = {p: p.read_bytes() for p in folder.rglob("*") if p.is_file()}
    result = cli("report", folder, "-o", folder / target)
    assert result.exit_code == 2 and "is a file of the study folder" in result.stderr
    assert result.stderr.count("\n") == 1
    assert {p: p.read_bytes() for p in folder.rglob("*") if p.is_file()} == before


def test_the_html_is_never_its_own_json_copy(cli, real_out, copy_out, tmp_path: Path) -> None:
    folder = copy_out(real_out)
    for name in ("x.json", "x.JSON"):
        result = cli("report", folder, "-o", tmp_path / name)
        assert result.exit_code == 2 and "name ending in .html" in result.stderr
        assert not (tmp_path / name).exists()
    assert cli("report", folder, "-o", tmp_path / "x").exit_code == 0
    assert (tmp_path / "x").read_text().lstrip().lower().startswith("<!doctype html")
    json.loads((tmp_path / "x.json").read_text())


def test_a_formula_terrain_name_round_trips_through_results_csv(tmp_path: Path) -> None:
    """A terrain file named ``=1+2.geojson``: neutralised on disk, restored when read."""
    from planner.study import load_study, read_results, run_study
    from planner.study.executors import LocalExecutor
    from terrainkit._data import data_path

    (tmp_path / "maps").mkdir()
    shutil.copy(data_path("terrains", "paper-1.geojson"), tmp_path / "maps" / "=1+2.geojson")
    study_file = tmp_path / "s.toml"
    study_file.write_text(
        "[study]\nterrains = ['maps/*.geojson']\nactions = [3]\nevaluators = ['tripod']\n"
    )
    with LocalExecutor(workers=1) as pool:
        run_study(load_study(study_file), tmp_path / "out", executor=pool)
    text = (tmp_path / "out" / "results.csv").read_text()
    assert "\n'=1+2," in text and "\n=1+2," not in text
    frame = read_results(tmp_path / "out")
    assert set(frame["terrain"]) == {"=1+2"} and frame["m"].dtype == "int64"
    assert frame["distance"].dtype == "float64"
    json.loads((tmp_path / "out" / "study.json").read_text(), parse_constant=_no_constant)


def _no_constant(name: str) -> None:
    raise AssertionError(f"not RFC 8259 JSON: {name}")


_TEXTS = st.one_of(
    st.sampled_from(["", "nan", "inf", "-1", "1.5", "1e400", str(10**23), "R1", "-", "=1+2"]),
    st.text(max_size=12),
    st.integers(-(10**25), 10**25).map(str),
)
_JSON = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats(allow_nan=False) | st.text(max_size=8),
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=8), inner),
    max_leaves=8,
)


@settings(max_examples=8, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    cells=st.lists(st.tuples(st.integers(0, 20), st.integers(0, 200), _TEXTS), max_size=3),
    meta=st.none() | _JSON,
    member=st.sampled_from(["config", "specs", "seeds", "versions", "config_hash", "created"]),
)
def test_fuzzed_folders_never_crash_the_report(real_out, tmp_path_factory, cells, meta, member):
    folder = tmp_path_factory.mktemp("fuzz") / "out"
    shutil.copytree(real_out, folder)
    frame = pd.read_csv(folder / "results.csv", dtype=str, keep_default_na=False)
    for column, row, text in cells:
        frame.iloc[row % len(frame), column % len(frame.columns)] = text
    frame.to_csv(folder / "results.csv", index=False)
    if meta is not None:
        document = json.loads((folder / "study.json").read_text())
        document[member] = meta
        (folder / "study.json").write_text(json.dumps(document))
    done = subprocess.run(
        [sys.executable, "-m", "terrainkit", "report", str(folder)],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert "Traceback" not in done.stderr, done.stderr
    assert done.returncode in (0, 2), done.stderr
    if done.returncode == 2:
        assert done.stderr.count("\n") == 1
