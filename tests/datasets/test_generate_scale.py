"""``generate --count`` at scale (issue 18 item 4): the same bytes as before it was made
parallel, whatever the workers; files written whole; --format json; every parameter under a
limit (issue 22 item 4), as real processes."""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from terrainkit.classify import survey
from terrainkit.errors import OutputError
from terrainkit.generate import COUNT_KEYS, dumps_terrain, generate_terrain, generate_terrains
from terrainkit.generate._write import BatchWriter
from terrainkit.io import load_terrain
from terrainkit.limits import LIMITS
from terrainkit.robot import Robot
from tests.core.cli_checks import one_process_error_line

ROOT = Path(__file__).resolve().parents[2]
BEFORE = Path(__file__).with_name("generated_before.sha256")
RANGES = ["--small-left", "0-6", "--large-left", "0-2", "--small-right", "0-6"]
RANGES += ["--large-right", "0-2", "--shapes", "any", "--seed", "2026"]


def run(*args: str | Path, env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    """``python -m terrainkit ARGS`` as a real process, from the repository root."""
    return subprocess.run(
        [sys.executable, "-m", "terrainkit", *map(str, args)],
        capture_output=True,
        cwd=ROOT,
        env={**os.environ, "PYTHONPATH": str(ROOT), **(env or {})},
        timeout=300,
        check=False,
    )


def digests(folder: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.iterdir())}


def before() -> dict[str, str]:
    rows = [line.split() for line in BEFORE.read_text().splitlines() if not line.startswith("#")]
    return {name: digest for digest, name in rows}


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_the_same_bytes_as_before_whatever_the_workers(tmp_path: Path, jobs: str) -> None:
    # 120 terrains of the 1,000 written before generate drew in parallel (terrain k depends
    # on the k-th child seed alone, and the names have four digits either way)
    proc = run("generate", "--count", "120", "-o", tmp_path / "set", "-j", jobs, *RANGES)
    assert proc.returncode == 0, proc.stderr
    assert digests(tmp_path / "set") == before()


def test_the_command_writes_what_the_library_yields(tmp_path: Path) -> None:
    counts = {"small_left": (0, 3), "large_right": (0, 1)}
    proc = run(
        "generate", "--count", "70", "-o", tmp_path / "set", "--small-left", "0-3",
        "--large-right", "0-1", "--seed", "11", "--shapes", "convex", "-j", "2",
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    expected = generate_terrains(70, counts=counts, seed=11, shapes="convex")
    for number, data in enumerate(expected, start=1):
        written = (tmp_path / "set" / f"terrain-{number:04d}.geojson").read_text("utf-8")
        assert written == dumps_terrain(data)
    assert not [p for p in (tmp_path / "set").iterdir() if p.name.startswith(".tk-")]


def test_json_summary_names_each_file_its_seed_and_counts(tmp_path: Path) -> None:
    proc = run(
        "generate", "--count", "5", "-o", tmp_path / "set", "--small-left", "0-2",
        "--large-left", "1", "--seed", "5", "--format", "json",
    )  # fmt: skip
    assert proc.returncode == 0 and proc.stderr == b""
    summary = json.loads(proc.stdout)
    assert summary["terrains"] == 5 and summary["seed"] == 5
    assert summary["requested"] == {
        "small_left": [0, 2], "large_left": 1, "small_right": 0, "large_right": 0,
    }  # fmt: skip
    assert [Path(f["path"]).name for f in summary["files"]] == [
        f"terrain-{k:04d}.geojson" for k in range(1, 6)
    ]
    for number, entry in enumerate(summary["files"]):
        path = Path(entry["path"])
        # the seed is the file's: its child sequence draws the counts, then the terrain
        seed = entry["seed"]
        assert seed == {"entropy": 5, "spawn_key": [number]}
        rng = np.random.default_rng(np.random.SeedSequence(5, spawn_key=tuple(seed["spawn_key"])))
        small = int(rng.integers(0, 3))
        again = generate_terrain(small_left=small, large_left=1, seed=rng)
        assert path.read_text("utf-8") == dumps_terrain(again)
        # and the counts are what the classification of the written file says
        result = survey(load_terrain(path), Robot()).classify(140)
        assert entry["counts"] == {key: result.counts[key] for key in COUNT_KEYS}


def test_json_summary_of_one_file(tmp_path: Path) -> None:
    proc = run("generate", "-o", tmp_path / "t.geojson", "--small-right", "2", "--seed", "3",
               "--format", "json")  # fmt: skip
    summary = json.loads(proc.stdout)
    (entry,) = summary["files"]
    assert entry["path"] == str(tmp_path / "t.geojson") and entry["counts"]["small_right"] == 2
    assert (tmp_path / "t.geojson").read_text("utf-8") == dumps_terrain(
        generate_terrain(small_right=2, seed=np.random.SeedSequence(3, spawn_key=(0,)))
    )


@pytest.mark.parametrize(
    "args, words",
    [
        (["--distance", "1e308", "--small-left", "1"], "over the generate-distance limit"),
        (["--distance", "1e308"], "over the generate-distance limit"),
        (["--distance", "1e308", "--count", "3"], "over the generate-distance limit"),
        (["--distance", "nan"], "--distance must be a float in [0, inf)"),
        (["--small-left", "600", "--small-right", "0-401"], "over the generate-obstacles limit"),
        (["--seed", str(2**128)], "over the generate-seed limit"),
        (["--format", "json", "-o", "-"], "the terrain goes to standard output"),
    ],
)
def test_refused_in_one_line(tmp_path: Path, args: list[str], words: str) -> None:
    out = ["-o", str(tmp_path / ("set" if "--count" in args else "t.geojson"))]
    out = [] if "-o" in args else out
    line = one_process_error_line(run("generate", *out, *args))
    assert line.startswith("terrainkit: error: ") and words in line, line
    assert not list(tmp_path.iterdir())


def test_the_obstacle_limit_is_raised_by_its_variable(tmp_path: Path) -> None:
    env = {LIMITS["generate-obstacles"].env: "3"}
    line = one_process_error_line(
        run(
            "generate",
            "-o",
            tmp_path / "t.geojson",
            "--small-left",
            "2",
            "--small-right",
            "0-2",
            env=env,
        )
    )
    assert "4 obstacles: over the generate-obstacles limit of 3 obstacles" in line
    ok = run("generate", "-o", tmp_path / "t.geojson", "--small-left", "3", env=env)
    assert ok.returncode == 0, ok.stderr


def test_the_library_checks_the_limits_too() -> None:
    from terrainkit.errors import ParameterError

    with pytest.raises(ParameterError, match="generate-distance"):
        generate_terrain(distance=1e308)
    with pytest.raises(ParameterError, match="generate-obstacles"):
        next(generate_terrains(1, counts={"small_left": (0, 1001)}, distance=1e5))


def test_batch_writer_files_are_whole_and_an_interruption_leaves_none_partial(
    tmp_path: Path,
) -> None:
    with BatchWriter(files=3, seconds=3600) as writer:
        for k in range(7):
            writer.write(tmp_path / f"{k}.txt", f"{k}" * 1000)
            # flushed three at a time: the files of a full batch are there, whole
            assert len(list(tmp_path.glob("*.txt"))) == (k + 1) // 3 * 3
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"{k}.txt" for k in range(7)]
    assert all(p.read_text() == p.stem * 1000 for p in tmp_path.iterdir())
    other = tmp_path / "other"
    with pytest.raises(KeyboardInterrupt), BatchWriter() as writer:
        writer.write(other / "a.txt", "a")
        raise KeyboardInterrupt
    assert list(other.iterdir()) == []  # neither the file nor its temporary copy


