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

"""gridmap's map_server services, the node built in-process: ~/map (GetMap), ~/load_map."""

import os
import time

from aeq_ros.core.maps.map_saver import save_map
from aeq_ros.core.maps.scenes import load_scene
from aeq_ros.nodes.gridmap import GridMap
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid
from nav_msgs.srv import GetMap, LoadMap
import numpy as np
import pytest
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

# Room for every map: the latched one (even when discovery ends after it), and each one later.
EVERY = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                   durability=DurabilityPolicy.TRANSIENT_LOCAL)
# A 12 x 8 room of 0.5 m cells, walled, with a pillar; OccupancyGrid order (row 0 at the bottom).
ROOM = np.zeros((8, 12), dtype=np.int8)
ROOM[[0, -1], :] = ROOM[:, [0, -1]] = 100
ROOM[3:5, 5:7] = 100
ROOM[6, 10] = -1


def call(watcher, service, request, timeout=30.0):
    """Call a service of the gridmap node; return the response and the seconds it took."""
    client = watcher.node.create_client(*service)
    watcher.wait_for(client.service_is_ready, what=f'the {service[1]} service')
    started = time.monotonic()
    future = client.call_async(request)
    watcher.wait_for(future.done, timeout, what=f'the {service[1]} answer')
    return future.result(), time.monotonic() - started


GET_MAP = (GetMap, '/gridmap/map')
LOAD_MAP = (LoadMap, '/gridmap/load_map')


def room_yaml(tmp_path, name='room.yaml'):
    """Write the room as a map_server map; return its YAML path."""
    path = str(tmp_path / name)
    save_map(ROOM, 0.5, [-1.0, 2.0, 0.0], path)
    return path


def start_gridmap(graph, watcher, **parameters):
    """Build gridmap on scene1 (start and goal in metres) and wait for its first map."""
    maps = watcher.subscribe(OccupancyGrid, 'map', EVERY)
    # By default the metres of scene1's S and G.
    node = graph.add(GridMap, dict({'scene': 'scene1', 'start': [0.5, 11.5],
                                    'goal': [11.5, 2.5]}, **parameters))
    watcher.wait_for(lambda: maps, what='the first map')
    return node, maps


def test_get_map_answers_the_published_map(graph):
    watcher = graph.client()
    _, maps = start_gridmap(graph, watcher)
    response, _ = call(watcher, GET_MAP, GetMap.Request())
    assert response.map == maps[-1]
    blocked = load_scene('scene1').blocked
    assert (response.map.info.height, response.map.info.width) == blocked.shape
    values = np.asarray(response.map.data).reshape(blocked.shape)
    assert np.array_equal(np.flipud(values) == 100, blocked)


def test_load_map_publishes_the_file_and_keeps_the_start_and_goal(graph, tmp_path):
    watcher = graph.client()
    starts = watcher.subscribe(PoseStamped, 'aeq/start', EVERY)
    goals = watcher.subscribe(PoseStamped, 'aeq/goal', EVERY)
    # Metres that are free on scene1 and on the room (origin (-1, 2), 0.5 m cells).
    _, maps = start_gridmap(graph, watcher, start=[0.5, 3.2], goal=[2.6, 5.1],
                            map_folder=str(tmp_path))
    watcher.wait_for(lambda: starts and goals, what='the first start and goal')
    path = room_yaml(tmp_path)
    response, seconds = call(watcher, LOAD_MAP, LoadMap.Request(map_url=path))
    assert response.result == LoadMap.Response.RESULT_SUCCESS
    watcher.wait_for(lambda: len(maps) == 2 and len(starts) == 2 and len(goals) == 2,
                     what='the new map, start and goal')
    assert response.map == maps[-1]
    assert np.array_equal(np.asarray(maps[-1].data, dtype=np.int8), ROOM.ravel())
    info = maps[-1].info
    assert (info.width, info.height, info.resolution) == (12, 8, 0.5)
    assert (info.origin.position.x, info.origin.position.y) == (-1.0, 2.0)
    assert (starts[-1].pose.position.x, starts[-1].pose.position.y) == pytest.approx((0.5, 3.2))
    assert (goals[-1].pose.position.x, goals[-1].pose.position.y) == pytest.approx((2.6, 5.1))
    assert call(watcher, GET_MAP, GetMap.Request())[0].map == maps[-1]
    # The map source is now the file: map_yaml says so, and a later change republishes the room.
    parameters = AsyncParameterClient(watcher.node, 'gridmap')
    future = parameters.get_parameters(['map_yaml'])
    watcher.wait_for(future.done, what='map_yaml')
    assert future.result().values[0].string_value == path
    future = parameters.set_parameters([Parameter('goal', value=[3.1, 5.1])])
    watcher.wait_for(lambda: len(maps) == 3, what='the map republished after a new goal')
    assert np.array_equal(np.asarray(maps[-1].data, dtype=np.int8), ROOM.ravel())
    assert 'which the learner refuses' not in graph.output()
    print(f'LoadMap of a 12 x 8 map: {seconds * 1000:.1f} ms')


