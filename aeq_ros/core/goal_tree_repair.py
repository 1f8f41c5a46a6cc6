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
The goal-rooted tree's repair after a map change, compiled (the proof is in :mod:`goal_tree`).

One pass finds the changed cells and the threshold T of the cost decreases; one pass judges
every certain cell by walking its ``toward`` chain, each cell judged once (a chain stops at a
judged cell); one pass drops the judged-invalid cells and the open list; one pass opens again
the neighbours of the certain cells, trying the moves into them on the new map.
"""

from aeq_ros.core.go_explore import heuristic
from aeq_ros.core.goal_tree_search import (
    aim_at, C_AIM, C_CERTAIN, C_GOAL, C_HEAP_SIZE, C_MOVES, C_MOVES_TRIED, DROPPED, KEPT,
    NO_MOVE, NOT_QUEUED, open_goal, SURE, try_moves_into, UNSEEN)
from aeq_ros.core.grid import MOVE_COL_OFFSETS, MOVE_ROW_OFFSETS
from numba import njit
import numpy as np

# summary: cells changed, of them dearer (blocked, cost rose), cheaper (freed, cost fell);
# certain cells dropped, kept; cells open after; moves tried in the repair; 1 if rebuilt.
S_CHANGED, S_DEARER, S_CHEAPER, S_DROPPED, S_KEPT, S_OPEN, S_MOVES, S_REBUILT = range(8)
N_SUMMARY = 8


@njit(cache=True)
def _changes(fields: tuple, new_blocked: np.ndarray, new_costs: np.ndarray,
             summary: np.ndarray) -> float:
    """Count the changed cells; return T, the least cost a path made cheaper can have."""
    blocked, costs, cost_to_goal, _, _, state, _, _, counters, _ = fields
    rows, cols = blocked.shape
    moves = counters[C_MOVES]
    goal = counters[C_GOAL]
    goal_row, goal_col = goal // cols, goal % cols
    threshold = np.inf
    for row in range(rows):
        for col in range(cols):
            was, now = blocked[row, col], new_blocked[row, col]
            if was == now and (now or costs[row, col] == new_costs[row, col]):
                continue
            summary[S_CHANGED] += 1
            if now or (not was and new_costs[row, col] > costs[row, col]):
                summary[S_DEARER] += 1
                continue
            summary[S_CHEAPER] += 1
            # Heads of the cheaper moves: the cell, and when it was freed every neighbour
            # (moves out of it, diagonals past it as a corner).
            spread = 1 if was else 0
            for head_row in range(max(0, row - spread), min(rows, row + spread + 1)):
                for head_col in range(max(0, col - spread), min(cols, col + spread + 1)):
                    if moves == 4 and head_row != row and head_col != col:
                        continue
                    head = head_row * cols + head_col
                    bound = cost_to_goal[head] if state[head] == SURE else \
                        heuristic(head_row, head_col, goal_row, goal_col, moves)
                    threshold = min(threshold, bound + 1.0)
    return threshold


@njit(cache=True)
def _drop_seeds(fields: tuple, new_blocked: np.ndarray, new_costs: np.ndarray,
                threshold: float) -> None:
    """
    Mark DROPPED every certain cell whose own cost may be wrong on the new map.

    That is a cell now blocked, one whose tree edge enters a changed cell (dearer or, which T
    covers too, cheaper), one whose diagonal tree edge cuts a corner now blocked, and, when T is
    finite, every cell above T. All but the last are changed cells or their neighbours.
    """
    blocked, costs, cost_to_goal, _, toward, state, _, _, counters, _ = fields
    rows, cols = blocked.shape
    moves = counters[C_MOVES]
    if threshold < np.inf:
        for cell in range(state.size):
            if state[cell] == SURE and cost_to_goal[cell] > threshold:
                state[cell] = DROPPED
    for row in range(rows):
        for col in range(cols):
            was, now = blocked[row, col], new_blocked[row, col]
            if was == now and (now or costs[row, col] == new_costs[row, col]):
                continue
            cell = row * cols + col
            if state[cell] == SURE and now:
                state[cell] = DROPPED
            for move in range(moves):
                near_row, near_col = row - MOVE_ROW_OFFSETS[move], col - MOVE_COL_OFFSETS[move]
                if near_row < 0 or near_col < 0 or near_row >= rows or near_col >= cols:
                    continue
                near = near_row * cols + near_col
                if state[near] != SURE:
                    continue
                if toward[near] == move:
                    state[near] = DROPPED  # its tree edge enters the changed cell
                    continue
                edge = toward[near]
                if now and edge >= 4 and edge != NO_MOVE:
                    to_row = near_row + MOVE_ROW_OFFSETS[edge]
                    to_col = near_col + MOVE_COL_OFFSETS[edge]
                    if (to_row == row and near_col == col) or (near_row == row and
                                                               to_col == col):
                        state[near] = DROPPED  # its diagonal tree edge cuts this corner


@njit(cache=True)
def _judge(fields: tuple) -> None:
    """Mark every certain cell KEPT or DROPPED: dropped if a cell on its chain up is dropped."""
    blocked, _, _, _, toward, state, _, _, counters, _ = fields
    cols = blocked.shape[1]
    goal = counters[C_GOAL]
    if state[goal] == SURE:
        state[goal] = KEPT
    for cell in range(state.size):
        if state[cell] != SURE:
            continue
        top = cell  # walk up to a judged cell: the goal is one
        while state[top] == SURE:
            move = toward[top]
            top += MOVE_ROW_OFFSETS[move] * cols + MOVE_COL_OFFSETS[move]
        verdict = state[top]
        walk = cell
        while walk != top:
            state[walk] = verdict
            move = toward[walk]
            walk += MOVE_ROW_OFFSETS[move] * cols + MOVE_COL_OFFSETS[move]


@njit(cache=True)
def repair_kernel(fields: tuple, new_blocked: np.ndarray, new_costs: np.ndarray,
                  summary: np.ndarray) -> float:
    """Repair the tree for the new map (same shape) in place; fill ``summary``; return T."""
    blocked, costs, cost_to_goal, _, toward, state, _, position, counters, _ = fields
    cols = blocked.shape[1]
    moves_before = counters[C_MOVES_TRIED]
    threshold = _changes(fields, new_blocked, new_costs, summary)
    goal = counters[C_GOAL]
    if summary[S_CHANGED] == 0:
        return threshold
    if new_blocked[goal // cols, goal % cols]:
        summary[S_REBUILT] = 1  # nothing can stay: start again from nothing
    else:
        _drop_seeds(fields, new_blocked, new_costs, threshold)
        _judge(fields)
    kept = 0
    for cell in range(state.size):
        if state[cell] == KEPT and summary[S_REBUILT] == 0:
            state[cell] = SURE
            kept += 1
        else:
            if state[cell] == DROPPED or state[cell] == KEPT:
                summary[S_DROPPED] += 1
            state[cell] = UNSEEN
            cost_to_goal[cell] = np.inf
            toward[cell] = NO_MOVE
        position[cell] = NOT_QUEUED
    summary[S_KEPT] = kept
    counters[C_CERTAIN] = kept
    blocked[:] = new_blocked
    costs[:] = new_costs
    counters[C_HEAP_SIZE] = 0
    for cell in range(state.size):
        if state[cell] == SURE:
            try_moves_into(fields, cell, cost_to_goal[cell], -1)
    aim = counters[C_AIM]
    aim_at(fields, aim if aim >= 0 else goal)
    counters[C_AIM] = aim
    open_goal(fields)
    summary[S_OPEN] = counters[C_HEAP_SIZE]
    summary[S_MOVES] = counters[C_MOVES_TRIED] - moves_before
    return threshold
