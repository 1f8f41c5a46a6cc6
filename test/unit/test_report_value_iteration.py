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

"""Q* of eq. 6 by value iteration: its greedy path, against BFS."""

from aeq_ros.core.maps.grid import Grid

from aeq_ros.core.maps.scenes import load_scene
from aeq_ros.report.value_iteration import optimal_q, reward_optimal_path
import numpy as np
import pytest


def test_reward_optimal_path_against_the_shortest_one():
    # At gamma 0.9 the reward of eq. 6 makes a 25 x 25 maze's optimal policy loop; on scene1
    # its greedy path is a shortest one.
    assert reward_optimal_path(load_scene('maze:25x25:1'), 0.9) is None
    assert len(reward_optimal_path(load_scene('scene1'), 0.9)) - 1 == 22


def test_optimal_q_on_a_corridor_by_hand():
    # One row of three free cells, goal at the right end: from the middle, right reaches the
    # goal (+1, terminal); from the left end, right is +0.2 then 1: 0.2 + 0.9 * 1 = 1.1.
    grid = Grid(np.zeros((1, 3), dtype=bool), (0, 0), (0, 2), 'corridor')
    q = optimal_q(grid, 0.9)
    right = 1  # actions: left, right, up, down
    assert q[1, right] == pytest.approx(1.0)
    assert q[0, right] == pytest.approx(1.1)
    assert reward_optimal_path(grid, 0.9) == [(0, 0), (0, 1), (0, 2)]
