"""``terrainkit classify`` never imports pandas (issue 18 item 3: its import alone was ~90 MB of
a 100k-obstacle run's memory): every format is built from the records' plain columns
(``Classification._table``), and equals, value for value and byte for byte, what the pandas
route (``Classification.records``, the DataFrame Python users get) made of the same result."""

from __future__ import annotations

import csv
import io
import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest

from terrainkit import load_robot, load_terrain
from terrainkit._classified_geojson import classified_geojson
from terrainkit._csv_cells import neutralise_frame
from terrainkit._data import data_path
from terrainkit._io import json_bytes
from terrainkit._ogr_write import flat_properties
from terrainkit.classify import CLASSES, classify
from terrainkit.cli.classify import _csv, _table

ROOT = Path(__file__).resolve().parents[2]

_CHILD = """
import sys
from terrainkit.cli import main
try:
    main(sys.argv[1:], standalone_mode=False)
except SystemExit:
    pass
print(sorted(m for m in sys.modules if m == "pandas" or m.startswith("pandas.")))
"""


@pytest.mark.parametrize("fmt", ["table", "json", "csv", "geojson"])
@pytest.mark.parametrize("name", ["paper-3", "tests/data/strip.geojson"])
def test_classify_never_imports_pandas(fmt: str, name: str, tmp_path: Path) -> None:
    out = tmp_path / f"out.{fmt}"
    done = subprocess.run(
        [sys.executable, "-c", _CHILD, "classify", name, "--format", fmt, "-o", str(out)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        check=True,
    )
    assert done.stdout.strip().splitlines()[-1] == "[]", done.stdout + done.stderr
    assert out.stat().st_size > 100  # the output was written: the command ran to the end


# --- the pandas route, as classify took it before (the reference the plain columns must meet)


def _rows_via_frame(result: Any) -> list[dict[str, Any]]:
    return [
        {key: (list(value) if key == "ids" else value) for key, value in record.items()}
        for record in result.records.drop(columns="features").to_dict("records")
    ]


def _geojson_via_frame(result: Any) -> dict[str, Any]:
    document = result.terrain.to_geojson()
    features = document.pop("features")
    document["obstacle_counts"] = result.obstacle_counts
    document["features"] = features
    by_feature: dict[int, list[dict[str, Any]]] = {}
    for row in result.records.to_dict("records"):
        record = {k: row[k] for k in ("side", "class", "length")} | {"ids": list(row["ids"])}
        for feature_index in row["features"]:
            by_feature.setdefault(feature_index, []).append(record)
    severity = {name: rank for rank, name in enumerate(CLASSES)}.__getitem__
    for feature_index, placement in zip(result.terrain.indices, result.placements, strict=True):
        feature = features[feature_index]
        properties = feature["properties"] = feature.get("properties") or {}
        records = by_feature.get(feature_index)
        if records is None:
            properties.update({"class": None, "side": None, "length": None})
            properties["records"] = []
        else:
            sides = {r["side"] for r in records}
            properties["class"] = max((r["class"] for r in records), key=severity)
            properties["side"] = sides.pop() if len(sides) == 1 else "both"
            properties["length"] = max(r["length"] for r in records)
            properties["records"] = records
        properties["placement"] = placement
    features.extend(result._lane_features())
    return document


def _csv_via_frame(result: Any) -> str:
    records = result.records.drop(columns="features").copy()
    joined = [";".join(str(i) for i in ids) for ids in records["ids"]]
    records["ids"] = pd.Series(joined, index=records.index, dtype=object)
    records["placement"] = "on_path"
    terrain = result.terrain
    off = [k for k, p in enumerate(result.placements) if p != "on_path"]
    if off:
        bounds = result.survey.bounds[off]
        rest = pd.DataFrame(
            {
                "ids": [str(terrain.ids[k]) for k in off],
                "side": None,
                "length": np.nan,
                "class": None,
                "u_start": bounds[:, 0],
                "u_end": bounds[:, 2],
                "enters_at": np.nan,
                "placement": [result.placements[k] for k in off],
            }
        )
        rest = rest.sort_values(["placement", "u_start"], kind="stable")
        records = pd.concat([records, rest], ignore_index=True) if len(records) else rest
    buffer = io.StringIO()
    records = neutralise_frame(records)
    carriage = records["ids"].str.contains("\r", regex=False).any()
    quoting = csv.QUOTE_NONNUMERIC if carriage else csv.QUOTE_MINIMAL
    records.to_csv(buffer, index=False, lineterminator="\n", quoting=quoting)
    return buffer.getvalue()


def _table_rows_via_frame(result: Any) -> list[str]:
    return [
        f"{row['side']:6}{row['class']:>11}{row['length']:>9.2f}{row['u_start']:>9.2f}"
        f"{row['u_end']:>9.2f}{row['enters_at']:>11.2f}  " + ", ".join(str(i) for i in row["ids"])
        for row in result.records.to_dict("records")
    ]


# --- maps


def _square(x: float, y: float, size: float = 4.0) -> list[list[list[float]]]:
    return [[[x, y], [x + size, y], [x + size, y + size], [x, y + size], [x, y]]]


def _hostile(carriage: bool, shift: float = 0.0) -> dict[str, Any]:
    """Ids a spreadsheet would run or a CSV would break on, on and off the path, two squares
    that overlap (one record of two ids), an integer id, and obstacles behind the start; all
    ``shift`` mm farther ahead."""
    odd = "cr\rid" if carriage else "plain"
    places = [
        ('=HYPERLINK("x")', 10, 25),
        ("semi;colon", 13.5, 25),  # overlaps the first: one record, ids joined by ";"
        (7, 30, 30),
        ("-12.5", 45, -30),
        ("'quoted", 60, -2),  # between the lanes
        (odd, 80, 25),
        ('q"uo,te\n\u00e9', 95, -35),
        ("@off", 120, 90),
        ("+behind", -400, 0),
        ("\tbehind", -300, 50),
    ]
    features = [
        {
            "type": "Feature",
            "properties": {"kind": "start", "heading": 0.0},
            "geometry": {"type": "Point", "coordinates": [0.0, 0.0]},
        }
    ]
    for fid, x, y in places:
        features.append(
            {
                "type": "Feature",
                "id": fid,
                "properties": {},
                "geometry": {"type": "Polygon", "coordinates": _square(x + shift, y, 4.25)},
            }
        )
    return {"type": "FeatureCollection", "features": features}


def _results() -> list[tuple[str, Any]]:
    robot = load_robot()
    results = []
    for name in ("paper-1", "paper-2", "paper-3"):
        terrain = load_terrain(data_path("terrains", f"{name}.geojson"))
        results.append((name, classify(terrain, robot, None)))
    strip = load_terrain(ROOT / "tests" / "data" / "strip.geojson")
    results.append(("strip", classify(strip, robot, None)))
    for path in sorted((ROOT / "examples" / "curved-path").glob("*.geojson")):
        results.append((path.stem, classify(load_terrain(path), robot, None)))
    arc = json.loads((ROOT / "examples" / "curved-path" / "arc-left.geojson").read_text())
    for fid, x, y in (("=far", 100, 3000), ("far2", -50, -4000), ("-3", 150, -3000)):
        geometry = {"type": "Polygon", "coordinates": _square(x, y)}
        arc["features"].insert(  # first: the sort must move them last
            2, {"type": "Feature", "id": fid, "properties": {}, "geometry": geometry}
        )
    behind = {"type": "Polygon", "coordinates": _square(-300, 0)}  # outside, with bounds
    arc["features"].append({"type": "Feature", "id": "+b", "properties": {}, "geometry": behind})
    results.append(("arc-far", classify(load_terrain(arc), robot, None)))
    for carriage in (False, True):
        terrain = load_terrain(_hostile(carriage))
        results.append((f"hostile-cr{carriage:d}", classify(terrain, robot, None)))
        results.append((f"hostile-cr{carriage:d}-short", classify(terrain, robot, 5.0)))
    # a section that holds no record: only the off-path and outside rows
    results.append(("no-records", classify(load_terrain(_hostile(True, 1000)), robot, 0.0)))
    return results


RESULTS = _results()


def test_the_maps_cover_what_the_csv_writer_branches_on() -> None:
    names = [name for name, _ in RESULTS]
    assert {"arc-left", "s-curve"} <= set(names)  # curved paths
    by_name = dict(RESULTS)
    assert not len(by_name["no-records"].records)
    assert len(by_name["paper-3"].records)
    for name in ("hostile-cr0", "hostile-cr1"):
        result = by_name[name]
        assert any(len(ids) == 2 for ids in result.records["ids"])  # joined ids
        assert {"on_path", "off_path", "outside_section"} <= set(result.placements)
    # obstacles far beside a curved path have no bounds in its frame: missing cells, sorted last
    assert np.isnan(by_name["arc-far"].survey.bounds).any()
    assert '"cr\rid"' in _csv(by_name["hostile-cr1"])  # every text cell quoted


@pytest.mark.parametrize(("name", "result"), RESULTS, ids=[n for n, _ in RESULTS])
def test_plain_columns_equal_the_dataframe_route(name: str, result: Any) -> None:
    rows = result.to_dict()["records"]
    reference = _rows_via_frame(result)
    assert rows == reference
    assert [[type(v) for v in r.values()] for r in rows] == [
        [type(v) for v in r.values()] for r in reference
    ]
    assert json.dumps(rows) == json.dumps(reference)
    assert result.to_geojson() == _geojson_via_frame(result)
    assert classified_geojson(result) == json_bytes(flat_properties(_geojson_via_frame(result)))
    assert _csv(result) == _csv_via_frame(result)
    table = _table(result)
    rows_text = _table_rows_via_frame(result)
    assert ("\n".join(rows_text) in table) if rows_text else "no obstacles on the path" in table


@pytest.mark.parametrize("quoting", [csv.QUOTE_MINIMAL, csv.QUOTE_NONNUMERIC])
def test_float_cells_are_the_text_pandas_wrote(quoting: int) -> None:
    from terrainkit.cli.classify import _float_cells

    small = [0.1, 1e-05, 1e-4, -0.0, np.nan, 5e-324, 2.0 / 3.0, 1.5]
    values = np.array([*small, 1e16, 9999999999999998.0, 1.2345678901234568e17, 1e-300, -1e300])
    expected = pd.DataFrame({"x": values}).to_csv(
        index=False, header=False, lineterminator="\n", quoting=quoting
    )
    buffer = io.StringIO()
    cells = _float_cells(values, quoted=quoting == csv.QUOTE_NONNUMERIC)
    csv.writer(buffer, lineterminator="\n", quoting=quoting).writerows([c] for c in cells)
    assert buffer.getvalue() == expected
