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

"""Obstacles that move, for the re-convergence runs."""

from collections import deque

from aeq_ros.core.maps.grid import Grid
from aeq_ros.core.maps.search import shortest_path_length
from aeq_ros.report.map_editing import apply_moves, moved_grid
from aeq_ros.report.variants import RECONVERGENCE_RANDOM
import numpy as np


def reachable(grid):
    seen, frontier = {grid.start}, deque([grid.start])
    while frontier:
        row, col = frontier.popleft()
        for cell in ((row + 1, col), (row - 1, col), (row, col + 1), (row, col - 1)):
            if cell not in seen and grid.is_free(cell):
                seen.add(cell)
                frontier.append(cell)
    return seen


def test_scene1_moves_keep_the_count_and_lengthen_the_optimum():
    before, after, moves = moved_grid('scene1')
    assert int(before.blocked.sum()) == int(after.blocked.sum()) and len(moves) == 3
    for old, new in moves:
        assert before.blocked[old] and not after.blocked[old] and after.blocked[new]
    assert (shortest_path_length(before), shortest_path_length(after)) == (22, 24)


def test_random_moves_are_seeded_and_leave_the_goal_reachable():
    _, after, moves = moved_grid(RECONVERGENCE_RANDOM)
    assert after.goal in reachable(after)
    assert moved_grid(RECONVERGENCE_RANDOM)[2] == moves


def test_a_move_that_cuts_the_goal_off_is_refused():
    # 3 x 3, start top-left, goal top-right, obstacles in the bottom corners.
    blocked = np.zeros((3, 3), dtype=bool)
    blocked[2, 0] = blocked[2, 2] = True
    grid = Grid(blocked, (0, 0), (0, 2), 'small')
    around = apply_moves(grid, [((2, 0), (0, 1)), ((2, 2), (1, 1))])
    assert around is not None and shortest_path_length(around) == 6
    assert apply_moves(grid, [((2, 0), (0, 1)), ((2, 2), (1, 0))]) is None  # start walled in
