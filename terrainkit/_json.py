"""Bytes to JSON values, with every problem of the bytes and the JSON layer found on the way.

The one place terrain bytes are decoded (:mod:`terrainkit.io`, the reader, calls it): UTF-8 only,
a byte-order mark read with a warning, other encodings decoded as what they look like so the
rest is still checked; ``NaN``/``Infinity`` refused; numbers past a double's range read as
infinite; repeated keys (the last wins) and lone surrogates reported; nesting bounded by the
``nesting`` limit (:mod:`terrainkit.limits`) with a vectorized bracket scan that spares the
per-value walk for every file not close to it.
"""

from __future__ import annotations

import codecs
import json
import math
import re
from typing import Any

import numpy as np

from terrainkit.limits import LIMITS
from terrainkit.problems import Problem

__all__ = [
    "NOT_JSON",
    "decode_text",
    "guess_encoding",
    "nesting_problems",
    "parse_json",
    "within_nesting",
]

_BOMS: tuple[tuple[bytes, str, str], ...] = (
    (codecs.BOM_UTF32_LE, "utf-32-le", "UTF-32 LE"),
    (codecs.BOM_UTF32_BE, "utf-32-be", "UTF-32 BE"),
    (codecs.BOM_UTF16_LE, "utf-16-le", "UTF-16 LE"),
    (codecs.BOM_UTF16_BE, "utf-16-be", "UTF-16 BE"),
)
#: A JSON escape of a UTF-16 surrogate; only such files can hold a lone one.
_SURROGATE_ESCAPE = re.compile(r"\\u[dD][89a-fA-F][0-9a-fA-F]{2}")
#: Python refuses to convert integer literals longer than this (``sys.get_int_max_str_digits``).
_INT_DIGITS_MESSAGE = "Exceeds the limit"


def within_nesting(raw: bytes | None, problems: list[Problem]) -> bool:
    """Whether UTF-8 JSON bytes certainly stay within the nesting limit, coordinates included.

    The brackets outside strings, found at C speed (escaped backslashes and quotes removed,
    every byte but quotes and brackets deleted, what lies between a pair of quotes dropped),
    then their depth in NumPy; it spares the per-value walk of :func:`nesting_problems` for
    every file that is not close to the limit, which is every real one. Meant for parsed
    (valid) JSON text: on other text it may answer False.
    """
    if raw is None or any(p.code == "file-encoding" for p in problems):
        return False
    # a run of backslashes loses its pairs; a quote after one left over is escaped
    marks = raw.replace(b"\\\\", b"").replace(b'\\"', b"").translate(None, _NOT_MARKS)
    brackets = b"".join(marks.split(b'"')[::2])  # every other piece lies inside a string
    bound = int(LIMITS["nesting"].value())
    if len(brackets) <= bound:  # no deeper than the brackets it has
        return True
    depth = np.cumsum(_STEP[np.frombuffer(brackets, dtype=np.uint8)], dtype=np.int32)
    return bool(depth.max() <= bound)  # narrow types: the scan of a large map stays small


#: Every byte but a quote or a bracket: what :func:`within_nesting` deletes.
_NOT_MARKS = bytes(b for b in range(256) if b not in b'"[]{}')


def _outside_strings(raw: bytes) -> tuple[np.ndarray, np.ndarray]:
    """The structural bytes of JSON text (quotes, backslashes, brackets, colons) and which of
    them lie outside strings."""
    text = np.frombuffer(raw, dtype=np.uint8)
    where = np.flatnonzero(_STRUCTURAL[text])
    kinds = text[where]
    quotes = np.flatnonzero(kinds == ord('"'))
    if len(quotes) and np.any(kinds == ord("\\")):
        quotes = quotes[~_escaped_quotes(kinds, where, quotes)]
    opened = np.zeros(len(kinds), dtype=bool)
    opened[quotes] = True
    inside = np.logical_xor.accumulate(opened)  # a closing quote counts as inside
    return kinds, ~inside


