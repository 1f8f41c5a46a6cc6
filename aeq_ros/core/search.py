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
Searches over a grid's free cells: the breadth-first yardstick and the generators' repairs.

These are the only searches in the project. The learners never call them to act (READING 9):
they give the optimum for tests, benchmarks and the monitor, and check that maps connect.
"""

from collections import deque
from typing import List, Optional, Tuple

from aeq_ros.core.grid import ACTION_COL_OFFSETS, ACTION_ROW_OFFSETS, Cell, Grid
from numba import njit
import numpy as np


@njit(cache=True)
def _bfs_parents(blocked: np.ndarray, start_row: int, start_col: int, goal_row: int,
                 goal_col: int, parent: np.ndarray) -> bool:
    """Breadth-first search in the order left, right, up, down; fill ``parent`` (-1: unseen)."""
    rows, cols = blocked.shape
    parent[:] = -1
    queue = np.empty(rows * cols, dtype=np.int64)
    start, goal = start_row * cols + start_col, goal_row * cols + goal_col
    parent[start] = start
    queue[0] = start
    head, tail = 0, 1
    while head < tail:
        cell = queue[head]
        head += 1
        if cell == goal:
            return True
        row, col = cell // cols, cell % cols
        for action in range(4):
            next_row = row + ACTION_ROW_OFFSETS[action]
            next_col = col + ACTION_COL_OFFSETS[action]
            if 0 <= next_row < rows and 0 <= next_col < cols and \
                    not blocked[next_row, next_col]:
                neighbour = next_row * cols + next_col
                if parent[neighbour] < 0:
                    parent[neighbour] = cell
                    queue[tail] = neighbour
                    tail += 1
    return False


def shortest_path(grid: Grid) -> Optional[List[Cell]]:
    """Find a shortest 4-connected path from start to goal by BFS, or None when there is none."""
    if not (grid.is_free(grid.start) and grid.is_free(grid.goal)):
        return None
    parent = np.empty(grid.rows * grid.cols, dtype=np.int64)
    if not _bfs_parents(grid.blocked, grid.start[0], grid.start[1], grid.goal[0], grid.goal[1],
                        parent):
        return None
    cell = grid.goal[0] * grid.cols + grid.goal[1]
    start = grid.start[0] * grid.cols + grid.start[1]
    path = [cell]
    while cell != start:
        cell = int(parent[cell])
        path.append(cell)
    return [divmod(cell, grid.cols) for cell in reversed(path)]


def shortest_path_length(grid: Grid) -> Optional[int]:
    """Return the number of moves of a shortest path from start to goal (READING 9), or None."""
    path = shortest_path(grid)
    return None if path is None else len(path) - 1


def reachable(grid: Grid) -> bool:
    """Whether a free path joins the start to the goal."""
    return shortest_path(grid) is not None


def fewest_obstacles_path(blocked: np.ndarray, start: Cell, goal: Cell) -> List[Cell]:
    """0-1 breadth-first search: a 4-connected path from start to goal over fewest obstacles."""
    rows, cols = blocked.shape
    cost = np.full(blocked.shape, np.iinfo(np.int64).max, dtype=np.int64)
    previous = {}
    cost[start] = 0
    frontier = deque([start])
    while frontier:
        cell = frontier.popleft()
        for d_row, d_col in zip(ACTION_ROW_OFFSETS, ACTION_COL_OFFSETS):
            nxt = (cell[0] + int(d_row), cell[1] + int(d_col))
            if not (0 <= nxt[0] < rows and 0 <= nxt[1] < cols):
                continue
            step = 1 if blocked[nxt] else 0
            if cost[cell] + step < cost[nxt]:
                cost[nxt] = cost[cell] + step
                previous[nxt] = cell
                if step:
                    frontier.append(nxt)
                else:
                    frontier.appendleft(nxt)
    path = [goal]
    while path[-1] != start:
        path.append(previous[path[-1]])
    return path[::-1]


@njit(cache=True)
def _bfs_distances(blocked: np.ndarray, start: int, distance: np.ndarray) -> int:
    """Fill ``distance`` (moves from ``start``, -1 unreachable); return the farthest cell."""
    rows, cols = blocked.shape
    distance[:] = -1
    queue = np.empty(rows * cols, dtype=np.int64)
    distance[start] = 0
    queue[0] = start
    head, tail, farthest = 0, 1, start
    while head < tail:
        cell = queue[head]
        head += 1
        farthest = cell
        row, col = cell // cols, cell % cols
        for action in range(4):
            next_row = row + ACTION_ROW_OFFSETS[action]
            next_col = col + ACTION_COL_OFFSETS[action]
            if 0 <= next_row < rows and 0 <= next_col < cols and \
                    not blocked[next_row, next_col]:
                neighbour = next_row * cols + next_col
                if distance[neighbour] < 0:
                    distance[neighbour] = distance[cell] + 1
                    queue[tail] = neighbour
                    tail += 1
    return farthest


def far_apart_cells(blocked: np.ndarray, near: Cell) -> Optional[Tuple[Cell, Cell]]:
    """
    Return two free cells far apart (by moves) in the free region nearest to ``near``.

    Two breadth-first sweeps: the cell farthest from the free cell nearest ``near``, and the
    cell farthest from that one. Benchmarks and the report use it to choose a start and a goal
    on a real map; None when the map has no free cell.
    """
    free = np.argwhere(~blocked)
    if free.size == 0:
        return None
    seed = free[np.argmin(np.abs(free - np.asarray(near)).sum(axis=1))]
    cols = blocked.shape[1]
    distance = np.empty(blocked.size, dtype=np.int64)
    first = _bfs_distances(blocked, int(seed[0]) * cols + int(seed[1]), distance)
    second = _bfs_distances(blocked, first, distance)
    return divmod(int(first), cols), divmod(int(second), cols)
