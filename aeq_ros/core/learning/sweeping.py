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
Prioritized sweeping (Moore and Atkeson 1993) over the transitions the agent experienced.

The ``prioritized_sweeping`` learner keeps a model of every (state, action) it has tried: the
next state, the reward and whether the episode ended. After each real step it backs the new
value up through the model, most changed states first, so one collision or one new corridor
reaches every state that depended on it before the next step.

Its initial Q-values are optimistic: the value each action would have on a grid of the same size
with no obstacles (``optimistic_q``), computed from the goal's coordinates and the grid's borders
only, never from the map. Like A*'s heuristic, they let the agent try only what could beat the
best path it knows. The distance term of eq. 6 is replaced by its potential-based form (Ng,
Harada and Russell 1999) with that obstacle-free value as the potential, which keeps the optimal
policy and makes the shortest path the optimum at any gamma below 1; as Wiewiora (2003) shows,
that is the same learner as the unshaped reward (``base_reward``) started from the potential,
which is what the tables hold (docs/real_maps.md).
"""

from aeq_ros.core.maps.environment import OUTCOME_MOVED, REWARD_GOAL, REWARD_OTHERWISE
from aeq_ros.core.maps.grid import ACTION_COL_OFFSETS, ACTION_ROW_OFFSETS
from aeq_ros.core.maps.min_heap import pop_first, sift_up
from numba import njit
import numpy as np

UNKNOWN = -1  # model_terminal of a (state, action) the agent has never tried
# An untried move is valued this much (relatively) below the obstacle-free value, so that between
# a tried path and an untried one of the same length the tried one wins: the agent explores only
# what could be strictly shorter, and the greedy path settles on moves it has tried. It must stay
# far below 1 - gamma (GAMMA_CEILING in config) and far above the rounding of long backups.
UNTRIED_MARGIN = 1e-9
# A backed-up value that moved by less than this (relatively) is not propagated further:
# rounding, not information.
CHANGE_TOLERANCE = 1e-14


def optimistic_q(rows: int, cols: int, goal_row: int, goal_col: int, gamma: float) -> np.ndarray:
    """
    Return each action's value on an obstacle-free grid of this size (rows * cols, 4).

    A move to a cell d moves from the goal is worth gamma**d (the goal's reward, d moves later);
    a move off the map stays, with the "otherwise" reward (READING 4). The powers are built by
    the same multiplication a backup does, so a backup along a free path reproduces them exactly.
    """
    powers = np.empty(rows + cols, dtype=np.float64)
    powers[0] = REWARD_GOAL
    for distance in range(1, rows + cols):
        powers[distance] = gamma * powers[distance - 1]
    row_index = np.arange(rows).reshape(-1, 1)
    col_index = np.arange(cols).reshape(1, -1)
    q = np.empty((rows, cols, 4), dtype=np.float64)
    here = np.abs(row_index - goal_row) + np.abs(col_index - goal_col)
    value_here = np.where(here > 0, powers[np.maximum(here - 1, 0)], 0.0)
    for action in range(4):
        next_row = row_index + ACTION_ROW_OFFSETS[action]
        next_col = col_index + ACTION_COL_OFFSETS[action]
        inside = (next_row >= 0) & (next_row < rows) & (next_col >= 0) & (next_col < cols)
        distance = np.abs(next_row - goal_row) + np.abs(next_col - goal_col)
        moved = powers[np.minimum(distance, rows + cols - 1)]
        stayed = REWARD_OTHERWISE + gamma * value_here
        q[:, :, action] = np.where(inside, moved, stayed)
    q -= UNTRIED_MARGIN * np.abs(q)
    q[goal_row, goal_col, :] = 0.0  # the goal ends the episode: its own values are never used
    return q.reshape(rows * cols, 4)


@njit(cache=True)
def base_reward(reward: float, outcome: int) -> float:
    """Eq. 6 without its distance term, which the potential carries instead."""
    return 0.0 if outcome == OUTCOME_MOVED else reward


@njit(cache=True)
def _value(q: np.ndarray, state: int) -> float:
    best = q[state, 0]
    for action in range(1, 4):
        if q[state, action] > best:
            best = q[state, action]
    return best


@njit(cache=True)
def _push(heap: np.ndarray, position: np.ndarray, priority: np.ndarray, counters: np.ndarray,
          size_index: int, state: int, amount: float) -> None:
    """
    Raise a state's urgency by ``amount`` (queue it if absent).

    The queue is ``min_heap``'s, lowest key first: ``priority`` holds minus each state's
    urgency, which also breaks its ties (then the lower state first).
    """
    if position[state] < 0:
        slot = counters[size_index]
        counters[size_index] += 1
        heap[slot] = state
        position[state] = slot
        priority[state] = -amount
    else:
        priority[state] -= amount
    sift_up(heap, position, priority, priority, position[state])


@njit(cache=True)
def _pop(heap: np.ndarray, position: np.ndarray, priority: np.ndarray, counters: np.ndarray,
         size_index: int) -> int:
    """Remove and return the most urgent state."""
    top = heap[0]
    pop_first(heap, position, priority, priority, counters[size_index])
    counters[size_index] -= 1
    position[top] = -1
    return top


@njit(cache=True)
def sweep(q: np.ndarray, cols: int, gamma: float, state: int, action: int, target: float,
          model_next: np.ndarray, model_reward: np.ndarray, model_terminal: np.ndarray,
          heap: np.ndarray, position: np.ndarray, priority: np.ndarray, counters: np.ndarray,
          size_index: int, max_updates: int) -> int:
    """
    Set Q(state, action) to ``target`` and back the change up through the model.

    Changes go both ways: a collision lowers values, and a tried move raises its value above the
    margin of untried ones (``UNTRIED_MARGIN``). Predecessors are the remembered (state, action)
    pairs whose remembered next state is the changed one; a grid cell can only be reached from
    its four neighbours or from itself, so those eight pairs are checked. At most
    ``max_updates`` states are expanded (0: until no value changes). Returns the number of Q
    updates made.
    """
    rows = q.shape[0] // cols
    before = _value(q, state)
    q[state, action] = target
    after = _value(q, state)
    if _changed(before, after):
        _push(heap, position, priority, counters, size_index, state, abs(before - after))
    updates = 1
    expanded = 0
    while counters[size_index] > 0 and (max_updates == 0 or expanded < max_updates):
        changed = _pop(heap, position, priority, counters, size_index)
        expanded += 1
        value = _value(q, changed)
        row, col = changed // cols, changed % cols
        for candidate in range(8):
            move = candidate % 4
            if candidate < 4:  # from the neighbour that this move leads from
                from_row = row - ACTION_ROW_OFFSETS[move]
                from_col = col - ACTION_COL_OFFSETS[move]
                if from_row < 0 or from_col < 0 or from_row >= rows or from_col >= cols:
                    continue
            else:  # from the cell itself (a move off the map stays)
                from_row, from_col = row, col
            source = from_row * cols + from_col
            if model_terminal[source, move] != 0 or model_next[source, move] != changed:
                continue
            backed_up = model_reward[source, move] + gamma * value
            if backed_up == q[source, move]:
                continue
            old_value = _value(q, source)
            q[source, move] = backed_up
            updates += 1
            new_value = _value(q, source)
            if _changed(old_value, new_value):
                _push(heap, position, priority, counters, size_index, source,
                      abs(old_value - new_value))
    return updates


@njit(cache=True)
def _changed(before: float, after: float) -> bool:
    return abs(after - before) > CHANGE_TOLERANCE * max(1e-300, abs(before))
