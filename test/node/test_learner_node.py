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


"""The learner node on map files: the robot's size, the real-maps preset, geometry changes."""

import os

from aeq_ros.core.maps.grid import Grid
from aeq_ros.core.maps.map_saver import save_map
from aeq_ros.core.maps.mapfile import load_map_yaml
from aeq_ros.core.maps.planning_grid import build_planning_grid, clearance
from aeq_ros.core.maps.search import shortest_path_length
from aeq_ros.core.params_file import node_parameters_of
from aeq_ros.messages.geometry import path_cells
from aeq_ros.messages.maps import values_to_occupancy
from conftest import needs_shared_maps, REPO, SHARED_MAPS
from diagnostic_msgs.msg import DiagnosticArray
from feeder import LATCHED, node_pose, RELIABLE
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid, Path
import numpy as np
import pytest

PRESET = os.path.join(REPO, 'msg_configs', 'learner_real_maps.yaml')


def preset(**changes):
    """
    Return the learner_real_maps.yaml parameters, with changes.

    4-connected and without costs unless the changes say otherwise: these tests check the
    planning grid against the shortest 4-connected path (the costs: test_costs.py).
    """
    values = node_parameters_of(PRESET, 'learner')
    values.update({'connectivity': 4, 'inflation_radius': 0.0}, **changes)
    return values


def office(path):
    """Write a 0.05 m map of two rooms joined by a door and return (YAML path, values)."""
    values = np.zeros((120, 200), dtype=np.int8)  # 6 m x 10 m, row 0 at the bottom
    values[[0, -1], :] = 100
    values[:, [0, -1]] = 100
    values[:, 100] = 100  # the wall between the rooms
    values[90:102, 100] = 0  # a door of 0.6 m near the top
    values[30:60, 40:50] = -1  # an unknown patch, which counts as occupied
    yaml_path = str(path / 'office.yaml')
    save_map(values, 0.05, [-1.0, -2.0, 0.0], yaml_path)
    return yaml_path, values


def states(client):
    """Return the learner's state messages so far."""
    return [status.message for array in client.received.get('diagnostics', [])
            for status in array.status if status.name == 'learner']


def occupied_xy(values, resolution, origin):
    """Map-frame centres of the cells that are occupied or unknown."""
    rows, cols = np.nonzero((values >= 50) | (values < 0))
    return np.column_stack([origin[0] + (cols + 0.5) * resolution,
                            origin[1] + (rows + 0.5) * resolution])


def check_plan(plan, values, resolution, origin, radius, planning_resolution, start, goal):
    """Assert that a plan is a shortest path on the planning grid, clear of obstacles."""
    grid = build_planning_grid(values, resolution, origin, radius, planning_resolution)
    cells = path_cells(plan, grid.geometry)
    start_cell, goal_cell = grid.geometry.cell_of(*start), grid.geometry.cell_of(*goal)
    assert cells[0] == start_cell and cells[-1] == goal_cell
    assert all(abs(a[0] - b[0]) + abs(a[1] - b[1]) == 1 for a, b in zip(cells, cells[1:]))
    assert not any(grid.blocked[cell] for cell in cells)
    optimum = shortest_path_length(Grid(grid.blocked, start_cell, goal_cell))
    assert len(cells) - 1 == optimum
    assert clearance(grid, cells, occupied_xy(values, resolution, origin)) >= radius - 1e-9
    first = plan.poses[0].pose.position
    assert (first.x, first.y) == pytest.approx(grid.geometry.centre_of(start_cell))


