"""Benchmark: what reading a study folder as a stranger's costs a report.

    python benchmarks/study_folder.py OUT [--repeat 3]

Times, on a finished study folder OUT, ``planner.study.results.verify_results`` (results.csv
checked against study.json and every run file, issue 22 item 6) beside its floor: reading every
run file's bytes with ``open().read()`` and ``json.loads`` and nothing else. Also the no-follow
reader against ``Path.read_bytes`` on the same files. Prints the load average: figures taken
while others load the machine say so.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path


def _best(function, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        started = time.perf_counter()
        function()
        best = min(best, time.perf_counter() - started)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()

    from planner.study import results as folder
    from planner.study._files import read_bytes

    frame = folder.read_results(args.out)
    meta = folder.read_study_meta(args.out)
    names = sorted(p.name for p in (args.out / "runs").glob("*.json"))

    def floor() -> None:
        for name in names:
            json.loads((args.out / "runs" / name).read_bytes())

    def verify() -> None:
        folder.verify_results(args.out, frame, meta)

    def plain_reads() -> None:
        for name in names:
            (args.out / "runs" / name).read_bytes()

    def nofollow_reads() -> None:
        for name in names:
            read_bytes(args.out, f"runs/{name}")

    print(f"{args.out}: {len(frame):,} rows, {len(names):,} run files; load {os.getloadavg()}")
    print(f"verify_results           {_best(verify, args.repeat):7.3f} s")
    print(f"floor (read + json.loads) {_best(floor, args.repeat):7.3f} s")
    print(f"no-follow reads          {_best(nofollow_reads, args.repeat):7.3f} s")
    print(f"Path.read_bytes          {_best(plain_reads, args.repeat):7.3f} s")


if __name__ == "__main__":
    main()
