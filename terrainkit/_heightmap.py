"""How a heightmap becomes obstacles: :class:`HeightmapOptions` (a leaf module: the reader, the
raster layer and the map context all import it; exported as ``terrainkit.HeightmapOptions``)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from terrainkit.errors import ParameterError
from terrainkit.limits import check_at_most

if TYPE_CHECKING:
    from terrainkit.robot import Robot

__all__ = ["GROUND_WINDOW_FACTOR", "HeightmapOptions"]

#: A heightmap's default ground window is this many times the robot's ``max_crossing`` (l_max)
#: wide: an obstacle the method can pass covers at most a quarter of it along the walk.
GROUND_WINDOW_FACTOR = 4.0


@dataclass(frozen=True)
class HeightmapOptions:
    """How a heightmap (an elevation raster, docs/heightmaps.md) becomes obstacles.

    Attributes
    ----------
    step_height
        A cell more than this above or below the local ground is an obstacle (mm; over 0, at
        most the ``step-height`` limit): ``--step-height``.
    cell_size
        The side of a cell (mm) of a ``.npy`` heightmap, which has no geotransform
        (``--cell-size``); a GeoTIFF or ESRI ASCII grid has its own and is refused one.
    ground_window
        The width (mm) of the window the local ground is the median over (``--ground-window``);
        ``None``: :data:`GROUND_WINDOW_FACTOR` times the robot's ``max_crossing``.
    """

    step_height: float
    cell_size: float | None = None
    ground_window: float | None = None

    def __post_init__(self) -> None:
        for name in ("step_height", "cell_size", "ground_window"):
            value = getattr(self, name)
            if value is None and name != "step_height":
                continue
            number = value if isinstance(value, int | float) and value is not True else None
            if number is None or value is False or not math.isfinite(number) or number <= 0:
                raise ParameterError(
                    f"The {name!r} parameter of HeightmapOptions must be a finite number > 0 "
                    f"(mm); got {value!r} instead.",
                    parameter=name,
                )
            object.__setattr__(self, name, float(number))
        check_at_most(
            "step-height",
            self.step_height,
            f"{self.step_height:g} mm",
            parameter="step_height",
        )

    def window(self, robot: Robot) -> float:
        """The ground window (mm) for ``robot``: the given one, else the default."""
        if self.ground_window is not None:
            return self.ground_window
        return GROUND_WINDOW_FACTOR * robot.max_crossing
