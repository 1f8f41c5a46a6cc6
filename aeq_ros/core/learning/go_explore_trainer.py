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
go_explore's run: the Trainer with the returns loop in place of the episodes kernel.

The loop is ``go_explore.explore_chunk``. Its state (``learned_state.SearchState``) adds the
known cost of reaching each cell, the move it came by and the loop's progress; its paths are
sized to the best known path, and its values are derived from its model when the views ask. A
search writes each array before it reads it, so they are allocated unfilled and a large map
costs little to set up.
"""

from typing import NamedTuple, Optional, Tuple

from aeq_ros.core.learning.base_trainer import CERTAIN_END, GOING, UNREACHABLE_END
from aeq_ros.core.learning.go_explore import (begin_run, explore_fields, model_values, N_PROGRESS,
                                              P_GOAL_COST, path_to, Search, UNREACHABLE)
from aeq_ros.core.learning.kernel import C_HEAP_SIZE, C_PATH_MOVES, C_STOPPED
from aeq_ros.core.learning.trainer import Trainer
from aeq_ros.core.learning.trainer_arrays import new_state
from aeq_ros.core.learning.updates import N_ACTIONS
from aeq_ros.core.maps.environment import REWARD_GOAL
import numpy as np


class ExploreTrainer(Trainer):
    """A go_explore run: returns to the most promising reached cell, then explore it."""

    def _new_state(self, initial_q: Optional[np.ndarray]) -> NamedTuple:
        cells = self.grid.rows * self.grid.cols
        own = {'cost_to_come': np.empty(cells, dtype=np.float64),
               'parent': np.empty(cells, dtype=np.int64),
               'progress': np.zeros(N_PROGRESS, dtype=np.float64)}
        # No table until the views ask for one (``value_table``); paths grow with the best one.
        return new_state(self.spec, cells, np.zeros((0, N_ACTIONS), dtype=np.float64),
                         self.moves, 1, filled=False, **own)

    def _begin(self) -> None:
        self._values_at = -1  # the episode value_table last derived the values at
        self._path_cost = np.inf  # the cost of the path in ``path``
        self.counters[C_HEAP_SIZE] = begin_run(self._problem(), self._search(), self._heap(),
                                               self.moves)

    def _search(self) -> Search:
        return Search(self.state.cost_to_come, self.state.parent, self.state.progress)

    def _ended(self) -> int:
        stopped = self.counters[C_STOPPED]
        return UNREACHABLE_END if stopped == UNREACHABLE else CERTAIN_END if stopped else GOING

    def _run_piece(self, first: int, count: int, max_work: int) -> Tuple[int, int]:
        """Return and explore; keep the best known path in ``path``. Work: the returns made."""
        before = self.planning_updates
        done = explore_fields(
            tuple(self._problem()), tuple(self._search()), tuple(self._learning()),
            tuple(self._model()), tuple(self._heap()), first, count, max_work,
            tuple(self._outputs(first, first + count)))
        moves = int(self.counters[C_PATH_MOVES])
        progress = self.state.progress
        if moves >= 0 and progress[P_GOAL_COST] < self._path_cost:  # a better path
            grid = self.grid
            self._path_cost = float(progress[P_GOAL_COST])
            path = np.empty((moves + 1, 2), dtype=np.int64)
            path_to(grid.goal[0] * grid.cols + grid.goal[1],
                    grid.start[0] * grid.cols + grid.start[1], grid.cols, self.state.parent, path)
            self.state = self.state._replace(path=path, best_path=path.copy())
        return done, self.planning_updates - before

    def value_table(self) -> np.ndarray:
        """
        Return the Q-table the views draw (rows * cols, moves).

        A search keeps known costs, not values: its table is derived from its model of tried
        moves when asked for (``model_values``), and kept until the next episode.
        """
        if self._values_at != self.episode:
            grid, state = self.grid, self.state
            if state.q.shape[0] != grid.rows * grid.cols:
                self.state = state = state._replace(
                    q=np.empty((grid.rows * grid.cols, state.model_terminal.shape[1])))
            model_values(state.model_next, state.model_reward, state.model_terminal,
                         grid.rows, grid.cols, grid.goal[0], grid.goal[1], REWARD_GOAL, state.q)
            self._values_at = self.episode
        return self.q
