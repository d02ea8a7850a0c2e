"""OGR layers written the way other tools write them, for the hostile-input tests: WKB of every
geometry kind GDAL hands over (hand-packed where shapely has none: Triangle, TIN, curves, ZM),
written by pyogrio into a GeoPackage, FlatGeobuf or Shapefile, and a process runner that holds
a command to a time and memory bound."""

from __future__ import annotations

import os
import resource
import struct
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import shapely

#: The address-space bound of a command run by :func:`bounded_run` (bytes).
MEMORY = 1536 * 2**20
#: Its time bound, generous for a loaded 2-core machine (s).
TIMEOUT = 120

#: An obstacle on the left lane ahead of the default robot's start: 10 mm long, small.
SQUARE = [(100.0, 25.0), (110.0, 25.0), (110.0, 35.0), (100.0, 35.0), (100.0, 25.0)]
TRIANGLE = [(100.0, 25.0), (110.0, 25.0), (100.0, 35.0), (100.0, 25.0)]


def _points(points: list[tuple[float, ...]], fmt: str = "<dd") -> bytes:
    return struct.pack("<I", len(points)) + b"".join(struct.pack(fmt, *p) for p in points)


def _head(code: int) -> bytes:
    return b"\x01" + struct.pack("<I", code)


def polygon(points: list[tuple[float, float]] = SQUARE) -> bytes:
    return shapely.to_wkb(shapely.Polygon(points))


def triangle(points: list[tuple[float, float]] = TRIANGLE) -> bytes:
    return _head(17) + struct.pack("<I", 1) + _points(points)


def tin() -> bytes:
    return _head(16) + struct.pack("<I", 1) + triangle()


def polyhedral_surface() -> bytes:
    return _head(15) + struct.pack("<I", 1) + polygon()


def circle(x: float = 105.0, y: float = 30.0, r: float = 5.0) -> bytes:
    """A CurvePolygon: one CircularString ring, a circle of radius ``r`` about (x, y)."""
    ring = _head(8) + _points([(x - r, y), (x, y + r), (x + r, y), (x, y - r), (x - r, y)])
    return _head(10) + struct.pack("<I", 1) + ring


def compound_curve() -> bytes:
    ring = _head(8) + _points([(95.0, 30.0), (100.0, 35.0), (105.0, 30.0)])
    return _head(9) + struct.pack("<I", 1) + ring


def multi_surface() -> bytes:
    return _head(12) + struct.pack("<I", 1) + circle()


def polygon_zm() -> bytes:
    """An ISO WKB Polygon ZM (type 3003): Z 7 and M 9 at every vertex."""
    return _head(3003) + struct.pack("<I", 1) + _points([(*p, 7.0, 9.0) for p in SQUARE], "<dddd")


def wkt(text: str) -> bytes:
    return shapely.to_wkb(shapely.from_wkt(text))


def write_layer(
    path: Path,
    geometries: list[bytes | None],
    *,
    ids: list[str] | None = None,
    kinds: list[str | None] | None = None,
    crs: str | None = None,
    driver: str = "GPKG",
    layer: str | None = None,
    extra: dict[str, list] | None = None,
) -> Path:
    """One layer of ``geometries`` (WKB or ``None``), with ``id`` and ``kind`` fields."""
    n = len(geometries)
    ids = ids or [f"f{k}" for k in range(n)]
    kinds = kinds or ["obstacle"] * n
    names, columns = ["id", "kind"], [np.array(ids, dtype=object), np.array(kinds, dtype=object)]
    for name, values in (extra or {}).items():
        names.append(name)
        columns.append(np.array(values, dtype=object))
    options = {"SPATIAL_INDEX": "NO"} if driver in ("FlatGeobuf", "GPKG") else {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "'crs' was not provided": a local map has none
        import pyogrio

        pyogrio.raw.write(
            str(path),
            np.array(geometries, dtype=object),
            columns,
            names,
            driver=driver,
            geometry_type="Unknown" if driver != "ESRI Shapefile" else "Polygon",
            crs=crs,
            layer=layer,
            append=layer is not None and path.exists(),
            layer_options=options,
        )
    return path


def _address_space() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY, MEMORY))


def bounded_run(
    *args: str | Path, env: dict[str, str] | None = None
) -> subprocess.CompletedProcess:
    """``python -m terrainkit ARGS`` as a real process within :data:`TIMEOUT` and
    :data:`MEMORY`; text output."""
    return _bounded(["-m", "terrainkit", *map(str, args)], env)


def bounded_python(code: str, *, env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    """``python -c CODE`` within the same bounds (a Python object that would hang or grow)."""
    return _bounded(["-c", code], env)


def _bounded(argv: list[str], env: dict[str, str] | None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, *argv],
        capture_output=True,
        text=True,
        env={**os.environ, **(env or {})},
        timeout=TIMEOUT,
        preexec_fn=_address_space,
        check=False,
    )


def error_line(proc: subprocess.CompletedProcess) -> str:
    """The one stderr line of a refused command: exit 2, no traceback."""
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, lines
    assert lines[0].startswith("terrainkit: error: "), lines
    return lines[0]
