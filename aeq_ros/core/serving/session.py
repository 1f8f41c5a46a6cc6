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
A planning session: the learner node's state and decisions, without ROS.

It holds the last map, start and goal; checks them with the error names nav2's
ComputePathToPose uses; starts a training run (a Trainer and a new run id) when all three are
there, warm from the last Q-table after a map change or resumed from a matching checkpoint;
trains in time-boxed chunks; checkpoints; and says when the greedy path changed.
"""

from dataclasses import dataclass, replace
import time
from typing import List, Optional
import uuid

from aeq_ros.core.config import derive_for_grid, LearnerConfig, LearnerNodeConfig
from aeq_ros.core.learning.algorithms import spec_of
from aeq_ros.core.learning.base_trainer import BaseTrainer
from aeq_ros.core.learning.trainer import EpisodeResult, new_trainer
from aeq_ros.core.learning.tree_trainer import TreeMemory
from aeq_ros.core.maps.endpoints import (endpoints_grid, frame_problem, NO_VALID_PATH, PlanError,
                                         TIMEOUT)
from aeq_ros.core.maps.grid import Cell, Grid
from aeq_ros.core.maps.inputs import MapInput, PoseInput  # noqa: F401 (callers import them here)
from aeq_ros.core.maps.planning_grid import (build_planning_grid, GridGeometry,
                                             planning_grid_from_costs, PlanningGrid)
from aeq_ros.core.maps.planning_grid_update import update_planning_grid
from aeq_ros.core.maps.search import component_labels
from aeq_ros.core.serving.optimum import optimal_moves
from aeq_ros.core.storage.checkpoint import CheckpointError, resume, save_checkpoint, set_aside
from aeq_ros.core.storage.checkpoint_lock import CheckpointLock, CheckpointPathError
import numpy as np


@dataclass
class Chunk:
    """What one chunk of training did."""

    results: List[EpisodeResult]
    path_changed: bool
    finished: bool
    checkpoint_error: Optional[str] = None


@dataclass
class RunStart:
    """How a run began: its id, and whether it was warm, resumed or trivial."""

    run_id: str
    warm: bool = False
    resumed_from: Optional[int] = None
    checkpoint_note: str = ''
    checkpoint_error: Optional[str] = None  # the path cannot be used at all (said once)
    trivial: bool = False
    kept: bool = False  # a lasting learner went on from what it had learned of the map


class PlanningSession:
    """The map, start and goal a learner has, and the training run on them."""

    def __init__(self, config: LearnerConfig, node_config: LearnerNodeConfig):
        self.config = config
        self.node_config = node_config
        self.blocked: Optional[np.ndarray] = None
        self.start: Optional[Cell] = None
        self.goal: Optional[Cell] = None
        # Where the planning cells lie and in which frame (None: cells given directly).
        self.geometry: Optional[GridGeometry] = None
        self.frame_id = ''
        self.planning: Optional[PlanningGrid] = None
        self._planning_key = None
        self._frame_problem: Optional[PlanError] = None
        self._poses_given = (False, False)  # received as poses, though no map places them yet
        self.derived_note = ''
        self.trainer: Optional[BaseTrainer] = None
        self.run_id = ''
        self._labels: Optional[np.ndarray] = None  # the planning grid's free regions
        self._optimum_of = None  # (grid, settings) the optimum was asked for, and its value
        self._shortest: Optional[int] = None
        self._grid: Optional[Grid] = None
        # What a lasting learner learned, kept across requests (core/learning/tree_trainer.py).
        self.memory = TreeMemory()
        self._lasting = None  # (settings, grid shape), their derived settings and note
        self._published_path: Optional[List[Cell]] = None
        self._last_run = None  # (Q-table, start, goal, settings) of the last run, for warm starts
        self._run_config = config
        self._run_geometry: Optional[GridGeometry] = None
        self._run_frame = ''
        self._resume_pending = True
        self.owner = 'a learner'  # how another learner's error names this one
        self._lock: Optional[CheckpointLock] = None
        self._told: set = set()  # the checkpoint errors said already: each is said once

    def missing(self) -> List[str]:
        """List what is still needed before a run can start: 'map', 'start', 'goal'."""
        start_given, goal_given = self._poses_given
        return [name for name, present in (('map', self.blocked is not None),
                                           ('start', self.start is not None or start_given),
                                           ('goal', self.goal is not None or goal_given))
                if not present]

    def set_inputs(self, map_input: Optional[MapInput], start: Optional[PoseInput],
                   goal: Optional[PoseInput]) -> None:
        """
        Take a map, start and goal as received: build the planning grid, find the cells.

        The planning grid is rebuilt only when the map or the settings it depends on changed.
        A start or goal stamped in another frame than the map's is kept and refused by
        :meth:`check` (TF_ERROR), whichever arrived first.
        """
        self._frame_problem = None
        self._poses_given = (start is not None, goal is not None)
        if map_input is None:
            self.blocked = self.geometry = self.planning = None
            self.start = self.goal = None
            return
        config = self.config
        # The map itself is held, not its id(): a new map at a freed map's address is new.
        # In build_planning_grid's order.
        settings = (config.robot_radius, config.planning_resolution, config.unknown_is_free,
                    self.node_config.occupied_from, config.inflation_radius,
                    config.cost_scaling_factor)
        key = (map_input, settings)
        previous = self._planning_key
        if previous is None or previous[0] is not map_input or previous[1] != settings:
            origin = (map_input.geometry.origin_x, map_input.geometry.origin_y,
                      map_input.geometry.origin_yaw)
            arguments = (map_input.geometry.resolution, origin) + settings
            if map_input.costs is not None:  # a costmap: already inflated
                self.planning = planning_grid_from_costs(
                    map_input.costs, map_input.geometry.resolution, origin,
                    config.planning_resolution, config.unknown_is_free)
            elif previous is not None and previous[1] == settings and \
                    previous[0].costs is None and \
                    previous[0].geometry == map_input.geometry and \
                    previous[0].values.shape == map_input.values.shape:
                # The same place mapped again (SLAM, a new obstacle): update where it changed.
                self.planning = update_planning_grid(self.planning, previous[0].values,
                                                     map_input.values, *arguments)
            else:
                self.planning = build_planning_grid(map_input.values, *arguments)
            self._planning_key = key
            self._labels = None
        self.blocked, self.geometry = self.planning.blocked, self.planning.geometry
        self.frame_id = map_input.frame_id
        cells = []
        for pose, what in ((start, 'start'), (goal, 'goal')):
            if pose is None:
                cells.append(None)
                continue
            self._frame_problem = frame_problem(what, pose.frame_id, map_input.frame_id) or \
                self._frame_problem
            cell = self.geometry.cell_of(pose.x, pose.y)
            cells.append(cell if cell is not None else (-1, -1))
        self.start, self.goal = cells

    def check(self) -> Grid:
        """
        Return the grid to train on; raise PlanError when start or goal cannot be used.

        Whether the two are joined comes from the planning grid's free regions, labelled once
        per grid, so a request on a known map costs O(1) here.
        """
        if self._frame_problem is not None:
            raise self._frame_problem
        if self._labels is None or self._labels.size != self.blocked.size:
            self._labels = component_labels(self.blocked)
        grid, self._shortest = endpoints_grid(self.blocked, self.start, self.goal,
                                              self.planning and self.planning.costs,
                                              labels=self._labels)
        self._grid = grid
        return grid

    @property
    def optimal_length(self) -> Optional[int]:
        """
        Return the moves of the optimum the logs and the monitor compare the plan with.

        That is :func:`optimal_moves`, computed the first time it is asked for on a run's grid
        and settings: never on the way to an answer that does not ask (the planner never does).
        """
        grid = self._grid
        if grid is None:
            return None
        if grid.start == grid.goal:
            return 0
        key = (grid.start, grid.goal, self._run_config)
        known = self._optimum_of
        if known is None or known[0] is not grid.blocked or known[1] != key:
            self._optimum_of = (grid.blocked, key,
                                optimal_moves(grid, self._run_config, self._shortest))
        return self._optimum_of[2]

    def unchanged(self) -> bool:
        """
        Whether the map, start, goal and settings are those of the current run already.

        The map's geometry and frame count too: the same cells at another resolution, origin or
        frame make another plan.
        """
        trainer = self.trainer
        return (trainer is not None and self.blocked is not None
                and self._frame_problem is None
                and (self.start, self.goal, self.config, self.geometry, self.frame_id) ==
                (trainer.grid.start, trainer.grid.goal, self._run_config, self._run_geometry,
                 self._run_frame)
                and np.array_equal(self.blocked, trainer.grid.blocked))

    def begin(self) -> RunStart:
        """Start a new run on the current map, start and goal."""
        if self.trainer is not None and self.trainer.spec.warm_startable:
            # What a warm start needs of it, and nothing more.
            self._last_run = (self.trainer.q, self.trainer.grid.start, self.trainer.grid.goal,
                              self._run_config)
        self.trainer = None
        grid = self.check()
        tag = self.node_config.run_tag
        run = RunStart(run_id=(f'{tag}-' if tag else '') + uuid.uuid4().hex[:12])
        self.run_id, self._published_path = run.run_id, None
        self._run_config = self.config
        self._run_geometry, self._run_frame = self.geometry, self.frame_id
        if grid.start == grid.goal:
            run.trivial = True  # start == goal: a one-pose plan, nothing to learn
            return run
        last = self._last_run
        spec = spec_of(self.config.algorithm)
        if spec.lasting:  # what it learned of this map and goal lives on
            tree, run.kept = self.memory.tree_for(grid, self.config)
            self.trainer = new_trainer(grid, self._lasting_config(), kept=tree, checked=True)
            self._resume_pending = False
            return run
        run.warm = bool(self.node_config.warm_start and last is not None and spec.warm_startable
                        and last[0].shape == (grid.rows * grid.cols, 4)
                        and (last[1], last[2], last[3]) == (grid.start, grid.goal, self.config))
        self.trainer = new_trainer(grid, self._config_for(run.warm),
                                   initial_q=last[0].copy() if run.warm else None)
        path = self.node_config.checkpoint_path
        if path and self._resume_pending and not spec.resumable:
            run.checkpoint_note = (f'{self.config.algorithm} does not resume from checkpoints '
                                   '(a run takes about as long as loading one); starting fresh')
        elif path and self._resume_pending:  # only the first run after start-up resumes
            self._resume(grid, run)
        self._resume_pending = False
        return run

    def _lasting_config(self) -> LearnerConfig:
        """Return a lasting learner's settings: derived and checked once per grid."""
        key = (self.config, self.blocked.shape)
        if self._lasting is None or self._lasting[0] != key:
            self._lasting = (key, self._config_for(False).validated(), self.derived_note)
        self.derived_note = self._lasting[2]
        return self._lasting[1]

    def _config_for(self, warm: bool) -> LearnerConfig:
        # A warm run explores little: restarting AEQ's stage 1 would wash the learned table out
        # (docs/results/table.md, warm restarts: 300 episodes to re-converge against 21).
        rows, cols = self.blocked.shape
        config, self.derived_note = derive_for_grid(self.config, rows, cols)
        return replace(config, schedule='constant') if warm else config

    def _resume(self, grid: Grid, run: RunStart) -> None:
        """Resume from the checkpoint if it holds this run, cold or warm; else set it aside."""
        path, first_error = self.node_config.checkpoint_path, None
        problem = self._claim(path)
        if problem:
            run.checkpoint_error = self._once(problem)
            return
        for warm in (False, True):
            trainer = new_trainer(grid, self._config_for(warm))
            try:
                run.resumed_from = resume(path, trainer)
            except FileNotFoundError:
                return
            except CheckpointPathError as error:
                run.checkpoint_error = self._once(str(error))
                return
            except CheckpointError as error:
                first_error = first_error or error
                continue
            self.trainer, run.warm = trainer, warm
            self._lock.adopt()  # its format checked: this learner's own from now on
            return
        run.checkpoint_note = f'{first_error}; {set_aside(path)}, starting fresh'

    def _claim(self, path: str) -> Optional[str]:
        """Hold the lock of ``path`` (giving up an earlier path's); return why not, or None."""
        if self._lock is not None and self._lock.path == path:
            return None
        self.release()
        try:
            self._lock = CheckpointLock(path, self.owner)
        except CheckpointPathError as error:
            return str(error)
        return None

    def release(self) -> None:
        """Give up the claim on the checkpoint path (a stopping learner's last act)."""
        if self._lock is not None:
            self._lock.release()
            self._lock = None

    def _once(self, error: str) -> Optional[str]:
        if error in self._told:
            return None
        self._told.add(error)
        return error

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
        every = self.node_config.checkpoint_every
        while not trainer.finished and (max_episodes is None or len(results) < max_episodes):
            if max_episodes is not None:
                batch = min(batch, max_episodes - len(results))
            # Stop each batch at the next checkpoint episode.
            batch = min(batch, every - trainer.episode % every)
            began = time.perf_counter()
            results.extend(trainer.results(trainer.train(batch)))
            if trainer.episode % every == 0 or trainer.finished:
                error = self.save()
                if error:
                    return Chunk(results, self._path_changed(), trainer.finished, error)
            if time.perf_counter() >= deadline:
                break
            # Grow the batch while one takes well under the time left.
            if time.perf_counter() - began < (deadline - time.perf_counter()) / 4:
                batch *= 2
        return Chunk(results, self._path_changed(), trainer.finished)

    def _path_changed(self) -> bool:
        path = self.trainer.final_path()
        changed = path != self._published_path
        self._published_path = path
        return changed

    def save(self) -> Optional[str]:
        """
        Write a checkpoint if one is configured; return why it failed, or None.

        Each distinct failure is returned once, not at every attempt.
        """
        path = self.node_config.checkpoint_path
        if not path or self.trainer is None or not self.trainer.spec.resumable:
            return None
        problem = self._claim(path)
        if problem:
            return self._once(problem)
        try:
            save_checkpoint(path, self.trainer, self._lock)
        except CheckpointPathError as error:  # said as when the run began, so said once
            return self._once(str(error))
        except OSError as error:
            return self._once(f'cannot write the checkpoint {path}: '
                              f'{error.strerror or error}')
        return None

    def failure(self) -> Optional[PlanError]:
        """Why a finished run has no plan, as nav2 names it (TIMEOUT, NO_VALID_PATH), or None."""
        trainer = self.trainer
        if trainer is None or trainer.final_path() is not None:
            return None
        if trainer.out_of_time:
            return PlanError(TIMEOUT, f'the time budget of {trainer.config.max_training_s:g} s '
                             '(max_training_s) was spent before any path to the goal was '
                             'found')
        return PlanError(NO_VALID_PATH, f'training ended ({trainer.stop_reason}) without a '
                         'path to the goal')

    def final_path(self) -> Optional[List[Cell]]:
        """Return the current run's plan as cells (None: none yet, or no path)."""
        if self.trainer is None:
            return [self.start] if self._grid is not None and self.start == self.goal else None
        return self.trainer.final_path()
