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
The training kernel, compiled with numba: one loop of episodes for every algorithm.

Its arguments come in named groups (``Problem``, ``Settings``, ``Learning``, ``Model``,
``Heap``, ``Outputs``: namedtuples of arrays and numbers, which numba compiles as structs).
Each step's update is one rule of ``updates``, the one the algorithm's registry entry names
(``AlgorithmSpec.rule``): Q-learning's (eq. 1), the on-policy one, or a sweep through a model
(``sweeping``); Dyna's planning follows it for the entries that draw remembered pairs, and the
entries that stop when certain stop once their path is. The kernel never names an algorithm. With
``NUMBA_DISABLE_JIT=1`` the same code runs as plain Python and gives bit-identical results,
because every random number comes from the NumPy Generator passed in.
"""

from typing import NamedTuple

from aeq_ros.core.learning.algorithms import Rule
from aeq_ros.core.learning.paths import greedy_path_into
from aeq_ros.core.learning.schedules import learning_rate, schedule_epsilon
from aeq_ros.core.learning.updates import (choose_action, dyna_update, on_policy_update,
                                           q_learning_update, sweeping_update)
from aeq_ros.core.maps.environment import OUTCOME_COLLISION, OUTCOME_GOAL, step_cell
from numba import njit
import numpy as np

# The update rules' codes, as compile-time constants of the kernel.
ON_POLICY = int(Rule.ON_POLICY)
SWEEPING = int(Rule.SWEEPING)
# Counters carried from one chunk to the next (``Learning.counters``, saved in checkpoints).
(C_SEEN_PAIRS, C_PATH_MOVES, C_STABLE_EPISODES, C_CONVERGENCE_EPISODE, C_ENV_STEPS,
 C_PLANNING_UPDATES, C_BEST_MOVES, C_HEAP_SIZE, C_CERTIFIED_EPISODE, C_STOPPED,
 C_EPISODE_STEPS) = range(11)
N_COUNTERS = 11


class Problem(NamedTuple):
    """The grid a run learns on (rows and columns as in ``Grid``: row 0 the top)."""

    blocked: np.ndarray  # (rows, cols) bool
    travel: np.ndarray  # what entering a cell costs beyond its length (costs); (1, 1): none
    start_row: int
    start_col: int
    goal_row: int
    goal_col: int


class Settings(NamedTuple):
    """The settings the episodes kernel reads, named as ``LearnerConfig``'s (codes as ints)."""

    rule: int  # Rule's code: the registry entry's update rule
    plans: bool  # Dyna's planning on remembered pairs after each real step (the entry's pairs)
    stops_when_certain: bool  # the entry's: stop once the path is certain and converged
    schedule: int  # Schedule's code
    episodes: int
    T1: int
    T2: int
    T3: int
    success_window: int
    max_steps: int  # the step cap of an episode (the grid's cells when the config says 0)
    convergence_window: int
    planning_steps: int
    collision_ends: bool
    gamma: float
    alpha_start: float
    alpha_end: float
    step1: float
    step2: float
    step3: float
    rate: float
    epsilon: float


class Learning(NamedTuple):
    """What a run has learned and keeps from one chunk to the next."""

    q: np.ndarray  # (cells, actions)
    counters: np.ndarray  # int64, indexed by the C_* constants
    success: np.ndarray  # int8 per episode trained (sRate reads it)
    path: np.ndarray  # (cells, 2): the greedy path after the last episode
    best_path: np.ndarray  # (cells, 2): the shortest greedy path seen
    scratch_path: np.ndarray  # (cells, 2): where the next greedy path is extracted
    visited: np.ndarray  # bool per cell, for the extraction


class Model(NamedTuple):
    """The moves tried, for the learners with a model (one element each for the others)."""

    next_cell: np.ndarray  # (cells, moves): the cell a move led to
    reward: np.ndarray  # (cells, moves)
    terminal: np.ndarray  # (cells, moves) int8: 1 it ended the episode, 0 not, -1 never tried
    seen_pairs: np.ndarray  # pairs: state * 4 + action of each tried move, first tried first


class Heap(NamedTuple):
    """An indexed priority queue of cells; its size is ``counters[C_HEAP_SIZE]``."""

    cells: np.ndarray  # the cells in heap order
    position: np.ndarray  # each cell's slot in ``cells``; negative: not queued
    priority: np.ndarray  # each cell's key, lowest first (min_heap; a return: its total cost)


