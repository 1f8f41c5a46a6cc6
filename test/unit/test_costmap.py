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

"""aeq_ros/core/serving/costmap.py: the layers combined as nav2's, inflation, clearing, updates."""

import math

from aeq_ros.core.maps.planning_grid import (GridGeometry, inflation_costs,
                                             INSCRIBED_INFLATED_OBSTACLE, LETHAL_OBSTACLE,
                                             NO_INFORMATION)
from aeq_ros.core.serving.costmap import (CostmapSettings, GlobalCostmap, InflationSettings,
                                          inscribed_radius, layers_of, occupancy_of_costs,
                                          static_costs)
from aeq_ros.core.serving.obstacle_layer import ObservationSource
import numpy as np
import pytest

SCAN = ObservationSource('scan', clearing=True, marking=True)


def costmap(values, track_unknown_space=True, radius=0.2, inflation=0.5, scaling=3.0):
    settings = CostmapSettings(robot_radius=radius, track_unknown_space=track_unknown_space)
    built = GlobalCostmap(settings, InflationSettings(inflation, scaling), [SCAN])
    values = np.asarray(values, dtype=np.int8)
    built.set_map(values, GridGeometry(0.1, 0.0, 0.0, 0.0, *values.shape))
    return built


def test_the_static_layer_reads_the_map_as_nav2s_trinary_one():
    values = np.array([[0, 50, 99, 100, -1]], dtype=np.int8)
    assert static_costs(values, True).tolist() == [[0, 0, 0, LETHAL_OBSTACLE, NO_INFORMATION]]
    assert static_costs(values, False).tolist() == [[0, 0, 0, LETHAL_OBSTACLE, 0]]


def test_inflation_is_the_learners_inscribed_then_decaying_and_unknown_kept():
    values = np.zeros((21, 21), dtype=np.int8)
    values[10, 10] = 100
    values[0, :] = -1
    built = costmap(values)
    costs = built.costs
    assert costs[10, 10] == LETHAL_OBSTACLE
    assert costs[10, 12] == INSCRIBED_INFLATED_OBSTACLE  # 0.2 m: on the inscribed radius
    distance = np.array([[9.0]])  # three cells: 0.3 m
    assert costs[10, 13] == inflation_costs(distance, 0.1, 0.2, 0.5, 3.0)[0, 0]
    assert 0 < costs[10, 13] < INSCRIBED_INFLATED_OBSTACLE
    assert costs[10, 16] == 0  # past inflation_radius
    assert (costs[0] == NO_INFORMATION).all()


def test_a_scan_marks_its_end_and_clears_the_way_to_it():
    values = np.full((40, 40), -1, dtype=np.int8)
    built = costmap(values)
    ends = np.array([[3.05, 1.05]])  # 2 m along x from the sensor at (1.05, 1.05)
    bounds = built.add_scan((1.05, 1.05), ends, SCAN)
    built.refresh(bounds)
    assert built.obstacles[10, 30] == LETHAL_OBSTACLE
    assert (built.obstacles[10, 10:30] == 0).all()  # cleared: was unknown
    assert built.costs[10, 30] == LETHAL_OBSTACLE
    assert built.costs[10, 20] == 0 and built.costs[10, 29] == INSCRIBED_INFLATED_OBSTACLE
    # The obstacle moved away: a longer beam along the same line clears the old mark.
    built.refresh(built.add_scan((1.05, 1.05), np.array([[3.45, 1.05]]), SCAN))
    assert built.obstacles[10, 30] == 0 and built.obstacles[10, 34] == LETHAL_OBSTACLE
    assert 0 < built.costs[10, 30] < INSCRIBED_INFLATED_OBSTACLE  # 0.4 m from the new one


def test_ranges_limit_marking_and_clearing():
    built = costmap(np.full((80, 80), -1, dtype=np.int8))
    far = np.array([[1.05 + 2.8, 1.05]])  # 2.8 m: past obstacle_max_range 2.5, within 3
    built.add_scan((1.05, 1.05), far, SCAN)
    assert LETHAL_OBSTACLE not in built.obstacles
    farther = np.array([[1.05 + 5.0, 1.05]])  # cleared only up to raytrace_max_range 3 m
    built.add_scan((1.05, 1.05), farther, SCAN)
    assert built.obstacles[10, 39] == 0 and built.obstacles[10, 41] == NO_INFORMATION


