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
The planning grid: the map as a robot of radius ``robot_radius`` can use it.

It has the planning resolution, and knows where its cells lie in the map frame.

Built in two steps (docs/real_maps.md):

1. **Inflation**, as nav2's inflation layer does: a map cell is blocked when its centre lies
   within ``robot_radius`` of an occupied cell's centre (unknown cells count as occupied unless
   ``unknown_is_free``, READING 4).
2. **Coarsening**, conservatively: a planning cell of ``factor`` x ``factor`` map cells is blocked
   if any map cell in it is. Planning cells that stick out past the map's top or right edge count
   the part outside as unknown.

A planning cell's centre then lies at least ``robot_radius`` from every occupied map cell's
centre (proved in docs/real_maps.md and checked by the tests), so a plan through free planning
cells keeps the robot clear of what the map shows.
"""

from dataclasses import dataclass
import math
from typing import Optional, Sequence

from aeq_ros.core.maps.grid import Cell, MAX_COST
from aeq_ros.core.maps.inputs import GridGeometry  # noqa: F401 (callers import it from here)
from numba import njit
import numpy as np
from scipy import spatial

# Distances are compared in squared map cells, with this relative slack for the rounding of
# radius / resolution (0.15 / 0.05 is 2.9999999999999996, and an OccupancyGrid carries its
# resolution as a float32: 0.05 arrives as 0.0500000007), so a cell exactly at the radius is
# always blocked.
RADIUS_SLACK = 1e-6


@dataclass(frozen=True)
class PlanningGrid:
    """Blocked planning cells (row 0 at the top) and their geometry."""

    blocked: np.ndarray
    geometry: GridGeometry
    factor: int
    radius_cells: float
    costs: Optional[np.ndarray] = None  # uint8 0..MAX_COST per cell, top row first (or none)

    def describe(self) -> str:
        """Say in one line what the grid is."""
        rows, cols = self.blocked.shape
        return (f'planning grid {cols} x {rows} cells at {self.geometry.resolution:g} m '
                f'({self.factor} x {self.factor} map cells each), obstacles inflated by '
                f'{self.radius_cells * self.geometry.resolution / self.factor:g} m, '
                f'{int(self.blocked.sum())} blocked')


def occupied_cells(values: np.ndarray, unknown_is_free: bool, occupied_from: int) -> np.ndarray:
    """Return which map cells are obstacles: occupied, and unknown unless told (READING 4)."""
    occupied = values >= occupied_from
    if not unknown_is_free:
        occupied |= values < 0
    return occupied


def inflate(occupied: np.ndarray, radius_cells: float,
            squared: Optional[np.ndarray] = None) -> np.ndarray:
    """
    Block every cell whose centre lies within ``radius_cells`` of an occupied cell's centre.

    ``squared``: the :func:`squared_distances` of ``occupied``, when already computed.
    """
    if radius_cells <= 0 or not occupied.any() or occupied.all():
        return occupied.copy()
    squared = squared_distances(occupied) if squared is None else squared
    return squared <= radius_cells * radius_cells * (1.0 + RADIUS_SLACK)


def squared_distances(occupied: np.ndarray) -> np.ndarray:
    """
    Return each cell's squared distance, in cells, from its centre to the nearest occupied one.

    Exact (whole numbers, as ``scipy.ndimage.distance_transform_edt`` squared gives them), by
    the two passes of Felzenszwalb and Huttenlocher (2012), compiled: a column pass, then the
    lower envelope of parabolas along each row; several times faster than scipy's (make bench
    does not time it; the node's map-to-plan time holds it). Infinite where nothing is
    occupied.
    """
    return _squared_distances(np.ascontiguousarray(occupied, dtype=np.bool_))


@njit(cache=True)
def _squared_distances(occupied: np.ndarray) -> np.ndarray:
    rows, cols = occupied.shape
    far = np.inf
    column = np.empty((rows, cols), dtype=np.float64)
    last = np.full(cols, -1, dtype=np.int64)  # per column: the nearest occupied row so far
    for row in range(rows):  # row by row, in memory order: from above, then from below
        for col in range(cols):
            if occupied[row, col]:
                last[col] = row
            gap = row - last[col]
            column[row, col] = far if last[col] < 0 else float(gap * gap)
    last[:] = -1
    for row in range(rows - 1, -1, -1):
        for col in range(cols):
            if occupied[row, col]:
                last[col] = row
            if last[col] >= 0:
                gap = last[col] - row
                if float(gap * gap) < column[row, col]:
                    column[row, col] = float(gap * gap)
    result = np.empty((rows, cols), dtype=np.float64)
    vertex = np.empty(cols, dtype=np.int64)
    boundary = np.empty(cols + 1, dtype=np.float64)
    for row in range(rows):  # the lower envelope of the parabolas column[q] + (x - q)^2
        source = column[row]
        count = -1
        for q in range(cols):
            if source[q] == far:
                continue
            while count >= 0:
                p = vertex[count]
                cross = ((source[q] + q * q) - (source[p] + p * p)) / (2.0 * (q - p))
                if cross <= boundary[count]:
                    count -= 1
                else:
                    break
            count += 1
            vertex[count] = q
            if count == 0:
                boundary[count] = -far
            else:
                p = vertex[count - 1]
                boundary[count] = ((source[q] + q * q) - (source[p] + p * p)) / (2.0 * (q - p))
            boundary[count + 1] = far
        if count < 0:
            result[row, :] = far
            continue
        current = 0
        for x in range(cols):
            while boundary[current + 1] < x:
                current += 1
            p = vertex[current]
            result[row, x] = (x - p) * (x - p) + source[p]
    return result


def coarsen(blocked_bottom_up: np.ndarray, factor: int, outside_blocked: bool) -> np.ndarray:
    """Group ``factor`` x ``factor`` cells from the origin corner; blocked if any is."""
    if factor == 1:
        return blocked_bottom_up.copy()
    rows, cols = blocked_bottom_up.shape
    coarse_rows, coarse_cols = -(-rows // factor), -(-cols // factor)
    padded = np.full((coarse_rows * factor, coarse_cols * factor), outside_blocked,
                     dtype=np.bool_)
    padded[:rows, :cols] = blocked_bottom_up
    return padded.reshape(coarse_rows, factor, coarse_cols, factor).any(axis=(1, 3))


def coarsening_factor(map_resolution: float, planning_resolution: float) -> int:
    """Map cells per planning cell side: the nearest whole number, at least 1."""
    if planning_resolution <= map_resolution:
        return 1
    return max(1, int(round(planning_resolution / map_resolution)))


def build_planning_grid(values_bottom_up: np.ndarray, resolution: float,
                        origin: Sequence[float], robot_radius: float = 0.0,
                        planning_resolution: float = 0.0, unknown_is_free: bool = False,
                        occupied_from: int = 50, inflation_radius: float = 0.0,
                        cost_scaling_factor: float = 3.0) -> PlanningGrid:
    """
    Build the planning grid of a map given as OccupancyGrid values (row 0 at the origin).

    ``origin`` is the map's [x, y, yaw]; the planning grid keeps it, so its cells share the
    map's bottom-left corner. With ``inflation_radius`` above 0 it also holds each cell's
    inflation cost (:func:`inflation_costs`; a planning cell takes its map cells' highest).
    """
    occupied = occupied_cells(np.asarray(values_bottom_up), unknown_is_free, occupied_from)
    radius_cells = robot_radius / resolution
    squared = squared_distances(occupied) if occupied.any() and not occupied.all() and (
        radius_cells > 0 or inflation_radius > 0) else None
    blocked = inflate(occupied, radius_cells, squared)
    factor = coarsening_factor(resolution, planning_resolution)
    coarse = coarsen(blocked, factor, outside_blocked=not unknown_is_free)
    costs = None
    if inflation_radius > 0:
        fine = np.zeros(occupied.shape, dtype=np.uint8) if squared is None else \
            inflation_costs(squared, resolution, robot_radius, inflation_radius,
                            cost_scaling_factor)
        costs = np.ascontiguousarray(coarsen_costs(fine, factor)[::-1])
    geometry = GridGeometry(resolution * factor, float(origin[0]), float(origin[1]),
                            float(origin[2]) if len(origin) > 2 else 0.0,
                            int(coarse.shape[0]), int(coarse.shape[1]))
    return PlanningGrid(np.ascontiguousarray(coarse[::-1]), geometry, factor, radius_cells,
                        costs)


# nav2's costmap values (nav2_costmap_2d/cost_values.hpp). Its free-space costs, 0..252, are
# the project's 0..MAX_COST: MAX_COST is nav2's MAX_NON_OBSTACLE.
INSCRIBED_INFLATED_OBSTACLE = 253
LETHAL_OBSTACLE = 254
NO_INFORMATION = 255


def planning_grid_from_costs(costs_bottom_up: np.ndarray, resolution: float,
                             origin: Sequence[float], planning_resolution: float = 0.0,
                             unknown_is_free: bool = False) -> PlanningGrid:
    """
    Build the planning grid of a nav2 costmap (uint8 values, row 0 at the origin).

    The costmap is already inflated: a cell is blocked where its cost is at least
    INSCRIBED_INFLATED_OBSTACLE, unknown (NO_INFORMATION) included unless ``unknown_is_free``
    (then it costs 0, as nav2's planners with allow_unknown see it). The other cells keep their
    cost, 0..MAX_COST. Coarsened as :func:`build_planning_grid` does.
    """
    costs = np.asarray(costs_bottom_up)
    if costs.ndim != 2 or costs.dtype != np.uint8:
        raise ValueError(f'a costmap is a 2-D uint8 array, not {costs.ndim}-D {costs.dtype}')
    unknown = costs == NO_INFORMATION
    blocked = costs >= INSCRIBED_INFLATED_OBSTACLE
    if unknown_is_free:
        blocked &= ~unknown
    free_costs = np.where(blocked | unknown, 0, costs).astype(np.uint8)
    factor = coarsening_factor(resolution, planning_resolution)
    coarse = coarsen(blocked, factor, outside_blocked=not unknown_is_free)
    geometry = GridGeometry(resolution * factor, float(origin[0]), float(origin[1]),
                            float(origin[2]) if len(origin) > 2 else 0.0,
                            int(coarse.shape[0]), int(coarse.shape[1]))
    return PlanningGrid(np.ascontiguousarray(coarse[::-1]), geometry, factor, 0.0,
                        np.ascontiguousarray(coarsen_costs(free_costs, factor)[::-1]))


def inflation_costs(squared: np.ndarray, resolution: float, robot_radius: float,
                    inflation_radius: float, cost_scaling_factor: float) -> np.ndarray:
    """
    Return nav2's inflation cost of every cell, 0..MAX_COST (uint8).

    d is the distance from the cell's centre to the nearest obstacle's centre (``squared``: in
    cells, squared). Within ``robot_radius`` the cell is blocked (MAX_COST here); up to
    ``inflation_radius`` it costs MAX_COST x exp(-cost_scaling_factor x (d - robot_radius)),
    truncated to a whole number as nav2's inflation layer stores it; beyond, 0.
    """
    distance = np.sqrt(squared) * resolution
    cost = MAX_COST * np.exp(-cost_scaling_factor * np.maximum(distance - robot_radius, 0.0))
    cost = np.where(distance <= inflation_radius * (1.0 + RADIUS_SLACK), cost, 0.0)
    return np.minimum(np.floor(cost), MAX_COST).astype(np.uint8)


def coarsen_costs(costs_bottom_up: np.ndarray, factor: int) -> np.ndarray:
    """Group cells as :func:`coarsen` does; a planning cell costs its dearest map cell."""
    if factor == 1:
        return costs_bottom_up.copy()
    rows, cols = costs_bottom_up.shape
    coarse_rows, coarse_cols = -(-rows // factor), -(-cols // factor)
    padded = np.zeros((coarse_rows * factor, coarse_cols * factor), dtype=np.uint8)
    padded[:rows, :cols] = costs_bottom_up
    return padded.reshape(coarse_rows, factor, coarse_cols, factor).max(axis=(1, 3))


def clearance(grid: PlanningGrid, cells: Sequence[Cell], occupied_xy: np.ndarray) -> float:
    """Return the smallest distance (metres) from a cell's centre to any of ``occupied_xy``."""
    if len(cells) == 0 or len(occupied_xy) == 0:
        return math.inf
    centres = np.array([grid.geometry.centre_of(cell) for cell in cells])
    distances, _ = spatial.cKDTree(occupied_xy).query(centres)
    return float(distances.min())
