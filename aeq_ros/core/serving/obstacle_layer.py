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
nav2's obstacle layer for laser scans: the beams' end points, raytrace clearing and marking.

A sensor_msgs/LaserScan becomes end points in the costmap's frame (:func:`scan_points`, the
scan's transform from TF at its stamp); each beam then clears the cells from the sensor towards
its end, up to ``raytrace_max_range`` (a compiled Bresenham line, the end cell excluded, as
nav2's raytraceLine), and marks its end cell lethal when the range lies within
[``obstacle_min_range``, ``obstacle_max_range``]. All beams clear before any marks, as nav2's
updateBounds does. Ranges outside the scan's [range_min, range_max] or not finite are dropped
(nav2's inf_is_valid false).
"""

from dataclasses import dataclass
import math
from typing import Sequence, Tuple

from aeq_ros.core.maps.planning_grid import LETHAL_OBSTACLE
from numba import njit
import numpy as np


@dataclass(frozen=True)
class ObservationSource:
    """One entry of ``observation_sources`` (nav2's names and defaults)."""

    name: str
    topic: str = ''
    sensor_frame: str = ''
    data_type: str = 'LaserScan'
    marking: bool = True
    clearing: bool = False
    obstacle_max_range: float = 2.5
    obstacle_min_range: float = 0.0
    raytrace_max_range: float = 3.0
    raytrace_min_range: float = 0.0

    def problems(self) -> str:
        """Say what is wrong with it ('' if nothing)."""
        if self.data_type != 'LaserScan':
            return f'{self.name}: data_type {self.data_type!r} (only LaserScan is read)'
        for name in ('obstacle_max_range', 'obstacle_min_range', 'raytrace_max_range',
                     'raytrace_min_range'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                return f'{self.name}.{name} must be a finite distance >= 0, not {value}'
        return ''

    def ranges_in_cells(self, resolution: float) -> np.ndarray:
        """Return the four ranges in cells: obstacle min, max, raytrace min, max."""
        return np.array([self.obstacle_min_range, self.obstacle_max_range,
                         self.raytrace_min_range, self.raytrace_max_range]) / resolution


def scan_points(ranges: Sequence[float], angle_min: float, angle_increment: float,
                range_min: float, range_max: float, translation: Sequence[float],
                rotation: Sequence[float]) -> Tuple[Tuple[float, float], np.ndarray]:
    """
    Return the sensor's (x, y) and the valid beams' end points (n, 2).

    In the frame the transform (translation, quaternion x y z w of the scan's frame) leads to.
    """
    values = np.asarray(ranges, dtype=np.float64)
    angles = angle_min + angle_increment * np.arange(len(values))
    valid = np.isfinite(values) & (values >= range_min) & (values <= range_max)
    local = np.stack((values[valid] * np.cos(angles[valid]),
                      values[valid] * np.sin(angles[valid]), np.zeros(int(valid.sum()))), 1)
    x, y, z, w = rotation
    matrix = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                       [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                       [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    points = local @ matrix.T + np.asarray(translation, dtype=np.float64)
    return (float(translation[0]), float(translation[1])), points[:, :2]


@njit(cache=True)
def raytrace_and_mark(layer: np.ndarray, col: float, row: float, ends: np.ndarray,
                      ranges: np.ndarray, clearing: bool, marking: bool,
                      free: int) -> np.ndarray:
    """
    Clear and mark one scan on ``layer`` (uint8, row 0 at the origin), in cell units.

    (col, row): the sensor; ``ends``: each beam's end (col, row); ``ranges``: obstacle min,
    max, raytrace min, max in cells. ``free``: the value of a cleared cell. Returns the
    bounds touched, [r0, r1, c0, c1) (empty when r0 >= r1).
    """
    rows, cols = layer.shape
    bounds = np.array([rows, 0, cols, 0], dtype=np.int64)
    x0, y0 = int(math.floor(col)), int(math.floor(row))
    if clearing and 0 <= x0 < cols and 0 <= y0 < rows:
        for beam in range(ends.shape[0]):
            dx, dy = ends[beam, 0] - col, ends[beam, 1] - row
            length = math.sqrt(dx * dx + dy * dy)
            if length <= 0.0:
                continue
            scale = min(1.0, ranges[3] / length)
            x1 = int(math.floor(col + dx * scale))
            y1 = int(math.floor(row + dy * scale))
            _clear_line(layer, x0, y0, x1, y1, ranges[2], free, bounds)
    if marking:
        for beam in range(ends.shape[0]):
            dx, dy = ends[beam, 0] - col, ends[beam, 1] - row
            length = math.sqrt(dx * dx + dy * dy)
            if length < ranges[0] or length > ranges[1]:
                continue
            x1, y1 = int(math.floor(ends[beam, 0])), int(math.floor(ends[beam, 1]))
            if 0 <= x1 < cols and 0 <= y1 < rows:
                layer[y1, x1] = LETHAL_OBSTACLE
                _touch(bounds, y1, x1)
    return bounds


@njit(cache=True)
def _touch(bounds: np.ndarray, row: int, col: int) -> None:
    bounds[0] = min(bounds[0], row)
    bounds[1] = max(bounds[1], row + 1)
    bounds[2] = min(bounds[2], col)
    bounds[3] = max(bounds[3], col + 1)


@njit(cache=True)
def _clear_line(layer: np.ndarray, x0: int, y0: int, x1: int, y1: int, min_cells: float,
                free: int, bounds: np.ndarray) -> None:
    """
    Clear by Bresenham from (x0, y0) towards (x1, y1), the end cell excluded.

    Cells nearer than ``min_cells`` are kept; it stops where the line leaves the layer.
    """
    rows, cols = layer.shape
    dx, dy = abs(x1 - x0), abs(y1 - y0)
    sx = 1 if x1 > x0 else -1
    sy = 1 if y1 > y0 else -1
    x, y = x0, y0
    steps = max(dx, dy)
    error = (dx if dx >= dy else dy) // 2
    for _ in range(steps):
        if not (0 <= x < cols and 0 <= y < rows):
            return
        if (x - x0) * (x - x0) + (y - y0) * (y - y0) >= min_cells * min_cells:
            layer[y, x] = free
            _touch(bounds, y, x)
        if dx >= dy:
            x += sx
            error += dy
            if error >= dx:
                error -= dx
                y += sy
        else:
            y += sy
            error += dx
            if error >= dy:
                error -= dy
                x += sx
