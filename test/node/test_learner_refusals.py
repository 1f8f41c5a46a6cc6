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

"""
The learner's refusals, the node built in-process; after each, it keeps running.

Bad maps, start and goal errors with nav2's names, parameters refused at start-up and at run
time, unusable goal poses.
"""

import os

from aeq_ros.core.maps.grid import Grid
from aeq_ros.core.maps.scenes import load_scene
from aeq_ros.nodes.learner import Learner
from aeq_ros.parameters import SettingsError
from diagnostic_msgs.msg import DiagnosticStatus
from feeder import core_run, Feeder, finished_runs, map_msg, node_pose, SCENE1, states
from geometry_msgs.msg import PoseStamped
import numpy as np
import pytest
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient


def bad_maps(client):
    """Yield (what, message) for each kind of bad map."""
    good = map_msg(SCENE1, client)

    def changed(change):
        msg = map_msg(SCENE1, client)
        change(msg)
        return msg

    yield 'width and height', changed(
        lambda m: (setattr(m.info, 'width', 0), setattr(m, 'data', [])))
    yield 'data values', changed(lambda m: setattr(m, 'data', list(good.data[:-1])))
    yield 'resolution', changed(lambda m: setattr(m.info, 'resolution', float('nan')))
    yield 'resolution', changed(lambda m: setattr(m.info, 'resolution', -0.5))
    yield 'origin', changed(lambda m: setattr(m.info.origin.position, 'x', float('inf')))
    yield 'unit quaternion', changed(lambda m: setattr(m.info.origin.orientation, 'w', 2.0))
    yield 'frame_id', changed(lambda m: setattr(m.header, 'frame_id', ''))
    yield 'max_cells', changed(lambda m: (setattr(m.info, 'width', 1000),
                                          setattr(m.info, 'height', 3),
                                          setattr(m, 'data', [0] * 3000)))
    yield 'no side may exceed', changed(lambda m: (setattr(m.info, 'width', 2 ** 15 + 1),
                                                   setattr(m.info, 'height', 1),
                                                   setattr(m, 'data', [0] * (2 ** 15 + 1))))


def test_bad_maps_are_refused_and_the_next_good_one_is_used(start_node, client):
    learner = start_node('learner', {'seed': 1, 'max_cells': 2000})
    feeder = Feeder(client())
    feeder.connect()
    feeder.send(SCENE1)
    feeder.wait_state('finished', 'the first plan')
    first_plan = feeder.plan()
    for words, msg in bad_maps(feeder.client):
        feeder.map_pub.publish(msg)
        # The state repeats every second, so the last refusal may come again: wait for this one.
        state = feeder.wait_state(words, f'the refusal of a map with bad {words}')
        assert state.startswith('map refused')
        assert states(feeder.client)[-1].level == DiagnosticStatus.ERROR
        assert learner.alive()
        feeder.client.received['diagnostics'].clear()
        assert feeder.plan() == first_plan  # the last good plan stays
    scene2 = load_scene('scene2')
    feeder.send(scene2)
    feeder.wait_state('finished', 'a plan on the good map')
    feeder.client.wait_for(lambda: (feeder.plan(scene2) or [])[-1:] == [scene2.goal],
                           what='the plan on scene2')
    assert learner.alive() and 'Traceback' not in learner.output()


@pytest.mark.parametrize('start, goal, code', [
    ((-5, 0), None, 'START_OUTSIDE_MAP'),
    (None, (3, 40), 'GOAL_OUTSIDE_MAP'),
    ((0, 6), None, 'START_OCCUPIED'),
    (None, (2, 2), 'GOAL_OCCUPIED'),
])
def test_start_and_goal_errors_have_nav2_names(start_node, client, start, goal, code):
    learner = start_node('learner')
    feeder = Feeder(client())
    feeder.connect()
    feeder.send(SCENE1, start, goal)
    feeder.wait_state(code)
    assert states(feeder.client)[-1].level == DiagnosticStatus.ERROR
    assert feeder.episodes == []  # no budget spent
    learner_log = learner.output()
    assert code in learner_log and learner.alive()


def test_unreachable_goal_and_start_on_goal(start_node, client):
    start_node('learner')
    feeder = Feeder(client())
    feeder.connect()
    blocked = np.zeros((3, 5), dtype=bool)
    blocked[:, 2] = True  # a wall from top to bottom between start and goal
    walled = Grid(blocked, (0, 0), (1, 4))
    feeder.send(walled)
    feeder.wait_state('NO_VALID_PATH')
    assert feeder.episodes == []
    feeder.send(SCENE1, goal=(0, 0))
    feeder.wait_state('finished')
    feeder.client.wait_for(lambda: feeder.plan() == [(0, 0)],
                           what='a one-pose plan')


