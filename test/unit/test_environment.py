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

"""Eq. 6's rewards and the Gym-shaped environment (READING 4 and 5)."""

from aeq_ros.core.maps.environment import GridEnv, step_cell
from conftest import corridor, DOWN, LEFT, RIGHT, UP
import numpy as np
import pytest


@pytest.mark.parametrize('row, col, action, expected', [
    (1, 1, RIGHT, (1, 2, 1.0)),     # onto the goal at (1, 2)
    (1, 1, UP, (1, 1, -1.0)),       # into the obstacle at (0, 1): the agent stays
    (2, 1, RIGHT, (2, 2, 0.2)),     # closer: distance to (1, 2) from sqrt(2) to 1
    (2, 1, LEFT, (2, 0, -0.2)),     # farther
    (2, 0, LEFT, (2, 0, -0.1)),     # off the map: stays, "otherwise"
    (2, 0, DOWN, (2, 0, -0.1)),
])
def test_reward_cases(row, col, action, expected):
    blocked = np.zeros((3, 3), dtype=bool)
    blocked[0, 1] = True
    new_row, new_col, reward, _ = step_cell(blocked, row, col, action, 1, 2)
    assert (new_row, new_col) == expected[:2]
    assert reward == pytest.approx(expected[2])


def test_a_sideways_move_under_the_goal_is_farther():
    # Every 4-connected move on the map changes the distance to the goal, so only a border move
    # gets "otherwise" (READING 4): with the goal straight above, a sideways move is farther.
    blocked = np.zeros((3, 3), dtype=bool)
    assert step_cell(blocked, 2, 1, RIGHT, 0, 1)[2] == pytest.approx(-0.2)


def test_gym_shaped_environment():
    env = GridEnv(corridor(), max_steps=2)
    assert env.reset() == (0, 0)
    assert env.step(LEFT) == ((0, 0), pytest.approx(-0.1), False, False)
    assert env.step(RIGHT) == ((0, 1), pytest.approx(0.2), False, True)  # the cap truncates
    env.reset()
    env.step(RIGHT)
    assert env.step(RIGHT) == ((0, 2), 1.0, True, False)
    with pytest.raises(ValueError, match='action must be'):
        env.step(4)
