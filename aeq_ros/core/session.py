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

"""A planning session: the learner node's state and decisions, without ROS.

It holds the last map, start and goal; checks them with the error names nav2's
ComputePathToPose uses; starts a training run (a Trainer and a new run id) when all three are
there; trains in time-boxed chunks; and says when the greedy path changed.
"""

from dataclasses import dataclass
import time
from typing import List, Optional
import uuid

import numpy as np

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.grid import Cell, Grid
from aeq_ros.core.learners import EpisodeResult, Trainer
from aeq_ros.core.paths import shortest_path_length

START_OUTSIDE_MAP = 'START_OUTSIDE_MAP'
GOAL_OUTSIDE_MAP = 'GOAL_OUTSIDE_MAP'
START_OCCUPIED = 'START_OCCUPIED'
GOAL_OCCUPIED = 'GOAL_OCCUPIED'
NO_VALID_PATH = 'NO_VALID_PATH'


class PlanError(ValueError):
    """Why no run can start: a code as nav2 names it, and a sentence."""

    def __init__(self, code: str, message: str):
        self.code = code
        super().__init__(f'{code}: {message}')


@dataclass
class Chunk:
    """What one chunk of training did."""

    results: List[EpisodeResult]
    path_changed: bool
    finished: bool


class PlanningSession:
    """The map, start and goal a learner has, and the training run on them."""

    def __init__(self, config: LearnerConfig):
        self.config = config
        self.blocked: Optional[np.ndarray] = None
        self.start: Optional[Cell] = None
        self.goal: Optional[Cell] = None
        self.trainer: Optional[Trainer] = None
        self.run_id = ''
        self.optimal_length: Optional[int] = None
        self._published_path: Optional[List[Cell]] = None

    def missing(self) -> List[str]:
        """What is still needed before a run can start: 'map', 'start', 'goal'."""
        return [name for name, value in (('map', self.blocked), ('start', self.start),
                                         ('goal', self.goal)) if value is None]

    def check(self) -> Grid:
        """The grid to train on; raises PlanError when start or goal cannot be used."""
        rows, cols = self.blocked.shape
        for cell, what in ((self.start, 'START'), (self.goal, 'GOAL')):
            if cell is None or not (0 <= cell[0] < rows and 0 <= cell[1] < cols):
                raise PlanError(f'{what}_OUTSIDE_MAP', f'the {what.lower()} is not on the '
                                f'{cols} x {rows} map')
            if self.blocked[cell]:
                raise PlanError(f'{what}_OCCUPIED', f'the {what.lower()} cell (row {cell[0]}, '
                                f'column {cell[1]} from the top) is an obstacle or unknown')
        grid = Grid(self.blocked, self.start, self.goal)
        self.optimal_length = shortest_path_length(grid)
        if self.optimal_length is None:
            raise PlanError(NO_VALID_PATH, 'no free 4-connected path joins the start to the '
                            'goal, so training would be hopeless')
        return grid

    def begin(self) -> str:
        """Start a new run on the current map, start and goal; return its run id."""
        self.trainer = None
        grid = self.check()
        self.trainer = Trainer(grid, self.config)
        self.run_id = uuid.uuid4().hex[:12]
        self._published_path = None
        return self.run_id

    @property
    def training(self) -> bool:
        """Whether a run is under way and has episodes left."""
        return self.trainer is not None and not self.trainer.finished

    def train_for(self, seconds: float, max_episodes: Optional[int] = None) -> Chunk:
        """Train until ``seconds`` have passed or ``max_episodes`` are done, whichever is first."""
        trainer = self.trainer
        deadline = time.perf_counter() + seconds
        results: List[EpisodeResult] = []
        batch = 1
        while not trainer.finished and (max_episodes is None or len(results) < max_episodes):
            if max_episodes is not None:
                batch = min(batch, max_episodes - len(results))
            began = time.perf_counter()
            results.extend(trainer.results(trainer.train(batch)))
            if time.perf_counter() >= deadline:
                break
            # Grow the batch while one takes well under the time left.
            if time.perf_counter() - began < (deadline - time.perf_counter()) / 4:
                batch *= 2
        path = trainer.greedy_path()
        changed = path != self._published_path
        if changed:
            self._published_path = path
        return Chunk(results, changed, trainer.finished)
