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

One pass lists the changed cells and finds the threshold T of the cost decreases; their
neighbourhoods give the cells whose own cost may be wrong; one pass judges every certain cell by
walking its ``toward`` chain, each cell judged once (a chain stops at a judged cell); one pass
drops the judged-invalid cells and the open list. The cells that may be open now (those dropped,
those open before, the changed cells and their neighbours) then try their moves into certain
cells on the new map: any other cell next to a certain one tried that move before, and its
outcome has not changed.
"""

from aeq_ros.core.learning.go_explore import heuristic
from aeq_ros.core.learning.goal_tree_search import (aim_at, C_AIM, C_CERTAIN, C_GOAL, C_HEAP_SIZE,
                                                    C_MOVES, C_MOVES_TRIED, DROPPED, entry_costs,
                                                    KEPT, NO_MOVE, NOT_QUEUED, OPEN, open_goal,
                                                    SURE, UNSEEN)
from aeq_ros.core.maps.grid import MOVE_COL_OFFSETS, MOVE_ROW_OFFSETS
from numba import njit
import numpy as np

# summary: cells changed, of them dearer (blocked, cost rose), cheaper (freed, cost fell);
# certain cells dropped, kept; cells open after; moves tried in the repair; 1 if rebuilt.
S_CHANGED, S_DEARER, S_CHEAPER, S_DROPPED, S_KEPT, S_OPEN, S_MOVES, S_REBUILT = range(8)
N_SUMMARY = 8


@njit(cache=True, inline='always')
def _words(array: np.ndarray) -> np.ndarray:
    """Return a flat array's whole 8-byte words (to skip 8 unchanged or unseen cells at once)."""
    flat = array.reshape(-1)
    return flat[:flat.size // 8 * 8].view(np.uint64)


@njit(cache=True)
def _changes(fields: tuple, new_blocked: np.ndarray, new_costs: np.ndarray,
             summary: np.ndarray, changed: np.ndarray) -> float:
    """List the changed cells in ``changed``; return T, the least a path made cheaper costs."""
    blocked, costs, cost_to_goal, _, _, state, _, _, counters, _ = fields
    rows, cols = blocked.shape
    moves = counters[C_MOVES]
    goal = counters[C_GOAL]
    goal_row, goal_col = goal // cols, goal % cols
    old_words, new_words = _words(blocked), _words(new_blocked)
    old_cost_words, new_cost_words = _words(costs), _words(new_costs)
    threshold = np.inf
    for block in range((state.size + 7) // 8):
        if block < old_words.size and old_words[block] == new_words[block] and \
                old_cost_words[block] == new_cost_words[block]:
            continue
        for cell in range(8 * block, min(state.size, 8 * block + 8)):
            row, col = cell // cols, cell % cols
            was, now = blocked[row, col], new_blocked[row, col]
            if was == now and (now or costs[row, col] == new_costs[row, col]):
                continue
            changed[summary[S_CHANGED]] = cell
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
def _drop_seeds(fields: tuple, new_blocked: np.ndarray, changed: np.ndarray, count: int,
                threshold: float) -> None:
    """
    Mark DROPPED every certain cell whose own cost may be wrong on the new map.

    That is a cell now blocked, one whose tree edge enters a changed cell (dearer or, which T
    covers too, cheaper), one whose diagonal tree edge cuts a corner now blocked, and, when T is
    finite, every cell above T. All but the last are changed cells or their neighbours.
    """
    blocked, _, cost_to_goal, _, toward, state, _, _, counters, _ = fields
    rows, cols = blocked.shape
    moves = counters[C_MOVES]
    if threshold < np.inf:
        for cell in range(state.size):
            if state[cell] == SURE and cost_to_goal[cell] > threshold:
                state[cell] = DROPPED
    for index in range(count):
        cell = changed[index]
        row, col = cell // cols, cell % cols
        now = new_blocked[row, col]
        if state[cell] == SURE and now:
            state[cell] = DROPPED
        for move in range(moves):
            near_row, near_col = row - MOVE_ROW_OFFSETS[move], col - MOVE_COL_OFFSETS[move]
            if near_row < 0 or near_col < 0 or near_row >= rows or near_col >= cols:
                continue
            near = near_row * cols + near_col
            if state[near] != SURE:
                continue
            edge = toward[near]
            if edge == move:
                state[near] = DROPPED  # its tree edge enters the changed cell
            elif now and edge >= 4 and edge != NO_MOVE:
                to_row = near_row + MOVE_ROW_OFFSETS[edge]
                to_col = near_col + MOVE_COL_OFFSETS[edge]
                if (to_row == row and near_col == col) or (near_row == row and to_col == col):
                    state[near] = DROPPED  # its diagonal tree edge cuts this corner


@njit(cache=True)
def _judge(fields: tuple) -> None:
    """Mark every certain cell KEPT or DROPPED: dropped if a cell on its chain up is dropped."""
    blocked, _, _, _, toward, state, _, _, counters, _ = fields
    cols = blocked.shape[1]
    goal = counters[C_GOAL]
    if state[goal] == SURE:
        state[goal] = KEPT
    words = _words(state)
    for block in range((state.size + 7) // 8):
        if block < words.size and words[block] == 0:
            continue  # eight unseen cells (a walk never makes a cell unseen)
        for cell in range(8 * block, min(state.size, 8 * block + 8)):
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
def _reset(fields: tuple, summary: np.ndarray) -> int:
    """Keep the KEPT cells; forget the dropped and open ones, listed pending in the heap."""
    _, _, cost_to_goal, _, toward, state, heap, position, _, _ = fields
    pending = 0
    words = _words(state)
    for block in range((state.size + 7) // 8):
        if block < words.size and words[block] == 0:
            continue  # eight unseen cells
        for cell in range(8 * block, min(state.size, 8 * block + 8)):
            if state[cell] == UNSEEN:
                continue
            if state[cell] == KEPT:
                state[cell] = SURE
                summary[S_KEPT] += 1
                continue
            if state[cell] != OPEN:
                summary[S_DROPPED] += 1
            state[cell] = OPEN  # pending: it may be open on the new map
            cost_to_goal[cell] = np.inf
            toward[cell] = NO_MOVE
            position[cell] = NOT_QUEUED
            heap[pending] = cell
            pending += 1
    return pending


@njit(cache=True)
def _pend_changes(fields: tuple, new_blocked: np.ndarray, new_costs: np.ndarray,
                  changed: np.ndarray, count: int, pending: int) -> int:
    """Take the new map at the changed cells; list them and their neighbours as pending."""
    blocked, costs, _, _, _, state, heap, _, counters, _ = fields
    rows, cols = blocked.shape
    moves = counters[C_MOVES]
    for index in range(count):
        cell = changed[index]
        row, col = cell // cols, cell % cols
        blocked[row, col] = new_blocked[row, col]
        costs[row, col] = new_costs[row, col]
    for index in range(count):
        cell = changed[index]
        row, col = cell // cols, cell % cols
        for move in range(-1, moves):
            near_row = row + (MOVE_ROW_OFFSETS[move] if move >= 0 else 0)
            near_col = col + (MOVE_COL_OFFSETS[move] if move >= 0 else 0)
            if near_row < 0 or near_col < 0 or near_row >= rows or near_col >= cols:
                continue
            near = near_row * cols + near_col
            if state[near] == UNSEEN:
                state[near] = OPEN
                heap[pending] = near
                pending += 1
    return pending


@njit(cache=True)
def _open_pending(fields: tuple, pending: int) -> None:
    """Open each pending free cell by its tried moves into certain cells (the least of them)."""
    blocked, costs, cost_to_goal, _, toward, state, heap, _, counters, multiplier = fields
    rows, cols = blocked.shape
    moves = counters[C_MOVES]
    size = 0
    for index in range(pending):
        cell = heap[index]
        row, col = cell // cols, cell % cols
        state[cell] = UNSEEN
        if blocked[row, col]:
            continue
        for move in range(moves):
            next_row, next_col = row + MOVE_ROW_OFFSETS[move], col + MOVE_COL_OFFSETS[move]
            if next_row < 0 or next_col < 0 or next_row >= rows or next_col >= cols:
                continue
            if state[next_row * cols + next_col] != SURE:
                continue
            counters[C_MOVES_TRIED] += 1
            if move >= 4 and (blocked[row, next_col] or blocked[next_row, col]):
                continue
            straight, diagonal = entry_costs(costs, multiplier[0], next_row, next_col)
            through = cost_to_goal[next_row * cols + next_col] + (diagonal if move >= 4
                                                                  else straight)
            if through < cost_to_goal[cell]:
                cost_to_goal[cell] = through
                toward[cell] = move
        if cost_to_goal[cell] < np.inf:
            state[cell] = OPEN
            heap[size] = cell  # size <= index: the list is read ahead of the heap's end
            size += 1
    counters[C_HEAP_SIZE] = size


@njit(cache=True, nogil=True)  # other threads run while it trains
def repair_kernel(fields: tuple, new_blocked: np.ndarray, new_costs: np.ndarray,
                  summary: np.ndarray) -> float:
    """Repair the tree for the new map (same shape) in place; fill ``summary``; return T."""
    blocked, _, _, _, _, state, _, _, counters, _ = fields
    cols = blocked.shape[1]
    moves_before = counters[C_MOVES_TRIED]
    changed = np.empty(state.size, dtype=np.int32)
    threshold = _changes(fields, new_blocked, new_costs, summary, changed)
    count = summary[S_CHANGED]
    goal = counters[C_GOAL]
    if count == 0:
        return threshold
    if new_blocked[goal // cols, goal % cols]:
        summary[S_REBUILT] = 1  # nothing can stay: start again from nothing
        for cell in range(state.size):
            if state[cell] == SURE:
                state[cell] = DROPPED
    else:
        _drop_seeds(fields, new_blocked, changed, count, threshold)
        _judge(fields)
    pending = _reset(fields, summary)
    counters[C_CERTAIN] = summary[S_KEPT]
    pending = _pend_changes(fields, new_blocked, new_costs, changed, count, pending)
    _open_pending(fields, pending)
    aim = counters[C_AIM]
    aim_at(fields, aim if aim >= 0 else goal)
    counters[C_AIM] = aim
    open_goal(fields)
    summary[S_OPEN] = counters[C_HEAP_SIZE]
    summary[S_MOVES] = counters[C_MOVES_TRIED] - moves_before
    return threshold
