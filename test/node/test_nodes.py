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

"""The node suite over real DDS: gridmap, learner and monitor, built in this test's process."""

import math
import os

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.learning.paths import is_valid_path
from aeq_ros.core.learning.trainer import new_trainer
from aeq_ros.core.maps.grid import Grid
from aeq_ros.core.maps.map_saver import save_map
from aeq_ros.core.maps.mapfile import load_map_yaml
from aeq_ros.core.maps.planning_grid import occupied_cells
from aeq_ros.core.maps.scenes import load_scene
from aeq_ros.messages.episodes import episode_fields
from aeq_ros.messages.geometry import cell_pose, path_cells, quaternion_to_yaw
from aeq_ros.messages.maps import occupancy_values
from conftest import needs_shared_maps, SHARED_MAPS, TEST_DATA
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from feeder import EVERY, LATCHED, RELIABLE
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
from nav_msgs.msg import OccupancyGrid, Path
import numpy as np
import pytest
from std_msgs.msg import Float32


def core_greedy_path(scene, **settings):
    """Return the greedy path the core learns for these settings, without ROS."""
    trainer = new_trainer(load_scene(scene), LearnerConfig(**settings))
    trainer.train()
    return trainer.greedy_path()


def learner_states(client):
    """Return the learner's state messages on diagnostics so far."""
    return [status.message for array in client.received.get('diagnostics', [])
            for status in array.status if status.name == 'learner']


def finished(client):
    """Whether the learner has said that its run finished."""
    return any(state.startswith('finished') for state in learner_states(client))


def plan_cells(client):
    """Return the cells of the latest plan in the latest map (None before both came)."""
    if not client.received.get('plan') or not client.received.get('map'):
        return None
    return path_cells(client.received['plan'][-1], client.received['map'][-1].info)


def grid_of(grid_map, start, goal):
    """Return the core grid of a received map."""
    blocked = occupied_cells(occupancy_values(grid_map), False, 50)
    return Grid(blocked, start, goal)


def test_suite_plans_the_core_greedy_path_and_reports_every_episode(start_node, client):
    watcher = client()
    episodes = watcher.subscribe(DiagnosticStatus, 'aeq/episode', EVERY)
    rates = watcher.subscribe(Float32, 'aeq/success_rate', RELIABLE)
    watcher.subscribe(Path, 'plan', LATCHED)
    maps = watcher.subscribe(OccupancyGrid, 'map', LATCHED)
    watcher.subscribe(DiagnosticArray, 'diagnostics', RELIABLE)
    start_node('monitor')
    watcher.wait_for(lambda: watcher.node.count_publishers('aeq/success_rate') >= 1,
                     what='the monitor')
    # The learner waits for two subscribers of aeq/episode (monitor and this client), so that
    # neither misses an episode.
    learner = start_node('learner', {'seed': 4, 'min_episode_subscribers': 2})
    watcher.wait_for(lambda: watcher.node.count_publishers('aeq/episode') >= 1,
                     what='the learner')
    start_node('gridmap', {'scene': 'scene1'})
    expected = core_greedy_path('scene1', seed=4)
    watcher.wait_for(lambda: finished(watcher) and watcher.received['plan']
                     and plan_cells(watcher) == expected and len(rates) >= 300,
                     what='the final plan and 300 success rates')

    grid = grid_of(maps[-1], (0, 0), (9, 11))
    assert np.array_equal(grid.blocked, load_scene('scene1').blocked)
    assert is_valid_path(plan_cells(watcher), grid)
    plan = watcher.received['plan'][-1]
    assert plan.header.frame_id == 'map' and plan.header.stamp.sec > 0
    for pose, after in zip(plan.poses, plan.poses[1:]):
        heading = math.atan2(after.pose.position.y - pose.pose.position.y,
                             after.pose.position.x - pose.pose.position.x)
        assert quaternion_to_yaw(pose.pose.orientation) == pytest.approx(heading)

    fields = [episode_fields(status) for status in episodes]
    assert [each['episode'] for each in fields] == list(range(300))
    assert len({each['run_id'] for each in fields}) == 1
    assert all(status.name == 'learner' and status.message for status in episodes)
    assert fields[-1]['path_length'] == len(expected) - 1 and fields[-1]['optimal_length'] == 22
    successes = [each['success'] for each in fields]
    windowed = [float(np.mean(successes[max(0, i - 9):i + 1])) for i in range(300)]
    assert [rate.data for rate in rates[:300]] == pytest.approx(windowed, abs=1e-6)
    assert learner.alive()


