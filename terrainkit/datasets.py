"""Terrain datasets: finding the files of folders and validating many files in parallel.

This is the batch side of ``terrainkit validate``; the checks of one file are
:mod:`terrainkit.validate` and the repairs of ``--fix`` :mod:`terrainkit.repair`.

Examples
--------
>>> from terrainkit._data import data_path
>>> paper = [data_path("terrains", f"paper-{n}.geojson") for n in (3, 1, 3)]
>>> files = find_terrain_files(paper)
>>> [f.name for f in files]  # as given, without duplicates
['paper-3.geojson', 'paper-1.geojson']
>>> [report.errors for report in validate_paths(files)]
[0, 0]
>>> folder = find_terrain_files([data_path("terrains")])  # searched recursively, sorted
>>> [f.name for f in folder if f.parent == data_path("terrains")]
['paper-1.geojson', 'paper-2.geojson', 'paper-3.geojson']
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from functools import partial
from pathlib import Path

from terrainkit._workers import start_worker
from terrainkit.context import MapContext
from terrainkit.errors import ParameterError, TerrainFileError
from terrainkit.io import internal_error
from terrainkit.repair import fix_file
from terrainkit.validate import FileReport, validate_file

__all__ = ["PATTERNS", "find_terrain_files", "validate_paths"]

#: File name patterns searched in folders; ``*.schema.json`` files (JSON Schemas) are skipped.
PATTERNS: tuple[str, ...] = ("*.geojson", "*.json")
#: What a folder yields besides, when heightmaps are read (``validate --step-height``).
RASTER_PATTERNS: tuple[str, ...] = ("*.tif", "*.tiff", "*.asc", "*.npy")


def find_terrain_files(
    paths: Iterable[str | os.PathLike[str]], *, rasters: bool = False
) -> list[Path]:
    """The terrain files named by ``paths``: files as given, folders searched recursively.

    Folders yield ``*.geojson`` and ``*.json`` files (not ``*.schema.json``), and with
    ``rasters`` the heightmaps ``*.tif``, ``*.tiff``, ``*.asc`` and ``*.npy`` too, sorted,
    without duplicates; the order is the order of ``paths``.

    Raises
    ------
    TerrainFileError
        A path that does not exist (code ``file-missing``).
    """
    found: dict[Path, None] = {}
    for raw in paths:
        path = Path(raw)
        if path.is_dir():
            # Dangling links are kept (and reported as file-missing); folders are not files.
            matches = {
                p
                for pattern in PATTERNS + (RASTER_PATTERNS if rasters else ())
                for p in path.rglob(pattern)
                if p.is_file() or (p.is_symlink() and not p.exists())
            }
            for match in sorted(matches):
                if not match.name.endswith(".schema.json"):
                    found.setdefault(match)
        elif path.exists() or path.is_symlink():
            found.setdefault(path)
        else:
            raise TerrainFileError(str(path), "no such file or folder", code="file-missing")
    return list(found)


def _validate_one(
    item: tuple[Path, Path | None],
    context: MapContext,
    distance: float | None,
    walk: bool = False,
) -> FileReport:
    path, fix_target = item
    try:
        report = validate_file(path, context, distance, walk=walk)
        if fix_target is not None:
            fix = fix_file(path, fix_target, context, distance)
            report = FileReport(report.path, report.problems, fix)
        return report
    except Exception as exc:  # one broken file never stops the others
        return FileReport(str(path), (internal_error(exc, "terrainkit.validate"),))


def _warm_up(context: MapContext, distance: float | None, walk: bool) -> None:
    """Check one bundled terrain before the workers fork, so that each inherits what a first
    file loads (the lazy imports, the robot's derived values) instead of loading it again."""
    from terrainkit._data import data_path

    validate_file(data_path("terrains", "paper-3.geojson"), context, distance, walk=walk)


def validate_paths(
    paths: Sequence[str | os.PathLike[str]],
    context: MapContext | None = None,
    distance: float | None = None,
    *,
    jobs: int | None = None,
    fix_to: dict[Path, Path] | None = None,
    walk: bool = False,
) -> Iterator[FileReport]:
    """Validate files, in the order given, in parallel when there are many.

    Parameters
    ----------
    paths
        Files (see :func:`find_terrain_files` to expand folders).
    context
        The robot, the start pose in each map's units (``--start``, replacing its start
        feature) and the layer, as one value (:class:`~terrainkit.context.MapContext`), for
        the checks of each file and of each repaired copy alike.
    distance
        As for :func:`~terrainkit.validate.validate_file`.
    jobs
        Worker processes; ``None`` or 0: one per CPU when there are at least 64 files, else 1.
        The reports always come back in the order of ``paths``.
    fix_to
        Also write a repaired copy of each file to ``fix_to[path]`` (see
        :func:`~terrainkit.repair.fix_file` and :func:`~terrainkit.repair.fix_targets`); each
        report then carries its :class:`~terrainkit.validate.FixResult`.
    walk
        Also run the walk checks (``--walk``, :func:`terrainkit.validate.walk_problems`).
    """
    context = MapContext() if context is None else context
    if not isinstance(context, MapContext):
        raise ParameterError(
            "The 'context' parameter of validate_paths must be None or a MapContext; got "
            f"{type(context).__name__} instead.",
            parameter="context",
        )
    files = [Path(p) for p in paths]
    if jobs is not None and (isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 0):
        raise ParameterError(f"The 'jobs' parameter must be an int >= 0. Got {jobs!r} instead.")
    workers = jobs or ((os.cpu_count() or 1) if len(files) >= 64 else 1)
    workers = min(workers, max(1, len(files)))
    items = [(f, None if fix_to is None else fix_to[f]) for f in files]
    one = partial(_validate_one, context=context, distance=distance, walk=walk)
    if workers == 1:
        yield from map(one, items)
        return
    chunk = max(1, min(64, len(items) // (workers * 8)))
    _warm_up(context, distance, walk)  # before the workers fork: each inherits what it loads
    with ProcessPoolExecutor(max_workers=workers, initializer=start_worker) as pool:
        yield from pool.map(one, items, chunksize=chunk)
