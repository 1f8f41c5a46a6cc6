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
Robustness of learner processes: exit codes, checkpoints across kills, signals, bursts, memory.

Every learner here runs in its own process; the tests talk to it only through its topics,
services and signals, as another node would. What it refuses, and how it says so, is the node
layer's (test/node/test_learner_refusals.py).
"""

import os
import signal
import subprocess
import sys

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.learning.paths import is_valid_path
from aeq_ros.core.learning.trainer import new_trainer
from aeq_ros.core.maps.grid import Grid
from aeq_ros.core.storage.checkpoint import save_checkpoint
from aeq_ros.messages.episodes import episode_fields
from conftest import WAIT_S
from diagnostic_msgs.msg import DiagnosticStatus
from feeder import core_run, EVERY, Feeder, finished_runs, latest_state, map_msg, SCENE1
from nav_msgs.srv import GetPlan
import numpy as np
import pytest
from rclpy.parameter_client import AsyncParameterClient


def test_a_bad_parameter_file_ends_the_node_with_exit_code_1(tmp_path):
    # Each reason, named once, is the node layer's (test_learner_refusals); here, the end.
    params = tmp_path / 'bad.yaml'
    params.write_text('learner:\n  ros__parameters:\n    episodes: 0\n')
    done = subprocess.run([sys.executable, '-m', 'aeq_ros.nodes', 'learner', '--ros-args',
                           '--params-file', str(params)], capture_output=True, text=True,
                          timeout=WAIT_S)
    assert done.returncode == 1
    assert 'refusing to start: episodes must be at least 1, got 0\n' in done.stderr + done.stdout
    assert 'Traceback' not in done.stderr


def test_a_finished_checkpoint_gives_its_plan_at_once(start_node, client, tmp_path):
    checkpoint = tmp_path / 'learner.npz'
    finished = core_run('scene1', seed=4)
    save_checkpoint(str(checkpoint), finished)
    learner = start_node('learner', {'seed': 4, 'checkpoint_path': str(checkpoint),
                                     'exit_when_done': True})
    feeder = Feeder(client())
    feeder.connect()
    feeder.send(SCENE1)
    assert learner.process.wait(timeout=WAIT_S) == 0
    assert 'resumed from checkpoint at episode 300' in learner.output()
    feeder.client.wait_for(lambda: feeder.plan() == finished.greedy_path(),
                           what="the finished run's plan")
    assert feeder.episodes == []


def test_an_unplannable_map_ends_a_scripted_bringup_with_an_error(tmp_path):
    params = tmp_path / 'goal_on_a_wall.yaml'
    params.write_text('gridmap:\n  ros__parameters:\n    goal: [6.5, 11.5]\n')
    done = subprocess.run([sys.executable, '-m', 'aeq_ros.bringup', '--scene', 'scene1',
                           '--params-file', str(params)], capture_output=True, text=True,
                          timeout=WAIT_S)
    assert done.returncode == 1
    assert 'GOAL_OCCUPIED' in done.stdout + done.stderr
    assert 'learner' in done.stdout.splitlines()[-1]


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
    first = episode_fields(feeder.episodes[0])
    assert first['episode'] == first['first_episode'] == saved_episode  # a resume, not a gap
    reference = core_run('scene1', seed=6)
    feeder.client.wait_for(lambda: feeder.plan() == reference.greedy_path(),
                           what='the plan of an uninterrupted run')
    partial = new_trainer(SCENE1, LearnerConfig(seed=6))
    partial.train(saved_episode)
    assert np.array_equal(saved_q, partial.q)  # the checkpoint held that episode's Q-table
    resumed.stop()
    with np.load(checkpoint, allow_pickle=False) as final:
        assert np.array_equal(final['q'], reference.q)


def test_a_truncated_checkpoint_is_set_aside(start_node, client, tmp_path):
    checkpoint = tmp_path / 'learner.npz'
    whole = new_trainer(SCENE1, LearnerConfig())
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
    assert episode_fields(feeder.episodes[0])['episode'] == 0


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
    assert learner.process.wait(timeout=WAIT_S) == 0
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


def test_a_request_never_ends_a_scripted_run(start_node, client):
    watcher = client()
    episodes = watcher.subscribe(DiagnosticStatus, 'aeq/episode', EVERY)
    learner = start_node('learner', {'seed': 1, 'episodes': 300, 'episode_period_s': 0.01,
                                     'exit_when_done': True, 'min_episode_subscribers': 1})
    start_node('gridmap', {'scene': 'scene1'})
    service = watcher.node.create_client(GetPlan, 'get_plan')
    watcher.wait_for(service.service_is_ready, what='the get_plan service')
    watcher.wait_for(lambda: episodes, what='the scripted run')
    for goal in ((40.5, 40.5), (0.5, 11.5)):  # off the map; scene1's start itself
        asked = GetPlan.Request()
        asked.goal.header.frame_id = 'map'
        asked.goal.pose.position.x, asked.goal.pose.position.y = goal
        future = service.call_async(asked)
        watcher.wait_for(future.done, what='the answer')
        assert future.result().plan.poses == [] and learner.alive()
    assert 'runs one scripted run (exit_when_done)' in learner.output()
    assert learner.process.wait(timeout=WAIT_S) == 0, learner.output()
    assert 'finished 300 episodes' in learner.output()
