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

"""aeq/policy: the arrows RViz is sent, thinned on large maps, along the greedy path."""

import math

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.learning.trainer import new_trainer
from aeq_ros.core.maps.scenes import load_scene
from aeq_ros.messages.geometry import cell_to_xy, xy_to_cell
from aeq_ros.messages.policy_arrows import policy_markers
from aeq_ros.messages.views import value_grid
import numpy as np
import pytest
from test_messages_views import info_of, learned_in, Q, STAMP  # noqa: I100 (the tests' own)
from visualization_msgs.msg import Marker

NEIGHBOUR = {0: (0, -1), 1: (0, 1), 2: (-1, 0), 3: (1, 0)}  # left, right, up, down


@pytest.mark.parametrize('yaw', [0.0, math.pi / 2, -2.0])
def test_policy_arrows_start_at_each_learned_cell_and_point_to_its_greedy_neighbour(yaw):
    info = info_of(3, 2, yaw=yaw)
    markers = policy_markers(Q, learned_in(Q, info), info, 'map', STAMP).markers
    assert len(markers) == 1
    marker = markers[0]
    assert (marker.type, marker.action, marker.ns, marker.header.frame_id) == (
        Marker.LINE_LIST, Marker.ADD, 'aeq/policy', 'map')
    assert marker.scale.x > 0 and marker.color.a == 1.0
    points = [(point.x, point.y) for point in marker.points]
    learned = [(0, 0), (0, 1), (1, 0), (1, 1), (1, 2)]
    actions = {(0, 0): 1, (0, 1): 3, (1, 0): 1, (1, 1): 0, (1, 2): 3}
    assert len(points) == 6 * len(learned)
    for index, cell in enumerate(learned):
        start, tip = np.array(points[6 * index]), np.array(points[6 * index + 1])
        assert start == pytest.approx(cell_to_xy(cell, info))
        assert np.array(points[6 * index + 2]) == pytest.approx(tip)  # both head strokes
        assert np.array(points[6 * index + 4]) == pytest.approx(tip)  # start at the tip
        one_cell_on = start + (tip - start) / np.linalg.norm(tip - start) * info.resolution
        row, col = cell[0] + NEIGHBOUR[actions[cell]][0], cell[1] + NEIGHBOUR[actions[cell]][1]
        assert one_cell_on == pytest.approx(cell_to_xy((row, col), info))


def test_policy_of_a_large_map_thins_the_arrows_to_every_kth_row_and_column():
    info = info_of(150, 100)
    q = np.random.default_rng(3).normal(size=(150 * 100, 4))
    marker = policy_markers(q, learned_in(q, info), info, 'map', STAMP,
                            max_arrows=1000).markers[0]
    cells = [xy_to_cell(point.x, point.y, info) for point in marker.points[0::6]]
    # k = 4 leaves 38 x 25 = 950 arrows (k = 3 would leave 1,700), on rows and columns 0, 4, ...
    assert len(cells) == 950
    assert {row for row, _ in cells} == set(range(0, 100, 4))
    assert {col for _, col in cells} == set(range(0, 150, 4))


def test_policy_of_an_untrained_table_clears_the_markers():
    nothing = np.zeros((6, 4))
    small = info_of(3, 2)
    markers = policy_markers(nothing, learned_in(nothing, small), small, 'map',
                             STAMP)
    assert [marker.action for marker in markers.markers] == [Marker.DELETEALL]
    assert list(value_grid(nothing, learned_in(nothing, small), small, 'map',
                           STAMP).data) == [-1] * 6


def test_policy_arrows_follow_the_greedy_path_of_a_trained_table():
    grid = load_scene('scene1')
    trainer = new_trainer(grid, LearnerConfig(seed=2))
    trainer.train()
    info = info_of(grid.cols, grid.rows, resolution=1.0, x=0.0, y=0.0)
    marker = policy_markers(trainer.q, learned_in(trainer.q, info), info, 'map',
                            STAMP).markers[0]
    arrows = {xy_to_cell(start.x, start.y, info): (tip.x, tip.y)
              for start, tip in zip(marker.points[0::6], marker.points[1::6])}
    path = trainer.greedy_path()
    for cell, after in zip(path, path[1:]):
        here, there = cell_to_xy(cell, info), cell_to_xy(after, info)
        tip = arrows[cell]
        assert math.atan2(tip[1] - here[1], tip[0] - here[0]) == pytest.approx(
            math.atan2(there[1] - here[1], there[0] - here[0]))
    values = np.asarray(value_grid(trainer.q, learned_in(trainer.q, info), info,
                                   'map', STAMP).data)
    assert values.max() == 100 and values.min() == -1
    # Blocked cells are never learned in: -1 in aeq/value.
    assert (np.flipud(values.reshape(grid.rows, grid.cols))[grid.blocked] == -1).all()
