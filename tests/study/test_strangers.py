"""A study folder from a stranger (issue 22 items 1 and 6): links, special and sparse files,
tampered tables, names a stranger added to study.json — as real processes, each within a time
and memory bound: exit 1 or 2, one line on stderr, no traceback, and nothing outside the
folder read, written or removed."""

from __future__ import annotations

import hashlib
import json
import os
import resource
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from planner.study.results import read_results

ROOT = Path(__file__).resolve().parents[2]
#: The address space a hostile case may take (RLIMIT_AS): a sparse 20 GB file read whole, or
#: /dev/zero read for ever, would pass it at once.
MEMORY = 3 * 2**30
#: Seconds a hostile case may take (a FIFO read would block for ever).
TIMEOUT = 120
TINY = """
[study]
terrains = ["terrains/paper-1.geojson"]
actions = [3]
evaluators = ["tripod"]
"""


def _bounded() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY, MEMORY))


def run(*args: str | Path, env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    """``python -m terrainkit ARGS`` as a real process, bounded in time and memory."""
    return subprocess.run(
        [sys.executable, "-m", "terrainkit", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
        preexec_fn=_bounded,
        cwd=ROOT,
        env={**os.environ, "PYTHONPATH": str(ROOT), **(env or {})},
        check=False,
    )


def one_line(done: subprocess.CompletedProcess, codes: tuple[int, ...] = (2,)) -> str:
    """The one stderr line of a refused command (exit in ``codes``, no traceback)."""
    assert done.returncode in codes, (done.returncode, done.stderr)
    assert "Traceback" not in done.stderr
    lines = done.stderr.splitlines()
    assert len(lines) == 1, lines
    assert lines[0].startswith("terrainkit: error: ")
    return lines[0]


def snapshot(folder: Path) -> dict[str, str]:
    """Every file under ``folder`` (not following links) -> the SHA-256 of its bytes."""
    found = {}
    for path in sorted(folder.rglob("*")):
        if path.is_symlink():
            found[str(path.relative_to(folder))] = "link -> " + os.readlink(path)
        elif path.is_file():
            found[str(path.relative_to(folder))] = hashlib.sha256(path.read_bytes()).hexdigest()
    return found


@pytest.fixture
def user(tmp_path: Path) -> Path:
    """A user's own folder of maps, outside any study folder."""
    folder = tmp_path / "my-maps"
    folder.mkdir()
    source = ROOT / "data" / "terrains" / "paper-2.geojson"
    for name in ("paper-1.geojson", "precious.geojson", "notes.txt"):
        shutil.copy(source, folder / name)
    return folder


@pytest.fixture
def done(cli, write_study, tmp_path: Path) -> tuple[Path, Path, Path]:
    """A finished tiny study: (its file, a changed study file, its folder)."""
    path = write_study(TINY)
    changed = write_study(TINY.replace("[3]", "[3, 4]"), "changed.toml")
    out = tmp_path / "out"
    assert cli("study", path, "-o", out).exit_code == 0
    return path, changed, out


# --------------------------------------------------------------------------------------------
# --force deletes nothing outside the folder


def test_force_with_terrains_a_link_to_a_user_folder_deletes_nothing(done, user) -> None:
    _, changed, out = done
    before = snapshot(user)
    shutil.rmtree(out / "terrains")
    (out / "terrains").symlink_to(user, target_is_directory=True)
    line = one_line(run("study", changed, "-o", out, "--force"))
    assert f"{out / 'terrains'}: is a symbolic link" in line
    assert snapshot(user) == before  # nothing removed, nothing written through the link
    assert (out / "study.json").is_file()  # refused before anything of the folder went


def test_force_with_runs_a_link_to_a_user_folder_deletes_nothing(done, user) -> None:
    _, changed, out = done
    for run_file in (out / "runs").iterdir():  # the user's folder holds the study's run files
        shutil.copy(run_file, user / run_file.name)
    before = snapshot(user)
    shutil.rmtree(out / "runs")
    (out / "runs").symlink_to(user, target_is_directory=True)
    assert "runs: is a symbolic link" in one_line(run("study", changed, "-o", out, "--force"))
    assert snapshot(user) == before


def test_force_with_files_that_are_links_deletes_nothing_outside(done, user) -> None:
    _, changed, out = done
    before = snapshot(user)
    for name in ("results.csv", "complexity.csv"):
        (out / name).unlink()
        (out / name).symlink_to(user / "notes.txt")
    copy = out / "terrains" / "paper-1.geojson"
    copy.unlink()
    copy.symlink_to(user / "paper-1.geojson")
    line = one_line(run("study", changed, "-o", out, "--force"))
    assert "is a symbolic link" in line
    assert snapshot(user) == before
    assert copy.is_symlink()  # the link itself is left too: the study did not write it


def test_names_a_stranger_adds_to_study_json_are_not_deleted(done, tmp_path: Path) -> None:
    _, changed, out = done
    mine = out / "terrains" / "mine.geojson"
    mine.write_text('{"my": "own map"}')
    outside = tmp_path / "outside.txt"
    outside.write_text("keep")
    meta = json.loads((out / "study.json").read_text())
    meta["files"] += ["terrains/mine.geojson", "../outside.txt", str(outside), "runs/../../x"]
    meta["written"]["terrains/mine.geojson"] = "0" * 64  # not the hash of its bytes
    (out / "study.json").write_text(json.dumps(meta))
    result = run("study", changed, "-o", out, "--force")
    assert result.returncode == 0, result.stderr
    assert mine.read_text() == '{"my": "own map"}' and outside.read_text() == "keep"


def test_a_recorded_file_goes_only_while_its_bytes_are_what_the_study_wrote(done) -> None:
    """The hash check is what decides: the same copy goes when unchanged, stays when edited."""
    path, changed, out = done
    copy = out / "terrains" / "paper-1.geojson"
    assert (
        json.loads((out / "study.json").read_text())["written"]["terrains/paper-1.geojson"]
        == hashlib.sha256(copy.read_bytes()).hexdigest()
    )
    edited = copy.read_bytes().replace(b'"kind"', b'"kind" ', 1)
    copy.write_bytes(edited)
    line = one_line(run("study", changed, "-o", out, "--force"))
    assert "terrains/paper-1.geojson: is in the way" in line and copy.read_bytes() == edited
    copy.unlink()
    assert run("study", path, "-o", out, "--force").returncode == 0  # rewritten by the study
    result = run("study", changed, "-o", out, "--force")  # now unchanged: removed, replaced
    assert result.returncode == 0, result.stderr
    assert json.loads((out / "study.json").read_text())["config"]["actions"] == [3, 4]


def test_resume_never_writes_through_a_link(done, user) -> None:
    path, _, out = done
    before = snapshot(user)
    run_file = sorted((out / "runs").glob("*.json"))[0]
    run_file.unlink()
    run_file.symlink_to(user / "notes.txt")  # a stored run replaced by a link to a user file
    line = one_line(run("study", path, "-o", out))
    assert f"{run_file}: is a symbolic link" in line
    assert snapshot(user) == before


def test_a_lock_file_linked_to_a_user_file_is_not_truncated(done, user) -> None:
    path, _, out = done
    before = snapshot(user)
    lock = out / ".terrainkit.lock"
    lock.unlink(missing_ok=True)
    lock.symlink_to(user / "precious.geojson")
    assert ".terrainkit.lock: is a symbolic link" in one_line(run("study", path, "-o", out))
    assert snapshot(user) == before


# --------------------------------------------------------------------------------------------
# Special and sparse files, junk JSON: refused quickly, in one line, by study and by report


def _sparse(path: Path, size: int = 20 * 2**30) -> None:
    path.unlink(missing_ok=True)
    with open(path, "wb") as handle:
        handle.truncate(size)


def _fifo(path: Path) -> None:
    path.unlink(missing_ok=True)
    os.mkfifo(path)


def _dev_zero(path: Path) -> None:
    path.unlink(missing_ok=True)
    path.symlink_to("/dev/zero")


def _truncated(path: Path) -> None:
    path.write_bytes(path.read_bytes()[: len(path.read_bytes()) // 2])


def _junk(path: Path) -> None:
    path.write_bytes(b"\xff\xfe{not json at all")


_RUN = "runs/*.json"
_COPY = "terrains/paper-1.geojson"


@pytest.mark.parametrize(
    ("relative", "damage", "says"),
    [
        ("study.json", _sparse, "larger than the limit of 67,108,864 bytes (input-bytes"),
        ("results.csv", _sparse, "larger than the limit"),
        (_RUN, _sparse, "larger than the limit"),
        (_COPY, _sparse, "larger than the limit"),
        ("study.json", _fifo, "it is a FIFO"),
        ("results.csv", _fifo, "it is a FIFO"),
        (_RUN, _fifo, "it is a FIFO"),
        (_COPY, _fifo, "it is a FIFO"),
        (_COPY, _dev_zero, "not a file a study writes: it is a symbolic link"),
        ("results.csv", _dev_zero, "not a file a study writes: it is a symbolic link"),
        ("study.json", _truncated, "study.json: not JSON"),
        ("study.json", _junk, "study.json: not JSON"),
        (_RUN, _truncated, "no whole run"),
    ],
)
def test_report_on_a_hostile_folder_file(done, relative: str, damage, says: str) -> None:
    _, _, out = done
    target = sorted(out.glob(relative))[0]
    damage(target)
    assert says in one_line(run("report", out, "-o", out.parent / "page.html"))


@pytest.mark.parametrize("damage", [_sparse, _fifo, _dev_zero])
@pytest.mark.parametrize("relative", ["study.json", _COPY, "results.csv"])
def test_resume_on_a_hostile_folder_file(done, relative: str, damage) -> None:
    path, _, out = done
    damage(out / relative)
    result = run("study", path, "-o", out)
    if relative == "results.csv" and damage is _sparse:  # a regular file: written again
        assert result.returncode == 0, result.stderr
        assert len(read_results(out)) == 2
        return
    assert str(out / relative) in one_line(result)


@pytest.mark.parametrize("damage", [_sparse, _fifo, _dev_zero, _junk])
def test_a_hostile_run_file_is_run_again_on_resume(done, damage) -> None:
    path, _, out = done
    target = sorted((out / "runs").glob("*.json"))[0]
    damage(target)
    result = run("study", path, "-o", out)
    if damage in (_fifo, _dev_zero):  # not a file the study can replace: refused
        assert str(target) in one_line(result)
        return
    assert result.returncode == 0, result.stderr
    assert "Traceback" not in result.stderr and "running it again" in result.stderr
    assert target.stat().st_size < 10**6 and json.loads(target.read_text())["result"]


# --------------------------------------------------------------------------------------------
# Tables no study could have written


def _edit(out: Path, change) -> None:
    frame = pd.read_csv(out / "results.csv", dtype=str, keep_default_na=False)
    frame = change(frame)
    frame.to_csv(out / "results.csv", index=False)


def _tripod(frame: pd.DataFrame) -> pd.Series:
    return frame["evaluator"] == "tripod"


@pytest.mark.parametrize(
    ("change", "says"),
    [
        (  # a distance far beyond the optimum (its advances changed with it)
            lambda f: f.assign(
                distance=f["distance"].where(~_tripod(f), "9999.0"),
                advances=f["advances"].where(~_tripod(f), "0.0,0.0,9999.0"),
            ),
            "9999 mm is beyond the exact optimum of its cell (24 mm",
        ),
        (
            lambda f: f.assign(distance=f["distance"].where(~_tripod(f), "23.0")),
            "23 mm is not the sum of its advances (24 mm)",
        ),
        (
            lambda f: f.assign(actions=f["actions"].where(~_tripod(f), "R1+R2,L1,L2")),
            "action 1 (R1+R2) is not a legal action of the study's robot",
        ),
        (
            lambda f: f.assign(terrain=f["terrain"].where(~_tripod(f), "elsewhere")),
            "'elsewhere' is not one of the study's terrains in study.json",
        ),
        (lambda f: f[~_tripod(f)], "no row for the run of terrain 'paper-1', evaluator 'tripod'"),
        (
            lambda f: f.assign(
                distance=f["distance"].where(~_tripod(f), "12.0"),
                advances=f["advances"].where(~_tripod(f), "0.0,0.0,12.0"),
            ),
            "12 mm where its run file records 24 mm",
        ),
        (
            lambda f: f.assign(optimal_distance="30.0"),
            "30 mm where the optimal run of terrain 'paper-1', m 3 walked 24 mm",
        ),
    ],
)
def test_report_refuses_results_no_study_wrote(done, change, says: str) -> None:
    _, _, out = done
    _edit(out, change)
    assert says in one_line(run("report", out, "-o", out.parent / "page.html"))


def test_report_refuses_a_run_file_that_disagrees_with_its_row(done) -> None:
    _, _, out = done
    frame = read_results(out)
    assert list(frame["distance"]) == [24.0, 24.0]  # the flat paper-1: 12 (m - 1) mm
    target = next(p for p in (out / "runs").glob("*.json") if "__tripod__" in p.name)
    record = json.loads(target.read_text())
    record["result"]["seed"] += 1
    target.write_text(json.dumps(record))
    line = one_line(run("report", out, "-o", out.parent / "page.html"))
    assert "column 'seed'" in line and "where its run file records" in line


# --------------------------------------------------------------------------------------------
# Study files: globs, NUL, terrains read as classify reads them


def test_a_glob_does_not_follow_a_link_loop(study_dir: Path, write_study) -> None:
    maps = study_dir / "maps" / "deep"
    maps.mkdir(parents=True)
    shutil.copy(study_dir / "terrains" / "paper-1.geojson", maps)
    (maps / "loop").symlink_to(study_dir / "maps", target_is_directory=True)
    (study_dir / "maps" / "self").symlink_to(".", target_is_directory=True)
    path = write_study(TINY.replace('"terrains/paper-1.geojson"', '"maps/**/*.geojson"'))
    out = study_dir.parent / "out"
    result = run("study", path, "-o", out)
    assert result.returncode == 0, result.stderr
    assert set(read_results(out)["terrain"]) == {"paper-1"}  # found once, at maps/deep


def test_a_glob_is_bounded_by_the_study_glob_limit(study_dir: Path, write_study) -> None:
    many = study_dir / "many"
    many.mkdir()
    for index in range(30):
        (many / f"f{index}.txt").write_text("x")
    path = write_study(TINY.replace('"terrains/paper-1.geojson"', '"many/**/*.geojson"'))
    line = one_line(run("study", path, "-o", study_dir / "o", env={"TERRAINKIT_MAX_GLOB": "20"}))
    assert "visits more than 20 folder entries (the study-glob limit)" in line
    assert "TERRAINKIT_MAX_GLOB" in line


@pytest.mark.parametrize("key", ["terrains", "robot"])
def test_a_nul_in_a_study_path_is_one_line(write_study, study_dir: Path, key: str) -> None:
    text = (
        TINY + 'robot = "robot\\u0000.toml"\n'
        if key == "robot"
        else TINY.replace("paper-1.geojson", "paper-1\\u0000.geojson")
    )
    line = one_line(run("study", write_study(text), "-o", study_dir / "o"))
    assert f"study.{key}" in line and "holds a NUL character" in line


def test_a_terrain_over_the_input_limit_gets_classifys_line(study_dir: Path, write_study) -> None:
    """The 70 MB map of the issue, scaled down: a limit of 8,000 bytes, a map of 9,000 (padded
    with the blanks JSON allows), the robot and study files well under it."""
    env = {"TERRAINKIT_MAX_INPUT_BYTES": "8000"}
    terrain = study_dir / "terrains" / "paper-1.geojson"
    terrain.write_bytes(terrain.read_bytes().rstrip() + b" " * 9000)
    classify = run("classify", terrain, env=env)
    study = run("study", write_study(TINY), "-o", study_dir / "o", env=env)
    assert one_line(study) == one_line(classify)
    assert "larger than the limit of 8,000 bytes (input-bytes)" in one_line(study)


def test_a_geopackage_from_classify_is_a_study_terrain(cli, study_dir: Path, write_study) -> None:
    pytest.importorskip("pyogrio")
    gpkg = study_dir / "terrains" / "paper-3.gpkg"
    geojson = study_dir / "terrains" / "paper-3.geojson"
    assert cli("classify", geojson, "--format", "gpkg", "-o", gpkg).exit_code == 0
    outs = {}
    for source in (geojson, gpkg):
        folder = study_dir.parent / source.suffix[1:]
        text = TINY.replace("paper-1.geojson", source.name).replace("[3]", "[3, 9]")
        result = run("study", write_study(text, f"{source.suffix[1:]}.toml"), "-o", folder)
        assert result.returncode == 0, result.stderr
        outs[source.suffix] = read_results(folder).drop(columns="wall_s")
    assert outs[".gpkg"].equals(outs[".geojson"])
    assert outs[".gpkg"]["distance"].max() > 0


# --------------------------------------------------------------------------------------------
# --format json and actions.csv


def test_the_json_summary_and_the_actions_table(cli, write_study, tmp_path: Path) -> None:
    path = write_study(
        TINY.replace("[3]", "[3, 6]").replace('["tripod"]', '["tripod", "random"]') + "runs = 2\n"
    )
    out = tmp_path / "out"
    result = run("study", path, "-o", out, "--format", "json", "--actions")
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout)
    results = read_results(out)
    assert summary["runs"] == len(results) == summary["ran"] and summary["reused"] == 0
    assert summary["stuck"] == int(results["stopped_at"].notna().sum())
    assert summary["failed"] == 0 and summary["time_s"] > 0 and summary["folder"] == str(out)
    actions = pd.read_csv(out / "actions.csv")
    assert summary["action_rows"] == len(actions)
    assert list(actions.columns) == [
        "terrain",
        "evaluator",
        "m",
        "run",
        "step",
        "action",
        "advance",
        "distance",
    ]
    for row in results.itertuples():
        mine = actions[
            (actions.evaluator == row.evaluator) & (actions.m == row.m) & (actions.run == row.run)
        ]
        assert ",".join(mine["action"]) == row.actions
        assert list(mine["step"]) == list(range(1, len(row.actions.split(",")) + 1))
        assert mine["advance"].sum() == pytest.approx(row.distance)
        assert mine["distance"].iloc[-1] == pytest.approx(row.distance)
    # on demand: removed, then written again from the stored runs
    (out / "actions.csv").unlink()
    again = run("study", path, "-o", out, "--format", "json", "--actions")
    assert json.loads(again.stdout)["ran"] == 0
    assert pd.read_csv(out / "actions.csv").equals(actions)
    assert "actions.csv" in json.loads((out / "study.json").read_text())["written"]


def test_force_on_a_folder_from_before_the_hashes(cli, write_study, tmp_path: Path) -> None:
    """A folder written before study.json recorded 'written': its copies go by what the study
    writes there (a generated terrain by the SHA-256 its config records), a user's file stays."""
    text = '[study]\nactions = [3]\nevaluators = ["tripod"]\n'
    text += "[[study.generated]]\nname = 'g'\ncount = 2\nseed = 5\nsmall_left = [0, 2]\n"
    out = tmp_path / "out"
    assert cli("study", write_study(text), "-o", out).exit_code == 0
    meta = json.loads((out / "study.json").read_text())
    generated = sorted((out / "terrains" / "generated").iterdir())
    assert [t["sha256"] for t in meta["config"]["terrains"]] == [
        hashlib.sha256(p.read_bytes()).hexdigest() for p in generated
    ]
    del meta["written"]
    (out / "study.json").write_text(json.dumps(meta))
    mine = out / "terrains" / "generated" / "mine.geojson"
    mine.write_text("{}")
    changed = write_study(text.replace("seed = 5", "seed = 6"), "changed.toml")
    result = cli("study", changed, "-o", out, "--force")
    assert result.exit_code == 0, result.stderr
    assert mine.read_text() == "{}"
    new = json.loads((out / "study.json").read_text())
    assert (
        [t["sha256"] for t in new["config"]["terrains"]]
        == [
            hashlib.sha256(p.read_bytes()).hexdigest()
            for p in generated  # the new set's bytes
        ]
        != [t["sha256"] for t in meta["config"]["terrains"]]
    )
