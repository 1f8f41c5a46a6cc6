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
from aeq_ros.core.maps.endpoints import TIMEOUT, UNKNOWN
from aeq_ros.core.maps.planning_grid import GridGeometry
from aeq_ros.core.params_file import node_parameters_of
from aeq_ros.core.serving.goals import (CANCELED, GOAL_BUDGET_S, goal_end, GoalOrder, plan_goal,
                                        PlanAnswer, planner_id_problem, PlannerConfig,
                                        PlannerTrainingConfig, PREEMPTED, REAL_MAPS_PRESET,
                                        warm_up_for)
from aeq_ros.core.serving.session import MapInput, PlanningSession, PoseInput
import numpy as np

# 9 x 9 cells at 1 m, walls around; values bottom-up as an OccupancyGrid holds them.
VALUES = np.zeros((9, 9), dtype=np.int8)
VALUES[[0, -1], :] = VALUES[:, [0, -1]] = 100
MAP = MapInput(VALUES, GridGeometry(1.0, 0.0, 0.0, 0.0, 9, 9), 'map')


def held(map_input):
    """Return the map a node holds: the same one at every look."""
    return lambda: map_input


def never() -> str:
    return ''


def session(**changes):
    # 4 moves, no costs: the paths below are counted in 4-connected moves; and
    changes = dict({'connectivity': 4, 'inflation_radius': 0.0, 'max_training_s': 0.0},
                   **changes)  # no time budget: the first run may compile the kernel
    return PlanningSession(replace(PlannerTrainingConfig(), **changes),
                           LearnerNodeConfig(warm_start=False))


def test_the_planner_starts_from_the_real_maps_preset_with_learner_config_fields():
    config = PlannerTrainingConfig()
    assert isinstance(config, LearnerConfig)
    preset = node_parameters_of(REAL_MAPS_PRESET, 'planner_server')
    assert preset == node_parameters_of(REAL_MAPS_PRESET, 'learner')  # one file, both nodes
    assert (config.algorithm, config.connectivity, config.inflation_radius) == \
        (preset['algorithm'], 8, preset['inflation_radius']) == ('goal_tree', 8, 0.55)
    for name, value in preset.items():
        if name != 'max_training_s':
            assert getattr(config, name) == value, name
    assert config.max_training_s == GOAL_BUDGET_S
    assert [name for name, _, _ in settings(PlannerTrainingConfig)] == \
        [name for name, _, _ in settings(LearnerConfig)]
    assert PlannerConfig().max_cells == LearnerNodeConfig().max_cells


class Goal:
    """A goal handle: compared by identity, as rclpy's are not (None has no goal_id)."""

    def __eq__(self, other):
        return self is other or other.goal_id  # raises for None, as ServerGoalHandle does

    __hash__ = object.__hash__


def test_one_goal_plans_one_waits_without_a_thread_and_a_newer_preempts():
    order, (a, b, c) = GoalOrder(), (Goal(), Goal(), Goal())
    assert order.arrive(a) == [a]  # started at once
    assert order.stop_reason(a, False) == ''
    assert order.arrive(b) == []  # pending, not started: no thread waits
    assert order.stop_reason(a, False) == PREEMPTED  # a stops at its next check
    assert order.arrive(c) == [b]  # b displaced: started, to be answered at once
    assert order.stop_reason(b, False) == PREEMPTED
    assert order.stop_reason(c, True) == CANCELED
    assert order.done(b) == []  # not the one that plans
    assert order.done(a) == [c]  # a answered: c starts and plans
    assert order.stop_reason(c, False) == ''
    assert order.done(c) == []


def test_every_one_of_fifty_goals_is_started_once_and_one_plans_at_the_end():
    order, goals, started = GoalOrder(), [Goal() for _ in range(50)], []
    for goal in goals:
        started += order.arrive(goal)
    started += order.done(goals[0])
    assert sorted(map(id, started)) == sorted(map(id, goals))
    assert [g for g in goals if order.stop_reason(g, False) == ''] == [goals[-1]]


def test_a_deactivation_stops_every_goal_with_its_reason():
    order, (a, b) = GoalOrder(), (Goal(), Goal())
    order.arrive(a)
    order.arrive(b)
    pending, answered = order.close('aborted: deactivated', 0.01)
    assert pending == [b] and not answered  # a still plans
    assert order.stop_reason(a, False) == order.stop_reason(b, False) == 'aborted: deactivated'
    assert order.done(a) == []
    assert order.close('again', 0.01) == ([], True)
    order.reopen()
    assert order.arrive(a) == [a] and order.stop_reason(a, False) == ''


