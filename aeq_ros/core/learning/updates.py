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
The update rules of the episodes kernel (``kernel.train_chunk``), one function each.

Each is called once per real step with the transition just made. Q-learning's (eq. 1)
bootstraps on the best value of the next state; the on-policy rule on the action taken
next; Dyna's adds planning updates on remembered transitions after the real one; the sweeping
rule records the move in a model and backs it up through that model (``sweeping.sweep``). An
algorithm's registry entry names its rule (``algorithms.Rule``). The behaviour policy they
share, epsilon-greedy with epsilon the greedy probability (READING 1), is here too. A new rule
adds its function here, its code to ``Rule`` and one branch in the kernel (docs/layout.md).
"""

from typing import TYPE_CHECKING

from aeq_ros.core.learning.paths import first_best_action
from aeq_ros.core.learning.sweeping import base_reward, sweep
from numba import njit
import numpy as np

if TYPE_CHECKING:  # the kernel's argument groups (the kernel imports this module)
    from aeq_ros.core.learning.kernel import Model

N_ACTIONS = 4


@njit(cache=True)
def choose_action(q_row: np.ndarray, epsilon: float, rng) -> int:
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
def max_value(q_row: np.ndarray) -> float:
    """Return the greatest value of one state's row."""
    best = q_row[0]
    for action in range(1, N_ACTIONS):
        if q_row[action] > best:
            best = q_row[action]
    return best


@njit(cache=True)
def _move_towards(q: np.ndarray, state: int, action: int, target: float, alpha: float,
                  policy_changed: bool) -> bool:
    """
    Move Q(state, action) by ``alpha`` towards ``target``; return whether the policy changed.

    Once a greedy action changed in this episode (``policy_changed``) the two argmax scans
    that tell it are skipped.
    """
    if policy_changed:
        q[state, action] += alpha * (target - q[state, action])
        return True
    greedy_before = first_best_action(q[state])
    q[state, action] += alpha * (target - q[state, action])
    return first_best_action(q[state]) != greedy_before


@njit(cache=True)
def q_learning_update(q: np.ndarray, state: int, action: int, reward: float, next_state: int,
                      terminal: bool, gamma: float, alpha: float, policy_changed: bool) -> bool:
    """
    Q-learning's update (eq. 1): bootstrap on the best value of the next state.

    A terminal step (goal, or a collision that ends the episode) does not bootstrap
    (READING 3). Returns whether a greedy action changed in this episode.
    """
    target = reward
    if not terminal:
        target += gamma * max_value(q[next_state])
    return _move_towards(q, state, action, target, alpha, policy_changed)


@njit(cache=True)
def on_policy_update(q: np.ndarray, state: int, action: int, reward: float, next_state: int,
                     next_action: int, terminal: bool, gamma: float, alpha: float,
                     policy_changed: bool) -> bool:
    """
    Update on policy: bootstrap on the value of the action taken next.

    The kernel chooses ``next_action`` (with ``choose_action``) before this update, and none
    after a terminal step, which does not bootstrap. Returns whether a greedy action changed
    in this episode.
    """
    target = reward
    if not terminal:
        target += gamma * q[next_state, next_action]
    return _move_towards(q, state, action, target, alpha, policy_changed)


@njit(cache=True)
def dyna_update(q: np.ndarray, gamma: float, alpha: float, planning_steps: int, state: int,
                action: int, reward: float, next_state: int, terminal: bool,
                model: 'Model', n_seen: int, rng) -> int:
    """
    Dyna-Q after the real update: remember the transition, then plan on remembered ones.

    The model (``kernel.Model``) keeps each tried move's last outcome, and ``seen_pairs``
    lists each tried (state, action) once, in the order first tried. ``planning_steps``
    Q-learning updates follow, each on a pair drawn uniformly from those. Returns how many
    pairs are remembered now.
    """
    if model.terminal[state, action] < 0:
        model.seen_pairs[n_seen] = state * N_ACTIONS + action
        n_seen += 1
    model.next_cell[state, action] = next_state
    model.reward[state, action] = reward
    model.terminal[state, action] = 1 if terminal else 0
    for _ in range(planning_steps):
        pair = model.seen_pairs[int(rng.random() * n_seen)]
        state = pair // N_ACTIONS
        action = pair % N_ACTIONS
        target = model.reward[state, action]
        if not model.terminal[state, action]:
            target += gamma * max_value(q[model.next_cell[state, action]])
        q[state, action] += alpha * (target - q[state, action])
    return n_seen


@njit(cache=True)
def sweeping_update(q: np.ndarray, cols: int, gamma: float, max_updates: int, state: int,
                    action: int, reward: float, outcome: int, next_state: int, terminal: bool,
                    model_next: np.ndarray, model_reward: np.ndarray, model_terminal: np.ndarray,
                    heap: np.ndarray, position: np.ndarray, priority: np.ndarray,
                    counters: np.ndarray, size_index: int) -> int:
    """
    Prioritized sweeping's update: remember the move, back it up fully, then sweep.

    The model is deterministic and the backup complete (alpha 1); the reward is eq. 6 without
    its distance term, which the optimistic initial values carry (``sweeping``). The change is
    propagated through the model most changed first, expanding at most ``max_updates`` states
    (0: all); the heap's size is ``counters[size_index]``. Returns the Q updates made.
    """
    learned = base_reward(reward, outcome)
    model_next[state, action] = next_state
    model_reward[state, action] = learned
    model_terminal[state, action] = 1 if terminal else 0
    target = learned if terminal else learned + gamma * max_value(q[next_state])
    return sweep(q, cols, gamma, state, action, target, model_next, model_reward,
                 model_terminal, heap, position, priority, counters, size_index, max_updates)
