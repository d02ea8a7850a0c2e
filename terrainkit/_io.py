"""Bounded input and atomic output: read at most the input-bytes limit; write to a temporary
file beside the target, then rename over it. JSON output at C speed (:func:`json_bytes`), byte for
byte what ``json.dumps`` of :func:`plain_json` writes."""

from __future__ import annotations

import json
import math
import os
import re
import secrets
import stat
import sys
import tomllib
from collections.abc import Iterable, Mapping
from itertools import pairwise
from pathlib import Path
from typing import Any, Literal

import numpy as np
import orjson
import shapely

from terrainkit.errors import OutputError, TerrainkitError
from terrainkit.limits import LIMITS

__all__ = [
    "InputTooLarge",
    "encode_text",
    "geojson_geometries",
    "json_bytes",
    "json_copy",
    "json_loads_each",
    "plain_json",
    "read_bounded",
    "read_toml",
    "write_atomic",
]


class InputTooLarge(Exception):
    """A source longer than the ``input-bytes`` limit (the message says so)."""


def read_bounded(path: str | os.PathLike[str]) -> bytes:
    """The bytes of ``path`` (``"-"``: standard input), never more than the ``input-bytes``
    limit: ``/dev/zero`` or a huge file is refused after reading one byte past the limit.

    Raises
    ------
    InputTooLarge
        The source holds more bytes than the limit; the message names the limit.
    OSError
        The file cannot be opened or read.
    """
    entry = LIMITS["input-bytes"]
    bound = int(entry.value())
    if isinstance(path, str) and path == "-":
        raw = _read_at_most(sys.stdin.buffer, bound + 1)
    else:
        with open(path, "rb") as stream:
            raw = _read_at_most(stream, bound + 1)
    if len(raw) > bound:
        raise InputTooLarge(
            f"larger than the limit of {bound:,} bytes ({entry.name}){entry.how_to_raise()}"
        )
    return raw


def _read_at_most(stream: Any, most: int) -> bytes:
    """Up to ``most`` bytes of ``stream``, in chunks: ``read(most)`` would allocate ``most``
    bytes up front for every small file."""
    chunks, total = [], 0
    while total < most:
        chunk = stream.read(min(_CHUNK, most - total))
        if not chunk:
            break
        chunks.append(chunk)
        total += len(chunk)
    return b"".join(chunks)


_CHUNK = 1 << 20


def read_toml(
    path: str | os.PathLike[str], error: type[TerrainkitError], what: str
) -> dict[str, Any]:
    """Read a UTF-8 TOML file; every way it can fail is an ``error`` naming the file.

    ``what`` names the kind of file in messages (``"robot file"``, ``"study file"``). At most
    the ``input-bytes`` limit is read, and tables and arrays nested past the ``nesting`` limit
    are refused (:mod:`terrainkit.limits`).
    """
    source = Path(path)
    try:
        data = tomllib.loads(read_bounded(source).decode("utf-8"))
    except InputTooLarge as exc:
        raise error(f"{source}: {exc}") from None
    except RecursionError:
        data = None
    except FileNotFoundError:
        raise error(f"{source}: no such file") from None
    except IsADirectoryError:
        raise error(f"{source}: is a directory, not a {what}") from None
    except OSError as exc:
        raise error(f"{source}: cannot read: {exc.strerror}") from None
    except UnicodeDecodeError as exc:
        raise error(f"{source}: not UTF-8 text ({exc.reason})") from None
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{source}: not valid TOML ({exc})") from None
    bound = int(LIMITS["nesting"].value())
    if data is None or _toml_depth(data, bound) > bound:
        raise error(
            f"{source}: nested more than {bound} levels deep (limit nesting); a {what} needs "
            "far fewer"
        )
    return data


def _toml_depth(value: Any, bound: int) -> int:
    """Levels of tables and arrays in ``value`` (1 for a flat table), stopping past ``bound``."""
    deepest, stack = 0, [(value, 1)]
    while stack:
        item, level = stack.pop()
        deepest = max(deepest, level)
        if deepest > bound:
            break
        children = item.values() if isinstance(item, dict) else item
        stack.extend((c, level + 1) for c in children if isinstance(c, dict | list))
    return deepest


def encode_text(text: str) -> bytes:
    """UTF-8 bytes of ``text``; a character UTF-8 cannot hold (a lone surrogate such as
    ``"\\ud800"`` read from a JSON escape) is written as its escape ``\\ud800``, never a crash.

    In JSON strings that escape means the same character again, so JSON output round-trips.
    """
    return text.encode("utf-8", errors="backslashreplace")


