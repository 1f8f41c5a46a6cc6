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

"""aeq_ros/core/serving/costmap_updates.py: the global costmap node's decisions, without ROS."""

from aeq_ros.core.maps.planning_grid import GridGeometry, LETHAL_OBSTACLE
from aeq_ros.core.serving.costmap import (CostmapSettings, InflationSettings, Layers,
                                          StaticSettings)
from aeq_ros.core.serving.costmap_updates import CostmapUpdates, layers_or_problem
from aeq_ros.core.serving.obstacle_layer import ObservationSource
from aeq_ros.core.serving.tf_buffer import TfBuffer, Transform, TransformError
import numpy as np

SCAN = ObservationSource('scan', clearing=True, marking=True)
LAYERS = Layers(StaticSettings(), [SCAN], InflationSettings(0.3, 3.0), [])
NOT_YET = TransformError('extrapolation', 'Lookup would require extrapolation into the future.')


def configured():
    updates = CostmapUpdates()
    assert updates.configure(CostmapSettings(robot_radius=0.1), LAYERS) == ''
    assert not updates.ready  # no map yet
    updates.set_map(np.zeros((20, 20), dtype=np.int8), GridGeometry(0.1, 0.0, 0.0, 0.0, 20, 20))
    assert updates.ready
    return updates


def box_at(x, y):
    return lambda source, scan: ((0.5, 0.5), np.array([[x, y]]))


def test_configure_says_why_a_costmap_cannot_be_made():
    updates = CostmapUpdates()
    no_static = Layers(None, [SCAN], None, [])
    assert updates.configure(CostmapSettings(), no_static) == \
        'the global costmap needs static_layer'
    assert updates.configure(CostmapSettings(), LAYERS, 'bad plugin') == 'bad plugin'
    assert updates.costmap is None
    values = {'obstacle_layer.observation_sources': 'scan',
              'obstacle_layer.scan.data_type': 'PointCloud2'}
    layers, problem = layers_or_problem(['static_layer', 'obstacle_layer'],
                                        lambda name, default: values.get(name, default))
    assert 'data_type' in problem and layers.static is None and layers.sources == []


def test_a_scan_waits_for_its_transform_and_other_failures_drop_it():
    updates = configured()
    assert updates.update(box_at(1.5, 1.5)) is None  # nothing waited
    updates.take_scan(SCAN, 'first')

    def not_yet(source, scan):
        raise NOT_YET

    assert updates.update(not_yet) == []
    assert list(updates.scans) == ['scan']  # kept for the next update
    failure = TransformError('lookup', 'no frame laser')

    def fails(source, scan):
        raise failure

    assert updates.update(fails) == [(SCAN, failure)]
    assert updates.scans == {}
    updates.take_scan(SCAN, 'second')
    assert updates.update(box_at(1.55, 1.55)) == []
    values, geometry, costs = updates.snapshot()
    assert costs[15, 15] == LETHAL_OBSTACLE
    costs[15, 15] = 0  # a copy: the costmap keeps its own
    assert updates.costmap.costs[15, 15] == LETHAL_OBSTACLE


def test_a_clear_forgets_the_scans_waiting_and_needs_the_robot_for_a_square():
    updates = configured()
    updates.take_scan(SCAN, 'before the clear')
    updates.clear_all()
    assert updates.scans == {}
    updates.take_scan(SCAN, 'scan')
    updates.update(box_at(1.55, 1.55))
    buffer = TfBuffer()
    error = updates.clear_around_robot(buffer, 1.0, False)
    assert isinstance(error, TransformError)
    assert updates.costmap.costs[15, 15] == LETHAL_OBSTACLE  # nothing cleared
    buffer.set_transform('map', 'base_link', 0.0, Transform((1.5, 1.5, 0.0)), static=True)
    assert updates.clear_around_robot(buffer, 1.0, False) is None
    assert updates.costmap.costs[15, 15] != LETHAL_OBSTACLE
