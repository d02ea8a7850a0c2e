"""The fast JSON writer (terrainkit._io.json_bytes) writes, byte for byte, what the reference
``json.dumps(plain_json(value), allow_nan=False, indent=...)`` writes (issue 18 item 2)."""

from __future__ import annotations

import json
import math
import struct
from collections import OrderedDict
from types import MappingProxyType

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from terrainkit import _io
from terrainkit._io import geojson_geometries, json_bytes, json_copy, plain_json


def reference(value: object, indent: int | None) -> bytes | type[BaseException]:
    """The bytes the writers wrote before orjson (or the exception they raised)."""
    try:
        return json.dumps(plain_json(value), allow_nan=False, indent=indent).encode("ascii")
    except (TypeError, ValueError) as exc:
        return type(exc)


def fast(value: object, indent: int | None) -> bytes | type[BaseException]:
    try:
        return json_bytes(value, indent=indent)
    except (TypeError, ValueError) as exc:
        return type(exc)


#: Characters that matter to a JSON writer: quotes, backslashes, separators, controls, DEL,
#: non-ASCII, astral and lone surrogates, and text that looks like a number with an exponent.
HOSTILE = st.text(
    alphabet=st.one_of(
        st.sampled_from(list('"\\,:[]{} e0.-+\x00\x1f\x7f\u2028\ufeff')),
        st.characters(min_codepoint=0x80, max_codepoint=0x10FFFF),
        st.characters(min_codepoint=0xD800, max_codepoint=0xDFFF),
        st.characters(max_codepoint=0x7F),
    ),
    max_size=12,
) | st.sampled_from(['a,"b":1e5', '\\"\\\\"', "0.00001", "1e16"])
FLOATS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-1e-300, max_value=1e-300),  # subnormals and tiny ones
    st.builds(
        lambda bits: struct.unpack("<d", struct.pack("<Q", bits))[0], st.integers(0, 2**64 - 1)
    ),
    st.sampled_from([1e16, 1e15, 1e-5, 1e-4, 9.99e-5, -0.0, 5e-324, 1.7976931348623157e308]),
)
SCALARS = st.one_of(
    FLOATS,
    st.integers(),  # past 64 bits too: the reference writes those
    st.booleans(),
    st.none(),
    HOSTILE,
    st.builds(np.float64, FLOATS),
    st.builds(np.int64, st.integers(-(2**63), 2**63 - 1)),
    st.builds(np.float32, st.floats(width=32)),
    st.builds(np.bool_, st.booleans()),
)
DOCUMENTS = st.recursive(
    SCALARS,
    lambda children: st.one_of(
        st.lists(children, max_size=5),
        st.lists(children, max_size=3).map(tuple),
        st.dictionaries(HOSTILE, children, max_size=5),
        st.dictionaries(st.integers(-5, 5), children, max_size=2),  # keys that are no strings
    ),
    max_leaves=40,
)


@settings(max_examples=600, deadline=None)
@given(DOCUMENTS, st.sampled_from([None, 2]))
def test_the_fast_writer_writes_the_reference_bytes(value: object, indent: int | None) -> None:
    assert fast(value, indent) == reference(value, indent)


@settings(max_examples=200, deadline=None)
@given(st.lists(DOCUMENTS, min_size=5, max_size=30), st.sampled_from([None, 2]))
def test_blocks_cut_anywhere_change_no_byte(value: object, indent: int | None) -> None:
    # Blocks of 64 bytes: cuts fall inside strings, after escaped quotes, among numbers.
    old = _io._BLOCK
    _io._BLOCK = 64
    try:
        assert fast(value, indent) == reference(value, indent)
    finally:
        _io._BLOCK = old


