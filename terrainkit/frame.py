"""A map's units and coordinate reference system, and terrainkit's local millimetre frame.

terrainkit measures in millimetres in a local frame. A map may say it is in other units or in a
projected CRS, three ways (the first found wins):

- the CRS of its OGR source (a GeoPackage, Shapefile, ...) or of a GeoDataFrame;
- a foreign member ``"terrainkit": {"units": "m", "crs": "EPSG:32633"}`` (both keys optional);
- the pre-RFC 7946 ``"crs"`` member that GDAL writes and reads,
  ``{"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::32633"}}``.

A map in such a frame is read into local millimetres: its coordinates minus the start's
position, times the unit's millimetres (:class:`Frame`). Outputs go back through
:meth:`Frame.to_map`, so they overlay the source map. A geographic CRS (degrees) is refused:
lengths in degrees are no lengths. terrainkit writes its own local millimetre frame with an
engineering CRS (:data:`LOCAL_MM_WKT`) that GDAL, geopandas and QGIS read as millimetres, never
as degrees. See ``docs/gis.md``.
"""

from __future__ import annotations

import functools
import math
import re
from dataclasses import dataclass, replace
from typing import Any, Literal

import numpy as np
import shapely

__all__ = [
    "LOCAL",
    "LOCAL_MM_WKT",
    "MEMBER",
    "UNITS",
    "CrsInfo",
    "Frame",
    "crs_info",
    "frame_of",
    "is_local_marker",
    "local_wkt",
]

#: The foreign member of a FeatureCollection that says a map's units and CRS.
MEMBER = "terrainkit"

#: Units a map may declare, with their length in millimetres.
UNITS: dict[str, float] = {
    "mm": 1.0,
    "cm": 10.0,
    "m": 1000.0,
    "km": 1_000_000.0,
    "in": 25.4,
    "ft": 304.8,
    "us-ft": 1200 / 3937 * 1000,
}
#: Names a CRS gives its linear unit, for each of :data:`UNITS`.
_UNIT_NAMES = {
    "millimetre": "mm",
    "millimeter": "mm",
    "centimetre": "cm",
    "centimeter": "cm",
    "metre": "m",
    "meter": "m",
    "kilometre": "km",
    "kilometer": "km",
    "foot": "ft",
    "international foot": "ft",
    "us survey foot": "us-ft",
    "foot_us": "us-ft",
}


def local_wkt(units: str = "mm", mm: float | None = None) -> str:
    """The engineering (local) CRS terrainkit writes for a local frame in ``units`` (``mm``
    millimetres each; default: those of :data:`UNITS`): GDAL, geopandas (pyproj) and QGIS read
    it as a planar frame in that unit, never as degrees."""
    name = {"mm": "millimetre", "cm": "centimetre", "m": "metre", "km": "kilometre"}.get(
        units, units
    )
    factor = (UNITS[units] if mm is None else mm) / 1000
    return (
        f'LOCAL_CS["terrainkit local frame ({units})",LOCAL_DATUM["terrainkit",32767],'
        f'UNIT["{name}",{factor!r}],AXIS["X",EAST],AXIS["Y",NORTH]]'
    )


#: The CRS of terrainkit's own maps: planar millimetres in a local frame.
LOCAL_MM_WKT = local_wkt("mm")


#: The millimetres a map unit may span: a CRS unit outside is refused (a factor of 0 or 1e-300
#: would put every obstacle at the start; 1e9 mm is the coordinate limit).
UNIT_RANGE = (1e-6, 1e9)


@dataclass(frozen=True)
class CrsInfo:
    """What terrainkit needs to know of a CRS: its kind and its linear unit.

    ``units`` is the unit's name (one of :data:`UNITS` when it is one of them, whatever its
    spelling), ``mm`` its length in millimetres, both ``None`` when unknown. ``kind`` ``other``
    is a CRS that is not horizontal (vertical, geocentric, temporal, ...), named by ``what``.
    """

    kind: Literal["geographic", "projected", "local", "other"]
    units: str | None
    name: str
    mm: float | None = None
    what: str = ""


