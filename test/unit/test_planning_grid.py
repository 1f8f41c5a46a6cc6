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


"""The planning grid: inflation by the robot's radius, conservative coarsening, geometry."""

import math

from aeq_ros.core.config import LearnerConfig, LearnerNodeConfig
from aeq_ros.core.maps.endpoints import PlanError
from aeq_ros.core.maps.grid import Grid
from aeq_ros.core.maps.planning_grid import (build_planning_grid, clearance, coarsen,
                                             coarsening_factor, GridGeometry, inflate,
                                             INSCRIBED_INFLATED_OBSTACLE, LETHAL_OBSTACLE,
                                             NO_INFORMATION, occupied_cells,
                                             planning_grid_from_costs, squared_distances)
from aeq_ros.core.maps.search import shortest_path
from aeq_ros.core.serving.session import MapInput, PlanningSession, PoseInput
import numpy as np
import pytest


def occupied_centres(values_bottom_up, resolution, origin=(0.0, 0.0)):
    """Map-frame centres of the occupied cells (no yaw)."""
    rows, cols = np.nonzero(values_bottom_up >= 50)
    return np.column_stack([origin[0] + (cols + 0.5) * resolution,
                            origin[1] + (rows + 0.5) * resolution])


def test_inflation_blocks_exactly_the_disk_of_centres_within_the_radius():
    occupied = np.zeros((11, 11), dtype=bool)
    occupied[5, 5] = True
    blocked = inflate(occupied, 0.15 / 0.05)  # 3 cells; 0.15 / 0.05 rounds below 3
    rows, cols = np.indices(blocked.shape)
    expected = (rows - 5) ** 2 + (cols - 5) ** 2 <= 9
    assert np.array_equal(blocked, expected)
    assert blocked[5, 8] and blocked[7, 7] and not blocked[6, 8]  # 3, sqrt(8) in; sqrt(10) out


@pytest.mark.parametrize('shape, density', [((7, 9), 0.2), ((1, 12), 0.3), ((12, 1), 0.3),
                                            ((40, 40), 0.001), ((60, 80), 0.4), ((3, 3), 1.0)])
def test_squared_distances_are_exact(shape, density):
    rng = np.random.default_rng(sum(shape))
    for _ in range(10):
        occupied = rng.random(shape) < density
        found = squared_distances(occupied)
        if not occupied.any():
            assert np.isinf(found).all()
            continue
        cells = np.argwhere(occupied)
        for row, col in np.ndindex(*shape):  # brute force: the nearest occupied centre
            nearest = ((cells - (row, col)) ** 2).sum(axis=1).min()
            assert found[row, col] == nearest


def test_no_radius_blocks_only_occupied_and_unknown():
    values = np.array([[0, 100, -1], [0, 49, 50]], dtype=np.int8)
    assert occupied_cells(values, False, 50).tolist() == [[False, True, True],
                                                          [False, False, True]]
    assert occupied_cells(values, True, 50).tolist() == [[False, True, False],
                                                         [False, False, True]]
    grid = build_planning_grid(values, 0.05, (0, 0, 0))
    assert np.array_equal(grid.blocked, occupied_cells(values, False, 50)[::-1])


def corridor(free_cells: int) -> np.ndarray:
    """Return a vertical corridor of free cells between two walls, 20 rows (bottom-up)."""
    values = np.zeros((20, free_cells + 2), dtype=np.int8)
    values[:, 0] = values[:, -1] = 100
    return values


def test_a_corridor_exactly_as_wide_as_the_robot_is_closed_one_cell_more_is_open():
    # Radius 0.15 m at 0.05 m: the robot is 0.30 m wide, 6 cells. Between the walls' faces a
    # 6-cell corridor is exactly that wide; its centre line runs on a cell border, so every
    # cell centre in it lies within 0.15 m of a wall centre: closed, as nav2 treats a passage
    # no wider than the robot. With 7 cells, the middle column is 0.20 m from both walls.
    exact = build_planning_grid(corridor(6), 0.05, (0, 0, 0), robot_radius=0.15)
    assert exact.blocked.all()
    wider = build_planning_grid(corridor(7), 0.05, (0, 0, 0), robot_radius=0.15)
    assert wider.blocked[:, 4].sum() == 0 and wider.blocked[:, [0, 1, 2, 3, 5, 6, 7, 8]].all()


