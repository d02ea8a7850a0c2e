"""Heightmaps in: an elevation raster (a file or an array) read as a terrain's obstacle map.

A heightmap is read in three ways, all ending in :func:`heightmap_document`:

- any GDAL raster (GeoTIFF, ...) through rasterio (the ``gis`` extra): band 1, its
  geotransform and CRS, its NoData value;
- an ESRI ASCII grid (``.asc``, the 6-line text header) natively, so that a heightmap reads on
  the default install without GDAL; a ``.prj`` beside it gives its CRS, as in GDAL;
- a NumPy ``.npy`` file or an array from Python, which need a cell size: row 0 is the north
  edge, and the raster is placed with the middle of its west edge at (0, 0), so the default
  start (0, 0, heading 0) walks east across its middle.

Units and CRS are those of vector maps (:mod:`terrainkit.frame`): a raster without a CRS is in
mm (its cell size, origin and heights); a raster in a projected CRS is in the CRS's linear
unit, heights too, measured in mm from its start (``--start`` in the raster's units, required);
a geographic CRS is refused. Rotated or sheared geotransforms, non-square cells and mirrored
(east-to-west) rasters are refused in one line; a south-up raster is read flipped. NoData
cells are obstacles (unknown ground). The obstacles are :func:`terrainkit.heights
.heightmap_features`' (ids ``cell-obstacle-N`` in raster order), their coordinates the
raster's own cell edges in map units, their ``height_max``, ``height_min`` (mm) and ``area``
(mm²). Limits (:mod:`terrainkit.limits`): ``raster-bytes`` and ``raster-cells`` before any cell
is read, ``heightmap-polygons`` before any polygon is built.
"""

from __future__ import annotations

import math
import os
import stat
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from terrainkit._ogr_source import SourceRefused, local_stat
from terrainkit.frame import Frame, frame_of
from terrainkit.limits import LIMITS

if TYPE_CHECKING:
    from terrainkit._heightmap import HeightmapOptions

__all__ = [
    "RASTER_SUFFIXES",
    "Grid",
    "RasterRefused",
    "array_grid",
    "heightmap_document",
    "is_raster_source",
    "read_grid",
]

#: Suffixes read as heightmaps (any other file whose first bytes are a TIFF's or a .npy's too).
RASTER_SUFFIXES = frozenset(
    {".tif", ".tiff", ".gtiff", ".asc", ".npy", ".img", ".dem", ".hgt", ".bil", ".flt", ".nc"}
    | {".grd", ".bt", ".rst", ".sdat", ".ter", ".bag", ".kea"}
)
_MAGIC = (b"II*\x00", b"MM\x00*", b"II+\x00", b"MM\x00+", b"\x93NUMPY")
#: The side of a cell (mm) a heightmap may have: a micrometre to a kilometre.
CELL_RANGE = (1e-3, 1e6)
NEEDS_STEP = "a heightmap needs a step height: --step-height H (mm), heights= in Python"


class RasterRefused(SourceRefused):
    """A heightmap that cannot be read; ``code`` is its problem code."""


@dataclass(frozen=True)
class Grid:
    """A raster as read: ``heights`` in map units (row 0 north), the side of a cell and the
    north-west corner of cell (0, 0) in map units, the CRS (``None``: mm) and NoData value."""

    heights: np.ndarray
    cell: float
    origin: tuple[float, float]
    crs: str | None = None
    nodata: float | None = None


def is_raster_source(path: str | os.PathLike[str], head: bytes = b"") -> bool:
    """Whether ``path`` is a heightmap: by its suffix, or by its first bytes."""
    if isinstance(path, str) and path == "-":
        return False
    return Path(path).suffix.lower() in RASTER_SUFFIXES or head.startswith(_MAGIC)


def read_grid(path: str | os.PathLike[str], cell_size: float | None = None) -> Grid:
    """The heightmap file ``path`` as a :class:`Grid`; ``cell_size`` (mm) for a ``.npy``.

    Raises
    ------
    RasterRefused
        Missing, too large, corrupt or of a geometry terrainkit does not read.
    """
    text = os.fsdecode(os.fspath(path))
    size = _check_file(text)
    _check_size("raster-bytes", size, f"{size:,} bytes")
    head = _head(text)
    if head.startswith(b"\x93NUMPY") or text.lower().endswith(".npy"):
        return _read_npy(text, cell_size)
    if text.lower().endswith(".asc") or head[:5].lower() == b"ncols":
        return _read_asc(text, cell_size)
    return _read_gdal(text, cell_size)


def array_grid(heights: Any, cell_size: float, origin: tuple[float, float] | None = None) -> Grid:
    """An array (mm, row 0 north) as a :class:`Grid`; ``origin`` the north-west corner of cell
    (0, 0), default: the middle of the west edge at (0, 0)."""
    grid = _float_grid(heights, "the array")
    if origin is None:
        origin = (0.0, grid.shape[0] * cell_size / 2)
    return Grid(grid, float(cell_size), (float(origin[0]), float(origin[1])))


