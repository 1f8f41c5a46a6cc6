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
Conversions between ROS messages and the core's types, one concern per module.

Grids in the core are drawn top row first (row 0 at the top, as a scene file or image shows
them); an OccupancyGrid stores row 0 at its origin, the bottom-left. Converting flips the rows.
Cell centres map to the map frame through the grid's resolution and origin (position and yaw).

    geometry       cells, poses and paths <-> metres in the map frame
    maps           OccupancyGrid built from and read into cell values, checked, described
    load_map       map_server's LoadMap result codes for a map file that failed
    pose_checks    a start or goal message checked (finite, frame, on a free cell)
    views          aeq/value and aeq/costmap: OccupancyGrid views of what a learner learned
    policy_arrows  aeq/policy: the greedy action of each learned cell as arrows
    episodes       the aeq/episode protocol: one DiagnosticStatus per episode, and its parser
    diagnostics    a node's state as a one-status DiagnosticArray
"""