def test_parameters_are_checked_at_run_time(start_node, client):
    start_node('learner', {'seed': 1, 'min_episode_subscribers': 1})
    feeder = Feeder(client())
    watcher = feeder.client
    parameters = AsyncParameterClient(watcher.node, 'learner')
    watcher.wait_for(parameters.services_are_ready, what='the parameter services')
    feeder.connect()
    feeder.send(SCENE1)
    feeder.wait_state('finished', 'the first run')

    def set_values(**values):
        future = parameters.set_parameters([Parameter(name, value=value)
                                            for name, value in values.items()])
        watcher.wait_for(future.done, what='the set_parameters answer')
        return future.result().results

    refused = set_values(step1=0.5)
    assert not refused[0].successful and 'step1 must be below 0.5' in refused[0].reason
    refused = set_values(step1=0.3)
    assert not refused[0].successful and 'step1 + step2 + step3 must be 1' in refused[0].reason
    refused = set_values(gamma=1.5)
    assert not refused[0].successful
    assert set_values(seed=9)[0].successful
    # The accepted seed starts a new run with it; a new period alone would not.
    watcher.wait_for(lambda: len(finished_runs(watcher)) == 2
                     and feeder.run_ids() == finished_runs(watcher),
                     what='the run with seed 9 and its episodes')
    run_ids = feeder.run_ids()
    watcher.wait_for(lambda: feeder.plan() == core_run('scene1', seed=9).greedy_path(),
                     what='the plan of seed 9')
    assert set_values(episode_period_s=0.5)[0].successful
    future = parameters.get_parameters(['seed', 'step1', 'episode_period_s'])
    watcher.wait_for(future.done, what='the get_parameters answer')
    assert [value.integer_value or value.double_value for value in future.result().values] \
        == [9, 0.4, 0.5]
    assert feeder.run_ids() == run_ids


@pytest.mark.parametrize('lines, words', [
    ('    episodes: 0\n', 'episodes must be at least 1, got 0'),
    ('    gamma: 5.0\n', 'gamma must be at most 1.0, got 5.0'),
    ('    gamma: 1\n', 'gamma must be written as a floating-point number (1.0, not 1)'),
    ('    step1: 0.3\n', 'step1 + step2 + step3 must be 1'),
    ('    algorithm: dqn\n', 'algorithm must be one of'),
])
def test_a_bad_parameter_file_is_refused_with_a_reason(graph, tmp_path, lines, words):
    params = tmp_path / 'bad.yaml'
    params.write_text('learner:\n  ros__parameters:\n' + lines)
    with pytest.raises(SettingsError) as refused:
        graph.add(Learner, cli_args=['--ros-args', '--params-file', str(params)])
    said = str(refused.value) + graph.output()
    assert words in said
    name = lines.split(':')[0].strip()
    assert said.count(name) == 1  # said once, not three times


@pytest.mark.parametrize('pose, words', [
    ((float('nan'), 1.0, 'map'), 'is not finite'),
    ((1e308, 1e308, 'map'), 'GOAL_OUTSIDE_MAP'),
    ((3.5, 3.5, 'odom'), "in frame 'odom'"),
])
def test_unusable_goal_poses_are_refused(start_node, client, pose, words):
    learner = start_node('learner')
    feeder = Feeder(client())
    feeder.connect()
    feeder.send(SCENE1)
    feeder.wait_state('finished', 'the first run')
    goal = node_pose(*pose)
    publisher = feeder.client.node.create_publisher(PoseStamped, 'goal_pose', 10)
    feeder.client.wait_for(lambda: publisher.get_subscription_count() >= 1, what='the learner')
    publisher.publish(goal)
    feeder.wait_state(words)
    assert states(feeder.client)[-1].level == DiagnosticStatus.ERROR
    assert learner.alive() and 'Traceback' not in learner.output()


def test_a_peer_cannot_name_a_checkpoint_or_lift_max_cells(start_node, client, tmp_path):
    users = tmp_path / 'notes.npz'
    users.write_bytes(b'mine')
    start_node('learner', {'seed': 1})
    watcher = client()
    parameters = AsyncParameterClient(watcher.node, 'learner')
    watcher.wait_for(parameters.services_are_ready, what='the parameter services')
    for name, value in (('checkpoint_path', str(users)), ('max_cells', 2**30)):
        future = parameters.set_parameters([Parameter(name, value=value)])
        watcher.wait_for(future.done, what='the set_parameters answer')
        result = future.result().results[0]
        assert not result.successful and 'read-only' in result.reason, result.reason
    assert sorted(os.listdir(tmp_path)) == ['notes.npz']  # no notes.npz.lock beside it
