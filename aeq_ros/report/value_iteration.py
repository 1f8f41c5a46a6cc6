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

"""The exact optimal Q-table of eq. 6 on a map, by value iteration: a yardstick like BFS."""

from typing import List, Optional

from aeq_ros.core.learning.paths import greedy_path
from aeq_ros.core.maps.environment import OUTCOME_COLLISION, OUTCOME_GOAL, step_cell
from aeq_ros.core.maps.grid import Cell, Grid
import numpy as np

MAX_SWEEPS = 200_000
TOLERANCE = 1e-12


def optimal_q(grid: Grid, gamma: float) -> np.ndarray:
    """Return Q*, the optimal Q-table of the reward of eq. 6 on this map at ``gamma``."""
    cells = grid.rows * grid.cols
    following = np.zeros((cells, 4), dtype=np.int64)
    reward = np.zeros((cells, 4))
    terminal = np.zeros((cells, 4), dtype=np.bool_)
    for row in range(grid.rows):
        for col in range(grid.cols):
            for action in range(4):
                n_row, n_col, value, outcome = step_cell(grid.blocked, row, col, action,
                                                         grid.goal[0], grid.goal[1])
                state = row * grid.cols + col
                following[state, action] = n_row * grid.cols + n_col
                reward[state, action] = value
                terminal[state, action] = outcome in (OUTCOME_GOAL, OUTCOME_COLLISION)
    q = np.zeros((cells, 4))
    for _ in range(MAX_SWEEPS):
        updated = reward + gamma * np.where(terminal, 0.0, q.max(axis=1)[following])
        change = float(np.abs(updated - q).max())
        q = updated
        if change < TOLERANCE:
            break
    return q


def reward_optimal_path(grid: Grid, gamma: float) -> Optional[List[Cell]]:
    """
    Return the greedy path of Q* on this map, or None when it never reaches the goal.

    It reads the whole map, as BFS does, and no learner does: where this path is not a shortest
    one, or misses the goal, no learner that converges to Q* can end on the optimum.
    """
    return greedy_path(optimal_q(grid, gamma), grid)
