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

"""The core's cell-by-cell reading of a Q-table, on made-up tables."""

from aeq_ros.core.learning.values import (greedy_actions, greedy_values, learned_cells,
                                          scaled_values)
import numpy as np

# A 2 x 3 map; rows of Q are cells in the grid's order (row 0 on top), columns left, right,
# up, down. Cell (0, 2) was never learned in (all q_init = 0); (1, 1) has a tie.
Q = np.array([[0.1, 0.5, -0.2, 0.0],
              [0.3, 0.2, 0.0, 0.9],
              [0.0, 0.0, 0.0, 0.0],
              [-1.0, -0.5, -0.7, -0.6],
              [0.4, 0.4, 0.1, 0.2],
              [0.0, 0.0, 0.0, 0.2]])


def test_greedy_values_and_actions_per_cell():
    assert np.array_equal(greedy_values(Q, (2, 3)), [[0.5, 0.9, 0.0], [-0.5, 0.4, 0.2]])
    # left, right, up, down = 0, 1, 2, 3; the tie in (1, 1) goes to the first, left.
    assert np.array_equal(greedy_actions(Q, (2, 3)), [[1, 3, 0], [1, 0, 3]])


def test_learned_cells_are_those_whose_row_left_q_init():
    assert np.array_equal(learned_cells(Q, 0.0, (2, 3)),
                          [[True, True, False], [True, True, True]])
    assert not learned_cells(np.full((6, 4), 2.5), 2.5, (2, 3)).any()


def test_scaled_values_run_from_the_lowest_to_the_highest_learned():
    learned = learned_cells(Q, 0.0, (2, 3))
    scaled = scaled_values(greedy_values(Q, (2, 3)), learned)
    assert scaled.dtype == np.int8
    # -0.5 is the lowest (0), 0.9 the highest (100); 0.5 is (0.5 + 0.5) / 1.4 of the way.
    assert np.array_equal(scaled, [[71, 100, -1], [0, 64, 50]])


def test_scaled_values_without_a_spread_or_without_learning():
    values = np.full((2, 2), 0.3)
    assert np.array_equal(scaled_values(values, np.array([[True, False], [True, True]])),
                          [[0, -1], [0, 0]])
    assert np.array_equal(scaled_values(values, np.zeros((2, 2), bool)), np.full((2, 2), -1))
