"""The bracket scan's escaped quotes (``terrainkit._json._outside_strings``), found for all
quotes at once, against the byte-by-byte rule: a quote is escaped when an odd run of
backslashes comes right before it."""

from __future__ import annotations

import json

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from terrainkit import _json


def _reference(raw: bytes) -> tuple[list[int], list[bool]]:
    """The structural bytes and which lie outside strings, one byte at a time (an opening
    quote is inside its string, a closing one outside)."""
    kinds, outside, inside = [], [], False
    for at, byte in enumerate(raw):
        if chr(byte) not in '"\\[]{}:':
            continue
        if byte == ord('"'):
            run = 0
            while at - run - 1 >= 0 and raw[at - run - 1] == 0x5C:
                run += 1
            inside ^= run % 2 == 0  # an unescaped quote opens or closes a string
        kinds.append(byte)
        outside.append(not inside)
    return kinds, outside


def _check(raw: bytes) -> None:
    kinds, outside = _json._outside_strings(raw)
    expected_kinds, expected_outside = _reference(raw)
    assert kinds.tolist() == expected_kinds
    assert outside.tolist() == expected_outside


@settings(max_examples=400, deadline=None)
@given(st.text(alphabet='"\\ab[]{}:', max_size=40))
def test_escapes_as_the_byte_by_byte_rule(text: str) -> None:
    _check(text.encode())


@settings(max_examples=200, deadline=None)
@given(
    st.recursive(
        st.none()
        | st.booleans()
        | st.floats(allow_nan=False)
        | st.text(alphabet='"\\x:[{', max_size=6),
        lambda inner: (
            st.lists(inner, max_size=3)
            | st.dictionaries(st.text(alphabet='"\\k', max_size=3), inner, max_size=3)
        ),
        max_leaves=12,
    )
)
def test_json_text_strings_are_inside(value: object) -> None:
    raw = json.dumps(value).encode()
    _check(raw)
    kinds, outside = _json._outside_strings(raw)
    # outside strings, the brackets balance and no quote but a string's own is counted
    step = np.where(kinds == ord("["), 1, 0) - np.where(kinds == ord("]"), 1, 0)
    assert step[outside].sum() == 0


def test_hand_cases() -> None:
    for raw in (b'"a\\"b"', b'"a\\\\"b"', b'"\\\\\\""', b'\\"', b'"\\\\"[]', b'[["\\\\\\\\"]]'):
        _check(raw)
    kinds, outside = _json._outside_strings(b'{"a\\"]": [1]}')
    assert [chr(k) for k, o in zip(kinds.tolist(), outside.tolist(), strict=True) if o] == list(
        '{":[]}'
    )
