"""Compare the ``report.json`` of two report folders: every number but the date, version and timing.

    python tools/compare_reports.py BEFORE AFTER [--ignore KEY ...]

``BEFORE`` and ``AFTER`` are study folders (or report.json files) whose reports were built by two
versions of the code, say before and after a refactor. Prints each path whose value differs
(``table3[0].cells.6.max.qlearning: 48.0 != 49.0``), at most ``--limit`` of them, and exits 1
when any does, 0 when the two are equal, 2 when a file cannot be read.

Ignored, wherever they appear: the keys of :data:`IGNORED` (the report's creation time, the
versions of the packages at the report, timings). Values are compared exactly: floats bit for
bit, lists in order.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

#: Keys whose values may differ between two builds of the same study's report.
IGNORED = frozenset({"report_created", "versions_at_report", "wall_s", "seconds", "elapsed_s"})


def _load(path: Path) -> Any:
    file = path / "report.json" if path.is_dir() else path
    try:
        return json.loads(file.read_text(encoding="utf-8"))
    except (OSError, ValueError) as error:
        raise SystemExit(f"{file}: cannot read the report's numbers ({error})") from None


def differences(a: Any, b: Any, path: str = "", ignored: frozenset[str] = IGNORED) -> Iterator[str]:
    """Every path at which ``a`` and ``b`` differ (keys of ``ignored`` skipped at any depth).

    Examples
    --------
    >>> before = {"x": [1, 2], "report_created": "12:00"}
    >>> list(differences(before, {"x": [1, 3], "report_created": "13:00"}))
    ['x[1]: 2 != 3']
    """
    if isinstance(a, dict) and isinstance(b, dict):
        for key in dict.fromkeys([*a, *b]):
            if key in ignored:
                continue
            where = f"{path}.{key}" if path else str(key)
            if key not in a or key not in b:
                yield f"{where}: only in {'after' if key not in a else 'before'}"
            else:
                yield from differences(a[key], b[key], where, ignored)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            yield f"{path}: {len(a)} items != {len(b)} items"
        for i, (x, y) in enumerate(zip(a, b, strict=False)):
            yield from differences(x, y, f"{path}[{i}]", ignored)
    elif type(a) is not type(b) or a != b:
        yield f"{path}: {a!r} != {b!r}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before", type=Path)
    parser.add_argument("after", type=Path)
    parser.add_argument("--ignore", action="append", default=[], help="another key to skip")
    parser.add_argument("--limit", type=int, default=40, help="differences printed at most")
    args = parser.parse_args(argv)
    try:
        before, after = _load(args.before), _load(args.after)
    except SystemExit as error:
        print(error, file=sys.stderr)
        return 2
    found = list(differences(before, after, ignored=IGNORED | set(args.ignore)))
    for line in found[: args.limit]:
        print(line)
    if len(found) > args.limit:
        print(f"... and {len(found) - args.limit} more")
    print(f"{args.before} vs {args.after}: " + (f"{len(found)} differences" if found else "equal"))
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
