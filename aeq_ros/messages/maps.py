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

"""OccupancyGrid messages built from cell values and read back, checked and described."""

from typing import Optional, Sequence

from aeq_ros.core import validation
from aeq_ros.core.maps.grid import Grid
from aeq_ros.core.maps.mapfile import FREE, OCCUPIED  # the OccupancyGrid values, defined once
from aeq_ros.messages.geometry import yaw_to_quaternion
from nav_msgs.msg import MapMetaData, OccupancyGrid
import numpy as np


def values_to_occupancy(values_bottom_up: np.ndarray, resolution: float,
                        origin: Sequence[float], frame_id: str, stamp) -> OccupancyGrid:
    """Build an OccupancyGrid from cell values already in its order (row 0 at the origin)."""
    height, width = values_bottom_up.shape
    msg = OccupancyGrid()
    msg.header.frame_id = frame_id
    msg.header.stamp = stamp
    msg.info = MapMetaData(resolution=float(resolution), width=int(width), height=int(height))
    msg.info.map_load_time = stamp
    msg.info.origin.position.x = float(origin[0])
    msg.info.origin.position.y = float(origin[1])
    msg.info.origin.orientation = yaw_to_quaternion(float(origin[2]) if len(origin) > 2 else 0.0)
    msg.data = np.ascontiguousarray(values_bottom_up, dtype=np.int8).ravel().tolist()
    return msg


def grid_to_occupancy(grid: Grid, resolution: float, origin: Sequence[float], frame_id: str,
                      stamp) -> OccupancyGrid:
    """Build the OccupancyGrid of a scene: 100 where blocked, 0 where free."""
    values = np.where(grid.blocked, OCCUPIED, FREE).astype(np.int8)
    return values_to_occupancy(np.flipud(values), resolution, origin, frame_id, stamp)


def map_problem(msg: OccupancyGrid, max_cells: int) -> Optional[str]:
    """Say what makes a received map unusable (None when it is usable)."""
    origin, orientation = msg.info.origin.position, msg.info.origin.orientation
    return validation.map_problem(
        msg.info.width, msg.info.height, len(msg.data), msg.info.resolution,
        (origin.x, origin.y, origin.z), (orientation.x, orientation.y, orientation.z,
                                         orientation.w), msg.header.frame_id, max_cells)


def occupancy_summary(msg: OccupancyGrid) -> str:
    """Describe a map in a line: its size and how many cells are occupied, between or unknown."""
    values = np.asarray(msg.data)
    return (f'{msg.info.width} x {msg.info.height} cells at {msg.info.resolution} m, '
            f'{int(np.sum(values == OCCUPIED))} at 100 (occupied), '
            f'{int(np.sum((values > FREE) & (values < OCCUPIED)))} between 1 and 99, '
            f'{int(np.sum(values < FREE))} unknown')


def occupancy_values(msg: OccupancyGrid) -> np.ndarray:
    """Return the cell values of a (validated) OccupancyGrid, drawn top row first."""
    values = np.asarray(msg.data, dtype=np.int8).reshape(msg.info.height, msg.info.width)
    return np.flipud(values)


def occupancy_values_bottom_up(msg: OccupancyGrid) -> np.ndarray:
    """Return the cell values of a (validated) OccupancyGrid in its own order (row 0 at origin)."""
    return np.asarray(msg.data, dtype=np.int8).reshape(msg.info.height, msg.info.width)
