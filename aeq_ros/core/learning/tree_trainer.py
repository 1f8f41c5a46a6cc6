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
The goal-rooted learner as a run: what a request costs when what was learned is kept.

A :class:`TreeTrainer` is one request (one start) answered by a
:class:`~aeq_ros.core.learning.goal_tree.GoalTree` that outlives it: the session keeps the trees of
the last goals in a :class:`TreeMemory`, so a start where the costs-to-goal are already certain is
answered by following them, any other extends the search from where it stopped, and a changed map
repairs the trees instead of starting over (docs/real_maps.md, "The goal-rooted learner"). It
offers the Trainer's interface (episodes, results, the plan, the views), so the learner node,
get_plan and the planner run it as they run the other learners.

An episode is one stretch of at most ``episode_cells`` cells made certain, or less when the
start became certain in it (a success): a request answered from what was known is one episode
of no step.
"""

import time
from typing import Dict, List, Optional, Tuple

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.learning.base_trainer import BaseTrainer, CERTAIN_END, GOING, UNREACHABLE_END
from aeq_ros.core.learning.goal_tree import (CERTAIN, GoalTree, move_values, RepairSummary,
                                             UNREACHABLE)
from aeq_ros.core.learning.trainer_arrays import grow_history, HISTORY_ROOM, travel_costs
from aeq_ros.core.maps.environment import REWARD_GOAL
from aeq_ros.core.maps.grid import Cell, Grid
import numpy as np

# Cells made certain in one episode at most: an episode then takes well under a millisecond,
# so a deadline or a preemption is seen within one.
EPISODE_CELLS = 4096
# How many goals' trees a session keeps, and how many bytes they may hold together.
KEPT_GOALS = 4
KEPT_BYTES = 512 * 2**20


def tree_key(grid: Grid, config: LearnerConfig) -> Tuple:
    """Return what a kept tree must share with a request to answer it: the goal and the moves."""
    return (grid.goal, config.connectivity, travel_multiplier(grid, config))


def travel_multiplier(grid: Grid, config: LearnerConfig) -> float:
    """Return the costs' multiplier the tree prices moves with (0: no costs, as go_explore)."""
    if grid.costs is None or config.inflation_radius <= 0 or not grid.costs.any():
        return 0.0
    return float(config.cost_travel_multiplier)


class TreeMemory:
    """
    The trees a session keeps: one per goal (and moves), the newest first, within a budget.

    A tree holds the map it learned on; :meth:`tree_for` hands it over repaired for the map of
    the request (a map of another shape, or a budget exceeded, drops it).
    """

    def __init__(self, kept: int = KEPT_GOALS, budget_bytes: int = KEPT_BYTES):
        self.kept, self.budget_bytes = kept, budget_bytes
        # Per key: the tree, and the map (blocked, costs arrays) it last learned on.
        self._trees: Dict[Tuple, Tuple[GoalTree, np.ndarray, Optional[np.ndarray]]] = {}
        self.last_repair: Optional[RepairSummary] = None  # for the logs and the benchmark

    def tree_for(self, grid: Grid, config: LearnerConfig) -> Tuple[GoalTree, bool]:
        """Return the tree for this request's goal and map, and whether it was kept."""
        key = tree_key(grid, config)
        held = self._trees.pop(key, None)
        kept = held is not None and held[0].shape == grid.blocked.shape
        self.last_repair = None
        if kept:
            tree = held[0]
            if held[1] is not grid.blocked or held[2] is not grid.costs:
                self.last_repair = tree.update_map(grid.blocked, grid.costs)
        else:
            tree = GoalTree(grid.blocked, grid.costs, key[2], config.connectivity, grid.goal)
        self._trees = {key: (tree, grid.blocked, grid.costs), **self._trees}  # newest first
        while len(self._trees) > self.kept or (
                len(self._trees) > 1 and self.nbytes > self.budget_bytes):
            self._trees.pop(next(reversed(self._trees)))
        return tree, kept

    @property
    def nbytes(self) -> int:
        """Bytes the kept trees hold."""
        return sum(held[0].nbytes for held in self._trees.values())

    def clear(self) -> None:
        """Forget every tree (settings that change what a move costs)."""
        self._trees.clear()


