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
The Trainer: one algorithm on one grid, driving the compiled kernel (``kernel``) in chunks.

Every random number comes from the NumPy Generator passed in, so the same seed gives the same
Q-table and path, compiled or not (``NUMBA_DISABLE_JIT=1``).
"""

import json
import time
from typing import Callable, Dict, List, Optional

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.learning import compiled_cache
from aeq_ros.core.learning.algorithms import ALGORITHMS, KERNEL_RETURNS, KERNEL_TREE, spec_of
from aeq_ros.core.learning.episode_result import EpisodeResult
from aeq_ros.core.learning.go_explore import (begin_run, explore_fields, model_values, P_GOAL_COST,
                                              path_to, Search, UNREACHABLE)
from aeq_ros.core.learning.kernel import (C_BEST_MOVES, C_CERTIFIED_EPISODE, C_CONVERGENCE_EPISODE,
                                          C_ENV_STEPS, C_HEAP_SIZE, C_PATH_MOVES,
                                          C_PLANNING_UPDATES, C_STOPPED, Heap, Learning, Model,
                                          Outputs, Problem, train_fields)
from aeq_ros.core.learning.paths import count_turns
from aeq_ros.core.learning.sweeping import UNKNOWN
from aeq_ros.core.learning.trainer_arrays import (checked_saved_state, grow_history, heap_arrays,
                                                  HISTORY_ROOM, initial_values, kernel_settings,
                                                  model_arrays, new_counters, new_history,
                                                  path_arrays, saved_whole_number, search_arrays,
                                                  travel_costs)
from aeq_ros.core.learning.tree_trainer import TreeTrainer
from aeq_ros.core.learning.updates import N_ACTIONS
from aeq_ros.core.maps.environment import REWARD_GOAL
from aeq_ros.core.maps.grid import Cell, Grid
from aeq_ros.core.maps.planning_grid import squared_distances
from aeq_ros.core.maps.search import shortest_path_length
import numba
import numpy as np

# The returns kernel's first chunk under a time limit, in returns; later ones follow the pace.
FIRST_RETURNS = 256
ALL_RETURNS = 2**62


class Trainer:
    """
    Train one algorithm on one grid, a chunk of episodes at a time.

    The Q-table, the Generator's state and every counter live here, so that a caller (the learner
    node, the experiment command) can stop between chunks and go on, or save and resume.
    """

    def __init__(self, grid: Grid, config: LearnerConfig,
                 rng: Optional[np.random.Generator] = None,
                 initial_q: Optional[np.ndarray] = None):
        began = time.perf_counter()
        config.validated()
        self.grid = grid
        self.config = config
        self.spec = spec_of(config.algorithm)
        self.rng = rng if rng is not None else np.random.default_rng(config.seed)
        cells, spec = grid.rows * grid.cols, self.spec
        self.q = initial_values(grid, config, spec, initial_q)
        self._settings_fields = tuple(kernel_settings(config, spec, cells))
        self.history = new_history(config.episodes)
        self.counters = new_counters()
        self.path, self.best_path, self._scratch_path, self._visited = path_arrays(cells, spec)
        moves = config.connectivity if spec.costs else N_ACTIONS
        self.model_next, self.model_reward, self.model_terminal, self.seen_pairs = \
            model_arrays(cells, moves, spec)
        self.heap, self.heap_position, self.heap_priority = heap_arrays(cells, spec)
        self.cost_to_come, self.parent, self.progress = search_arrays(cells, spec)
        # The cost of entering each cell beyond its length, from the costmap; (1, 1): none.
        self.travel = travel_costs(grid, config) if spec.costs else np.zeros((1, 1))
        if spec.search:
            self.counters[C_HEAP_SIZE] = begin_run(self._problem(), self._search(),
                                                   self._heap(), moves)
        self._values_at = -1  # the episode value_table last derived the values at
        self._path_cost = np.inf  # a search: the cost of the path in self.path
        self.episode = 0
        self.elapsed_s = 0.0
        # The trainer's construction (initial values, tables), reported beside training time.
        self.setup_s = time.perf_counter() - began

    def state_arrays(self) -> Dict[str, np.ndarray]:
        """
        Return everything a resumed run needs, as arrays (no pickling needed to save them).

        That is the learned state (the arrays its registry entry names, ``state_fields``) and
        the successes of the last ``success_window`` episodes (all sRate reads), so the size
        follows the map, not the episode budget; the per-episode history before a resume is
        not kept. The Generator's state goes in as its JSON text, so that a resumed run draws
        the same numbers the uninterrupted one would have.
        """
        arrays = {name: getattr(self, name) for name in self.spec.state_fields}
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
        (aeq_ros.core.storage.checkpoint) on the loaded trainer.
        """
        targets = {name: getattr(self, name) for name in self.spec.state_fields}
        episode = saved_whole_number(arrays.get('episode'), 'episode')
        if not 0 <= episode <= self.config.episodes:
            raise ValueError(f'saved episode {episode} is outside the budget of this run')
        recent = self._recent_episodes(episode)
        targets['recent_success'] = self.history['success'][recent]
        state, elapsed = checked_saved_state(arrays, targets, self.rng.bit_generator)
        for name, target in targets.items():
            target[...] = arrays[name]
        self.rng.bit_generator.state = state
        self.episode = episode
        self.elapsed_s = elapsed

    @property
    def finished(self) -> bool:
        """Whether training is over: the budget is spent, time is up, or the path is certain."""
        return (self.episode >= self.config.episodes or bool(self.counters[C_STOPPED])
                or self.out_of_time)

    @property
    def out_of_time(self) -> bool:
        """Whether ``max_training_s`` have passed, the trainer's construction included."""
        return 0 < self.config.max_training_s <= self.setup_s + self.elapsed_s

    @property
    def certified_episode(self) -> Optional[int]:
        """
        For the learners that stop when certain: the first episode whose greedy path was, or None.

        Certain means every move of the path was tried and no backup is pending: the optimistic
        values of all untried moves then cannot beat it, so it is a shortest path.
        """
        value = int(self.counters[C_CERTIFIED_EPISODE])
        return None if value < 0 else value

    @property
    def planning_updates(self) -> int:
        """Return the model (simulated) updates made so far."""
        return int(self.counters[C_PLANNING_UPDATES])

    @property
    def stop_reason(self) -> str:
        """Why training is over ('' while it is not)."""
        if self.counters[C_STOPPED] == UNREACHABLE:
            return 'every reachable cell explored: the goal cannot be reached'
        if self.counters[C_STOPPED]:
            return 'path certain and converged'
        if self.out_of_time:
            return f'time budget of {self.config.max_training_s:g} s spent (TIMEOUT)'
        if self.episode >= self.config.episodes:
            return 'episode budget spent'
        return ''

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

    def learned_cells(self) -> np.ndarray:
        """
        Return which cells the agent learned in, one flag per cell (row-major, top row first).

        The learners with a model: cells with a tried move; the others: cells whose Q row left
        its initial value (every update moves towards a reward that is never 0).
        """
        if self.spec.model and not self.spec.pairs:
            return np.any(self.model_terminal != UNKNOWN, axis=1)
        return np.any(self.q != self.config.q_init, axis=1)

    def best_greedy_path(self) -> Optional[List[Cell]]:
        """Return the shortest greedy path any episode ended with, or None if none reached."""
        moves = int(self.counters[C_BEST_MOVES])
        if self.episode == 0 or moves < 0:
            return None
        return [(int(row), int(col)) for row, col in self.best_path[:moves + 1]]

    def final_path(self) -> Optional[List[Cell]]:
        """Return the final plan: the greedy path, or the best earlier one if it misses."""
        return self.greedy_path() or self.best_greedy_path()

    def path_turns(self) -> Optional[int]:
        """Count the turns of the current greedy path, or return None if there is none."""
        path = self.greedy_path()
        return None if path is None else count_turns(path)

    def value_table(self) -> np.ndarray:
        """
        Return the Q-table the views draw (rows * cols, 4).

        A learner with a search keeps known costs, not values: its table is derived from its
        model of tried moves when asked for (``model_values``), and kept until the next episode.
        """
        if self.spec.search and self._values_at != self.episode:
            if self.q.shape[0] != self.grid.rows * self.grid.cols:
                self.q = np.empty((self.grid.rows * self.grid.cols,
                                   self.model_terminal.shape[1]))
            model_values(self.model_next, self.model_reward, self.model_terminal,
                         self.grid.rows, self.grid.cols, self.grid.goal[0], self.grid.goal[1],
                         REWARD_GOAL, self.q)
            self._values_at = self.episode
        return self.q

    def train(self, max_episodes: Optional[int] = None,
              max_seconds: Optional[float] = None) -> range:
        """
        Train up to ``max_episodes`` more episodes (all that are left by default).

        Stops early when the run is finished (``finished``), or once ``max_seconds`` have
        passed. Under a time limit (this one or ``max_training_s``) the work goes in chunks
        sized from the pace of the last one, so that the limit is checked between them: it is
        overshot by at most one chunk of about a quarter of the time left (the returns kernel),
        or one episode (the others). Returns the range of episodes trained, which :meth:`results`
        describes.
        """
        first = self.episode
        wanted = self.config.episodes - first if max_episodes is None else max_episodes
        if max_seconds is None and self.config.max_training_s <= 0:
            self._train_chunk(wanted, None)
            return range(first, self.episode)
        deadline = None if max_seconds is None else time.perf_counter() + max_seconds
        episodes, work = 1, FIRST_RETURNS
        while not self.finished and self.episode - first < wanted:
            left = self._time_left(deadline)
            if left <= 0:
                break
            began, before, returns = time.perf_counter(), self.episode, self.planning_updates
            self._train_chunk(min(episodes, wanted - (self.episode - first)), work)
            took = max(time.perf_counter() - began, 1e-6)
            left = self._time_left(deadline)
            # The next chunk: a quarter of the time left at the pace just measured, and at
            # most twice this one (the pace varies as the search reaches new memory).
            done = max(self.episode - before, 1)
            episodes = max(1, min(2 * done + 1, int(done * left / (4 * took))))
            returned = self.planning_updates - returns + 1
            work = max(FIRST_RETURNS, min(2 * returned, int(returned * left / (4 * took))))
        return range(first, self.episode)

    def _time_left(self, deadline: Optional[float]) -> float:
        """Seconds left before ``deadline`` or the time budget, whichever comes first."""
        left = [deadline - time.perf_counter()] if deadline is not None else []
        if self.config.max_training_s > 0:
            left.append(self.config.max_training_s - self.setup_s - self.elapsed_s)
        return min(left)

    def _train_chunk(self, max_episodes: int, max_returns: Optional[int]) -> None:
        """Train in pieces that the history has room for (it grows as they go)."""
        count = max(0, min(max_episodes, self.config.episodes - self.episode))
        began = time.perf_counter()
        returns_left = ALL_RETURNS if max_returns is None else max_returns
        while count > 0 and not self.finished and returns_left > 0:
            first = self.episode
            room = grow_history(self.history, first + min(count, max(HISTORY_ROOM, first)),
                                self.config.episodes)
            piece = min(count, room - first)
            if self.spec.kernel == KERNEL_RETURNS:
                before = self.planning_updates
                done = self._explore(first, piece, returns_left)
                returns_left -= self.planning_updates - before
            else:
                done = self._episodes(first, piece)
            self.elapsed_s += time.perf_counter() - began
            began = time.perf_counter()
            self.history['elapsed_s'][first:first + done] = self.setup_s + self.elapsed_s
            self.episode = first + done
            count -= done
            if done < piece and self.spec.kernel != KERNEL_RETURNS:
                break  # the kernel stopped early: the run is over

    def _problem(self) -> Problem:
        grid = self.grid
        return Problem(grid.blocked, self.travel, int(grid.start[0]), int(grid.start[1]),
                       int(grid.goal[0]), int(grid.goal[1]))

    def _learning(self) -> Learning:
        return Learning(self.q, self.counters, self.history['success'], self.path,
                        self.best_path, self._scratch_path, self._visited)

    def _model(self) -> Model:
        return Model(self.model_next, self.model_reward, self.model_terminal, self.seen_pairs)

    def _heap(self) -> Heap:
        return Heap(self.heap, self.heap_position, self.heap_priority)

    def _search(self) -> Search:
        return Search(self.cost_to_come, self.parent, self.progress)

    def _outputs(self, first: int, last: int) -> Outputs:
        history = self.history
        return Outputs(history['steps'][first:last], history['return'][first:last],
                       history['epsilon'][first:last], history['alpha'][first:last],
                       history['path_moves'][first:last], history['converged'][first:last])

    def _episodes(self, first: int, count: int) -> int:
        """Train episodes from the start (the episodes kernel)."""
        return train_fields(tuple(self._problem()), self._settings_fields,
                            tuple(self._learning()), tuple(self._model()), tuple(self._heap()),
                            self.rng, first, count, tuple(self._outputs(first, first + count)))

    def _explore(self, first: int, count: int, max_returns: int) -> int:
        """Return and explore (the returns kernel); keep the best known path in ``path``."""
        done = explore_fields(
            tuple(self._problem()), tuple(self._search()), tuple(self._learning()),
            tuple(self._model()), tuple(self._heap()), first, count, max_returns,
            tuple(self._outputs(first, first + count)))
        moves = int(self.counters[C_PATH_MOVES])
        if moves >= 0 and self.progress[P_GOAL_COST] < self._path_cost:  # a better path
            grid = self.grid
            self._path_cost = float(self.progress[P_GOAL_COST])
            self.path = np.empty((moves + 1, 2), dtype=np.int64)
            path_to(grid.goal[0] * grid.cols + grid.goal[1],
                    grid.start[0] * grid.cols + grid.start[1], grid.cols, self.parent, self.path)
            self.best_path = self.path.copy()
        return done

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