def test_the_preset_plans_a_shortest_clear_path_on_a_map_file(start_node, client, tmp_path):
    yaml_path, values = office(tmp_path)
    watcher = client()
    plans = watcher.subscribe(Path, 'plan', LATCHED)
    watcher.subscribe(DiagnosticArray, 'diagnostics', RELIABLE)
    learner = start_node('learner', preset(robot_radius=0.15, planning_resolution=0.1,
                                           seed=3))
    start, goal = (0.03, -0.97), (8.03, 2.47)  # off cell borders, where float32 would decide
    start_node('gridmap', {'map_yaml': yaml_path, 'start': list(start), 'goal': list(goal)})
    watcher.wait_for(lambda: any(state.startswith('finished') for state in states(watcher)),
                     timeout=60, what='the end of training')
    check_plan(plans[-1], values, 0.05, (-1.0, -2.0), 0.15, 0.1, start, goal)
    log = learner.output()
    assert 'derived from the 100 x 60 planning grid' in log
    assert 'path certain and converged' in log
    assert 'obstacles inflated by 0.15 m' in log


def test_a_start_inside_the_inflated_zone_is_refused(start_node, client, tmp_path):
    yaml_path, _ = office(tmp_path)
    watcher = client()
    watcher.subscribe(DiagnosticArray, 'diagnostics', RELIABLE)
    start_node('learner', preset(robot_radius=0.15))
    # 0.1 m from the middle wall's centre (x = 4.025): free on the map, not for the robot.
    start_node('gridmap', {'map_yaml': yaml_path, 'start': [3.93, 0.0], 'goal': [8.0, 2.5]})
    watcher.wait_for(lambda: any('START_OCCUPIED' in state for state in states(watcher)),
                     what='START_OCCUPIED')


def test_the_same_cells_at_another_origin_give_a_plan_at_the_new_place(start_node, client):
    watcher = client()
    plans = watcher.subscribe(Path, 'plan', LATCHED)
    watcher.subscribe(DiagnosticArray, 'diagnostics', RELIABLE)
    publisher = watcher.node.create_publisher(OccupancyGrid, 'map', LATCHED)
    start_pub = watcher.node.create_publisher(PoseStamped, 'aeq/start', LATCHED)
    goal_pub = watcher.node.create_publisher(PoseStamped, 'aeq/goal', LATCHED)
    start_node('learner', preset(seed=1))
    values = np.zeros((10, 12), dtype=np.int8)
    values[2:9, 5] = 100

    def send(origin_x, frame='map'):
        stamp = watcher.node.get_clock().now().to_msg()
        publisher.publish(values_to_occupancy(values, 1.0, [origin_x, 0.0, 0.0],
                                              frame, stamp))
        for pub, (x, y) in ((start_pub, (0.5, 5.5)), (goal_pub, (11.5, 5.5))):
            pose = PoseStamped()
            pose.header.frame_id, pose.header.stamp = 'map', stamp
            pose.pose.position.x, pose.pose.position.y = origin_x + x, y
            pose.pose.orientation.w = 1.0
            pub.publish(pose)

    watcher.wait_for(lambda: publisher.get_subscription_count() >= 1, what='the learner')
    send(0.0)
    watcher.wait_for(lambda: plans and plans[-1].poses, what='the first plan')
    assert plans[-1].poses[0].pose.position.x == pytest.approx(0.5)
    send(100.0)  # the same cells, 100 m further east
    watcher.wait_for(lambda: plans[-1].poses
                     and plans[-1].poses[0].pose.position.x == pytest.approx(100.5),
                     what='a plan at the new origin')
    assert plans[-1].poses[-1].pose.position.x == pytest.approx(111.5)


@needs_shared_maps
def test_the_preset_plans_on_nav2s_tb3_sandbox(start_node, client):
    yaml_path = os.path.join(SHARED_MAPS, 'tb3_sandbox.yaml')
    data = load_map_yaml(yaml_path)
    watcher = client()
    plans = watcher.subscribe(Path, 'plan', LATCHED)
    watcher.subscribe(DiagnosticArray, 'diagnostics', RELIABLE)
    start_node('learner', preset(robot_radius=0.15, seed=2))
    start, goal = (-1.49, -0.49), (1.81, 0.51)  # off cell borders
    start_node('gridmap', {'map_yaml': yaml_path, 'start': list(start), 'goal': list(goal)})
    watcher.wait_for(lambda: any(state.startswith('finished') for state in states(watcher)),
                     timeout=60, what='the end of training')
    check_plan(plans[-1], np.asarray(data.values), data.resolution, data.origin[:2], 0.15, 0.0,
               start, goal)


