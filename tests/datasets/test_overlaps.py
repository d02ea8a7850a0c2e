"""The overlap check without quadratic work (issue 22 item 4): pairs counted by hand on small
maps, the listing against a brute-force pairwise check, the cap and its count, and a real
process on thousands of overlapping squares."""

from __future__ import annotations

import itertools
import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import shapely

from terrainkit import _overlaps
from terrainkit._overlaps import LISTED, overlap_problems
from terrainkit.io import load_terrain

ROOT = Path(__file__).resolve().parents[2]


def square(x: float, y: float = 30.0, side: float = 5.0, fid: str | None = None) -> dict:
    ring = [[x, y], [x + side, y], [x + side, y + side], [x, y + side], [x, y]]
    feature = {
        "type": "Feature",
        "properties": {},
        "geometry": {"type": "Polygon", "coordinates": [ring]},
    }
    if fid is not None:
        feature["id"] = fid
    return feature


def terrain_of(features: list[dict]):
    return load_terrain({"type": "FeatureCollection", "features": features}, name="t")


def pairs_of(problems) -> list[tuple[int, int]]:
    """(earlier, later) feature indices of the listed warnings."""
    found = []
    for p in problems:
        if p.feature is None:
            continue
        earlier = re.search(r"\(feature (\d+)\)|feature (\d+) by", p.message)
        assert earlier, p.message
        found.append((int(earlier.group(1) or earlier.group(2)), p.feature))
    return found


def tail_numbers(problems) -> tuple[int, int] | None:
    """(more overlapping, more unmeasured) of the closing warning, or None."""
    tails = [p for p in problems if p.feature is None]
    if not tails:
        return None
    (tail,) = tails
    more = int(re.search(r"and ([\d,]+) more overlapping", tail.message).group(1).replace(",", ""))
    unmeasured = re.search(r"([\d,]+) more pairs meet", tail.message)
    return more, int(unmeasured.group(1).replace(",", "")) if unmeasured else 0


def test_identical_copies_count_every_pair() -> None:
    # 3 copies: pairs (0,1), (0,2), (1,2)
    problems = overlap_problems(terrain_of([square(30)] * 3))
    assert pairs_of(problems) == [(0, 1), (0, 2), (1, 2)]
    assert all("by 25 mm²" in p.message for p in problems)
    assert tail_numbers(problems) is None


def test_copies_and_a_neighbour() -> None:
    # A, B (overlaps A by 2.5 x 5), A again: A-B, A-A', B-A' -> 3 pairs
    features = [square(30, fid="a"), square(32.5, fid="b"), square(30, fid="a2")]
    problems = overlap_problems(terrain_of(features))
    assert pairs_of(problems) == [(0, 1), (0, 2), (1, 2)]
    areas = [float(re.search(r"by ([\d.]+) mm²", p.message).group(1)) for p in problems]
    assert areas == [12.5, 25.0, 12.5]


def test_touching_and_apart_are_not_overlaps() -> None:
    # a shared edge (area 0), a shared corner, and a square far away
    features = [square(30), square(35), square(40, y=35), square(100)]
    assert overlap_problems(terrain_of(features)) == []


def test_noise_overlap_is_not_reported() -> None:
    # 1e-7 mm of 5 mm: 5e-7 mm² of 25 mm², a fraction 2e-8 ... above 1e-9: reported;
    # 1e-12 mm: 5e-12 mm², a fraction 2e-13: noise
    assert len(overlap_problems(terrain_of([square(30), square(35 - 1e-7)]))) == 1
    assert overlap_problems(terrain_of([square(30), square(35 - 1e-12)])) == []


def brute_force(features: list[dict]) -> list[tuple[int, int]]:
    """Every pair (i, j), i < j, whose intersection area passes the noise rule, one by one."""
    geoms = [shapely.geometry.shape(f["geometry"]) for f in features]
    found = []
    for i, j in itertools.combinations(range(len(geoms)), 2):
        area = geoms[i].intersection(geoms[j]).area
        if area > min(geoms[i].area, geoms[j].area) * _overlaps.NOISE:
            found.append((i, j))
    return sorted(found, key=lambda p: (p[1], p[0]))


