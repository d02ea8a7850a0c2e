"""The reader's fast path for bytes (issue 18 item 3): a map's polygons decoded straight into
NumPy arrays by a C parser, without a Python object per position kept.

Every ``"coordinates"`` array of numbers is cut out of the bytes (:func:`split_coordinates`); the
rest, each array replaced by its number, is parsed and checked the exact way
(:func:`terrainkit._json.parse_json`), so ids, properties and members get the same checks; the
cut arrays are parsed by orjson a few thousand polygons at a time and turned into ring arrays
(:func:`polygon_rings`), which the feature walker takes as it would rings it had built. A file
with anything else (a string or ``NaN`` among coordinates, a lane feature, a number past a
double's range) or with any problem at all is read the exact way, which words every problem.
"""

from __future__ import annotations

import re
from itertools import chain, pairwise
from typing import Any

import numpy as np
import orjson

from terrainkit._json import decode_text, parse_json, within_nesting
from terrainkit._reader import read_document
from terrainkit.terrain import Terrain

__all__ = ["MIN_BYTES", "decode_spans", "polygon_rings", "read_plain_bytes", "split_coordinates"]

#: Polygons whose coordinates are decoded at once (bounds the Python objects alive).
_POLYGONS_AT_ONCE = 4096
#: Smaller files are read the exact way: their parsed JSON costs little to keep, and ``validate``
#: (which needs it) would otherwise parse a file twice.
MIN_BYTES = 1 << 20
#: A ``"coordinates"`` member and its value, an array of numbers: the longest run of the bytes
#: such arrays are made of, back to its last ``]`` (a member that follows is left out).
_COORDINATES = re.compile(rb'"coordinates"[ \t\n\r]*:[ \t\n\r]*(\[[-+.0-9eE\[\], \t\n\r]*\])')


def read_plain_bytes(
    raw: bytes,
    source: str,
    *,
    start: tuple[float, float, float] | None = None,
    crs: str | None = None,
) -> Terrain | None:
    """The fast path for bytes: the terrain read with every polygon's coordinates decoded by a C
    parser straight into arrays, a few thousand polygons at a time
    (:func:`split_coordinates`), the rest of the document the exact way.

    ``None`` for a file under :data:`MIN_BYTES`, or with anything this path does not read (a
    coordinates array holding more than numbers, a lane feature, a number past a double's
    range), or with any problem at all: the exact path then reads it, and words every problem
    as always.
    """
    split = split_coordinates(raw) if len(raw) >= MIN_BYTES else None
    if split is None or raw.count(b'"coordinates"') != len(split[1]):
        return None  # a "coordinates" member not cut: where each cut lies is then unsure
    skeleton, where = split
    problems, text = decode_text(skeleton)
    if problems or not within_nesting(skeleton, problems):
        return None
    del skeleton
    data, problems = parse_json(text)
    booleans = "true" in text or "false" in text
    del text
    geometries = _cut_geometries(data, len(where)) if not problems else None
    if geometries is None:
        return None
    polygons = [k for k, geometry in enumerate(geometries) if geometry.get("type") == "Polygon"]
    rings: dict[int, list[np.ndarray]] = {}
    try:
        for k, geometry in enumerate(geometries):
            if geometry.get("type") != "Polygon":
                if _depth(raw[where[k, 0] : where[k, 1]]) > _DEEPEST:
                    return None  # the exact path words it (json-too-deep, json-invalid)
                geometry["coordinates"] = decode_spans(raw, where[k : k + 1])[0]
        for begin in range(0, len(polygons), _POLYGONS_AT_ONCE):
            chunk = polygons[begin : begin + _POLYGONS_AT_ONCE]
            decoded = polygon_rings(decode_spans(raw, where[chunk]))
            if decoded is None:
                return None
            rings.update(zip(chunk, decoded, strict=True))
    except orjson.JSONDecodeError:
        return None
    try:
        terrain, problems = read_document(
            data, source, start=start, crs=crs, _booleans=booleans, _rings=rings
        )
    except RecursionError:  # the exact path words it
        return None
    return terrain if not problems and not rings else None  # rings left: a feature not plain


