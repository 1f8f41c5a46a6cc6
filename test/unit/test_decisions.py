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

"""The learner's two decisions (core/serving/decisions.py), made on a session without ROS."""

from aeq_ros.core.config import LearnerConfig, LearnerNodeConfig
from aeq_ros.core.maps.planning_grid import GridGeometry
from aeq_ros.core.serving.decisions import Action, decide_end, decide_run
from aeq_ros.core.serving.session import MapInput, PlanningSession, PoseInput
import numpy as np

# 1 m cells, row 0 at the origin: a 3 x 4 room with a wall cell at (x 1.5, y 1.5).
VALUES = np.zeros((3, 4), dtype=np.int8)
VALUES[1, 1] = 100
ROOM = MapInput(VALUES, GridGeometry(1.0, 0.0, 0.0, 0.0, 3, 4), 'map')
START, GOAL = PoseInput(0.5, 0.5, 'map'), PoseInput(3.5, 2.5, 'map')


def session(**changes):
    """Return a session whose runs are short."""
    return PlanningSession(LearnerConfig(**{'seed': 1, 'episodes': 50, **changes}),
                           LearnerNodeConfig())


def test_a_missing_input_waits_and_names_what_is_missing():
    decision = decide_run(session(), ROOM, None, GOAL, 'a new map', answering=False)
    assert (decision.action, decision.message) == (Action.WAIT, 'waiting for start')


def test_a_missing_input_refuses_a_waiting_request_at_once():
    decision = decide_run(session(), None, START, None, 'a get_plan request', answering=True)
    assert decision.action is Action.REFUSE
    assert decision.message == 'cannot plan after a get_plan request: no map and no goal yet'


def test_a_start_on_the_wall_is_refused_with_nav2s_code():
    decision = decide_run(session(), ROOM, PoseInput(1.5, 1.5, 'map'), GOAL, 'a new start',
                          answering=False)
    assert decision.action is Action.REFUSE
    assert 'START_OCCUPIED' in decision.message


def test_a_pose_in_another_frame_is_refused_as_a_tf_error():
    decision = decide_run(session(), ROOM, PoseInput(0.5, 0.5, 'odom'), GOAL, 'a new start',
                          answering=False)
    assert decision.action is Action.REFUSE and 'TF_ERROR' in decision.message


def test_inputs_train_once_and_are_kept_when_they_come_again():
    made = session()
    first = decide_run(made, ROOM, START, GOAL, 'a new map', answering=False)
    assert first.action is Action.TRAIN and first.first_episode == 0
    assert made.training and 'fresh' in first.message
    again = decide_run(made, ROOM, START, GOAL, 'a new map', answering=False)
    assert (again.action, again.message) == (Action.KEEP,
                                             'a new map: the same as the current run, kept')


def test_a_start_on_the_goal_is_done_with_a_one_pose_plan():
    decision = decide_run(session(), ROOM, GOAL, GOAL, 'a new goal', answering=False)
    assert (decision.action, decision.plan) == (Action.DONE, [(0, 3)])


def test_a_run_with_a_plan_ends_with_exit_code_0():
    made = session()
    decide_run(made, ROOM, START, GOAL, 'a new map', answering=False)
    made.trainer.train()
    ending = decide_end(made)
    assert (ending.problem, ending.exit_code) == (None, 0)
    assert ending.summary.startswith(f'run {made.run_id} finished')


def test_a_run_without_a_plan_says_why_and_exits_with_1():
    made = session(episodes=1, max_steps=1)
    decide_run(made, ROOM, START, GOAL, 'a new map', answering=False)
    made.trainer.train()
    ending = decide_end(made)
    assert ending.exit_code == 1
    assert ending.problem.startswith('finished without a plan: NO_VALID_PATH')
