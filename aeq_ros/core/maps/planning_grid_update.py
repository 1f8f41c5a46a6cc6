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
A planning grid updated where its map changed, instead of built again whole.

A planning cell depends only on the map cells within ``reach`` of it (the robot's radius or the
inflation radius, whichever is larger): an obstacle farther away neither blocks it nor gives it a
cost. So after a change the cells within ``reach`` of a changed map cell are computed again from a
window ``reach`` wider still, and every other cell is copied. The result equals
:func:`~aeq_ros.core.maps.planning_grid.build_planning_grid` of the new map cell for cell (a test
holds it to that); where the window would cover much of the map the whole is built again.
"""

import math
from typing import Optional, Sequence, Tuple

from aeq_ros.core.maps.planning_grid import (build_planning_grid, coarsen, coarsen_costs, inflate,
                                             inflation_costs, occupied_cells, PlanningGrid,
                                             squared_distances)
import numpy as np

# Above this share of the map, the window costs about as much as the whole: build it whole.
WHOLE_SHARE = 0.25


def changed_window(old_values: np.ndarray, new_values: np.ndarray
                   ) -> Optional[Tuple[int, int, int, int]]:
    """Return the rows and columns (first, last + 1) that hold every changed map cell, or None."""
    changed = old_values != new_values
    rows = np.flatnonzero(changed.any(axis=1))
    if rows.size == 0:
        return None
    cols = np.flatnonzero(changed[rows[0]:rows[-1] + 1].any(axis=0))
    return int(rows[0]), int(rows[-1]) + 1, int(cols[0]), int(cols[-1]) + 1


def update_planning_grid(previous: PlanningGrid, old_values: np.ndarray,
                         new_values: np.ndarray, resolution: float, origin: Sequence[float],
                         robot_radius: float = 0.0, planning_resolution: float = 0.0,
                         unknown_is_free: bool = False, occupied_from: int = 50,
                         inflation_radius: float = 0.0,
                         cost_scaling_factor: float = 3.0) -> PlanningGrid:
    """
    Return the planning grid of ``new_values`` from ``previous``, that of ``old_values``.

    The settings are ``build_planning_grid``'s and must be those ``previous`` was built with, on
    a map of the same shape. Only the part of the grid that the change can reach is computed
    again; the arrays returned are new (``previous`` is left as it was), so a learner that holds
    the old grid can tell what changed.
    """
    settings = (robot_radius, planning_resolution, unknown_is_free, occupied_from,
                inflation_radius, cost_scaling_factor)
    window = changed_window(old_values, new_values)
    if window is None:
        return previous
    factor = previous.factor
    reach = int(math.ceil(max(robot_radius, inflation_radius) / resolution)) + 1
    map_rows, map_cols = new_values.shape
    # The planning cells the change reaches, whole planning cells of map cells.
    inner = _aligned(window, reach, factor, map_rows, map_cols)
    inner_area = (inner[1] - inner[0]) * (inner[3] - inner[2])
    occupied_all = occupied_cells(new_values, unknown_is_free, occupied_from)
    if inner_area > WHOLE_SHARE * new_values.size or not occupied_all.any() or \
            occupied_all.all():
        return build_planning_grid(new_values, resolution, origin, *settings)
    outer = (max(0, inner[0] - reach), min(map_rows, inner[1] + reach),
             max(0, inner[2] - reach), min(map_cols, inner[3] + reach))
    occupied = occupied_all[outer[0]:outer[1], outer[2]:outer[3]]
    radius_cells = robot_radius / resolution
    # Distances in the window: exact wherever they are within reach of an inner cell.
    squared = squared_distances(occupied)
    blocked = inflate(occupied, radius_cells, squared) if radius_cells > 0 else occupied
    top, left = inner[0] - outer[0], inner[2] - outer[2]
    height, width = inner[1] - inner[0], inner[3] - inner[2]
    blocked = blocked[top:top + height, left:left + width]
    coarse_rows = previous.blocked.shape[0]
    first_row, first_col = inner[0] // factor, inner[2] // factor
    coarse = coarsen(blocked, factor, outside_blocked=not unknown_is_free)
    new_blocked = previous.blocked.copy()
    # The planning grid's rows run top first; the map's bottom first.
    new_blocked[_rows_top_first(first_row, coarse.shape[0], coarse_rows),
                first_col:first_col + coarse.shape[1]] = coarse[::-1]
    new_costs = previous.costs
    if previous.costs is not None:
        fine = inflation_costs(squared, resolution, robot_radius, inflation_radius,
                               cost_scaling_factor)[top:top + height, left:left + width]
        new_costs = previous.costs.copy()
        part = coarsen_costs(fine, factor)
        new_costs[_rows_top_first(first_row, part.shape[0], coarse_rows),
                  first_col:first_col + part.shape[1]] = part[::-1]
    return PlanningGrid(new_blocked, previous.geometry, factor, previous.radius_cells,
                        new_costs)


def _aligned(window: Tuple[int, int, int, int], reach: int, factor: int, rows: int,
             cols: int) -> Tuple[int, int, int, int]:
    """Widen ``window`` by ``reach`` and out to whole planning cells, within the map."""
    first_row = max(0, window[0] - reach) // factor * factor
    first_col = max(0, window[2] - reach) // factor * factor
    last_row = min(rows, -(-(window[1] + reach) // factor) * factor)
    last_col = min(cols, -(-(window[3] + reach) // factor) * factor)
    return first_row, last_row, first_col, last_col


def _rows_top_first(first_row: int, count: int, coarse_rows: int) -> slice:
    """Return the top-first rows of the planning grid that bottom-up rows first_row.. hold."""
    return slice(coarse_rows - first_row - count, coarse_rows - first_row)
