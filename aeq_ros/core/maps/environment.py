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
The grid environment: the paper's moves and rewards, and the real-maps learners' moves.

One 4-connected move and its reward (eq. 6, READING 3 to 5), and the real-maps learners' moves
with their costs (4 or 8 of them, docs/real_maps.md).
"""

from typing import Optional, Tuple

from aeq_ros.core.maps.grid import (ACTION_COL_OFFSETS, ACTION_ROW_OFFSETS, Cell, Grid,
                                    MOVE_COL_OFFSETS, MOVE_ROW_OFFSETS)
from numba import njit
import numpy as np

# READING 5: the five cases of eq. 6.
REWARD_GOAL = 1.0
REWARD_COLLISION = -1.0
REWARD_CLOSER = 0.2
REWARD_FARTHER = -0.2
REWARD_OTHERWISE = -0.1

OUTCOME_MOVED = 0
OUTCOME_GOAL = 1
OUTCOME_COLLISION = 2
OUTCOME_BORDER = 3
DIAGONAL = 2.0 ** 0.5  # the length of a diagonal move, in cells


@njit(cache=True)
def step_cell(blocked: np.ndarray, row: int, col: int, action: int, goal_row: int,
              goal_col: int) -> Tuple[int, int, float, int]:
    """
    Move from (row, col); return the new row, column, the reward and an OUTCOME_* code.

    A collision (moving into a blocked cell) leaves the agent where it was and ends the episode
    (READING 4); so does reaching the goal. A move off the map leaves the agent in place with
    the "otherwise" reward and does not end the episode.
    """
    next_row = row + ACTION_ROW_OFFSETS[action]
    next_col = col + ACTION_COL_OFFSETS[action]
    if next_row < 0 or next_col < 0 or next_row >= blocked.shape[0] or \
            next_col >= blocked.shape[1]:
        return row, col, REWARD_OTHERWISE, OUTCOME_BORDER
    if blocked[next_row, next_col]:
        return row, col, REWARD_COLLISION, OUTCOME_COLLISION
    if next_row == goal_row and next_col == goal_col:
        return next_row, next_col, REWARD_GOAL, OUTCOME_GOAL
    # Squared Euclidean distance: for 4-connected moves it orders like Manhattan (READING 5).
    before = (row - goal_row) ** 2 + (col - goal_col) ** 2
    after = (next_row - goal_row) ** 2 + (next_col - goal_col) ** 2
    if after < before:
        return next_row, next_col, REWARD_CLOSER, OUTCOME_MOVED
    if after > before:
        return next_row, next_col, REWARD_FARTHER, OUTCOME_MOVED
    return next_row, next_col, REWARD_OTHERWISE, OUTCOME_MOVED


@njit(cache=True)
def step_cost(blocked: np.ndarray, travel: np.ndarray, row: int, col: int, move: int,
              goal_row: int, goal_col: int) -> Tuple[int, int, float, int]:
    """
    Make one of eight moves (``MOVE_*_OFFSETS``) for the real-maps learners; return its cost.

    Moves 0 to 3 are the actions of :func:`step_cell`, 4 to 7 the diagonals, which succeed only
    when both cells beside them are free too (no corner cutting, as nav2's grid planners). A
    move's cost is its length in cells (1, or sqrt 2 diagonally) times 1 + ``travel`` of the
    cell it enters (the costmap's share, docs/real_maps.md; a 1 x 1 ``travel`` means no costs),
    and its reward is minus that cost. A move into a blocked cell, past a blocked corner or off
    the map leaves the agent where it was at the cost of its length; it ends nothing: the
    learner that uses this never restarts from a bump.
    """
    d_row, d_col = MOVE_ROW_OFFSETS[move], MOVE_COL_OFFSETS[move]
    next_row, next_col = row + d_row, col + d_col
    length = DIAGONAL if move >= 4 else 1.0
    rows, cols = blocked.shape
    if next_row < 0 or next_col < 0 or next_row >= rows or next_col >= cols:
        return row, col, length, OUTCOME_BORDER
    if blocked[next_row, next_col] or (move >= 4 and (blocked[next_row, col] or
                                                      blocked[row, next_col])):
        return row, col, length, OUTCOME_COLLISION
    cost = length * (1.0 + travel[next_row, next_col]) if travel.shape[0] > 1 else length
    if next_row == goal_row and next_col == goal_col:
        return next_row, next_col, cost, OUTCOME_GOAL
    return next_row, next_col, cost, OUTCOME_MOVED


class GridEnv:
    """
    A Gymnasium-shaped view of the same dynamics, for people and tests (not the hot loop).

    ``reset()`` returns the start cell; ``step(action)`` returns
    ``(cell, reward, terminated, truncated)``. Reaching the goal or colliding terminates; the step
    cap truncates (READING 3).
    """

    def __init__(self, grid: Grid, max_steps: Optional[int] = None):
        self.grid = grid
        self.max_steps = max_steps or grid.rows * grid.cols
        self.cell = grid.start
        self.steps = 0

    def reset(self) -> Cell:
        """Put the agent back on the start cell."""
        self.cell = self.grid.start
        self.steps = 0
        return self.cell

    def step(self, action: int) -> Tuple[Cell, float, bool, bool]:
        """Apply one action (0 left, 1 right, 2 up, 3 down)."""
        if not 0 <= action < 4:
            raise ValueError(f'action must be 0 (left), 1 (right), 2 (up) or 3 (down), got '
                             f'{action}')
        row, col, reward, outcome = step_cell(self.grid.blocked, self.cell[0], self.cell[1],
                                              action, self.grid.goal[0], self.grid.goal[1])
        self.cell = (int(row), int(col))
        self.steps += 1
        terminated = outcome in (OUTCOME_GOAL, OUTCOME_COLLISION)
        truncated = not terminated and self.steps >= self.max_steps
        return self.cell, float(reward), terminated, truncated
