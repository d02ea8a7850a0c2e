"""``terrainkit validate --fix``: repaired copies of terrain files, never the files themselves.

Repairs are limited to what can be mended without guessing: the encoding, unclosed rings,
degenerate rings, invalid polygons (:func:`shapely.make_valid`), obstacles sharing an id and exact
duplicate features. What is left is reported by :func:`terrainkit.validate.validate_file` on the
copy.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import shapely

from terrainkit._format import (
    explain_invalid,
    feature_id,
    features_of,
    id_key,
    is_obstacle,
    ring_name,
)
from terrainkit._io import encode_text, write_atomic
from terrainkit._json import guess_encoding
from terrainkit.context import MapContext
from terrainkit.errors import OutputError
from terrainkit.problems import Problem
from terrainkit.validate import FixResult, validate_file

__all__ = ["fix_file", "fix_targets", "repair_document"]


def fix_targets(
    files: Sequence[Path],
    outdir: str | os.PathLike[str],
    *,
    other_inputs: Sequence[str | os.PathLike[str] | None] = (),
) -> dict[Path, Path]:
    """Where ``--fix OUTDIR`` writes each file: its path relative to the inputs' common folder.

    Every copy is checked before anything is written: it must not be an input file by any name
    (the same path, a symlink to it, a hard link), nor land on a folder or under a file.

    Parameters
    ----------
    files
        The terrain files to repair.
    outdir
        The output folder (``--fix OUTDIR``).
    other_inputs
        Further files the command reads (say ``--robot``), which no copy may replace either.

    Raises
    ------
    OutputError
        When a copy would land on an input file (inputs are never modified), on a folder or
        under a file, or its path cannot be resolved (a symlink loop, say).
    """
    if not files:
        return {}
    out = Path(outdir)
    try:
        resolved = [f.resolve() for f in files]
        root = Path(os.path.commonpath([r.parent for r in resolved]))
        targets = {f: out / r.relative_to(root) for f, r in zip(files, resolved, strict=True)}
        given = [*files, *(Path(p) for p in other_inputs if p is not None)]
        inputs = {key for key in map(_identity, given) if key is not None}
        paths = {p.resolve() for p in given}
        for source, target in targets.items():
            _refuse_landing(source, target, out, outdir, inputs, paths)
    except (OSError, RuntimeError) as exc:  # RuntimeError: a symlink loop (Python < 3.13)
        raise OutputError(
            f"--fix {outdir}: cannot use it for the repaired copies: "
            f"{getattr(exc, 'strerror', None) or exc}"
        ) from None
    return targets


def _identity(path: Path) -> tuple[int, int] | None:
    """(device, inode) of the file ``path`` names, following symlinks; None if there is none."""
    try:
        info = path.stat()
    except OSError:
        return None
    return (info.st_dev, info.st_ino)


def _refuse_landing(
    source: Path,
    target: Path,
    out: Path,
    outdir: str | os.PathLike[str],
    inputs: set[tuple[int, int]],
    paths: set[Path],
) -> None:
    """Refuse a copy that would replace an input, or that cannot be written as a file."""
    if target.resolve() in paths or _identity(target) in inputs:
        raise OutputError(
            f"--fix {outdir}: the repaired copy of {source} would overwrite an input file; "
            "choose an output folder outside the inputs' folder"
        )
    if target.is_dir():
        raise OutputError(
            f"--fix {outdir}: the repaired copy of {source} would land on the folder {target}"
        )
    # the nearest existing folder on the way to the copy must be a folder, not a file
    for parent in target.parents:
        if parent.exists():
            if not parent.is_dir():
                what = "" if parent == out else f"{parent} "
                raise OutputError(
                    f"--fix {outdir}: {what}is a file, not a folder; give a folder for the "
                    "repaired copies"
                )
            return


def fix_file(
    path: str | os.PathLike[str],
    target: str | os.PathLike[str],
    context: MapContext | None = None,
    distance: float | None = None,
) -> FixResult:
    """Write a repaired copy of ``path`` to ``target`` (never touching ``path``).

    Repairs: re-encoded as UTF-8 without byte-order mark; unclosed rings closed; invalid polygons
    made valid (:func:`shapely.make_valid`, polygonal parts only); degenerate rings dropped;
    obstacles sharing an id merged into one; exact duplicate features removed. A file that needs
    none of these is copied byte for byte. The copy is then validated in the same ``context``
    (robot, ``--start``, layer; :class:`~terrainkit.context.MapContext`) and at the same
    ``distance`` as the file, so that what is left is judged as the file was.
    """
    source = str(path)
    context = MapContext() if context is None else context
    reading = context.read(Path(path), name=source)
    if not reading.parsed:
        reason = reading.problems[0].message if reading.problems else "not JSON"
        return FixResult(source, str(target), False, reason=reason)
    raw = reading.raw
    if raw is None:  # an OGR source (GeoPackage, Shapefile): no GeoJSON text to repair
        from terrainkit._raster import is_raster_source

        reason = "--fix repairs GeoJSON files; this is an OGR source"
        if is_raster_source(path):
            reason = "--fix repairs GeoJSON files; this is a heightmap (see terrainkit obstacles)"
        return FixResult(source, str(target), False, reason=reason)
    changes = _decode_changes(raw, reading.problems)
    repaired, repairs = repair_document(reading.data)
    changes += repairs
    copy = raw
    if changes:  # a lone surrogate is written as its JSON escape (encode_text)
        copy = encode_text(json.dumps(repaired, ensure_ascii=False, indent=1) + "\n")
    try:
        write_atomic(target, copy)
    except OutputError as exc:  # a full disk, a read-only folder: this copy only, said so
        return FixResult(source, str(target), False, tuple(changes), reason=str(exc))
    remaining = validate_file(copy, context, distance, name=str(target)).problems
    return FixResult(source, str(target), True, tuple(changes), tuple(remaining))


def _decode_changes(raw: bytes, problems: Sequence[Problem]) -> list[str]:
    changes = []
    for problem in problems:
        if problem.code == "file-encoding":
            changes.append(f"re-encoded as UTF-8 (it was {guess_encoding(raw)[1]})")
        elif problem.code == "encoding-bom":
            changes.append("removed the UTF-8 byte-order mark")
        elif problem.code == "json-duplicate-key":
            key = problem.message.split(" appears")[0].removeprefix("key ")
            where = "" if problem.feature is None else f"feature {problem.feature}: "
            changes.append(f"{where}kept the last value of the repeated key {key}")
    return changes


def repair_document(data: Any) -> tuple[Any, list[str]]:
    """A repaired copy of a parsed terrain document and the list of what was changed.

    Only obstacle geometries are touched (and exact duplicate features removed); anything the
    repairs cannot mend (say a string for a coordinate) is left for validation to report.

    Examples
    --------
    >>> doc = {"type": "FeatureCollection", "features": [{"type": "Feature", "id": "a",
    ...     "properties": {}, "geometry": {"type": "Polygon",
    ...     "coordinates": [[[0, 0], [4, 0], [4, 4], [0, 4]]]}}]}
    >>> fixed, changes = repair_document(doc)
    >>> changes
    ['feature 0 ("a"): closed the exterior ring (appended its first position (0, 0))']
    """
    document = json.loads(json.dumps(data, allow_nan=True))  # a deep copy
    if not isinstance(document, dict) or not isinstance(document.get("features"), list):
        return document, []
    features = document["features"]
    changes: list[str] = []
    geometries: dict[int, Any] = {}
    dropped: set[int] = set()
    for index, feature, properties in features_of(document):
        if not is_obstacle(feature, properties):
            continue
        label = _label(index, feature_id(feature, properties))
        geometry = feature.get("geometry")
        if not isinstance(geometry, dict) or geometry.get("type") not in (
            "Polygon",
            "MultiPolygon",
        ):
            continue
        fixed = _repair_geometry(geometry, label, changes)
        if fixed is None:
            continue
        if fixed.is_empty:
            dropped.add(index)
            changes.append(f"{label}: removed the obstacle: no area is left after the repairs")
            continue
        geometries[index] = fixed
    _merge_duplicates(document, geometries, dropped, changes)
    document["features"] = [f for i, f in enumerate(features) if i not in dropped]
    return document, changes


def _label(index: int, fid: Any) -> str:
    return (
        f"feature {index}"
        if fid is None or fid == index
        else f"feature {index} ({json.dumps(fid)})"
    )


def _numeric_ring(ring: Any) -> bool:
    return (
        isinstance(ring, list)
        and bool(ring)
        and all(
            isinstance(p, list)
            and len(p) in (2, 3)
            and all(
                isinstance(c, int | float) and not isinstance(c, bool) and math.isfinite(c)
                for c in p
            )
            for p in ring
        )
    )


def _repair_geometry(geometry: dict[str, Any], label: str, changes: list[str]) -> Any:
    """Close rings, drop degenerate ones, make it valid; ``None`` when it is beyond repair."""
    gtype = geometry["type"]
    coordinates = geometry.get("coordinates")
    polygons = [coordinates] if gtype == "Polygon" else coordinates
    if not isinstance(polygons, list) or not all(isinstance(p, list) for p in polygons):
        return None
    if not all(_numeric_ring(ring) for polygon in polygons for ring in polygon):
        return None
    kept_polygons = []
    for part, polygon in enumerate(polygons):
        kept_rings = []
        for number, ring in enumerate(polygon):
            name = ring_name(gtype == "MultiPolygon", part, number)
            if ring[0][:2] != ring[-1][:2]:
                ring.append(list(ring[0]))
                first = ", ".join(f"{c:g}" for c in ring[0][:2])
                changes.append(
                    f"{label}: closed the {name} (appended its first position ({first}))"
                )
            if len(ring) < 4:
                if number == 0:
                    changes.append(
                        f"{label}: dropped {_part(gtype, part)}: its exterior ring has only "
                        f"{len(ring)} positions"
                    )
                    kept_rings = []
                    break
                changes.append(f"{label}: dropped the {name}: only {len(ring)} positions")
                continue
            kept_rings.append(ring)
        if kept_rings:
            kept_polygons.append(kept_rings)
    if gtype == "Polygon":
        geometry["coordinates"] = kept_polygons[0] if kept_polygons else []
    else:
        geometry["coordinates"] = kept_polygons
    if not kept_polygons:
        return shapely.Polygon()
    shapes = [shapely.Polygon(rings[0], rings[1:]) for rings in kept_polygons]
    shape = shapes[0] if gtype == "Polygon" else shapely.MultiPolygon(shapes)
    if shape.is_valid:
        return shape
    reason = explain_invalid(shapely.is_valid_reason(shape))
    made = _polygonal(shapely.make_valid(shape))
    if not made.is_empty:
        geometry.clear()
        geometry.update(_to_geojson(made))
        n = len(shapely.get_parts(made))
        what = "a Polygon" if n == 1 else f"a MultiPolygon of {n} parts"
        changes.append(f"{label}: made the polygon valid ({reason}); it is now {what}")
    return made


def _part(gtype: str, part: int) -> str:
    return "the polygon" if gtype == "Polygon" else f"polygon {part}"


def _polygonal(geometry: Any) -> Any:
    """The polygonal parts of a geometry, as one Polygon or MultiPolygon (empty if none)."""
    parts, stack = [], [geometry]
    while stack:
        item = stack.pop()
        if isinstance(item, shapely.Polygon):
            if item.area > 0:
                parts.append(item)
        elif isinstance(item, shapely.MultiPolygon | shapely.GeometryCollection):
            stack.extend(reversed(list(item.geoms)))
    if not parts:
        return shapely.Polygon()
    return parts[0] if len(parts) == 1 else shapely.MultiPolygon(parts)


def _to_geojson(geometry: Any) -> dict[str, Any]:
    """GeoJSON geometry, exterior rings counter-clockwise as RFC 7946 asks."""
    return json.loads(shapely.to_geojson(shapely.orient_polygons(geometry)))


def _merge_duplicates(
    document: dict[str, Any], geometries: dict[int, Any], dropped: set[int], changes: list[str]
) -> None:
    features = document["features"]
    seen_exact: dict[str, int] = {}
    for index, feature, _ in features_of(document):
        if index in dropped:
            continue
        key = json.dumps(feature, sort_keys=True, allow_nan=True)
        if key in seen_exact:
            dropped.add(index)
            changes.append(
                f"{_label(index, feature.get('id'))}: removed it, an exact copy of feature "
                f"{seen_exact[key]}"
            )
        else:
            seen_exact[key] = index
    groups: dict[Any, list[int]] = {}
    for index, feature, properties in features_of(document):
        fid = feature_id(feature, properties)
        key = id_key(fid)
        if index in dropped or index not in geometries or key is None:
            continue
        groups.setdefault(key, []).append(index)
    for members in groups.values():
        if len(members) < 2:
            continue
        first, rest = members[0], members[1:]
        merged = _polygonal(shapely.union_all([geometries[i] for i in members]))
        features[first]["geometry"] = _to_geojson(merged)
        geometries[first] = merged
        dropped.update(rest)
        fid = feature_id(features[first], features[first].get("properties") or {})
        others = ", ".join(str(i) for i in rest)
        changes.append(f"{_label(first, fid)}: merged features {others} (same id) into it")
