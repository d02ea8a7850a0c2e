"""Bounded input and atomic output: read at most the input-bytes limit; write to a temporary
file beside the target, then rename over it."""

from __future__ import annotations

import math
import os
import secrets
import stat
import sys
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Literal

from terrainkit.errors import OutputError, TerrainkitError
from terrainkit.limits import LIMITS

__all__ = [
    "InputTooLarge",
    "encode_text",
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


def write_atomic(path: str | os.PathLike[str], data: str | bytes) -> Path:
    """Write ``data`` to ``path`` so that readers see the old file or the whole new one.

    The file gets the usual permissions (0666 less the umask), as with ``open(path, "w")``.
    An existing special file (a FIFO, a character device such as ``/dev/stdout``) is written to
    as a stream, never replaced. Every way the write can fail is an
    :class:`~terrainkit.errors.OutputError` naming the path.
    """
    target = Path(path)
    raw = encode_text(data) if isinstance(data, str) else data
    try:
        mode = target.stat().st_mode
    except OSError:
        mode = None
    try:
        if mode is not None and stat.S_ISDIR(mode):
            raise OutputError(f"{target}: is a directory; give a file name")
        if mode is not None and not stat.S_ISREG(mode):
            with open(target, "wb") as stream:  # a FIFO or device: its reader gets the bytes
                stream.write(raw)
            return target
        target.parent.mkdir(parents=True, exist_ok=True)
        _replace_with(target, raw)
    except OSError as exc:
        raise OutputError(f"{target}: cannot write: {exc.strerror or exc}") from None
    return target


def _replace_with(target: Path, raw: bytes) -> None:
    # A short temporary name, so that a target name near the file-system limit still works.
    tmp = target.with_name(f".tk-{secrets.token_hex(8)}.tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(raw)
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
