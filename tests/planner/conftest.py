"""Fixtures of the planner tests: terrains built from obstacle intervals along the lanes."""

from __future__ import annotations

from collections.abc import Callable

import pytest

from terrainkit.robot import Robot, default_robot
from terrainkit.terrain import Terrain
from tests.core.builders import lane_terrain


@pytest.fixture(scope="session")
def make_terrain() -> Callable[..., Terrain]:
    """``make_terrain([("left", 40, 50), ...], distance=140)`` -> a Terrain."""
    return lane_terrain


@pytest.fixture(scope="session")
def robot() -> Robot:
    return default_robot()


@pytest.fixture(scope="session")
def flat() -> Terrain:
    return lane_terrain((), name="flat")
