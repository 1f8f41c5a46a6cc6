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
The ``go_explore`` learner: first return to the most promising cell reached, then explore it.

After Go-Explore (Ecoffet et al. 2021), with the simulator that the map provides: the agent may
be reset to any cell it has already reached. It keeps, for every cell it reached, the cheapest
return it knows from the start (``cost_to_come``, with the move it came by in ``parent``) and a
model of every move it tried. Each return goes to the reached, not yet explored cell whose
known cost plus an optimistic cost-to-go is least (an admissible heuristic from the goal's
coordinates alone: the distance with no obstacles), and tries every move from there: the four
actions, or eight with ``connectivity`` 8, each costing its length and, on a costmap, more near
obstacles (issue 16). Moves are
revealed only by trying them; the map is never read to plan.

A run ends when the cell chosen for the next return is the goal: every untried alternative is
then optimistically at least as costly as the known path, so that path is a least-cost path
(docs/real_maps.md). An episode is one band of returns: all returns whose optimistic total lies
within ``LAYER_WIDTH`` moves, so a run has about (optimum - straight-line distance) / 2
episodes, not one per return. The learner is deterministic: every seed gives the same run.
"""

from typing import NamedTuple

from aeq_ros.core.learning.kernel import (C_BEST_MOVES, C_CERTIFIED_EPISODE, C_CONVERGENCE_EPISODE,
                                          C_ENV_STEPS, C_EPISODE_STEPS, C_HEAP_SIZE, C_PATH_MOVES,
                                          C_PLANNING_UPDATES, C_STABLE_EPISODES, C_STOPPED, Heap,
                                          Learning, Model, Outputs, Problem)
from aeq_ros.core.maps.environment import DIAGONAL, OUTCOME_COLLISION, OUTCOME_GOAL, step_cost
from aeq_ros.core.maps.grid import MOVE_COL_OFFSETS, MOVE_ROW_OFFSETS
from aeq_ros.core.maps.min_heap import pop_first, sift_up
from numba import njit
import numpy as np

UNKNOWN = -1  # model_terminal of a move never tried (as prioritized_sweeping's)
NOT_QUEUED = -1  # heap_position of a cell that waits for no return
EXPLORED = -2  # heap_position of a cell whose moves were all tried
# As prioritized_sweeping's: the relative amount by which an unknown cost counts more than the
# optimistic one, in the values drawn for the views.
UNTRIED_MARGIN = 1e-9
UNREACHABLE = 2  # counters[C_STOPPED] once every reachable cell was explored without the goal
# Width of an episode's band of optimistic totals, in moves: on a 4-connected grid the totals of
# detours grow two moves at a time, so each episode is one total.
LAYER_WIDTH = 2.0
# progress: the open episode's return so far, the end of its band, the cost of the known path.
P_RETURN, P_LAYER_END, P_GOAL_COST = range(3)
N_PROGRESS = 3


@njit(cache=True)
def heuristic(row: int, col: int, goal_row: int, goal_col: int, moves: int) -> float:
    """
    Return the optimistic cost-to-go: the length to the goal on a grid with no obstacles.

    With 4 moves the Manhattan distance; with 8 the octile distance (diagonals first). No move
    costs less than its length, so it never exceeds the true cost (docs/real_maps.md).
    """
    d_row, d_col = abs(row - goal_row), abs(col - goal_col)
    if moves == 4:
        return float(d_row + d_col)
    return float(max(d_row, d_col)) + (DIAGONAL - 1.0) * float(min(d_row, d_col))


class Search(NamedTuple):
    """go_explore's own arrays: what it knows of the returns to the cells it reached."""

    cost_to_come: np.ndarray  # the least known cost from the start, per reached cell
    parent: np.ndarray  # the cell that least-cost return came from
    progress: np.ndarray  # N_PROGRESS floats, indexed by the P_* constants


@njit(cache=True)
def begin_run(problem: Problem, search: Search, heap: Heap, moves: int) -> int:
    """Put the start in the queue of returns; return the queue's size (1)."""
    cols = problem.blocked.shape[1]
    start = problem.start_row * cols + problem.start_col
    search.cost_to_come[start] = 0.0
    heap.priority[start] = heuristic(problem.start_row, problem.start_col, problem.goal_row,
                                     problem.goal_col, moves)
    heap.cells[0] = start
    heap.position[start] = 0
    search.progress[P_RETURN] = 0.0
    search.progress[P_LAYER_END] = heap.priority[start] + LAYER_WIDTH
    search.progress[P_GOAL_COST] = np.inf
    return 1


