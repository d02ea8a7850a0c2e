"""A study judges a terrain file as ``terrainkit classify`` does: one reader, one verdict.

Each tricky file goes to both commands: a file classify refuses, study refuses with the same
one-line error; a file classify reads (with or without warnings), study reads and runs, showing
the same warnings.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from terrainkit._data import data_path

BASE = json.loads(data_path("terrains", "paper-2.geojson").read_text(encoding="utf-8"))
TEXT = json.dumps(BASE)


def _edited(edit, placeholder: str = "", value: str = "") -> bytes:
    document = json.loads(TEXT)
    edit(document["features"][1])
    text = json.dumps(document)
    return (text.replace(json.dumps(placeholder), value) if placeholder else text).encode()


def _set(key: str, value: object):
    return lambda feature: feature["properties"].__setitem__(key, value)


def _far_corner(feature: dict) -> None:
    ring = feature["geometry"]["coordinates"][0]
    ring[0][0] = ring[-1][0] = 1.7e308


CASES = {
    "bom": b"\xef\xbb\xbf" + TEXT.encode(),
    "nan-property": _edited(_set("height", "HEIGHT"), "HEIGHT", "NaN"),
    "infinity-property": _edited(_set("height", "HEIGHT"), "HEIGHT", "-Infinity"),
    "huge-integer-property": _edited(_set("note", "NOTE"), "NOTE", "9" * 5000),
    "huge-integer-height": _edited(_set("height", "HEIGHT"), "HEIGHT", "9" * 5000),
    "deep-nesting": b'{"type": "FeatureCollection", "features": [], "x": '
    + b"[" * 100_000
    + b"]" * 100_000
    + b"}",
    "extreme-coordinate": _edited(_far_corner),
    "lone-surrogate-id": _edited(lambda f: f.__setitem__("id", "LONE"), "LONE", '"\\ud800"'),
    "empty": b"",
    "not-json": b"{'type': 'FeatureCollection'}",
    "latin-1": TEXT.replace('"FeatureCollection"', '"FeatureCollection", "n": "caf\xe9"', 1).encode(
        "latin-1"
    ),
}

STUDY = """
[study]
name = "verdict"
terrains = ["terrains/tricky.geojson"]
actions = [3]
runs = 1
evaluators = ["tripod"]
"""


def _lines(stderr: str, kind: str) -> list[str]:
    return [line for line in stderr.splitlines() if line.startswith(f"terrainkit: {kind}: ")]


@pytest.mark.parametrize("case", sorted(CASES))
def test_study_gives_classify_s_verdict(case: str, cli, write_study, study_dir, tmp_path) -> None:
    terrain = (study_dir / "terrains" / "tricky.geojson").resolve()
    terrain.write_bytes(CASES[case])
    classified = cli("classify", terrain)
    studied = cli("study", write_study(STUDY), "-o", tmp_path / "out", "--workers", "1")
    assert "Traceback" not in studied.stderr
    assert studied.exit_code == classified.exit_code, (classified.stderr, studied.stderr)
    assert _lines(studied.stderr, "warning") == _lines(classified.stderr, "warning")
    if classified.exit_code == 2:
        assert _lines(studied.stderr, "error") == _lines(classified.stderr, "error")
        assert len(studied.stderr.strip().splitlines()) == 1 + len(
            _lines(studied.stderr, "warning")
        )
        assert str(terrain) in studied.stderr
    else:
        assert (tmp_path / "out" / "results.csv").is_file()


def test_the_cases_cover_both_verdicts(cli, tmp_path: Path) -> None:
    codes = set()
    for case, content in CASES.items():
        path = tmp_path / f"{case}.geojson"
        path.write_bytes(content)
        codes.add(cli("classify", path).exit_code)
    assert codes == {0, 2}
