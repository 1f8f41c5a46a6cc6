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

"""Tests of the optimum a plan is compared with (aeq_ros.core.serving.optimum), without ROS."""

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.maps.grid import Grid
from aeq_ros.core.serving.optimum import optimal_moves
import numpy as np

# A wall with one gap at the bottom: the shortest 4-connected path from (0, 0) to (0, 4) goes
# down to the gap and back up, 4 + 2 * 2 = 8 moves; with diagonals, none cutting the wall's
# corners, 6.
BLOCKED = np.array([[0, 0, 1, 0, 0],
                    [0, 0, 1, 0, 0],
                    [0, 0, 0, 0, 0]], dtype=bool)


def test_the_shortest_path_without_costs_and_the_least_cost_one_with_diagonals():
    grid = Grid(BLOCKED, (0, 0), (0, 4))
    assert optimal_moves(grid, LearnerConfig()) == 8
    assert optimal_moves(grid, LearnerConfig(), shortest=8) == 8  # a known length is reused
    assert optimal_moves(grid, LearnerConfig(connectivity=8)) == 6


def test_unreachable_and_too_large_give_none():
    walled = BLOCKED.copy()
    walled[2, 2] = True
    assert optimal_moves(Grid(walled, (0, 0), (0, 4)), LearnerConfig(connectivity=8)) is None
    grid = Grid(BLOCKED, (0, 0), (0, 4))
    assert optimal_moves(grid, LearnerConfig(connectivity=8), max_cells=14) is None
    assert optimal_moves(grid, LearnerConfig(connectivity=8), max_cells=None) == 6