@dataclass(frozen=True)
class Frame:
    """The frame of a map's coordinates, and how they map to terrainkit's local millimetres:
    ``local = (map - origin) * UNITS[units]``.

    ``crs`` is the map's CRS (``"EPSG:32633"`` or WKT), ``None`` for a local frame. ``origin``
    (map units) is the start's position for a map in a CRS or in units other than mm, else
    ``(0, 0)``: terrainkit's own files are read exactly as they are. ``declared``: the map said
    its units or CRS (outputs then say it back).
    """

    units: str = "mm"
    crs: str | None = None
    origin: tuple[float, float] = (0.0, 0.0)
    declared: bool = False
    #: millimetres per unit; ``None``: those of ``UNITS[units]`` (a CRS's unit of any other
    #: name, say the ``chain``, gives its own)
    mm: float | None = None

    def __post_init__(self) -> None:
        if self.mm is None:
            object.__setattr__(self, "mm", UNITS[self.units])

    @property
    def mm_per_unit(self) -> float:
        assert self.mm is not None  # set by __post_init__
        return self.mm

    @property
    def needs_start(self) -> bool:
        """Whether the map's origin means nothing to a walk: a CRS, or units other than mm."""
        return self.crs is not None or self.mm_per_unit != 1.0

    @property
    def is_identity(self) -> bool:
        return self.mm_per_unit == 1.0 and self.origin == (0.0, 0.0)

    @property
    def wkt(self) -> str:
        """The CRS to write: the map's own, else a local engineering CRS in its units."""
        return self.crs if self.crs is not None else local_wkt(self.units, self.mm_per_unit)

    def placed_at(self, x: float, y: float) -> Frame:
        """This frame with its local origin at map position ``(x, y)`` (the start)."""
        return replace(self, origin=(float(x), float(y)))

    def to_local(self, geometries: np.ndarray) -> np.ndarray:
        """Map coordinates -> local millimetres."""
        if self.is_identity:
            return geometries
        origin, scale = np.asarray(self.origin), self.mm_per_unit
        return shapely.transform(geometries, lambda xy: (xy - origin) * scale)

    def to_map(self, geometries: np.ndarray) -> np.ndarray:
        """Local millimetres -> map coordinates (the inverse of :meth:`to_local`)."""
        if self.is_identity:
            return geometries
        origin, scale = np.asarray(self.origin), self.mm_per_unit
        return shapely.transform(geometries, lambda xy: xy / scale + origin)

    def members(self) -> dict[str, Any]:
        """The top-level members an output written in this frame carries: the ``terrainkit``
        member and a ``crs`` member GDAL reads (RFC 7946 has none for a projected or local
        CRS; without one, GDAL and geopandas take the coordinates for WGS84 degrees)."""
        member: dict[str, Any] = {}
        if UNITS.get(self.units) == self.mm_per_unit:  # else the crs member says the unit
            member["units"] = self.units
        if self.crs is not None:
            member["crs"] = self.crs
        return {
            MEMBER: member,
            "crs": {"type": "name", "properties": {"name": _crs_name(self.wkt)}},
        }


#: terrainkit's own frame: local millimetres.
LOCAL = Frame()


def is_local_marker(member: Any) -> bool:
    """Whether a ``crs`` member is the one terrainkit writes for a local frame
    (:func:`local_wkt`), which validate does not flag."""
    properties = member.get("properties") if isinstance(member, dict) else None
    name = properties.get("name") if isinstance(properties, dict) else None
    return isinstance(name, str) and name.startswith('LOCAL_CS["terrainkit local frame (')


def _crs_name(crs: str) -> str:
    match = re.fullmatch(r"EPSG:(\d+)", crs)
    return f"urn:ogc:def:crs:EPSG::{match.group(1)}" if match else crs


# --------------------------------------------------------------------------------------------
# Reading a frame


