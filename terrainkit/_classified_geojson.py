"""``terrainkit classify --format geojson`` at the speed of a C encoder (issue 18 item 2): the
bytes of ``json_bytes(flat_properties(result.to_geojson()))``, byte for byte, built without a
Python object per coordinate.

:meth:`Classification.to_geojson` (the public document) copies every input feature and turns
every coordinate into a Python float; this writer takes each obstacle's stored feature as it is
(never modified: a shallow copy gets the new members), its rings as views of one NumPy array
that orjson writes itself, and each feature's path records as JSON text at once (the flattening
``flat_properties`` does for OGR fields and ``fio load``).
"""

from __future__ import annotations

import json
import math
from bisect import bisect_left
from collections.abc import Iterator
from itertools import pairwise
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely

from terrainkit._io import geojson_geometries, json_bytes
from terrainkit._method import feature_verdict

#: json's own escaping of a string (``ensure_ascii``), quotes included.
_escape = json.encoder.encode_basestring_ascii

if TYPE_CHECKING:
    from terrainkit.classify import Classification

__all__ = ["FEATURES_AT_ONCE", "classified_geojson", "geojson_chunks"]

#: Features made into dicts and encoded at once (bounds the Python objects alive).
FEATURES_AT_ONCE = 4096

#: Off the path: the properties :meth:`Classification.to_geojson` sets, in its order.
_OFF_PATH = {"class": None, "side": None, "length": None}


def classified_geojson(result: Classification) -> bytes:
    """The classified terrain as ``terrainkit classify --format geojson`` writes it (without the
    final newline): :meth:`Classification.to_geojson` with every list or object property as
    its JSON text (:func:`terrainkit._ogr_write.flat_properties`), by :func:`json_bytes`."""
    return b"".join(geojson_chunks(result))


def geojson_chunks(result: Classification) -> Iterator[bytes]:
    """:func:`classified_geojson` in pieces, made :data:`FEATURES_AT_ONCE` features at a time:
    no more feature dicts are alive at once, and the pieces go to the file as they come."""
    terrain = result.terrain
    document = terrain.collection_members()
    document["obstacle_counts"] = result.obstacle_counts
    document["features"] = []
    head = json_bytes(document)  # json.dumps writes a list as "[" + ", ".join(items) + "]"
    assert head.endswith(b"[]}"), head[-8:]
    yield head[:-2]
    by_feature: dict[int, list[tuple[str, str, float, str]]] = {}
    table = result._table  # the columns of records, without building the DataFrame
    columns = (table.sides, table.classes.tolist(), table.length.tolist(), table.ids)
    for side, cls, length, ids, indices in zip(*columns, table.features, strict=True):
        record = (side, cls, length, _record_text(side, cls, length, ids))
        for feature_index in indices:
            by_feature.setdefault(feature_index, []).append(record)
    placements = result.placements
    stored = terrain.features
    indices = terrain.indices
    count = len(stored)
    ordered = all(a < b for a, b in pairwise(indices))
    step = FEATURES_AT_ONCE if ordered else max(count, 1)
    others = sorted(set(range(count)).difference(indices))  # starts, lanes read back
    starts = np.asarray(indices, dtype=np.int64)
    separator = b""
    for begin in range(0, count, step):
        end = min(begin + step, count)
        lo, hi = np.searchsorted(starts, [begin, end]).tolist() if ordered else (0, len(indices))
        features: list[Any] = list(stored[begin:end])
        for at in others[bisect_left(others, begin) : bisect_left(others, end)]:
            features[at - begin] = _flat(stored[at])
        shapes = _geometries(terrain.to_map(terrain.geometries[lo:hi]))
        for at, placement, shape in zip(indices[lo:hi], placements[lo:hi], shapes, strict=True):
            feature = dict(stored[at])  # the terrain's own feature stays as it is
            feature["geometry"] = shape
            given = feature.get("properties")
            found = by_feature.get(at)
            if not given and found is None:  # off the path: most obstacles of a large map
                feature["properties"] = {**_OFF_PATH, "records": "[]", "placement": placement}
                features[at - begin] = feature
                continue
            properties = feature["properties"] = dict(given) if given else {}
            if found is None:
                properties.update(_OFF_PATH)
                properties["records"] = "[]"
            else:
                verdict = feature_verdict([r[:3] for r in found])
                properties["class"], properties["side"], properties["length"] = verdict
                properties["records"] = "[" + ", ".join([r[3] for r in found]) + "]"
            properties["placement"] = placement
            if len(properties) > 5:  # the input's own properties, flattened as flat_properties
                for key, value in properties.items():
                    if isinstance(value, list | tuple | dict):
                        properties[key] = json.dumps(value, allow_nan=False)
            features[at - begin] = feature
        yield separator + json_bytes(features, arrays=True)[1:-1]
        separator = b", "
    lanes = [_flat(lane) for lane in result._lane_features()]
    yield (separator + json_bytes(lanes)[1:-1] if lanes else b"") + b"]}"


def _record_text(side: Any, cls: Any, length: Any, ids: Any) -> str:
    """``json.dumps({"side": side, "class": cls, "length": length, "ids": list(ids)},
    allow_nan=False)``, spelled directly for the usual values (plain text side and class, a
    finite float, string and integer ids) with json's own string escaping."""
    plain = type(side) is str and type(cls) is str and type(length) is float
    if plain and math.isfinite(length) and all(type(i) in (str, int) for i in ids):
        names = ", ".join([_escape(i) if type(i) is str else int.__repr__(i) for i in ids])
        return (
            f'{{"side": {_escape(side)}, "class": {_escape(cls)}, '
            f'"length": {float.__repr__(length)}, "ids": [{names}]}}'
        )
    record = {"side": side, "class": cls, "length": length, "ids": list(ids)}
    return json.dumps(record, allow_nan=False)


def _flat(feature: Any) -> Any:
    """``feature`` with each list or object property as its JSON text (a copy when one is)."""
    properties = feature.get("properties") or {} if isinstance(feature, dict) else {}
    if not any(isinstance(v, list | tuple | dict) for v in properties.values()):
        return feature
    return dict(feature) | {
        "properties": {
            k: json.dumps(v, allow_nan=False) if isinstance(v, list | tuple | dict) else v
            for k, v in properties.items()
        }
    }


def _geometries(geometries: np.ndarray) -> list[Any]:
    """Each obstacle's GeoJSON geometry; a 2-D polygon's rings as ``(n, 2)`` views of one float
    array (orjson writes them as it writes their lists: :func:`geojson_geometries`)."""
    if not len(geometries) or not (shapely.get_type_id(geometries) == 3).all():
        return geojson_geometries(geometries)
    if shapely.has_z(geometries).any():
        return geojson_geometries(geometries)
    _, coords, (ring_offsets, offsets) = shapely.to_ragged_array(geometries)
    coords = np.ascontiguousarray(coords, dtype=np.float64)
    rings = [coords[a:b] for a, b in pairwise(ring_offsets.tolist())]
    return [{"type": "Polygon", "coordinates": rings[a:b]} for a, b in pairwise(offsets.tolist())]