@njit(cache=True)
def explore_chunk(problem: Problem, search: Search, learning: Learning, model: Model,
                  heap: Heap, first_episode: int, max_episodes: int, max_returns: int,
                  out: Outputs) -> int:
    """
    Return and explore until ``max_episodes`` episodes end or ``max_returns`` returns are made.

    The arguments are the episodes kernel's groups (``kernel.Problem``, ``Learning``, ``Model``,
    ``Heap``, ``Outputs``) and go_explore's ``Search``; of ``Learning`` it uses the counters
    and the successes. All state lives in the arrays, so a call may stop in the middle of an
    episode and the next one goes on from there. Episode k's environment steps, return and
    greedy path go to ``out.*[k]`` (always greedy, every backup complete: epsilon and alpha 1),
    its success to ``learning.success[first_episode + k]``; ``counters[C_ENV_STEPS]`` counts
    every step. Returns the episodes ended; the last of a finished run is the one in which the
    goal was chosen (``heap.cells`` then holds it first).
    """
    blocked, travel, goal_row, goal_col = (problem.blocked, problem.travel, problem.goal_row,
                                           problem.goal_col)
    cost_to_come, parent, progress = search.cost_to_come, search.parent, search.progress
    counters, success = learning.counters, learning.success
    heap_cells, position, key = heap.cells, heap.position, heap.priority
    cols = blocked.shape[1]
    start = problem.start_row * cols + problem.start_col
    model_next, model_reward, model_terminal = model.next_cell, model.reward, model.terminal
    moves = model_terminal.shape[1]  # 4 or 8
    goal = goal_row * cols + goal_col
    ended = 0
    returns = 0
    episode_steps = 0
    size = counters[C_HEAP_SIZE]
    while ended < max_episodes and size > 0:
        cell = heap_cells[0]
        if cell == goal or key[cell] >= progress[P_LAYER_END]:
            # The band is over: the episode ends (with the goal chosen, the run ends).
            _end_episode(out, ended, counters[C_EPISODE_STEPS] + episode_steps,
                         progress[P_RETURN], cell == goal)
            known = position[goal] != NOT_QUEUED
            success[first_episode + ended] = 1 if known else 0
            if known and cost_to_come[goal] < progress[P_GOAL_COST]:
                progress[P_GOAL_COST] = cost_to_come[goal]
                counters[C_PATH_MOVES] = counters[C_BEST_MOVES] = _moves_to(goal, start, parent)
                counters[C_STABLE_EPISODES] = 0
            elif counters[C_PATH_MOVES] >= 0:
                counters[C_STABLE_EPISODES] += 1
            out.path_moves[ended] = counters[C_PATH_MOVES]
            ended += 1
            counters[C_EPISODE_STEPS] = 0
            episode_steps = 0
            progress[P_RETURN] = 0.0
            if cell == goal:  # certain: nothing untried can be cheaper
                episode = first_episode + ended - 1
                counters[C_CERTIFIED_EPISODE] = episode
                counters[C_CONVERGENCE_EPISODE] = episode - counters[C_STABLE_EPISODES]
                counters[C_STOPPED] = 1
                break
            while progress[P_LAYER_END] <= key[cell]:
                progress[P_LAYER_END] += LAYER_WIDTH
            continue
        if returns >= max_returns:
            break
        pop_first(heap_cells, position, key, cost_to_come, size)
        size -= 1
        position[cell] = EXPLORED
        returns += 1
        counters[C_PLANNING_UPDATES] += 1
        row, col = cell // cols, cell % cols
        for action in range(moves):
            if model_terminal[cell, action] != UNKNOWN:
                continue
            next_row, next_col, cost, outcome = step_cost(blocked, travel, row, col, action,
                                                          goal_row, goal_col)
            episode_steps += 1
            counters[C_ENV_STEPS] += 1
            reached = next_row * cols + next_col
            model_next[cell, action] = reached
            model_reward[cell, action] = -cost
            model_terminal[cell, action] = 1 if outcome == OUTCOME_GOAL or \
                outcome == OUTCOME_COLLISION else 0
            progress[P_RETURN] -= cost
            if reached == cell or position[reached] == EXPLORED:
                continue
            through = cost_to_come[cell] + cost
            if position[reached] != NOT_QUEUED and through >= cost_to_come[reached]:
                continue
            cost_to_come[reached] = through
            parent[reached] = cell
            key[reached] = through + heuristic(next_row, next_col, goal_row, goal_col, moves)
            if position[reached] == NOT_QUEUED:
                heap_cells[size] = reached
                position[reached] = size
                size += 1
            sift_up(heap_cells, position, key, cost_to_come, position[reached])
    counters[C_HEAP_SIZE] = size
    counters[C_EPISODE_STEPS] += episode_steps
    if size == 0 and ended < max_episodes and counters[C_STOPPED] == 0:
        # Every reachable cell explored without reaching the goal: the last episode ends.
        _end_episode(out, ended, counters[C_EPISODE_STEPS], progress[P_RETURN], False)
        success[first_episode + ended] = 0
        out.path_moves[ended] = -1
        counters[C_EPISODE_STEPS] = 0
        counters[C_STOPPED] = UNREACHABLE
        ended += 1
    return ended