def frame_of(
    document: dict[str, Any], given_crs: str | None = None
) -> tuple[Frame, list[tuple[str, str]]]:
    """The frame a parsed map declares, and its problems as ``(code, message)`` pairs.

    ``given_crs`` is the CRS of the source itself (an OGR layer, a GeoDataFrame); it wins over
    the document's members.
    """
    problems: list[tuple[str, str]] = []
    member = document.get(MEMBER)
    units: str | None = None
    crs: str | None = given_crs
    if member is not None:
        if not isinstance(member, dict):
            return LOCAL, [("frame-invalid", f'"{MEMBER}" must be an object; got {member!r}')]
        declared_units = member.get("units")
        if declared_units is not None:
            if not isinstance(declared_units, str) or declared_units not in UNITS:
                allowed = ", ".join(UNITS)
                message = f'"{MEMBER}.units" is {declared_units!r}; allowed: {allowed}'
                return LOCAL, [("frame-invalid", message)]
            units = declared_units
        declared_crs = member.get("crs")
        if declared_crs is not None and not isinstance(declared_crs, str):
            return LOCAL, [("frame-invalid", f'"{MEMBER}.crs" must be a string (EPSG:32633)')]
        crs = crs or declared_crs
    if crs is None and "crs" in document:
        crs, problem = _crs_member(document["crs"])
        if problem:
            return LOCAL, [("frame-invalid", problem)]
    if crs is None:
        if units is None:
            return LOCAL, problems
        return Frame(units=units, declared=True), problems
    info = crs_info(crs)
    if info.kind == "other":
        message = (
            f"the map's CRS {info.name} is a {info.what} CRS, not a horizontal one; an obstacle "
            "map is in a projected or engineering (local) CRS"
        )
        return LOCAL, [("frame-invalid", message)]
    if info.kind == "geographic":
        message = (
            f"the map's CRS {info.name} is geographic (longitude/latitude degrees); reproject it "
            "to a projected CRS in metres, e.g. its UTM zone (ogr2ogr -t_srs EPSG:32633 out.gpkg "
            "in.gpkg, or gdf.to_crs(gdf.estimate_utm_crs()))"
        )
        return LOCAL, [("units-degrees", message)]
    mm = UNITS[units] if units is not None else info.mm
    if units is None:
        units = info.units
    if units is None or mm is None:
        message = (
            f"cannot tell the units of the CRS {info.name}; install pyproj "
            f'(pip install terrainkit[gis]) or declare them: "{MEMBER}": {{"units": "m"}}'
        )
        return LOCAL, [("frame-invalid", message)]
    if not UNIT_RANGE[0] <= mm <= UNIT_RANGE[1]:
        message = (
            f"the unit of the CRS {info.name} ({units}) is {mm:g} mm long; a map unit must be "
            f"{UNIT_RANGE[0]:g} to {UNIT_RANGE[1]:g} mm"
        )
        return LOCAL, [("frame-invalid", message)]
    if info.kind == "local":
        return Frame(units=units, declared=True, mm=mm), problems
    return Frame(units=units, crs=_short(crs), declared=True, mm=mm), problems


def _crs_member(value: Any) -> tuple[str | None, str | None]:
    """The CRS a pre-RFC 7946 ``crs`` member names, or what is wrong with it."""
    properties = value.get("properties") if isinstance(value, dict) else None
    if isinstance(properties, dict):
        if value.get("type") == "name" and isinstance(properties.get("name"), str):
            return properties["name"], None
        if value.get("type") == "EPSG" and isinstance(properties.get("code"), int):
            return f"EPSG:{properties['code']}", None
    shown = repr(value)
    shown = shown if len(shown) <= 60 else shown[:57] + "..."
    return None, (
        f'the "crs" member {shown} names no CRS; write '
        '{"type": "name", "properties": {"name": "EPSG:32633"}}'
    )


_URN = re.compile(r"urn:ogc:def:crs:(EPSG|OGC)::?(?:[\d.]*:)?(\w+)", re.IGNORECASE)


def _short(crs: str) -> str:
    """``urn:ogc:def:crs:EPSG::32633`` -> ``EPSG:32633``; other spellings unchanged."""
    match = _URN.fullmatch(crs.strip())
    if match:
        return f"{match.group(1).upper()}:{match.group(2)}"
    return crs.strip()


@functools.lru_cache(maxsize=64)  # parsing WKT with pyproj costs a millisecond per map
def crs_info(crs: str) -> CrsInfo:
    """The kind and linear unit of a CRS given as ``EPSG:n``, a URN or WKT.

    pyproj (the ``gis`` extra) knows every CRS; without it the common ones are recognised
    (WKT, WGS84 and CRS84, UTM zones, Web Mercator), others have unknown units.

    Examples
    --------
    >>> crs_info("urn:ogc:def:crs:EPSG::32633").units, crs_info("EPSG:4326").kind
    ('m', 'geographic')
    """
    crs = _short(crs)
    if crs.startswith('LOCAL_CS["terrainkit local frame ('):  # our own: no need to ask pyproj
        return _known_crs(crs)
    try:
        import pyproj
    except ImportError:
        return _known_crs(crs)
    try:
        parsed = pyproj.CRS.from_user_input(crs)
    except pyproj.exceptions.CRSError:
        return _known_crs(crs)
    name = crs if len(crs) <= 40 else parsed.name
    return _pyproj_info(parsed, name)