def test_coarsening_is_conservative_and_aligned_to_the_origin():
    blocked = np.zeros((5, 5), dtype=bool)  # bottom-up
    blocked[0, 0] = True
    coarse = coarsen(blocked, 2, outside_blocked=True)
    assert coarse.shape == (3, 3)
    assert coarse[0, 0]  # holds the blocked cell at the origin corner
    assert not coarse[1, 1] and not coarse[0, 1]
    assert coarse[2, :].all() and coarse[:, 2].all()  # half outside the map: unknown
    assert not coarsen(blocked, 2, outside_blocked=False)[2, 1]


@pytest.mark.parametrize('map_resolution, wanted, factor', [
    (0.05, 0.0, 1), (0.05, 0.03, 1), (0.05, 0.1, 2), (0.05, 0.12, 2), (0.05, 0.13, 3),
    (0.03, 0.1, 3)])
def test_coarsening_factor_is_the_nearest_whole_number(map_resolution, wanted, factor):
    assert coarsening_factor(map_resolution, wanted) == factor


def test_geometry_puts_planning_cell_centres_in_the_map_frame():
    values = np.zeros((6, 8), dtype=np.int8)  # 6 rows, 8 columns at 0.05 m
    grid = build_planning_grid(values, 0.05, (-1.0, 2.0, 0.0), planning_resolution=0.1)
    assert grid.blocked.shape == (3, 4) and grid.geometry.resolution == pytest.approx(0.1)
    # Row 0 is the top; the bottom-left planning cell is row 2, column 0.
    assert grid.geometry.centre_of((2, 0)) == pytest.approx((-0.95, 2.05))
    assert grid.geometry.centre_of((0, 3)) == pytest.approx((-0.65, 2.25))
    assert grid.geometry.cell_of(-0.95, 2.05) == (2, 0)
    assert grid.geometry.cell_of(-1.01, 2.05) is None


def test_geometry_with_yaw_round_trips():
    geometry = GridGeometry(0.1, 1.0, -2.0, math.pi / 3, 7, 9)
    for cell in ((0, 0), (6, 8), (3, 4)):
        assert geometry.cell_of(*geometry.centre_of(cell)) == cell


@pytest.mark.parametrize('planning_resolution', [0.0, 0.1, 0.15, 0.2])
def test_every_free_planning_cell_is_at_least_the_radius_from_obstacles(planning_resolution):
    rng = np.random.default_rng(5)
    values = np.where(rng.random((60, 70)) < 0.03, 100, 0).astype(np.int8)
    radius = 0.15
    grid = build_planning_grid(values, 0.05, (0.3, -0.2, 0.0), robot_radius=radius,
                               planning_resolution=planning_resolution)
    free = [tuple(cell) for cell in np.argwhere(~grid.blocked)]
    assert free, 'the test map must leave free planning cells'
    assert clearance(grid, free, occupied_centres(values, 0.05, (0.3, -0.2))) >= radius - 1e-9


def test_a_planned_path_keeps_its_clearance():
    values = np.zeros((80, 80), dtype=np.int8)
    values[10:70, 40] = 100  # a wall to go around
    grid = build_planning_grid(values, 0.05, (0, 0, 0), robot_radius=0.2,
                               planning_resolution=0.1)
    start, goal = grid.geometry.cell_of(0.5, 2.0), grid.geometry.cell_of(3.5, 2.0)
    path = shortest_path(Grid(grid.blocked, start, goal))
    assert path is not None
    assert clearance(grid, path, occupied_centres(values, 0.05)) >= 0.2 - 1e-9