#: Brackets deep a geometry's coordinates may be (a MultiPolygon's) for the fast path.
_DEEPEST = 4


def _depth(span: bytes) -> int:
    """How deep the arrays of an array of numbers go."""
    step = np.frombuffer(span, dtype=np.uint8)
    step = (step == ord("[")).astype(np.int32) - (step == ord("]"))
    return int(np.cumsum(step).max()) if len(step) else 0


def _cut_geometries(data: Any, count: int) -> list[dict[str, Any]] | None:
    """The geometries whose coordinates :func:`read_plain_bytes` cut, in order: each holds the
    number of its cut; ``None`` unless every cut is a feature geometry's coordinates."""
    features = data.get("features") if type(data) is dict else None
    found: list[dict[str, Any]] = []
    for feature in features if type(features) is list else ():
        geometry = feature.get("geometry") if type(feature) is dict else None
        if type(geometry) is dict and type(geometry.get("coordinates")) is int:
            if geometry["coordinates"] != len(found):
                return None
            found.append(geometry)
    return found if len(found) == count else None


def split_coordinates(raw: bytes) -> tuple[bytes, np.ndarray] | None:
    """Every ``"coordinates"`` array of numbers cut out of JSON bytes: the rest of the bytes,
    each array replaced by its number (0, 1, ...), and where the arrays lie in ``raw`` (an
    ``(n, 2)`` array of begin and end offsets: no object per array is kept).

    ``None`` when an array holds anything but numbers, brackets and commas (a string, a
    ``NaN``, ``true``): its brackets do not balance, or it is not cut at all, which the caller
    sees by the count of ``"coordinates"`` keys. Whether each cut is a geometry's coordinates
    is for the caller to check on the parsed rest.

    Examples
    --------
    >>> skeleton, where = split_coordinates(b'{"coordinates": [[1, 2]], "type": "Point"}')
    >>> skeleton, where.tolist()
    (b'{"coordinates": 0, "type": "Point"}', [[16, 24]])
    """
    skeleton = bytearray()
    offsets: list[int] = []
    last = 0
    for match in _COORDINATES.finditer(raw):
        begin, end = match.span(1)
        if raw.count(b"[", begin, end) != raw.count(b"]", begin, end):  # cut short
            return None
        skeleton += raw[last:begin]
        skeleton += b"%d" % (len(offsets) // 2)
        offsets += (begin, end)
        last = end
    skeleton += raw[last:]
    return bytes(skeleton), np.array(offsets, dtype=np.int64).reshape(-1, 2)


def decode_spans(raw: bytes, where: np.ndarray) -> list[Any]:
    """The JSON values of the arrays at ``where`` in ``raw`` (:func:`split_coordinates`), by
    orjson (RFC 8259 numbers, correctly rounded); raises ``orjson.JSONDecodeError`` on bad
    syntax or a number past a double's range, which the exact path words (or reads as
    infinite)."""
    if not len(where):
        return []
    return orjson.loads(b"[" + b",".join([raw[b:e] for b, e in where.tolist()]) + b"]")


def polygon_rings(values: list[Any]) -> list[list[np.ndarray]] | None:
    """Polygon coordinates (lists of rings of ``[x, y]`` positions) as each polygon's rings,
    ``(n, 2)`` float arrays that view one array: no Python object per position is kept.

    ``None`` when a value is not such a list (another depth, a position of 3 numbers, an empty
    polygon): the exact path reads and words it.
    """
    try:
        rings = list(chain.from_iterable(values))
        positions = list(chain.from_iterable(rings))
        if positions and set(map(len, positions)) != {2}:
            return None
        flat = np.fromiter(chain.from_iterable(positions), np.float64, 2 * len(positions))
    except (TypeError, ValueError):  # a number where a list belongs, or a list for a number
        return None
    counts = list(map(len, values))
    if 0 in counts:
        return None
    ends = np.cumsum(np.fromiter(map(len, rings), np.int64, len(rings))).tolist()
    points = flat.reshape(-1, 2)
    arrays = [points[a:b] for a, b in pairwise([0, *ends])]
    bounds = np.cumsum([0, *counts]).tolist()
    return [arrays[a:b] for a, b in pairwise(bounds)]
