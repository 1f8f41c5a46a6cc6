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


"""aeq/value and aeq/policy from a real learner over DDS, built in-process."""

from aeq_ros.core.maps.scenes import load_scene
from aeq_ros.messages.geometry import cell_to_xy, path_cells
from diagnostic_msgs.msg import DiagnosticArray
from feeder import LATCHED, RELIABLE
from nav_msgs.msg import OccupancyGrid, Path
import numpy as np
from visualization_msgs.msg import Marker, MarkerArray


def finished(watcher):
    """Whether the learner said its run finished."""
    return any(status.message.startswith('finished')
               for array in watcher.received.get('diagnostics', []) for status in array.status
               if status.name == 'learner')


def test_value_and_policy_show_what_the_learner_learned(start_node, client):
    watcher = client()
    watcher.subscribe(DiagnosticArray, 'diagnostics', RELIABLE)
    values = watcher.subscribe(OccupancyGrid, 'aeq/value', LATCHED)
    policies = watcher.subscribe(MarkerArray, 'aeq/policy', LATCHED)
    plans = watcher.subscribe(Path, 'plan', LATCHED)
    maps = watcher.subscribe(OccupancyGrid, 'map', LATCHED)
    start_node('learner', {'seed': 4})
    start_node('gridmap', {'scene': 'scene1', 'origin': [2.0, -1.0, 0.0]})
    watcher.wait_for(lambda: finished(watcher) and values and policies and plans and maps,
                     what='the end of training and both views')
    scene = load_scene('scene1')
    value = values[-1]
    # The views go out after the final plan, never before it (they cost more on a large map).
    assert (value.header.stamp.sec, value.header.stamp.nanosec) >= \
        (plans[-1].header.stamp.sec, plans[-1].header.stamp.nanosec)
    assert value.header.frame_id == 'map'
    assert (value.info.width, value.info.height) == (scene.cols, scene.rows)
    assert value.info.origin.position.x == 2.0 and value.info.origin.position.y == -1.0
    grid = np.flipud(np.asarray(value.data, dtype=np.int8).reshape(scene.rows, scene.cols))
    assert (grid[scene.blocked] == -1).all() and grid[scene.goal] == -1
    assert grid.min() == -1 and grid.max() == 100
    path = path_cells(plans[-1], maps[-1].info)
    assert all(grid[cell] >= 0 for cell in path[:-1])
    marker = policies[-1].markers[0]
    assert (marker.type, marker.action) == (Marker.LINE_LIST, Marker.ADD)
    assert marker.header.frame_id == 'map'
    learned = int((grid >= 0).sum())
    assert len(marker.points) == 6 * learned  # three segments an arrow
    # The arrow of the start cell points to the plan's second cell.
    start_x, start_y = cell_to_xy(path[0], maps[-1].info)
    second_x, second_y = cell_to_xy(path[1], maps[-1].info)
    shafts = [(marker.points[i], marker.points[i + 1]) for i in range(0, len(marker.points), 6)]
    shaft = next(pair for pair in shafts if abs(pair[0].x - start_x) < 1e-9
                 and abs(pair[0].y - start_y) < 1e-9)
    direction = np.array([shaft[1].x - shaft[0].x, shaft[1].y - shaft[0].y])
    expected = np.array([second_x - start_x, second_y - start_y])
    cross = direction[0] * expected[1] - direction[1] * expected[0]
    assert np.dot(direction, expected) > 0 and abs(cross) < 1e-9


def test_views_wait_for_a_subscriber_and_reach_one_that_comes_late(start_node, client):
    watcher = client()
    watcher.subscribe(DiagnosticArray, 'diagnostics', RELIABLE)
    start_node('learner', {'seed': 2})
    start_node('gridmap', {'scene': 'scene2'})
    watcher.wait_for(lambda: finished(watcher), what='the end of training')
    # Nobody read the views while the run trained and ended: they are made now, for this one.
    values = watcher.subscribe(OccupancyGrid, 'aeq/value', LATCHED)
    policies = watcher.subscribe(MarkerArray, 'aeq/policy', LATCHED)
    watcher.wait_for(lambda: values and policies, what='both views for a late subscriber')
    scene = load_scene('scene2')
    assert (values[-1].info.width, values[-1].info.height) == (scene.cols, scene.rows)
