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
Robustness over real DDS: bad maps, start and goal errors, parameters, checkpoints, signals.

Every learner here runs in its own process; the tests talk to it only through its topics,
services and signals, as another node would.
"""

import os
import signal
import subprocess
import sys

from aeq_ros import conversions
from aeq_ros.core.checkpoint import save_checkpoint
from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.grid import Grid
from aeq_ros.core.learners import Trainer
from aeq_ros.core.paths import is_valid_path
from aeq_ros.core.scenes import load_scene
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid, Path
import numpy as np
import pytest
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from test_nodes import EVERY, LATCHED, RELIABLE

SCENE1 = load_scene('scene1')


def states(client):
    """Return the learner's diagnostics messages so far."""
    return [status for array in client.received.get('diagnostics', [])
            for status in array.status if status.name == 'learner']


def latest_state(client):
    """Return the learner's latest state message, or ''."""
    found = states(client)
    return found[-1].message if found else ''


def finished_runs(client):
    """Return the run ids the learner has said are finished (its state repeats every second)."""
    return {next(pair.value for pair in status.values if pair.key == 'run_id')
            for status in states(client) if status.message.startswith('finished')}


def map_msg(grid, client, resolution=1.0):
    """Return an OccupancyGrid of a core grid, stamped now."""
    return conversions.grid_to_occupancy(grid, resolution, [0.0, 0.0, 0.0], 'map',
                                         client.node.get_clock().now().to_msg())


def pose_at(cell, client, rows):
    """Return a PoseStamped at a cell centre of a 1 m grid with ``rows`` rows."""
    pose = PoseStamped()
    pose.header.frame_id = 'map'
    pose.pose.position.x = cell[1] + 0.5
    pose.pose.position.y = rows - 1 - cell[0] + 0.5
    pose.pose.orientation.w = 1.0
    return pose