class Outputs(NamedTuple):
    """What each episode of a chunk did: episode k of the chunk at ``[k]``."""

    steps: np.ndarray
    returns: np.ndarray
    epsilon: np.ndarray
    alpha: np.ndarray
    path_moves: np.ndarray  # moves of the greedy path after it; -1: it misses the goal
    converged: np.ndarray


@njit(cache=True)
def _success_rate(success: np.ndarray, episode: int, window: int) -> float:  # READING 2
    """Return sRate: the share of the last ``window`` episodes that reached the goal."""
    recent = 0
    counted = 0
    for earlier in range(max(0, episode - window), episode):
        recent += success[earlier]
        counted += 1
    return recent / counted if counted > 0 else 0.0


@njit(cache=True)
def _certified(model_terminal: np.ndarray, path: np.ndarray, moves: int, cols: int,
               heap_size: int) -> bool:
    """Whether the greedy path runs only over tried moves and no backup is pending."""
    if heap_size > 0 or moves < 0:
        return False
    for index in range(moves):
        d_row = path[index + 1, 0] - path[index, 0]
        d_col = path[index + 1, 1] - path[index, 1]
        action = 0 if d_col < 0 else 1 if d_col > 0 else 2 if d_row < 0 else 3
        if model_terminal[path[index, 0] * cols + path[index, 1], action] < 0:
            return False
    return True


@njit(cache=True)
def _follow_greedy_path(q: np.ndarray, blocked: np.ndarray, start_row: int, start_col: int,
                        goal_row: int, goal_col: int, counters: np.ndarray, path: np.ndarray,
                        best_path: np.ndarray, scratch_path: np.ndarray, visited: np.ndarray,
                        episode: int, policy_changed: bool, convergence_window: int) -> int:
    """
    Extract the greedy path after an episode, keep the shortest, track convergence (READING 8).

    Without a changed greedy action the path of the episode before still holds and is not
    extracted again. Returns its moves (-1: it misses the goal).
    """
    if not policy_changed:
        moves = counters[C_PATH_MOVES]
        same = moves >= 0
    else:
        moves = greedy_path_into(q, blocked, start_row, start_col, goal_row, goal_col,
                                 scratch_path, visited)
        same = moves >= 0 and moves == counters[C_PATH_MOVES]
    if same and policy_changed:
        for cell in range(moves + 1):
            if scratch_path[cell, 0] != path[cell, 0] or scratch_path[cell, 1] != path[cell, 1]:
                same = False
                break
    if moves >= 0 and not same:
        path[:moves + 1] = scratch_path[:moves + 1]
    if moves >= 0 and (counters[C_BEST_MOVES] < 0 or moves < counters[C_BEST_MOVES]):
        best_path[:moves + 1] = path[:moves + 1]
        counters[C_BEST_MOVES] = moves
    counters[C_PATH_MOVES] = moves
    counters[C_STABLE_EPISODES] = counters[C_STABLE_EPISODES] + 1 if same else 0
    if counters[C_CONVERGENCE_EPISODE] < 0 and moves >= 0 and \
            counters[C_STABLE_EPISODES] >= convergence_window:
        counters[C_CONVERGENCE_EPISODE] = episode - convergence_window
    return moves


