"""A study of a map in a projected CRS (UTM metres), through real processes.

The strip (``tests/data/strip.geojson``, millimetres) is written again in EPSG:32633 metres,
500 km east and 5,500 km north. The study measures both in local millimetres from their starts,
so they must walk the same distances, and the folder's classified copy of the UTM map must be the
mm map's copy (in the same local frame) for ``terrainkit report`` to draw it. Before the copy
was written in the local frame, its start sat at local (0, 0) among obstacles in metres and the
report refused the folder (exit 2, "the map spans beyond +-1e+09 mm from its start").
"""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[2]
STRIP = ROOT / "tests" / "data" / "strip.geojson"
EAST, NORTH = 500_000.0, 5_500_000.0

STUDY = """
[study]
name = "projected"
terrains = ["strip-utm.geojson", "strip.geojson"]
actions = [6, 12]
runs = 1
evaluators = ["optimal", "tripod"]
seed = 1
"""


def _in_metres(coordinates: Any) -> Any:
    if isinstance(coordinates[0], (int, float)):
        return [EAST + coordinates[0] / 1000, NORTH + coordinates[1] / 1000]
    return [_in_metres(part) for part in coordinates]


def _run(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    command = [sys.executable, "-m", "terrainkit", *args]
    return subprocess.run(command, cwd=cwd, env=env, capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    here = tmp_path_factory.mktemp("projected-study")
    document = json.loads(STRIP.read_text(encoding="utf-8"))
    (here / "strip.geojson").write_text(json.dumps(document), encoding="utf-8")
    for feature in document["features"]:
        feature["geometry"]["coordinates"] = _in_metres(feature["geometry"]["coordinates"])
        if "distance" in feature["properties"]:  # the start's path length is in map units too
            feature["properties"]["distance"] /= 1000
    document.pop("crs", None)
    document["terrainkit"] = {"units": "m", "crs": "EPSG:32633"}
    (here / "strip-utm.geojson").write_text(json.dumps(document), encoding="utf-8")
    (here / "study.toml").write_text(STUDY, encoding="utf-8")
    done = _run("study", "study.toml", "-o", "out", cwd=here)
    assert done.returncode == 0, done.stderr
    return here


def test_the_projected_map_walks_as_the_millimetre_map(folder: Path) -> None:
    with open(folder / "out" / "results.csv", newline="", encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    walked = {(r["terrain"], r["evaluator"], r["m"]): float(r["distance"]) for r in rows}
    assert len(walked) == 8
    for (terrain, evaluator, m), distance in walked.items():
        if terrain == "strip-utm":
            assert distance == walked[("strip", evaluator, m)]
    # the strip's own figures (tests/data/strip.geojson's docstring): blocked at 94 mm
    assert walked[("strip-utm", "optimal", "12")] == 94.0


def test_its_copy_is_in_the_local_millimetre_frame(folder: Path) -> None:
    copies = folder / "out" / "terrains"
    utm = json.loads((copies / "strip-utm.geojson").read_text(encoding="utf-8"))
    mm = json.loads((copies / "strip.geojson").read_text(encoding="utf-8"))
    assert utm["crs"] == mm["crs"]
    assert utm["terrainkit"]["counts"] == mm["terrainkit"]["counts"]
    assert len(utm["features"]) == len(mm["features"])
    for a, b in zip(utm["features"], mm["features"], strict=True):
        assert _rounded(a["properties"]) == _rounded(b["properties"])
        flat_a, flat_b = _flat(a["geometry"]["coordinates"]), _flat(b["geometry"]["coordinates"])
        assert len(flat_a) == len(flat_b)
        # metres to mm and back through 5.5e6: float64 keeps ~1e-9 m, i.e. 1e-6 mm
        assert max(abs(p - q) for p, q in zip(flat_a, flat_b, strict=True)) < 1e-6


def test_its_report_is_written(folder: Path) -> None:
    done = _run("report", "out", cwd=folder)
    assert done.returncode == 0, done.stderr
    assert (folder / "out" / "report.html").stat().st_size > 0


def _rounded(value: Any) -> Any:
    # lengths carry the metres' float noise (8 mm reads 7.99999997): equal to 1e-6 mm
    if isinstance(value, float):
        return round(value, 6)
    if isinstance(value, dict):
        return {k: _rounded(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_rounded(v) for v in value]
    return value


def _flat(coordinates: Any) -> list[float]:
    if isinstance(coordinates[0], (int, float)):
        return [float(c) for c in coordinates]
    return [c for part in coordinates for c in _flat(part)]
