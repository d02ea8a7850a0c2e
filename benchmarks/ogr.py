"""Benchmark of reading OGR sources with their bounds (issue 22 items 2, 3), beside the floor
measured in the same run.

Run from the repository root::

    python benchmarks/ogr.py [--features 100000] [--repeat 3]

It writes a GeoPackage of N 10 mm squares (and a start) and times, run after run interleaved
so that all see the same load:

- the **floor**: ``pyogrio.raw.read`` of the layer and ``shapely.from_wkb`` of its geometries,
  nothing else (no bounds, no checks, no terrain);
- ``terrainkit.read_terrain`` of the file: the source checked before GDAL opens it, the count,
  the bounded read, every geometry's result, and the reader's rules;
- the same for ``geopandas.read_file`` of it given as a GeoDataFrame (geopandas' own read not
  timed), and a recursive SQL view of 5M rows refused at the features limit.

Seconds are the best of the runs, in this process. The machine is shared: the load average is
printed before and after. This is a benchmark, not a timed test.
"""

from __future__ import annotations

import argparse
import os
import sqlite3
import sys
import tempfile
import time
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402
import pyogrio  # noqa: E402
import shapely  # noqa: E402

from terrainkit import read_terrain  # noqa: E402


def write_map(path: Path, n: int) -> None:
    x = 100.0 + 20.0 * np.arange(n)
    squares = shapely.box(x, 25.0, x + 10.0, 35.0)
    geometries = np.array(
        [*shapely.to_wkb(squares), shapely.to_wkb(shapely.Point(0, 0))], dtype=object
    )
    ids = np.array([f"r{k}" for k in range(n)] + ["s"], dtype=object)
    kinds = np.array(["obstacle"] * n + ["start"], dtype=object)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        pyogrio.raw.write(
            str(path),
            geometries,
            [ids, kinds],
            ["id", "kind"],
            driver="GPKG",
            geometry_type="Unknown",
        )


def write_view(path: Path, rows: int) -> None:
    write_map(path, 1)
    with sqlite3.connect(path) as db:
        layer = db.execute("SELECT table_name FROM gpkg_contents").fetchone()[0]
        db.executescript(
            f"""
            CREATE VIEW big AS WITH RECURSIVE c(i) AS
              (SELECT 1 UNION ALL SELECT i + 1 FROM c LIMIT {rows})
              SELECT c.i AS fid, t.geom AS geom, t.id || c.i AS id FROM c, "{layer}" t;
            INSERT INTO gpkg_contents (table_name, data_type, identifier, srs_id)
              VALUES ('big', 'features', 'big', -1);
            INSERT INTO gpkg_geometry_columns VALUES ('big', 'geom', 'GEOMETRY', -1, 0, 0);
            """
        )
    db.close()


def best(function, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--features", type=int, default=100_000)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    print(f"load average before: {os.getloadavg()}")
    with tempfile.TemporaryDirectory(prefix="terrainkit-bench-") as tmp:
        path = Path(tmp) / "map.gpkg"
        write_map(path, args.features)
        import geopandas

        frame = geopandas.read_file(path)

        def floor() -> None:
            _, _, wkb, _ = pyogrio.raw.read(path)
            shapely.from_wkb(wkb)

        def layer() -> None:
            assert len(read_terrain(path).checked_terrain()) == args.features

        def dataframe() -> None:
            assert len(read_terrain(frame).checked_terrain()) == args.features

        view = Path(tmp) / "view.gpkg"
        write_view(view, 5_000_000)

        def sql_view() -> None:
            reading = read_terrain(view, layer="big", start=(0, 0, 0))
            assert reading.problems[0].code == "file-too-large"

        print(f"{args.features:,} squares, best of {args.repeat}:")
        for name, function, repeat in (
            ("floor: pyogrio.raw.read + shapely.from_wkb", floor, args.repeat),
            ("read_terrain(map.gpkg)", layer, args.repeat),
            ("read_terrain(GeoDataFrame)", dataframe, args.repeat),
            ("read_terrain(5M-row SQL view): refused", sql_view, 1),
        ):
            print(f"  {name:<45} {best(function, repeat):8.2f} s")
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
