"""A study folder's JSON as bytes: read through the core's bounded JSON layer, written as
RFC 8259.

:func:`load_json` reads at most the ``input-bytes`` limit (:func:`terrainkit._io.read_bounded`)
and decodes with :mod:`terrainkit._json` (UTF-8 only; ``NaN``/``Infinity`` refused, as the
terrain reader refuses them), so a damaged or hostile file in a study folder gets one line
naming it; :func:`dumps` writes a non-finite number as null, never as ``NaN``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from terrainkit._io import InputTooLarge, plain_json, read_bounded
from terrainkit._json import NOT_JSON, decode_text, parse_json
from terrainkit.errors import StudyConfigError

__all__ = ["dumps", "dumps_plain", "json_or_none", "load_json", "read_json"]


def load_json(path: Path) -> tuple[Any, str | None]:
    """``path`` read through the core's bounded JSON layer: ``(value, None)``, or ``(None,
    why)`` in a few words when it is not plain RFC 8259 JSON (too large, not UTF-8, not JSON,
    ``NaN``/``Infinity``) or cannot be read."""
    try:
        raw = read_bounded(path)
    except InputTooLarge as exc:
        return None, str(exc)
    except OSError as exc:
        return None, f"cannot read: {exc.strerror or exc}"
    problems, text = decode_text(raw)
    if not problems:
        value = _plain(text)
        if value is not NOT_JSON:
            return value, None
        value, problems = parse_json(text)  # the core's verdict (and its words)
        if value is not NOT_JSON and not any(p.severity == "error" for p in problems):
            return value, None
    first = next((p for p in problems if p.severity == "error"), problems[0])
    return None, f"not JSON ({first.message})"


class _NotPlain(Exception):
    pass


def _refuse(name: str) -> float:
    raise _NotPlain(name)


def _plain(text: str) -> Any:
    """The value of ``text`` when the core's :func:`~terrainkit._json.parse_json` would take it
    without an error, else ``NOT_JSON`` (the core then decides and words it). The shortcut a
    folder of thousands of run files needs: no ``NaN``/``Infinity`` (refused here), no ``\\u``
    escape (a lone surrogate is the core's to judge), nothing the C scanner refuses; repeated
    keys, which the core only warns of, keep the last value as there."""
    if "\\u" in text:
        return NOT_JSON
    try:
        return json.loads(text, parse_constant=_refuse)
    except (_NotPlain, ValueError, RecursionError):
        return NOT_JSON


def read_json(path: Path) -> Any:
    """:func:`load_json`, raising its one line.

    Raises
    ------
    StudyConfigError
        ``path: why`` (the file is not plain JSON, or cannot be read).
    """
    value, wrong = load_json(path)
    if wrong is not None:
        raise StudyConfigError(f"{path}: {wrong}")
    return value


def dumps(value: Any, **options: Any) -> str:
    """RFC 8259 JSON (a non-finite number is null, never NaN or Infinity), one line ending."""
    return dumps_plain(value, **options)[0]


def dumps_plain(value: Any, **options: Any) -> tuple[str, bool]:
    """:func:`dumps` of ``value``, and whether ``value`` was plain JSON data as it stood.

    A run's record is plain JSON data already (the worker builds it of Python numbers and
    strings): json's C encoder writes it as it stands, the same text that walking it through
    plain_json first gives, at a fraction of the cost.
    """
    try:
        return json.dumps(value, allow_nan=False, **options) + "\n", True
    except (TypeError, ValueError):  # NumPy scalars, pandas' NA, non-finite numbers
        return json.dumps(plain_json(value), allow_nan=False, **options) + "\n", False


def json_or_none(path: Path) -> Any:
    """:func:`load_json`'s value, None when the file is not plain JSON."""
    return load_json(path)[0]