def test_a_goal_the_closing_planner_stops_is_unknown_with_the_reason_a_preempted_one_no_code():
    def stops_once_begun(reason):
        checks = []

        def stop() -> str:  # the first check comes before the run begins
            checks.append(1)
            return reason if len(checks) > 1 else ''
        return stop
    for reason, code in (('aborted: the planner is stopping', UNKNOWN), (PREEMPTED, ''),
                         (CANCELED, '')):
        for stop in (lambda: reason, stops_once_begun(reason)):  # before it began, or training
            answer = plan_goal(session(), held(MAP), PoseInput(1.5, 1.5, 'map'),
                               PoseInput(7.5, 7.5, 'map'), stop)
            assert (answer.code, answer.stopped) == (code, reason) and not answer.cells
            assert reason in answer.message and answer.message.startswith(code)


def test_how_a_goal_ends_as_nav2_ends_it():
    assert goal_end(PlanAnswer(stopped=CANCELED)) == 'canceled'
    for aborted in (PlanAnswer(stopped=PREEMPTED), PlanAnswer(code=UNKNOWN),
                    PlanAnswer(code=UNKNOWN, stopped='aborted: the planner is stopping')):
        assert goal_end(aborted) == 'abort'
    assert goal_end(PlanAnswer(cells=[(0, 0)])) == 'succeed'


def test_planner_ids_as_nav2_matches_them():
    assert planner_id_problem('', 'GridBased') is None
    assert planner_id_problem('GridBased', 'GridBased') is None
    assert planner_id_problem('Smac', '') is None
    assert 'Smac' in planner_id_problem('Smac', 'GridBased')


def test_a_goal_trains_then_its_repeat_is_answered_from_what_was_learned():
    planning = session()
    first = plan_goal(planning, held(MAP), PoseInput(1.5, 1.5, 'map'), PoseInput(7.5, 7.5, 'map'),
                      never)
    assert first.code == '' and not first.learned
    assert first.cells[0] == (7, 1) and first.cells[-1] == (1, 7) and len(first.cells) == 13
    episodes = planning.trainer.episode
    again = plan_goal(planning, held(MAP), PoseInput(1.5, 1.5, ''), PoseInput(7.5, 7.5, 'map'),
                      never)
    assert again.learned and again.cells == first.cells
    assert planning.trainer.episode == episodes  # nothing trained


