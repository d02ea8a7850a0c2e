"""Benchmark of ``terrainkit generate --count`` as a user runs it: terrains/s of whole
processes, beside the floor measured in the same run.

Run from the repository root::

    python benchmarks/generate.py [--count 1000] [--repeat 3]

Times, run after run interleaved so that all see the same load:

- the **floor**: a Python process that writes the same number of files of the generated
  terrains' average size into a fresh folder (``open``/``write``, nothing else);
- the same with one ``fsync`` a file, what writing each file durably one by one costs (as
  ``terrainkit._io.write_atomic`` does), for reference;
- ``terrainkit generate --count N`` (0-6 small and 0-2 large obstacles a side, 140 mm, any
  shapes, seed 2026) with ``-j 1`` and ``-j 2``, checking that both write the same bytes.

Wall seconds are the best of the runs; CPU seconds count the process and its workers. The
target (issue 18 item 4) is 100 terrains/s. The machine is shared: the load average is printed
before and after. This is a benchmark, not a timed test.
"""

from __future__ import annotations

import argparse
import hashlib
import shutil
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _processes import HEADER, load, python, row, timed

FLOOR = """
import os, sys
from pathlib import Path
folder, count, size, durable = Path(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
folder.mkdir()
data = b"x" * size
for k in range(1, count + 1):
    with open(folder / f"terrain-{k:04d}.geojson", "wb") as handle:
        handle.write(data)
        if durable == "fsync":
            handle.flush()
            os.fsync(handle.fileno())
"""


def digest(folder: Path) -> str:
    whole = hashlib.sha256()
    for path in sorted(folder.iterdir()):
        whole.update(path.name.encode() + path.read_bytes())
    return whole.hexdigest()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=1000)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    print(load())
    counts = ["--small-left", "0-6", "--large-left", "0-2", "--small-right", "0-6"]
    counts += ["--large-right", "0-2", "--seed", "2026"]
    with tempfile.TemporaryDirectory(prefix="terrainkit-bench-") as tmp:
        out = Path(tmp) / "out"

        def generate(jobs: str) -> list:
            return python("-m", "terrainkit", "generate", "--count", str(args.count), "-o", out,
                          "-j", jobs, *counts)  # fmt: skip

        timed(generate("2"))
        files = sorted(out.iterdir())
        size = sum(f.stat().st_size for f in files) // len(files)
        print(f"{len(files)} terrains, {size / 1024:.1f} KiB each on average")
        shape = (str(args.count), str(size))
        commands = {
            "floor (write the files)": python("-c", FLOOR, out, *shape, "-"),
            "floor + fsync each file": python("-c", FLOOR, out, *shape, "fsync"),
            "generate -j 1": generate("1"),
            "generate -j 2": generate("2"),
        }
        runs: dict[str, list[tuple[float, float]]] = {label: [] for label in commands}
        written: dict[str, str] = {}
        for _ in range(args.repeat):
            for label, argv in commands.items():
                shutil.rmtree(out, ignore_errors=True)
                wall, cpu, _ = timed(argv)
                runs[label].append((wall, cpu))
                if label.startswith("generate"):
                    written[label] = digest(out)
        assert written["generate -j 1"] == written["generate -j 2"], "workers changed the bytes"
        floor = min(w for w, _ in runs["floor (write the files)"])
        print(HEADER.replace("items/s", "files/s"))
        for label, measured in runs.items():
            reference = None if label == "floor (write the files)" else floor
            print(row(label, args.count, measured, reference))
    print(load())
    print(f"(Python {sys.version.split()[0]}; best wall of {args.repeat} runs each)")


if __name__ == "__main__":
    main()