def test_the_static_wall_is_not_cleared_by_a_beam_through_it():
    values = np.zeros((30, 30), dtype=np.int8)
    values[:, 15] = 100
    built = costmap(values)
    built.refresh(built.add_scan((0.55, 1.05), np.array([[2.55, 1.05]]), SCAN))
    assert built.costs[10, 15] == LETHAL_OBSTACLE


def test_an_update_of_its_window_equals_a_full_rebuild():
    rng = np.random.default_rng(3)
    values = np.where(rng.random((120, 150)) < 0.02, 100, 0).astype(np.int8)
    built = costmap(values, radius=0.22, inflation=0.7)
    angles = np.linspace(-math.pi, math.pi, 360, endpoint=False)
    ranges = rng.uniform(0.5, 3.5, 360)
    ends = np.stack((7.0 + ranges * np.cos(angles), 6.0 + ranges * np.sin(angles)), 1)
    built.refresh(built.add_scan((7.0, 6.0), ends, SCAN))
    windowed = built.costs.copy()
    built.refresh()
    assert np.array_equal(windowed, built.costs)


def test_clearing_all_around_or_except_a_square():
    built = costmap(np.zeros((50, 50), dtype=np.int8), track_unknown_space=False)
    ends = np.array([[1.55, 2.55], [4.05, 2.55]])
    built.refresh(built.add_scan((2.55, 2.55), ends, SCAN))
    assert built.obstacles[25, 15] == built.obstacles[25, 40] == LETHAL_OBSTACLE
    built.clear(built.square_around(2.55, 2.55, 2.5), invert=False)  # the near one goes
    assert built.obstacles[25, 15] == 0 and built.obstacles[25, 40] == LETHAL_OBSTACLE
    built.refresh(built.add_scan((2.55, 2.55), ends, SCAN))
    built.clear(built.square_around(2.55, 2.55, 2.5), invert=True)  # the far one goes
    assert built.obstacles[25, 15] == LETHAL_OBSTACLE and built.obstacles[25, 40] == 0
    built.clear()
    assert LETHAL_OBSTACLE not in built.costs


def test_the_footprint_gives_its_inscribed_radius_and_bad_ones_are_refused():
    assert inscribed_radius('[]', 0.22) == 0.22
    square = '[[0.3, 0.2], [0.3, -0.2], [-0.3, -0.2], [-0.3, 0.2]]'
    assert inscribed_radius(square, 0.0) == pytest.approx(0.2)
    with pytest.raises(ValueError, match='footprint'):
        inscribed_radius('[[0, 0]]', 0.0)
    with pytest.raises(ValueError, match='footprint'):
        inscribed_radius('[[1, 2], oops]', 0.0)
    with pytest.raises(ValueError, match='inflation_radius'):
        GlobalCostmap(CostmapSettings(robot_radius=0.5), InflationSettings(0.3, 3.0))


def test_occupancy_values_follow_nav2s_publisher_table():
    costs = np.array([0, 1, 128, 252, 253, 254, 255], dtype=np.uint8)
    assert occupancy_of_costs(costs).tolist() == [0, 1, 1 + 97 * 127 // 251, 98, 99, 100, -1]


def test_the_layers_are_read_from_nav2s_parameters_and_unknown_plugins_warned():
    given = {'static_layer.plugin': 'nav2_costmap_2d::StaticLayer',
             'obstacle_layer.plugin': 'nav2_costmap_2d::ObstacleLayer',
             'obstacle_layer.observation_sources': 'scan',
             'obstacle_layer.scan.topic': '/scan', 'obstacle_layer.scan.clearing': True,
             'obstacle_layer.scan.obstacle_max_range': 2,  # an int in YAML
             'voxel.plugin': 'nav2_costmap_2d::VoxelLayer',
             'inflation_layer.plugin': 'nav2_costmap_2d::InflationLayer',
             'inflation_layer.inflation_radius': 0.7}
    layers = layers_of(['static_layer', 'obstacle_layer', 'voxel', 'inflation_layer'],
                       lambda name, default: given.get(name, default))
    assert layers.static.map_topic == 'map' and layers.inflation.inflation_radius == 0.7
    assert layers.inflation.cost_scaling_factor == 10.0  # nav2's default
    (scan,) = layers.sources
    assert (scan.topic, scan.clearing, scan.marking, scan.obstacle_max_range) == \
        ('/scan', True, True, 2.0)
    assert len(layers.warnings) == 1 and "'voxel'" in layers.warnings[0]
    given['obstacle_layer.scan.data_type'] = 'PointCloud2'
    with pytest.raises(ValueError, match='only LaserScan'):
        layers_of(['obstacle_layer'], lambda name, default: given.get(name, default))