def test_load_map_says_when_the_kept_start_is_not_free(graph, tmp_path):
    watcher = graph.client()
    # The room spans x -1..5 and y 2..6: scene1's S is off it, and (0.8, 3.8) is on its pillar.
    _, maps = start_gridmap(graph, watcher, goal=[1.8, 3.8], map_folder=str(tmp_path))
    response, _ = call(watcher, LOAD_MAP, LoadMap.Request(map_url=room_yaml(tmp_path)))
    assert response.result == LoadMap.Response.RESULT_SUCCESS
    watcher.wait_for(lambda: 'START_OUTSIDE_MAP: the start (0.50, 11.50) is not on the'
                     in graph.output(), what='the warning about the start')
    assert 'GOAL_OCCUPIED: the goal (1.80, 3.80) is on an occupied cell (value 100)' in \
        graph.output()


def broken_map(tmp_path, what):
    """Write a map that fails to load in the way ``what`` says; return its URL."""
    if what == 'empty name':
        return ''
    if what == 'no file':
        return str(tmp_path / 'nowhere.yaml')
    path = tmp_path / 'broken.yaml'
    room_yaml(tmp_path)
    text = (tmp_path / 'room.yaml').read_text()
    path.write_text({'not a mapping': 'plain words',
                     'no resolution': 'image: room.pgm\norigin: [0, 0, 0]\n',
                     'no image': text.replace('room.pgm', 'gone.pgm'),
                     'bad image': text.replace('room.pgm', 'bad.pgm')}[what])
    (tmp_path / 'bad.pgm').write_bytes(b'P5 garbage')
    return str(path)


@pytest.mark.parametrize('what, result', [
    ('empty name', LoadMap.Response.RESULT_MAP_DOES_NOT_EXIST),
    ('no file', LoadMap.Response.RESULT_MAP_DOES_NOT_EXIST),
    ('not a mapping', LoadMap.Response.RESULT_INVALID_MAP_METADATA),
    ('no resolution', LoadMap.Response.RESULT_INVALID_MAP_METADATA),
    ('no image', LoadMap.Response.RESULT_INVALID_MAP_DATA),
    ('bad image', LoadMap.Response.RESULT_INVALID_MAP_DATA),
])
def test_a_failed_load_keeps_the_old_map(graph, tmp_path, what, result):
    url = broken_map(tmp_path, what)
    watcher = graph.client()
    _, maps = start_gridmap(graph, watcher, map_folder=str(tmp_path))
    response, _ = call(watcher, LOAD_MAP, LoadMap.Request(map_url=url))
    assert response.result == result
    assert response.map.info.width == 0  # no map in a failed answer, as map_server
    watcher.wait_for(lambda: 'LoadMap: keeping the old map' in graph.output(),
                     what='the reason in the log')
    assert call(watcher, GET_MAP, GetMap.Request())[0].map == maps[0]
    assert len(maps) == 1
    assert 'Traceback' not in graph.output()