def test_late_subscriber_gets_map_and_plan(start_node, client):
    watcher = client()
    watcher.subscribe(DiagnosticArray, 'diagnostics', RELIABLE)
    start_node('learner', {'seed': 1})
    start_node('gridmap', {'scene': 'scene2'})
    watcher.wait_for(lambda: finished(watcher), what='the end of training')
    late = client()
    late.subscribe(OccupancyGrid, 'map', LATCHED)
    late.subscribe(Path, 'plan', LATCHED)
    late.wait_for(lambda: late.received['map'] and late.received['plan'],
                  what='the latched map and plan')
    assert plan_cells(late) == core_greedy_path('scene2', seed=1)


def test_rviz_goal_and_pose_estimate_give_new_plans(start_node, client):
    watcher = client()
    watcher.subscribe(DiagnosticArray, 'diagnostics', RELIABLE)
    watcher.subscribe(Path, 'plan', LATCHED)
    maps = watcher.subscribe(OccupancyGrid, 'map', LATCHED)
    episodes = watcher.subscribe(DiagnosticStatus, 'aeq/episode', EVERY)
    start_node('learner', {'seed': 2, 'episodes': 400, 'min_episode_subscribers': 1})
    start_node('gridmap', {'scene': 'scene2'})
    watcher.wait_for(lambda: finished(watcher) and maps and watcher.received['plan'],
                     what='the first plan')
    assert plan_cells(watcher)[-1] == (11, 12)
    new_goal = (4, 12)  # free, on the right edge, row 4 from the top
    publisher = watcher.node.create_publisher(PoseStamped, 'goal_pose', 10)
    watcher.wait_for(lambda: publisher.get_subscription_count() >= 1, what='the learner')
    publisher.publish(cell_pose(new_goal, maps[-1].info, 'map',
                                watcher.node.get_clock().now().to_msg()))

    def run_ids():
        return {episode_fields(status)['run_id'] for status in episodes}

    watcher.wait_for(lambda: (plan_cells(watcher) or [])[-1:] == [new_goal]
                     and len(run_ids()) == 2, what='a new run and a plan to the new goal')
    assert is_valid_path(plan_cells(watcher), grid_of(maps[-1], (0, 0), new_goal))

    new_start = (11, 0)  # RViz's 2D Pose Estimate: the bottom-left corner
    estimate = watcher.node.create_publisher(PoseWithCovarianceStamped, 'initialpose', 10)
    watcher.wait_for(lambda: estimate.get_subscription_count() >= 1, what='the learner')
    pose = PoseWithCovarianceStamped()
    pose.header.frame_id = 'map'
    pose.pose.pose = cell_pose(new_start, maps[-1].info, 'map',
                               watcher.node.get_clock().now().to_msg()).pose
    estimate.publish(pose)
    watcher.wait_for(lambda: (plan_cells(watcher) or [None])[0] == new_start
                     and len(run_ids()) == 3, what='a plan from the new start')
    assert is_valid_path(plan_cells(watcher), grid_of(maps[-1], new_start, new_goal))


def test_two_namespaced_suites_do_not_see_each_other(start_node, client):
    for namespace, scene in (('/r1', 'scene1'), ('/r2', 'scene2')):
        start_node('learner', {'seed': 3}, namespace=namespace)
        start_node('gridmap', {'scene': scene}, namespace=namespace)
    clients = {}
    for namespace in ('/r1', '/r2'):
        clients[namespace] = client(namespace)
        clients[namespace].subscribe(OccupancyGrid, 'map', LATCHED)
        clients[namespace].subscribe(Path, 'plan', LATCHED)
        clients[namespace].subscribe(DiagnosticArray, 'diagnostics', RELIABLE)
    for namespace, scene in (('/r1', 'scene1'), ('/r2', 'scene2')):
        each = clients[namespace]
        expected = core_greedy_path(scene, seed=3)
        each.wait_for(lambda: finished(each) and each.received['plan']
                      and plan_cells(each) == expected, what=f'the plan in {namespace}')
        assert (each.received['map'][-1].info.width, len(each.received['map'])) == \
            (load_scene(scene).cols, 1)
    topics = {name for name, _ in clients['/r1'].node.get_topic_names_and_types()}
    assert {'/r1/plan', '/r2/plan', '/r1/map', '/r2/map'} <= topics
    assert '/plan' not in topics and '/map' not in topics