def session_on(values, resolution=0.05, radius=0.15):
    """Return a session with a map (bottom-up values) and a robot radius."""
    made = PlanningSession(LearnerConfig(robot_radius=radius), LearnerNodeConfig())
    map_input = MapInput(values, GridGeometry(resolution, 0.0, 0.0, 0.0, *values.shape), 'map')
    return made, map_input


def test_a_start_or_goal_in_the_inflated_zone_is_occupied():
    values = np.zeros((40, 40), dtype=np.int8)
    values[:, 20] = 100  # wall at x = 1.0 .. 1.05
    made, map_input = session_on(values)
    made.set_inputs(map_input, PoseInput(0.93, 1.0, 'map'), PoseInput(0.3, 1.0, 'map'))
    with pytest.raises(PlanError) as error:
        made.check()
    assert error.value.code == 'START_OCCUPIED'
    made.set_inputs(map_input, PoseInput(0.3, 1.0, 'map'), PoseInput(1.2, 1.0, 'map'))
    with pytest.raises(PlanError) as error:
        made.check()
    assert error.value.code == 'GOAL_OCCUPIED'


def test_a_pose_in_another_frame_is_refused_even_when_it_came_before_the_map():
    made, map_input = session_on(np.zeros((20, 20), dtype=np.int8), radius=0.0)
    made.set_inputs(map_input, PoseInput(0.2, 0.2, 'odom'), PoseInput(0.7, 0.7, 'map'))
    with pytest.raises(PlanError) as error:
        made.check()
    assert error.value.code == 'TF_ERROR' and 'odom' in str(error.value)


def test_the_same_cells_in_another_geometry_start_a_new_run():
    values = np.zeros((20, 20), dtype=np.int8)
    made, map_input = session_on(values, radius=0.0)
    made.set_inputs(map_input, PoseInput(0.12, 0.12, 'map'), PoseInput(0.82, 0.82, 'map'))
    made.begin()
    assert made.unchanged()
    moved = MapInput(values, GridGeometry(0.05, 0.0, 0.05, 0.0, 20, 20), 'map')
    made.set_inputs(moved, PoseInput(0.12, 0.12, 'map'), PoseInput(0.82, 0.82, 'map'))
    assert not made.unchanged()
    other_frame = MapInput(values, map_input.geometry, 'world')
    made.set_inputs(other_frame, PoseInput(0.12, 0.12, ''), PoseInput(0.82, 0.82, ''))
    assert not made.unchanged()


def test_a_costmaps_planning_grid_blocks_from_inscribed_and_keeps_the_free_costs():
    costs = np.array([[0, 10, 252, INSCRIBED_INFLATED_OBSTACLE, LETHAL_OBSTACLE,
                       NO_INFORMATION]], dtype=np.uint8)
    grid = planning_grid_from_costs(costs, 0.05, (1.0, 2.0, 0.0))
    assert grid.blocked.tolist() == [[False, False, False, True, True, True]]
    assert grid.costs.tolist() == [[0, 10, 252, 0, 0, 0]]
    assert (grid.geometry.origin_x, grid.geometry.origin_y) == (1.0, 2.0)
    allowed = planning_grid_from_costs(costs, 0.05, (0.0, 0.0), unknown_is_free=True)
    assert allowed.blocked.tolist() == [[False, False, False, True, True, False]]


def test_a_costmaps_planning_grid_is_top_row_first_and_coarsened_dearest():
    costs = np.zeros((4, 4), dtype=np.uint8)  # row 0 at the origin: the bottom one
    costs[0, 0] = LETHAL_OBSTACLE
    costs[3, 3] = 100
    grid = planning_grid_from_costs(costs, 0.05, (0.0, 0.0), planning_resolution=0.1)
    assert grid.factor == 2 and grid.geometry.resolution == pytest.approx(0.1)
    assert grid.blocked.tolist() == [[False, False], [True, False]]
    assert grid.costs.tolist() == [[0, 100], [0, 0]]
    with pytest.raises(ValueError, match='2-D uint8'):
        planning_grid_from_costs(costs.astype(np.int8), 0.05, (0.0, 0.0))
