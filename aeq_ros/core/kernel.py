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

Q-learning updates (eq. 1) serve AEQ, Q-learning and dyna_aeq; SARSA's on-policy update serves
SARSA; dyna_aeq adds simulated updates drawn from the transitions the agent experienced;
prioritized_sweeping backs each real step up through its model of them (``sweeping``). With
``NUMBA_DISABLE_JIT=1`` the same code runs as plain Python and gives bit-identical results,
because every random number comes from the NumPy Generator passed in.
"""

from aeq_ros.core.algorithms import Algorithm
from aeq_ros.core.environment import OUTCOME_COLLISION, OUTCOME_GOAL, step_cell
from aeq_ros.core.paths import first_best_action, greedy_path_into
from aeq_ros.core.schedules import learning_rate, schedule_epsilon
from aeq_ros.core.sweeping import base_reward, sweep
from numba import njit
import numpy as np

# The algorithms' codes, as compile-time constants of the kernel.
SARSA = int(Algorithm.SARSA)
DYNA_AEQ = int(Algorithm.DYNA_AEQ)
PRIORITIZED_SWEEPING = int(Algorithm.PRIORITIZED_SWEEPING)
N_ACTIONS = 4

# Layout of the float settings the kernel reads (one array keeps the kernel's signature short).
P_GAMMA, P_ALPHA_START, P_ALPHA_END, P_STEP1, P_STEP2, P_STEP3, P_RATE, P_EPSILON = range(8)
N_FLOAT_SETTINGS = 8
# ... and of the integer settings.
(I_ALGORITHM, I_SCHEDULE, I_EPISODES, I_T1, I_T2, I_T3, I_SUCCESS_WINDOW, I_MAX_STEPS,
 I_CONVERGENCE_WINDOW, I_PLANNING_STEPS, I_COLLISION_ENDS) = range(11)
N_INT_SETTINGS = 11
# Counters carried from one chunk to the next.
(C_SEEN_PAIRS, C_PATH_MOVES, C_STABLE_EPISODES, C_CONVERGENCE_EPISODE, C_ENV_STEPS,
 C_PLANNING_UPDATES, C_BEST_MOVES, C_HEAP_SIZE, C_CERTIFIED_EPISODE, C_STOPPED,
 C_EPISODE_STEPS) = range(11)
N_COUNTERS = 11


@njit(cache=True)
def _choose_action(q_row: np.ndarray, epsilon: float, rng) -> int:
    """
    Epsilon-greedy with epsilon the greedy probability (READING 1), ties broken at random.

    One uniform draw decides both whether to act greedily and which action: given u < epsilon,
    u / epsilon is again uniform on [0, 1) and picks among tied greedy actions; given
    u >= epsilon, (u - epsilon) / (1 - epsilon) is uniform and picks the random action.
    """
    draw = rng.random()
    if draw >= epsilon:
        return min(N_ACTIONS - 1, int((draw - epsilon) / (1.0 - epsilon) * N_ACTIONS))
    best_value = q_row[0]
    ties = 1
    for action in range(1, N_ACTIONS):
        if q_row[action] > best_value:
            best_value = q_row[action]
            ties = 1
        elif q_row[action] == best_value:
            ties += 1
    pick = min(ties - 1, int(draw / epsilon * ties))
    for action in range(N_ACTIONS):
        if q_row[action] == best_value:
            if pick == 0:
                return action
            pick -= 1
    return N_ACTIONS - 1


@njit(cache=True)
def _max_value(q_row: np.ndarray) -> float:
    best = q_row[0]
    for action in range(1, N_ACTIONS):
        if q_row[action] > best:
            best = q_row[action]
    return best


@njit(cache=True)
def _plan(q: np.ndarray, gamma: float, alpha: float, updates: int, model_next: np.ndarray,
          model_reward: np.ndarray, model_terminal: np.ndarray, seen_pairs: np.ndarray,
          n_seen: int, rng) -> None:
    """Dyna-Q planning: Q-learning updates on remembered (state, action) pairs only."""
    for _ in range(updates):
        pair = seen_pairs[int(rng.random() * n_seen)]
        state = pair // N_ACTIONS
        action = pair % N_ACTIONS
        target = model_reward[state, action]
        if not model_terminal[state, action]:
            target += gamma * _max_value(q[model_next[state, action]])
        q[state, action] += alpha * (target - q[state, action])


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
def train_chunk(q: np.ndarray, blocked: np.ndarray, start_row: int, start_col: int,
                goal_row: int, goal_col: int, float_settings: np.ndarray,
                int_settings: np.ndarray, first_episode: int, n_episodes: int,
                success_history: np.ndarray, counters: np.ndarray, path: np.ndarray,
                scratch_path: np.ndarray, best_path: np.ndarray, visited: np.ndarray,
                model_next: np.ndarray, model_reward: np.ndarray, model_terminal: np.ndarray,
                seen_pairs: np.ndarray, heap: np.ndarray, heap_position: np.ndarray,
                heap_priority: np.ndarray, rng, out_steps: np.ndarray, out_return: np.ndarray,
                out_epsilon: np.ndarray, out_alpha: np.ndarray, out_path_moves: np.ndarray,
                out_converged: np.ndarray) -> int:
    """
    Train episodes first_episode .. first_episode + n_episodes - 1 in place; return how many.

    After each episode the greedy path is extracted into ``path`` and compared with the one before
    it, for convergence (READING 8); the shortest one seen is kept in ``best_path``. Results of
    episode k of the chunk go to ``out_*[k]``; success goes to
    ``success_history[first_episode + k]``. prioritized_sweeping stops early, once its greedy
    path is certain (every move of it tried, no backup pending) and has converged.
    """
    cols = blocked.shape[1]
    gamma = float_settings[P_GAMMA]
    algorithm = int_settings[I_ALGORITHM]
    episodes = int_settings[I_EPISODES]
    window = int_settings[I_SUCCESS_WINDOW]
    max_steps = int_settings[I_MAX_STEPS]
    planning_steps = int_settings[I_PLANNING_STEPS] if algorithm == DYNA_AEQ else 0
    sweeping = algorithm == PRIORITIZED_SWEEPING
    collision_ends = int_settings[I_COLLISION_ENDS] != 0
    for k in range(n_episodes):
        episode = first_episode + k
        # sRate: share of the last `window` episodes that reached the goal (READING 2).
        recent = 0
        counted = 0
        for earlier in range(max(0, episode - window), episode):
            recent += success_history[earlier]
            counted += 1
        success_rate = recent / counted if counted > 0 else 0.0
        epsilon = schedule_epsilon(
            int_settings[I_SCHEDULE], episode, episodes, success_rate, int_settings[I_T1],
            int_settings[I_T2], int_settings[I_T3], float_settings[P_STEP1],
            float_settings[P_STEP2], float_settings[P_STEP3], float_settings[P_RATE],
            float_settings[P_EPSILON])
        alpha = learning_rate(episode, episodes, float_settings[P_ALPHA_START],
                              float_settings[P_ALPHA_END])
        row, col = start_row, start_col
        state = row * cols + col
        action = _choose_action(q[state], epsilon, rng)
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
                # A deterministic model: remember the move, then back it up fully (alpha 1).
                learned = base_reward(reward, outcome)
                model_next[state, action] = next_state
                model_reward[state, action] = learned
                model_terminal[state, action] = 1 if terminal else 0
                target = learned if terminal else learned + gamma * _max_value(q[next_state])
                counters[C_PLANNING_UPDATES] += sweep(
                    q, cols, gamma, state, action, target, model_next, model_reward,
                    model_terminal, heap, heap_position, heap_priority, counters, C_HEAP_SIZE,
                    int_settings[I_PLANNING_STEPS])
            else:
                target = reward
                if algorithm == SARSA:
                    if not terminal:
                        next_action = _choose_action(q[next_state], epsilon, rng)
                        target += gamma * q[next_state, next_action]
                elif not terminal:
                    target += gamma * _max_value(q[next_state])
                if policy_changed:  # already known: skip the two argmax scans
                    q[state, action] += alpha * (target - q[state, action])
                else:
                    greedy_before = first_best_action(q[state])
                    q[state, action] += alpha * (target - q[state, action])
                    policy_changed = first_best_action(q[state]) != greedy_before
            if planning_steps > 0:
                if model_terminal[state, action] < 0:
                    seen_pairs[counters[C_SEEN_PAIRS]] = state * N_ACTIONS + action
                    counters[C_SEEN_PAIRS] += 1
                model_next[state, action] = next_state
                model_reward[state, action] = reward
                model_terminal[state, action] = 1 if terminal else 0
                _plan(q, gamma, alpha, planning_steps, model_next, model_reward,
                      model_terminal, seen_pairs, counters[C_SEEN_PAIRS], rng)
                counters[C_PLANNING_UPDATES] += planning_steps
            if terminal:
                reached = outcome == OUTCOME_GOAL
                break
            if steps >= max_steps:
                break
            row, col, state = next_row, next_col, next_state
            if algorithm == SARSA:
                action = next_action
            else:
                action = _choose_action(q[state], epsilon, rng)
        counters[C_ENV_STEPS] += steps
        success_history[episode] = 1 if reached else 0

        if not policy_changed:
            moves = counters[C_PATH_MOVES]
            same = moves >= 0
        else:
            moves = greedy_path_into(q, blocked, start_row, start_col, goal_row, goal_col,
                                     scratch_path, visited)
            same = moves >= 0 and moves == counters[C_PATH_MOVES]
        if same and policy_changed:
            for cell in range(moves + 1):
                if scratch_path[cell, 0] != path[cell, 0] or \
                        scratch_path[cell, 1] != path[cell, 1]:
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
                counters[C_STABLE_EPISODES] >= int_settings[I_CONVERGENCE_WINDOW]:
            counters[C_CONVERGENCE_EPISODE] = episode - int_settings[I_CONVERGENCE_WINDOW]

        out_steps[k] = steps
        out_return[k] = total_reward
        out_epsilon[k] = epsilon
        out_alpha[k] = alpha
        out_path_moves[k] = moves
        out_converged[k] = 1 if counters[C_CONVERGENCE_EPISODE] >= 0 else 0
        if sweeping:
            if counters[C_CERTIFIED_EPISODE] < 0 and _certified(
                    model_terminal, path, moves, cols, counters[C_HEAP_SIZE]):
                counters[C_CERTIFIED_EPISODE] = episode
            if counters[C_CERTIFIED_EPISODE] >= 0 and counters[C_CONVERGENCE_EPISODE] >= 0:
                counters[C_STOPPED] = 1
                return k + 1
    return n_episodes
