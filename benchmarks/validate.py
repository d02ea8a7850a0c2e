"""Benchmark of ``terrainkit validate`` as a user runs it: files/s of whole processes on a
folder of generated terrains, beside the floor measured in the same run.

Run from the repository root::

    python benchmarks/validate.py [--files 1000] [--repeat 3]

It writes the terrains with ``terrainkit generate --count`` (0-6 small and 0-2 large obstacles a
side, 140 mm, any shapes, seed 2026) into a temporary folder, then times, run after run
interleaved so that all see the same load:

- the **floor**: a Python process that reads each file and parses it with ``json.loads``,
  nothing else (no geometry, no checks);
- ``terrainkit validate FOLDER --format json`` with ``-j 1`` (serial) and ``-j 2`` (a process
  pool of two workers, forked after the imports), checking that both print the same report.

Wall seconds are the best of the runs; CPU seconds count the process and its workers. The
target (issue 18 item 4) is 1,000 files/s whole process. The machine is shared: the load
average is printed before and after. This is a benchmark, not a timed test.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _processes import HEADER, load, python, row, timed

FLOOR = """
import json, sys
from pathlib import Path
for path in sorted(Path(sys.argv[1]).glob("*.geojson")):
    json.loads(path.read_bytes())
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--files", type=int, default=1000)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    print(load())
    with tempfile.TemporaryDirectory(prefix="terrainkit-bench-") as tmp:
        folder = Path(tmp) / "terrains"
        counts = ["--small-left", "0-6", "--large-left", "0-2", "--small-right", "0-6"]
        counts += ["--large-right", "0-2", "--seed", "2026"]
        timed(
            python(
                "-m", "terrainkit", "generate", "--count", str(args.files), "-o", folder, *counts
            )
        )
        files = sorted(folder.glob("*.geojson"))
        size = sum(f.stat().st_size for f in files) / len(files)
        print(f"{len(files)} generated terrains, {size / 1024:.1f} KiB each on average")
        commands = {
            "floor (read + json.loads)": python("-c", FLOOR, folder),
            "validate -j 1": python(
                "-m", "terrainkit", "validate", folder, "--format", "json", "-j", "1"
            ),
            "validate -j 2": python(
                "-m", "terrainkit", "validate", folder, "--format", "json", "-j", "2"
            ),
        }
        runs: dict[str, list[tuple[float, float]]] = {label: [] for label in commands}
        outputs: dict[str, bytes] = {}
        for _ in range(args.repeat):
            for label, argv in commands.items():
                wall, cpu, out = timed(argv)
                runs[label].append((wall, cpu))
                outputs[label] = out
        assert outputs["validate -j 1"] == outputs["validate -j 2"], "the pool changed the report"
        floor = min(w for w, _ in runs["floor (read + json.loads)"])
        print(HEADER.replace("items/s", "files/s"))
        for label, measured in runs.items():
            print(row(label, len(files), measured, None if label.startswith("floor") else floor))
    print(load())
    print(f"(Python {sys.version.split()[0]}; best wall of {args.repeat} runs each)")


if __name__ == "__main__":
    main()
