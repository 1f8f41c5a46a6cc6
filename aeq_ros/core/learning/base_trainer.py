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
What every run of a learner offers, whichever loop drives it: its budget, its end, its episodes.

The Trainer (``trainer``) and the runs of the learners with a loop of their own (the registry's
``TRAINERS``) keep a per-episode history and the seconds they trained here, and say here why
they stopped; each says whether it ended by itself (``_ended``).
"""

import time
from typing import List, Optional

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.learning.algorithms import spec_of
from aeq_ros.core.learning.episode_result import EpisodeResult
from aeq_ros.core.learning.paths import count_turns
from aeq_ros.core.learning.trainer_arrays import new_history
from aeq_ros.core.maps.grid import Cell, Grid

# What ``_ended`` returns: still going, ended with a certain path, or with none to be found.
GOING, CERTAIN_END, UNREACHABLE_END = range(3)


class BaseTrainer:
    """One run of ``config.algorithm`` on ``grid``: its history, time and ending."""

    def __init__(self, grid: Grid, config: LearnerConfig, checked: bool = False):
        self.began = time.perf_counter()
        if not checked:  # a session checks its settings once, not at every request
            config.validated()
        self.grid, self.config, self.spec = grid, config, spec_of(config.algorithm)
        runner = self.spec.trainer_class()
        if type(self) is not runner:  # its entry names another loop: it would train wrongly
            raise ValueError(f'{config.algorithm} runs in {runner.__name__}, not '
                             f'{type(self).__name__}: make it with new_trainer()')
        self.history = new_history(config.episodes)
        self.episode = 0
        self.elapsed_s = 0.0
        # The run's construction (initial values, tables), reported beside training time; a
        # subclass sets it when its construction is over (``_constructed``).
        self.setup_s = 0.0

    def _constructed(self) -> None:
        self.setup_s = time.perf_counter() - self.began

    def _ended(self) -> int:
        """Whether the run ended by itself: GOING, CERTAIN_END or UNREACHABLE_END."""
        raise NotImplementedError

    @property
    def finished(self) -> bool:
        """Whether training is over: the budget is spent, time is up, or the run ended."""
        return (self.episode >= self.config.episodes or self._ended() != GOING
                or self.out_of_time)

    @property
    def out_of_time(self) -> bool:
        """Whether ``max_training_s`` have passed, the run's construction included."""
        return 0 < self.config.max_training_s <= self.setup_s + self.elapsed_s

    @property
    def stop_reason(self) -> str:
        """Why training is over ('' while it is not)."""
        ended = self._ended()
        if ended == UNREACHABLE_END:
            return 'every reachable cell explored: the goal cannot be reached'
        if ended == CERTAIN_END:
            return 'path certain and converged'
        if self.out_of_time:
            return f'time budget of {self.config.max_training_s:g} s spent (TIMEOUT)'
        if self.episode >= self.config.episodes:
            return 'episode budget spent'
        return ''

    def greedy_path(self) -> Optional[List[Cell]]:
        """Return the current plan as cells, or None if it misses the goal."""
        raise NotImplementedError

    def best_greedy_path(self) -> Optional[List[Cell]]:
        """Return the shortest plan any episode ended with, or None (here: the current one)."""
        return self.greedy_path()

    def final_path(self) -> Optional[List[Cell]]:
        """Return the final plan: the greedy path, or the best earlier one if it misses."""
        return self.greedy_path() or self.best_greedy_path()

    def path_turns(self) -> Optional[int]:
        """Count the turns of the current greedy path, or return None if there is none."""
        path = self.greedy_path()
        return None if path is None else count_turns(path)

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
