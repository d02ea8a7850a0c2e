"""Write the pinned outputs that tests/test_pinned_outputs.py compares against.

    python tests/data/pinned/make_pins.py

Run it only when an output changes on purpose, and say why in the commit that updates the pins.
"""

from __future__ import annotations

import csv
import io
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
HERE = Path(__file__).resolve().parent

#: (name, terrain path relative to the repository, extra classify arguments)
CLASSIFY_CASES: tuple[tuple[str, str, tuple[str, ...]], ...] = (
    ("paper-1", "data/terrains/paper-1.geojson", ()),
    ("paper-2", "data/terrains/paper-2.geojson", ()),
    ("paper-3", "data/terrains/paper-3.geojson", ()),
    ("paper-3-d66", "data/terrains/paper-3.geojson", ("--distance", "66")),
    ("paper-3-table2", "tests/data/paper-3-table2.geojson", ()),
    ("generated-any", "tests/data/generated-any.geojson", ()),
)
FORMATS = ("table", "json", "csv", "geojson")


def classify_output(terrain: str, fmt: str, extra: tuple[str, ...]) -> tuple[int, bytes]:
    """Exit status and stdout of ``terrainkit classify`` run from the repository root."""
    done = subprocess.run(
        [sys.executable, "-m", "terrainkit", "classify", terrain, "--format", fmt, *extra],
        cwd=ROOT,
        capture_output=True,
    )
    return done.returncode, done.stdout


def results_without_wall(path: Path) -> str:
    """results.csv with its ``wall_s`` column (the only one that varies run to run) left out."""
    with path.open(newline="") as handle:
        rows = list(csv.reader(handle))
    drop = rows[0].index("wall_s")
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    for row in rows:
        writer.writerow(row[:drop] + row[drop + 1 :])
    return out.getvalue()


def study_results() -> str:
    """The paper study's results.csv, without wall_s, from a fresh study folder."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "out"
        subprocess.run(
            [
                sys.executable,
                "-m",
                "terrainkit",
                "study",
                "data/studies/paper.toml",
                "-o",
                str(out),
            ],
            cwd=ROOT,
            check=True,
            capture_output=True,
        )
        return results_without_wall(out / "results.csv")


def main() -> None:
    statuses = []
    for name, terrain, extra in CLASSIFY_CASES:
        for fmt in FORMATS:
            status, stdout = classify_output(terrain, fmt, extra)
            (HERE / f"classify-{name}.{fmt}").write_bytes(stdout)
            statuses.append(f"classify-{name}.{fmt} {status}\n")
    (HERE / "exit-status.txt").write_text("".join(statuses))
    (HERE / "paper-study-results.csv").write_text(study_results())


if __name__ == "__main__":
    main()