def warm_up(notify: Optional[Callable[[str], None]] = None) -> None:
    """
    Compile (or load from numba's cache) every compiled function, so no timed run pays for it.

    That is the training kernels, and what a learner runs before them on each map: the
    inflation's distances and the breadth-first search that gives the optimum. When they are
    not cached yet (the first run after a change of the core), ``notify`` is told so first
    (``compiled_cache.COMPILING_NOTICE``): a node's logger, the tests' terminal.
    """
    cold = not compiled_cache.is_warm() and not numba.config.DISABLE_JIT
    if cold and notify is not None:
        notify(compiled_cache.COMPILING_NOTICE.format(folder=compiled_cache.current_folder()))
    grid = Grid(np.zeros((2, 2), dtype=np.bool_), (0, 0), (1, 1), 'warm-up')
    squared_distances(grid.blocked)
    shortest_path_length(grid)
    for algorithm in ALGORITHMS:
        trainer = new_trainer(grid, LearnerConfig(algorithm=algorithm, episodes=2, T1=1, T2=1,
                                                  T3=1))
        trainer.train()
        trainer.train(1, max_seconds=1.0)
        trainer.value_table()
    if cold:
        compiled_cache.mark_warm()


def new_trainer(grid: Grid, config: LearnerConfig, rng: Optional[np.random.Generator] = None,
                initial_q: Optional[np.ndarray] = None, tree=None, checked: bool = False):
    """
    Return the run of ``config.algorithm`` on ``grid``: a Trainer, or the lasting learner's.

    The entry's kernel decides; ``tree``: what a lasting learner kept of this map and goal
    (``TreeMemory``), ``checked``: the settings were validated (it then skips that).
    """
    if spec_of(config.algorithm).kernel == KERNEL_TREE:
        return TreeTrainer(grid, config, tree, checked)
    return Trainer(grid, config, rng, initial_q)
