"""Hostile outputs and texts: no command loses a file, writes non-JSON, crashes on text UTF-8
cannot hold, or writes a CSV cell a spreadsheet would run."""

from __future__ import annotations

import csv
import io
import json
import os
import threading
from pathlib import Path

import pytest

from terrainkit._csv_cells import restore
from tests.core.cli_checks import one_error_line, run

ROOT = Path(__file__).resolve().parents[2]
PAPER_2 = ROOT / "data" / "terrains" / "paper-2.geojson"
#: An id that is a formula to Excel, LibreOffice and Google Sheets.
FORMULA = '=HYPERLINK("http://x")'


def paper_2_with(tmp_path: Path, name: str = "map.geojson", **edits) -> Path:
    """Paper terrain 2 with the id rock-14 renamed and properties set on it."""
    data = json.loads(PAPER_2.read_text("utf-8"))
    for feature in data["features"]:
        if feature.get("id") == "rock-14":
            feature["id"] = edits.pop("id", "rock-14")
            feature["properties"].update(edits)
    path = tmp_path / name
    path.write_text(json.dumps(data))
    return path


# --------------------------------------------------------------------------------------------
# -o: folders, FIFOs, inputs


@pytest.mark.parametrize(
    "args",
    [
        ("classify", PAPER_2, "-o", "{dir}"),
        ("classify", PAPER_2, "--format", "json", "-o", "{dir}"),
        ("generate", "-o", "{dir}", "--seed", "1"),
    ],
)
def test_an_existing_directory_as_output_is_one_line(cli, tmp_path, args) -> None:
    folder = tmp_path / "out"
    folder.mkdir()
    line = one_error_line(cli(*[str(a).replace("{dir}", str(folder)) for a in args]))
    assert str(folder) in line
    assert list(folder.iterdir()) == []


def test_an_existing_directory_as_output_in_a_real_process(tmp_path) -> None:
    proc = run("classify", PAPER_2, "-o", tmp_path)
    stderr = proc.stderr.decode()
    assert proc.returncode == 2 and "Traceback" not in stderr
    assert stderr == f"terrainkit: error: {tmp_path}: is a directory; give a file name\n"


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
@pytest.mark.parametrize("command", ["classify", "generate"])
def test_output_onto_a_fifo_is_streamed_and_the_fifo_kept(tmp_path, command) -> None:
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    received: list[bytes] = []
    reader = threading.Thread(target=lambda: received.append(fifo.read_bytes()))
    reader.start()
    args = (
        ("classify", PAPER_2, "--format", "json", "-o", fifo)
        if command == "classify"
        else ("generate", "-o", fifo, "--seed", "3", "--small-left", "1", "--distance", "40")
    )
    proc = run(*args)
    reader.join(timeout=60)
    assert proc.returncode in (0, 1), proc.stderr
    assert fifo.is_fifo()  # not replaced by a regular file
    document = json.loads(received[0])
    assert document["type" if command == "generate" else "counts"]


def test_classify_never_writes_over_its_inputs(cli, tmp_path) -> None:
    terrain = tmp_path / "map.geojson"
    terrain.write_bytes(PAPER_2.read_bytes())
    robot = tmp_path / "robot.toml"
    robot.write_text("max_step = 12.0\n")
    link = tmp_path / "link.geojson"
    link.symlink_to(terrain)
    for target in (terrain, robot, link):
        line = one_error_line(cli("classify", terrain, "--robot", robot, "-o", target))
        assert "is an input file; refusing to overwrite it" in line
    assert terrain.read_bytes() == PAPER_2.read_bytes()
    assert robot.read_text() == "max_step = 12.0\n"


def test_generate_never_writes_over_its_robot_file(cli, tmp_path) -> None:
    robot = tmp_path / "robot.toml"
    robot.write_text("max_step = 12.0\n")
    line = one_error_line(cli("generate", "-o", robot, "--robot", robot))
    assert "is an input file" in line
    assert robot.read_text() == "max_step = 12.0\n"


# --------------------------------------------------------------------------------------------
# Standard JSON only


@pytest.mark.parametrize("fmt", ["json", "geojson"])
def test_json_output_never_holds_nan_or_infinity(cli, tmp_path, fmt) -> None:
    # 1e999 is JSON syntax for a number past a double: the reader keeps it in properties
    path = paper_2_with(tmp_path, note=123.0)
    path.write_text(path.read_text().replace('"note": 123.0', '"note": 1e999'))
    result = cli("classify", path, "--format", fmt)
    assert result.exit_code == 0, result.stderr
    assert "Infinity" not in result.stdout and "NaN" not in result.stdout
    json.loads(result.stdout, parse_constant=lambda name: pytest.fail(f"{name} written"))
    if fmt == "geojson":
        (rock,) = [f for f in json.loads(result.stdout)["features"] if f.get("id") == "rock-14"]
        assert rock["properties"]["note"] is None  # documented: non-finite -> null


def test_validate_json_is_standard_json(cli) -> None:
    result = cli("validate", PAPER_2, "--format", "json")
    json.loads(result.stdout, parse_constant=lambda name: pytest.fail(f"{name} written"))