class Feeder:
    """A test client that publishes map, start and goal to one learner and watches it."""

    def __init__(self, client):
        self.client = client
        node = client.node
        self.map_pub = node.create_publisher(OccupancyGrid, 'map', LATCHED)
        self.start_pub = node.create_publisher(PoseStamped, 'aeq/start', LATCHED)
        self.goal_pub = node.create_publisher(PoseStamped, 'aeq/goal', LATCHED)
        client.subscribe(DiagnosticArray, 'diagnostics', RELIABLE)
        self.plans = client.subscribe(Path, 'plan', LATCHED)
        self.episodes = client.subscribe(DiagnosticStatus, 'aeq/episode', EVERY)

    def plan(self, grid=SCENE1):
        """Return the cells of the latest plan on a 1 m grid like ``grid``, or None."""
        if not self.plans:
            return None
        return conversions.path_cells(self.plans[-1], map_msg(grid, self.client).info)

    def run_ids(self):
        """Return the run ids of the episodes received so far."""
        return {conversions.episode_fields(status)['run_id'] for status in self.episodes}

    def connect(self):
        """Wait until the learner listens to the map and this client sees its episodes topic."""
        self.client.wait_for(lambda: self.map_pub.get_subscription_count() >= 1
                             and self.client.node.count_publishers('aeq/episode') >= 1,
                             what='the learner')

    def send(self, grid, start=None, goal=None):
        """Publish a map and its start and goal."""
        self.map_pub.publish(map_msg(grid, self.client))
        self.start_pub.publish(pose_at(start or grid.start, self.client, grid.rows))
        self.goal_pub.publish(pose_at(goal or grid.goal, self.client, grid.rows))

    def wait_state(self, words, what=None):
        """Wait until the learner's latest state contains ``words``."""
        self.client.wait_for(lambda: words in latest_state(self.client),
                             what=what or f'a state with {words!r}')
        return latest_state(self.client)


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
    ('    episodes: 0\n', 'refusing to start: episodes must be at least 1, got 0\n'),
    ('    gamma: 5.0\n', 'refusing to start: gamma must be at most 1.0, got 5.0\n'),
    ('    gamma: 1\n', 'gamma must be written as a floating-point number (1.0, not 1)\n'),
    ('    step1: 0.3\n', 'step1 + step2 + step3 must be 1'),
    ('    algorithm: dqn\n', 'algorithm must be one of'),
])
def test_a_bad_parameter_file_ends_the_node_with_a_reason(tmp_path, lines, words):
    params = tmp_path / 'bad.yaml'
    params.write_text('learner:\n  ros__parameters:\n' + lines)
    done = subprocess.run([sys.executable, '-m', 'aeq_ros.nodes.learner', '--ros-args',
                           '--params-file', str(params)], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 1
    assert words in done.stderr + done.stdout
    assert 'Traceback' not in done.stderr
    name = lines.split(':')[0].strip()
    assert (done.stderr + done.stdout).count(name) == 1  # said once, not three times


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


def node_pose(x, y, frame_id):
    """Return a PoseStamped at (x, y) in ``frame_id``."""
    pose = PoseStamped()
    pose.header.frame_id = frame_id
    pose.pose.position.x, pose.pose.position.y = x, y
    pose.pose.orientation.w = 1.0
    return pose


def test_a_finished_checkpoint_gives_its_plan_at_once(start_node, client, tmp_path):
    checkpoint = tmp_path / 'learner.npz'
    finished = core_run('scene1', seed=4)
    save_checkpoint(str(checkpoint), finished)
    learner = start_node('learner', {'seed': 4, 'checkpoint_path': str(checkpoint),
                                     'exit_when_done': True})
    feeder = Feeder(client())
    feeder.connect()
    feeder.send(SCENE1)
    assert learner.process.wait(30) == 0
    assert 'resumed from checkpoint at episode 300' in learner.output()
    feeder.client.wait_for(lambda: feeder.plan() == finished.greedy_path(),
                           what="the finished run's plan")
    assert feeder.episodes == []


def test_an_unplannable_map_ends_a_scripted_bringup_with_an_error(tmp_path):
    params = tmp_path / 'goal_on_a_wall.yaml'
    params.write_text('gridmap:\n  ros__parameters:\n    goal: [6.5, 11.5]\n')
    done = subprocess.run([sys.executable, '-m', 'aeq_ros.bringup', '--scene', 'scene1',
                           '--params-file', str(params)], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 1
    assert 'GOAL_OCCUPIED' in done.stdout + done.stderr
    assert 'learner' in done.stdout.splitlines()[-1]


def core_run(scene, **settings):
    """Return a finished Trainer for these settings, without ROS."""
    trainer = Trainer(load_scene(scene), LearnerConfig(**settings))
    trainer.train()
    return trainer


def test_sigkill_then_resume_from_the_checkpoint(start_node, client, tmp_path):
    checkpoint = str(tmp_path / 'learner.npz')
    paced = {'seed': 6, 'checkpoint_path': checkpoint, 'checkpoint_every': 20,
             'episode_period_s': 0.005, 'min_episode_subscribers': 1}
    learner = start_node('learner', paced)
    feeder = Feeder(client())
    feeder.connect()
    feeder.send(SCENE1)
    feeder.client.wait_for(lambda: len(feeder.episodes) >= 70, what='70 episodes')
    learner.process.send_signal(signal.SIGKILL)
    learner.process.wait()
    with np.load(checkpoint, allow_pickle=False) as saved:
        saved_episode, saved_q = int(saved['episode']), saved['q'].copy()
    assert saved_episode >= 60 and saved_episode % 20 == 0
    feeder.episodes.clear()
    feeder.client.received['diagnostics'].clear()
    resumed = start_node('learner', dict(paced, episode_period_s=0.0))
    feeder.wait_state('finished', 'the resumed run to finish')
    assert f'resumed from checkpoint at episode {saved_episode}' in resumed.output()
    first = conversions.episode_fields(feeder.episodes[0])
    assert first['episode'] == first['first_episode'] == saved_episode  # a resume, not a gap
    reference = core_run('scene1', seed=6)
    feeder.client.wait_for(lambda: feeder.plan() == reference.greedy_path(),
                           what='the plan of an uninterrupted run')
    partial = Trainer(SCENE1, LearnerConfig(seed=6))
    partial.train(saved_episode)
    assert np.array_equal(saved_q, partial.q)  # the checkpoint held that episode's Q-table
    resumed.stop()
    with np.load(checkpoint, allow_pickle=False) as final:
        assert np.array_equal(final['q'], reference.q)


def test_a_truncated_checkpoint_is_set_aside(start_node, client, tmp_path):
    checkpoint = tmp_path / 'learner.npz'
    whole = Trainer(SCENE1, LearnerConfig())
    whole.train(40)
    save_checkpoint(str(checkpoint), whole)
    checkpoint.write_bytes(checkpoint.read_bytes()[:500])
    learner = start_node('learner', {'checkpoint_path': str(checkpoint),
                                     'min_episode_subscribers': 1})
    feeder = Feeder(client())
    feeder.connect()
    feeder.send(SCENE1)
    feeder.wait_state('finished')
    assert 'checkpoint not used' in learner.output()
    assert 'not a readable checkpoint' in learner.output()
    assert os.path.exists(str(checkpoint) + '.rejected')
    assert conversions.episode_fields(feeder.episodes[0])['episode'] == 0


@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM])
def test_signals_end_the_learner_cleanly_with_a_checkpoint(start_node, client, tmp_path,
                                                           signum):
    checkpoint = tmp_path / 'learner.npz'
    learner = start_node('learner', {'checkpoint_path': str(checkpoint), 'episodes': 100000,
                                     'checkpoint_every': 1000000})
    feeder = Feeder(client())
    feeder.connect()
    feeder.send(SCENE1)
    feeder.wait_state('training')
    feeder.client.wait_for(lambda: len(feeder.episodes) > 10, what='some episodes')
    learner.process.send_signal(signum)
    assert learner.process.wait(30) == 0
    assert 'Traceback' not in learner.output()
    with np.load(checkpoint, allow_pickle=False) as saved:
        assert int(saved['episode']) > 0