def test_a_stopped_goal_leaves_its_run_to_go_on_with_later():
    planning = session()
    checks = []

    def cancel_once_begun() -> str:  # the first check comes before the run begins
        checks.append(1)
        return CANCELED if len(checks) > 1 else ''
    stopped = plan_goal(planning, held(MAP),
                        PoseInput(1.5, 1.5, 'map'), PoseInput(7.5, 7.5, 'map'),
                        cancel_once_begun)
    assert stopped.stopped == CANCELED and not stopped.cells
    assert planning.training
    later = plan_goal(planning, held(MAP), PoseInput(1.5, 1.5, 'map'), PoseInput(7.5, 7.5, 'map'),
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
        answer = plan_goal(planning, held(MAP), PoseInput(*start), PoseInput(*goal), never)
        assert answer.code == code and answer.message.startswith(code), answer.message
    answer = plan_goal(planning, held(None),
                       PoseInput(1.5, 1.5, ''), PoseInput(7.5, 7.5, ''), never)
    assert answer.code == UNKNOWN and 'no map' in answer.message


def test_no_valid_path_when_the_goal_is_walled_off():
    values = VALUES.copy()
    values[:, 4] = 100
    walled = MapInput(values, MAP.geometry, 'map')
    answer = plan_goal(session(), held(walled), PoseInput(1.5, 1.5, ''), PoseInput(7.5, 7.5, ''),
                       never)
    assert answer.code == 'NO_VALID_PATH'


def test_a_path_not_found_within_the_time_budget_is_a_timeout():
    planning = session(algorithm='qlearning', max_steps=2, max_training_s=0.05,
                       derive_from_map=False,
                       episodes=10_000_000)
    answer = plan_goal(planning, held(MAP),
                       PoseInput(1.5, 1.5, ''), PoseInput(7.5, 7.5, ''), never)
    assert answer.code == TIMEOUT and 'max_training_s' in answer.message
    assert answer.message == str(planning.failure())  # worded by the session


def test_the_episode_budget_spent_without_a_path_is_no_valid_path():
    planning = session(algorithm='qlearning', max_steps=2, derive_from_map=False, episodes=5,
                       max_training_s=0.0)
    answer = plan_goal(planning, held(MAP),
                       PoseInput(1.5, 1.5, ''), PoseInput(7.5, 7.5, ''), never)
    assert answer.code == 'NO_VALID_PATH' and 'without a path' in answer.message
    assert answer.message == str(planning.failure())


def test_start_equal_to_goal_is_a_one_cell_path():
    answer = plan_goal(session(), held(MAP),
                       PoseInput(3.5, 3.5, ''), PoseInput(3.5, 3.5, ''), never)
    assert answer.code == '' and answer.cells == [(5, 3)]


def test_a_goal_for_another_planner_or_without_a_robot_pose_is_refused_first():
    planning = session()
    answer = plan_goal(planning, held(MAP),
                       PoseInput(1.5, 1.5, ''), PoseInput(7.5, 7.5, ''), never,
                       ('Smac', 'GridBased'))
    assert answer.code == 'INVALID_PLANNER' and 'Smac' in answer.message
    answer = plan_goal(planning, held(MAP), None, PoseInput(7.5, 7.5, ''), never,
                       no_start='no robot pose on /amcl_pose yet')
    assert answer.code == 'TF_ERROR' and 'amcl_pose' in answer.message
    answer = plan_goal(planning, held(MAP), PoseInput(1.5, 1.5, ''), PoseInput(7.5, 7.5, ''),
                       lambda: PREEMPTED)
    assert answer.stopped == PREEMPTED and planning.trainer is None  # nothing began


def test_a_newer_map_between_chunks_restarts_the_plan_on_it():
    walled = VALUES.copy()
    walled[5:8, 5:8] = 100
    walled[6, 6] = 0  # the goal, (6.5, 6.5), walled in
    maps, looks = [MAP], []

    def current():
        looks.append(1)
        if len(looks) == 2:  # once the run began: a new map walls the goal in
            maps.append(MapInput(walled, MAP.geometry, 'map'))
        return maps[-1]
    answer = plan_goal(session(), current, PoseInput(1.5, 1.5, ''), PoseInput(6.5, 6.5, ''),
                       never)
    assert answer.code == 'NO_VALID_PATH' and answer.restarts == 1, answer.message


def test_an_answer_is_sent_only_on_the_map_held_when_it_is_sent():
    planning, maps, looks = session(), [MAP], []
    first = plan_goal(planning, held(MAP), PoseInput(1.5, 1.5, ''), PoseInput(7.5, 7.5, ''),
                      never)
    assert first.code == ''
    moved = VALUES.copy()
    moved[2:8, 4] = 100  # a wall across the old path: the repeat must plan around it

    def current():  # the new map comes once the repeat was found learned already
        looks.append(1)
        if len(looks) == 2:
            maps.append(MapInput(moved, MAP.geometry, 'map'))
        return maps[-1]
    again = plan_goal(planning, current, PoseInput(1.5, 1.5, ''), PoseInput(7.5, 7.5, ''),
                      never)
    assert again.code == '' and not again.learned and again.restarts == 1
    assert not any(moved[::-1][row, col] for row, col in again.cells)
    assert [cell for cell in again.cells if cell[1] == 4] == [(7, 4)]  # the one gap


def test_a_refused_map_is_the_reason_a_goal_is_told():
    answer = plan_goal(session(), held(None), PoseInput(1.5, 1.5, ''), PoseInput(7.5, 7.5, ''),
                       never, no_map='the map on /map was refused: 4,000,001 cells')
    assert answer.code == UNKNOWN and 'refused: 4,000,001 cells' in answer.message


def test_the_warm_up_ends_whatever_the_goal_budget():
    warm_up_for(replace(PlannerTrainingConfig(), algorithm='qlearning', max_steps=3,
                        episodes=10_000_000, max_training_s=0.0, derive_from_map=False,
                        connectivity=4, inflation_radius=0.0))