def test_refusals_and_logs_never_show_the_named_file(graph, tmp_path):
    secret = tmp_path / 'app.env'
    secret.write_text('DB_PASSWORD=hunter2\nAPI_KEY=sesame\n')
    watcher = graph.client()
    start_gridmap(graph, watcher, map_folder=str(tmp_path))
    parameters = AsyncParameterClient(watcher.node, 'gridmap')
    watcher.wait_for(parameters.services_are_ready, what='the parameter services')
    future = parameters.set_parameters([Parameter('map_yaml', value=str(secret))])
    watcher.wait_for(future.done, what='the set_parameters answer')
    refusal = future.result().results[0]
    assert not refusal.successful and str(secret) in refusal.reason
    response, _ = call(watcher, LOAD_MAP, LoadMap.Request(map_url=str(secret)))
    assert response.result == LoadMap.Response.RESULT_INVALID_MAP_METADATA
    watcher.wait_for(lambda: 'LoadMap: keeping the old map' in graph.output(),
                     what='the reason in the log')
    for words in ('hunter2', 'sesame', 'DB_PASSWORD'):
        assert words not in refusal.reason and words not in graph.output()


def set_parameter(watcher, name, value):
    """Set a gridmap parameter as a peer would; return its SetParametersResult."""
    parameters = AsyncParameterClient(watcher.node, 'gridmap')
    watcher.wait_for(parameters.services_are_ready, what='the parameter services')
    future = parameters.set_parameters([Parameter(name, value=value)])
    watcher.wait_for(future.done, what='the set_parameters answer')
    return future.result().results[0]


def test_a_map_named_at_run_time_outside_the_start_up_maps_folder_is_refused(graph, tmp_path):
    (tmp_path / 'maps').mkdir()
    (tmp_path / 'elsewhere').mkdir()
    started = room_yaml(tmp_path / 'maps')
    other = room_yaml(tmp_path / 'maps', 'other.yaml')
    outside = room_yaml(tmp_path / 'elsewhere')  # a valid map: only where it is is wrong
    os.symlink(outside, tmp_path / 'maps' / 'link.yaml')
    scene = tmp_path / 'elsewhere' / 'scene.txt'
    scene.write_text('S..\n...\n..G\n')
    watcher = graph.client()
    _, maps = start_gridmap(graph, watcher, map_yaml=started, start=[0.5, 3.2],
                            goal=[2.6, 5.1])
    for url in (outside, str(tmp_path / 'maps' / 'link.yaml'),
                str(tmp_path / 'maps' / '..' / 'elsewhere' / 'room.yaml')):
        response, _ = call(watcher, LOAD_MAP, LoadMap.Request(map_url=url))
        assert response.result == LoadMap.Response.RESULT_MAP_DOES_NOT_EXIST, url
        assert response.map.info.width == 0
        watcher.wait_for(lambda: f'{url!r} is outside' in graph.output(), what='the reason')
    for name, value in (('map_yaml', outside), ('scene', str(scene))):
        refusal = set_parameter(watcher, name, value)
        assert not refusal.successful and f'{name} {value!r} is outside' in refusal.reason
        assert 'the folder this node was started with' in refusal.reason
    assert len(maps) == 1 and call(watcher, GET_MAP, GetMap.Request())[0].map == maps[0]
    # Inside the folder, a built-in scene and a generator spec: loaded as before.
    response, _ = call(watcher, LOAD_MAP, LoadMap.Request(map_url=other))
    assert response.result == LoadMap.Response.RESULT_SUCCESS
    assert set_parameter(watcher, 'map_yaml', '').successful  # scene1 again
    assert set_parameter(watcher, 'scene', 'maze:11x11:3').successful
    watcher.wait_for(lambda: len(maps) == 4, what='the map in the folder, scene1, the maze')


def test_the_maps_folder_is_set_at_start_up_only(graph, tmp_path):
    watcher = graph.client()
    start_gridmap(graph, watcher, map_folder=str(tmp_path))  # scene1, a built-in scene
    response, _ = call(watcher, LOAD_MAP, LoadMap.Request(map_url=room_yaml(tmp_path)))
    assert response.result == LoadMap.Response.RESULT_SUCCESS
    refusal = set_parameter(watcher, 'map_folder', '/')
    assert not refusal.successful and 'read-only' in refusal.reason, refusal.reason