def _pyproj_info(parsed: Any, name: str) -> CrsInfo:
    """What pyproj says of a CRS: a bound CRS is its source, a compound its horizontal part."""
    if parsed.type_name == "Bound CRS" and parsed.source_crs is not None:
        parsed = parsed.source_crs
    if parsed.is_compound and parsed.sub_crs_list:
        return _pyproj_info(parsed.sub_crs_list[0], name)
    if parsed.is_geographic:
        return CrsInfo("geographic", None, name)
    type_name = str(parsed.type_name)
    if type_name.startswith("Engineering"):
        kind: Literal["projected", "local"] = "local"
    elif parsed.is_projected and not parsed.is_vertical:
        kind = "projected"
    else:
        what = "geocentric" if parsed.is_geocentric else type_name.lower().removesuffix(" crs")
        return CrsInfo("other", None, name, what=what)
    axes = parsed.axis_info[:2]
    if not axes or len({(a.unit_name, a.unit_conversion_factor) for a in axes}) != 1:
        return CrsInfo(kind, None, name)  # no unit, or two: no one length per map unit
    units, mm = _unit_of(axes[0].unit_name, axes[0].unit_conversion_factor)
    return CrsInfo(kind, units, name, mm)


def _unit_of(unit_name: str, metres: Any) -> tuple[str | None, float | None]:
    """A linear unit's name in :data:`UNITS` (else its own name) and its millimetres: by its
    factor, which wins over its name (``UNIT["metre",1000]`` is the kilometre)."""
    try:
        mm = float(metres) * 1000
    except (TypeError, ValueError, OverflowError):
        mm = math.nan
    if not math.isfinite(mm):
        return None, None  # a factor that is no number (``UNIT["metre",e]``): no unit known
    for units, length in UNITS.items():
        if math.isclose(mm, length, rel_tol=1e-9):
            return units, length
    named = _UNIT_NAMES.get(unit_name.strip().lower())
    label = unit_name.strip() if not named else f"{mm / 1000:g} m ({unit_name.strip()})"
    return (label or f"{mm:g} mm"), mm


_GEOGRAPHIC_CODES = {"EPSG:4326", "EPSG:4258", "EPSG:4269", "EPSG:4267", "OGC:CRS84"}
#: A WKT linear unit: ``UNIT["metre",1]`` or ``LENGTHUNIT["metre",1E3]``, not an ANGLEUNIT.
_WKT_UNIT = re.compile(r'(?<![A-Z])(?:LENGTH)?UNIT\["([^"]*)",\s*([^,\]\s]+)', re.IGNORECASE)
_OTHER_HEADS = {
    "VERT_CS": "vertical",
    "VERTCRS": "vertical",
    "VERTICALCRS": "vertical",
    "GEOCCS": "geocentric",
    "TIMECRS": "temporal",
    "PARAMETRICCRS": "parametric",
}


def _known_crs(crs: str) -> CrsInfo:
    """What can be told of a CRS without pyproj."""
    name = crs if len(crs) <= 40 else crs[:37] + "..."
    upper = crs.upper()
    if upper in _GEOGRAPHIC_CODES or upper in ("CRS84", "WGS84"):
        return CrsInfo("geographic", None, name)
    match = re.fullmatch(r"EPSG:(\d+)", upper)
    if match:
        code = int(match.group(1))
        utm = 32601 <= code <= 32660 or 32701 <= code <= 32760 or 25828 <= code <= 25838
        if utm or code in (3857, 27700, 2056, 3035):
            return CrsInfo("projected", "m", name, 1000.0)
        return CrsInfo("projected", None, name)
    head = upper.lstrip().split("[", 1)[0].strip()
    if head in _OTHER_HEADS:
        return CrsInfo("other", None, name, what=_OTHER_HEADS[head])
    if head in ("GEODCRS", "GEODETICCRS") and "CS[CARTESIAN" in upper.replace(" ", ""):
        return CrsInfo("other", None, name, what="geocentric")
    if head in ("GEOGCS", "GEOGCRS", "GEODCRS", "GEOGRAPHICCRS", "GEODETICCRS"):
        return CrsInfo("geographic", None, name)
    if head in ("LOCAL_CS", "ENGCRS", "ENGINEERINGCRS", "PROJCS", "PROJCRS", "PROJECTEDCRS"):
        kind: Literal["projected", "local"] = "projected" if head.startswith("PROJ") else "local"
        units = _WKT_UNIT.findall(crs)
        if not units:
            return CrsInfo(kind, None, name)
        label, mm = _unit_of(*units[-1])
        return CrsInfo(kind, label, name, mm)
    return CrsInfo("projected", None, name)
