"""Writing outputs: atomic files, special files, unencodable text, CSV a spreadsheet cannot run."""

from __future__ import annotations

import io
import os
import stat
import threading
from pathlib import Path

import pandas as pd
import pytest
from hypothesis import given
from hypothesis import strategies as st

from terrainkit._csv_cells import neutralise, neutralise_frame, restore, restore_frame
from terrainkit._io import write_atomic
from terrainkit.errors import OutputError

FORMULAS = ["=1+2", '=HYPERLINK("http://x","y")', "+cmd", "-2+3", "@SUM(A1)", "\tx", "\rx"]


@pytest.mark.parametrize("cell", FORMULAS)
def test_formula_cells_are_neutralised(cell: str) -> None:
    assert neutralise(cell) == "'" + cell
    assert restore(neutralise(cell)) == cell


@pytest.mark.parametrize("cell", ["-3.5", "+1e3", "-0", "12", "-inf", "rock-1", "a=b", ""])
def test_numbers_and_plain_text_are_left_alone(cell: str) -> None:
    assert neutralise(cell) == cell


@given(st.text())
def test_neutralise_round_trips_and_never_starts_a_formula(cell: str) -> None:
    out = neutralise(cell)
    assert restore(out) == cell
    if out[:1] in ("=", "+", "-", "@", "\t", "\r"):
        float(out)  # only numbers may start like a formula


def test_frames_round_trip_through_csv() -> None:
    frame = pd.DataFrame({"id": ["=1+2", "'q", "rock"], "length": [-1.5, 2.0, 3.0]})
    text = neutralise_frame(frame).to_csv(index=False)
    assert "'=1+2" in text and "-1.5" in text
    back = restore_frame(pd.read_csv(io.StringIO(text)))
    pd.testing.assert_frame_equal(back, frame)


def test_existing_directory_is_refused(tmp_path: Path) -> None:
    with pytest.raises(OutputError, match="is a directory"):
        write_atomic(tmp_path, "x")


def test_name_at_the_file_system_limit_is_written(tmp_path: Path) -> None:
    target = tmp_path / ("a" * 255)
    write_atomic(target, "x")
    assert target.read_text() == "x"
    assert [p.name for p in tmp_path.iterdir()] == [target.name]  # no temporary file left


def test_name_past_the_limit_is_one_clear_error(tmp_path: Path) -> None:
    with pytest.raises(OutputError, match="cannot write"):
        write_atomic(tmp_path / ("a" * 256), "x")


def test_fifo_is_written_as_a_stream_and_kept(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    received: list[bytes] = []
    reader = threading.Thread(target=lambda: received.append(fifo.read_bytes()))
    reader.start()
    write_atomic(fifo, "streamed")
    reader.join(timeout=10)
    assert received == [b"streamed"]
    assert stat.S_ISFIFO(fifo.stat().st_mode)


def test_lone_surrogate_is_escaped_not_a_crash(tmp_path: Path) -> None:
    target = tmp_path / "out.json"
    write_atomic(target, '{"id": "\ud800"}')
    assert target.read_bytes() == b'{"id": "\\ud800"}'  # the JSON escape of the same string


def test_existing_file_keeps_ordinary_permissions(tmp_path: Path) -> None:
    target = tmp_path / "f.txt"
    write_atomic(target, "a")
    write_atomic(target, "b")
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(target.stat().st_mode) == 0o666 & ~umask
    assert target.read_text() == "b"


# Each error its own class (issue 17 item 6): an output that cannot be written where asked is an
# OutputError, a file that is not there a TerrainFileError; neither is a ParameterError (a value
# outside its range). The command line prints the same one line and exits 2 for each.


def test_an_output_that_cannot_land_is_an_output_error(tmp_path: Path, cli) -> None:  # type: ignore[no-untyped-def]
    from terrainkit.cli._common import check_not_input
    from terrainkit.errors import ParameterError
    from terrainkit.repair import fix_targets

    source = tmp_path / "map.geojson"
    source.write_text('{"type": "FeatureCollection", "features": []}')
    with pytest.raises(OutputError, match="is an input file") as raised:
        check_not_input(source, (source,))
    assert not isinstance(raised.value, ParameterError)
    with pytest.raises(OutputError, match="would overwrite an input file") as raised:
        fix_targets([source], tmp_path)
    assert not isinstance(raised.value, ParameterError)
    folder = tmp_path / "folder"
    folder.mkdir()
    result = cli("generate", "--small-left", "1", "-o", folder)
    assert result.exit_code == 2
    assert (
        result.stderr
        == f"terrainkit: error: -o {folder}: is a folder; give a file name, or --count K\n"
    )


def test_a_missing_file_is_a_terrain_file_error(tmp_path: Path, cli) -> None:  # type: ignore[no-untyped-def]
    from terrainkit.datasets import find_terrain_files
    from terrainkit.errors import ParameterError, TerrainFileError

    missing = tmp_path / "nowhere.geojson"
    with pytest.raises(TerrainFileError) as raised:
        find_terrain_files([missing])
    assert not isinstance(raised.value, ParameterError)
    assert (str(raised.value), raised.value.code) == (
        f"{missing}: no such file or folder",
        "file-missing",
    )
    result = cli("validate", missing)
    assert (result.exit_code, result.stderr) == (
        2,
        f"terrainkit: error: {missing}: no such file or folder\n",
    )
