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

"""OccupancyGrid messages: cell values in, the same values back, and a map's summary."""

from aeq_ros.core.maps.grid import Grid
from aeq_ros.messages.maps import (grid_to_occupancy, occupancy_summary, occupancy_values,
                                   occupancy_values_bottom_up)
import numpy as np
from test_messages_pose_checks import map_msg, STAMP  # noqa: I100 (the tests' own helpers)


def test_occupancy_summary_counts_occupied_between_and_unknown_cells():
    assert occupancy_summary(map_msg()) == (
        '3 x 2 cells at 0.5 m, 1 at 100 (occupied), 0 between 1 and 99, 1 unknown')


def test_a_scene_goes_out_bottom_row_first_and_reads_back_top_row_first():
    blocked = np.array([[True, False, False], [False, False, True]])
    msg = grid_to_occupancy(Grid(blocked, (0, 1), (1, 0)), 0.5, (1.0, 2.0, 0.0), 'map', STAMP)
    assert list(msg.data) == [0, 0, 100, 100, 0, 0]
    assert (occupancy_values(msg) == np.where(blocked, 100, 0)).all()
    assert (occupancy_values_bottom_up(msg) == np.where(blocked, 100, 0)[::-1]).all()