def rss_kib(pid):
    """Return a process's resident memory in KiB."""
    with open(f'/proc/{pid}/status') as status:
        return next(int(line.split()[1]) for line in status if line.startswith('VmRSS'))


def test_a_burst_of_maps_is_coalesced_into_one_run(start_node, client):
    learner = start_node('learner', {'seed': 2, 'restart_delay_s': 0.5,
                                     'min_episode_subscribers': 1})
    feeder = Feeder(client())
    feeder.connect()
    feeder.send(SCENE1)
    feeder.wait_state('finished')
    feeder.client.wait_for(lambda: feeder.plan() is not None, what='the first plan')
    first_plan = feeder.plan()
    parameters = AsyncParameterClient(feeder.client.node, 'learner')
    feeder.client.wait_for(parameters.services_are_ready, what='the parameter services')
    rng = np.random.default_rng(0)
    for _ in range(50):
        blocked = SCENE1.blocked.copy()
        blocked[rng.integers(0, 12, 3), rng.integers(1, 12, 3)] = True
        blocked[0, 0] = blocked[9, 11] = False
        feeder.map_pub.publish(map_msg(Grid(blocked, (0, 0), (9, 11)), feeder.client))
    last = SCENE1.blocked.copy()
    last[:10, 6] = False  # the wall moves one column left, across the first plan
    last[:10, 5] = True
    feeder.map_pub.publish(map_msg(Grid(last, (0, 0), (9, 11)), feeder.client))
    future = parameters.get_parameters(['seed'])
    feeder.client.wait_for(future.done, timeout=5.0, what='an answer during the burst')
    last_grid = Grid(last, (0, 0), (9, 11))
    assert not is_valid_path(first_plan, last_grid)  # else the check below would prove nothing
    feeder.client.wait_for(lambda: feeder.plan() is not None
                           and is_valid_path(feeder.plan(), last_grid),
                           what='a plan valid on the last map')
    # The first map's run, and one for the whole burst.
    feeder.client.wait_for(lambda: len(finished_runs(feeder.client)) == 2
                           and feeder.run_ids() == finished_runs(feeder.client),
                           what='the run on the last map and its episodes')
    feeder.client.wait_for(parameters.get_parameters(['seed']).done, what='a round trip')
    assert len(feeder.run_ids()) == 2  # still: nothing restarted after the burst's run
    assert learner.alive()


def test_memory_stays_flat_over_bursts_of_large_maps(start_node, client):
    learner = start_node('learner', {'episodes': 20})
    feeder = Feeder(client())
    feeder.connect()
    rng = np.random.default_rng(1)
    resident = []
    for burst in range(4):
        feeder.client.received.get('diagnostics', []).clear()
        for _ in range(50):
            blocked = rng.random((200, 200)) < 0.1
            blocked[0, 0] = blocked[199, 199] = False
            feeder.send(Grid(blocked, (0, 0), (199, 199)))
        feeder.client.wait_for(lambda: any(word in latest_state(feeder.client) for word in
                                           ('finished', 'NO_VALID_PATH')), timeout=60,
                               what=f'the end of burst {burst}')
        resident.append(rss_kib(learner.process.pid))
    # 150 maps of 40,000 cells after the first burst: keeping them would cost well over 10 MB.
    assert resident[-1] - resident[0] < 10_000, resident
    assert learner.alive()
