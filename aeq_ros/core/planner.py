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
The nav2 planner's decisions, without ROS: settings, which goal plans, and each goal's answer.

The planner node serves nav2's ComputePathToPose with a PlanningSession. One goal plans at a
time, the newest: an older one stops at its next check (preempted), as does a goal whose cancel
was requested. A goal on the map, start and goal of the last run is answered from what that run
learned, without training; any other starts a run (or goes on with an interrupted one) and trains
in short chunks, so that a stop is seen within one chunk. The answer names nav2's error code
(core.endpoints' names); the node turns each name into nav2's number through the action's own
constants.
"""

from dataclasses import dataclass, field, fields, make_dataclass
import threading
import time
from typing import Callable, List, Optional, Tuple

from aeq_ros.core.config import _setting, LearnerConfig
from aeq_ros.core.endpoints import (INVALID_PLANNER, NO_VALID_PATH, PlanError, TF_ERROR, TIMEOUT,
                                    UNKNOWN)
from aeq_ros.core.grid import Cell
from aeq_ros.core.session import MapInput, PlanningSession, PoseInput

CANCELED = 'canceled'
PREEMPTED = 'preempted'
# Longest stretch of training between two checks for a cancel or a newer goal.
CHUNK_S = 0.02
# The training settings the planner starts from: the real-maps preset
# (msg_configs/learner_real_maps.yaml), with a time budget per goal.
PLANNER_TRAINING = {'algorithm': 'prioritized_sweeping', 'derive_from_map': True,
                    'planning_steps': 0, 'max_training_s': 5.0}


def with_defaults(settings_class: type, name: str, **defaults) -> type:
    """Return a subclass of a settings dataclass whose named fields have other defaults."""
    changed = []
    for spec in fields(settings_class):
        if spec.name in defaults:
            changed.append((spec.name, spec.type,
                            field(default=defaults[spec.name], metadata=spec.metadata)))
    return make_dataclass(name, changed, bases=(settings_class,))


PlannerTrainingConfig = with_defaults(LearnerConfig, 'PlannerTrainingConfig', **PLANNER_TRAINING)


@dataclass
class PlannerConfig:
    """The planner node's own settings (nav2's names where nav2 has them)."""

    planner_id: str = _setting('GridBased', "the planner_id it answers to (bt_navigator's "
                               "default); goals naming another get INVALID_PLANNER; '': any")
    pose_topic: str = _setting('amcl_pose', 'geometry_msgs/PoseWithCovarianceStamped topic of '
                               "the robot's pose, for goals with use_start false (when TF has "
                               'no transform)')
    robot_base_frame: str = _setting('base_link', "the robot's frame, looked up in TF (/tf, "
                                     "/tf_static) from the map's frame")
    bond_heartbeat_period: float = _setting(0.1, "seconds between the bond's heartbeats to "
                                            "nav2's lifecycle_manager; 0: no bond", 0.0, 10.0)


@dataclass
class PlanAnswer:
    """A goal's answer: the cells (empty unless it succeeded) and nav2's error name or ''."""

    cells: List[Cell] = field(default_factory=list)
    code: str = ''
    message: str = ''
    learned: bool = False  # answered from the last run, without training
    stopped: str = ''  # CANCELED or PREEMPTED: no answer is sent for it
    seconds: float = 0.0


class GoalOrder:
    """Which goal may plan: the newest accepted one, one at a time."""

    def __init__(self):
        self._newest = None
        self._lock = threading.Lock()
        self.planning = threading.Lock()  # held by the goal that plans

    def arrive(self, key) -> None:
        """Make ``key`` the newest goal: every older one stops at its next check."""
        with self._lock:
            self._newest = key

    def stop_reason(self, key, cancel_requested: bool) -> str:
        """Return why goal ``key`` must stop now (CANCELED, PREEMPTED), or ''."""
        if cancel_requested:
            return CANCELED
        with self._lock:
            return '' if key == self._newest else PREEMPTED


def planner_id_problem(requested: str, served: str) -> Optional[str]:
    """Say why a goal's planner_id is not served (None when it is), as nav2's planner_server."""
    if not requested or not served or requested == served:
        return None
    return f'planner_id {requested!r} is not served here; this planner is {served!r}'


def plan_goal(session: PlanningSession, map_input: Optional[MapInput],
              start: Optional[PoseInput], goal: PoseInput, stop: Callable[[], str],
              planner_ids: Tuple[str, str] = ('', ''), no_start: str = '') -> PlanAnswer:
    """
    Answer one goal with the session: from the last run, or by training until done or ``stop``.

    ``stop`` is called before and between chunks of training and returns CANCELED, PREEMPTED
    or ''. ``planner_ids`` are the goal's and the one served; a start of None is the robot's
    pose, unknown for the reason ``no_start`` (TF_ERROR, as nav2 when TF has no robot pose).
    """
    began = time.perf_counter()
    answer = _plan(session, map_input, start, goal, stop, planner_ids, no_start)
    answer.seconds = time.perf_counter() - began
    return answer


def _plan(session, map_input, start, goal, stop, planner_ids, no_start) -> PlanAnswer:
    stopped = stop()
    if stopped:
        return PlanAnswer(stopped=stopped, message=f'{stopped} before it began')
    problem = planner_id_problem(*planner_ids)
    if problem:
        return PlanAnswer(code=INVALID_PLANNER, message=f'{INVALID_PLANNER}: {problem}')
    if start is None:
        return PlanAnswer(code=TF_ERROR, message=f'{TF_ERROR}: {no_start}')
    if map_input is None:
        return PlanAnswer(code=UNKNOWN, message=f'{UNKNOWN}: no map has been received yet')
    session.set_inputs(map_input, start, goal)
    if session.unchanged() and not session.training:
        return PlanAnswer(cells=session.trainer.final_path() or [], learned=True)
    if not session.unchanged():
        try:
            run = session.begin()
        except PlanError as error:
            return PlanAnswer(code=error.code, message=str(error))
        if run.trivial:
            return PlanAnswer(cells=[session.start])
    while session.training:
        stopped = stop()
        if stopped:
            return PlanAnswer(stopped=stopped, message=f'{stopped} after '
                              f'{session.trainer.episode} episodes')
        session.train_for(CHUNK_S)
    trainer = session.trainer
    path = trainer.final_path()
    if path is not None:
        return PlanAnswer(cells=path)
    if trainer.out_of_time:
        return PlanAnswer(code=TIMEOUT, message=(
            f'{TIMEOUT}: no path to the goal within max_training_s '
            f'({trainer.config.max_training_s:g} s, {trainer.episode} episodes)'))
    return PlanAnswer(code=NO_VALID_PATH, message=(
        f'{NO_VALID_PATH}: {trainer.config.algorithm} found no path to the goal in '
        f'{trainer.episode} episodes, though one exists'))
