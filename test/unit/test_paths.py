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

"""Greedy paths and their turns (READING 9)."""

from aeq_ros.core.learning.paths import count_turns, greedy_path
from aeq_ros.core.maps.grid import Grid
from conftest import corridor, RIGHT
import numpy as np


def test_greedy_path_detects_loops_collisions_and_the_border():
    grid = corridor()
    q = np.zeros((3, 4))
    q[0, RIGHT] = q[1, RIGHT] = 1.0
    assert greedy_path(q, grid) == [(0, 0), (0, 1), (0, 2)]
    q[1] = [1.0, 0.0, 0.0, 0.0]           # back left: a loop
    assert greedy_path(q, grid) is None
    q[0] = [1.0, 0.0, 0.0, 0.0]           # off the map: stays in place
    assert greedy_path(q, grid) is None
    blocked = np.array([[False, True, False]])
    q[0] = [0.0, 1.0, 0.0, 0.0]           # into an obstacle
    assert greedy_path(q, Grid(blocked, (0, 0), (0, 2))) is None
    same = Grid(np.zeros((1, 1), dtype=bool), (0, 0), (0, 0))
    assert greedy_path(np.zeros((1, 4)), same) == [(0, 0)]


def test_turns():
    assert count_turns([(0, 0), (0, 1), (0, 2)]) == 0
    assert count_turns([(0, 0), (0, 1), (1, 1), (1, 2), (1, 3), (2, 3)]) == 3
    assert count_turns([(0, 0)]) == 0
