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

"""Start and goal messages checked as the learner checks them, with nav2's names."""

from aeq_ros.messages.maps import values_to_occupancy
from aeq_ros.messages.pose_checks import pose_on_map_problem, pose_problem
from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseStamped
import numpy as np

STAMP = Time(sec=12, nanosec=5)


def map_msg():
    """Return a 3 x 2 map at 0.5 m from (-1, 2): one occupied cell, one unknown."""
    values = np.zeros((2, 3), dtype=np.int8)  # OccupancyGrid order: row 0 at the bottom
    values[0, 1], values[1, 2] = 100, -1
    return values_to_occupancy(values, 0.5, (-1.0, 2.0), 'map', STAMP)


def test_pose_on_map_problem_names_off_map_occupied_and_unknown_cells():
    msg = map_msg()

    def problem(x, y):
        pose = PoseStamped()
        pose.pose.position.x, pose.pose.position.y = x, y
        return pose_on_map_problem(pose, msg, 50, 'goal')

    assert problem(-0.75, 2.25) is None
    assert problem(-0.25, 2.25) == ('GOAL_OCCUPIED: the goal (-0.25, 2.25) is on an occupied '
                                    'cell (value 100)')
    assert problem(0.25, 2.75) == ('GOAL_OCCUPIED: the goal (0.25, 2.75) is on an unknown cell '
                                   '(value -1)')
    assert problem(0.75, 2.25) == 'GOAL_OUTSIDE_MAP: the goal (0.75, 2.25) is not on the 3 x 2 map'


def test_pose_problem_names_a_position_that_is_not_finite_and_another_frame():
    pose = PoseStamped()
    pose.header.frame_id = 'map'
    assert pose_problem(pose, 'map') is None
    pose.pose.position.x = float('nan')
    assert 'is not finite' in pose_problem(pose, 'map')
    pose.pose.position.x, pose.header.frame_id = 1.0, 'odom'
    assert pose_problem(pose, 'map').startswith("TF_ERROR: the pose is in frame 'odom'")
    assert pose_problem(pose, None) is None  # no map yet: the frame is checked when it comes
