"""The reader's fast nesting scan agrees with the depth of the parsed JSON."""

from __future__ import annotations

import json

from hypothesis import given
from hypothesis import strategies as st

from terrainkit._json import within_nesting as _shallow
from terrainkit.limits import LIMITS

LIMIT = int(LIMITS["nesting"].value())
# Strings full of the characters the scan must see through: brackets, quotes, backslashes.
TRICKY = st.text(alphabet='[]{}"\\\\ab', max_size=8)
VALUES = st.recursive(
    st.none() | st.integers() | TRICKY,
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(TRICKY, inner, max_size=3),
    max_leaves=20,
)


def depth(value: object) -> int:
    if isinstance(value, dict):
        return 1 + max((depth(v) for v in value.values()), default=0)
    if isinstance(value, list):
        return 1 + max((depth(v) for v in value), default=0)
    return 0


def nest(value: object, levels: int) -> object:
    for _ in range(levels):
        value = [value]
    return value


@given(VALUES, st.integers(0, LIMIT + 5))
def test_scan_agrees_with_the_parsed_depth(value: object, extra: int) -> None:
    document = nest(value, extra)
    raw = json.dumps(document, ensure_ascii=False).encode("utf-8")
    assert _shallow(raw, []) == (depth(document) <= LIMIT)


def test_closing_brackets_inside_strings_do_not_hide_depth() -> None:
    raw = json.dumps({"id": "]" * 200, "deep": nest(0, LIMIT + 1)}).encode()
    assert not _shallow(raw, [])


@given(st.lists(st.tuples(TRICKY, VALUES), max_size=6))
def test_repeated_keys_are_found_without_the_hook(members: list[tuple[str, object]]) -> None:
    # A repeated key anywhere (nested values hold their own objects) sends the text to the
    # parse that names the repeats; a text without one never pays for it.
    from terrainkit._json import _may_repeat_keys

    text = "{" + ",".join(f"{json.dumps(k)}: {json.dumps(v)}" for k, v in members) + "}"
    data = json.loads(text)

    def repeats(value: object) -> bool:
        if isinstance(value, dict):
            return any(repeats(v) for v in value.values())
        if isinstance(value, list):
            return any(repeats(v) for v in value)
        return False

    repeated = len({k for k, _ in members}) < len(members) or any(repeats(v) for _, v in members)
    assert _may_repeat_keys(text, data) == repeated