def test_long_training_says_how_it_goes_and_stops_at_its_time_budget(start_node, client):
    watcher = client()
    plans = watcher.subscribe(Path, 'plan', LATCHED)
    watcher.subscribe(DiagnosticArray, 'diagnostics', RELIABLE)
    learner = start_node('learner', preset(max_training_s=1.5, progress_period_s=0.2, seed=1,
                                           algorithm='prioritized_sweeping', planning_steps=0,
                                           collision_ends_episode=True))
    # A 101 x 101 maze takes prioritized sweeping about ten seconds: far beyond the budget.
    start_node('gridmap', {'scene': 'maze:101x101:3', 'resolution': 0.05})
    watcher.wait_for(lambda: any(state.startswith('finished') for state in states(watcher)),
                     timeout=60, what='the end of training')
    log = learner.output()
    progress = [line for line in log.splitlines() if 'best path so far' in line]
    assert len(progress) >= 3, log[-2000:]
    assert 'of the time budget left' in progress[-1] and 'success rate' in progress[-1]
    assert 'time budget of 1.5 s spent' in log
    finished = [state for state in states(watcher) if state.startswith('finished')][-1]
    if finished.startswith('finished without a plan'):  # nav2's name for it, and no plan
        assert 'TIMEOUT' in finished and not plans[-1].poses
    else:  # a path found in time is the plan
        assert plans[-1].poses


def test_a_start_in_another_frame_is_refused_though_it_came_before_the_map(start_node, client):
    watcher = client()
    plans = watcher.subscribe(Path, 'plan', LATCHED)
    watcher.subscribe(DiagnosticArray, 'diagnostics', RELIABLE)
    map_pub = watcher.node.create_publisher(OccupancyGrid, 'map', LATCHED)
    start_pub = watcher.node.create_publisher(PoseStamped, 'aeq/start', LATCHED)
    goal_pub = watcher.node.create_publisher(PoseStamped, 'aeq/goal', LATCHED)
    learner = start_node('learner', preset(seed=1))
    watcher.wait_for(lambda: map_pub.get_subscription_count() >= 1, what='the learner')

    start_pub.publish(node_pose(0.5, 0.5, 'odom'))  # before any map: nothing to compare yet
    goal_pub.publish(node_pose(9.5, 0.5, 'map'))
    watcher.wait_for(lambda: states(watcher) and states(watcher)[-1] == 'waiting for map',
                     what='the learner to hold a start and a goal')
    values = np.zeros((4, 10), dtype=np.int8)
    map_pub.publish(values_to_occupancy(
        values, 1.0, [0.0, 0.0, 0.0], 'map', watcher.node.get_clock().now().to_msg()))
    watcher.wait_for(lambda: any('TF_ERROR' in state for state in states(watcher)),
                     what='TF_ERROR')
    assert not plans and "frame 'odom'" in learner.output()
    start_pub.publish(node_pose(0.5, 0.5, 'map'))
    watcher.wait_for(lambda: plans and len(plans[-1].poses) == 10, what='the plan')
    # The same cells in another frame: a new run, and its plan in that frame.
    map_pub.publish(values_to_occupancy(
        values, 1.0, [0.0, 0.0, 0.0], 'world', watcher.node.get_clock().now().to_msg()))
    for pub, x in ((start_pub, 0.5), (goal_pub, 9.5)):
        pub.publish(node_pose(x, 0.5, 'world'))
    watcher.wait_for(lambda: plans[-1].header.frame_id == 'world', what='a plan in world')
