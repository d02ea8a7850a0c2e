"""Fuzzing the study folder and the study file as a stranger would write them (issue 22 item 8,
the study's surface): links, special and sparse files, truncated and junk JSON, edited members;
generated study TOML with sets and globs over a tree with link loops.

Each example is a command's verdict: exit 0, 1 or 2, and when not 0 one line, never a traceback;
and nothing outside the folder changes. Crashes found are kept as explicit tests in
test_strangers.py (the process-level cases)."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import stat
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from planner.study.config import load_study
from terrainkit.errors import StudyConfigError

TINY = """
[study]
terrains = ["terrains/paper-1.geojson"]
actions = [3]
evaluators = ["tripod"]
"""

#: The files and folders of a finished tiny study a stranger may change.
TARGETS = (
    "study.json",
    "results.csv",
    "complexity.csv",
    "runs/*__tripod__*.json",
    "runs/*__optimal__*.json",
    "terrains/paper-1.geojson",
    "runs",
    "terrains",
    ".terrainkit.lock",
)
_JSON_VALUES = st.recursive(
    st.none() | st.booleans() | st.integers(-(10**20), 10**20) | st.floats() | st.text(max_size=8),
    lambda inner: (
        st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=5), inner, max_size=3)
    ),
    max_leaves=8,
)
DAMAGES = st.one_of(
    st.tuples(st.just("link"), st.sampled_from(["outside", "/dev/zero", "dangling", "folder"])),
    st.tuples(st.just("fifo"), st.none()),
    st.tuples(st.just("sparse"), st.integers(2**26, 2**35)),
    st.tuples(st.just("truncate"), st.floats(0, 1)),
    st.tuples(st.just("junk"), st.binary(max_size=64)),
    st.tuples(st.just("member"), st.tuples(st.text(max_size=12), _JSON_VALUES)),
    st.tuples(
        st.just("cell"), st.tuples(st.integers(0, 30), st.integers(0, 3), st.text(max_size=8))
    ),
)


@pytest.fixture(scope="module")
def finished(tmp_path_factory) -> Path:
    """A finished tiny study folder (made once; each example works on a copy)."""
    from click.testing import CliRunner

    from terrainkit._data import data_path
    from terrainkit.cli import main

    base = tmp_path_factory.mktemp("finished")
    (base / "terrains").mkdir()
    shutil.copy(data_path("terrains", "paper-1.geojson"), base / "terrains")
    (base / "study.toml").write_text(TINY)
    (base / "changed.toml").write_text(TINY.replace("[3]", "[3, 4]"))
    result = CliRunner().invoke(main, ["study", str(base / "study.toml"), "-o", str(base / "out")])
    assert result.exit_code == 0, result.output
    return base


def _outside(root: Path) -> Path:
    folder = root / "outside"
    folder.mkdir(exist_ok=True)
    (folder / "precious.txt").write_text("do not touch")
    shutil.copy(root / "terrains" / "paper-1.geojson", folder / "paper-1.geojson")
    return folder


def _digests(folder: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.iterdir())}


def _damage(target: Path, kind: str, arg, outside: Path) -> None:
    """Damage ``target`` in the folder (never writing through a link the fuzzing made)."""
    is_dir = target.is_dir() and not target.is_symlink()
    content = kind in ("truncate", "junk", "member", "cell")
    if content and not is_dir and not stat.S_ISREG(target.lstat().st_mode):
        return  # a link (its content is outside), a FIFO or so: leave it be
    if content and is_dir:
        kind, arg = "link", "outside"
    if kind == "link":
        shutil.rmtree(target) if is_dir else target.unlink(missing_ok=True)
        where = {
            "outside": outside / "precious.txt" if not is_dir else outside,
            "/dev/zero": Path("/dev/zero"),
            "dangling": outside / "nothing-here",
            "folder": outside,
        }[arg]
        target.symlink_to(where)
    elif kind == "fifo":
        shutil.rmtree(target) if is_dir else target.unlink(missing_ok=True)
        os.mkfifo(target)
    elif kind == "sparse":
        shutil.rmtree(target) if is_dir else target.unlink(missing_ok=True)
        with open(target, "wb") as handle:
            handle.truncate(arg)
    elif kind == "truncate":
        data = target.read_bytes()
        target.write_bytes(data[: int(len(data) * arg)])
    elif kind == "junk":
        target.write_bytes(arg)
    elif kind == "member":
        try:
            document = json.loads(target.read_text())
        except (ValueError, UnicodeDecodeError):
            return
        if isinstance(document, dict):
            key, value = arg
            holder = document
            if isinstance(document.get("result"), dict) and key not in document:
                holder = document["result"]  # a run file's result member
            keys = sorted(holder)
            holder[keys[len(key) % len(keys)] if keys and key not in holder else key] = value
            target.write_text(json.dumps(document))
    elif kind == "cell":
        lines = target.read_bytes().decode("utf-8", "replace").splitlines()
        row, column, text = arg
        if lines:
            cells = lines[row % len(lines)].split(",")
            cells[column % len(cells)] = text.replace("\n", " ")
            lines[row % len(lines)] = ",".join(cells)
            target.write_text("\n".join(lines) + "\n")


def _verdict(result) -> None:
    assert result.exit_code in (0, 1, 2), (result.exit_code, result.output)
    if result.exit_code:
        lines = result.stderr.splitlines()
        assert "Traceback" not in result.stderr
        assert len([line for line in lines if line.startswith("terrainkit: error: ")]) == 1, lines
        assert lines[-1].startswith("terrainkit: error: "), lines


@settings(
    max_examples=80,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(
    damages=st.lists(st.tuples(st.sampled_from(TARGETS), DAMAGES), min_size=1, max_size=3),
    command=st.sampled_from(["report", "resume", "force"]),
)
def test_a_fuzzed_study_folder_never_crashes_nor_reaches_outside(
    cli, finished: Path, tmp_path_factory, damages, command: str
) -> None:
    root = tmp_path_factory.mktemp("stranger")
    shutil.copytree(finished, root, dirs_exist_ok=True)
    out = root / "out"
    outside = _outside(root)
    for pattern, (kind, arg) in damages:
        if any((out / part).is_symlink() for part in ("runs", "terrains")) and "/" in pattern:
            continue  # its folder is a link now: the file would be outside
        found = sorted(out.glob(pattern)) or [out / pattern.split("/")[0]]
        if not os.path.lexists(found[0]) and kind not in ("link", "fifo", "sparse"):
            continue
        _damage(found[0], kind, arg, outside)
    before = _digests(outside)
    if command == "report":
        result = cli("report", out, "-o", root / "page.html")
    elif command == "resume":
        result = cli("study", root / "study.toml", "-o", out, "--workers", "1")
    else:
        result = cli("study", root / "changed.toml", "-o", out, "--force", "--workers", "1")
    _verdict(result)
    assert _digests(outside) == before  # nothing outside read-written or removed


# --------------------------------------------------------------------------------------------
# Generated study files: sets and globs


_NAME_PARTS = st.sampled_from(["*", "**", "?", "[ab]", "[", "a", "maps", "loop", "..", ".hidden"])
_GLOBS = st.lists(_NAME_PARTS, min_size=1, max_size=5).map("/".join) | st.text(max_size=12)
_SET_VALUES = st.one_of(
    st.integers(-2, 5),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=5),
    st.lists(st.integers(-1, 12), max_size=3),
    st.booleans(),
)
_SET_KEYS = st.sampled_from(
    ["name", "count", "seed", "distance", "shapes", "small_left", "large_right", "bogus"]
)


def _toml(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return {"nan": "nan", "inf": "inf", "-inf": "-inf"}.get(repr(value), repr(value))
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return json.dumps(value)


@pytest.fixture(scope="module")
def tree(tmp_path_factory) -> Path:
    """A study folder with maps, a link loop and a link to a link."""
    from terrainkit._data import data_path

    base = tmp_path_factory.mktemp("tree")
    maps = base / "maps" / "a"
    maps.mkdir(parents=True)
    shutil.copy(data_path("terrains", "paper-1.geojson"), maps)
    (base / "maps" / "loop").symlink_to(base / "maps", target_is_directory=True)
    (maps / "up").symlink_to(base, target_is_directory=True)
    (base / "maps" / ".hidden").mkdir()
    return base


@settings(max_examples=60, deadline=None)
@given(
    globs=st.lists(_GLOBS, min_size=0, max_size=3),
    sets=st.lists(st.dictionaries(_SET_KEYS, _SET_VALUES, max_size=4), max_size=2),
)
def test_generated_study_files_with_sets_and_globs_plan_or_refuse(tree: Path, globs, sets) -> None:
    text = '[study]\nactions = [3]\nevaluators = ["tripod"]\n'
    if globs:
        text += f"terrains = {_toml(globs)}\n"
    for entry in sets:
        text += "[[study.generated]]\n" + "".join(f"{k} = {_toml(v)}\n" for k, v in entry.items())
    path = tree / "fuzz.toml"
    path.write_text(text, encoding="utf-8", errors="surrogateescape")
    try:
        study = load_study(path)
    except StudyConfigError as exc:
        assert "\n" not in str(exc) and str(exc).startswith(str(path))
        return
    # planning ended (a link loop is not entered); every match a file, each once
    assert all(terrain.is_file() for terrain in study.terrains)
    assert len(set(study.terrains)) == len(study.terrains)