# --------------------------------------------------------------------------------------------
# Every text survives: undecodable file names, lone surrogates


@pytest.fixture
def undecodable(tmp_path) -> Path:
    """A copy of paper terrain 2 whose file name holds the byte 0xFF (not UTF-8)."""
    name = os.fsdecode(b"map-\xff.geojson")
    path = tmp_path / name
    path.write_bytes(PAPER_2.read_bytes())
    return path


@pytest.mark.parametrize("fmt", ["table", "json", "csv", "geojson"])
def test_an_undecodable_file_name_is_escaped_on_stdout(undecodable, fmt) -> None:
    # PYTHONIOENCODING=utf-8 makes stdout strict, as in any UTF-8 locale but C.UTF-8
    proc = run("classify", undecodable, "--format", fmt, env={"PYTHONIOENCODING": "utf-8"})
    assert proc.returncode == 0, proc.stderr
    assert b"Traceback" not in proc.stderr
    if fmt == "table":
        assert proc.stdout.startswith(os.fsencode(undecodable.parent) + b"/map-\\udcff.geojson:")
    proc.stdout.decode("utf-8")  # valid UTF-8 throughout


def test_an_undecodable_file_name_is_escaped_in_o_files_and_errors(undecodable, tmp_path) -> None:
    out = tmp_path / "out.txt"
    proc = run("classify", undecodable, "-o", out, env={"PYTHONIOENCODING": "utf-8"})
    assert proc.returncode == 0
    assert b"map-\\udcff.geojson" in out.read_bytes()
    missing = tmp_path / os.fsdecode(b"gone-\xfe.geojson")
    proc = run("classify", missing, env={"PYTHONIOENCODING": "utf-8"})
    stderr = proc.stderr.decode("utf-8")
    assert proc.returncode == 2 and "Traceback" not in stderr
    assert stderr.splitlines() == [
        f"terrainkit: error: {tmp_path}/gone-\\udcfe.geojson: no such file"
    ]


def test_validate_prints_an_undecodable_file_name(undecodable) -> None:
    for fmt in ("text", "json"):
        proc = run("validate", undecodable, "--format", fmt, env={"PYTHONIOENCODING": "utf-8"})
        assert proc.returncode == 0, proc.stderr
        assert b"Traceback" not in proc.stderr
        proc.stdout.decode("utf-8")


def test_a_lone_surrogate_id_is_one_line_not_a_traceback(cli, tmp_path) -> None:
    path = paper_2_with(tmp_path, id="__ID__")
    path.write_text(path.read_text().replace('"__ID__"', '"\\ud800"'))
    for fmt in ("table", "csv", "json"):
        line = one_error_line(cli("classify", path, "--format", fmt, "-o", tmp_path / "o"))
        assert "lone UTF-16 surrogate" in line and "feature 14" in line
    assert not (tmp_path / "o").exists()


def test_the_cli_helpers_write_lone_surrogates_as_escapes(capsysbinary) -> None:
    from terrainkit.cli._common import echo

    echo("rock \ud800")
    echo("err \udcff", err=True)
    captured = capsysbinary.readouterr()
    assert captured.out == b"rock \\ud800\n"
    assert captured.err == b"err \\udcff\n"


# --------------------------------------------------------------------------------------------
# CSV that a spreadsheet cannot execute


def test_classify_csv_neutralises_a_formula_id(cli, tmp_path) -> None:
    path = paper_2_with(tmp_path, id=FORMULA)
    result = cli("classify", path, "--format", "csv")
    assert result.exit_code == 0, result.stderr
    rows = list(csv.DictReader(io.StringIO(result.stdout)))
    (row,) = [r for r in rows if "HYPERLINK" in r["ids"]]
    assert row["ids"] == "'" + FORMULA  # shown as text
    assert restore(row["ids"]) == FORMULA  # and read back exactly
    assert not any(cell.startswith(("=", "+", "@")) for r in rows for cell in r.values())
    # numbers stay numbers: the length column parses as floats, unquoted
    assert float(row["length"]) == pytest.approx(193.5 - 183.5)  # rock-14 in the left lane
    assert f",{row['length']}," in result.stdout


@pytest.mark.parametrize("start", ["=", "+", "-", "@", "\t", "\r"])
def test_every_formula_start_is_neutralised_in_classify_csv(cli, tmp_path, start) -> None:
    path = paper_2_with(tmp_path, id=f"{start}cmd|' /C calc'!A0")
    rows = list(csv.DictReader(io.StringIO(cli("classify", path, "--format", "csv").stdout)))
    (row,) = [r for r in rows if "calc" in r["ids"]]
    assert row["ids"].startswith("'")


def test_a_negative_number_id_stays_a_number_in_csv(cli, tmp_path) -> None:
    path = paper_2_with(tmp_path, id=-14)
    rows = list(csv.DictReader(io.StringIO(cli("classify", path, "--format", "csv").stdout)))
    assert "-14" in [r["ids"] for r in rows]