class TreeTrainer(BaseTrainer):
    """One request to the goal-rooted learner, with the Trainer's interface."""

    def __init__(self, grid: Grid, config: LearnerConfig, rng=None, initial_q=None,
                 kept: Optional[GoalTree] = None, checked: bool = False):
        """``kept``: the tree of this goal that the session kept; rng, initial_q: not used."""
        super().__init__(grid, config, checked)
        self.tree = kept if kept is not None else GoalTree(
            grid.blocked, grid.costs, travel_multiplier(grid, config), config.connectivity,
            grid.goal)
        cells = grid.rows * grid.cols
        # Enough cells an episode that the budget covers the whole grid, whatever it is.
        self.episode_cells = max(EPISODE_CELLS, -(-cells // max(1, config.episodes)))
        self._status = -1
        self._steps_before = self.tree.moves_tried
        self._path: Optional[np.ndarray] = None
        self._cells: Optional[List[Cell]] = None
        self.q = np.empty((0, config.connectivity))
        self._values_at = -1
        self._travel: Optional[np.ndarray] = None
        self._constructed()

    @property
    def travel(self) -> np.ndarray:
        """
        Return what entering each cell costs beyond its length, as the Trainer's (views, tests).

        The tree prices moves from ``grid.costs`` itself; this table is made only when asked for,
        so a request pays nothing for it.
        """
        if self._travel is None:
            self._travel = travel_costs(self.grid, self.config)
        return self._travel

    def _ended(self) -> int:
        return {CERTAIN: CERTAIN_END, UNREACHABLE: UNREACHABLE_END}.get(self._status, GOING)

    @property
    def env_steps(self) -> int:
        """Return the moves tried for this request (none: answered from what was known)."""
        return self.tree.moves_tried - self._steps_before

    @property
    def planning_updates(self) -> int:
        """Return the moves tried for this request (the Trainer's planning updates)."""
        return self.env_steps

    @property
    def convergence_episode(self) -> Optional[int]:
        """Return the episode in which the start became certain, or None."""
        return self.episode - 1 if self._status == CERTAIN else None

    certified_episode = convergence_episode

    def train(self, max_episodes: Optional[int] = None,
              max_seconds: Optional[float] = None) -> range:
        """Plan for up to ``max_episodes`` episodes or ``max_seconds``; the episodes done."""
        first = self.episode
        wanted = self.config.episodes - first if max_episodes is None else max_episodes
        deadline = None if max_seconds is None else time.perf_counter() + max_seconds
        start = self.grid.start
        while not self.finished and self.episode - first < wanted:
            if deadline is not None and time.perf_counter() >= deadline:
                break
            began, steps = time.perf_counter(), self.tree.moves_tried
            self._status = self.tree.plan(start, self.episode_cells)
            self.elapsed_s += time.perf_counter() - began
            self._record(self.tree.moves_tried - steps)
        return range(first, self.episode)

    def _record(self, steps: int) -> None:
        episode = self.episode
        grow_history(self.history, episode + max(1, min(HISTORY_ROOM, episode)),
                     self.config.episodes)
        history = self.history
        certain = self._status == CERTAIN
        if certain:
            self._path = self.tree.path(self.grid.start)
        history['success'][episode] = 1 if certain else 0
        history['steps'][episode] = steps
        history['return'][episode] = -self.tree.cost(self.grid.start) if certain else 0.0
        history['epsilon'][episode] = 1.0  # always greedy (READING 1)
        history['alpha'][episode] = 1.0  # every backup complete
        history['path_moves'][episode] = len(self._path) - 1 if certain else -1
        history['converged'][episode] = 1 if certain else 0
        history['elapsed_s'][episode] = self.setup_s + self.elapsed_s
        self.episode = episode + 1

    def path_array(self) -> Optional[np.ndarray]:
        """Return the plan as an (n, 2) array of rows and columns, or None."""
        return self._path

    def greedy_path(self) -> Optional[List[Cell]]:
        """Return the plan as cells, or None while the start is not certain."""
        if self._path is None:
            return None
        if self._cells is None:  # once: the plan is certain, it does not change
            self._cells = [tuple(cell) for cell in self._path.tolist()]
        return self._cells

    def learned_cells(self) -> np.ndarray:
        """Return which cells' costs-to-goal are certain, one flag per cell (row-major)."""
        return self.tree.certain_mask()

    def value_table(self) -> np.ndarray:
        """Return the move values the views draw (``goal_tree.move_values``)."""
        if self._values_at != self.episode:
            self.q = np.empty((self.grid.rows * self.grid.cols, self.config.connectivity))
            move_values(self.tree, REWARD_GOAL, self.q)
            self._values_at = self.episode
        return self.q
