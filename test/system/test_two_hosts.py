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
Two hosts: gridmap, monitor and a recorder in one network namespace, the learner in another.

The namespaces are joined by a veth pair with addresses inside them only (10.200.x.1/30 and
.2/30), so their traffic cannot leave them; discovery is ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET
over the veth, in this session's ROS_DOMAIN_ID. Fast DDS is held to UDP, so that no
shared-memory path (both namespaces share this machine's /dev/shm) can join the two processes
around the link under test; the gap the outage leaves in the episodes' receive times shows that
the traffic did go over the link. Needs root and `ip netns`; skipped with the reason otherwise.
"""

import csv
import os
import shutil
import signal
import subprocess
import sys
import time

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.learning.trainer import new_trainer
from aeq_ros.core.maps.scenes import load_scene
from aeq_ros.messages.episodes import episode_fields
from aeq_ros.messages.geometry import path_cells
from conftest import REPO, wait_until
from diagnostic_msgs.msg import DiagnosticStatus
from mcap.reader import make_reader
from nav_msgs.msg import OccupancyGrid, Path
import pytest
from rclpy.serialization import deserialize_message

OUTAGE_S = 10.0
SEED, EPISODES, PERIOD_S = 5, 300, 0.05  # paced: training lasts 15 s or more, past the outage


def ip(*arguments, check=True):
    """Run an `ip` command; return the finished process."""
    return subprocess.run(['ip', *arguments], capture_output=True, text=True, check=check)


def netns_problem():
    """Say why this machine cannot make network namespaces here (None when it can)."""
    if os.geteuid() != 0:
        return 'network namespaces need root'
    if shutil.which('ip') is None:
        return 'no `ip` command (iproute2)'
    probe = f'aeqprobe{os.getpid()}'
    made = ip('netns', 'add', probe, check=False)
    if made.returncode != 0:
        return f'`ip netns add` fails here: {made.stderr.strip()}'
    ip('netns', 'del', probe, check=False)
    return None


class Host:
    """One network namespace with one end of the veth pair, and the node processes in it."""

    def __init__(self, name, device, address, log_dir):
        self.name, self.device, self.address, self.log_dir = name, device, address, log_dir
        self.processes = []

    def route_multicast(self):
        """Send multicast (DDS discovery) over the veth: the namespace has no default route."""
        ip('-n', self.name, 'route', 'replace', '224.0.0.0/4', 'dev', self.device)

    def set_link(self, state):
        """Bring this end of the link up or down."""
        ip('-n', self.name, 'link', 'set', 'dev', self.device, state)
        if state == 'up':
            self.route_multicast()  # a link that went down lost the routes through it

    def start(self, name, parameters):
        """Start a node in the namespace, with SUBNET discovery and UDP only."""
        command = ['ip', 'netns', 'exec', self.name, sys.executable, '-m', 'aeq_ros.nodes',
                   name, '--ros-args']
        for key, value in parameters.items():
            command += ['-p', f'{key}:={value}']
        env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='SUBNET',
                   FASTDDS_BUILTIN_TRANSPORTS='UDPv4', PYTHONUNBUFFERED='1',
                   RCUTILS_COLORIZED_OUTPUT='0')
        log_path = os.path.join(self.log_dir, f'{name}.log')
        with open(log_path, 'w') as log:
            process = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT, env=env,
                                       cwd=REPO)
        process.log_path = log_path
        self.processes.append(process)
        return process

    def stop(self, process, timeout=15.0):
        """Interrupt a node as Ctrl-C would; return its exit code."""
        if process.poll() is None:
            process.send_signal(signal.SIGINT)
            try:
                process.wait(timeout)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
        return process.returncode


def output(process):
    """Everything a node has printed so far."""
    with open(process.log_path) as log:
        return log.read()


@pytest.fixture
def hosts(tmp_path):
    """Make the two namespaces and the veth pair; remove them (and the nodes) whatever happens."""
    problem = netns_problem()
    if problem:
        pytest.skip(problem)
    tag = os.getpid() % 100_000
    subnet = f'10.200.{tag % 250}'
    robot = Host(f'aeq{tag}robot', f'aeq{tag}r', f'{subnet}.1', str(tmp_path))
    workstation = Host(f'aeq{tag}ws', f'aeq{tag}w', f'{subnet}.2', str(tmp_path))
    made = []
    try:
        for host in (robot, workstation):
            ip('netns', 'add', host.name)
            made.append(host)
        ip('link', 'add', robot.device, 'netns', robot.name, 'type', 'veth', 'peer', 'name',
           workstation.device, 'netns', workstation.name)
        for host in (robot, workstation):
            ip('-n', host.name, 'addr', 'add', f'{host.address}/30', 'dev', host.device)
            ip('-n', host.name, 'link', 'set', 'dev', host.device, 'multicast', 'on', 'up')
            ip('-n', host.name, 'link', 'set', 'dev', 'lo', 'up')
            host.route_multicast()
        yield robot, workstation
    finally:
        for host in made:
            for process in host.processes:
                host.stop(process, timeout=5.0)
            ip('netns', 'del', host.name, check=False)  # deletes its end of the veth pair too


def read_bag(folder):
    """Return each topic's (receive time in s, message) from the recorder's bag."""
    types = {'/aeq/episode': DiagnosticStatus, '/plan': Path, '/map': OccupancyGrid}
    found = {}
    for name in sorted(os.listdir(folder)):
        if name.endswith('.mcap'):
            with open(os.path.join(folder, name), 'rb') as stream:
                for _, channel, message in make_reader(stream).iter_messages(
                        topics=list(types), log_time_order=True):
                    found.setdefault(channel.topic, []).append((message.log_time / 1e9,
                                                                deserialize_message(
                                                                    message.data,
                                                                    types[channel.topic])))
    return found


def episode_rows(path):
    """Return the monitor's CSV rows so far (without the header)."""
    if not os.path.exists(path):
        return []
    with open(path, newline='') as stream:
        return list(csv.DictReader(stream))


def wait(condition, timeout, what):
    """Poll ``condition`` (files and logs: this process cannot reach the namespaces' DDS)."""
    wait_until(condition, what, timeout)


def test_two_hosts_lose_nothing_over_a_link_outage(hosts, tmp_path):
    robot, workstation = hosts
    bag, rows = str(tmp_path / 'bag'), str(tmp_path / 'episodes.csv')
    recorder = robot.start('recorder', {'bag_path': bag})
    monitor = robot.start('monitor', {'csv_path': rows})
    learner = workstation.start('learner', {'seed': SEED, 'episodes': EPISODES,
                                            'episode_period_s': PERIOD_S,
                                            'min_episode_subscribers': 2})
    gridmap = robot.start('gridmap', {'scene': 'scene1'})
    wait(lambda: len(episode_rows(rows)) >= 20, 90, 'the first 20 episodes at the monitor')

    workstation.set_link('down')
    time.sleep(OUTAGE_S)  # the outage itself: nothing to wait for
    assert 'finished' not in output(learner), 'training ended before the link came back'
    workstation.set_link('up')

    wait(lambda: len(episode_rows(rows)) >= EPISODES, 120, 'every episode at the monitor')
    wait(lambda: 'finished 300 episodes' in output(learner), 60, "the learner's end")
    episodes = [int(row['episode']) for row in episode_rows(rows)]
    assert episodes == list(range(EPISODES)), 'the monitor lost or repeated episodes'
    for host, node in ((workstation, learner), (robot, gridmap), (robot, monitor)):
        assert host.stop(node) == 0, output(node)
    assert robot.stop(recorder) == 0, output(recorder)

    recorded = read_bag(bag)
    fields = [episode_fields(status) for _, status in recorded['/aeq/episode']]
    assert [each['episode'] for each in fields] == list(range(EPISODES))
    assert len({each['run_id'] for each in fields}) == 1
    times = [stamp for stamp, _ in recorded['/aeq/episode']]
    gap = max(after - before for before, after in zip(times, times[1:]))
    assert gap > OUTAGE_S - 2.0, f'no gap of the outage in the episodes ({gap:.1f} s at most)'
    trainer = new_trainer(load_scene('scene1'), LearnerConfig(seed=SEED, episodes=EPISODES))
    trainer.train()
    plan, grid_map = recorded['/plan'][-1][1], recorded['/map'][-1][1]
    assert path_cells(plan, grid_map.info) == trainer.greedy_path()
