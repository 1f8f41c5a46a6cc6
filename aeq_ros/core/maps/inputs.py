# Copyright 2026 The aeq_ros Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
What a map, a start and a goal arrive as: plain dataclasses, with no kernel behind them.

The message helpers (``aeq_ros.messages``) and the session share them; this module imports
numpy alone, so a message helper loads neither numba nor the learners.
"""

from dataclasses import dataclass
import math
from typing import Optional, Tuple

from aeq_ros.core.maps.grid import Cell
import numpy as np


@dataclass(frozen=True)
class GridGeometry:
    """Where the cells of a grid lie: ``rows`` x ``cols`` cells of ``resolution`` metres."""

    resolution: float
    origin_x: float
    origin_y: float
    origin_yaw: float
    rows: int
    cols: int

    def centre_of(self, cell: Cell) -> Tuple[float, float]:
        """Return the map-frame (x, y) of a cell's centre; rows count from the top."""
        local_x = (cell[1] + 0.5) * self.resolution
        local_y = (self.rows - 1 - cell[0] + 0.5) * self.resolution
        cos_yaw, sin_yaw = math.cos(self.origin_yaw), math.sin(self.origin_yaw)
        return (self.origin_x + local_x * cos_yaw - local_y * sin_yaw,
                self.origin_y + local_x * sin_yaw + local_y * cos_yaw)

    def centres_of(self, cells: np.ndarray) -> np.ndarray:
        """Return the map-frame (x, y) of many cells' centres, (n, 2), as :meth:`centre_of`."""
        local_x = (cells[:, 1] + 0.5) * self.resolution
        local_y = (self.rows - 1 - cells[:, 0] + 0.5) * self.resolution
        cos_yaw, sin_yaw = math.cos(self.origin_yaw), math.sin(self.origin_yaw)
        return np.stack((self.origin_x + local_x * cos_yaw - local_y * sin_yaw,
                         self.origin_y + local_x * sin_yaw + local_y * cos_yaw), axis=1)

    def cell_of(self, x: float, y: float) -> Optional[Cell]:
        """Return the cell holding a map-frame position, or None when it lies off the grid."""
        dx, dy = x - self.origin_x, y - self.origin_y
        cos_yaw, sin_yaw = math.cos(self.origin_yaw), math.sin(self.origin_yaw)
        local_x = (dx * cos_yaw + dy * sin_yaw) / self.resolution
        local_y = (-dx * sin_yaw + dy * cos_yaw) / self.resolution
        if not (math.isfinite(local_x) and math.isfinite(local_y)):
            return None
        col, row_from_bottom = math.floor(local_x), math.floor(local_y)
        if not (0 <= col < self.cols and 0 <= row_from_bottom < self.rows):
            return None
        return (self.rows - 1 - row_from_bottom, col)


@dataclass(frozen=True)
class MapInput:
    """A received map: its cell values (row 0 at the origin), where they lie, and its frame."""

    values: np.ndarray
    geometry: GridGeometry
    frame_id: str
    costs: Optional[np.ndarray] = None  # nav2 costmap values (uint8, row 0 at the origin)


@dataclass(frozen=True)
class PoseInput:
    """A received start or goal: map-frame metres, and the frame it was stamped in."""

    x: float
    y: float
    frame_id: str