def test_batch_writer_refuses_a_folder_and_streams_into_a_fifo(tmp_path: Path) -> None:
    (tmp_path / "dir.txt").mkdir()
    with pytest.raises(OutputError, match="is a directory"), BatchWriter() as writer:
        writer.write(tmp_path / "dir.txt", "x")
    fifo = tmp_path / "fifo.txt"
    os.mkfifo(fifo)
    reader = subprocess.Popen(["cat", str(fifo)], stdout=subprocess.PIPE)
    with BatchWriter() as writer:
        writer.write(fifo, "through the pipe")
    assert reader.communicate(timeout=10)[0] == b"through the pipe"
    assert fifo.exists() and not fifo.is_file()


def test_batch_writer_flushes_a_slow_batch_at_the_next_file(tmp_path: Path) -> None:
    with BatchWriter(files=1000, seconds=0.0) as writer:
        writer.write(tmp_path / "a.txt", "a")
        assert (tmp_path / "a.txt").read_text() == "a"  # half a second is 0 here


def children_of(pid: int) -> set[int]:
    found = set()
    for task in Path(f"/proc/{pid}/task").iterdir():
        found |= {int(c) for c in (task / "children").read_text().split()}
    return found


@pytest.mark.skipif(not Path("/proc/self/task").exists(), reason="needs Linux /proc")
def test_workers_end_with_a_killed_parent(tmp_path: Path) -> None:
    out = tmp_path / "many"
    proc = subprocess.Popen(
        [sys.executable, "-m", "terrainkit", "generate", "-o", str(out), "--count", "100000",
         "-j", "2", "--seed", "1"],
        cwd=ROOT,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and len(list(out.glob("*.geojson"))) < 3:
            time.sleep(0.2)
        workers = children_of(proc.pid)
        assert len(list(out.glob("*.geojson"))) >= 3 and workers
    finally:
        proc.kill()
        proc.wait()
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and any(Path(f"/proc/{w}").exists() for w in workers):
        time.sleep(0.1)
    alive = [w for w in workers if Path(f"/proc/{w}").exists()]
    for pid in alive:  # do not leave them behind even when the test fails
        os.kill(pid, 9)
    assert alive == []


@pytest.mark.parametrize("delay", [0.0, 0.13, 0.37])
def test_ctrl_c_leaves_whole_files_only(tmp_path: Path, delay: float) -> None:
    out = tmp_path / "many"
    proc = subprocess.Popen(
        [sys.executable, "-m", "terrainkit", "generate", "-o", str(out), "--count", "100000",
         "--seed", "3", "--small-left", "0-2"],
        cwd=ROOT,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and len(list(out.glob("*.geojson"))) < 3:
            time.sleep(0.05)
        time.sleep(delay)
        proc.send_signal(signal.SIGINT)
        stderr = proc.communicate(timeout=60)[1].decode()
    finally:
        proc.kill()
        proc.wait()
    assert "Traceback" not in stderr and proc.returncode != 0
    assert list(out.glob(".tk-*")) == []  # no temporary file left
    written = sorted(out.glob("*.geojson"))
    assert written == [out / f"terrain-{k:06d}.geojson" for k in range(1, len(written) + 1)]
    expected = generate_terrains(len(written), counts={"small_left": (0, 2)}, seed=3)
    for path, data in zip(written, expected, strict=True):  # each file whole
        assert path.read_text("utf-8") == dumps_terrain(data)
