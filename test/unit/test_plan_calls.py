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

"""aeq_ros/core/serving/plan_calls.py: through poses, IsPathValid, the rate warning."""

from aeq_ros.core.maps.planning_grid import GridGeometry, INSCRIBED_INFLATED_OBSTACLE
from aeq_ros.core.serving.costmap_updates import CostmapUpdates
from aeq_ros.core.serving.goals import CANCELED, PlanAnswer, PREEMPTED
from aeq_ros.core.serving.plan_calls import (costmap_path_validity, goal_ending, in_frame,
                                             NO_VIAPOINTS_GIVEN, path_validity, plan_through,
                                             rate_warning)
from aeq_ros.core.serving.session import PoseInput
from aeq_ros.core.serving.tf_buffer import TfBuffer, Transform
import numpy as np
import pytest

GEOMETRY = GridGeometry(1.0, 0.0, 0.0, 0.0, 3, 5)  # 5 x 3 cells of 1 m


def straight_leg(start, goal):
    """Plan a leg along the top row: the cells from the start's column to the goal's."""
    first, last = int(start.x), int(goal.x)
    step = 1 if last >= first else -1
    return PlanAnswer(cells=[(0, col) for col in range(first, last + step, step)],
                      seconds=0.5)


def end_of(answer):
    row, col = answer.cells[-1]
    return PoseInput(col + 0.5, 2.5, 'map')


def test_legs_are_joined_in_order_without_repeating_where_they_meet():
    goals = [PoseInput(3.5, 2.5, 'map'), PoseInput(1.5, 2.5, 'map')]
    answer = plan_through(goals, PoseInput(0.5, 2.5, 'map'), straight_leg, end_of)
    assert answer.cells == [(0, 0), (0, 1), (0, 2), (0, 3), (0, 2), (0, 1)]
    assert answer.seconds == pytest.approx(1.0) and not answer.code


def test_no_goals_and_a_failed_leg_are_answered_as_nav2_does():
    assert plan_through([], None, straight_leg, end_of).code == NO_VIAPOINTS_GIVEN

    def failing(start, goal):
        if goal.x > 2:
            return PlanAnswer(code='GOAL_OCCUPIED', message='GOAL_OCCUPIED: a wall')
        return straight_leg(start, goal)

    goals = [PoseInput(1.5, 2.5, 'map'), PoseInput(3.5, 2.5, 'map')]
    answer = plan_through(goals, PoseInput(0.5, 2.5, 'map'), failing, end_of)
    assert answer.code == 'GOAL_OCCUPIED' and '(leg 2 of 2)' in answer.message


def test_a_path_is_invalid_from_the_robot_on_at_a_lethal_or_inscribed_cell():
    costs = np.zeros((3, 5), dtype=np.uint8)  # row 0 at the origin
    costs[0, 1] = INSCRIBED_INFLATED_OBSTACLE  # x 1.5, y 0.5
    path = [(0.5, 0.5), (1.5, 0.5), (2.5, 0.5), (3.5, 0.5)]
    assert not path_validity(costs, GEOMETRY, path, robot_xy=(0.4, 0.5))
    assert path_validity(costs, GEOMETRY, path, robot_xy=(2.6, 0.5))  # already passed
    assert not path_validity(costs, GEOMETRY, path, robot_xy=None)
    costs[0, 1] = 252  # costly, not lethal
    assert path_validity(costs, GEOMETRY, path, robot_xy=None)
    assert not path_validity(costs, GEOMETRY, path + [(9.5, 0.5)], robot_xy=None)  # off it
    assert not path_validity(costs, GEOMETRY, [], robot_xy=None)


def test_a_slow_plan_is_warned_in_nav2s_words():
    assert rate_warning(0.01, 20.0) is None
    assert rate_warning(1.0, 0.0) is None
    assert rate_warning(0.1, 20.0) == ('Planner loop missed its desired rate of 20.0000 Hz. '
                                       'Current loop rate is 10.0000 Hz')


def test_a_pose_in_another_frame_is_moved_with_tf_or_kept_with_the_error():
    buffer = TfBuffer()
    given = PoseInput(1.0, 2.0, 'odom')
    assert in_frame(buffer, PoseInput(1.0, 2.0, ''), 0.0, 0.0, 'map', 0.3) == \
        (PoseInput(1.0, 2.0, ''), None)
    kept, error = in_frame(buffer, given, 0.0, 0.0, 'map', 0.3)
    assert kept == given and error.nav2_message().startswith('No Transform available')
    buffer.set_transform('map', 'odom', 0.0, Transform((10.0, 0.0, 0.0)), static=True)
    assert in_frame(buffer, given, 0.0, 0.0, 'map', 0.3) == (PoseInput(11.0, 2.0, 'map'), None)


def test_how_a_goal_ends():
    assert goal_ending(PlanAnswer(cells=[(0, 0)])) == 'succeed'
    assert goal_ending(PlanAnswer(code='NO_VALID_PATH')) == 'abort'
    assert goal_ending(PlanAnswer(stopped=PREEMPTED)) == 'abort'
    assert goal_ending(PlanAnswer(stopped=CANCELED)) == 'canceled'


def test_no_path_is_valid_before_the_costmap_has_a_map():
    assert costmap_path_validity(CostmapUpdates(), TfBuffer(), [(0.5, 0.5)]) is False
