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
The Trainer: one learner of values on one grid, driving the compiled kernel (``kernel``) in chunks.

It holds exactly the arrays of its registry entry's state (``learned_state``) and drives the
episodes kernel; a learner with a loop of its own subclasses it in its own module and is made
by :func:`new_trainer`, which asks the registry which class runs an algorithm. Every random
number comes from the NumPy Generator passed in, so the same seed gives the same Q-table and
path, compiled or not (``NUMBA_DISABLE_JIT=1``).
"""

import json
import time
from typing import Callable, Dict, List, NamedTuple, Optional, Tuple

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.learning import compiled_cache
from aeq_ros.core.learning.algorithms import ALGORITHMS, spec_of
from aeq_ros.core.learning.base_trainer import BaseTrainer, CERTAIN_END, GOING
from aeq_ros.core.learning.episode_result import EpisodeResult
from aeq_ros.core.learning.kernel import (C_BEST_MOVES, C_CERTIFIED_EPISODE, C_CONVERGENCE_EPISODE,
                                          C_ENV_STEPS, C_PATH_MOVES, C_PLANNING_UPDATES,
                                          C_STOPPED, Heap, Learning, Model, Outputs, Problem,
                                          train_fields)
from aeq_ros.core.learning.sweeping import UNKNOWN
from aeq_ros.core.learning.trainer_arrays import (checked_saved_state, grow_history, HISTORY_ROOM,
                                                  initial_values, kernel_settings, new_state,
                                                  saved_whole_number, travel_costs, unused_heap,
                                                  unused_model)
from aeq_ros.core.learning.updates import N_ACTIONS
from aeq_ros.core.maps.grid import Cell, Grid
from aeq_ros.core.maps.planning_grid import squared_distances
from aeq_ros.core.maps.search import shortest_path_length
import numba
import numpy as np

# A loop that counts its work (``_run_piece``) gets this much in its first chunk under a time
# limit; later ones follow the pace. ALL_WORK: no limit.
FIRST_WORK = 256
ALL_WORK = 2**62

__all__ = ['EpisodeResult', 'new_trainer', 'Trainer', 'travel_costs', 'warm_up']


class Trainer(BaseTrainer):
    """
    Train one algorithm on one grid, a chunk of episodes at a time.

    What it learned (``state``: the Q-table and, as its entry says, a model and a queue), the
    Generator's state and every counter live here, so that a caller (the learner node, the
    experiment command) can stop between chunks and go on, or save and resume.
    """

    def __init__(self, grid: Grid, config: LearnerConfig,
                 rng: Optional[np.random.Generator] = None,
                 initial_q: Optional[np.ndarray] = None, kept=None, checked: bool = False):
        super().__init__(grid, config, checked)
        self.rng = rng if rng is not None else np.random.default_rng(config.seed)
        cells = grid.rows * grid.cols
        self.moves = config.connectivity if self.spec.costs else N_ACTIONS
        # The cost of entering each cell beyond its length, from the costmap; (1, 1): none.
        self.travel = travel_costs(grid, config) if self.spec.costs else np.zeros((1, 1))
        self._settings_fields = tuple(kernel_settings(config, self.spec, cells))
        self.state = self._new_state(initial_q)
        room = self.state.path.shape[0]
        self._scratch_path = np.zeros((room, 2), dtype=np.int64)
        self._visited = np.zeros(room, dtype=np.bool_)
        self._begin()
        self._constructed()

    def _new_state(self, initial_q: Optional[np.ndarray]) -> NamedTuple:
        """Return the state a run begins with (a subclass adds arrays of its own)."""
        cells = self.grid.rows * self.grid.cols
        return new_state(self.spec, cells, initial_values(self.grid, self.config, self.spec,
                                                          initial_q), self.moves, cells)

    def _begin(self) -> None:
        """Make the state ready for the first chunk (nothing for the episodes kernel)."""

    @property
    def q(self) -> np.ndarray:
        """Return the Q-table (rows * cols, 4); the views read ``value_table``."""
        return self.state.q

    @property
    def counters(self) -> np.ndarray:
        """Return the counters the kernel carries from chunk to chunk (kernel's C_*)."""
        return self.state.counters

    @property
    def path(self) -> np.ndarray:
        """Return the greedy path's cells (its first ``counters[C_PATH_MOVES] + 1`` rows)."""
        return self.state.path

    @property
    def best_path(self) -> np.ndarray:
        """Return the best greedy path's cells (its first ``counters[C_BEST_MOVES] + 1``)."""
        return self.state.best_path

    def state_arrays(self) -> Dict[str, np.ndarray]:
        """
        Return everything a resumed run needs, as arrays (no pickling needed to save them).

        That is the learned state (its entry's state, field by field) and the successes of
        the last ``success_window`` episodes (all sRate reads), so the size follows the map,
        not the episode budget; the per-episode history before a resume is not kept. The
        Generator's state goes in as its JSON text, so that a resumed run draws the same
        numbers the uninterrupted one would have.
        """
        arrays = dict(self.state._asdict())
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
        targets = dict(self.state._asdict())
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

    def _ended(self) -> int:
        return CERTAIN_END if self.counters[C_STOPPED] else GOING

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
        return self._cells(int(self.counters[C_PATH_MOVES]), self.path)

    def best_greedy_path(self) -> Optional[List[Cell]]:
        """Return the shortest greedy path any episode ended with, or None if none reached."""
        return self._cells(int(self.counters[C_BEST_MOVES]), self.best_path)

    def _cells(self, moves: int, cells: np.ndarray) -> Optional[List[Cell]]:
        if self.episode == 0 or moves < 0:
            return None
        return [(int(row), int(col)) for row, col in cells[:moves + 1]]

    def learned_cells(self) -> np.ndarray:
        """
        Return which cells the agent learned in, one flag per cell (row-major, top row first).

        The learners with a model and no Dyna planning: cells with a tried move; the others:
        cells whose Q row left its initial value (every update moves towards a reward that is
        never 0).
        """
        if self.spec.model and not self.spec.pairs:
            return np.any(self.state.model_terminal != UNKNOWN, axis=1)
        return np.any(self.q != self.config.q_init, axis=1)

    def value_table(self) -> np.ndarray:
        """Return the Q-table the views draw (rows * cols, 4)."""
        return self.q

    def train(self, max_episodes: Optional[int] = None,
              max_seconds: Optional[float] = None) -> range:
        """
        Train up to ``max_episodes`` more episodes (all that are left by default).

        Stops early when the run is finished (``finished``), or once ``max_seconds`` have
        passed. Under a time limit (this one or ``max_training_s``) the work goes in chunks
        sized from the pace of the last one, so that the limit is checked between them: it is
        overshot by at most one chunk of about a quarter of the time left (a loop that counts
        its work), or one episode (the others). Returns the range of episodes trained, which
        :meth:`results` describes.
        """
        first = self.episode
        wanted = self.config.episodes - first if max_episodes is None else max_episodes
        if max_seconds is None and self.config.max_training_s <= 0:
            self._train_chunk(wanted, ALL_WORK)
            return range(first, self.episode)
        deadline = None if max_seconds is None else time.perf_counter() + max_seconds
        episodes, work = 1, FIRST_WORK
        while not self.finished and self.episode - first < wanted:
            left = self._time_left(deadline)
            if left <= 0:
                break
            began, before = time.perf_counter(), self.episode
            spent = self._train_chunk(min(episodes, wanted - (self.episode - first)), work)
            took = max(time.perf_counter() - began, 1e-6)
            left = self._time_left(deadline)
            # The next chunk: a quarter of the time left at the pace just measured, and at
            # most twice this one (the pace varies as the search reaches new memory).
            done = max(self.episode - before, 1)
            episodes = max(1, min(2 * done + 1, int(done * left / (4 * took))))
            work = max(FIRST_WORK, min(2 * (spent + 1), int((spent + 1) * left / (4 * took))))
        return range(first, self.episode)

    def _time_left(self, deadline: Optional[float]) -> float:
        """Seconds left before ``deadline`` or the time budget, whichever comes first."""
        left = [deadline - time.perf_counter()] if deadline is not None else []
        if self.config.max_training_s > 0:
            left.append(self.config.max_training_s - self.setup_s - self.elapsed_s)
        return min(left)

    def _train_chunk(self, max_episodes: int, max_work: int) -> int:
        """Train in pieces that the history has room for (it grows as they go); the work."""
        count = max(0, min(max_episodes, self.config.episodes - self.episode))
        began, work_left = time.perf_counter(), max_work
        while count > 0 and not self.finished and work_left > 0:
            first = self.episode
            room = grow_history(self.history, first + min(count, max(HISTORY_ROOM, first)),
                                self.config.episodes)
            piece = min(count, room - first)
            done, work = self._run_piece(first, piece, work_left)
            work_left -= work
            self.elapsed_s += time.perf_counter() - began
            began = time.perf_counter()
            self.history['elapsed_s'][first:first + done] = self.setup_s + self.elapsed_s
            self.episode = first + done
            count -= done
            if done < piece and work_left > 0:
                break  # the kernel stopped early: the run is over
        return max_work - work_left

    def _run_piece(self, first: int, count: int, max_work: int) -> Tuple[int, int]:
        """Train episodes from the start (the episodes kernel): done, and no work counted."""
        done = train_fields(tuple(self._problem()), self._settings_fields,
                            tuple(self._learning()), tuple(self._model()), tuple(self._heap()),
                            self.rng, first, count, tuple(self._outputs(first, first + count)))
        return done, 0

    def _problem(self) -> Problem:
        grid = self.grid
        return Problem(grid.blocked, self.travel, int(grid.start[0]), int(grid.start[1]),
                       int(grid.goal[0]), int(grid.goal[1]))

    def _learning(self) -> Learning:
        return Learning(self.q, self.counters, self.history['success'], self.path,
                        self.best_path, self._scratch_path, self._visited)

    def _model(self) -> Model:
        """Return the model group of a kernel call: the state's, or stand-ins never read."""
        if not self.spec.model:
            return unused_model()
        state = self.state
        pairs = state.seen_pairs if self.spec.pairs else unused_model().seen_pairs
        return Model(state.model_next, state.model_reward, state.model_terminal, pairs)

    def _heap(self) -> Heap:
        """Return the heap group of a kernel call: the state's, or stand-ins never read."""
        if not self.spec.heap:
            return unused_heap()
        return Heap(self.state.heap, self.state.heap_position, self.state.heap_priority)

    def _outputs(self, first: int, last: int) -> Outputs:
        history = self.history
        return Outputs(history['steps'][first:last], history['return'][first:last],
                       history['epsilon'][first:last], history['alpha'][first:last],
                       history['path_moves'][first:last], history['converged'][first:last])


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
                initial_q: Optional[np.ndarray] = None, kept=None,
                checked: bool = False) -> BaseTrainer:
    """
    Return the run of ``config.algorithm`` on ``grid``, made by the class its entry names.

    ``rng``: the Generator (seeded from the config by default); ``initial_q``: a warm start;
    ``kept``: what a lasting learner kept of this map and goal (``TreeMemory``); ``checked``:
    the settings were validated (it then skips that). A run uses what applies to it.
    """
    return spec_of(config.algorithm).trainer_class()(grid, config, rng=rng, initial_q=initial_q,
                                                     kept=kept, checked=checked)