def _members(value: Any) -> int:
    """How many members all objects in parsed JSON hold (geometry coordinates not walked)."""
    total, stack = 0, [value]
    push = stack.append
    while stack:
        item = stack.pop()
        if type(item) is dict:
            total += len(item)
            for key, child in item.items():
                if type(child) in _NESTED and key != "coordinates":
                    push(child)
        else:
            for child in item:
                if type(child) in _NESTED:
                    push(child)
    return total


_NESTED = (dict, list)


def _may_repeat_keys(text: str, data: Any) -> bool:
    """False when no object of ``text`` repeats a key: every member's colon (outside strings)
    is accounted for by a member of the parsed objects (a repeated key loses one)."""
    if type(data) not in _NESTED:
        return ":" in text
    # Every member has its colon outside strings, so colons outside >= members, and all colons
    # >= colons outside: when all colons are as many as the members, none is repeated (the
    # usual case, decided without the scan and its arrays, several times the text's size).
    colons = text.count(":")
    if "\\u" not in text:
        # The members counted in C: orjson writes one colon per member outside strings, and
        # inside them the colons of the text's strings (no \u escape can hide one).
        import orjson  # not at import time: --version imports nothing heavy

        try:
            if orjson.dumps(data).count(b":") == colons:
                return False
        except (TypeError, ValueError):  # an integer past 64 bits, a lone surrogate
            pass
    members = _members(data)
    if colons == members:
        return False
    kinds, outside = _outside_strings(text.encode("utf-8", "surrogatepass"))
    return int(np.count_nonzero((kinds == ord(":")) & outside)) != members


def _escaped_quotes(kinds: np.ndarray, where: np.ndarray, quotes: np.ndarray) -> np.ndarray:
    """Which of the ``quotes`` (indices into the structural bytes ``kinds`` at offsets
    ``where``) follow an odd run of backslashes: all of them at once, from the length of the
    backslash run that ends at each structural byte (backslashes are structural bytes, so a
    run is consecutive there and at consecutive offsets)."""
    slash = kinds == 0x5C
    n = len(kinds)
    joined = np.zeros(n, dtype=bool)  # a backslash right after another
    joined[1:] = slash[1:] & slash[:-1] & (where[1:] == where[:-1] + 1)
    index = np.arange(n)
    first = np.maximum.accumulate(np.where(slash & ~joined, index, 0))
    run = np.where(slash, index - first + 1, 0)  # backslashes in the run ending here
    before = quotes - 1
    adjacent = (before >= 0) & slash[before] & (where[before] == where[quotes] - 1)
    return adjacent & (run[before] % 2 == 1)


#: The bytes :func:`within_nesting` looks at, and what each does to the nesting depth.
_STRUCTURAL = np.zeros(256, dtype=bool)
_STRUCTURAL[[ord(c) for c in '"\\[]{}:']] = True
_STEP = np.zeros(256, dtype=np.int8)
_STEP[[ord("["), ord("{")]] = 1
_STEP[[ord("]"), ord("}")]] = -1


def nesting_problems(data: Any) -> list[Problem]:
    """``json-too-deep`` for the first feature (or the document) nested past the limit.

    Geometry coordinates are left out: the format fixes their depth (``coordinates-invalid``),
    and they are most of a file's values, so the walk stays cheap.
    """
    bound = int(LIMITS["nesting"].value())
    features = data.get("features")
    top = {k: v for k, v in data.items() if k != "features"}
    parts: list[tuple[int | None, Any]] = [(None, top)]
    for index, feature in enumerate(features if isinstance(features, list) else []):
        if isinstance(feature, dict):
            geometry = feature.get("geometry")
            rest = {k: v for k, v in feature.items() if k != "geometry"}
            if isinstance(geometry, dict):
                rest["geometry"] = {k: v for k, v in geometry.items() if k != "coordinates"}
            parts.append((index, rest))
    for index, value in parts:
        # the document is level 1, the features list 2, a feature 3
        base = 1 if index is None else 3
        if base + _depth(value, bound) - 1 > bound:
            message = (
                f"nested more than {bound} levels deep (limit {LIMITS['nesting'].name}); "
                "a terrain needs far fewer"
            )
            return [Problem.of("json-too-deep", message, index)]
    return []


