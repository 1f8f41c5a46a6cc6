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
The goal-rooted tree's arrays and its compiled backward search (see :mod:`goal_tree`).

Every kernel takes the tree's arrays as one plain tuple in :class:`TreeArrays`' order (numba
types a plain tuple faster than a namedtuple, which a sub-millisecond answer notices). A move's
cost is derived where it is tried, as ``environment.step_cost`` forms it from
``trainer_arrays.travel_costs``: ``length * (1.0 + multiplier * float(cost) / MAX_COST)``.
"""

from typing import NamedTuple

from aeq_ros.core.learning.go_explore import heuristic
from aeq_ros.core.maps.environment import DIAGONAL
from aeq_ros.core.maps.grid import MAX_COST, MOVE_COL_OFFSETS, MOVE_ROW_OFFSETS
from aeq_ros.core.maps.min_heap import pop_first, sift_up
from numba import njit
import numpy as np

# A cell's state: never reached by a tried move, open (its cost through a certain neighbour
# known), certain (its least cost to the goal known). The repair marks certain cells it has
# judged with the two states after them, for a moment.
UNSEEN, OPEN, SURE = 0, 1, 2
KEPT, DROPPED = 3, 4
NO_MOVE = 255  # ``toward`` of a cell with no parent (the goal, a cell not reached)
NOT_QUEUED = -1  # ``position`` of a cell not in the heap
# What plan returns: the budget ran out, the start is certain, no path to the goal exists.
MORE, CERTAIN, UNREACHABLE = 0, 1, 2
# counters: the goal cell, the moves (4 or 8), the heap's size, the start the keys are aimed at
# (-1: none), moves tried (environment steps), cells made certain, cells (certain) now.
C_GOAL, C_MOVES, C_HEAP_SIZE, C_AIM, C_MOVES_TRIED, C_MADE_CERTAIN, C_CERTAIN = range(7)
N_COUNTERS = 7


class TreeArrays(NamedTuple):
    """The whole state of a goal-rooted tree (28 bytes a cell, the map's two included)."""

    blocked: np.ndarray  # bool (rows, cols): the map as the last tried moves found it
    costs: np.ndarray  # uint8 (rows, cols), 0..MAX_COST (zeros when the map has no costs)
    cost_to_goal: np.ndarray  # float64 per cell: inf unless open or certain
    key: np.ndarray  # float64 per cell: cost_to_goal + heuristic to the aimed start, if open
    toward: np.ndarray  # uint8 per cell: the move from the cell to its parent (NO_MOVE: none)
    state: np.ndarray  # uint8 per cell: UNSEEN, OPEN or SURE
    heap: np.ndarray  # int32 per cell: the open cells, heap[:counters[C_HEAP_SIZE]]
    position: np.ndarray  # int32 per cell: a cell's slot in the heap (NOT_QUEUED)
    counters: np.ndarray  # int64, indexed by the C_* constants
    multiplier: np.ndarray  # float64 (1,): the cost travel multiplier (0: lengths only)


def new_arrays(blocked: np.ndarray, costs: np.ndarray, multiplier: float, moves: int,
               goal: int) -> TreeArrays:
    """Return a tree that knows nothing but the goal (copies of the map's arrays)."""
    cells = blocked.size
    arrays = TreeArrays(
        np.array(blocked, dtype=np.bool_, order='C'), np.array(costs, dtype=np.uint8, order='C'),
        np.full(cells, np.inf), np.zeros(cells), np.full(cells, NO_MOVE, dtype=np.uint8),
        np.zeros(cells, dtype=np.uint8), np.zeros(cells, dtype=np.int32),
        np.full(cells, NOT_QUEUED, dtype=np.int32), np.zeros(N_COUNTERS, dtype=np.int64),
        np.array([multiplier], dtype=np.float64))
    arrays.counters[C_GOAL] = goal
    arrays.counters[C_MOVES] = moves
    arrays.counters[C_AIM] = -1
    open_goal(tuple(arrays))
    return arrays


@njit(cache=True)
def open_goal(fields: tuple) -> None:
    """Open the goal (cost 0) unless it is blocked or already certain; nothing else is open."""
    blocked, _, cost_to_goal, key, toward, state, heap, position, counters, _ = fields
    goal = counters[C_GOAL]
    cols = blocked.shape[1]
    if state[goal] == SURE or blocked[goal // cols, goal % cols]:
        return
    cost_to_goal[goal] = 0.0
    key[goal] = 0.0
    toward[goal] = NO_MOVE
    state[goal] = OPEN
    heap[counters[C_HEAP_SIZE]] = goal
    position[goal] = counters[C_HEAP_SIZE]
    counters[C_HEAP_SIZE] += 1
    sift_up(heap, position, key, cost_to_goal, position[goal])


@njit(cache=True, inline='always')
def entry_costs(costs: np.ndarray, multiplier: float, row: int, col: int):
    """Return the costs of a straight and a diagonal move into a cell, as step_cost's."""
    travel = multiplier * float(costs[row, col]) / MAX_COST
    return 1.0 * (1.0 + travel), DIAGONAL * (1.0 + travel)


@njit(cache=True, inline='always')
def try_moves_into(fields: tuple, cell: int, through_cell: float, aim: int) -> None:
    """
    Try every move into ``cell`` (certain, cost ``through_cell``) from a cell not yet certain.

    Each tried move is an environment step: a reset to the neighbour (free, a state) and the
    move, which reads only the neighbour, the cell and, diagonally, the two corner cells. A
    neighbour it makes cheaper is opened or lowered in the heap, keyed for ``aim`` (-1: keys
    are set later).
    """
    blocked, costs, cost_to_goal, key, toward, state, heap, position, counters, mult = fields
    rows, cols = blocked.shape
    moves = counters[C_MOVES]
    row, col = cell // cols, cell % cols
    straight, diagonal = entry_costs(costs, mult[0], row, col)
    size = counters[C_HEAP_SIZE]
    for move in range(moves):
        from_row = row - MOVE_ROW_OFFSETS[move]
        from_col = col - MOVE_COL_OFFSETS[move]
        if from_row < 0 or from_col < 0 or from_row >= rows or from_col >= cols:
            continue
        source = from_row * cols + from_col
        if state[source] == SURE or blocked[from_row, from_col]:
            continue
        counters[C_MOVES_TRIED] += 1
        step = straight
        if move >= 4:
            if blocked[row, from_col] or blocked[from_row, col]:
                continue  # it cuts a blocked corner: the agent stays where it was
            step = diagonal
        through = through_cell + step
        if through >= cost_to_goal[source]:
            continue
        cost_to_goal[source] = through
        toward[source] = move
        if aim < 0:
            if state[source] == UNSEEN:
                state[source] = OPEN
                heap[size] = source
                size += 1
            continue
        key[source] = through + heuristic(from_row, from_col, aim // cols, aim % cols, moves)
        if state[source] == UNSEEN:
            state[source] = OPEN
            heap[size] = source
            position[source] = size
            size += 1
        sift_up(heap, position, key, cost_to_goal, position[source])
    counters[C_HEAP_SIZE] = size


@njit(cache=True)
def aim_at(fields: tuple, start: int) -> None:
    """Key every open cell for ``start`` and order the heap again (O(open cells))."""
    blocked, _, cost_to_goal, key, _, _, heap, position, counters, _ = fields
    cols = blocked.shape[1]
    moves = counters[C_MOVES]
    start_row, start_col = start // cols, start % cols
    size = counters[C_HEAP_SIZE]
    for slot in range(size):
        cell = heap[slot]
        key[cell] = cost_to_goal[cell] + heuristic(cell // cols, cell % cols, start_row,
                                                   start_col, moves)
        position[cell] = slot
    # heap[:slot] is a heap after each step; sift_up moves cells within it only.
    for slot in range(1, size):
        sift_up(heap, position, key, cost_to_goal, slot)
    counters[C_AIM] = start


@njit(cache=True, nogil=True)  # other threads run while it trains
def plan_kernel(fields: tuple, start: int, max_expansions: int) -> int:
    """Expand open cells, cheapest total first, until ``start`` is certain; return a status."""
    blocked, _, cost_to_goal, key, _, state, heap, position, counters, _ = fields
    cols = blocked.shape[1]
    if state[start] == SURE:
        return CERTAIN
    if blocked[start // cols, start % cols]:
        return UNREACHABLE
    if counters[C_AIM] != start:
        aim_at(fields, start)
    expansions = 0
    while counters[C_HEAP_SIZE] > 0:
        if expansions >= max_expansions:
            return MORE
        cell = heap[0]
        pop_first(heap, position, key, cost_to_goal, counters[C_HEAP_SIZE])
        counters[C_HEAP_SIZE] -= 1
        position[cell] = NOT_QUEUED
        state[cell] = SURE
        counters[C_MADE_CERTAIN] += 1
        counters[C_CERTAIN] += 1
        expansions += 1
        try_moves_into(fields, cell, cost_to_goal[cell], start)  # before the answer: kept
        if cell == start:
            return CERTAIN
    return UNREACHABLE


@njit(cache=True)
def path_kernel(fields: tuple, start: int) -> np.ndarray:
    """Return the cells (k, 2 int32 rows and columns) from a certain ``start`` to the goal."""
    blocked, _, _, _, toward, state, _, _, counters, _ = fields
    cols = blocked.shape[1]
    if state[start] != SURE:
        return np.empty((0, 2), dtype=np.int32)
    goal = counters[C_GOAL]
    steps = 0
    cell = start
    while cell != goal:
        move = toward[cell]
        cell += MOVE_ROW_OFFSETS[move] * cols + MOVE_COL_OFFSETS[move]
        steps += 1
    path = np.empty((steps + 1, 2), dtype=np.int32)
    cell = start
    for index in range(steps + 1):
        path[index, 0] = cell // cols
        path[index, 1] = cell % cols
        if index < steps:
            move = toward[cell]
            cell += MOVE_ROW_OFFSETS[move] * cols + MOVE_COL_OFFSETS[move]
    return path
