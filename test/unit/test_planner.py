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

"""The planner's decisions without ROS: goal order, planner ids, answers and their codes."""

from dataclasses import replace

from aeq_ros.core.config import LearnerConfig, LearnerNodeConfig, settings
from aeq_ros.core.planner import (CANCELED, GoalOrder, plan_goal, planner_id_problem,
                                  PlannerTrainingConfig, PREEMPTED, TIMEOUT, UNKNOWN)
from aeq_ros.core.planning_grid import GridGeometry
from aeq_ros.core.session import MapInput, PlanningSession, PoseInput
import numpy as np

# 9 x 9 cells at 1 m, walls around; values bottom-up as an OccupancyGrid holds them.
VALUES = np.zeros((9, 9), dtype=np.int8)
VALUES[[0, -1], :] = VALUES[:, [0, -1]] = 100
MAP = MapInput(VALUES, GridGeometry(1.0, 0.0, 0.0, 0.0, 9, 9), 'map')


def never() -> str:
    return ''


def session(**changes):
    return PlanningSession(replace(PlannerTrainingConfig(), **changes),
                           LearnerNodeConfig(warm_start=False))


def test_the_planner_starts_from_the_real_maps_preset_with_learner_config_fields():
    config = PlannerTrainingConfig()
    assert isinstance(config, LearnerConfig)
    assert (config.algorithm, config.derive_from_map, config.planning_steps) == \
        ('prioritized_sweeping', True, 0)
    assert [name for name, _, _ in settings(PlannerTrainingConfig)] == \
        [name for name, _, _ in settings(LearnerConfig)]


def test_the_newest_goal_plans_and_a_cancel_stops_any():
    order = GoalOrder()
    order.arrive('a')
    assert order.stop_reason('a', False) == ''
    order.arrive('b')
    assert order.stop_reason('a', False) == PREEMPTED
    assert order.stop_reason('b', True) == CANCELED
    order.arrive(None)  # deactivation: none may plan
    assert order.stop_reason('b', False) == PREEMPTED


def test_planner_ids_as_nav2_matches_them():
    assert planner_id_problem('', 'GridBased') is None
    assert planner_id_problem('GridBased', 'GridBased') is None
    assert planner_id_problem('Smac', '') is None
    assert 'Smac' in planner_id_problem('Smac', 'GridBased')


def test_a_goal_trains_then_its_repeat_is_answered_from_what_was_learned():
    planning = session()
    first = plan_goal(planning, MAP, PoseInput(1.5, 1.5, 'map'), PoseInput(7.5, 7.5, 'map'),
                      never)
    assert first.code == '' and not first.learned
    assert first.cells[0] == (7, 1) and first.cells[-1] == (1, 7) and len(first.cells) == 13
    episodes = planning.trainer.episode
    again = plan_goal(planning, MAP, PoseInput(1.5, 1.5, ''), PoseInput(7.5, 7.5, 'map'),
                      never)
    assert again.learned and again.cells == first.cells
    assert planning.trainer.episode == episodes  # nothing trained


def test_a_stopped_goal_leaves_its_run_to_go_on_with_later():
    planning = session()
    checks = []

    def cancel_once_begun() -> str:  # the first check comes before the run begins
        checks.append(1)
        return CANCELED if len(checks) > 1 else ''
    stopped = plan_goal(planning, MAP, PoseInput(1.5, 1.5, 'map'), PoseInput(7.5, 7.5, 'map'),
                        cancel_once_begun)
    assert stopped.stopped == CANCELED and not stopped.cells
    assert planning.training
    later = plan_goal(planning, MAP, PoseInput(1.5, 1.5, 'map'), PoseInput(7.5, 7.5, 'map'),
                      never)
    assert later.code == '' and len(later.cells) == 13


def test_each_failure_names_nav2s_code():
    planning = session()
    cases = [((1.5, 1.5, 'odom'), (7.5, 7.5, 'map'), 'TF_ERROR'),
             ((-1.0, 1.5, 'map'), (7.5, 7.5, 'map'), 'START_OUTSIDE_MAP'),
             ((1.5, 1.5, 'map'), (7.5, 70.0, 'map'), 'GOAL_OUTSIDE_MAP'),
             ((0.5, 1.5, 'map'), (7.5, 7.5, 'map'), 'START_OCCUPIED'),
             ((1.5, 1.5, 'map'), (8.5, 7.5, 'map'), 'GOAL_OCCUPIED')]
    for start, goal, code in cases:
        answer = plan_goal(planning, MAP, PoseInput(*start), PoseInput(*goal), never)
        assert answer.code == code and answer.message.startswith(code), answer.message
    answer = plan_goal(planning, None, PoseInput(1.5, 1.5, ''), PoseInput(7.5, 7.5, ''), never)
    assert answer.code == UNKNOWN and 'no map' in answer.message


def test_no_valid_path_when_the_goal_is_walled_off():
    values = VALUES.copy()
    values[:, 4] = 100
    walled = MapInput(values, MAP.geometry, 'map')
    answer = plan_goal(session(), walled, PoseInput(1.5, 1.5, ''), PoseInput(7.5, 7.5, ''),
                       never)
    assert answer.code == 'NO_VALID_PATH'


def test_a_path_not_found_within_the_time_budget_is_a_timeout():
    planning = session(algorithm='qlearning', max_steps=2, max_training_s=0.05,
                       derive_from_map=False,
                       episodes=10_000_000)
    answer = plan_goal(planning, MAP, PoseInput(1.5, 1.5, ''), PoseInput(7.5, 7.5, ''), never)
    assert answer.code == TIMEOUT and 'max_training_s' in answer.message


def test_the_episode_budget_spent_without_a_path_is_no_valid_path():
    planning = session(algorithm='qlearning', max_steps=2, derive_from_map=False, episodes=5,
                       max_training_s=0.0)
    answer = plan_goal(planning, MAP, PoseInput(1.5, 1.5, ''), PoseInput(7.5, 7.5, ''), never)
    assert answer.code == 'NO_VALID_PATH' and 'found no path' in answer.message


def test_start_equal_to_goal_is_a_one_cell_path():
    answer = plan_goal(session(), MAP, PoseInput(3.5, 3.5, ''), PoseInput(3.5, 3.5, ''), never)
    assert answer.code == '' and answer.cells == [(5, 3)]


def test_a_goal_for_another_planner_or_without_a_robot_pose_is_refused_first():
    planning = session()
    answer = plan_goal(planning, MAP, PoseInput(1.5, 1.5, ''), PoseInput(7.5, 7.5, ''), never,
                       ('Smac', 'GridBased'))
    assert answer.code == 'INVALID_PLANNER' and 'Smac' in answer.message
    answer = plan_goal(planning, MAP, None, PoseInput(7.5, 7.5, ''), never,
                       no_start='no robot pose on /amcl_pose yet')
    assert answer.code == 'TF_ERROR' and 'amcl_pose' in answer.message
    answer = plan_goal(planning, MAP, PoseInput(1.5, 1.5, ''), PoseInput(7.5, 7.5, ''),
                       lambda: PREEMPTED)
    assert answer.stopped == PREEMPTED and planning.trainer is None  # nothing began
