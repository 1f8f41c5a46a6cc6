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

"""Message conversions without ROS running: what RViz is sent, and the map_server answers."""

import math

from aeq_ros import conversions
from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.learners import Trainer
from aeq_ros.core.mapfile import IMAGE, MapFileError, METADATA, MISSING
from aeq_ros.core.scenes import load_scene
from aeq_ros.core.values import learned_cells
from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import MapMetaData
from nav_msgs.srv import LoadMap
import numpy as np
import pytest
from visualization_msgs.msg import Marker

STAMP = Time(sec=12, nanosec=5)
# Made up: a 2 x 3 map (row 0 on top); cell (0, 2) never learned in, (1, 1) a tie of left/right.
Q = np.array([[0.1, 0.5, -0.2, 0.0],
              [0.3, 0.2, 0.0, 0.9],
              [0.0, 0.0, 0.0, 0.0],
              [-1.0, -0.5, -0.7, -0.6],
              [0.4, 0.4, 0.1, 0.2],
              [0.0, 0.0, 0.0, 0.2]])
NEIGHBOUR = {0: (0, -1), 1: (0, 1), 2: (-1, 0), 3: (1, 0)}  # left, right, up, down


def learned_in(q, info):
    """Return the cells learned in of a Q-table that started at 0."""
    return learned_cells(q, 0.0, (info.height, info.width))


def info_of(width, height, resolution=0.5, x=-1.0, y=2.0, yaw=0.0):
    """Map metadata with an origin that is not (0, 0)."""
    info = MapMetaData(resolution=resolution, width=width, height=height)
    info.origin.position.x, info.origin.position.y = x, y
    info.origin.orientation = conversions.yaw_to_quaternion(yaw)
    return info


def test_value_grid_is_the_scaled_values_in_occupancy_grid_order():
    info = info_of(3, 2)
    msg = conversions.value_grid(Q, learned_in(Q, info), info, 'map', STAMP)
    assert msg.header.frame_id == 'map' and msg.header.stamp == STAMP
    assert (msg.info.width, msg.info.height, msg.info.resolution) == (3, 2, 0.5)
    assert msg.info.origin == info.origin
    # Row 0 of an OccupancyGrid is the bottom row: the grid's row 1 comes first.
    assert list(msg.data) == [0, 64, 50, 71, 100, -1]


@pytest.mark.parametrize('yaw', [0.0, math.pi / 2, -2.0])
def test_policy_arrows_start_at_each_learned_cell_and_point_to_its_greedy_neighbour(yaw):
    info = info_of(3, 2, yaw=yaw)
    markers = conversions.policy_markers(Q, learned_in(Q, info), info, 'map', STAMP).markers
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
        assert start == pytest.approx(conversions.cell_to_xy(cell, info))
        assert np.array(points[6 * index + 2]) == pytest.approx(tip)  # both head strokes
        assert np.array(points[6 * index + 4]) == pytest.approx(tip)  # start at the tip
        one_cell_on = start + (tip - start) / np.linalg.norm(tip - start) * info.resolution
        row, col = cell[0] + NEIGHBOUR[actions[cell]][0], cell[1] + NEIGHBOUR[actions[cell]][1]
        assert one_cell_on == pytest.approx(conversions.cell_to_xy((row, col), info))


def test_policy_of_a_large_map_thins_the_arrows_to_every_kth_row_and_column():
    info = info_of(150, 100)
    q = np.random.default_rng(3).normal(size=(150 * 100, 4))
    marker = conversions.policy_markers(q, learned_in(q, info), info, 'map', STAMP,
                                        max_arrows=1000).markers[0]
    cells = [conversions.xy_to_cell(point.x, point.y, info) for point in marker.points[0::6]]
    # k = 4 leaves 38 x 25 = 950 arrows (k = 3 would leave 1,700), on rows and columns 0, 4, ...
    assert len(cells) == 950
    assert {row for row, _ in cells} == set(range(0, 100, 4))
    assert {col for _, col in cells} == set(range(0, 150, 4))


def test_policy_of_an_untrained_table_clears_the_markers():
    nothing = np.zeros((6, 4))
    small = info_of(3, 2)
    markers = conversions.policy_markers(nothing, learned_in(nothing, small), small, 'map',
                                         STAMP)
    assert [marker.action for marker in markers.markers] == [Marker.DELETEALL]
    assert list(conversions.value_grid(nothing, learned_in(nothing, small), small, 'map',
                                       STAMP).data) == [-1] * 6


def test_policy_arrows_follow_the_greedy_path_of_a_trained_table():
    grid = load_scene('scene1')
    trainer = Trainer(grid, LearnerConfig(seed=2))
    trainer.train()
    info = info_of(grid.cols, grid.rows, resolution=1.0, x=0.0, y=0.0)
    marker = conversions.policy_markers(trainer.q, learned_in(trainer.q, info), info, 'map',
                                        STAMP).markers[0]
    arrows = {conversions.xy_to_cell(start.x, start.y, info): (tip.x, tip.y)
              for start, tip in zip(marker.points[0::6], marker.points[1::6])}
    path = trainer.greedy_path()
    for cell, after in zip(path, path[1:]):
        here, there = conversions.cell_to_xy(cell, info), conversions.cell_to_xy(after, info)
        tip = arrows[cell]
        assert math.atan2(tip[1] - here[1], tip[0] - here[0]) == pytest.approx(
            math.atan2(there[1] - here[1], there[0] - here[0]))
    values = np.asarray(conversions.value_grid(trainer.q, learned_in(trainer.q, info), info,
                                               'map', STAMP).data)
    assert values.max() == 100 and values.min() == -1
    # Blocked cells are never learned in: -1 in aeq/value.
    assert (np.flipud(values.reshape(grid.rows, grid.cols))[grid.blocked] == -1).all()


@pytest.mark.parametrize('part, result', [
    (MISSING, LoadMap.Response.RESULT_MAP_DOES_NOT_EXIST),
    (METADATA, LoadMap.Response.RESULT_INVALID_MAP_METADATA),
    (IMAGE, LoadMap.Response.RESULT_INVALID_MAP_DATA),
    ('something else', LoadMap.Response.RESULT_UNDEFINED_FAILURE),
])
def test_load_map_result_of_each_failing_part(part, result):
    assert conversions.load_map_result(MapFileError('m.yaml', 'broken', part)) == result


def test_pose_on_map_problem_names_off_map_occupied_and_unknown_cells():
    values = np.zeros((2, 3), dtype=np.int8)  # OccupancyGrid order: row 0 at the bottom
    values[0, 1], values[1, 2] = 100, -1
    msg = conversions.values_to_occupancy(values, 0.5, (-1.0, 2.0), 'map', STAMP)

    def problem(x, y):
        pose = PoseStamped()
        pose.pose.position.x, pose.pose.position.y = x, y
        return conversions.pose_on_map_problem(pose, msg, 50, 'goal')

    assert problem(-0.75, 2.25) is None
    assert problem(-0.25, 2.25) == ('GOAL_OCCUPIED: the goal (-0.25, 2.25) is on an occupied '
                                    'cell (value 100)')
    assert problem(0.25, 2.75) == ('GOAL_OCCUPIED: the goal (0.25, 2.75) is on an unknown cell '
                                   '(value -1)')
    assert problem(0.75, 2.25) == 'GOAL_OUTSIDE_MAP: the goal (0.75, 2.25) is not on the 3 x 2 map'
    assert conversions.occupancy_summary(msg) == (
        '3 x 2 cells at 0.5 m, 1 at 100 (occupied), 0 between 1 and 99, 1 unknown')
