"""terrainkit's own millimetre files, misread as WGS 84 by GDAL.

A terrain file without a ``crs`` member (any file written before the bundled maps declared
their frame, or by hand) is WGS 84 degrees to GDAL and so to ``geopandas.read_file``: such a
GeoDataFrame would be refused as geographic. When every feature is one of terrainkit's kinds
(``obstacle``, ``start``, ``lane``) and a coordinate lies far outside longitude/latitude, the
document is terrainkit's own local millimetres: :func:`own_frame` says so in a warning and reads
it as such (``gdf.set_crs(None, allow_override=True)`` does the same by hand).
"""

from __future__ import annotations

import math
import warnings
from typing import Any

__all__ = ["OwnFrameWarning", "own_frame"]

#: What GDAL assigns to a GeoJSON file that declares no CRS (RFC 7946: WGS 84).
_GDAL_DEFAULTS = frozenset({"EPSG:4326", "OGC:CRS84"})
_KINDS = frozenset({"obstacle", "start", "lane"})


class OwnFrameWarning(UserWarning):
    """A WGS 84 GeoDataFrame was read as terrainkit's own local millimetres."""


def _coordinates(geometry: Any) -> list[Any]:
    stack, out = [geometry.get("coordinates") if isinstance(geometry, dict) else None], []
    while stack:
        item = stack.pop()
        if isinstance(item, list | tuple):
            if len(item) >= 2 and all(isinstance(v, int | float) for v in item[:2]):
                out.append(item)
            else:
                stack.extend(item)
    return out


def looks_own(document: Any) -> bool:
    """Whether ``document`` is terrainkit's own local-mm terrain: every feature has a
    terrainkit ``kind`` and some coordinate lies outside longitude/latitude
    (``|x| > 180`` or ``|y| > 90``).

    >>> rock = {"properties": {"kind": "obstacle"},
    ...         "geometry": {"type": "Polygon", "coordinates": [[[60, 200], [70, 200], [70, 210]]]}}
    >>> looks_own({"features": [rock]})
    True
    >>> rock["geometry"]["coordinates"] = [[[6, 50], [7, 50], [7, 51]]]  # could be degrees
    >>> looks_own({"features": [rock]})
    False
    """
    features = document.get("features") if isinstance(document, dict) else None
    if not isinstance(features, list) or not features:
        return False
    outside = False
    for feature in features:
        properties = feature.get("properties") if isinstance(feature, dict) else None
        if not isinstance(properties, dict) or properties.get("kind") not in _KINDS:
            return False
        if not outside:
            outside = any(
                math.isfinite(x) and math.isfinite(y) and (abs(x) > 180 or abs(y) > 90)
                for x, y, *_ in _coordinates(feature.get("geometry"))
            )
    return outside


def own_frame(document: Any, crs: str | None, label: str) -> str | None:
    """``crs``, or ``None`` (a local frame, with an :class:`OwnFrameWarning`) when ``crs`` is
    GDAL's WGS 84 default and ``document`` is terrainkit's own millimetres (:func:`looks_own`)."""
    if crs not in _GDAL_DEFAULTS or not looks_own(document):
        return crs
    warnings.warn(
        f"{label}: its CRS says {crs} (what GDAL assumes of GeoJSON without a crs member), but "
        "its features are terrainkit's (kind) with coordinates outside longitude/latitude: read "
        "as terrainkit's local millimetres (gdf.set_crs(None, allow_override=True) to say so)",
        OwnFrameWarning,
        stacklevel=5,  # the caller of load_terrain
    )
    return None
