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

"""A start or goal message checked as the learner checks it (the rule: core.maps.endpoints)."""

import math
from typing import Optional

from aeq_ros.core.maps.endpoints import endpoint_problem, frame_problem
from aeq_ros.core.maps.mapfile import FREE
from aeq_ros.messages.geometry import xy_to_cell
from aeq_ros.messages.maps import occupancy_values
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid


def pose_problem(msg, map_frame: Optional[str], what: str = 'pose') -> Optional[str]:
    """Say what makes a start or goal pose unusable (None when it is usable)."""
    position = (msg.pose.pose if hasattr(msg.pose, 'pose') else msg.pose).position
    if not all(math.isfinite(value) for value in (position.x, position.y)):
        return f'its position ({position.x}, {position.y}) is not finite'
    problem = frame_problem(what, msg.header.frame_id, map_frame or '')
    return None if problem is None else str(problem)


def pose_on_map_problem(pose: PoseStamped, msg: OccupancyGrid, occupied_from: int,
                        what: str) -> Optional[str]:
    """Say why a pose is not on a free cell of a map (None when it is), as the learner sees it."""
    x, y = pose.pose.position.x, pose.pose.position.y
    cell = xy_to_cell(x, y, msg.info)
    values = occupancy_values(msg)
    value = None if cell is None else int(values[cell])
    kind = 'unknown' if value is not None and value < 0 else 'occupied'
    problem = endpoint_problem(~((values >= FREE) & (values < occupied_from)), cell, what,
                               f'({x:.2f}, {y:.2f})', f'on an {kind} cell (value {value})')
    return None if problem is None else str(problem)