def check_gridmap_publishes_as_map_server(start_node, client, yaml_path, start, goal):
    watcher = client()
    maps = watcher.subscribe(OccupancyGrid, 'map', LATCHED)
    starts = watcher.subscribe(PoseStamped, 'aeq/start', LATCHED)
    goals = watcher.subscribe(PoseStamped, 'aeq/goal', LATCHED)
    start_node('gridmap', {'map_yaml': yaml_path, 'start': start, 'goal': goal})
    watcher.wait_for(lambda: maps and starts and goals, what='map, start and goal')
    data = load_map_yaml(yaml_path)
    grid_map = maps[-1]
    assert (grid_map.info.width, grid_map.info.height) == (data.width, data.height)
    assert grid_map.info.resolution == pytest.approx(data.resolution)
    assert (grid_map.info.origin.position.x, grid_map.info.origin.position.y) == \
        pytest.approx(data.origin[:2])
    assert np.array_equal(np.asarray(grid_map.data, dtype=np.int8), data.values.ravel())
    assert set(np.unique(grid_map.data)) <= {-1, 0, 100}
    assert (starts[-1].pose.position.x, starts[-1].pose.position.y) == pytest.approx(start)
    assert (goals[-1].pose.position.x, goals[-1].pose.position.y) == pytest.approx(goal)
    assert grid_map.header.frame_id == 'map'
    return grid_map


def test_gridmap_publishes_a_map_file_as_map_server_would(start_node, client, tmp_path):
    # A map the project writes itself (save_map), 4 x 3 cells of 0.5 m from (-1, 2): the first
    # row of data is the bottom row, so its last cell (3, 0) is the occupied one.
    values = np.array([[0, 0, 0, 100], [0, -1, 0, 0], [0, 0, 100, 0]], dtype=np.int8)
    yaml_path = str(tmp_path / 'made.yaml')
    save_map(values, 0.5, (-1.0, 2.0, 0.0), yaml_path)
    grid_map = check_gridmap_publishes_as_map_server(
        start_node, client, yaml_path, [-0.75, 2.25], [0.75, 3.25])
    assert list(grid_map.data) == [0, 0, 0, 100, 0, -1, 0, 0, 0, 0, 100, 0]


def test_gridmap_publishes_a_hand_written_pgm_as_map_server_would(start_node, client):
    # test/data/ward.yaml: 7 x 5 cells of 0.5 m from (-1, -0.5).
    check_gridmap_publishes_as_map_server(
        start_node, client, os.path.join(TEST_DATA, 'ward.yaml'), [-0.75, -0.25], [1.75, 1.75])


@needs_shared_maps
@pytest.mark.parametrize('name, start, goal', [
    ('tb3_sandbox', [-2.0, -0.5], [1.5, 0.5]),
    ('depot', [2.0, 2.0], [5.0, 3.0]),
])
def test_gridmap_publishes_map_server_maps_as_map_server_would(
        start_node, client, name, start, goal):
    check_gridmap_publishes_as_map_server(
        start_node, client, os.path.join(SHARED_MAPS, f'{name}.yaml'), start, goal)


def test_gridmap_reports_a_missing_map_image_and_keeps_running(start_node, client):
    gridmap = start_node('gridmap', {'map_yaml': os.path.join(TEST_DATA, 'missing_image.yaml')})
    watcher = client()
    watcher.wait_for(lambda: 'cannot publish a map' in gridmap.output() or not gridmap.alive(),
                     what='the error line')
    output = gridmap.output()
    assert 'absent.pgm' in output and 'missing' in output
    assert 'Traceback' not in output
    assert gridmap.alive()
