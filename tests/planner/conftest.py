"""Fixtures of the planner tests: terrains built from obstacle intervals along the lanes."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import pytest

from terrainkit.robot import Robot, default_robot
from terrainkit.terrain import Terrain, parse_terrain

#: An obstacle given as (side, u_start, u_end); it is drawn as a rectangle well inside its lane,
#: so its interval on that side is exactly [u_start, u_end].
Interval = tuple[str, float, float]


def build_terrain(
    obstacles: Sequence[Interval] = (), distance: float | None = 140.0, name: str = "test"
) -> Terrain:
    features = [
        {
            "type": "Feature",
            "geometry": {"type": "Point", "coordinates": [0.0, 0.0]},
            "properties": {"kind": "start", "heading": 0.0}
            | ({} if distance is None else {"distance": distance}),
        }
    ]
    for k, (side, a, b) in enumerate(obstacles):
        lo, hi = (25.0, 45.0) if side == "left" else (-45.0, -25.0)
        ring = [[a, lo], [b, lo], [b, hi], [a, hi], [a, lo]]
        features.append(
            {
                "type": "Feature",
                "id": f"rock-{k}",
                "geometry": {"type": "Polygon", "coordinates": [ring]},
                "properties": {"kind": "obstacle"},
            }
        )
    return parse_terrain({"type": "FeatureCollection", "features": features}, f"{name}.geojson")


@pytest.fixture(scope="session")
def make_terrain() -> Callable[..., Terrain]:
    """``make_terrain([("left", 40, 50), ...], distance=140)`` -> a Terrain."""
    return build_terrain


@pytest.fixture(scope="session")
def robot() -> Robot:
    return default_robot()


@pytest.fixture(scope="session")
def flat() -> Terrain:
    return build_terrain((), name="flat")
