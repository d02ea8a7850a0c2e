"""The parser's shortcut for "no key is repeated" (terrainkit._json._may_repeat_keys, issue 18
item 3: counted in C instead of a walk of every parsed object) answers as a parse that sees
every pair does, on texts built to fool a count of colons."""

from __future__ import annotations

import json

import numpy as np

from terrainkit._json import _may_repeat_keys, parse_json


def _repeats(text: str) -> bool:
    found = []

    def pairs(items: list[tuple[str, object]]) -> dict:
        keys = [k for k, _ in items]
        found.append(len(set(keys)) != len(keys))
        return dict(items)

    json.loads(text, object_pairs_hook=pairs)
    return any(found)


#: Pieces of keys and strings: colons in strings, escaped colons, escaped quotes, non-ASCII.
_PIECES = ["a", "b", ":", "\\u003a", '\\"', "\\\\", "\u00e9", " "]


def _text(rng: np.random.Generator, depth: int = 0) -> str:
    if depth > 2 or rng.random() < 0.3:
        choice = rng.integers(4)
        if choice == 0:
            return str(int(rng.integers(-5, 5)) * 10 ** int(rng.integers(0, 25)))
        return '"' + "".join(rng.choice(_PIECES, size=int(rng.integers(0, 3)))) + '"'
    if rng.random() < 0.3:
        return "[" + ",".join(_text(rng, depth + 1) for _ in range(rng.integers(0, 3))) + "]"
    keys = ["".join(rng.choice(_PIECES[:4], size=int(rng.integers(1, 3)))) for _ in range(3)]
    members = [f'"{keys[int(rng.integers(3))]}":{_text(rng, depth + 1)}' for _ in range(3)]
    return "{" + ",".join(members[: int(rng.integers(0, 4))]) + "}"


def test_the_shortcut_never_misses_a_repeated_key() -> None:
    rng = np.random.default_rng(11)
    seen = {True: 0, False: 0}
    for _ in range(4000):
        text = _text(rng)
        repeats = _repeats(text)
        seen[repeats] += 1
        if repeats:  # "may repeat" must be said; then the parse with every pair names them
            assert _may_repeat_keys(text, json.loads(text)), text
            assert any(p.code == "json-duplicate-key" for p in parse_json(text)[1]), text
        else:
            assert not any(p.code == "json-duplicate-key" for p in parse_json(text)[1]), text
    assert seen[True] > 100 and seen[False] > 100  # both kinds were tried


def test_plain_texts_take_the_shortcut() -> None:
    text = json.dumps({"features": [{"id": f"o{i}", "p": {"u": "x:y"}} for i in range(50)]})
    assert not _may_repeat_keys(text, json.loads(text))
