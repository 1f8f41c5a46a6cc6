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

"""The breadth-first yardstick: shortest paths of the paper scenes (READING 9)."""

from aeq_ros.core.maps.scenes import load_scene
from aeq_ros.core.maps.search import shortest_path_length


def test_shortest_paths_of_the_paper_scenes():
    assert shortest_path_length(load_scene('scene1')) == 22
    assert shortest_path_length(load_scene('scene2')) == 23
    scene2 = load_scene('scene2')
    assert (scene2.rows, scene2.cols, scene2.start, scene2.goal) == (12, 13, (0, 0), (11, 12))


def test_least_costs_from_a_cell_are_each_goals_least_cost():
    from aeq_ros.core.maps.generators import random_map
    from aeq_ros.core.maps.grid import Grid
    from aeq_ros.core.maps.search import least_cost_path, least_costs_from
    import numpy as np
    import pytest
    grid = random_map(15, 12, 0.25, 4)
    costs = least_costs_from(grid.blocked, grid.start, 8)
    assert costs[grid.start] == 0.0
    for row in range(grid.rows):
        for col in range(grid.cols):
            found = least_cost_path(Grid(grid.blocked, grid.start, (row, col)), 8)
            if found is None:
                assert not np.isfinite(costs[row, col])
            else:
                assert costs[row, col] == pytest.approx(found[0])