def _depth(value: Any, bound: int) -> int:
    """Levels of arrays and objects in ``value`` (1 for a flat one), stopping past ``bound``."""
    deepest, stack = 0, [(value, 1)]
    while stack:
        item, level = stack.pop()
        if isinstance(item, dict | list):
            deepest = max(deepest, level)
            if deepest > bound:
                return deepest
            children = item.values() if isinstance(item, dict) else item
            stack.extend((child, level + 1) for child in children if isinstance(child, dict | list))
    return deepest


# --------------------------------------------------------------------------------------------
# Bytes -> text


def decode_text(raw: bytes) -> tuple[list[Problem], str]:
    """The text of a file, and the problems of its encoding (the text is always usable)."""
    problems: list[Problem] = []
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        codec, name = guess_encoding(raw)
        problems.append(
            Problem.of(
                "file-encoding",
                f"not UTF-8 text (byte {exc.start}: {exc.reason}); it looks like {name}, "
                "but GeoJSON files are UTF-8 (RFC 8259); the rest was checked as decoded "
                f"from {name}",
            )
        )
        try:
            text = raw.decode(codec)
        except UnicodeDecodeError:
            text = raw.decode("latin-1", errors="replace")
    if text.startswith("\ufeff"):
        text = text[1:]
        if not problems:
            problems.append(
                Problem.of(
                    "encoding-bom",
                    "starts with a UTF-8 byte-order mark; JSON text must not (RFC 8259), and "
                    "some readers refuse it",
                )
            )
    return problems, text


def guess_encoding(raw: bytes) -> tuple[str, str]:
    """``(codec, name)`` a non-UTF-8 file most likely uses, to go on checking what it says."""
    for bom, codec, name in _BOMS:
        if raw.startswith(bom):
            return codec, name
    # JSON text starts with ASCII, so UTF-16 without a BOM shows a zero byte next to it.
    if len(raw) >= 2 and raw[0] and not raw[1]:
        return "utf-16-le", "UTF-16 LE"
    if len(raw) >= 2 and not raw[0] and raw[1]:
        return "utf-16-be", "UTF-16 BE"
    return "latin-1", "Latin-1 (or another 8-bit code page)"


# --------------------------------------------------------------------------------------------
# Text -> JSON

NOT_JSON = object()


def _huge_int(digits: str) -> int | float:
    """An integer literal; past a double's range, infinity (the format's checks report it)."""
    if len(digits.lstrip("-")) < 309:
        return int(digits)
    return -math.inf if digits.startswith("-") else math.inf


def parse_json(text: str) -> tuple[Any, list[Problem]]:
    """Text -> parsed JSON (or ``NOT_JSON``) and the problems found on the way."""
    duplicates: list[tuple[int, str]] = []
    constants: list[str] = []

    def pairs(items: list[tuple[str, Any]]) -> dict[str, Any]:
        obj = dict(items)
        if len(obj) != len(items):
            seen: set[str] = set()
            for key, _ in items:
                if key in seen:
                    duplicates.append((id(obj), key))
                seen.add(key)
        return obj

    def constant(name: str) -> float:
        constants.append(name)
        return float(name)

    def parse(parse_int: Any = None) -> Any:
        # Objects are built by the C scanner; only a text whose colons outnumber the parsed
        # members (a repeated key) is parsed again with the hook that names the repeats.
        data = json.loads(text, parse_constant=constant, parse_int=parse_int)
        if not _may_repeat_keys(text, data):
            return data
        constants.clear()
        return json.loads(
            text, object_pairs_hook=pairs, parse_constant=constant, parse_int=parse_int
        )

    try:
        try:
            data = parse()
        except json.JSONDecodeError:
            raise
        except ValueError as exc:
            if _INT_DIGITS_MESSAGE not in str(exc):
                raise
            # An integer past Python's conversion limit: read every long one as infinite.
            duplicates.clear()
            constants.clear()
            data = parse(_huge_int)
    except json.JSONDecodeError as exc:
        message = f"not valid JSON: {exc.msg} at line {exc.lineno}, column {exc.colno}"
        return NOT_JSON, [Problem.of("json-invalid", message)]
    except ValueError as exc:
        return NOT_JSON, [Problem.of("json-invalid", f"not valid JSON: {exc}")]
    except RecursionError:
        return NOT_JSON, [Problem.of("json-invalid", "not valid JSON: nested too deeply")]
    problems: list[Problem] = []
    owners = _FeatureOwners(data) if constants or duplicates else None
    if constants:
        problems += _nonstandard_problems(data, constants, owners)
    if "\\u" in text and _SURROGATE_ESCAPE.search(text):
        problems += _surrogate_problems(data)
    if duplicates:
        assert owners is not None
        problems += _duplicate_key_problems(duplicates, owners)
    return data, problems


