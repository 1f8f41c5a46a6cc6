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

"""aeq/value and aeq/costmap: OccupancyGrid views of what a learner learned and plans on."""

from aeq_ros.core.learning.values import greedy_values, scaled_values
from aeq_ros.core.maps.grid import MAX_COST
from nav_msgs.msg import MapMetaData, OccupancyGrid
import numpy as np

# nav2_costmap_2d's translation of its costs (0..252, 253 inscribed, 254 lethal) to an
# OccupancyGrid's 0..100: 0 stays 0, a cost c of 1..252 becomes 1 + 97 (c - 1) / 251 (whole
# numbers), lethal 100. A blocked planning cell (an obstacle or within robot_radius) is 100.
TRANSLATION = np.array([0] + [1 + (97 * (cost - 1)) // 251 for cost in range(1, MAX_COST + 1)],
                       dtype=np.int8)
BLOCKED = 100


def costmap_grid(costs: np.ndarray, blocked: np.ndarray, info: MapMetaData, frame_id: str,
                 stamp) -> OccupancyGrid:
    """
    Return the costmap of a planning grid (costs and blocked: top row first) as nav2 sends it.

    ``info`` places the planning grid (learned_views' ``info_of``); rows go out bottom first,
    as an OccupancyGrid's do. RViz shows it with the Map display's "costmap" colour scheme.
    """
    return _view(np.where(blocked, BLOCKED, TRANSLATION[np.minimum(costs, MAX_COST)]), info,
                 frame_id, stamp)


def value_grid(q: np.ndarray, learned: np.ndarray, info: MapMetaData, frame_id: str,
               stamp) -> OccupancyGrid:
    """
    aeq/value: each learned cell's greedy value max_a Q scaled to 0..100, -1 elsewhere.

    ``q`` is the Q-table of the grid ``info`` describes (one row per cell, top row first);
    ``learned`` says which cells the agent learned in (``Trainer.learned_cells``); the others
    (blocked, the goal, unexplored) are -1, so RViz's Map display with the "costmap" colour
    scheme shows only what was learned.
    """
    shape = (info.height, info.width)
    return _view(scaled_values(greedy_values(q, shape), np.asarray(learned).reshape(shape)),
                 info, frame_id, stamp)


def _view(top_first: np.ndarray, info: MapMetaData, frame_id: str, stamp) -> OccupancyGrid:
    """Return an OccupancyGrid of cell values drawn top row first, placed as ``info`` says."""
    msg = OccupancyGrid()
    msg.header.frame_id, msg.header.stamp = frame_id, stamp
    msg.info = MapMetaData(map_load_time=stamp, resolution=info.resolution, width=info.width,
                           height=info.height, origin=info.origin)
    msg.data = np.flipud(top_first).astype(np.int8).ravel().tolist()
    return msg