def write_atomic(path: str | os.PathLike[str], data: str | bytes | Iterable[bytes]) -> Path:
    """Write ``data`` to ``path`` so that readers see the old file or the whole new one;
    ``data`` may be pieces of bytes, written as they come (a large output never joined).

    The file gets the usual permissions (0666 less the umask), as with ``open(path, "w")``.
    An existing special file (a FIFO, a character device such as ``/dev/stdout``) is written to
    as a stream, never replaced. Every way the write can fail is an
    :class:`~terrainkit.errors.OutputError` naming the path.
    """
    target = Path(path)
    raw = encode_text(data) if isinstance(data, str) else data
    pieces = (raw,) if isinstance(raw, bytes | bytearray | memoryview) else raw
    try:
        mode = target.stat().st_mode
    except OSError:
        mode = None
    try:
        if mode is not None and stat.S_ISDIR(mode):
            raise OutputError(f"{target}: is a directory; give a file name")
        if mode is not None and not stat.S_ISREG(mode):
            with open(target, "wb") as stream:  # a FIFO or device: its reader gets the bytes
                for piece in pieces:
                    stream.write(piece)
            return target
        target.parent.mkdir(parents=True, exist_ok=True)
        _replace_with(target, pieces)
    except OSError as exc:
        raise OutputError(f"{target}: cannot write: {exc.strerror or exc}") from None
    return target


