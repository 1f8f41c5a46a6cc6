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

"""aeq/policy: the greedy action of every learned cell as an arrow (a MarkerArray)."""

import math

from aeq_ros.core.learning.values import greedy_actions
from aeq_ros.core.maps.grid import MOVE_COL_OFFSETS, MOVE_ROW_OFFSETS
from aeq_ros.messages.geometry import geometry_of, quaternion_to_yaw
from geometry_msgs.msg import Point
from nav_msgs.msg import MapMetaData
import numpy as np
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

# A policy arrow, in cell sizes along its direction (forward, sideways): shaft, then head.
_ARROW_TIP = 0.4
_ARROW_HEAD = (0.25, 0.12)
POLICY_COLOUR = ColorRGBA(r=0.1, g=0.45, b=1.0, a=1.0)
# More arrows than this cost seconds to build (rclpy makes one Point object per end) and are too
# dense to read in RViz.
MAX_ARROWS = 10_000


def policy_markers(q: np.ndarray, learned: np.ndarray, info: MapMetaData, frame_id: str,
                   stamp, max_arrows: int = MAX_ARROWS) -> MarkerArray:
    """
    aeq/policy: one LINE_LIST of arrows, the greedy action of every learned cell.

    Each arrow starts at the cell's centre and points to the neighbour its greedy action moves
    to (ties to the first of left, right, up, down, as the greedy path); it is three segments, a
    shaft and two head strokes. With more than ``max_arrows`` learned cells, only those of every
    k-th row and column get one, k the smallest that leaves at most ``max_arrows``. Without a
    learned cell the array holds one DELETEALL.
    """
    shape = (info.height, info.width)
    learned = np.asarray(learned).reshape(shape)
    stride = max(1, math.isqrt(int(np.count_nonzero(learned)) // max(1, max_arrows)))
    while np.count_nonzero(learned[::stride, ::stride]) > max_arrows:
        stride += 1
    shown = np.zeros_like(learned)
    shown[::stride, ::stride] = learned[::stride, ::stride]
    rows, cols = np.nonzero(shown)
    marker = Marker(ns='aeq/policy', id=0, type=Marker.LINE_LIST, color=POLICY_COLOUR)
    marker.header.frame_id, marker.header.stamp = frame_id, stamp
    if rows.size == 0:
        marker.action = Marker.DELETEALL
        return MarkerArray(markers=[marker])
    actions = greedy_actions(q, shape)[rows, cols]
    yaw = quaternion_to_yaw(info.origin.orientation)
    # The action's direction in the map frame: a column is +x, a row up is +y, then the yaw.
    # (MOVE_* are the four actions, then the diagonals of connectivity 8; arrows have unit length.)
    length = np.hypot(MOVE_COL_OFFSETS[actions], MOVE_ROW_OFFSETS[actions])
    local_x, local_y = MOVE_COL_OFFSETS[actions] / length, -MOVE_ROW_OFFSETS[actions] / length
    forward = np.stack([local_x * math.cos(yaw) - local_y * math.sin(yaw),
                        local_x * math.sin(yaw) + local_y * math.cos(yaw)], axis=1)
    side = np.stack([-forward[:, 1], forward[:, 0]], axis=1)
    centre = geometry_of(info).centres_of(np.stack([rows, cols], axis=1))
    size = info.resolution
    tip = centre + _ARROW_TIP * size * forward
    back = tip - _ARROW_HEAD[0] * size * forward
    ends = [centre, tip, tip, back + _ARROW_HEAD[1] * size * side,
            tip, back - _ARROW_HEAD[1] * size * side]
    points = np.stack(ends, axis=1).reshape(-1, 2)
    marker.action = Marker.ADD
    marker.pose.orientation.w = 1.0
    marker.scale.x = 0.06 * size  # line width
    marker.points = [Point(x=x, y=y) for x, y in points.tolist()]
    return MarkerArray(markers=[marker])