def heightmap_document(
    grid: Grid, options: HeightmapOptions, window: float
) -> tuple[dict[str, Any], list[tuple[str, str]]]:
    """The obstacle map of ``grid`` (a FeatureCollection in its map units, without start) and
    the frame's problems as ``(code, message)`` (a geographic CRS: ``units-degrees``)."""
    from terrainkit.heights import _labelled, _polygons

    frame, problems = _frame(grid.crs)
    if problems:
        return {"type": "FeatureCollection", "features": []}, problems
    mm = frame.mm_per_unit
    missing = ~np.isfinite(grid.heights)
    if grid.nodata is not None and math.isfinite(grid.nodata):
        missing |= grid.heights == grid.nodata
    heights = grid.heights * mm if mm != 1.0 else grid.heights
    cell_mm = grid.cell * mm
    if not CELL_RANGE[0] <= cell_mm <= CELL_RANGE[1]:
        raise RasterRefused(
            f"cells of {cell_mm:g} mm; a heightmap's cells are {CELL_RANGE[0]:g} mm to 1 km"
        )
    labels, count, heights = _labelled(heights, missing, cell_mm, options.step_height, window)
    _check_size("heightmap-polygons", count, f"{count:,} obstacle regions")
    features = _polygons(labels, count, heights, grid.cell, grid.origin, cell_area=cell_mm**2)
    return {"type": "FeatureCollection", "features": features}, []


def _frame(crs: str | None) -> tuple[Frame, list[tuple[str, str]]]:
    return frame_of({}, crs)


# --------------------------------------------------------------------------------------------
# The formats


def _read_npy(path: str, cell_size: float | None) -> Grid:
    if cell_size is None:
        raise RasterRefused(
            "a .npy heightmap has no cell size: give --cell-size MM (cell_size= in Python)"
        )
    try:
        array = np.load(path, mmap_mode="r", allow_pickle=False)
    except (ValueError, OSError, EOFError) as exc:
        raise RasterRefused(f"not a NumPy .npy array file ({_short(exc)})") from None
    if not isinstance(array, np.ndarray):
        raise RasterRefused("a .npz archive, not one .npy array")
    if array.ndim != 2:
        raise RasterRefused(f"a {array.ndim}-D array {array.shape}; a heightmap is 2-D")
    _check_cells(*array.shape)
    return array_grid(array, cell_size)


def _read_asc(path: str, cell_size: float | None) -> Grid:
    """An ESRI ASCII grid: ``ncols``, ``nrows``, ``xllcorner|xllcenter``,
    ``yllcorner|yllcenter``, ``cellsize`` (or equal ``dx``, ``dy``), optional ``nodata_value``,
    then the rows, north first."""
    _no_cell_size(cell_size)
    with open(path, "rb") as stream:
        data = stream.read()
    header: dict[str, str] = {}
    lines = data.split(b"\n")
    at = 0
    for line in lines[:10]:
        words = line.split()
        if not words or not words[0][:1].isalpha():
            break
        if len(words) != 2:
            raise RasterRefused(f"ESRI ASCII grid header line {at + 1}: {_show(line)}")
        header[words[0].decode("ascii", "replace").lower()] = words[1].decode("ascii", "replace")
        at += 1
    try:
        cols, rows = int(header["ncols"]), int(header["nrows"])
        if "cellsize" in header:
            cell = float(header["cellsize"])
        else:
            cell, other = float(header["dx"]), float(header["dy"])
            if not math.isclose(cell, other, rel_tol=1e-9):
                raise RasterRefused(_non_square(cell, other))
        corner = "xllcorner" in header
        x = float(header["xllcorner" if corner else "xllcenter"])
        y = float(header["yllcorner" if "yllcorner" in header else "yllcenter"])
        nodata = float(header["nodata_value"]) if "nodata_value" in header else None
    except KeyError as exc:
        raise RasterRefused(f"ESRI ASCII grid header has no {exc.args[0]}") from None
    except ValueError:
        raise RasterRefused("ESRI ASCII grid header holds a value that is no number") from None
    if cols < 1 or rows < 1 or not (math.isfinite(cell) and cell > 0):
        raise RasterRefused(f"ESRI ASCII grid of {rows} × {cols} cells of {cell:g}")
    if not (math.isfinite(x) and math.isfinite(y)):
        raise RasterRefused("ESRI ASCII grid corner is not finite")
    _check_cells(rows, cols)
    if not corner:
        x, y = x - cell / 2, y - cell / 2
    body = b"\n".join(lines[at:]).decode("ascii", "replace")
    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)
        try:
            values = np.fromstring(body, dtype=float, sep=" ")
        except (ValueError, DeprecationWarning):
            raise RasterRefused("ESRI ASCII grid holds a value that is no number") from None
    if values.size != rows * cols:
        raise RasterRefused(
            f"ESRI ASCII grid holds {values.size:,} values; its header says {rows} × {cols}"
        )
    crs = None
    prj = Path(path).with_suffix(".prj")
    if prj.is_file() and prj.stat().st_size <= 1 << 16:
        crs = prj.read_text("utf-8", "replace").strip() or None
    return Grid(values.reshape(rows, cols), cell, (x, y + rows * cell), crs, nodata)