@pytest.mark.parametrize("seed", range(6))
def test_random_maps_match_brute_force(seed: int) -> None:
    rng = np.random.default_rng(seed)
    features = []
    for _ in range(40):
        if features and rng.random() < 0.3:  # an exact copy of an earlier obstacle
            features.append(features[int(rng.integers(len(features)))])
        else:
            x, y = rng.uniform(0, 60, 2).round(1)
            features.append(square(float(x), float(y), side=round(float(rng.uniform(2, 12)), 1)))
    expected = brute_force(features)
    problems = overlap_problems(terrain_of(features))
    listed = pairs_of(problems)
    assert listed == expected[:LISTED]
    tail = tail_numbers(problems)
    assert (tail[0] if tail else 0) == len(expected) - len(listed)


def test_the_cap_lists_the_first_pairs_and_counts_the_rest() -> None:
    n = 20  # 190 pairs
    problems = overlap_problems(terrain_of([square(30)] * n))
    assert len(problems) == LISTED + 1
    assert (
        pairs_of(problems)
        == sorted(itertools.combinations(range(n), 2), key=lambda p: (p[1], p[0]))[:LISTED]
    )
    assert tail_numbers(problems) == (n * (n - 1) // 2 - LISTED, 0)


def test_past_the_measuring_budget_pairs_are_counted_not_measured(monkeypatch) -> None:
    # 30 distinct squares shifted by 0.01 mm: all 435 pairs overlap; measure only 50
    monkeypatch.setattr(_overlaps, "MEASURED", 50)
    problems = overlap_problems(terrain_of([square(30 + k * 0.01) for k in range(30)]))
    assert len(pairs_of(problems)) == 50
    assert tail_numbers(problems) == (0, 435 - 50)
    assert "measures at most 50 pairs" in problems[-1].message


def run_validate(path: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "terrainkit", "validate", str(path)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,  # generous: the quadratic check took 183 s on 2,000 squares
        check=False,
    )


def write_map(path: Path, features: list[dict]) -> Path:
    start = {
        "type": "Feature",
        "properties": {"kind": "start", "heading": 0},
        "geometry": {"type": "Point", "coordinates": [0, 0]},
    }
    path.write_text(json.dumps({"type": "FeatureCollection", "features": [start, *features]}))
    return path


def test_thousands_of_identical_squares_as_a_process(tmp_path: Path) -> None:
    n = 3000
    path = write_map(tmp_path / "squares.geojson", [square(30, fid=f"r{k}") for k in range(n)])
    proc = run_validate(path)
    assert proc.returncode == 1 and "Traceback" not in proc.stderr
    overlap = [line for line in proc.stdout.splitlines() if "obstacle-overlap" in line]
    assert len(overlap) == LISTED + 1
    assert f"and {n * (n - 1) // 2 - LISTED:,} more overlapping pairs" in overlap[-1]
    assert proc.stdout.splitlines()[-1].endswith(f"{LISTED + 1} warnings")


def test_thousands_of_distinct_overlapping_squares_as_a_process(tmp_path: Path) -> None:
    n = 3000  # every pair overlaps: 4,498,500 pairs, 20,000 of them measured
    features = [square(30 + k * 1e-3, fid=f"r{k}") for k in range(n)]
    proc = run_validate(write_map(tmp_path / "shifted.geojson", features))
    assert proc.returncode == 1 and "Traceback" not in proc.stderr
    overlap = [line for line in proc.stdout.splitlines() if "obstacle-overlap" in line]
    assert len(overlap) == LISTED + 1
    measured = _overlaps.MEASURED
    assert f"and {measured - LISTED:,} more overlapping pairs" in overlap[-1]
    assert f"{n * (n - 1) // 2 - measured:,} more pairs meet" in overlap[-1]