def _replace_with(target: Path, pieces: Iterable[bytes]) -> None:
    # A short temporary name, so that a target name near the file-system limit still works.
    tmp = target.with_name(f".tk-{secrets.token_hex(8)}.tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    try:
        with os.fdopen(fd, "wb") as handle:
            for piece in pieces:
                handle.write(piece)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, target)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def plain_json(value: Any, *, nonfinite: Literal["null", "repr"] = "null") -> Any:
    """``value`` as plain JSON data, for ``json.dumps(..., allow_nan=False)``.

    Mappings become dicts with string keys (their order kept), lists and tuples lists, NumPy
    scalars Python numbers and pandas' ``NA`` None. A NaN or infinite float becomes None
    (``nonfinite="null"``), or its repr ``"nan"`` / ``"inf"`` (``nonfinite="repr"``: for a
    hashed configuration, where ``inf`` and "not set" must differ).

    Examples
    --------
    >>> import numpy as np
    >>> plain_json({"m": np.int64(3), "d": (1.5, float("nan"))})
    {'m': 3, 'd': [1.5, None]}
    >>> plain_json([float("inf")], nonfinite="repr")
    ['inf']
    """
    if isinstance(value, Mapping):
        return {str(k): plain_json(v, nonfinite=nonfinite) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [plain_json(v, nonfinite=nonfinite) for v in value]
    numpy = sys.modules.get("numpy")
    if numpy is not None and isinstance(value, numpy.generic):
        value = value.item()
    pandas = sys.modules.get("pandas")
    if pandas is not None and value is pandas.NA:
        return None
    if isinstance(value, float) and not math.isfinite(value):
        return None if nonfinite == "null" else repr(value)
    return value


def json_bytes(value: Any, *, indent: int | None = None, arrays: bool = False) -> bytes:
    """``json.dumps(plain_json(value), allow_nan=False, indent=indent)`` as ASCII bytes, byte for
    byte, made by a C encoder (orjson) instead of a walk of every value in Python.

    RFC 8259 as before: a NaN or infinite number is ``null``, non-ASCII characters and lone
    surrogates are ``\\uXXXX`` escapes, floats are spelled as Python spells them (``1e+16``,
    ``1e-05``). What orjson cannot write the same way (an integer past 64 bits, a key that is
    not a string, a lone surrogate, an ``indent`` other than ``None`` or 2) is written by the
    reference itself; so is what neither can write (the same ``TypeError``).

    ``arrays``: float64 and integer NumPy arrays in ``value`` are written by orjson itself, as
    it writes their ``tolist()`` (rings of a large map, without a Python float per number); only
    for values whose other numbers are Python's own (orjson would write a NumPy ``float32``
    scalar by its own digits).

    Examples
    --------
    >>> json_bytes({"d": (1e16, float("nan")), "s": "\u00e9"})
    b'{"d": [1e+16, null], "s": "\\\\u00e9"}'
    """
    if indent not in (None, 2):
        return _reference_json(value, indent)
    option = orjson.OPT_PASSTHROUGH_DATACLASS | orjson.OPT_PASSTHROUGH_DATETIME
    if indent == 2:
        option |= orjson.OPT_INDENT_2
    if arrays:
        option |= orjson.OPT_SERIALIZE_NUMPY
    try:
        out = orjson.dumps(value, default=_plain_default, option=option)
    except (TypeError, ValueError):  # orjson.JSONEncodeError is a TypeError
        return _reference_json(_listed(value) if arrays else value, indent)
    if not out.isascii() or b"\x7f" in out:
        out = _NON_ASCII.sub(_escape_char, out.decode("utf-8")).encode("ascii")
    return _python_spelling(out, spaced=indent is None)


def _listed(value: Any) -> Any:
    """``value`` with each NumPy array as its ``tolist()`` (for the reference writer)."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, Mapping):
        return {k: _listed(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_listed(v) for v in value]
    return value


def _reference_json(value: Any, indent: int | None) -> bytes:
    return json.dumps(plain_json(value), allow_nan=False, indent=indent).encode("ascii")


def _plain_default(value: Any) -> Any:
    """What orjson does not write itself, as :func:`plain_json` makes it."""
    if isinstance(value, Mapping):
        return {str(k): v for k, v in value.items()}
    if isinstance(value, list | tuple):
        return list(value)
    numpy = sys.modules.get("numpy")
    if numpy is not None and isinstance(value, numpy.generic):
        return value.item()
    pandas = sys.modules.get("pandas")
    if pandas is not None and value is pandas.NA:
        return None
    if isinstance(value, float):
        return float(value)
    raise TypeError(f"Object of type {type(value).__name__} is not JSON serializable")


#: What ``json.dumps`` escapes that orjson writes as it is: DEL and every non-ASCII character.
_NON_ASCII = re.compile("[\x7f-\U0010ffff]")


def _escape_char(match: re.Match[str]) -> str:
    code = ord(match.group())
    if code < 0x10000:
        return f"\\u{code:04x}"
    code -= 0x10000
    return f"\\u{0xD800 | (code >> 10):04x}\\u{0xDC00 | (code & 0x3FF):04x}"


#: Bytes per block of :func:`_python_spelling`, which bounds its working memory.
_BLOCK = 1 << 22
_DIGIT_E = re.compile(rb"[0-9]e")
_DIGIT = np.zeros(256, dtype=bool)
_DIGIT[list(b"0123456789")] = True
_NUMBER_BYTE = np.zeros(256, dtype=bool)
_NUMBER_BYTE[list(b"0123456789.eE+-")] = True


def _python_spelling(out: bytes, *, spaced: bool) -> bytes:
    """orjson's output as ``json.dumps`` writes it: ``", "`` and ``": "`` between items when
    ``spaced`` (no indent), and each float orjson spells otherwise (``1e16``, ``0.00001``) as
    its ``repr`` (``1e+16``, ``1e-05``). Block by block, each ending after a comma (no number
    and no run of backslashes spans two), with the inside-a-string state carried over."""
    pieces, begin, inside = [], 0, False
    while begin < len(out):
        end = len(out) if len(out) - begin <= _BLOCK else out.rfind(b",", begin, begin + _BLOCK)
        end = len(out) if end < begin else end + 1
        block, inside = _respell_block(out[begin:end], inside, spaced)
        pieces.append(block)
        begin = end
    return pieces[0] if len(pieces) == 1 else b"".join(pieces)


def _outside(block: bytes, inside: bool) -> np.ndarray:
    """Which bytes of ``block`` lie outside strings (``inside``: the block starts in one)."""
    text = np.frombuffer(block, dtype=np.uint8)
    quote = text == ord('"')
    if b"\\" in block:  # a quote after an odd run of backslashes is part of the string
        quote[_escaped_quotes(text, quote)] = False
    within = np.logical_xor.accumulate(quote)
    return within if inside else ~within


def _escaped_quotes(text: np.ndarray, quote: np.ndarray) -> np.ndarray:
    """Where the quotes of ``text`` follow an odd run of backslashes (escaped): the runs are
    counted back from the quotes, all at once, one step per backslash of the longest run."""
    where = np.flatnonzero(quote[1:]) + 1
    backslash = text == ord("\\")
    run = np.zeros(len(where), dtype=np.int64)
    active = np.flatnonzero(backslash[where - 1])  # quotes still in a run of backslashes
    step = 1
    while len(active):
        run[active] += 1
        step += 1
        before = where[active] - step
        active = active[(before >= 0) & backslash[np.maximum(before, 0)]]
    return where[run % 2 == 1]


def _respell_block(block: bytes, inside: bool, spaced: bool) -> tuple[bytes, bool]:
    """One block of :func:`_python_spelling`, and whether it ends inside a string."""
    if not block:
        return block, inside
    text = np.frombuffer(block, dtype=np.uint8)
    outside = _outside(block, inside)
    ends_inside = not outside[-1]
    # orjson spells an exponent "e" after a digit and a tiny number "0.0000...": a block with
    # neither (anywhere, strings included) holds no number to respell, found at C speed
    odd = _DIGIT_E.search(block) is not None or b"0.0000" in block
    starts = _odd_float_starts(text, outside) if odd else ()
    if len(starts):
        parts, last = [], 0
        for start in starts.tolist():
            stop = start
            while stop < len(block) and _NUMBER_BYTE[block[stop]]:
                stop += 1
            parts += [block[last:start], repr(float(block[start:stop])).encode("ascii")]
            last = stop
        parts.append(block[last:])
        block = b"".join(parts)  # numbers hold no quote: the strings are found again
        text = np.frombuffer(block, dtype=np.uint8)
        outside = _outside(block, inside)
    if spaced:
        where = np.flatnonzero(((text == ord(",")) | (text == ord(":"))) & outside)
        if len(where):
            block = np.insert(text, where + 1, ord(" ")).tobytes()
    return block, ends_inside


def _odd_float_starts(text: np.ndarray, outside: np.ndarray) -> np.ndarray:
    """Where the numbers start that orjson spells unlike ``repr``, outside strings: those with
    an exponent and those below 1e-4 (``0.0000...``)."""
    n = len(text)
    exponent = np.flatnonzero((text[1:] == ord("e")) & outside[1:] & _DIGIT[text[:-1]]) + 1
    tiny = (
        np.flatnonzero(
            (text[: n - 5] == ord("0"))
            & (text[1 : n - 4] == ord("."))
            & (text[2 : n - 3] == ord("0"))
            & (text[3 : n - 2] == ord("0"))
            & (text[4 : n - 1] == ord("0"))
            & (text[5:] == ord("0"))
            & outside[: n - 5]
        )
        if n >= 6
        else np.empty(0, dtype=np.int64)
    )
    if len(tiny):  # the number's first digit, not one inside 10.00001
        tiny = tiny[(tiny == 0) | ~_NUMBER_BYTE[text[tiny - 1]] | (text[tiny - 1] == ord("-"))]
    if not len(exponent) and not len(tiny):
        return np.empty(0, dtype=np.int64)
    starts = set()
    for position in np.concatenate([exponent, tiny]).tolist():
        while position > 0 and _NUMBER_BYTE[text[position - 1]]:
            position -= 1
        starts.add(position)
    return np.array(sorted(starts), dtype=np.int64)


def json_copy(value: Any) -> Any:
    """``json.loads(json.dumps(value))`` (a deep copy as JSON data: tuples become lists), made
    by orjson in one call when that gives an equal copy; else (a NaN or infinity, which orjson
    writes as null; an integer past 64 bits; a lone surrogate; a tuple) by ``json`` itself.

    Examples
    --------
    >>> json_copy([{"a": (1, 2.5)}]), json_copy([float("inf")])
    ([{'a': [1, 2.5]}], [inf])
    """
    try:
        copied = orjson.loads(orjson.dumps(value))
    except (TypeError, ValueError):  # JSONEncodeError / JSONDecodeError
        copied = None
    # orjson keeps int/float/bool apart and -0.0 as it is: a difference is one == sees
    if copied is not None and copied == value:
        return copied
    return json.loads(json.dumps(value))


def json_loads_each(texts: Any) -> list[Any]:
    """``[json.loads(t) for t in texts]`` for JSON texts that hold no NaN, infinity or lone
    surrogate (shapely's GeoJSON of geometries, say), in one orjson call."""
    texts = list(texts)
    try:
        values = orjson.loads("[" + ",".join(texts) + "]") if texts else []
    except orjson.JSONDecodeError:
        return [json.loads(text) for text in texts]
    return values if len(values) == len(texts) else [json.loads(text) for text in texts]


def geojson_geometries(geometries: np.ndarray) -> list[dict[str, Any]]:
    """``[json.loads(shapely.to_geojson(g)) for g in geometries]``, for 2-D polygons built
    from their coordinate array instead: GEOS writes each coordinate as the float it is, so the
    two are equal (``tests/core/test_fast_io.py``); other geometries parsed in one call."""
    if len(geometries) == 0:
        return []
    if (shapely.get_type_id(geometries) == 3).all() and not shapely.has_z(geometries).any():
        _, coords, (ring_offsets, offsets) = shapely.to_ragged_array(geometries)
        positions = coords.tolist()
        rings = [positions[a:b] for a, b in pairwise(ring_offsets.tolist())]
        return [
            {"type": "Polygon", "coordinates": rings[a:b]} for a, b in pairwise(offsets.tolist())
        ]
    return json_loads_each(shapely.to_geojson(geometries))