@pytest.mark.parametrize(
    ("value", "expected"),
    [
        (1e16, b"1e+16"),  # orjson: 1e16
        (1e-05, b"1e-05"),  # orjson: 0.00001
        (-9.5e-05, b"-9.5e-05"),
        (10.00001, b"10.00001"),
        (0.0001, b"0.0001"),
        ({"a": [1, 2]}, b'{"a": [1, 2]}'),  # orjson: {"a":[1,2]}
        ("\u00e9\U0001f600\x7f", b'"\\u00e9\\ud83d\\ude00\\u007f"'),  # orjson: UTF-8, DEL raw
        ("\ud800", b'"\\ud800"'),  # orjson refuses a lone surrogate
        ([math.nan, math.inf, -math.inf], b"[null, null, null]"),
        (2**64, b"18446744073709551616"),  # orjson refuses past 64 bits
        ({1: True, None: False}, b'{"1": true, "None": false}'),  # plain_json's str(key)
        (OrderedDict(b=1, a=2), b'{"b": 1, "a": 2}'),
        (MappingProxyType({"x": (1.5,)}), b'{"x": [1.5]}'),
        (np.float32(0.1), b"0.10000000149011612"),  # the float32's value, as plain_json gives it
        ('a,"b": 1e5', b'"a,\\"b\\": 1e5"'),  # separators and exponents inside strings kept
    ],
)
def test_hand_written_cases(value: object, expected: bytes) -> None:
    assert json_bytes(value) == expected == reference(value, None)


def test_what_neither_writes_is_refused_alike() -> None:
    for value in [object(), {"a": {1, 2}}, np.arange(3)]:
        with pytest.raises(TypeError):
            json_bytes(value)
        assert reference(value, None) is TypeError


def test_an_indent_orjson_lacks_is_the_reference_s() -> None:
    value = {"a": [1e16, {"b": "\u00e9"}]}
    assert json_bytes(value, indent=4) == reference(value, 4)


POLYGONS = st.lists(
    st.tuples(
        st.floats(-1e6, 1e6),
        st.floats(-1e6, 1e6),
        st.floats(1e-3, 1e3),
        st.integers(3, 9),
        st.booleans(),
        st.booleans(),
    ),
    min_size=1,
    max_size=8,
)


def shapes_of(specs: list[tuple[float, float, float, int, bool, bool]]) -> np.ndarray:
    """Regular polygons, some with a hole, some as MultiPolygons of one part."""
    out = []
    for x, y, radius, corners, hole, multi in specs:
        polygon = shapely.Point(x, y).buffer(radius, quad_segs=corners)
        if hole:
            polygon = polygon.difference(shapely.Point(x, y).buffer(radius / 3, quad_segs=2))
        out.append(shapely.MultiPolygon([polygon]) if multi else polygon)
    return np.array(out, dtype=object)


@settings(max_examples=100, deadline=None)
@given(POLYGONS, st.booleans())
def test_geometries_as_geojson_equal_shapely_s_text_parsed(
    specs: list, polygons_only: bool
) -> None:
    geometries = shapes_of([(*s[:5], s[5] and not polygons_only) for s in specs])
    expected = [json.loads(text) for text in shapely.to_geojson(geometries)]
    got = geojson_geometries(geometries)
    assert got == expected
    assert json_bytes(got) == json_bytes(expected)  # -0.0 and 1.0 spelt alike too


@pytest.mark.parametrize(
    "value",
    [
        [{"type": "Feature", "id": 3, "properties": {"h": 1.0, "n": None, "b": True}}],
        [{"a": (1, 2)}],  # a tuple: json makes it a list
        [{"x": math.inf}, {"y": math.nan}],  # orjson would write null
        [{"big": 2**70}],  # orjson refuses past 64 bits
        [{"s": "\ud800"}],  # orjson refuses a lone surrogate
        [{"z": -0.0, "one": 1, "onef": 1.0}],
    ],
)
def test_json_copy_is_json_s_round_trip(value: list) -> None:
    copied = json_copy(value)
    expected = json.loads(json.dumps(value))
    assert json.dumps(copied) == json.dumps(expected)
    assert [type(v) for d in copied for v in d.values()] == [
        type(v) for d in expected for v in d.values()
    ]
