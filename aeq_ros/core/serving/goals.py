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
time, as in nav2's SimpleActionServer: a goal that arrives while another plans waits in the one
pending slot, without a thread, and preempts the one that plans (it stops at its next check and
is aborted); a newer goal still takes the slot from it (the displaced one is aborted at once).
A cancel stops a goal at its next check; a deactivation stops every goal with its reason. A goal
on the map, start and goal of the last run is answered from what that run learned, without
training; any other starts a run (or goes on with an interrupted one) and trains in short
chunks, so that a stop, or a newer map, is seen within one chunk: a newer map restarts the plan
on it, and an answer is only sent on the map held when it is sent. The answer names nav2's
error code (core.maps.endpoints' names); the node turns each name into nav2's number through the
action's own constants.
"""

from dataclasses import dataclass, field, fields, make_dataclass, replace
import os
import threading
import time
from typing import Callable, Hashable, List, Optional, Tuple

from aeq_ros.core.config import _setting, LearnerConfig, LearnerNodeConfig
from aeq_ros.core.maps.endpoints import INVALID_PLANNER, PlanError, TF_ERROR, UNKNOWN
from aeq_ros.core.maps.grid import Cell
from aeq_ros.core.maps.planning_grid import GridGeometry
from aeq_ros.core.maps.scenes import scenes_dir
from aeq_ros.core.params_file import node_parameters_of
from aeq_ros.core.serving.session import MapInput, PlanningSession, PoseInput
import numpy as np

CANCELED = 'canceled'
PREEMPTED = 'preempted'
# Longest stretch of training between two checks for a cancel, a newer goal or a newer map.
CHUNK_S = 0.02
# The one preset file of learner and planner_server (keyed /**): the planner's defaults.
REAL_MAPS_PRESET = os.path.join(os.path.dirname(scenes_dir()), 'learner_real_maps.yaml')
# A goal's time budget: nav2's planners answer within a second or so; the preset's 60 s is
# for a learner that trains once on a map.
GOAL_BUDGET_S = 5.0


def preset_training(path: str = REAL_MAPS_PRESET) -> dict:
    """Return the training settings of the real-maps preset, with a goal's time budget."""
    names = {spec.name for spec in fields(LearnerConfig)}
    values = {name: value for name, value in node_parameters_of(path, 'planner_server').items()
              if name in names}
    return dict(values, max_training_s=GOAL_BUDGET_S)


def with_defaults(settings_class: type, name: str, **defaults) -> type:
    """Return a subclass of a settings dataclass whose named fields have other defaults."""
    changed = []
    for spec in fields(settings_class):
        if spec.name in defaults:
            changed.append((spec.name, spec.type,
                            field(default=defaults[spec.name], metadata=spec.metadata)))
    return make_dataclass(name, changed, bases=(settings_class,))


PLANNER_TRAINING = preset_training()
PlannerTrainingConfig = with_defaults(LearnerConfig, 'PlannerTrainingConfig', **PLANNER_TRAINING)
_MAX_CELLS = LearnerNodeConfig.__dataclass_fields__['max_cells']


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
    max_cells: int = field(default=_MAX_CELLS.default, metadata=_MAX_CELLS.metadata)


@dataclass
class PlanAnswer:
    """A goal's answer: the cells (empty unless it succeeded) and nav2's error name or ''."""

    cells: List[Cell] = field(default_factory=list)
    code: str = ''
    message: str = ''
    learned: bool = False  # answered from the last run, without training
    stopped: str = ''  # CANCELED, PREEMPTED or why the planner closes: aborted or canceled
    seconds: float = 0.0
    restarts: int = 0  # newer maps that restarted the plan


class GoalOrder:
    """
    Which goal plans: one at a time, one more pending (nav2's SimpleActionServer's two slots).

    No goal waits in a thread: :meth:`arrive` and :meth:`done` return the goals to start now
    (the node starts their execution); a goal started while it is not the one that plans is
    answered at once as preempted. Keys are compared by identity.
    """

    def __init__(self):
        self._planning: Optional[Hashable] = None
        self._pending: Optional[Hashable] = None
        self._closed = ''  # why no goal may plan now ('' when goals may)
        self._idle = threading.Condition()

    def reopen(self) -> None:
        """Let goals plan (activation)."""
        with self._idle:
            self._closed = ''

    def arrive(self, key) -> list:
        """Take goal ``key``; return the goals to start now (itself, or one it displaced)."""
        with self._idle:
            if self._planning is None:
                self._planning = key
                return [key]
            displaced, self._pending = self._pending, key
            return [] if displaced is None else [displaced]

    def done(self, key) -> list:
        """Goal ``key`` has been answered; return the goals to start now (the pending one)."""
        with self._idle:
            if self._planning is not key:
                return []
            self._planning, self._pending = self._pending, None
            self._idle.notify_all()
            return [] if self._planning is None else [self._planning]

    def stop_reason(self, key, cancel_requested: bool) -> str:
        """Return why goal ``key`` must stop now (CANCELED, PREEMPTED, closed's reason), or ''."""
        if cancel_requested:
            return CANCELED
        with self._idle:
            if self._closed:
                return self._closed
            if self._planning is not key or self._pending is not None:
                return PREEMPTED
            return ''

    def close(self, why: str, timeout: float) -> Tuple[list, bool]:
        """
        Stop every goal for reason ``why``; wait up to ``timeout`` s for the one that plans.

        Return the pending goal to start (it is answered with ``why``) and whether the one
        that plans was answered in time.
        """
        with self._idle:
            self._closed = why
            pending, self._pending = self._pending, None
            answered = self._idle.wait_for(lambda: self._planning is None, timeout)
            return ([] if pending is None else [pending]), answered


def warm_up_for(config: LearnerConfig) -> None:
    """Plan once on a tiny map with ``config``: the first goal then compiles nothing."""
    values = np.zeros((6, 6), dtype=np.int8)
    values[2, 2] = 100
    tiny = MapInput(values, GridGeometry(1.0, 0.0, 0.0, 0.0, 6, 6), 'map')
    # Two episodes at most: the code paths compile, whatever the budget of a goal.
    session = PlanningSession(replace(config, max_training_s=0.0, planning_resolution=0.0,
                                      robot_radius=0.0, episodes=2, derive_from_map=False,
                                      inflation_radius=min(config.inflation_radius, 1.0)),
                              LearnerNodeConfig(warm_start=False))
    plan_goal(session, lambda: tiny, PoseInput(0.5, 0.5, 'map'), PoseInput(5.5, 5.5, 'map'),
              lambda: '')


def stopped_answer(stopped: str, when: str, restarts: int = 0) -> PlanAnswer:
    """
    Return the answer of a goal stopped for reason ``stopped`` (``when``: how far it got).

    A cancel or a preemption has no error code, as nav2's; any other reason is the planner
    closing (a deactivation, a cleanup, a shutdown, a signal): the goal is aborted with
    UNKNOWN, nav2's code of a planner that failed, and the reason.
    """
    code = '' if stopped in (CANCELED, PREEMPTED) else UNKNOWN
    message = f'{stopped} {when}'
    return PlanAnswer(code=code, stopped=stopped, restarts=restarts,
                      message=f'{code}: {message}' if code else message)


def goal_end(answer: PlanAnswer) -> str:
    """Return how a goal's action ends: 'canceled', 'abort' (an error, a stop) or 'succeed'."""
    if answer.stopped == CANCELED:
        return 'canceled'
    return 'abort' if answer.code or answer.stopped else 'succeed'


def planner_id_problem(requested: str, served: str) -> Optional[str]:
    """Say why a goal's planner_id is not served (None when it is), as nav2's planner_server."""
    if not requested or not served or requested == served:
        return None
    return f'planner_id {requested!r} is not served here; this planner is {served!r}'


def path_problem(session: PlanningSession, cells: List[Cell]) -> Optional[str]:
    """Say why ``cells`` is no plan on the session's planning grid (None when it is one)."""
    if not cells:
        return None
    at = np.asarray(cells)
    rows, cols = session.blocked.shape
    inside = (at[:, 0] >= 0) & (at[:, 0] < rows) & (at[:, 1] >= 0) & (at[:, 1] < cols)
    if not inside.all():
        return 'the plan leaves the map it was checked on'
    blocked = np.flatnonzero(session.blocked[at[:, 0], at[:, 1]])
    if blocked.size:
        return (f'the plan crosses {blocked.size} blocked cells of the map it was checked on '
                f'(first: {tuple(int(v) for v in at[blocked[0]])})')
    return None


def plan_goal(session: PlanningSession, current_map: Callable[[], Optional[MapInput]],
              start: Optional[PoseInput], goal: PoseInput, stop: Callable[[], str],
              planner_ids: Tuple[str, str] = ('', ''), no_start: str = '',
              no_map: str = 'no map has been received yet') -> PlanAnswer:
    """
    Answer one goal with the session: from the last run, or by training until done or ``stop``.

    ``current_map`` returns the map held now (None: none, for the reason ``no_map``); it is
    asked between chunks, and a newer map restarts the plan on it (``set_inputs``, ``begin``).
    ``stop`` is called before and between chunks of training and returns CANCELED, PREEMPTED,
    another reason, or ''. ``planner_ids`` are the goal's and the one served; a start of None
    is the robot's pose, unknown for the reason ``no_start`` (TF_ERROR, as nav2 when TF has no
    robot pose).
    """
    began = time.perf_counter()
    answer = _plan(session, current_map, start, goal, stop, planner_ids, no_start, no_map)
    answer.seconds = time.perf_counter() - began
    return answer


def _plan(session, current_map, start, goal, stop, planner_ids, no_start, no_map) -> PlanAnswer:
    stopped = stop()
    if stopped:
        return stopped_answer(stopped, 'before it began')
    problem = planner_id_problem(*planner_ids)
    if problem:
        return PlanAnswer(code=INVALID_PLANNER, message=f'{INVALID_PLANNER}: {problem}')
    if start is None:
        return PlanAnswer(code=TF_ERROR, message=f'{TF_ERROR}: {no_start}')
    planned, learned, kept, restarts = None, False, False, -1
    while True:
        map_input = current_map()
        if map_input is None:
            return PlanAnswer(code=UNKNOWN, message=f'{UNKNOWN}: {no_map}')
        if map_input is not planned:  # the first map, or a newer one: plan on it
            planned, restarts = map_input, restarts + 1
            session.set_inputs(map_input, start, goal)
            learned = session.unchanged() and not session.training
            if not session.unchanged():
                try:
                    run = session.begin()
                except PlanError as error:
                    return PlanAnswer(code=error.code, message=str(error), restarts=restarts)
                if run.trivial:
                    return PlanAnswer(cells=[session.start], restarts=restarts)
                kept = run.kept
            continue
        if session.training:
            stopped = stop()
            if stopped:
                return stopped_answer(stopped, f'after {session.trainer.episode} episodes',
                                      restarts)
            session.train_for(CHUNK_S)
            continue
        break  # trained on the map held now
    failure = session.failure()
    if failure is not None:
        return PlanAnswer(code=failure.code, message=str(failure), restarts=restarts)
    cells = session.final_path() or []
    problem = path_problem(session, cells)
    if problem:  # never sent: a plan must hold on the map held when it is sent
        return PlanAnswer(code=UNKNOWN, message=f'{UNKNOWN}: {problem}', restarts=restarts)
    # A lasting learner that tried no move answered from what it had learned of the map.
    learned = learned or (kept and session.trainer.env_steps == 0)
    return PlanAnswer(cells=cells, learned=learned, restarts=restarts)