@njit(cache=True, nogil=True)  # other threads run while it trains
def explore_fields(problem: tuple, search: tuple, learning: tuple, model: tuple, heap: tuple,
                   first_episode: int, max_episodes: int, max_returns: int, out: tuple) -> int:
    """Call :func:`explore_chunk` with each group a plain tuple (see kernel.train_fields)."""
    return explore_chunk(Problem(*problem), Search(*search), Learning(*learning), Model(*model),
                         Heap(*heap), first_episode, max_episodes, max_returns, Outputs(*out))


@njit(cache=True)
def _end_episode(out: Outputs, ended: int, steps: int, episode_return: float,
                 converged: bool) -> None:
    out.steps[ended] = steps
    out.returns[ended] = episode_return
    out.epsilon[ended] = 1.0  # always greedy (READING 1)
    out.alpha[ended] = 1.0  # every backup complete
    out.converged[ended] = 1 if converged else 0


@njit(cache=True)
def _moves_to(cell: int, start: int, parent: np.ndarray) -> int:
    moves = 0
    while cell != start:
        cell = parent[cell]
        moves += 1
    return moves


@njit(cache=True)
def path_to(cell: int, start: int, cols: int, parent: np.ndarray, path_out: np.ndarray) -> int:
    """Write the known path from the start to ``cell`` into ``path_out``; return its moves."""
    moves = _moves_to(cell, start, parent)
    walk = cell
    for index in range(moves, -1, -1):
        path_out[index, 0] = walk // cols
        path_out[index, 1] = walk % cols
        if index > 0:
            walk = parent[walk]
    return moves


@njit(cache=True)
def _unknown_cost(optimistic: float) -> float:
    return optimistic * (1.0 + UNTRIED_MARGIN) + UNTRIED_MARGIN


@njit(cache=True)
def model_values(model_next: np.ndarray, model_reward: np.ndarray,
                 model_terminal: np.ndarray, rows: int, cols: int, goal_row: int,
                 goal_col: int, goal_reward: float, q_out: np.ndarray) -> None:
    """
    Fill ``q_out`` with each move's value on the learned model (for the views).

    Values are backed up from the goal (worth ``goal_reward``) over tried moves only, cheapest
    first (Dijkstra on the model): a cell's value is the goal's reward less the least known cost
    from it. A cell the model does not join to the goal, and every untried move, keep their
    optimistic value (the goal's reward less the obstacle-free cost), made ``UNTRIED_MARGIN``
    worse so that a known path wins a tie with an unknown one and the greedy path is the known
    one; a move that stayed (a wall, the border) is worth its reward plus the value of staying.
    """
    cells = rows * cols
    moves = model_terminal.shape[1]
    goal = goal_row * cols + goal_col
    cost = np.full(cells, np.inf)
    heap = np.empty(cells, dtype=np.int64)
    position = np.full(cells, NOT_QUEUED, dtype=np.int64)
    cost[goal] = 0.0
    heap[0] = goal
    position[goal] = 0
    size = 1
    while size > 0:
        cell = heap[0]
        pop_first(heap, position, cost, cost, size)
        size -= 1
        position[cell] = EXPLORED
        row, col = cell // cols, cell % cols
        for action in range(moves):
            # The neighbour from which ``action`` leads here.
            from_row = row - MOVE_ROW_OFFSETS[action]
            from_col = col - MOVE_COL_OFFSETS[action]
            if from_row < 0 or from_col < 0 or from_row >= rows or from_col >= cols:
                continue
            source = from_row * cols + from_col
            if model_terminal[source, action] == UNKNOWN or \
                    model_next[source, action] != cell or position[source] == EXPLORED:
                continue
            through = cost[cell] - model_reward[source, action]
            if through < cost[source]:
                cost[source] = through
                if position[source] == NOT_QUEUED:
                    heap[size] = source
                    position[source] = size
                    size += 1
                sift_up(heap, position, cost, cost, position[source])
    for cell in range(cells):
        row, col = cell // cols, cell % cols
        if cost[cell] == np.inf:
            cost[cell] = _unknown_cost(heuristic(row, col, goal_row, goal_col, moves))
    for cell in range(cells):
        row, col = cell // cols, cell % cols
        for action in range(moves):
            if model_terminal[cell, action] != UNKNOWN:
                q_out[cell, action] = goal_reward + model_reward[cell, action] - \
                    cost[model_next[cell, action]]
                continue
            next_row = row + MOVE_ROW_OFFSETS[action]
            next_col = col + MOVE_COL_OFFSETS[action]
            if next_row < 0 or next_col < 0 or next_row >= rows or next_col >= cols:
                next_row, next_col = row, col
            length = DIAGONAL if action >= 4 else 1.0
            q_out[cell, action] = goal_reward - _unknown_cost(
                length + heuristic(next_row, next_col, goal_row, goal_col, moves))
