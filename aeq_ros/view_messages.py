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

"""``aeq/costmap``: the costs a learner plans on, as nav2's costmap publishes them."""

from aeq_ros.core.grid import MAX_COST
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
    values = np.where(blocked, BLOCKED, TRANSLATION[np.minimum(costs, MAX_COST)])
    msg = OccupancyGrid()
    msg.header.frame_id, msg.header.stamp = frame_id, stamp
    msg.info = MapMetaData(map_load_time=stamp, resolution=info.resolution, width=info.width,
                           height=info.height, origin=info.origin)
    msg.data = np.flipud(values).astype(np.int8).ravel().tolist()
    return msg
