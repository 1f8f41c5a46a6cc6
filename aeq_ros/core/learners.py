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
The training kernel (compiled with numba) and the Trainer that drives it in chunks.

One kernel serves every algorithm: Q-learning updates (eq. 1) for AEQ, Q-learning and dyna_aeq,
SARSA's on-policy update for SARSA; dyna_aeq adds simulated updates drawn from the transitions the
agent itself experienced. With ``NUMBA_DISABLE_JIT=1`` the same code runs as plain Python and gives
bit-identical results, because every random number comes from the NumPy Generator passed in.
"""

from dataclasses import dataclass
import json
import time
from typing import Dict, List, Optional

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.environment import OUTCOME_COLLISION, OUTCOME_GOAL, step_cell
from aeq_ros.core.grid import Cell, Grid
from aeq_ros.core.paths import count_turns, first_best_action, greedy_path_into
from aeq_ros.core.schedules import learning_rate, SCHEDULE_CODES, schedule_epsilon
from numba import njit
import numpy as np

ALGORITHM_CODES = {'aeq': 0, 'qlearning': 1, 'sarsa': 2, 'dyna_aeq': 3}
SARSA = 2
N_ACTIONS = 4

# Layout of the float settings the kernel reads (one array keeps the kernel's signature short).
P_GAMMA, P_ALPHA_START, P_ALPHA_END, P_STEP1, P_STEP2, P_STEP3, P_RATE, P_EPSILON = range(8)
N_FLOAT_SETTINGS = 8
# ... and of the integer settings.
(I_ALGORITHM, I_SCHEDULE, I_EPISODES, I_T1, I_T2, I_T3, I_SUCCESS_WINDOW, I_MAX_STEPS,
 I_CONVERGENCE_WINDOW, I_PLANNING_STEPS) = range(10)
N_INT_SETTINGS = 10
# Counters carried from one chunk to the next.
(C_SEEN_PAIRS, C_PATH_MOVES, C_STABLE_EPISODES, C_CONVERGENCE_EPISODE, C_ENV_STEPS,
 C_PLANNING_UPDATES) = range(6)
N_COUNTERS = 6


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
def train_chunk(q: np.ndarray, blocked: np.ndarray, start_row: int, start_col: int,
                goal_row: int, goal_col: int, float_settings: np.ndarray,
                int_settings: np.ndarray, first_episode: int, n_episodes: int,
                success_history: np.ndarray, counters: np.ndarray, path: np.ndarray,
                scratch_path: np.ndarray, visited: np.ndarray, model_next: np.ndarray,
                model_reward: np.ndarray, model_terminal: np.ndarray, seen_pairs: np.ndarray,
                rng, out_steps: np.ndarray, out_return: np.ndarray,
                out_epsilon: np.ndarray, out_alpha: np.ndarray, out_path_moves: np.ndarray,
                out_converged: np.ndarray) -> None:
    """
    Train episodes first_episode .. first_episode + n_episodes - 1 in place.

    After each episode the greedy path is extracted into ``path`` and compared with the one before
    it, for convergence (READING 8). Results of episode k of the chunk go to ``out_*[k]``;
    success goes to ``success_history[first_episode + k]``.
    """
    cols = blocked.shape[1]
    gamma = float_settings[P_GAMMA]
    algorithm = int_settings[I_ALGORITHM]
    episodes = int_settings[I_EPISODES]
    window = int_settings[I_SUCCESS_WINDOW]
    max_steps = int_settings[I_MAX_STEPS]
    planning_steps = int_settings[I_PLANNING_STEPS] if algorithm == 3 else 0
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
        policy_changed = episode == 0 or planning_steps > 0
        while True:
            next_row, next_col, reward, outcome = step_cell(blocked, row, col, action,
                                                            goal_row, goal_col)
            steps += 1
            total_reward += reward
            next_state = next_row * cols + next_col
            # READING 3: goal and collision terminate (no bootstrap); the step cap truncates.
            terminal = outcome == OUTCOME_GOAL or outcome == OUTCOME_COLLISION
            target = reward
            next_action = 0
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


@dataclass
class EpisodeResult:
    """What one training episode did, and the greedy path after it."""

    episode: int
    success: bool
    steps: int
    episode_return: float
    epsilon: float
    alpha: float
    path_length: Optional[int]
    converged: bool
    elapsed_s: float


class Trainer:
    """
    Train one algorithm on one grid, a chunk of episodes at a time.

    The Q-table, the Generator's state and every counter live here, so that a caller (the learner
    node, the experiment command) can stop between chunks and go on, or save and resume.
    """

    def __init__(self, grid: Grid, config: LearnerConfig,
                 rng: Optional[np.random.Generator] = None,
                 initial_q: Optional[np.ndarray] = None):
        config.validated()
        self.grid = grid
        self.config = config
        self.rng = rng if rng is not None else np.random.default_rng(config.seed)
        cells = grid.rows * grid.cols
        self.q = np.full((cells, N_ACTIONS), config.q_init, dtype=np.float64)
        if initial_q is not None:  # a warm start: what an earlier run on this shape learned
            if initial_q.shape != self.q.shape:
                raise ValueError(f'a warm start needs a Q-table of shape {self.q.shape}, got '
                                 f'{initial_q.shape}')
            self.q[:] = initial_q
        self.float_settings = np.array([
            config.gamma, config.alpha_start, config.alpha_end, config.step1, config.step2,
            config.step3, config.rate, config.epsilon], dtype=np.float64)
        self.int_settings = np.array([
            ALGORITHM_CODES[config.algorithm], SCHEDULE_CODES[config.schedule_name],
            config.episodes, config.T1, config.T2, config.T3, config.success_window,
            config.max_steps or cells, config.convergence_window, config.planning_steps],
            dtype=np.int64)
        budget = config.episodes
        # Per-episode history; 'success' doubles as the kernel's record for sRate.
        self.history = {
            'success': np.zeros(budget, dtype=np.int8), 'steps': np.zeros(budget, np.int64),
            'return': np.zeros(budget), 'epsilon': np.zeros(budget), 'alpha': np.zeros(budget),
            'path_moves': np.full(budget, -1, np.int64),
            'converged': np.zeros(budget, np.int8), 'elapsed_s': np.zeros(budget)}
        self.counters = np.zeros(N_COUNTERS, dtype=np.int64)
        self.counters[C_PATH_MOVES] = -1
        self.counters[C_CONVERGENCE_EPISODE] = -1
        self.path = np.zeros((cells, 2), dtype=np.int64)
        self._scratch_path = np.zeros((cells, 2), dtype=np.int64)
        self._visited = np.zeros(cells, dtype=np.bool_)
        dyna = config.algorithm == 'dyna_aeq'
        model_cells = cells if dyna else 1  # the model exists only for dyna_aeq
        self.model_next = np.zeros((model_cells, N_ACTIONS), dtype=np.int64)
        self.model_reward = np.zeros((model_cells, N_ACTIONS), dtype=np.float64)
        self.model_terminal = np.full((model_cells, N_ACTIONS), -1, dtype=np.int8)
        self.seen_pairs = np.zeros(model_cells * N_ACTIONS, dtype=np.int64)
        self.episode = 0
        self.elapsed_s = 0.0

    LEARNED_STATE = ('q', 'counters', 'path', 'model_next', 'model_reward', 'model_terminal',
                     'seen_pairs')

    def state_arrays(self) -> Dict[str, np.ndarray]:
        """
        Return everything a resumed run needs, as arrays (no pickling needed to save them).

        That is the learned state, the counters and the successes of the last
        ``success_window`` episodes (all sRate reads), so the size follows the map, not the
        episode budget; the per-episode history before a resume is not kept. The Generator's
        state goes in as its JSON text, so that a resumed run draws the same numbers the
        uninterrupted one would have.
        """
        arrays = {name: getattr(self, name) for name in self.LEARNED_STATE}
        arrays['recent_success'] = self.history['success'][self._recent_episodes()].copy()
        arrays['episode'] = np.array(self.episode, dtype=np.int64)
        arrays['elapsed_s'] = np.array(self.elapsed_s, dtype=np.float64)
        arrays['rng_state'] = np.array(json.dumps(self.rng.bit_generator.state))
        return arrays

    def _recent_episodes(self, episode: Optional[int] = None) -> slice:
        episode = self.episode if episode is None else episode
        return slice(max(0, episode - self.config.success_window), episode)

    def load_state_arrays(self, arrays: Dict[str, np.ndarray]) -> None:
        """
        Continue from :meth:`state_arrays` of a run with the same grid and settings.

        Shapes, types and the episode are checked before anything is copied: a ValueError
        leaves the trainer as it was. The values the kernel trusts are checked by the caller
        (aeq_ros.core.checkpoint) on the loaded trainer.
        """
        targets = {name: getattr(self, name) for name in self.LEARNED_STATE}
        episode = _whole_number(arrays.get('episode'), 'episode')
        if not 0 <= episode <= self.config.episodes:
            raise ValueError(f'saved episode {episode} is outside the budget of this run')
        recent = self._recent_episodes(episode)
        targets['recent_success'] = self.history['success'][recent]
        for name, target in targets.items():
            saved = arrays.get(name)
            if not isinstance(saved, np.ndarray) or saved.shape != target.shape or \
                    saved.dtype != target.dtype:
                found = 'nothing' if saved is None else f'{getattr(saved, "dtype", "?")} ' \
                    f'{getattr(saved, "shape", "?")}'
                raise ValueError(f'saved {name} is {found}, this run needs {target.dtype} '
                                 f'{target.shape}')
        elapsed = arrays.get('elapsed_s')
        if not isinstance(elapsed, np.ndarray) or elapsed.shape != () or \
                elapsed.dtype != np.float64 or not 0.0 <= float(elapsed) < float('inf'):
            raise ValueError('saved elapsed_s is not one finite number of seconds')
        try:
            state = json.loads(str(arrays['rng_state']))
            probe = np.random.Generator(type(self.rng.bit_generator)())
            probe.bit_generator.state = state  # raises on a state of another kind or shape
        except (KeyError, TypeError, ValueError, AttributeError) as error:
            raise ValueError(f'saved random state is unusable ({error})') from None
        for name, target in targets.items():
            target[...] = arrays[name]
        self.rng.bit_generator.state = state
        self.episode = episode
        self.elapsed_s = float(elapsed)

    @property
    def finished(self) -> bool:
        """Whether the whole budget of episodes has been trained."""
        return self.episode >= self.config.episodes

    @property
    def convergence_episode(self) -> Optional[int]:
        """First episode after which the greedy path stayed the same (READING 8), or None."""
        value = int(self.counters[C_CONVERGENCE_EPISODE])
        return None if value < 0 else value

    @property
    def env_steps(self) -> int:
        """Environment steps taken so far."""
        return int(self.counters[C_ENV_STEPS])

    def greedy_path(self) -> Optional[List[Cell]]:
        """Return the greedy path after the last episode trained, or None if it misses the goal."""
        moves = int(self.counters[C_PATH_MOVES])
        if self.episode == 0 or moves < 0:
            return None
        return [(int(row), int(col)) for row, col in self.path[:moves + 1]]

    def path_turns(self) -> Optional[int]:
        """Count the turns of the current greedy path, or return None if there is none."""
        path = self.greedy_path()
        return None if path is None else count_turns(path)

    def train(self, max_episodes: Optional[int] = None) -> range:
        """
        Train up to ``max_episodes`` more episodes (all that are left by default).

        Returns the range of episodes trained; :meth:`results` describes them.
        """
        first = self.episode
        left = self.config.episodes - first
        count = left if max_episodes is None else max(0, min(max_episodes, left))
        if count == 0:
            return range(first, first)
        last = first + count
        history = self.history
        began = time.perf_counter()
        train_chunk(
            self.q, self.grid.blocked, self.grid.start[0], self.grid.start[1],
            self.grid.goal[0], self.grid.goal[1], self.float_settings, self.int_settings,
            first, count, history['success'], self.counters, self.path, self._scratch_path,
            self._visited, self.model_next, self.model_reward, self.model_terminal,
            self.seen_pairs, self.rng, history['steps'][first:last],
            history['return'][first:last], history['epsilon'][first:last],
            history['alpha'][first:last], history['path_moves'][first:last],
            history['converged'][first:last])
        self.elapsed_s += time.perf_counter() - began
        history['elapsed_s'][first:last] = self.elapsed_s
        self.episode = last
        return range(first, last)

    def results(self, episodes: Optional[range] = None) -> List[EpisodeResult]:
        """Describe trained episodes (all of them by default)."""
        history = self.history
        chosen = range(self.episode) if episodes is None else episodes
        return [EpisodeResult(
            episode=episode, success=bool(history['success'][episode]),
            steps=int(history['steps'][episode]),
            episode_return=float(history['return'][episode]),
            epsilon=float(history['epsilon'][episode]), alpha=float(history['alpha'][episode]),
            path_length=(int(history['path_moves'][episode])
                         if history['path_moves'][episode] >= 0 else None),
            converged=bool(history['converged'][episode]),
            elapsed_s=float(history['elapsed_s'][episode])) for episode in chosen]


def _whole_number(saved, name: str) -> int:
    if not isinstance(saved, np.ndarray) or saved.shape != () or saved.dtype.kind not in 'iu':
        raise ValueError(f'saved {name} is not one whole number')
    return int(saved)


def warm_up() -> None:
    """Compile (or load from numba's cache) the kernel, so that no timed run pays for it."""
    grid = Grid(np.zeros((2, 2), dtype=np.bool_), (0, 0), (1, 1), 'warm-up')
    for algorithm in ('aeq', 'sarsa', 'dyna_aeq'):
        Trainer(grid, LearnerConfig(algorithm=algorithm, episodes=2, T1=1, T2=1, T3=1)).train()