def _times(n: int) -> str:
    return "once" if n == 1 else f"{n} times"


class _FeatureOwners:
    """Which feature each parsed object belongs to (by ``id()``), found on first use."""

    def __init__(self, data: Any) -> None:
        self.data = data
        self._owner: dict[int, int] | None = None

    def features(self) -> list[Any]:
        features = self.data.get("features") if isinstance(self.data, dict) else None
        return features if isinstance(features, list) else []

    def of(self, obj_id: int) -> int | None:
        if self._owner is None:
            self._owner = {}
            for index, feature in enumerate(self.features()):
                for obj in _walk(feature):
                    if isinstance(obj, dict):
                        self._owner.setdefault(id(obj), index)
        return self._owner.get(obj_id)


def _walk(value: Any) -> list[Any]:
    """Every object, list and scalar inside ``value`` (iteratively: nesting may be deep)."""
    out, stack = [], [value]
    while stack:
        item = stack.pop()
        out.append(item)
        if isinstance(item, dict):
            stack.extend(item.values())
            stack.extend(item.keys())
        elif isinstance(item, list):
            stack.extend(item)
    return out


def _nonstandard_problems(
    data: Any, constants: list[str], owners: _FeatureOwners | None
) -> list[Problem]:
    names = ", ".join(sorted(set(constants)))
    text = f"uses {names} ({_times(len(constants))}), which is not JSON (RFC 8259); "
    text += "other readers refuse the file"
    assert owners is not None
    features = [
        index
        for index, feature in enumerate(owners.features())
        if any(isinstance(v, float) and not math.isfinite(v) for v in _walk(feature))
    ]
    # Named at the first feature that holds one (a top-level member: the file as a whole).
    return [Problem.of("json-nonstandard", text, features[0] if features else None)]


def _surrogate_problems(data: Any) -> list[Problem]:
    features = data.get("features") if isinstance(data, dict) else None
    where: list[tuple[int | None, Any]] = []
    if isinstance(features, list):
        where = list(enumerate(features))
    where.append((None, {k: v for k, v in data.items() if k != "features"} if where else data))
    problems = []
    for index, value in where:
        bad = [s for s in _walk(value) if isinstance(s, str) and _has_lone_surrogate(s)]
        if bad:
            shown = json.dumps(bad[0])
            shown = shown if len(shown) <= 40 else shown[:37] + "..."
            problems.append(
                Problem.of(
                    "json-lone-surrogate",
                    f"the string {shown} holds a lone UTF-16 surrogate, which is not Unicode "
                    "text; it cannot be written as UTF-8",
                    index,
                )
            )
    return problems


def _has_lone_surrogate(text: str) -> bool:
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        return True
    return False


def _duplicate_key_problems(
    duplicates: list[tuple[int, str]], owners: _FeatureOwners
) -> list[Problem]:
    problems = [
        Problem.of(
            "json-duplicate-key",
            f"key {json.dumps(key)} appears more than once in an object; readers keep "
            "different ones (terrainkit keeps the last)",
            owners.of(obj_id),
        )
        for obj_id, key in duplicates
    ]
    return sorted(problems, key=lambda p: (p.feature is None, p.feature or 0))
