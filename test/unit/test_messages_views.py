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

"""aeq/value as RViz is sent it, and the little tables the message tests share."""

from aeq_ros.core.learning.values import learned_cells
from aeq_ros.messages.geometry import yaw_to_quaternion
from aeq_ros.messages.views import value_grid
from builtin_interfaces.msg import Time
from nav_msgs.msg import MapMetaData
from test_values import Q  # noqa: I100 (the made-up table the message tests share)

STAMP = Time(sec=12, nanosec=5)


def learned_in(q, info):
    """Return the cells learned in of a Q-table that started at 0."""
    return learned_cells(q, 0.0, (info.height, info.width))


def info_of(width, height, resolution=0.5, x=-1.0, y=2.0, yaw=0.0):
    """Map metadata with an origin that is not (0, 0)."""
    info = MapMetaData(resolution=resolution, width=width, height=height)
    info.origin.position.x, info.origin.position.y = x, y
    info.origin.orientation = yaw_to_quaternion(yaw)
    return info


def test_value_grid_is_the_scaled_values_in_occupancy_grid_order():
    info = info_of(3, 2)
    msg = value_grid(Q, learned_in(Q, info), info, 'map', STAMP)
    assert msg.header.frame_id == 'map' and msg.header.stamp == STAMP
    assert (msg.info.width, msg.info.height, msg.info.resolution) == (3, 2, 0.5)
    assert msg.info.origin == info.origin
    # Row 0 of an OccupancyGrid is the bottom row: the grid's row 1 comes first.
    assert list(msg.data) == [0, 64, 50, 71, 100, -1]
