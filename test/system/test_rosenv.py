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

"""The network rule's helper, aeq_ros.rosenv, and the Makefile's share of it, on real processes."""

import fcntl
import json
import os
import re
import subprocess
import sys

from aeq_ros.core.maps.scenes import load_scene
from aeq_ros.rosenv import LOCK_DIR
from conftest import DOMAIN_ID, REPO, WAIT_S
import pytest

ROSENV = [sys.executable, '-m', 'aeq_ros.rosenv']
SHOW_ENV = [sys.executable, '-c', 'import json, os; print(json.dumps({k: os.environ.get(k) for k '
            'in ("ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_DOMAIN_ID")}), flush=True)']
WAIT = ['import sys; sys.stdin.read()']
ANNOUNCED = re.compile(r'aeq_ros\.rosenv: ROS_AUTOMATIC_DISCOVERY_RANGE=(\S+) ROS_DOMAIN_ID=(\d+) '
                       r'\((set by the caller|a free domain, claimed)\)')
# Subscribes to the map a gridmap publishes, prints its width, and ends.
MAP_LISTENER = """
import rclpy
from nav_msgs.msg import OccupancyGrid
from aeq_ros.topics import LATCHED
rclpy.init()
node = rclpy.create_node('map_listener')
got = []
node.create_subscription(OccupancyGrid, 'map', got.append, LATCHED)
for _ in range(600):
    if got:
        break
    rclpy.spin_once(node, timeout_sec=0.1)
print('width', got[-1].info.width if got else None, flush=True)
node.destroy_node()
rclpy.try_shutdown()
"""


def environment(**values):
    """Return this process's environment without the ROS variables, then ``values`` set."""
    env = {key: value for key, value in os.environ.items()
           if key not in ('ROS_AUTOMATIC_DISCOVERY_RANGE', 'ROS_DOMAIN_ID')}
    env.update(values)
    return env


def printed_exports(env):
    """Run ``rosenv --print`` and return the variables of the line it prints."""
    done = subprocess.run(ROSENV + ['--print'], env=env, capture_output=True, text=True,
                          check=True)
    line = done.stdout.strip()
    assert line.startswith('export ') and '\n' not in line
    return dict(pair.split('=', 1) for pair in line[len('export '):].split())


def lock_is_free(domain_id):
    """Tell whether a claim could take this domain now (an exclusive lock, released at once)."""
    fd = os.open(os.path.join(LOCK_DIR, f'{domain_id}.lock'), os.O_CREAT | os.O_RDWR, 0o666)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        return False
    finally:
        os.close(fd)
    return True


@pytest.mark.parametrize('empty', ['', ' '])
def test_empty_values_count_as_unset(empty):
    done = subprocess.run(ROSENV + SHOW_ENV, capture_output=True, text=True, check=True,
                          env=environment(ROS_AUTOMATIC_DISCOVERY_RANGE=empty,
                                          ROS_DOMAIN_ID=empty))
    seen = json.loads(done.stdout)
    assert seen['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    assert 1 <= int(seen['ROS_DOMAIN_ID']) <= 101
    assert int(seen['ROS_DOMAIN_ID']) != DOMAIN_ID  # this session holds its own
    announced = ANNOUNCED.search(done.stderr)
    assert announced and announced.groups() == (
        'LOCALHOST', seen['ROS_DOMAIN_ID'], 'a free domain, claimed')


def test_a_bad_domain_id_is_refused_with_a_reason():
    done = subprocess.run(ROSENV + ['true'], capture_output=True, text=True,
                          env=environment(ROS_DOMAIN_ID='seven'))
    assert done.returncode != 0
    assert "ROS_DOMAIN_ID must be a whole number (a DDS domain id), got 'seven'" in done.stderr


def test_separate_runs_get_separate_domains_unless_they_share_one():
    # Two commands through rosenv at once, nothing set: two domains, so nodes would never meet.
    apart = [subprocess.Popen(ROSENV + SHOW_ENV[:2] + [SHOW_ENV[2] + '; ' + WAIT[0]],
                              stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                              env=environment()) for _ in range(2)]
    domains = [json.loads(each.stdout.readline())['ROS_DOMAIN_ID'] for each in apart]
    for each in apart:
        each.communicate('')
    assert domains[0] != domains[1]
    # Shared: the --print line set in both (as eval would), each keeps it and holds it shared.
    exports = printed_exports(environment())
    assert exports['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    shared_id = int(exports['ROS_DOMAIN_ID'])
    assert lock_is_free(shared_id)  # printed, not held: nothing runs in it yet
    together = [subprocess.Popen(ROSENV + SHOW_ENV[:2] + [SHOW_ENV[2] + '; ' + WAIT[0]],
                                 stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                 stderr=subprocess.PIPE, text=True, env=environment(**exports))
                for _ in range(2)]
    try:
        seen = [json.loads(each.stdout.readline()) for each in together]
        assert [int(each['ROS_DOMAIN_ID']) for each in seen] == [shared_id, shared_id]
        assert not lock_is_free(shared_id)  # a later run's claim passes it by
    finally:
        outputs = [each.communicate('') for each in together]
    assert all('(set by the caller)' in stderr for _, stderr in outputs)
    assert lock_is_free(shared_id)


def test_nodes_started_through_rosenv_with_the_printed_domain_meet():
    env = environment(**printed_exports(environment()))
    # The line evaluates in a shell as printed.
    shell = subprocess.run(['bash', '-c', f'eval "$({" ".join(ROSENV)} --print)"; '
                            'echo "$ROS_AUTOMATIC_DISCOVERY_RANGE $ROS_DOMAIN_ID"'],
                           env=environment(), capture_output=True, text=True, check=True)
    assert re.fullmatch(r'LOCALHOST \d+\n', shell.stdout)
    gridmap = subprocess.Popen(
        ROSENV + [sys.executable, '-m', 'aeq_ros.nodes.gridmap', '--ros-args', '-p',
                  'scene:=scene2'], env=env, cwd=REPO, stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL)
    try:
        listener = subprocess.run(ROSENV + [sys.executable, '-c', MAP_LISTENER], env=env,
                                  capture_output=True, text=True, timeout=120)
    finally:
        gridmap.send_signal(2)
        gridmap.wait(timeout=WAIT_S)
    assert f'width {load_scene("scene2").cols}' in listener.stdout, listener.stderr


def make(*arguments, env, timeout=60):
    """Run make in the repository; return what it printed."""
    done = subprocess.run(['make', '-s', '-C', REPO, *arguments], env=env, capture_output=True,
                          text=True, timeout=timeout)
    assert done.returncode == 0, done.stdout + done.stderr
    return done.stdout + done.stderr


def test_makefile_treats_empty_values_as_unset():
    show = "--eval=show-env: ; @env | grep '^ROS_' | sort"
    printed = make(show, 'show-env', env=environment(ROS_AUTOMATIC_DISCOVERY_RANGE='',
                                                     ROS_DOMAIN_ID=''))
    assert printed.split() == ['ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST']
    printed = make(show, 'show-env', env=environment(ROS_DOMAIN_ID='7'))
    assert printed.split() == ['ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST', 'ROS_DOMAIN_ID=7']


def test_make_run_says_which_domain_it_used():
    printed = make('run', env=environment(ROS_DOMAIN_ID=''), timeout=300)
    announced = ANNOUNCED.search(printed)
    assert announced and announced.group(1) == 'LOCALHOST'
    assert announced.group(3) == 'a free domain, claimed'
    assert 'bringup: done' in printed
