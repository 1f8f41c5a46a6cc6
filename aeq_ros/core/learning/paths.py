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

"""Paths: the greedy path of a Q-table (eq. 2), its turns and validity."""

from typing import List, Optional

from aeq_ros.core.maps.grid import ACTION_COL_OFFSETS, ACTION_ROW_OFFSETS, Cell, Grid
from numba import njit
import numpy as np


@njit(cache=True)
def first_best_action(q_row: np.ndarray) -> int:
    """Return the greedy action of one state; ties go to the first action, so paths are unique."""
    best = 0
    for action in range(1, q_row.shape[0]):
        if q_row[action] > q_row[best]:
            best = action
    return best


@njit(cache=True)
def greedy_path_into(q: np.ndarray, blocked: np.ndarray, start_row: int, start_col: int,
                     goal_row: int, goal_col: int, cells_out: np.ndarray,
                     visited: np.ndarray) -> int:
    """
    Follow the greedy action from the start; write the cells into ``cells_out``.

    Returns the number of moves to the goal, or -1 when the path collides, leaves the map (and so
    stays in place) or revisits a cell (a loop). ``visited`` is scratch space of rows * cols, all
    False on entry and again on return (only the path's cells are touched, so a long run's many
    extractions cost the path's length, not the map's size).
    """
    moves = _follow_greedy(q, blocked, start_row, start_col, goal_row, goal_col, cells_out,
                           visited)
    cols = blocked.shape[1]
    last = moves if moves >= 0 else -moves - 1
    for index in range(last + 1):
        visited[cells_out[index, 0] * cols + cells_out[index, 1]] = False
    return moves if moves >= 0 else -1


@njit(cache=True)
def _follow_greedy(q: np.ndarray, blocked: np.ndarray, start_row: int, start_col: int,
                   goal_row: int, goal_col: int, cells_out: np.ndarray,
                   visited: np.ndarray) -> int:
    """Return the moves to the goal, or -(moves written + 1) when the path fails."""
    cols = blocked.shape[1]
    row, col = start_row, start_col
    cells_out[0, 0] = row
    cells_out[0, 1] = col
    visited[row * cols + col] = True
    moves = 0
    while row != goal_row or col != goal_col:
        action = first_best_action(q[row * cols + col])
        row = row + ACTION_ROW_OFFSETS[action]
        col = col + ACTION_COL_OFFSETS[action]
        if row < 0 or col < 0 or row >= blocked.shape[0] or col >= cols:
            return -(moves + 1)
        if blocked[row, col] or visited[row * cols + col]:
            return -(moves + 1)
        visited[row * cols + col] = True
        moves += 1
        cells_out[moves, 0] = row
        cells_out[moves, 1] = col
    return moves


def greedy_path(q: np.ndarray, grid: Grid) -> Optional[List[Cell]]:
    """Return the greedy path from start to goal as a cell list, or None if it misses the goal."""
    cells = np.empty((grid.rows * grid.cols, 2), dtype=np.int64)
    visited = np.zeros(grid.rows * grid.cols, dtype=np.bool_)
    moves = greedy_path_into(q, grid.blocked, grid.start[0], grid.start[1], grid.goal[0],
                             grid.goal[1], cells, visited)
    if moves < 0:
        return None
    return [(int(row), int(col)) for row, col in cells[:moves + 1]]


def count_turns(path: List[Cell]) -> int:
    """Count the changes of direction along a path (the paper's "inflection points", READING 9)."""
    turns = 0
    for before, here, after in zip(path, path[1:], path[2:]):
        if (here[0] - before[0], here[1] - before[1]) != (after[0] - here[0], after[1] - here[1]):
            turns += 1
    return turns


def is_valid_path(path: List[Cell], grid: Grid) -> bool:
    """Whether a path runs over free cells in 4-connected moves from the start to the goal."""
    if not path or path[0] != grid.start or path[-1] != grid.goal:
        return False
    if not all(grid.is_free(cell) for cell in path):
        return False
    return all(abs(a[0] - b[0]) + abs(a[1] - b[1]) == 1 for a, b in zip(path, path[1:]))
