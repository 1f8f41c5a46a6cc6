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

"""Start and goal checks: each problem's nav2 name, the order, the path and the frame."""

from aeq_ros.core.maps.endpoints import (endpoint_problem, endpoints_grid, frame_problem,
                                         NO_VALID_PATH, PlanError, TF_ERROR)
import numpy as np
import pytest

# row 0 at the top: a wall down column 2 with a gap in the bottom row
BLOCKED = np.array([[0, 0, 1, 0],
                    [0, 0, 1, 0],
                    [0, 0, 0, 0]], dtype=bool)


@pytest.mark.parametrize('start, goal, code, cell', [
    (None, (0, 0), 'START_OUTSIDE_MAP', None),
    ((0, 0), (3, 0), 'GOAL_OUTSIDE_MAP', None),
    ((-1, -1), (3, 0), 'START_OUTSIDE_MAP', None),  # the session's cell for a pose off the map
    ((0, 2), (3, 0), 'START_OCCUPIED', (0, 2)),
    ((0, 0), (1, 2), 'GOAL_OCCUPIED', (1, 2)),
])
def test_each_endpoint_problem_has_its_nav2_name_and_cell(start, goal, code, cell):
    with pytest.raises(PlanError) as raised:
        endpoints_grid(BLOCKED, start, goal)
    assert raised.value.code == code and raised.value.cell == cell
    assert str(raised.value).startswith(f'{code}: ')


def test_the_start_is_checked_before_the_goal():
    with pytest.raises(PlanError, match='START_OCCUPIED'):
        endpoints_grid(BLOCKED, (0, 2), (9, 9))


def test_a_free_path_gives_the_grid_and_the_shortest_moves():
    grid, shortest = endpoints_grid(BLOCKED, (0, 0), (0, 3), name='wall')
    assert (grid.start, grid.goal, grid.name) == ((0, 0), (0, 3), 'wall')
    assert shortest == 7  # down to the gap in the bottom row, across, and up: 2 + 3 + 2


def test_no_path_is_no_valid_path_with_the_places_given():
    blocked = BLOCKED.copy()
    blocked[2, 2] = True
    with pytest.raises(PlanError) as raised:
        endpoints_grid(blocked, (0, 0), (0, 3), places=('(0.5, 2.5)', '(3.5, 2.5)'))
    assert raised.value.code == NO_VALID_PATH
    assert 'start (0.5, 2.5) to the goal (3.5, 2.5)' in str(raised.value)


def test_endpoint_problem_words_the_place_and_what_blocked_means():
    problem = endpoint_problem(BLOCKED, (1, 2), 'goal', '(2.50, 1.50)', 'on an occupied cell')
    assert str(problem) == 'GOAL_OCCUPIED: the goal (2.50, 1.50) is on an occupied cell'
    assert str(endpoint_problem(BLOCKED, None, 'start', '(9.00, 9.00)')) == \
        'START_OUTSIDE_MAP: the start (9.00, 9.00) is not on the 4 x 3 map'
    assert endpoint_problem(BLOCKED, (2, 2), 'start') is None


def test_frame_problem_only_when_both_frames_are_named_and_differ():
    assert frame_problem('start', 'odom', 'map').code == TF_ERROR
    assert "'odom'" in str(frame_problem('start', 'odom', 'map'))
    assert frame_problem('start', '', 'map') is None
    assert frame_problem('start', 'map', 'map') is None
    assert frame_problem('start', 'odom', '') is None
