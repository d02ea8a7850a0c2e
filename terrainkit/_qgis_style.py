"""QGIS layer styles for classified output: the obstacles coloured by class, the lanes as
outlines, the start as a marker, each labelled.

:func:`qml` is a QGIS style file (``.qml``, written beside a classified file: QGIS loads
``x.qml`` with ``x.gpkg``/``x.shp``/``x.fgb``/``x.geojson``); :func:`layer_styles` the rows
of a GeoPackage's ``layer_styles`` table, the default style QGIS applies when it opens a layer.
"""

from __future__ import annotations

from typing import Any
from xml.sax.saxutils import quoteattr

__all__ = ["CLASS_COLOURS", "layer_styles", "qml"]

#: Fill of an obstacle by its ``class`` (the empty category: off the path or beyond it).
CLASS_COLOURS: dict[str, str] = {
    "small": "85,168,104",
    "large": "221,132,82",
    "impassable": "196,78,82",
    "": "180,180,180",
}
_LABELS = {
    "small": "small (crossed in one step)",
    "large": "large (crossed in one leg swing)",
    "impassable": "impassable",
    "": "off the path or beyond the section",
}
_QGIS_VERSION = "3.28.0"


def _options(values: dict[str, str]) -> str:
    inner = "".join(
        f'<Option type="QString" name={quoteattr(k)} value={quoteattr(v)}/>'
        for k, v in values.items()
    )
    return f'<Option type="Map">{inner}</Option>'


def _fill(name: str, colour: str, style: str = "solid") -> str:
    layer = _options(
        {
            "color": f"{colour},200",
            "style": style,
            "outline_color": "35,35,35,255",
            "outline_style": "solid",
            "outline_width": "0.3",
            "outline_width_unit": "MM",
        }
    )
    return (
        f'<symbol type="fill" name={quoteattr(name)} alpha="1" clip_to_extent="1" force_rhr="0">'
        f'<layer class="SimpleFill" enabled="1" locked="0" pass="0">{layer}</layer></symbol>'
    )


def _marker(name: str) -> str:
    layer = _options(
        {
            "name": "triangle",
            "color": "31,119,180,255",
            "outline_color": "0,0,0,255",
            "size": "4",
            "size_unit": "MM",
            "angle": "0",
        }
    )
    return (
        f'<symbol type="marker" name={quoteattr(name)} alpha="1" clip_to_extent="1" '
        f'force_rhr="0"><layer class="SimpleMarker" enabled="1" locked="0" pass="0">{layer}'
        "</layer></symbol>"
    )


def _labels(field: str) -> str:
    return (
        '<labeling type="simple"><settings calloutType="simple">'
        f'<text-style fieldName={quoteattr(field)} fontSize="8" fontSizeUnit="Point" '
        'textColor="0,0,0,255" isExpression="0"/>'
        '<placement placement="1" dist="0"/></settings></labeling>'
    )


def qml(layer: str) -> str:
    """The QGIS style of one classified layer (``obstacles``, ``lanes`` or ``start``).

    >>> import xml.etree.ElementTree as ET
    >>> root = ET.fromstring(qml("obstacles"))
    >>> [c.get("value") for c in root.iter("category")]
    ['small', 'large', 'impassable', '']
    """
    if layer == "obstacles":
        categories = "".join(
            f"<category value={quoteattr(value)} symbol={quoteattr(str(k))} "
            f'label={quoteattr(_LABELS[value])} render="true"/>'
            for k, value in enumerate(CLASS_COLOURS)
        )
        symbols = "".join(_fill(str(k), c) for k, c in enumerate(CLASS_COLOURS.values()))
        renderer = (
            '<renderer-v2 type="categorizedSymbol" attr="class" symbollevels="0" '
            f'enableorderby="0" forceraster="0"><categories>{categories}</categories>'
            f"<symbols>{symbols}</symbols></renderer-v2>"
        )
        label = _labels("id")
    elif layer == "lanes":
        renderer = (
            '<renderer-v2 type="categorizedSymbol" attr="side" symbollevels="0" '
            'enableorderby="0" forceraster="0"><categories>'
            '<category value="left" symbol="0" label="left lane" render="true"/>'
            '<category value="right" symbol="1" label="right lane" render="true"/>'
            f"</categories><symbols>{_fill('0', '31,119,180', 'no')}"
            f"{_fill('1', '148,103,189', 'no')}</symbols></renderer-v2>"
        )
        label = _labels("side")
    elif layer == "start":
        renderer = (
            '<renderer-v2 type="singleSymbol" symbollevels="0" enableorderby="0" '
            f'forceraster="0"><symbols>{_marker("0")}</symbols></renderer-v2>'
        )
        label = ""
    else:
        raise ValueError(f"no style for layer {layer!r}")
    return (
        "<!DOCTYPE qgis PUBLIC 'http://mrcc.com/qgis.dtd' 'SYSTEM'>\n"
        f'<qgis version="{_QGIS_VERSION}" styleCategories="Symbology|Labeling" '
        f'labelsEnabled="{1 if label else 0}">{renderer}{label}</qgis>\n'
    )


def layer_styles(layers: list[str]) -> list[dict[str, Any]]:
    """The rows of a GeoPackage ``layer_styles`` table (QGIS's columns) for ``layers``, each
    the layer's default style."""
    return [
        {
            "f_table_catalog": "",
            "f_table_schema": "",
            "f_table_name": name,
            "f_geometry_column": "geom",
            "styleName": f"terrainkit {name}",
            "styleQML": qml(name),
            "styleSLD": "",
            "useAsDefault": 1,
            "description": f"terrainkit classify: the {name} layer",
            "owner": "",
            "ui": "",
            "update_time": "",
        }
        for name in layers
    ]