@njit(cache=True)
def train_chunk(problem: Problem, settings: Settings, learning: Learning, model: Model,
                heap: Heap, rng, first_episode: int, n_episodes: int, out: Outputs) -> int:
    """
    Train episodes first_episode .. first_episode + n_episodes - 1 in place; return how many.

    After each episode the greedy path is extracted into ``learning.path`` and compared with the
    one before it, for convergence (READING 8); the shortest one seen is kept in
    ``learning.best_path``. Results of episode k of the chunk go to ``out.*[k]``; success goes
    to ``learning.success[first_episode + k]``. With ``stops_when_certain`` it stops early,
    once its greedy path is certain (every move of it tried, no backup pending) and has
    converged.
    """
    blocked, goal_row, goal_col = problem.blocked, problem.goal_row, problem.goal_col
    cols = blocked.shape[1]
    # The arrays as locals: numba counts references to a group's arrays each time the group is
    # passed on, which costs the hot loop; they are passed on one by one.
    q, counters, success = learning.q, learning.counters, learning.success
    path, best_path, scratch_path, visited = (learning.path, learning.best_path,
                                              learning.scratch_path, learning.visited)
    model_next, model_reward, model_terminal = model.next_cell, model.reward, model.terminal
    heap_cells, heap_position, heap_priority = heap.cells, heap.position, heap.priority
    start_row, start_col = problem.start_row, problem.start_col
    rule = settings.rule
    gamma = settings.gamma
    max_steps, collision_ends = settings.max_steps, settings.collision_ends
    planning_steps = settings.planning_steps if settings.plans else 0
    sweeping = rule == SWEEPING
    on_policy = rule == ON_POLICY
    stops_when_certain = settings.stops_when_certain
    for k in range(n_episodes):
        episode = first_episode + k
        epsilon = schedule_epsilon(
            settings.schedule, episode, settings.episodes,
            _success_rate(success, episode, settings.success_window), settings.T1,
            settings.T2, settings.T3, settings.step1, settings.step2, settings.step3,
            settings.rate, settings.epsilon)
        alpha = learning_rate(episode, settings.episodes, settings.alpha_start,
                              settings.alpha_end)
        row, col = start_row, start_col
        state = row * cols + col
        action = choose_action(q[state], epsilon, rng)
        total_reward = 0.0
        steps = 0
        reached = False
        # The greedy path can only change where a greedy action changed: without that, the path
        # of the last episode still holds and extracting it again is skipped.
        policy_changed = episode == 0 or planning_steps > 0 or sweeping
        while True:
            next_row, next_col, reward, outcome = step_cell(blocked, row, col, action,
                                                            goal_row, goal_col)
            steps += 1
            total_reward += reward
            next_state = next_row * cols + next_col
            # READING 3: goal and collision terminate (no bootstrap); the step cap truncates.
            # Without collision_ends_episode the agent stays, learns the wall and goes on.
            terminal = outcome == OUTCOME_GOAL or (outcome == OUTCOME_COLLISION and
                                                   collision_ends)
            next_action = 0
            if sweeping:
                counters[C_PLANNING_UPDATES] += sweeping_update(
                    q, cols, gamma, settings.planning_steps, state, action, reward, outcome,
                    next_state, terminal, model_next, model_reward, model_terminal, heap_cells,
                    heap_position, heap_priority, counters, C_HEAP_SIZE)
            elif on_policy:
                if not terminal:  # the action the rule bootstraps on, taken next
                    next_action = choose_action(q[next_state], epsilon, rng)
                policy_changed = on_policy_update(q, state, action, reward, next_state,
                                                  next_action, terminal, gamma, alpha,
                                                  policy_changed)
            else:
                policy_changed = q_learning_update(q, state, action, reward, next_state,
                                                   terminal, gamma, alpha, policy_changed)
            if planning_steps > 0:
                counters[C_SEEN_PAIRS] = dyna_update(
                    q, gamma, alpha, planning_steps, state, action, reward, next_state,
                    terminal, model, counters[C_SEEN_PAIRS], rng)
                counters[C_PLANNING_UPDATES] += planning_steps
            if terminal:
                reached = outcome == OUTCOME_GOAL
                break
            if steps >= max_steps:
                break
            row, col, state = next_row, next_col, next_state
            if on_policy:
                action = next_action
            else:
                action = choose_action(q[state], epsilon, rng)
        counters[C_ENV_STEPS] += steps
        success[episode] = 1 if reached else 0
        moves = _follow_greedy_path(q, blocked, start_row, start_col, goal_row, goal_col,
                                    counters, path, best_path, scratch_path, visited, episode,
                                    policy_changed, settings.convergence_window)
        out.steps[k] = steps
        out.returns[k] = total_reward
        out.epsilon[k] = epsilon
        out.alpha[k] = alpha
        out.path_moves[k] = moves
        out.converged[k] = 1 if counters[C_CONVERGENCE_EPISODE] >= 0 else 0
        if stops_when_certain:
            if counters[C_CERTIFIED_EPISODE] < 0 and _certified(
                    model_terminal, path, moves, cols, counters[C_HEAP_SIZE]):
                counters[C_CERTIFIED_EPISODE] = episode
            if counters[C_CERTIFIED_EPISODE] >= 0 and counters[C_CONVERGENCE_EPISODE] >= 0:
                counters[C_STOPPED] = 1
                return k + 1
    return n_episodes


@njit(cache=True, nogil=True)  # other threads run while it trains
def train_fields(problem: tuple, settings: tuple, learning: tuple, model: tuple, heap: tuple,
                 rng, first_episode: int, n_episodes: int, out: tuple) -> int:
    """
    Call :func:`train_chunk` with each group given as a plain tuple of its fields, in order.

    numba's dispatcher types a namedtuple argument some microseconds slower than a plain tuple,
    which a run of a millisecond notices: the Trainer calls this one.
    """
    return train_chunk(Problem(*problem), Settings(*settings), Learning(*learning),
                       Model(*model), Heap(*heap), rng, first_episode, n_episodes,
                       Outputs(*out))