def _read_gdal(path: str, cell_size: float | None) -> Grid:
    try:
        import rasterio
        from rasterio.errors import NotGeoreferencedWarning, RasterioError
    except ImportError:
        raise RasterRefused(
            "reading this raster needs rasterio (pip install terrainkit[gis]); an ESRI ASCII "
            "grid (.asc) or a .npy reads without it"
        ) from None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", NotGeoreferencedWarning)
            with rasterio.open(path) as dataset:
                if dataset.driver == "VRT":
                    raise RasterRefused("a VRT is not read (it names other files); translate it")
                if dataset.count < 1:
                    raise RasterRefused("the raster has no band")
                rows, cols = dataset.height, dataset.width
                _check_cells(rows, cols)
                transform = dataset.transform
                crs = dataset.crs.to_string() if dataset.crs else None
                georeferenced = not (transform.is_identity and crs is None)
                if georeferenced:
                    _no_cell_size(cell_size)
                nodata = dataset.nodata
                heights = dataset.read(1)
    except RasterioError as exc:
        raise RasterRefused(f"not a raster GDAL can read ({_short(exc)})") from None
    if not georeferenced:  # a plain image: no cell size, as a .npy
        if cell_size is None:
            raise RasterRefused(
                "the raster has no geotransform: give its cell size with --cell-size MM"
            )
        return array_grid(heights, cell_size)
    a, b, x0, d, e, y0 = transform[:6]
    if b != 0 or d != 0:
        raise RasterRefused(
            "rotated or sheared cells (a geotransform with rotation terms); warp it north-up "
            "first (gdalwarp)"
        )
    if not math.isclose(abs(a), abs(e), rel_tol=1e-9):
        raise RasterRefused(_non_square(abs(a), abs(e)))
    if a <= 0:
        raise RasterRefused("a raster mirrored east to west (negative pixel width)")
    grid = _float_grid(heights, "band 1")
    if e > 0:  # south-up: row 0 is the south edge
        grid, y0 = grid[::-1], y0 + e * rows
    return Grid(grid, float(a), (float(x0), float(y0)), crs, nodata)


# --------------------------------------------------------------------------------------------
# Checks


def _check_file(path: str) -> int:
    if "\x00" in path:
        raise RasterRefused("the path holds a NUL character")
    if path.startswith("/vsi") or "://" in path:
        raise RasterRefused("not a local file: network sources and archives are not read")
    if path.lower().endswith(".vrt"):
        raise RasterRefused("a VRT is not read (it names other files); translate it")
    info = local_stat(path, RasterRefused)
    if stat.S_ISDIR(info.st_mode):
        raise RasterRefused("is a directory, not a heightmap")
    if not stat.S_ISREG(info.st_mode):
        raise RasterRefused("not a regular file (a FIFO, device or socket is not read)")
    return info.st_size


def _head(path: str) -> bytes:
    try:
        with open(path, "rb") as stream:
            return stream.read(16)
    except OSError as exc:
        raise RasterRefused(f"cannot read: {exc.strerror or exc}") from None


def _check_size(name: str, value: int, what: str) -> None:
    entry = LIMITS[name]
    bound = entry.value()
    if value > bound:
        raise RasterRefused(
            f"{what}: over the {name} limit of {int(bound):,} {entry.unit}{entry.how_to_raise()}",
            "file-too-large",
        )


def _check_cells(rows: int, cols: int) -> None:
    _check_size("raster-cells", rows * cols, f"{rows:,} × {cols:,} = {rows * cols:,} cells")


def _no_cell_size(cell_size: float | None) -> None:
    if cell_size is not None:
        raise RasterRefused(
            "--cell-size is for a .npy (or an image without geotransform); this raster has "
            "its own cell size"
        )


def _float_grid(heights: Any, what: str) -> np.ndarray:
    array = np.asarray(heights)
    if array.ndim != 2 or 0 in array.shape:
        raise RasterRefused(f"{what} is of shape {array.shape}; a heightmap is 2-D, not empty")
    if array.dtype.kind not in "biuf":
        raise RasterRefused(f"{what} holds {array.dtype} values, not heights")
    return np.asarray(array, dtype=float)


def _non_square(width: float, height: float) -> str:
    return (
        f"non-square cells ({width:g} × {height:g}); resample to square cells first (gdalwarp -tr)"
    )


def _short(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    return text if len(text) <= 120 else text[:117] + "..."


def _show(line: bytes) -> str:
    text = line.decode("ascii", "replace").strip()
    return repr(text if len(text) <= 40 else text[:37] + "...")
