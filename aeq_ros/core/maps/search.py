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

These, and ``least_cost_path`` (Dijkstra over the cost-aware learner's moves and costs), are
the only searches in the project. The learners never call them to act (READING 9):
they give the optimum for tests, benchmarks and the monitor, and check that maps connect.
"""

from collections import deque
from typing import List, Optional, Tuple

from aeq_ros.core.maps.environment import step_cost
from aeq_ros.core.maps.grid import ACTION_COL_OFFSETS, ACTION_ROW_OFFSETS, Cell, Grid
from aeq_ros.core.maps.min_heap import pop_first, sift_up
from numba import njit
import numpy as np


@njit(cache=True)
def _breadth_first(blocked: np.ndarray, start: int, goal: int, parent: np.ndarray,
                   distance: np.ndarray) -> int:
    """
    Breadth-first search from ``start`` in the order left, right, up, down.

    Fills ``parent`` and ``distance`` (moves from the start; -1: not reached) and stops at
    ``goal`` (-1: never, sweep every reachable cell). Returns the last cell taken: the goal when
    it was reached, else the farthest reachable cell.
    """
    rows, cols = blocked.shape
    distance[:] = -1
    queue = np.empty(rows * cols, dtype=np.int64)
    parent[start] = start
    distance[start] = 0
    queue[0] = start
    head, tail, cell = 0, 1, start
    while head < tail:
        cell = queue[head]
        head += 1
        if cell == goal:
            return cell
        row, col = cell // cols, cell % cols
        for action in range(4):
            next_row = row + ACTION_ROW_OFFSETS[action]
            next_col = col + ACTION_COL_OFFSETS[action]
            if 0 <= next_row < rows and 0 <= next_col < cols and \
                    not blocked[next_row, next_col]:
                neighbour = next_row * cols + next_col
                if distance[neighbour] < 0:
                    distance[neighbour] = distance[cell] + 1
                    parent[neighbour] = cell
                    queue[tail] = neighbour
                    tail += 1
    return cell


def _bfs_parents(blocked: np.ndarray, start_row: int, start_col: int, goal_row: int,
                 goal_col: int, parent: np.ndarray) -> bool:
    """Fill ``parent`` by breadth-first search from the start; whether the goal was reached."""
    cols = blocked.shape[1]
    goal = goal_row * cols + goal_col
    distance = np.empty(blocked.size, dtype=np.int64)
    return _breadth_first(blocked, start_row * cols + start_col, goal, parent, distance) == goal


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


@njit(cache=True)
def _label_components(blocked: np.ndarray, labels: np.ndarray) -> int:
    """Flood-fill the 4-connected free regions; label them 0, 1, ...; return how many."""
    rows, cols = blocked.shape
    queue = np.empty(rows * cols, dtype=np.int32)
    count = 0
    for first in range(rows * cols):
        if labels[first] != -1 or blocked[first // cols, first % cols]:
            continue
        labels[first] = count
        queue[0] = first
        head, tail = 0, 1
        while head < tail:
            cell = queue[head]
            head += 1
            row, col = cell // cols, cell % cols
            for action in range(4):
                next_row = row + ACTION_ROW_OFFSETS[action]
                next_col = col + ACTION_COL_OFFSETS[action]
                if 0 <= next_row < rows and 0 <= next_col < cols and \
                        not blocked[next_row, next_col]:
                    neighbour = next_row * cols + next_col
                    if labels[neighbour] == -1:
                        labels[neighbour] = count
                        queue[tail] = neighbour
                        tail += 1
        count += 1
    return count


def component_labels(blocked: np.ndarray) -> np.ndarray:
    """
    Return each cell's 4-connected free region (int32, row-major; -1 for blocked cells).

    Two free cells are joined by a path exactly when their labels are equal, with 4 moves or
    with 8 without corner cutting (a diagonal needs both cells beside it free, so it has a
    4-connected detour). One pass per map answers every start and goal on it in O(1).
    """
    labels = np.full(blocked.size, -1, dtype=np.int32)
    _label_components(np.ascontiguousarray(blocked), labels)
    return labels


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
    parent = np.empty(blocked.size, dtype=np.int64)
    distance = np.empty(blocked.size, dtype=np.int64)
    first = _breadth_first(blocked, int(seed[0]) * cols + int(seed[1]), -1, parent, distance)
    second = _breadth_first(blocked, first, -1, parent, distance)
    return divmod(int(first), cols), divmod(int(second), cols)


@njit(cache=True)
def _least_cost(blocked: np.ndarray, travel: np.ndarray, start: int, goal: int, moves: int,
                parent: np.ndarray, cost: np.ndarray) -> float:
    """Dijkstra from ``start`` over 4 or 8 moves at their costs (``step_cost``'s); the goal's."""
    rows, cols = blocked.shape
    goal_row, goal_col = goal // cols, goal % cols
    heap = np.empty(rows * cols, dtype=np.int64)
    position = np.full(rows * cols, -1, dtype=np.int64)
    cost[:] = np.inf
    cost[start] = 0.0
    heap[0] = start
    position[start] = 0
    size = 1
    while size > 0:
        cell = heap[0]
        if cell == goal:
            return cost[goal]
        pop_first(heap, position, cost, cost, size)
        size -= 1
        position[cell] = -2
        row, col = cell // cols, cell % cols
        for move in range(moves):
            next_row, next_col, step, _ = step_cost(blocked, travel, row, col, move, goal_row,
                                                    goal_col)
            reached = next_row * cols + next_col
            if reached == cell or position[reached] == -2 or cost[cell] + step >= cost[reached]:
                continue
            cost[reached] = cost[cell] + step
            parent[reached] = cell
            if position[reached] == -1:
                heap[size] = reached
                position[reached] = size
                size += 1
            sift_up(heap, position, cost, cost, position[reached])
    return np.inf


def least_costs_from(blocked: np.ndarray, start: Cell, moves: int = 4,
                     travel: Optional[np.ndarray] = None) -> np.ndarray:
    """Return the least cost from ``start`` to every cell (inf where none), as least_cost_path."""
    rows, cols = blocked.shape
    cost = np.empty(rows * cols, dtype=np.float64)
    _least_cost(np.ascontiguousarray(blocked, dtype=np.bool_),
                np.zeros((1, 1)) if travel is None else travel, start[0] * cols + start[1], -1,
                moves, np.empty(rows * cols, dtype=np.int64), cost)
    return cost.reshape(rows, cols)


def least_cost_path(grid: Grid, moves: int = 4,
                    travel: Optional[np.ndarray] = None) -> Optional[Tuple[float, List[Cell]]]:
    """
    Return the least cost from start to goal and a path of it, or None when there is none.

    The yardstick of the cost-aware learner: the same moves (4 or 8, no corner cutting) and
    costs (``travel``, as ``Trainer.travel``; None: every move costs its length) as it learns.
    """
    if not (grid.is_free(grid.start) and grid.is_free(grid.goal)):
        return None
    cells = grid.rows * grid.cols
    parent = np.empty(cells, dtype=np.int64)
    cost = np.empty(cells, dtype=np.float64)
    start = grid.start[0] * grid.cols + grid.start[1]
    goal = grid.goal[0] * grid.cols + grid.goal[1]
    total = _least_cost(grid.blocked, np.zeros((1, 1)) if travel is None else travel, start,
                        goal, moves, parent, cost)
    if not np.isfinite(total):
        return None
    path = [goal]
    while path[-1] != start:
        path.append(int(parent[path[-1]]))
    return float(total), [divmod(cell, grid.cols) for cell in reversed(path)]
